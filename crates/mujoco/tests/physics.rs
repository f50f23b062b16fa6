//! Physics checks of the safe wrapper against hand-computed values.

mod common;

use common::{data, load, mat3n_vec, Rng, CHAIN3};
use mujoco::{GeomType, ObjType};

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

#[test]
fn gravity_torque_after_step1_is_bit_identical_to_the_full_recomputation() {
    let model = load(CHAIN3);
    let mut d = data(&model);
    let (mut s1, mut s2) = (data(&model), data(&model));
    let nv = model.nv();
    let mut rng = Rng::new(5);
    for _ in 0..20 {
        for q in d.qpos_mut() {
            *q = 3.0 * rng.uniform() - 1.5;
        }
        for v in d.qvel_mut() {
            *v = 4.0 * rng.uniform() - 2.0;
        }
        d.step1().unwrap();
        let (mut g1, mut g2) = (vec![0.0; nv], vec![0.0; nv]);
        d.gravity_torque(&mut s1, &mut g1).unwrap();
        d.gravity_torque_after_step1(&mut s2, &mut g2).unwrap();
        assert!(
            g1.iter().any(|g| g.abs() > 1e-3),
            "a non-trivial pose: {g1:?}"
        );
        for (a, b) in g1.iter().zip(&g2) {
            assert_eq!(a.to_bits(), b.to_bits(), "{g1:?} vs {g2:?}");
        }
        d.step2().unwrap();
    }
    let other = load(CHAIN3);
    let mut foreign = data(&other);
    let mut g = vec![0.0; nv];
    assert!(
        d.gravity_torque_after_step1(&mut foreign, &mut g).is_err(),
        "scratch of another model"
    );
}
