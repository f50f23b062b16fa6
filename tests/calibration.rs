//! Contact calibration (docs/calibration.md): MuJoCo's soft contact tuned to Hertz.
//! 1. The paper's 1-DoF impact (Sec. IV-A; E = 50 MPa, ν = 0.25 on both shells): peak
//!    penetration and peak normal force within 15 % of the Hertz impact solution, contact
//!    duration within 25 %, at v_c = 0.4 and 0.5 m/s (robot free and at rest).
//! 2. The fingertip tissue: static presses by the human finger's pad (sphere r 8 mm) at 1,
//!    3, 10 and 30 N, arm held rigidly at home, give a penetration within 15 % of the
//!    fingertip's Hertz law, never through the 4.5 mm tissue.
//! 3. The impactor (0.2 kg ball, explicit `<pair>`): strikes at 0.5 and 1 m/s reach a peak
//!    penetration within 15 % of the Hertz impact of a rigid ball on the tissue.

use std::path::Path;
use std::sync::Arc;

use mujoco::{Data, Model, ObjType};

fn load(rel: &str) -> Arc<Model> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(rel);
    Arc::new(Model::from_xml_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// Hertz: E* = E / (2 (1 − ν²)) for two equal materials, F = (4/3) E* √R δ^{3/2}.
fn e_star(e: f64, nu: f64) -> f64 {
    e / (2.0 * (1.0 - nu * nu))
}

struct Impact {
    depth_m: f64,
    force_n: f64,
    duration_s: f64,
}

/// Hertz impact of reduced mass `m` at relative speed `v`: δ_max, F_max, duration ≈ 2.94 δ/v.
fn hertz_impact(es: f64, r: f64, m: f64, v: f64) -> Impact {
    let depth = (15.0 * m * v * v / (16.0 * es * r.sqrt())).powf(0.4);
    Impact {
        depth_m: depth,
        force_n: 4.0 / 3.0 * es * r.sqrt() * depth.powf(1.5),
        duration_s: 2.94 * depth / v,
    }
}

fn simulate_one_dof_impact(v: f64) -> Impact {
    let m = load("one_dof.xml");
    let mut d = Data::new(m.clone()).unwrap();
    let obj = m.jnt_qposadr(m.name_to_id(ObjType::Joint, "object_slider").unwrap());
    // shells 0.05 m apart at q = 0: start 10 µm before contact, object moving at −v
    d.qpos_mut()[obj] = -0.05 + 1e-5;
    d.qvel_mut()[obj] = -v;
    let dt = m.timestep();
    let (mut depth, mut force, mut t0, mut t1) = (0.0_f64, 0.0_f64, None, 0.0);
    for _ in 0..2000 {
        d.step().unwrap(); // robot free (ctrl = 0): the 5000 N/m task spring is negligible here
        if d.ncon() == 0 {
            if t0.is_some() {
                break;
            }
            continue;
        }
        let c = d.contact(0);
        depth = depth.max(c.depth_m());
        force = force.max(d.contact_force(0)[0]);
        if c.depth_m() > 0.0 {
            t0.get_or_insert(d.time() - dt);
            t1 = d.time();
        }
    }
    Impact {
        depth_m: depth,
        force_n: force,
        duration_s: t1 - t0.expect("contact happened"),
    }
}

#[test]
fn one_dof_impacts_match_hertz_at_0_4_and_0_5_m_per_s() {
    let es = e_star(50e6, 0.25);
    let r = 0.1 * 0.1 / 0.2;
    let m_red = 4.5 * 4.5 / 9.0;
    for v in [0.4, 0.5] {
        let a = hertz_impact(es, r, m_red, v);
        let s = simulate_one_dof_impact(v);
        let err = |x: f64, y: f64| (x / y - 1.0).abs();
        assert!(
            err(s.depth_m, a.depth_m) < 0.15,
            "v {v}: depth {} vs Hertz {}",
            s.depth_m,
            a.depth_m
        );
        assert!(
            err(s.force_n, a.force_n) < 0.15,
            "v {v}: force {} vs Hertz {}",
            s.force_n,
            a.force_n
        );
        assert!(
            err(s.duration_s, a.duration_s) < 0.25,
            "v {v}: duration {} vs Hertz {}",
            s.duration_s,
            a.duration_s
        );
    }
    // sanity of the analytic side (the issue's check values)
    let a = hertz_impact(es, r, m_red, 0.4);
    assert!((a.depth_m - 1.26e-3).abs() < 0.01e-3 && (a.force_n - 356.0).abs() < 2.0);
}

/// Fingertip tissue (docs/calibration.md): E, ν, layers (m).
const TISSUE_E_PA: f64 = 2.5e6;
const TISSUE_NU: f64 = 0.45;
const TISSUE_LAYERS_M: [f64; 3] = [0.0005, 0.0010, 0.0030];
const FINGERTIP_RADIUS_M: f64 = 0.0075;
const HUMAN_FINGER_RADIUS_M: f64 = 0.008;

/// Fingertip tip at home (models/README.md), world x, m; the pressing surfaces' radii.
const TIP_X_AT_HOME: f64 = -0.68708;
const TIP_Z_AT_HOME: f64 = 0.72463;

fn tissue_hertz_depth(f: f64) -> f64 {
    let es = e_star(TISSUE_E_PA, TISSUE_NU);
    let r =
        FINGERTIP_RADIUS_M * HUMAN_FINGER_RADIUS_M / (FINGERTIP_RADIUS_M + HUMAN_FINGER_RADIUS_M);
    (3.0 * f / (4.0 * es * r.sqrt())).powf(2.0 / 3.0)
}

/// Static (depth, force) pairs of a press by the finger mocap along +x into the fingertip
/// tip, the arm held RIGIDLY at home: before every step q = q_home and q̇ = 0, and the joint
/// torques are driven to exact static balance, τ ← τ − M(q) q̈ (starting from τ_G). The
/// iteration converges to q̈ = 0, i.e. MuJoCo's static contact law f = a_ref / R, which is
/// what any controller that holds the arm still sees (docs/calibration.md §2). The finger
/// advances 0.05 mm per level and each level is iterated 60 steps (|q̈| ends < 1e-9).
fn fingertip_press_curve(max_force_n: f64) -> Vec<(f64, f64)> {
    let m = load("scene_touch.xml");
    let mut d = Data::new(m.clone()).unwrap();
    d.reset_to_keyframe(m.name_to_id(ObjType::Key, "home").unwrap())
        .unwrap();
    let tip = m.name_to_id(ObjType::Geom, "fingertip").unwrap();
    let k = m
        .body_mocap(m.name_to_id(ObjType::Body, "finger").unwrap())
        .unwrap();
    let (nq, nv) = (m.nq(), m.nv());
    let q0: Vec<f64> = d.qpos().to_vec();
    d.forward().unwrap();
    let bias: Vec<f64> = d.qfrc_bias()[..7].to_vec();
    d.ctrl_mut()[..7].copy_from_slice(&bias);
    let mut mass = vec![0.0; nv * nv];
    // finger collision sphere (r 8 mm, 20 mm ahead of the mocap centre) just touching
    let x_touch = TIP_X_AT_HOME - HUMAN_FINGER_RADIUS_M - 0.020;
    let mut curve = Vec::new();
    for level in 0..120 {
        let x = x_touch - 0.0002 + 5e-5 * level as f64;
        d.mocap_pos_mut()[3 * k..3 * k + 3].copy_from_slice(&[x, 0.0, TIP_Z_AT_HOME]);
        for _ in 0..60 {
            d.qpos_mut()[..nq].copy_from_slice(&q0);
            d.qvel_mut().iter_mut().for_each(|v| *v = 0.0);
            d.step1().unwrap();
            d.step2().unwrap();
            d.full_mass_matrix(&mut mass);
            let qacc = d.qacc().to_vec();
            for i in 0..7 {
                let mq: f64 = (0..nv).map(|j| mass[i * nv + j] * qacc[j]).sum();
                d.ctrl_mut()[i] -= mq;
            }
        }
        d.qpos_mut()[..nq].copy_from_slice(&q0);
        d.qvel_mut().iter_mut().for_each(|v| *v = 0.0);
        d.forward().unwrap();
        let residual = d.qacc()[..7].iter().fold(0.0_f64, |a, q| a.max(q.abs()));
        let (mut depth, mut force, mut n) = (0.0_f64, 0.0, 0);
        for (i, c) in d.contacts().enumerate() {
            if c.geom1 == tip || c.geom2 == tip {
                depth = depth.max(c.depth_m());
                force += d.contact_force(i)[0];
                n += 1;
            }
        }
        assert!(
            n <= 1,
            "level {level}: {n} fingertip contacts (one expected)"
        );
        if depth > 0.0 {
            assert!(
                residual < 1e-6,
                "level {level}: arm not in static balance, |qacc| {residual}"
            );
            curve.push((depth, force));
        }
        if force > max_force_n {
            break;
        }
    }
    curve
}

fn depth_at(curve: &[(f64, f64)], f: f64) -> Option<f64> {
    curve
        .windows(2)
        .find(|w| w[0].1 < f && w[1].1 >= f)
        .map(|w| {
            let a = (f - w[0].1) / (w[1].1 - w[0].1);
            w[0].0 + a * (w[1].0 - w[0].0)
        })
}

#[test]
fn fingertip_presses_follow_its_hertz_law_and_stay_inside_the_tissue() {
    let total: f64 = TISSUE_LAYERS_M.iter().sum();
    assert!(total < FINGERTIP_RADIUS_M);
    // the issue's check values of the analytic side (mm)
    for (f, want) in [(1.0, 0.39), (10.0, 1.81), (30.0, 3.76)] {
        assert!(
            (tissue_hertz_depth(f) * 1e3 - want).abs() < 0.01,
            "Hertz depth at {f} N"
        );
    }
    let curve = fingertip_press_curve(31.0);
    assert!(
        curve.windows(2).all(|w| w[1].1 > w[0].1),
        "force not increasing with depth: {curve:?}"
    );
    for f in [1.0, 3.0, 10.0, 30.0] {
        let depth =
            depth_at(&curve, f).unwrap_or_else(|| panic!("press never reached {f} N: {curve:?}"));
        let want = tissue_hertz_depth(f);
        assert!(
            (depth / want - 1.0).abs() < 0.15,
            "{f} N: depth {depth} m vs Hertz {want} m"
        );
    }
    let deepest = curve.iter().map(|p| p.0).fold(0.0, f64::max);
    assert!(
        deepest < total,
        "pressed through the tissue: {deepest} m >= {total} m"
    );
}

/// Impactor ball radius (m) and swing-arm length (hinge to ball centre, m).
const IMPACTOR_RADIUS_M: f64 = 0.02;
const IMPACTOR_ARM_M: f64 = 0.25;

/// 1 / (n·J M⁻¹ Jᵀ n): effective mass of `body` at world point `p` along the unit vector `n`.
fn effective_mass(d: &Data, body: usize, p: [f64; 3], n: [f64; 3]) -> f64 {
    let nv = d.model().nv();
    let mut jacp = vec![0.0; 3 * nv];
    d.jac(body, p, &mut jacp, None);
    let row: Vec<f64> = (0..nv)
        .map(|j| (0..3).map(|k| n[k] * jacp[k * nv + j]).sum())
        .collect();
    let mut a = vec![0.0; nv * nv];
    d.full_mass_matrix(&mut a);
    // solve M x = row (Gaussian elimination with partial pivoting; M is SPD, nv = 8)
    let mut b = row.clone();
    for c in 0..nv {
        let piv = (c..nv)
            .max_by(|&i, &j| a[i * nv + c].abs().total_cmp(&a[j * nv + c].abs()))
            .unwrap();
        for k in 0..nv {
            a.swap(c * nv + k, piv * nv + k);
        }
        b.swap(c, piv);
        for r in c + 1..nv {
            let f = a[r * nv + c] / a[c * nv + c];
            for k in c..nv {
                a[r * nv + k] -= f * a[c * nv + k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; nv];
    for r in (0..nv).rev() {
        let s: f64 = (r + 1..nv).map(|k| a[r * nv + k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r * nv + r];
    }
    1.0 / row.iter().zip(&x).map(|(r, x)| r * x).sum::<f64>()
}

/// One strike of the impactor (hinge speed v / arm, ball moving along +x at contact) on the
/// fingertip at home, the arm free and gravity-compensated (τ = τ_G from qfrc_bias, like the
/// 1-DoF rig). Returns (peak depth, Hertz δ_max) for a rigid ball on the tissue with the
/// reduced mass of the ball and the arm's tip, both along x at the contact point.
fn impactor_strike(v: f64) -> (f64, f64) {
    let m = load("scene_touch.xml");
    let mut d = Data::new(m.clone()).unwrap();
    d.reset_to_keyframe(m.name_to_id(ObjType::Key, "home").unwrap())
        .unwrap();
    let hinge = m.name_to_id(ObjType::Joint, "impactor_hinge").unwrap();
    let (qa, va) = (m.jnt_qposadr(hinge), m.jnt_dofadr(hinge));
    let contact_angle = -std::f64::consts::FRAC_PI_3;
    d.qpos_mut()[qa] = contact_angle;
    d.forward().unwrap();
    let (tip, ball) = (
        m.name_to_id(ObjType::Geom, "fingertip").unwrap(),
        m.name_to_id(ObjType::Geom, "impactor").unwrap(),
    );
    let p = [TIP_X_AT_HOME, 0.0, TIP_Z_AT_HOME];
    let m_arm = effective_mass(&d, m.geom_body(tip), p, [1.0, 0.0, 0.0]);
    let m_ball = effective_mass(&d, m.geom_body(ball), p, [1.0, 0.0, 0.0]);
    let m_red = m_arm * m_ball / (m_arm + m_ball);
    assert!(
        (m_ball - 0.2).abs() < 0.01 && m_arm > 5.0,
        "m_ball {m_ball} kg, m_arm {m_arm} kg"
    );
    // rigid ball on the tissue: 1/E* = (1 − ν²)/E; R = r_tip r_ball / (r_tip + r_ball)
    let es = TISSUE_E_PA / (1.0 - TISSUE_NU * TISSUE_NU);
    let r = FINGERTIP_RADIUS_M * IMPACTOR_RADIUS_M / (FINGERTIP_RADIUS_M + IMPACTOR_RADIUS_M);
    let hertz = hertz_impact(es, r, m_red, v).depth_m;
    // start 0.3 mm before contact, swinging toward negative angles at v / arm
    d.qpos_mut()[qa] = contact_angle + 0.0003 / IMPACTOR_ARM_M;
    d.qvel_mut()[va] = -v / IMPACTOR_ARM_M;
    let mut depth = 0.0_f64;
    let mut touched = false;
    for _ in 0..400 {
        d.step1().unwrap();
        let bias: Vec<f64> = d.qfrc_bias()[..7].to_vec();
        d.ctrl_mut()[..7].copy_from_slice(&bias);
        d.step2().unwrap();
        let deepest = d
            .contacts()
            .filter(|c| c.geom1 == tip || c.geom2 == tip)
            .map(|c| c.depth_m())
            .fold(0.0, f64::max);
        depth = depth.max(deepest);
        if deepest > 0.0 {
            touched = true;
        } else if touched {
            break;
        }
    }
    assert!(touched, "v {v}: the impactor never touched the fingertip");
    (depth, hertz)
}

#[test]
fn impactor_strikes_reach_the_hertz_depth_of_a_rigid_ball_on_the_tissue() {
    for v in [0.5, 1.0] {
        let (depth, hertz) = impactor_strike(v);
        assert!(
            (depth / hertz - 1.0).abs() < 0.15,
            "v {v}: depth {depth} m vs Hertz {hertz} m"
        );
        assert!(
            depth < TISSUE_LAYERS_M.iter().sum::<f64>(),
            "v {v}: through the tissue ({depth} m)"
        );
    }
}
