//! Tissue: r(δ) (Eqs. (1)–(2)), δ* (Eq. (5)), p(σ) (Eqs. (4), (6)), Hertz force.

use arns_core::config::{EffectiveDepthReading, SpikingConfig, TissueConfig, TissueDepth};
use arns_core::spiking::SpikeEncoder;
use arns_core::tissue::Tissue;
use arns_core::Channel;
use proptest::prelude::*;
use std::f64::consts::PI;

fn tissue() -> Tissue {
    Tissue::new(&TissueConfig::default())
}

/// Equal to 1e-9 absolute near zero, 1e-9 relative elsewhere.
fn close(a: f64, b: f64) -> bool {
    approx::relative_eq!(a, b, epsilon = 1e-9, max_relative = 1e-9)
}

#[test]
fn depth_count_matches_hand_values_for_rc_0_1() {
    let t = tissue();
    let rc = 0.1;
    // δ = 1 mm (layer 1): V1 = 0.001 π (2·0.1·0.001 − 0.001²) = π·1.99e-7 m³; ×1e7 → π·1.99.
    assert!(close(t.depth_count(0.001, rc), PI * 1.99));
    // δ = 2 mm = b1: V1 = 0.002 π (4e-4 − 4e-6) = π·7.92e-7 m³; ×1e7 → π·7.92 ≈ 24.881.
    assert!(close(t.depth_count(0.002, rc), PI * 7.92));
    // δ = 4 mm: r(b1) + V2(2 mm)·1.05e7 = π·7.92 + π·7.92·1.05 = π·16.236 ≈ 51.007.
    assert!(close(t.depth_count(0.004, rc), PI * 16.236));
    // δ = 10 mm: r(b12) + V3(4 mm)·1.1e7 with V(4 mm) = 0.004 π (8e-4 − 1.6e-5) = π·3.136e-6:
    // r(b12) = π·7.92 + π·3.136e-6·1.05e7 = π·(7.92 + 32.928) = π·40.848;
    // + π·3.136e-6·1.1e7 = π·34.496 → π·75.344 ≈ 236.70.
    assert!(close(t.depth_count(0.010, rc), PI * 75.344));
    // δ = 20 mm = b_t: V3(14 mm) = 0.014 π (2.8e-3 − 1.96e-4) = π·3.6456e-5; ×1.1e7 = π·401.016
    // → π·(40.848 + 401.016) = π·441.864 ≈ 1388.2.
    assert!(close(t.depth_count(0.020, rc), PI * 441.864));
    // Below the tissue there are no aRNs: r(25 mm) = r(b_t).
    assert!(close(t.depth_count(0.025, rc), PI * 441.864));
    assert_eq!(t.depth_count(0.0, rc), 0.0);
}

#[test]
fn depth_count_is_continuous_at_b1_and_b12() {
    let t = tissue();
    for b in [0.002, 0.006] {
        let (lo, hi) = (t.depth_count(b - 1e-12, 0.1), t.depth_count(b + 1e-12, 0.1));
        assert!((hi - lo).abs() < 1e-6, "jump at {b}: {lo} vs {hi}");
    }
}

fn linear_clamped() -> Tissue {
    Tissue::new(&TissueConfig {
        effective_depth_reading: EffectiveDepthReading::LinearClamped,
        ..Default::default()
    })
}

#[test]
fn effective_depth_is_read_per_layer() {
    let t = tissue();
    // b = 2, 4, 14 mm, c_e = 2: layer 1 rises to b1 at δ = 1 mm and holds it to 2 mm; layer 2
    // rises from b1 to b12 = 6 mm over δ in [2, 4] mm and holds to 6 mm; layer 3 rises to
    // b_t = 20 mm over [6, 13] mm and holds.
    for (delta, star) in [
        (0.0005, 0.001),
        (0.001, 0.002),
        (0.0015, 0.002),
        (0.002, 0.002),
        (0.003, 0.004),
        (0.005, 0.006),
        (0.009, 0.012),
        (0.015, 0.020),
        (0.030, 0.020),
    ] {
        let got = t.effective_depth_m(delta);
        assert!(close(got, star), "δ* ({delta}) = {got}, expected {star}");
    }
    // The old reading: one line, min(2 δ, b_t).
    let l = linear_clamped();
    assert!(close(l.effective_depth_m(0.0015), 0.003));
    assert!(close(l.effective_depth_m(0.009), 0.018));
    assert!(close(l.effective_depth_m(0.015), 0.020));
}

#[test]
fn stress_count_matches_hand_values() {
    let t = tissue();
    // δ = 1 mm → δ* = 2 mm → p = r(2 mm) = π·7.92.
    assert!(close(t.stress_count(0.001, 0.1), PI * 7.92));
    // δ = 3 mm (layer 2, rising) → δ* = 2 + 2 = 4 mm → p = r(4 mm) = π·16.236.
    assert!(close(t.stress_count(0.003, 0.1), PI * 16.236));
    // δ = 5 mm (layer 2, plateau) → δ* = b12 = 6 mm → p = π·40.848.
    assert!(close(t.stress_count(0.005, 0.1), PI * 40.848));
    // δ = 8 mm (layer 3) → δ* = 6 + 4 = 10 mm → p = r(10 mm) = π·75.344 (V3·ρ3, Eq. (4)'s
    // typo fixed).
    assert!(close(t.stress_count(0.008, 0.1), PI * 75.344));
    // δ ≥ 13 mm → δ* = b_t → p saturates at π·441.864.
    assert!(close(t.stress_count(0.013, 0.1), PI * 441.864));
    // p at 4.5 mm: per layer δ* = 6 mm, π·40.848 ≈ 128.3; the old reading δ* = 9 mm.
    assert!((t.stress_count(0.0045, 0.1) - 128.33).abs() < 0.01);
    assert!((linear_clamped().stress_count(0.0045, 0.1) - 189.6).abs() < 0.05);
}

#[test]
fn stress_count_has_the_papers_plateaus() {
    let t = tissue();
    let (b1, b2) = (0.002, 0.004);
    let r_b1 = t.depth_count(b1, 0.1);
    let r_b12 = t.depth_count(b1 + b2, 0.1);
    for i in 0..=1000 {
        let delta = b1 / 2.0 + (b1 / 2.0) * f64::from(i) / 1000.0;
        let p = t.stress_count(delta, 0.1);
        assert!(
            (p - r_b1).abs() <= 1e-12 * r_b1,
            "p({delta}) = {p}, r(b1) = {r_b1}"
        );
    }
    let p = t.stress_count(b1 + b2 / 2.0, 0.1);
    assert!(
        (p - r_b12).abs() <= 1e-12 * r_b12,
        "p(b1 + b2/2) = {p}, r(b12) = {r_b12}"
    );
}

/// The compliance-share option: the paper's equal bodies (E = 50 MPa, ν = 0.25 both) give the
/// tissue half the overlap; a 1000× stiffer object nearly all of it. r and p take that depth,
/// ξ's Hertz energy the overlap, so ξ is the same bit for bit as with the whole overlap.
#[test]
fn compliance_share_gives_the_tissue_its_part_of_the_overlap() {
    let share = TissueConfig {
        tissue_depth: TissueDepth::ComplianceShare,
        ..Default::default()
    };
    let t = Tissue::new(&share);
    assert_eq!(t.tissue_depth_m(0.002), 0.001);
    let stiff = Tissue::new(&TissueConfig {
        object_youngs_modulus_pa: 50e9,
        ..share.clone()
    });
    // c_t / (c_t + c_o) = 1 / (1 + 1/1000).
    assert!(close(stiff.tissue_depth_m(0.002), 0.002 / 1.001));
    let whole = tissue();
    let cfg = SpikingConfig::default();
    let (mut a, mut b) = (SpikeEncoder::new(&cfg, 1e-3), SpikeEncoder::new(&cfg, 1e-3));
    for k in 0..=30 {
        let alpha = 1e-4 * f64::from(k);
        let (sa, sb) = (a.step(&t, alpha, 0.1), b.step(&whole, alpha, 0.1));
        assert!(
            close(sa[Channel::R], whole.depth_count(alpha / 2.0, 0.1)),
            "k {k}"
        );
        assert!(
            close(sa[Channel::P], whole.stress_count(alpha / 2.0, 0.1)),
            "k {k}"
        );
        assert_eq!(
            sa[Channel::Xi].to_bits(),
            sb[Channel::Xi].to_bits(),
            "k {k}"
        );
    }
}

#[test]
fn hertz_force_uses_stated_modulus_and_radius() {
    let t = tissue();
    // E* = 1 / (2 (1 − 0.25²) / 50e6) = 50e6 / 1.875 = 26.666…e6 Pa; R = 0.1·0.1/0.2 = 0.05 m.
    assert!(close(t.effective_modulus_pa(), 50e6 / 1.875));
    assert!(close(t.hertz_radius_m(0.1), 0.05));
    // F(1 mm) = 4/3 · 26.667e6 · √0.05 · (1e-3)^1.5 = 35.5556e6 · 7.07107e-6 ≈ 251.42 N.
    let f = t.hertz_force_n(0.001, 0.1);
    assert!((f - 251.4157).abs() < 1e-3, "{f}");
    // W(1 mm) = 8/15 · 26.667e6 · √0.05 · (1e-3)^2.5 = F·δ·2/5 ≈ 0.100566 J.
    assert!((t.hertz_energy_j(0.001, 0.1) - 0.4 * f * 0.001).abs() < 1e-12);
}

proptest! {
    #[test]
    fn depth_and_stress_counts_are_monotone(a in 0.0..0.03f64, b in 0.0..0.03f64, rc in 0.002..0.5f64) {
        let t = tissue();
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        prop_assert!(t.depth_count(lo, rc) <= t.depth_count(hi, rc));
        prop_assert!(t.stress_count(lo, rc) <= t.stress_count(hi, rc));
        prop_assert!(t.stress_count(lo, rc) >= t.depth_count(lo, rc));
        let l = linear_clamped();
        prop_assert!(l.stress_count(lo, rc) <= l.stress_count(hi, rc));
    }

    /// Per-layer δ* is continuous (no jump at the layer boundaries b1, b12, where c_e ≥ 1
    /// makes both sides meet) and non-decreasing, for any tissue and c_e ≥ 1: a step of h in
    /// δ moves δ* by at most c_e h.
    #[test]
    fn per_layer_effective_depth_is_continuous_and_non_decreasing(
        b in prop::array::uniform3(1e-4..0.02f64),
        c_e in 1.0..4.0f64,
        delta in 0.0..0.07f64,
        h in 0.0..1e-4f64,
    ) {
        let mut cfg = TissueConfig::default();
        for (layer, b) in cfg.layers.iter_mut().zip(b) {
            layer.thickness_m = b;
        }
        cfg.effective_depth_factor = c_e;
        let t = Tissue::new(&cfg);
        let (a, z) = (t.effective_depth_m(delta), t.effective_depth_m(delta + h));
        prop_assert!(z >= a, "δ*({}) = {z} < δ*({delta}) = {a}", delta + h);
        prop_assert!(z - a <= c_e * h * (1.0 + 1e-9) + 1e-15, "jump {} over h = {h}", z - a);
        prop_assert!(a <= b.iter().sum::<f64>() * (1.0 + 1e-12));
    }
}
