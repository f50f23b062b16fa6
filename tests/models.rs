//! The MJCF models under `models/` (see `models/README.md`): they load without warnings in
//! MuJoCo 2.2.2, the LWR4+ matches the kinematic/limit table of `models/lwr4plus/README.md`, the home
//! keyframe is the paper's task pose, every model holds its pose for 60 s under gravity
//! compensation, and the touch objects are parked clear of the robot but reach the fingertip
//! along its outward normal from the documented approach poses.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use mujoco::{Data, Model, ObjType, Warning};

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models")
}

fn load(rel: &str) -> Arc<Model> {
    let path = models_dir().join(rel);
    let model = Model::from_xml_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Arc::new(model)
}

fn xml_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("models dir readable") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            xml_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "xml") {
            out.push(path);
        }
    }
}

const DEG: f64 = std::f64::consts::PI / 180.0;
/// models/lwr4plus/README.md: joint limits (deg) and torque limits (N·m) of A1..A7.
const LIMIT_DEG: [f64; 7] = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 170.0];
const TORQUE_NM: [f64; 7] = [176.0, 176.0, 100.0, 100.0, 100.0, 38.0, 38.0];
/// Joint axes in the parent frame (URDF: z, −y, z, y, z, −y, z).
const AXES: [[f64; 3]; 7] = [
    [0.0, 0.0, 1.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
];
/// The paper's task pose q_d (Sec. IV-B), deg.
const HOME_DEG: [f64; 7] = [0.0, 30.0, 0.0, -50.0, 0.0, 10.0, 0.0];
/// Fingertip tip at home, world frame (models/README.md), m.
const TIP_AT_HOME: [f64; 3] = [-0.68708, 0.0, 0.72463];

#[test]
fn every_model_file_loads_without_warning() {
    let mut files = Vec::new();
    xml_files(&models_dir(), &mut files);
    assert!(
        files.len() >= 4,
        "expected the LWR4+, its arm file, the touch scene and the 1-DoF rig"
    );
    for path in files {
        let model =
            Model::from_xml_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(model.load_warning(), None, "{}", path.display());
    }
}

#[test]
fn lwr4plus_joints_limits_and_actuators_match_the_model_readme_table() {
    let m = load("lwr4plus/lwr4plus.xml");
    assert_eq!((m.nq(), m.nv(), m.nu(), m.njnt()), (7, 7, 7, 7));
    assert_eq!(m.timestep(), 0.001);
    for i in 0..7 {
        let j = m
            .name_to_id(ObjType::Joint, &format!("joint{}", i + 1))
            .expect("joint name");
        assert_eq!(j, i, "joints in chain order");
        let [lo, hi] = m.jnt_range(j).expect("limited joint");
        assert!(
            (hi - LIMIT_DEG[i] * DEG).abs() < 1e-4 && (lo + LIMIT_DEG[i] * DEG).abs() < 1e-4,
            "joint{} range",
            i + 1
        );
        let a = m
            .name_to_id(ObjType::Actuator, &format!("actuator{}", i + 1))
            .expect("actuator name");
        assert_eq!(m.actuator_joint(a), Some(j));
        assert_eq!(
            m.actuator_ctrlrange(a),
            Some([-TORQUE_NM[i], TORQUE_NM[i]]),
            "actuator{} range",
            i + 1
        );
    }
    // Kinematics: joint axes (world frame at q = 0, where every body frame is unrotated) and
    // offsets 0.11, 0.2005, 0.2, 0.2, 0.2, 0.19, 0.078 m along z.
    let mut d = Data::new(m.clone()).unwrap();
    d.forward().unwrap();
    let mut z = 0.0;
    for (i, dz) in [0.11, 0.2005, 0.2, 0.2, 0.2, 0.19, 0.078]
        .iter()
        .enumerate()
    {
        z += dz;
        let b = m
            .name_to_id(ObjType::Body, &format!("link{}", i + 1))
            .unwrap();
        let p = &d.xpos()[3 * b..3 * b + 3];
        assert!(
            p[0].abs() < 1e-9 && p[1].abs() < 1e-9 && (p[2] - z).abs() < 1e-9,
            "link{} at {p:?}",
            i + 1
        );
    }
    for (i, want) in AXES.iter().enumerate() {
        let j = m
            .name_to_id(ObjType::Joint, &format!("joint{}", i + 1))
            .unwrap();
        let b = m
            .name_to_id(ObjType::Body, &format!("link{}", i + 1))
            .unwrap();
        let axis = joint_axis_world(&d, b, m.jnt_axis(j));
        for k in 0..3 {
            assert!(
                (axis[k] - want[k]).abs() < 1e-9,
                "joint{} axis {axis:?}",
                i + 1
            );
        }
    }
    assert!(m.name_to_id(ObjType::Geom, "fingertip").is_some());
    assert!(m.name_to_id(ObjType::Body, "fingertip").is_some());
    assert!(m.name_to_id(ObjType::Site, "fingertip_site").is_some());
}

/// World-frame axis of a joint on `body` whose local axis is `local` (the body's `xquat`
/// applied to `jnt_axis`; this is MuJoCo's `xaxis`).
fn joint_axis_world(d: &Data, body: usize, local: [f64; 3]) -> [f64; 3] {
    let q = &d.xquat()[4 * body..4 * body + 4];
    let (w, u) = (q[0], [q[1], q[2], q[3]]);
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    // v' = v + 2w (u × v) + 2 u × (u × v)
    let t = cross(u, local);
    let t2 = cross(u, t);
    [0, 1, 2].map(|k| local[k] + 2.0 * w * t[k] + 2.0 * t2[k])
}

#[test]
fn home_keyframe_is_the_paper_task_pose_and_puts_the_tip_at_the_documented_point() {
    for file in ["lwr4plus/lwr4plus.xml", "scene_touch.xml"] {
        let m = load(file);
        let k = m.name_to_id(ObjType::Key, "home").expect("home key");
        let q = m.key_qpos(k);
        for i in 0..7 {
            assert!(
                (q[i] - HOME_DEG[i] * DEG).abs() < 1e-5,
                "{file}: q{} = {}",
                i + 1,
                q[i]
            );
        }
        let mut d = Data::new(m.clone()).unwrap();
        d.reset_to_keyframe(k).unwrap();
        d.forward().unwrap();
        let s = m.name_to_id(ObjType::Site, "fingertip_site").unwrap();
        let tip = &d.site_xpos()[3 * s..3 * s + 3];
        for k in 0..3 {
            assert!(
                (tip[k] - TIP_AT_HOME[k]).abs() < 1e-4,
                "{file}: tip {tip:?}"
            );
        }
    }
}

/// Holds q* with τ = Kp (q* − q) − Kd q̇ + τ_G(q) (τ_G from mj_rne with q̇ = 0) for 60 s and
/// returns the largest |q − q*| seen (joint units), failing on any MuJoCo instability.
fn hold_drift(m: &Arc<Model>, key: Option<usize>, kp: f64, kd: f64, ndof: usize) -> f64 {
    let mut d = Data::new(m.clone()).unwrap();
    let mut scratch = Data::new(m.clone()).unwrap();
    match key {
        Some(k) => d.reset_to_keyframe(k).unwrap(),
        None => d.reset(),
    }
    let target: Vec<f64> = d.qpos()[..ndof].to_vec();
    let mut tau_g = vec![0.0; m.nv()];
    let steps = (60.0 / m.timestep()).round() as usize;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        d.gravity_torque(&mut scratch, &mut tau_g).unwrap();
        let (q, qd) = (d.qpos()[..ndof].to_vec(), d.qvel()[..ndof].to_vec());
        let ctrl = d.ctrl_mut();
        for (i, c) in ctrl.iter_mut().enumerate().take(ndof) {
            *c = kp * (target[i] - q[i]) - kd * qd[i] + tau_g[i];
        }
        d.step().unwrap();
        for (qi, ti) in d.qpos()[..ndof].iter().zip(&target) {
            worst = worst.max((qi - ti).abs());
        }
    }
    for w in [
        Warning::BadQacc,
        Warning::BadQpos,
        Warning::BadQvel,
        Warning::BadCtrl,
    ] {
        assert_eq!(d.warning_count(w), 0, "{w:?}");
    }
    worst
}

#[test]
fn lwr4plus_holds_home_for_60_s_with_small_pd_plus_gravity_within_half_a_degree() {
    for file in ["lwr4plus/lwr4plus.xml", "scene_touch.xml"] {
        let m = load(file);
        let k = m.name_to_id(ObjType::Key, "home").unwrap();
        let drift = hold_drift(&m, Some(k), 20.0, 2.0, 7);
        assert!(drift < 0.5 * DEG, "{file}: drift {} deg", drift / DEG);
    }
}

#[test]
fn one_dof_rig_is_the_papers_and_stays_at_rest_for_60_s() {
    let m = load("one_dof.xml");
    assert_eq!((m.nq(), m.nv(), m.nu()), (2, 2, 1));
    for (body, geom, joint) in [
        ("robot", "robot_shell", "robot_slider"),
        ("object", "object_shell", "object_slider"),
    ] {
        let b = m.name_to_id(ObjType::Body, body).expect(body);
        assert!((m.body_mass(b) - 4.5).abs() < 1e-9, "{body} mass");
        let g = m.name_to_id(ObjType::Geom, geom).expect(geom);
        assert!((m.geom_size(g)[0] - 0.1).abs() < 1e-12, "{geom} radius");
        assert!(m.name_to_id(ObjType::Joint, joint).is_some(), "{joint}");
    }
    let a = m.name_to_id(ObjType::Actuator, "robot_motor").unwrap();
    assert!(m.actuator_ctrlrange(a).unwrap()[1] >= 1000.0);
    // q_d = 0 held by K* = 5000 N/m (the paper's task stiffness), light damping.
    let drift = hold_drift(&m, None, 5000.0, 50.0, 1);
    assert!(drift < 1e-6, "robot drift {drift} m");
}

fn geom(m: &Model, name: &str) -> usize {
    m.name_to_id(ObjType::Geom, name)
        .unwrap_or_else(|| panic!("geom {name}"))
}

fn can_collide(m: &Model, a: usize, b: usize) -> bool {
    (m.geom_contype(a) & m.geom_conaffinity(b)) != 0
        || (m.geom_contype(b) & m.geom_conaffinity(a)) != 0
}

#[test]
fn touch_objects_collide_with_the_fingertip_only() {
    let m = load("scene_touch.xml");
    let tip = geom(&m, "fingertip");
    let objects = ["finger", "cup", "impactor"].map(|n| geom(&m, n));
    let link_bodies: Vec<usize> = (1..=7)
        .map(|i| m.name_to_id(ObjType::Body, &format!("link{i}")).unwrap())
        .collect();
    for &o in &objects {
        assert!(can_collide(&m, o, tip));
        for g in 0..m.ngeom() {
            let on_arm = link_bodies.contains(&m.geom_body(g))
                || m.id_to_name(ObjType::Body, m.geom_body(g)) == Some("base");
            if on_arm || objects.contains(&g) || Some(g) == m.name_to_id(ObjType::Geom, "floor") {
                assert!(
                    !can_collide(&m, o, g) || g == tip,
                    "{:?} vs {:?}",
                    m.id_to_name(ObjType::Geom, o),
                    m.id_to_name(ObjType::Geom, g)
                );
            }
        }
    }
    assert!(m
        .body_mocap(m.name_to_id(ObjType::Body, "finger").unwrap())
        .is_some());
    assert!(m
        .body_mocap(m.name_to_id(ObjType::Body, "cup").unwrap())
        .is_some());
    assert!(m.name_to_id(ObjType::Joint, "impactor_hinge").is_some());
    assert!(m.name_to_id(ObjType::Actuator, "impactor_motor").is_some());
}

/// Mocap index of body `name`.
fn mocap(m: &Model, name: &str) -> usize {
    m.body_mocap(m.name_to_id(ObjType::Body, name).unwrap())
        .unwrap()
}

#[test]
fn at_park_nothing_touches_the_robot() {
    let m = load("scene_touch.xml");
    let mut d = Data::new(m.clone()).unwrap();
    d.reset_to_keyframe(m.name_to_id(ObjType::Key, "home").unwrap())
        .unwrap();
    d.forward().unwrap();
    assert_eq!(
        d.ncon(),
        0,
        "contacts at park: {:?}",
        d.contacts().collect::<Vec<_>>()
    );
    // Park poses are at least 0.2 m from the fingertip tip.
    let tip = geom(&m, "fingertip");
    for name in ["finger", "cup", "impactor"] {
        let g = geom(&m, name);
        let (p, t) = (
            &d.geom_xpos()[3 * g..3 * g + 3],
            &d.geom_xpos()[3 * tip..3 * tip + 3],
        );
        let dist = ((p[0] - t[0]).powi(2) + (p[1] - t[1]).powi(2) + (p[2] - t[2]).powi(2)).sqrt();
        assert!(dist > 0.2, "{name} parked {dist} m from the fingertip");
    }
}

/// Places each object at its documented contact pose (0.5 mm into the tissue), checks the
/// single contact is fingertip–object with the normal along the fingertip axis (world ±x),
/// then retracts joints 2 and 4 by 5° each and checks the contact is gone.
#[test]
fn documented_approach_poses_touch_the_fingertip_tip_and_retraction_clears_them() {
    let m = load("scene_touch.xml");
    let tip = geom(&m, "fingertip");
    let home = m.name_to_id(ObjType::Key, "home").unwrap();
    let hinge_q = m.jnt_qposadr(m.name_to_id(ObjType::Joint, "impactor_hinge").unwrap());
    let [x, y, z] = TIP_AT_HOME;
    // (object, mocap centre at contact or None for the impactor)
    let cases: [(&str, Option<[f64; 3]>); 3] = [
        ("finger", Some([x - 0.028 + 0.0005, y, z])),
        ("cup", Some([x - 0.040 + 0.0005, y, z])),
        ("impactor", None),
    ];
    for (name, centre) in cases {
        let mut d = Data::new(m.clone()).unwrap();
        d.reset_to_keyframe(home).unwrap();
        match centre {
            Some(c) => {
                let k = mocap(&m, name);
                d.mocap_pos_mut()[3 * k..3 * k + 3].copy_from_slice(&c);
            }
            None => {
                // contact angle: ball centre 20 mm in front of the tip at -pi/3; more negative = deeper
                let angle = -std::f64::consts::FRAC_PI_3 - (0.0005_f64 / 0.25).asin();
                d.qpos_mut()[hinge_q] = angle;
            }
        }
        d.forward().unwrap();
        let cons: Vec<_> = d.contacts().collect();
        assert_eq!(cons.len(), 1, "{name}: {cons:?}");
        let c = cons[0];
        let g = geom(&m, name);
        assert!(
            (c.geom1, c.geom2) == (tip, g) || (c.geom1, c.geom2) == (g, tip),
            "{name}: {c:?}"
        );
        assert!(
            (c.depth_m() - 0.0005).abs() < 2e-4,
            "{name}: depth {}",
            c.depth_m()
        );
        assert!(
            c.normal()[0].abs() > 0.99,
            "{name}: normal {:?}",
            c.normal()
        );
        assert!(
            (c.pos[2] - z).abs() < 1e-3 && c.pos[1].abs() < 1e-3,
            "{name}: at {:?}",
            c.pos
        );
        // Retract: the fingertip pulls back (joint 2 and joint 4 toward upright).
        d.qpos_mut()[1] -= 5.0 * DEG;
        d.qpos_mut()[3] += 5.0 * DEG;
        d.forward().unwrap();
        assert_eq!(d.ncon(), 0, "{name}: still touching after retraction");
    }
}
