//! Physics checks of the safe wrapper against hand-computed values.
// Tests of the FFI crate: they call raw MuJoCo functions to build reference values.
#![allow(unsafe_code)]

mod common;

use common::{data, load, mat3n_vec, Rng, CHAIN3};
use mujoco::{Data, GeomType, ObjType};

const G: f64 = 9.81;

/// 1 kg sphere, r = 5 cm, dropped from 10 cm onto a plane (geom 0).
const SPHERE_ON_PLANE: &str = r#"
<mujoco model="drop">
  <option timestep="0.002"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="ball" pos="0 0 0.1">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.05" mass="1.0"/>
    </body>
  </worldbody>
</mujoco>
"#;

#[test]
fn resting_sphere_normal_force_equals_weight_within_2_percent() {
    let model = load(SPHERE_ON_PLANE);
    let mut d = data(&model);
    let ball = model.name_to_id(ObjType::Body, "ball").unwrap();
    let mass = model.body_mass(ball);
    assert!((mass - 1.0).abs() < 1e-12, "mass {mass}");
    for _ in 0..1500 {
        d.step().unwrap();
    }
    d.forward().unwrap(); // contact forces consistent with the final state
    assert_eq!(d.ncon(), 1, "one sphere–plane contact at rest");
    let c = d.contact(0);
    let depth = c.depth_m();
    assert!(depth > 0.0 && depth < 2e-3, "depth {depth} m");
    assert!(c.efc_address.is_some());
    let weight = mass * G;
    let f = d.contact_force(0);
    assert!(
        (f[0] - weight).abs() / weight < 0.02,
        "normal {} vs m·g {weight}",
        f[0]
    );
    let (fw, _tw) = d.contact_force_world(0);
    assert!(
        (fw[2] - weight).abs() / weight < 0.02,
        "world z force {}",
        fw[2]
    );
    assert!(
        fw[0].abs() < 1e-3 * weight && fw[1].abs() < 1e-3 * weight,
        "{fw:?}"
    );
    // ball at rest
    assert!(d.qvel().iter().all(|v| v.abs() < 1e-3), "{:?}", d.qvel());
    assert_eq!(model.geom_type(0), GeomType::Plane);
    assert_eq!(model.geom_type(1), GeomType::Sphere);
}

#[test]
fn contact_normal_points_from_geom1_to_geom2() {
    // Two overlapping spheres; the fixed one is not necessarily geom1.
    let xml = r#"
<mujoco>
  <worldbody>
    <geom name="fixed" type="sphere" size="0.1" pos="0 0 0"/>
    <body pos="0.15 0.05 0.02">
      <freejoint/>
      <geom name="free" type="sphere" size="0.1" mass="1"/>
    </body>
    <geom name="floor" type="plane" size="1 1 0.1" pos="0 0 -0.5"/>
  </worldbody>
</mujoco>"#;
    let model = load(xml);
    let mut d = data(&model);
    d.forward().unwrap();
    assert_eq!(d.ncon(), 1);
    let c = d.contact(0);
    let centre = |g: usize| {
        let b = model.geom_body(g);
        let p = &d.xpos()[3 * b..3 * b + 3];
        let o = model.geom_pos(g);
        [p[0] + o[0], p[1] + o[1], p[2] + o[2]]
    };
    let (c1, c2) = (centre(c.geom1), centre(c.geom2));
    let n = c.normal();
    let dir = [c2[0] - c1[0], c2[1] - c1[1], c2[2] - c1[2]];
    let len = dir.iter().map(|x| x * x).sum::<f64>().sqrt();
    let cos = (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]) / len;
    assert!(cos > 0.999, "normal {n:?} vs geom1→geom2 {dir:?}");
    assert!(c.dist < 0.0 && (c.depth_m() - (0.2 - len)).abs() < 1e-9);
    // The repulsive force on geom2 points along +normal in world coordinates.
    let (fw, _) = d.contact_force_world(0);
    assert!(fw[0] * n[0] + fw[1] * n[1] + fw[2] * n[2] > 0.0, "{fw:?}");
    assert_eq!(c.body1, model.geom_body(c.geom1));
    assert_eq!(c.body2, model.geom_body(c.geom2));
}

#[test]
fn jacobian_times_qvel_matches_mujoco_body_velocity_and_finite_difference() {
    let model = load(CHAIN3);
    let mut d = data(&model);
    let nv = model.nv();
    let mut rng = Rng::new(7);
    for _trial in 0..5 {
        let q: Vec<f64> = (0..model.nq()).map(|_| 1.5 * rng.uniform()).collect();
        let qd: Vec<f64> = (0..nv).map(|_| 2.0 * rng.uniform()).collect();
        d.qpos_mut().copy_from_slice(&q);
        d.qvel_mut().copy_from_slice(&qd);
        d.forward().unwrap();
        let mut jacp = vec![0.0; 3 * nv];
        let mut jacr = vec![0.0; 3 * nv];
        for body in 1..model.nbody() {
            // At the centre of mass (mjOBJ_BODY) and at the frame origin (mjOBJ_XBODY).
            for (kind, points) in [(ObjType::Body, d.xipos()), (ObjType::XBody, d.xpos())] {
                let p = [points[3 * body], points[3 * body + 1], points[3 * body + 2]];
                d.jac(body, p, &mut jacp, Some(&mut jacr));
                let v = mat3n_vec(&jacp, &qd);
                let w = mat3n_vec(&jacr, &qd);
                let mj = d.object_velocity(kind, body, false);
                for k in 0..3 {
                    assert!(
                        (w[k] - mj[k]).abs() < 1e-10,
                        "{kind:?} {body} ω {w:?} vs {mj:?}"
                    );
                    assert!(
                        (v[k] - mj[3 + k]).abs() < 1e-10,
                        "{kind:?} {body} v {v:?} vs {mj:?}"
                    );
                }
                assert!(v.iter().chain(&w).any(|x| x.abs() > 1e-3) || body == 1);
            }
            // jac_body is the Jacobian of the body frame origin.
            let p = [
                d.xpos()[3 * body],
                d.xpos()[3 * body + 1],
                d.xpos()[3 * body + 2],
            ];
            d.jac(body, p, &mut jacp, None);
            let mut jb = vec![0.0; 3 * nv];
            d.jac_body(body, &mut jb, None);
            assert!(jb.iter().zip(&jacp).all(|(a, b)| (a - b).abs() < 1e-12));
        }
        // Finite difference of the tip site position (all joints are hinges: q̇ = dq/dt).
        let tip = model.name_to_id(ObjType::Site, "tip").unwrap();
        d.jac_site(tip, &mut jacp, None);
        let v_tip = mat3n_vec(&jacp, &qd);
        assert!(
            v_tip.iter().any(|x| x.abs() > 1e-3),
            "non-trivial tip velocity"
        );
        let site_pos = |d: &mut mujoco::Data, q: &[f64]| {
            d.qpos_mut().copy_from_slice(q);
            d.forward().unwrap();
            let s = &d.site_xpos()[3 * tip..3 * tip + 3];
            [s[0], s[1], s[2]]
        };
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + h * b).collect();
        let qm: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a - h * b).collect();
        let (pp, pm) = (site_pos(&mut d, &qp), site_pos(&mut d, &qm));
        for k in 0..3 {
            let fd = (pp[k] - pm[k]) / (2.0 * h);
            assert!(
                (fd - v_tip[k]).abs() < 1e-6,
                "tip v fd {fd} vs J·q̇ {}",
                v_tip[k]
            );
        }
    }
}

#[test]
fn mass_matrix_of_3_link_chain_is_symmetric_positive_definite() {
    let model = load(CHAIN3);
    let mut d = data(&model);
    let nv = model.nv();
    assert_eq!(nv, 3);
    let mut rng = Rng::new(11);
    for _ in 0..5 {
        for q in d.qpos_mut() {
            *q = 2.0 * rng.uniform();
        }
        d.forward().unwrap();
        let mut m = vec![0.0; nv * nv];
        d.full_mass_matrix(&mut m);
        for i in 0..nv {
            for j in 0..nv {
                assert!(
                    (m[i * nv + j] - m[j * nv + i]).abs() < 1e-12,
                    "asymmetric {m:?}"
                );
            }
        }
        // Cholesky by hand: every pivot must be strictly positive.
        let mut l = vec![0.0; nv * nv];
        for i in 0..nv {
            for j in 0..=i {
                let s: f64 = (0..j).map(|k| l[i * nv + k] * l[j * nv + k]).sum();
                if i == j {
                    let pivot = m[i * nv + i] - s;
                    assert!(pivot > 0.0, "Cholesky pivot {pivot} ≤ 0 in {m:?}");
                    l[i * nv + i] = pivot.sqrt();
                } else {
                    l[i * nv + j] = (m[i * nv + j] - s) / l[j * nv + j];
                }
            }
        }
        // Eigenvalues of the symmetric 3×3 by the closed form (trigonometric method).
        let eig = sym3_eigenvalues(&m);
        assert!(eig.iter().all(|&e| e > 0.0), "eigenvalues {eig:?}");
        let trace = m[0] + m[4] + m[8];
        assert!((eig.iter().sum::<f64>() - trace).abs() < 1e-9 * trace);
    }
}

/// Eigenvalues of a symmetric 3×3 matrix (row-major), Smith's trigonometric formula.
fn sym3_eigenvalues(a: &[f64]) -> [f64; 3] {
    let p1 = a[1] * a[1] + a[2] * a[2] + a[5] * a[5];
    let q = (a[0] + a[4] + a[8]) / 3.0;
    let p2 = (a[0] - q).powi(2) + (a[4] - q).powi(2) + (a[8] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p == 0.0 {
        return [a[0], a[4], a[8]];
    }
    let b: Vec<f64> = (0..9)
        .map(|k| (a[k] - if k % 4 == 0 { q } else { 0.0 }) / p)
        .collect();
    let det_b = b[0] * (b[4] * b[8] - b[5] * b[7]) - b[1] * (b[3] * b[8] - b[5] * b[6])
        + b[2] * (b[3] * b[7] - b[4] * b[6]);
    let phi = (det_b / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [e1, 3.0 * q - e1 - e3, e3]
}

#[test]
fn gravity_torque_of_pendulum_is_m_g_l_sin_theta() {
    // Point-ish mass m = 2 kg at l = 0.5 m below a hinge about +y; θ = 0 hangs down.
    // Rotating by θ about +y moves the mass to (−l sinθ, 0, −l cosθ); gravity's torque about
    // +y is then −m g l sinθ, so the *holding* torque τ_G (MuJoCo's bias sign) is
    // +m g l sinθ.
    let xml = r#"
<mujoco>
  <worldbody>
    <body name="pend">
      <joint name="hinge" type="hinge" axis="0 1 0"/>
      <geom type="sphere" size="0.005" pos="0 0 -0.5" mass="2"/>
    </body>
  </worldbody>
</mujoco>"#;
    let (m, l) = (2.0, 0.5);
    let model = load(xml);
    let mut d = data(&model);
    let mut scratch = data(&model);
    let mut tau = [0.0];
    for theta in [
        -2.5f64,
        -1.0,
        -0.3,
        0.0,
        0.4,
        std::f64::consts::FRAC_PI_2,
        2.0,
        3.0,
    ] {
        d.qpos_mut()[0] = theta;
        d.qvel_mut()[0] = 3.0; // must not leak into τ_G
        d.gravity_torque(&mut scratch, &mut tau).unwrap();
        let expected = m * G * l * theta.sin();
        assert!(
            (tau[0] - expected).abs() < 1e-9,
            "θ={theta}: {} vs {expected}",
            tau[0]
        );
        assert_eq!(d.qvel()[0], 3.0, "self is not modified");
    }
    // Errors instead of panics on misuse.
    let other = load(xml);
    let mut foreign = data(&other);
    assert_eq!(
        d.gravity_torque(&mut foreign, &mut tau),
        Err(mujoco::Error::ModelMismatch)
    );
    let mut wrong = [0.0; 2];
    assert!(matches!(
        d.gravity_torque(&mut scratch, &mut wrong),
        Err(mujoco::Error::BufferLength {
            expected: 1,
            got: 2
        })
    ));
}

/// A tree with every joint type (free, ball, hinge + slide on one body, hinge), welded
/// bodies with and without mass, a massless moving body, a mocap body and a second branch off
/// the world, under a gravity vector along no axis. `{flags}` is spliced into `<option>`.
const JOINT_TREE: &str = r#"
<mujoco model="joint_tree">
  <option timestep="0.002" gravity="1.3 -2.1 -9.4">{flags}</option>
  <worldbody>
    <body name="base" pos="0 0 1">
      <freejoint name="free"/>
      <geom type="box" size="0.1 0.08 0.05" mass="3"/>
      <body name="shoulder" pos="0.1 0 0.05">
        <joint name="ball" type="ball"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.3" size="0.03" mass="1.2"/>
        <body name="elbow" pos="0 0 0.3" euler="10 20 30">
          <joint name="hinge" type="hinge" axis="0.3 1 0.2"/>
          <joint name="slide" type="slide" axis="1 0 0.5"/>
          <geom type="capsule" fromto="0 0 0 0.25 0.02 0" size="0.025" mass="0.8"/>
          <body name="welded_tool" pos="0.25 0 0" euler="0 30 0">
            <geom type="sphere" size="0.03" pos="0.02 0.01 0" mass="0.2"/>
            <body name="welded_massless" pos="0.05 0 0">
              <site name="tip"/>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="arm2" pos="-0.5 0.2 0.5">
      <joint name="j2a" type="hinge" axis="1 0 0"/>
      <geom type="capsule" fromto="0 0 0 0 0.3 0" size="0.02" mass="0.5"/>
      <body name="arm2b" pos="0 0.3 0">
        <joint name="j2b" type="hinge" axis="0 0 1"/>
        <inertial pos="0.1 0 0" mass="0.3" diaginertia="0.001 0.002 0.003"/>
        <body name="arm2c" pos="0.2 0 0">
          <joint name="j2c" type="slide" axis="0 1 0"/>
          <inertial pos="0 0 0" mass="0.1" diaginertia="1e-4 1e-4 1e-4"/>
        </body>
      </body>
    </body>
    <body name="target" mocap="true" pos="0.3 0.3 0.3">
      <geom type="box" size="0.02 0.02 0.02" mass="0.1" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
"#;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Re-normalizes the free/ball quaternions in `qpos` (`mj_normalizeQuat`) and the mocap
/// quaternions (`mju_normalize4`) until their bits stop changing; false if that does not
/// happen within 8 rounds.
///
/// `step1` normalizes these quaternions in place and `Data::gravity_torque` normalizes its
/// copy of them again, and `mju_normalize4` always divides by the norm, so it is not
/// idempotent: unless the quaternions are a fixed point, the reference runs the kinematics on
/// a pose a rounding error away from the one `step1` used.
fn settle_quaternions(d: &mut Data) -> bool {
    let m = d.model().clone();
    for _ in 0..8 {
        let (q0, mq0) = (bits(d.qpos()), bits(d.mocap_quat()));
        // SAFETY: valid model; `qpos` has nq elements, as mj_normalizeQuat requires.
        unsafe { mujoco::sys::mj_normalizeQuat(m.as_ptr(), d.qpos_mut().as_mut_ptr()) };
        for q in d.mocap_quat_mut().chunks_exact_mut(4) {
            // SAFETY: a 4-element slice.
            unsafe { mujoco::sys::mju_normalize4(q.as_mut_ptr()) };
        }
        if bits(d.qpos()) == q0 && bits(d.mocap_quat()) == mq0 {
            return true;
        }
    }
    false
}

/// The previous implementation of `gravity_torque_after_step1`: `mj_comVel` + `mj_rne(0)`
/// on a scratch holding `d`'s own `cinert`/`cdof` and q̇ = 0 (no re-normalization).
fn rne_on_own_kinematics(d: &Data, scratch: &mut Data, out: &mut [f64]) {
    let (nbody, nv) = (d.model().nbody(), d.model().nv());
    assert_eq!(out.len(), nv);
    scratch.qvel_mut().fill(0.0);
    let m = d.model().as_ptr();
    let (src, dst) = (d.as_ptr(), scratch.as_mut_ptr());
    // SAFETY: both datas belong to the same model, so `cinert` holds 10·nbody and `cdof`
    // 6·nv doubles in each; distinct allocations; `out` has nv elements.
    unsafe {
        std::ptr::copy_nonoverlapping((*src).cinert, (*dst).cinert, 10 * nbody);
        std::ptr::copy_nonoverlapping((*src).cdof, (*dst).cdof, 6 * nv);
        mujoco::sys::mj_comVel(m, dst);
        mujoco::sys::mj_rne(m, dst, 0, out.as_mut_ptr());
    }
}

/// Counts of [`gravity_bits_agree`].
#[derive(Debug, Default)]
struct GravityCounts {
    /// Torques compared with `Data::gravity_torque`, and how many of them are exactly 0.
    vs_reference: usize,
    zeros: usize,
    /// Torques compared with `mj_comVel` + `mj_rne` on the step's own kinematics.
    vs_rne: usize,
    /// Poses whose quaternions did not settle (compared with `mj_rne` only).
    unsettled: usize,
}

/// Checks `gravity_torque_after_step1` bit for bit at `n` poses (qpos0, four with every
/// coordinate a multiple of π/2 — exact-zero torques — then random ones), right after
/// `step1` and after `forward`: against `mj_comVel` + `mj_rne(0)` on the step's own
/// kinematics at the raw pose, and against the reference `Data::gravity_torque` once the
/// quaternions are settled (see [`settle_quaternions`]). `quats` are the qpos addresses of
/// free/ball quaternions.
fn gravity_bits_agree(xml: &str, quats: &[usize], n: usize, seed: u64) -> GravityCounts {
    let model = load(xml);
    let mut d = data(&model);
    let (mut scratch, mut rne_scratch) = (data(&model), data(&model));
    let mut ws = mujoco::GravityWorkspace::new(&model);
    let nv = model.nv();
    let mut rng = Rng::new(seed);
    let mut c = GravityCounts::default();
    let (mut g1, mut g2, mut g3) = (vec![0.0; nv], vec![0.0; nv], vec![0.0; nv]);
    for k in 0..n {
        if k > 0 {
            for q in d.qpos_mut() {
                *q = if k < 5 {
                    std::f64::consts::FRAC_PI_2 * (rng.uniform() * 4.0).round()
                } else {
                    1.5 * rng.uniform()
                };
            }
            for &a in quats {
                let q = &mut d.qpos_mut()[a..a + 4];
                let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                if norm > 1e-9 {
                    q.iter_mut().for_each(|x| *x /= norm);
                } else {
                    q.copy_from_slice(&[1.0, 0.0, 0.0, 0.0]);
                }
            }
            for v in d.qvel_mut() {
                *v = 4.0 * rng.uniform(); // must not matter
            }
            for p in d.mocap_pos_mut() {
                *p = rng.uniform();
            }
            for q in d.mocap_quat_mut() {
                *q = rng.uniform();
            }
        }
        for settled in [false, true] {
            if settled && !settle_quaternions(&mut d) {
                c.unsettled += 1;
                continue;
            }
            for forward in [false, true] {
                if forward {
                    d.forward().unwrap();
                } else {
                    d.step1().unwrap();
                }
                g2.fill(f64::NAN);
                d.gravity_torque_after_step1(&mut ws, &mut g2).unwrap();
                rne_on_own_kinematics(&d, &mut rne_scratch, &mut g3);
                assert_eq!(
                    bits(&g3),
                    bits(&g2),
                    "pose {k}, forward {forward}: mj_rne {g3:?} vs {g2:?}"
                );
                c.vs_rne += nv;
                if settled {
                    d.gravity_torque(&mut scratch, &mut g1).unwrap();
                    assert_eq!(
                        bits(&g1),
                        bits(&g2),
                        "pose {k}, forward {forward}: reference {g1:?} vs {g2:?}\nqpos {:?}",
                        d.qpos()
                    );
                    c.vs_reference += nv;
                    c.zeros += g1.iter().filter(|g| **g == 0.0).count();
                }
            }
        }
    }
    c
}

#[test]
fn gravity_torque_after_step1_is_bit_identical_to_the_full_recomputation() {
    // Hinge chain: also along a simulated trajectory (step1 → compare → step2).
    let model = load(CHAIN3);
    let mut d = data(&model);
    let mut scratch = data(&model);
    let mut ws = mujoco::GravityWorkspace::new(&model);
    let nv = model.nv();
    let mut rng = Rng::new(5);
    for _ in 0..20 {
        for q in d.qpos_mut() {
            *q = 3.0 * rng.uniform() - 1.5;
        }
        for v in d.qvel_mut() {
            *v = 4.0 * rng.uniform() - 2.0;
        }
        for _ in 0..10 {
            d.step1().unwrap();
            let (mut g1, mut g2) = (vec![0.0; nv], vec![0.0; nv]);
            d.gravity_torque(&mut scratch, &mut g1).unwrap();
            d.gravity_torque_after_step1(&mut ws, &mut g2).unwrap();
            assert!(
                g1.iter().any(|g| g.abs() > 1e-3),
                "a non-trivial pose: {g1:?}"
            );
            for (a, b) in g1.iter().zip(&g2) {
                assert_eq!(a.to_bits(), b.to_bits(), "{g1:?} vs {g2:?}");
            }
            d.step2().unwrap();
        }
    }
    let c = gravity_bits_agree(CHAIN3, &[], 300, 7);
    eprintln!("chain3: {c:?}");
    assert_eq!((c.vs_reference, c.unsettled), (300 * 2 * 3, 0));

    // Free + ball + hinge/slide + welded + mocap bodies, non-axis gravity.
    let tree = JOINT_TREE.replace("{flags}", "");
    let quats = [3, 7]; // free-joint and ball-joint quaternions in qpos
    let c = gravity_bits_agree(&tree, &quats, 300, 11);
    eprintln!("joint tree: {c:?}");
    assert!(
        c.unsettled < 150 && c.vs_rne == (600 - c.unsettled) * 2 * 14,
        "most poses settle: {c:?}"
    );
    {
        let model = load(&tree);
        let mut d = data(&model);
        d.step1().unwrap();
        let mut g = vec![0.0; model.nv()];
        d.gravity_torque_after_step1(&mut mujoco::GravityWorkspace::new(&model), &mut g)
            .unwrap();
        assert!(g.iter().filter(|g| g.abs() > 1e-3).count() >= 6, "{g:?}");
    }

    // Gravity disabled (the gravity vector is set but must be ignored): all +0.
    let off = JOINT_TREE.replace("{flags}", r#"<flag gravity="disable"/>"#);
    let c = gravity_bits_agree(&off, &quats, 50, 13);
    eprintln!("gravity disabled: {c:?}");
    assert!(
        c.vs_reference > 0 && c.zeros == c.vs_reference,
        "all zero: {c:?}"
    );
    {
        let model = load(&off);
        let mut d = data(&model);
        d.step1().unwrap();
        let mut g = vec![1.0; model.nv()];
        d.gravity_torque_after_step1(&mut mujoco::GravityWorkspace::new(&model), &mut g)
            .unwrap();
        assert!(g.iter().all(|g| g.to_bits() == 0), "+0 everywhere: {g:?}");
    }

    // The workspace is not tied to a model: one of another size is resized and still right.
    let other = load(&tree);
    let mut ws_other = mujoco::GravityWorkspace::new(&other);
    d.step1().unwrap();
    let (mut g1, mut g2) = (vec![0.0; nv], vec![0.0; nv]);
    d.gravity_torque(&mut scratch, &mut g1).unwrap();
    d.gravity_torque_after_step1(&mut ws_other, &mut g2)
        .unwrap();
    assert_eq!(
        g1.iter().map(|g| g.to_bits()).collect::<Vec<_>>(),
        g2.iter().map(|g| g.to_bits()).collect::<Vec<_>>()
    );
    let mut wrong = vec![0.0; nv + 1];
    assert_eq!(
        d.gravity_torque_after_step1(&mut ws, &mut wrong),
        Err(mujoco::Error::BufferLength {
            expected: nv,
            got: nv + 1
        })
    );
}

/// A copy made mid-bounce (`try_clone`) and a copy written over an older state
/// (`copy_from`) both repeat the original's next 400 steps bit for bit, contacts included;
/// a Data of another Model is refused.
#[test]
fn copied_data_repeats_the_original_bit_for_bit() {
    let model = load(SPHERE_ON_PLANE);
    let mut d = data(&model);
    d.qvel_mut()[0] = 0.3; // slide while bouncing: tangential friction forces too
    for _ in 0..60 {
        d.step().unwrap();
    }
    let mut twin = d.try_clone().unwrap();
    let mut over = data(&model);
    over.step().unwrap();
    over.copy_from(&d).unwrap();
    assert_eq!(twin.time().to_bits(), d.time().to_bits());
    let mut contact_steps = 0;
    for _ in 0..400 {
        d.step().unwrap();
        twin.step().unwrap();
        over.step().unwrap();
        for other in [&twin, &over] {
            assert_eq!(bits(d.qpos()), bits(other.qpos()));
            assert_eq!(bits(d.qvel()), bits(other.qvel()));
            assert_eq!(d.ncon(), other.ncon());
            for i in 0..d.ncon() {
                assert_eq!(bits(&d.contact_force(i)), bits(&other.contact_force(i)));
            }
        }
        contact_steps += usize::from(d.ncon() > 0);
    }
    assert!(
        contact_steps > 100,
        "the ball must touch the floor ({contact_steps} steps)"
    );
    let other_model = load(SPHERE_ON_PLANE);
    let mut foreign = data(&other_model);
    assert_eq!(foreign.copy_from(&d), Err(mujoco::Error::ModelMismatch));
}
