//! τ_G(q) after `mj_step1` without MuJoCo calls: a literal port of MuJoCo 2.2.2's
//! `mj_rne(flg_acc = 0)` with q̇ = 0 on the step's own `cinert`/`cdof` (same operations, same
//! order, so the result is bit-identical to the full recomputation).

use super::*;

impl Data {
    /// Gravity torques τ_G(q) like [`Data::gravity_torque`] (N·m / N per dof, `nv` entries),
    /// computed directly from this data's position-dependent quantities: the com-frame body
    /// inertias `cinert` and dof motion axes `cdof` left by the last [`Data::step1`] /
    /// [`Data::forward`], with the model's `body_parentid`, `dof_bodyid`, `opt.gravity` and
    /// `opt.disableflags` (`mjDSBL_GRAVITY` gives all zeros). No MuJoCo call, no scratch
    /// `mjData`; `ws` holds the per-body forces and allocates nothing once sized for the
    /// model (see [`GravityWorkspace::new`]).
    ///
    /// It is MuJoCo 2.2.2's `mj_rne(flg_acc = 0)` with q̇ = 0 ported literally: world
    /// acceleration `cacc = (0, 0, 0, −gravity)` (`mju_scl3(·, gravity, −1)`), which every
    /// body inherits unchanged; `cfrc_i = mju_mulInertVec(cinert_i, cacc)`; backward pass
    /// `cfrc[parent] += cfrc[i]` for `i = nbody−1 … 1` with `parent ≠ 0`;
    /// `τ[dof] = mju_dot(cdof[dof], cfrc[dof_bodyid[dof]], 6)` — the same floating-point
    /// operations in the same order. The terms `mj_rne` adds that are exact zeros when
    /// q̇ = 0 (`cdof_dot·q̇` in `cacc`, the velocity-product term `cvel × (cinert·cvel)` in
    /// `cfrc`, with `cvel` = 0) are left out: adding a zero can only change the sign of a
    /// zero, and `mju_dot`'s `0 + a·b` start makes the result independent of zero signs. So
    /// for finite `cinert`/`cdof` the result is bit-identical to `mj_comVel` +
    /// `mj_rne(flg_acc = 0)` with q̇ = 0 on this step's own kinematics, and therefore to
    /// [`Data::gravity_torque`] whenever that recomputes the same kinematics: always for
    /// hinge/slide-only models without mocap bodies (like the LWR4+). With free/ball joints
    /// or mocap bodies, `step1` normalizes their quaternions in place and
    /// [`Data::gravity_torque`] normalizes them once more, which (`mju_normalize4` always
    /// divides by the norm) can move them by an ulp; the two then agree to rounding only.
    /// Checked by `crates/mujoco/tests/physics.rs` and over the finger-press scenario by
    /// `crates/harness/benches/loop.rs`. Bit-identity assumes a libmujoco built without
    /// floating-point contraction, as Debian's amd64 package is (x86-64 baseline, no FMA); a
    /// build that fuses `a*b + c*d` into FMAs (e.g. GCC's default on arm64) agrees to rounding
    /// only, and those two checks would then report it.
    ///
    /// **Precondition:** valid only right after [`Data::step1`] or [`Data::forward`] on the
    /// current `qpos` and mocap poses, before anything changes them (a later `qpos` write is
    /// not seen: the result is then τ_G of the pose `step1` saw). `qvel` is irrelevant.
    ///
    /// Errors: [`Error::BufferLength`] if `out.len() != nv`, [`Error::Poisoned`] if this data
    /// is poisoned (its `cinert`/`cdof` may be half-computed).
    pub fn gravity_torque_after_step1(
        &self,
        ws: &mut GravityWorkspace,
        out: &mut [f64],
    ) -> Result<(), Error> {
        if self.poisoned {
            return Err(Error::Poisoned);
        }
        let (nbody, nv) = (self.model.nbody(), self.model.nv());
        if out.len() != nv {
            return Err(Error::BufferLength {
                expected: nv,
                got: out.len(),
            });
        }
        // SAFETY: the model pointer is valid for as long as `self.model` (an Arc we hold);
        // models are only mutated through `&mut Model`, impossible while it is shared.
        let m = unsafe { &*self.model.as_ptr() };
        let d = self.raw();
        // SAFETY: mjModel arrays `body_parentid` (nbody ints) and `dof_bodyid` (nv ints) and
        // mjData arrays `cinert` (10·nbody) and `cdof` (6·nv mjtNum), sizes per mjmodel.h /
        // mjdata.h for the model this data was made for; they live as long as `self` and are
        // only written through `&mut self` / `&mut Model`.
        let (parent, dof_body, cinert, cdof) = unsafe {
            (
                view(m.body_parentid, nbody),
                view(m.dof_bodyid, nv),
                view(d.cinert, 10 * nbody),
                view(d.cdof, 6 * nv),
            )
        };

        // World acceleration = −gravity (mju_zero, then mju_scl3(cacc+3, gravity, −1)).
        // Every body's cacc is cacc_parent + cdof_dot·q̇ = the same vector (q̇ = 0).
        let mut cacc = [0.0; 6];
        // Literally `· −1` as in mju_scl3 (same bits as negation except a NaN's sign).
        #[allow(clippy::neg_multiply)]
        if m.opt.disableflags & sys::mjDSBL_GRAVITY as c_int == 0 {
            let g = m.opt.gravity;
            cacc[3] = g[0] * -1.0;
            cacc[4] = g[1] * -1.0;
            cacc[5] = g[2] * -1.0;
        }

        // Forward pass: cfrc_body = cinert·cacc (mju_mulInertVec); world cfrc = 0.
        ws.cfrc.resize(6 * nbody, 0.0);
        let cfrc = &mut ws.cfrc[..];
        if nbody == 0 {
            return Ok(());
        }
        cfrc[..6].fill(0.0);
        for (f, i) in cfrc[6..]
            .chunks_exact_mut(6)
            .zip(cinert[10..].chunks_exact(10))
        {
            mul_inert_vec(f, i, &cacc);
        }

        // Backward pass: accumulate children into parents (not into the world), mju_addTo.
        // MuJoCo orders bodies so that parent < child (the slicing panics otherwise).
        for i in (1..nbody).rev() {
            let p = to_usize(parent[i]);
            if p != 0 {
                let (before, from_i) = cfrc.split_at_mut(6 * i);
                let dst: &mut [f64; 6] = (&mut before[6 * p..6 * p + 6])
                    .try_into()
                    .expect("6-vector");
                let src: &[f64; 6] = from_i[..6].try_into().expect("6-vector");
                for (d, s) in dst.iter_mut().zip(src) {
                    *d += s;
                }
            }
        }

        // τ = cdof · cfrc_body(dof).
        for ((r, dof), &b) in out.iter_mut().zip(cdof.chunks_exact(6)).zip(dof_body) {
            let b = 6 * to_usize(b);
            *r = dot6(dof, &cfrc[b..b + 6]);
        }
        Ok(())
    }
}

/// Workspace of [`Data::gravity_torque_after_step1`]: the per-body spatial forces
/// (6·`nbody` doubles). Not tied to one model: a workspace of another size is resized on
/// first use (the only allocation); one made with [`GravityWorkspace::new`] for the model
/// never allocates.
#[derive(Debug, Clone, Default)]
pub struct GravityWorkspace {
    cfrc: Vec<f64>,
}

impl GravityWorkspace {
    /// A workspace sized for `model`.
    pub fn new(model: &Model) -> GravityWorkspace {
        GravityWorkspace {
            cfrc: vec![0.0; 6 * model.nbody()],
        }
    }
}

/// `mju_mulInertVec` of MuJoCo 2.2.2 (engine_util_spatial.c), term by term and in its order:
/// `res = cinert · v` for the 10-number com-frame inertia `i` and a motion vector `v`.
#[inline(always)]
fn mul_inert_vec(res: &mut [f64], i: &[f64], v: &[f64; 6]) {
    let (res, i): (&mut [f64; 6], &[f64; 10]) = (
        res.try_into().expect("6-vector"),
        i.try_into().expect("10-vector"),
    );
    res[0] = i[0] * v[0] + i[3] * v[1] + i[4] * v[2] - i[8] * v[4] + i[7] * v[5];
    res[1] = i[3] * v[0] + i[1] * v[1] + i[5] * v[2] + i[8] * v[3] - i[6] * v[5];
    res[2] = i[4] * v[0] + i[5] * v[1] + i[2] * v[2] - i[7] * v[3] + i[6] * v[4];
    res[3] = i[8] * v[1] - i[7] * v[2] + i[9] * v[3];
    res[4] = i[6] * v[2] - i[8] * v[0] + i[9] * v[4];
    res[5] = i[7] * v[0] - i[6] * v[1] + i[9] * v[5];
}

/// `mju_dot(a, b, 6)` of Debian's MuJoCo 2.2.2 (engine_util_blas.c, built without AVX): four
/// accumulators started at 0 for the first four products, reduced as (r0 + r2) + (r1 + r3),
/// then `res += a4·b4 + a5·b5`.
#[inline(always)]
fn dot6(a: &[f64], b: &[f64]) -> f64 {
    let (a, b): (&[f64; 6], &[f64; 6]) = (
        a.try_into().expect("6-vector"),
        b.try_into().expect("6-vector"),
    );
    let r0 = 0.0 + a[0] * b[0];
    let r1 = 0.0 + a[1] * b[1];
    let r2 = 0.0 + a[2] * b[2];
    let r3 = 0.0 + a[3] * b[3];
    let res = (r0 + r2) + (r1 + r3);
    res + (a[4] * b[4] + a[5] * b[5])
}
