//! √M (Newton in a kept eigenbasis, Jacobi refresh) against a fresh eigen-decomposition, and
//! the damping torque of Eq. (15) that uses it.

use arns_core::control::{damping_matrix, DampingTorque, SpdSqrt};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

/// √M from nalgebra's symmetric eigen-decomposition: the reference.
fn reference_sqrt(m: &DMatrix<f64>) -> DMatrix<f64> {
    let e = m.clone().symmetric_eigen();
    let s = DMatrix::from_diagonal(&e.eigenvalues.map(f64::sqrt));
    &e.eigenvectors * s * e.eigenvectors.transpose()
}

/// M(t) = B(t)ᵀ B(t) + c I with B(t) = B₀ + t B₁: smooth in t like M(q(t)) of a moving arm.
fn moving(n: usize, b0: &[f64], b1: &[f64], c: f64, t: f64) -> DMatrix<f64> {
    let b = DMatrix::from_fn(n, n, |i, j| b0[i * n + j] + t * b1[i * n + j]);
    &b.transpose() * &b + DMatrix::identity(n, n) * c
}

fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.abs().max()
}

/// ‖A − A_ref‖_max / ‖A_ref‖_max, ‖A² − M‖_max / ‖M‖_max and the asymmetry of A.
fn errors(s: &SpdSqrt, m: &DMatrix<f64>) -> (f64, f64, f64) {
    let a = s.to_matrix();
    let r = reference_sqrt(m);
    (
        max_abs(&(&a - &r)) / max_abs(&r),
        max_abs(&(&a * &a - m)) / max_abs(m),
        max_abs(&(&a - a.transpose())),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Along a trajectory with per-step changes from 1e-9 to 1e-2 (relative) the square root
    /// agrees with a fresh eigen-decomposition at every step, whichever path (Newton only,
    /// Newton iterations, Jacobi refresh) was taken.
    #[test]
    fn sqrt_tracks_a_moving_mass_matrix(
        n in 1usize..8,
        b0 in prop::collection::vec(-1.0..1.0f64, 49),
        b1 in prop::collection::vec(-1.0..1.0f64, 49),
        c in 0.05..1.0f64,
        steps in prop::collection::vec(prop_oneof![1e-9..1e-6f64, 1e-6..1e-4f64, 1e-4..1e-2f64], 1..60),
    ) {
        let mut s = SpdSqrt::new(n);
        let mut t = 0.0;
        for dt in steps {
            t += dt;
            let m = moving(n, &b0, &b1, c, t);
            s.compute(&m).unwrap();
            let (e_ref, e_sq, asym) = errors(&s, &m);
            // Newton stops once its correction is below 1e-14·√λ_max, which leaves A within
            // ≈ 1e-13 of the reference typically and up to ≈ 2e-11 in rare trajectories (seen:
            // 1.9e-11 at κ = 14.8); nalgebra's reference itself is good to a few κ ε. 1e-10 is
            // that worst case with a margin; a wrong Newton step or a stale basis is off by
            // orders of magnitude more.
            let e = m.clone().symmetric_eigen().eigenvalues;
            let kappa = e.max() / e.min();
            let bound = 1e-10;
            prop_assert!(e_ref < bound, "vs reference {e_ref:e} (bound {bound:e}, κ {kappa:.1}) at t = {t}");
            prop_assert!(e_sq < 1e-12, "A² − M {e_sq:e} at t = {t}");
            prop_assert!(asym == 0.0, "asymmetric {asym:e}");
        }
    }

    /// Uniform K_d: τ_D = 2ζ√k A q̇ equals D q̇ with D from `damping_matrix` (to rounding);
    /// per-joint K_d: exactly D q̇.
    #[test]
    fn damping_torque_equals_d_times_qdot(
        n in 1usize..8,
        b0 in prop::collection::vec(-1.0..1.0f64, 49),
        qd in prop::collection::vec(-2.0..2.0f64, 7),
        k in 1.0..5000.0f64,
        ks in prop::collection::vec(1.0..5000.0f64, 7),
        uniform in any::<bool>(),
    ) {
        let m = moving(n, &b0, &b0, 0.1, 0.0);
        let zeta = std::f64::consts::FRAC_1_SQRT_2;
        let kd = DVector::from_fn(n, |j, _| if uniform { k } else { ks[j] });
        // One joint, or equal draws, is K_d ∝ I too.
        let uniform = kd.iter().all(|v| *v == kd[0]);
        let qdot = &qd[..n];
        let mut dt = DampingTorque::new(n);
        dt.set_mass(&m).unwrap();
        let mut tau = vec![0.0; n];
        dt.torque(&kd, zeta, qdot, &mut tau);
        // Independent reference: D of Eq. (15) from nalgebra's √M.
        let a = reference_sqrt(&m);
        let (mut d, mut w) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let fallback = damping_matrix(&a, &kd, zeta, &mut d, &mut w);
        // (A borderline Cholesky test may decide differently on the two roots: skip those.)
        prop_assume!(dt.fallbacks() == u64::from(fallback && !uniform));
        let want = &d * DVector::from_column_slice(qdot);
        let scale = max_abs(&d) * qdot.iter().fold(0.0_f64, |x, v| x.max(v.abs()));
        for i in 0..n {
            prop_assert!((tau[i] - want[i]).abs() <= 1e-11 * scale.max(1e-300), "{} vs {}", tau[i], want[i]);
        }
        // The non-uniform path is exactly D q̇ with D from damping_matrix on our own √M.
        if !uniform {
            let (mut d2, mut w2) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
            damping_matrix(&dt.mass_sqrt(), &kd, zeta, &mut d2, &mut w2);
            let want2 = &d2 * DVector::from_column_slice(qdot);
            for i in 0..n {
                prop_assert_eq!(tau[i], want2[i]);
            }
        }
    }
}

/// The 2×2 hand computation: M = [[5, 4], [4, 5]] has eigenvalues 9 and 1 with vectors
/// (1, ±1)/√2, so √M = ½[[3 + 1, 3 − 1], [3 − 1, 3 + 1]] = [[2, 1], [1, 2]].
#[test]
fn two_by_two_by_hand() {
    let mut s = SpdSqrt::new(2);
    s.compute(&DMatrix::from_row_slice(2, 2, &[5.0, 4.0, 4.0, 5.0]))
        .unwrap();
    let a = s.to_matrix();
    for (i, want) in [2.0, 1.0, 1.0, 2.0].iter().enumerate() {
        assert!((a[(i / 2, i % 2)] - want).abs() < 1e-14, "{a}");
    }
    // A applied to (1, 2): (2 + 2, 1 + 4) = (4, 5).
    let mut y = [0.0; 2];
    s.apply(&[1.0, 2.0], &mut y);
    assert!(
        (y[0] - 4.0).abs() < 1e-14 && (y[1] - 5.0).abs() < 1e-14,
        "{y:?}"
    );
}

/// Along a slow trajectory (relative changes ≈ 1e-7 per step, as the LWR4+ at rest or moving
/// slowly) the basis is refreshed once at the start and then only rarely; Newton does the rest.
#[test]
fn slow_motion_needs_few_refreshes() {
    let n = 7;
    let b0: Vec<f64> = (0..49)
        .map(|k| ((k * 7 + 3) % 11) as f64 * 0.1 - 0.5)
        .collect();
    let b1: Vec<f64> = (0..49)
        .map(|k| ((k * 5 + 1) % 13) as f64 * 0.05 - 0.3)
        .collect();
    let mut s = SpdSqrt::new(n);
    for k in 0..2000 {
        let m = moving(n, &b0, &b1, 0.1, 1e-7 * k as f64);
        s.compute(&m).unwrap();
    }
    let st = s.stats();
    assert_eq!(st.solves, 2000);
    assert!(st.refreshes <= 3, "{st:?}");
    let m = moving(n, &b0, &b1, 0.1, 1e-7 * 1999.0);
    let (e_ref, e_sq, _) = errors(&s, &m);
    assert!(e_ref < 1e-12 && e_sq < 1e-13, "{e_ref:e} {e_sq:e}");
}

/// Repeated and clustered eigenvalues (where eigenvector updates would divide by gaps):
/// Newton's denominators are d_i + d_j, so this is no harder.
#[test]
fn clustered_eigenvalues() {
    let n = 7;
    let q = {
        let b = DMatrix::from_fn(n, n, |i, j| ((i * 3 + j * 5) % 7) as f64 - 3.0);
        (b + DMatrix::identity(n, n) * 10.0).qr().q()
    };
    let mut s = SpdSqrt::new(n);
    for k in 0..50 {
        let eps = 1e-12 * k as f64;
        let l = DVector::from_row_slice(&[1.0, 1.0 + eps, 1.0, 4.0, 4.0 - eps, 9.0, 9.0]);
        let m = &q * DMatrix::from_diagonal(&l) * q.transpose();
        let m = (&m + m.transpose()) * 0.5;
        s.compute(&m).unwrap();
        let (e_ref, e_sq, _) = errors(&s, &m);
        assert!(
            e_ref < 1e-13 && e_sq < 1e-13,
            "step {k}: {e_ref:e} {e_sq:e}"
        );
    }
    // A multiple of the identity: √(c I) = √c I.
    let mut s = SpdSqrt::new(n);
    s.compute(&(DMatrix::identity(n, n) * 4.0)).unwrap();
    assert!(max_abs(&(s.to_matrix() - DMatrix::identity(n, n) * 2.0)) < 1e-15);
}

/// An indefinite, singular, non-finite or asymmetric M is rejected, also after a warm basis
/// exists, and the next valid M is solved correctly.
#[test]
fn rejects_non_spd_and_recovers() {
    let n = 3;
    let good = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
    let mut s = SpdSqrt::new(n);
    s.compute(&good).unwrap();
    let indefinite = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, -3.0, 0.2, 0.5, 0.2, 2.0]);
    assert!(s.compute(&indefinite).is_err());
    // Positive diagonal, negative eigenvalue (eigenvalues 3, −1, 1).
    let hidden = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    assert!(s.compute(&hidden).is_err());
    let singular = DMatrix::from_row_slice(3, 3, &[1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    assert!(s.compute(&singular).is_err());
    let mut nan = good.clone();
    nan[(1, 1)] = f64::NAN;
    assert!(s.compute(&nan).is_err());
    let mut asym = good.clone();
    asym[(0, 1)] += 1e-3;
    assert!(s.compute(&asym).is_err());
    assert!(s.compute(&DMatrix::zeros(3, 3)).is_err());
    assert!(s.compute(&DMatrix::identity(2, 2)).is_err());
    s.compute(&good).unwrap();
    let (e_ref, e_sq, _) = errors(&s, &good);
    assert!(e_ref < 1e-14 && e_sq < 1e-14, "{e_ref:e} {e_sq:e}");
}

/// n > 8 runs in a kernel padded with I (capacities 16, 32, 64): the padding must not show,
/// also when M's scale is far from the padding's 1 (eigenvalues ≈ 1e-4 and 1e4 here).
#[test]
fn padded_capacities_are_invisible() {
    for n in [9, 12, 16, 17, 33, 64] {
        for scale in [1e-4, 1.0, 1e4] {
            let b0: Vec<f64> = (0..n * n)
                .map(|k| ((k * 7 + 3) % 11) as f64 * 0.1 - 0.5)
                .collect();
            let b1: Vec<f64> = (0..n * n)
                .map(|k| ((k * 5 + 1) % 13) as f64 * 0.05 - 0.3)
                .collect();
            let mut s = SpdSqrt::new(n);
            for k in 0..20 {
                let m = moving(n, &b0, &b1, 0.5, 1e-5 * k as f64) * scale;
                s.compute(&m).unwrap();
                let (e_ref, e_sq, asym) = errors(&s, &m);
                assert!(
                    e_ref < 1e-11 && e_sq < 1e-12 && asym == 0.0,
                    "n {n}, scale {scale}, step {k}: {e_ref:e} {e_sq:e} {asym:e}"
                );
            }
            assert!(s.stats().refreshes < 20, "n {n}: {:?}", s.stats());
        }
    }
    // Beyond the largest kernel every M is rejected (ArnsConfig::validate refuses n > 64).
    let mut s = SpdSqrt::new(65);
    assert!(s.compute(&DMatrix::identity(65, 65)).is_err());
}

/// M = Q diag(λ) Qᵀ, Q orthogonal from a seeded random matrix, λ from 1 to `kappa`.
fn conditioned(n: usize, kappa: f64, seed: &mut u64) -> DMatrix<f64> {
    let mut rnd = || {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let q = DMatrix::from_fn(n, n, |_, _| rnd()).qr().q();
    let l = DVector::from_fn(n, |i, _| kappa.powf(i as f64 / (n - 1) as f64));
    let m = &q * DMatrix::from_diagonal(&l) * q.transpose();
    (&m + m.transpose()) * 0.5
}

/// Valid but very ill-conditioned mass matrices (κ up to 5e13, beyond what Newton's refresh
/// test tolerates from κ ≈ 1e12 on) are still accepted, through the full diagonalisation,
/// and square back.
#[test]
fn ill_conditioned_mass_matrices_are_accepted() {
    let n = 7;
    let mut seed = 12345;
    for kappa in [1e4, 1e8, 1e11, 1e12, 1e13, 5e13] {
        let mut full = 0;
        for k in 0..100 {
            let m = conditioned(n, kappa, &mut seed);
            let mut s = SpdSqrt::new(n);
            s.compute(&m)
                .unwrap_or_else(|_| panic!("κ {kappa:e}, matrix {k}: rejected"));
            full += s.stats().full_diagonalisations;
            let a = s.to_matrix();
            let e_sq = max_abs(&(&a * &a - &m)) / max_abs(&m);
            assert!(e_sq < 1e-12, "κ {kappa:e}, matrix {k}: A² − M {e_sq:e}");
            assert!(max_abs(&(&a - a.transpose())) == 0.0);
            let eig = a.clone().symmetric_eigen();
            assert!(eig.eigenvalues.min() > 0.0, "κ {kappa:e}: A not PD");
        }
        if kappa >= 1e13 {
            assert!(full > 0, "κ {kappa:e}: the fallback was not exercised");
        }
        if kappa <= 1e8 {
            assert_eq!(full, 0, "κ {kappa:e}: needless full diagonalisations");
        }
    }
}

/// After a rejected M the square root reads NaN (not a stale or half-computed one), also
/// before any compute, until the next success.
#[test]
fn after_a_rejection_the_root_is_nan_until_the_next_success() {
    let good = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
    let mut s = SpdSqrt::new(3);
    let mut y = [0.0; 3];
    s.apply(&[1.0, 2.0, 3.0], &mut y);
    assert!(y.iter().all(|v| v.is_nan()), "before any compute: {y:?}");
    assert!(s.sqrt().iter().all(|v| v.is_nan()));
    s.compute(&good).unwrap();
    s.apply(&[1.0, 2.0, 3.0], &mut y);
    assert!(y.iter().all(|v| v.is_finite()));
    let hidden = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    assert!(s.compute(&hidden).is_err());
    s.apply(&[1.0, 2.0, 3.0], &mut y);
    assert!(y.iter().all(|v| v.is_nan()), "after a rejection: {y:?}");
    assert!(s.to_matrix().iter().all(|v| v.is_nan()));
    s.compute(&good).unwrap();
    let (e_ref, e_sq, _) = errors(&s, &good);
    assert!(e_ref < 1e-14 && e_sq < 1e-14, "{e_ref:e} {e_sq:e}");
}
