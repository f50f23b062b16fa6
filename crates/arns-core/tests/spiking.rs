//! Spiking: ΔR / r_eff vs an explicit per-neuron FSM, Algorithm 1, ξ.

use arns_core::config::{SpikingConfig, TissueConfig};
use arns_core::spiking::reference::PerNeuronSim;
use arns_core::spiking::{ArnFsm, ArnState, DeltaRStack, Repetitiveness, SpikeEncoder};
use arns_core::tissue::Tissue;
use proptest::prelude::*;

#[test]
fn fsm_fires_every_other_step_and_idles_without_stimulus() {
    let mut n = ArnFsm::new(1, 1);
    // act: 1 1 1 1 0 0 1 → fire, rest, fire, rest, idle, idle, fire
    let out: Vec<bool> = [true, true, true, true, false, false, true]
        .iter()
        .map(|&a| n.step(a))
        .collect();
    assert_eq!(out, [true, false, true, false, false, false, true]);
    assert_eq!(n.state(), ArnState::Firing);
    // Firing cannot be interrupted: act = 0 after firing → Rest, then Idle.
    assert!(!n.step(false));
    assert_eq!(n.state(), ArnState::Rest);
    n.step(false);
    assert_eq!(n.state(), ArnState::Idle);
}

#[test]
fn algorithm1_releases_last_in_first() {
    let mut s = DeltaRStack::new(16);
    // Steps 0, 1, 2 push Δr = 1, 2, 3 with phases 0, 1, 0. Eq. (11): r_eff(0) = 1,
    // r_eff(1) = 2 (odd entries), r_eff(2) = 1 + 3 = 4 (even entries).
    assert_eq!(s.update(1.0, 0), 1.0);
    assert_eq!(s.update(3.0, 1), 2.0);
    assert_eq!(s.update(6.0, 2), 4.0);
    // Step 3: r drops to 2.5 → the last entry (3) goes first, then 0.5 of the middle one:
    // c = Δr_3 + Δr⁻ = 3 − 3.5 ≤ 0 → pop; c = 2 − 0.5 = 1.5 > 0 → Δr_2 = 1.5.
    assert_eq!(s.update(2.5, 3), 1.5);
    let e: Vec<(f64, u8)> = s.entries().collect();
    assert_eq!(e, vec![(1.0, 0), (1.5, 1)]);
    // The first entry (stimulated first) is untouched; a full release empties the stack.
    assert_eq!(s.update(0.0, 4), 0.0);
    assert!(s.is_empty());
}

#[test]
fn stack_capacity_merges_without_growing() {
    let mut s = DeltaRStack::new(2);
    for k in 0..10u64 {
        s.update((k + 1) as f64, k);
    }
    assert_eq!(s.len(), 2);
    assert_eq!(s.total(), 10.0);
    assert!(s.approximate_merges() > 0);
}

fn check_against_reference(rs: &[f64]) -> Result<(), TestCaseError> {
    let mut stack = DeltaRStack::new(1 << 16);
    let mut sim = PerNeuronSim::new();
    for (k, &r) in rs.iter().enumerate() {
        let a = stack.update(r, k as u64);
        let b = sim.step(r);
        prop_assert!(
            (a - b).abs() <= 1e-9 * (1.0 + r),
            "k={k} r={r}: stack {a} vs ref {b}"
        );
        prop_assert!(a >= 0.0 && a <= r + 1e-12);
    }
    Ok(())
}

fn to_counts(depths: &[f64]) -> Vec<f64> {
    let t = Tissue::new(&TissueConfig::default());
    depths.iter().map(|&d| t.depth_count(d, 0.1)).collect()
}

proptest! {
    #[test]
    fn r_eff_equals_per_neuron_fsm_on_monotone_traces(incs in prop::collection::vec(0.0..2e-4f64, 1..200)) {
        let mut d = 0.0;
        let depths: Vec<f64> = incs.iter().map(|i| { d += i; d }).collect();
        check_against_reference(&to_counts(&depths))?;
    }

    #[test]
    fn r_eff_equals_per_neuron_fsm_on_random_walks(steps in prop::collection::vec(-3e-4..3e-4f64, 1..250)) {
        let mut d = 0.0f64;
        let depths: Vec<f64> = steps.iter().map(|s| { d = (d + s).clamp(0.0, 0.02); d }).collect();
        check_against_reference(&to_counts(&depths))?;
    }

    #[test]
    fn r_eff_equals_per_neuron_fsm_on_arbitrary_jumps(
        depths in prop::collection::vec(prop_oneof![Just(0.0), 0.0..0.02f64], 1..150)
    ) {
        check_against_reference(&to_counts(&depths))?;
    }
}

#[test]
fn xi_grows_then_decays_with_linearly_growing_rate_and_stops_at_zero() {
    // a = 2 J⁻¹, ξ̇_r = 2 s⁻², T_s = 0.1 s.
    let mut x = Repetitiveness::new(2.0, 2.0, 0.1);
    // Rising with energy gain 0.5 J → ξ = 2·0.5 = 1.
    assert_eq!(x.step(true, 0.5), 1.0);
    // j-th non-rising step: ξ = 1 − ½·2·(0.1 j)² = 1 − 0.01 j²: 0.99, 0.96, 0.91.
    for (j, want) in [(1, 0.99), (2, 0.96), (3, 0.91)] {
        let v = x.step(false, 0.0);
        assert!((v - want).abs() < 1e-12, "j={j}: {v}");
    }
    // Decrements 0.01, 0.03, 0.05: the rate grows linearly.
    // Rising again restarts the decay clock: ξ = 0.91 + 2·0.25 = 1.41, then 1.41 − 0.01.
    assert!((x.step(true, 0.25) - 1.41).abs() < 1e-12);
    assert!((x.step(false, 0.0) - 1.40).abs() < 1e-12);
    // 1.41 − 0.01 j² ≤ 0 at j = 12 (1.41 − 1.44 < 0) → clamped at exactly 0, and stays.
    let mut v = 1.0;
    for _ in 2..=12 {
        v = x.step(false, 0.0);
    }
    assert_eq!(v, 0.0);
    assert_eq!(x.step(false, 0.0), 0.0);
}

#[test]
fn xi_grows_only_while_depth_rises() {
    let t = Tissue::new(&TissueConfig::default());
    let mut e = SpikeEncoder::new(&SpikingConfig::default(), 1e-3);
    let mut prev = 0.0;
    // Rise for 50 steps, hold for 50, fall for 50.
    for k in 0..150 {
        // Rises through k = 49 (δ = 0.98 mm), holds, then falls from k = 100.
        let d = if k < 100 {
            2e-5 * k.min(49) as f64
        } else {
            0.98e-3 - 2e-5 * (k - 99) as f64
        };
        let s = e.step(&t, d, 0.1);
        let xi = s.as_array()[3];
        if (1..50).contains(&k) {
            assert!(xi > prev, "k={k}");
        } else if k >= 50 {
            assert!(xi <= prev && xi >= 0.0, "k={k}");
        }
        prev = xi;
    }
}

#[test]
fn r_v_is_finite_difference_of_r() {
    let t = Tissue::new(&TissueConfig::default());
    let mut e = SpikeEncoder::new(&SpikingConfig::default(), 1e-3);
    e.step(&t, 0.001, 0.1);
    let s = e.step(&t, 0.002, 0.1);
    // r(2 mm) − r(1 mm) = π (7.92 − 1.99) over 1 ms.
    let want = std::f64::consts::PI * (7.92 - 1.99) / 1e-3;
    assert!((s.as_array()[2] - want).abs() < 1e-6 * want);
}
