//! The damping of Eq. (15): D(q) = A D_ξ K1 + K1 D_ξ A with A = √M(q), K1 = √K_d.

use nalgebra::{DMatrix, DVector};

use super::spd_sqrt::{self, SpdSqrt, SqrtStats};

/// The mass matrix was not symmetric positive definite (or the eigen-solver did not converge).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotSpd;

/// Damping matrix of Eq. (15): D = A D_ξ K1 + K1 D_ξ A = ζ (A K1 + K1 A), K1 = √K_d, written
/// into `out`, so D_ij = ζ A_ij (√K_i + √K_j).
///
/// D is always symmetric; it is positive definite when K_d ∝ I (the paper's choice,
/// D = 2ζ√k A) but not for every diagonal K_d (e.g. A = [[1, .9], [.9, 1]], K_d = diag(1, 1e4)).
/// This function checks positive definiteness with an allocation-free Cholesky (using `chol`
/// as n×n scratch) and, if it fails, falls back to D = 2ζ √(max K_d) A (SPD, at least as
/// damped as the stiffest joint). Returns `true` when the fallback was used.
pub fn damping_matrix(
    a: &DMatrix<f64>,
    k_d: &DVector<f64>,
    zeta: f64,
    out: &mut DMatrix<f64>,
    chol: &mut DMatrix<f64>,
) -> bool {
    let n = a.nrows();
    // K1 = √K_d, kept in the (otherwise unused) last column of `chol` until the test below.
    for i in 0..n {
        chol[(i, n - 1)] = k_d[i].sqrt();
    }
    for j in 0..n {
        let kj = chol[(j, n - 1)];
        for i in 0..n {
            out[(i, j)] = zeta * a[(i, j)] * (chol[(i, n - 1)] + kj);
        }
    }
    if cholesky_ok(out, chol) {
        return false;
    }
    let kmax = k_d.iter().fold(0.0_f64, |m, v| m.max(*v));
    let f = 2.0 * zeta * kmax.sqrt();
    for i in 0..n {
        for j in 0..n {
            out[(i, j)] = f * a[(i, j)];
        }
    }
    true
}

/// Allocation-free Cholesky test for positive definiteness.
fn cholesky_ok(m: &DMatrix<f64>, l: &mut DMatrix<f64>) -> bool {
    let n = m.nrows();
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let ljj = d.sqrt();
        l[(j, j)] = ljj;
        for i in (j + 1)..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / ljj;
        }
    }
    true
}

/// The damping torque of Eq. (15), τ_D = D(q) q̇ with D = ζ (A K1 + K1 A), A = √M, computed
/// without allocation. Shared by the pain controller and the baseline reflex.
///
/// When K_d ∝ I (all entries equal, the paper's choice and every shipped scenario's), D =
/// 2ζ√k A is SPD by construction and τ_D = 2ζ√k (A q̇) needs only A applied to q̇ (three
/// matrix–vector products in √M's basis). Otherwise D is formed and checked by
/// [`damping_matrix`] (with its SPD fallback, counted in [`DampingTorque::fallbacks`]).
#[derive(Debug, Clone)]
pub struct DampingTorque {
    sqrt: SpdSqrt,
    d: DMatrix<f64>,
    chol: DMatrix<f64>,
    fallbacks: u64,
}

impl DampingTorque {
    /// Workspace for n joints.
    pub fn new(n: usize) -> Self {
        DampingTorque {
            sqrt: SpdSqrt::new(n),
            d: DMatrix::zeros(n, n),
            chol: DMatrix::zeros(n, n),
            fallbacks: 0,
        }
    }

    /// Updates √M for `mass` (see [`SpdSqrt::compute`]).
    pub fn set_mass(&mut self, mass: &DMatrix<f64>) -> Result<(), NotSpd> {
        self.sqrt.compute(mass)
    }

    /// Checks that `mass` is a valid SPD matrix (the checks of [`SpdSqrt::compute`], then a
    /// Cholesky factorisation) without computing √M: for steps that need no damping law.
    pub fn check_mass(&mut self, mass: &DMatrix<f64>) -> Result<(), NotSpd> {
        if mass.nrows() != self.chol.nrows() {
            return Err(NotSpd);
        }
        spd_sqrt::validate(mass)?;
        if cholesky_ok(mass, &mut self.chol) {
            Ok(())
        } else {
            Err(NotSpd)
        }
    }

    /// out = D(q) q̇ for the M of the last successful [`DampingTorque::set_mass`], stiffness
    /// diagonal `k_d` (≥ 0) and damping ratio `zeta`. `k_d`, `qdot` and `out` have n entries.
    pub fn torque(&mut self, k_d: &DVector<f64>, zeta: f64, qdot: &[f64], out: &mut [f64]) {
        let n = k_d.len();
        let k0 = k_d[0];
        if k_d.iter().all(|k| *k == k0) {
            self.sqrt.apply(qdot, out);
            let f = zeta * (k0.sqrt() + k0.sqrt());
            for o in out.iter_mut() {
                *o *= f;
            }
            return;
        }
        if damping_matrix(self.sqrt.sqrt(), k_d, zeta, &mut self.d, &mut self.chol) {
            self.fallbacks += 1;
        }
        for (i, o) in out.iter_mut().enumerate().take(n) {
            let mut acc = 0.0;
            for (j, qd) in qdot.iter().enumerate().take(n) {
                acc += self.d[(i, j)] * qd;
            }
            *o = acc;
        }
    }

    /// √M of the last successful [`DampingTorque::set_mass`] (a copy; for inspection).
    pub fn mass_sqrt(&self) -> DMatrix<f64> {
        self.sqrt.to_matrix()
    }

    /// Steps where D was not PD and the SPD fallback was used.
    pub fn fallbacks(&self) -> u64 {
        self.fallbacks
    }

    /// Work counters of the square root.
    pub fn sqrt_stats(&self) -> SqrtStats {
        self.sqrt.stats()
    }
}
