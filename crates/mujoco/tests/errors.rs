//! Bad input, MuJoCo fatal errors, versions, names and ownership.

mod common;

use std::sync::Arc;

use common::{data, load, CHAIN3};
use mujoco::{Data, Error, Model, ObjType, Warning};

fn load_error(result: Result<Model, Error>) -> String {
    match result {
        Err(Error::Load { message }) => message,
        other => panic!("expected Error::Load, got {other:?}"),
    }
}

#[test]
fn missing_file_is_a_load_error_with_mujocos_message() {
    let msg = load_error(Model::from_xml_file("/nonexistent/dir/robot.xml"));
    assert!(msg.contains("XML_ERROR_FILE_NOT_FOUND"), "{msg}");
    assert!(msg.contains("/nonexistent/dir/robot.xml"), "{msg}");
}

#[test]
fn malformed_xml_is_a_load_error_with_mujocos_message() {
    let msg = load_error(Model::from_xml_str("<mujoco><worldbody></mujoco>"));
    assert!(msg.contains("XML_ERROR_MISMATCHED_ELEMENT"), "{msg}");
}

#[test]
fn unknown_attribute_is_a_load_error_with_mujocos_message() {
    let xml = "<mujoco><worldbody><geom type='sphere' size='1' bogus='3'/></worldbody></mujoco>";
    let msg = load_error(Model::from_xml_str(xml));
    assert!(msg.contains("unrecognized attribute: 'bogus'"), "{msg}");
}

#[test]
fn empty_xml_and_nul_path_are_invalid_input() {
    assert!(matches!(
        Model::from_xml_str("  "),
        Err(Error::InvalidInput { .. })
    ));
    assert!(matches!(
        Model::from_xml_file("a\0b.xml"),
        Err(Error::InvalidInput { .. })
    ));
}

#[test]
fn loads_from_file_and_reads_model_arrays() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pendulum.xml");
    let model = Model::from_xml_file(path).unwrap();
    assert_eq!(
        (model.nq(), model.nv(), model.nbody(), model.ngeom()),
        (1, 1, 2, 1)
    );
    assert_eq!(model.load_warning(), None);
    assert_eq!(model.geom_pos(0), [0.0, 0.0, -0.5]);
    assert_eq!(model.geom_size(0)[0], 0.05);
    assert_eq!(model.geom_rgba(0), [1.0, 0.0, 0.0, 1.0]);
    assert_eq!((model.geom_contype(0), model.geom_conaffinity(0)), (1, 0));
    assert_eq!(model.geom_quat(0), [1.0, 0.0, 0.0, 0.0]);
    assert_eq!(model.gravity(), [0.0, 0.0, -9.81]);
    assert_eq!(model.body_parent(1), 0);
    assert_eq!(model.body_mocap(1), None);
    assert_eq!(
        model.jnt_range(0),
        None,
        "hinge without range is not limited"
    );
}

/// Two free boxes on a plane with a 300-mjtNum stack: enough for compilation (no contacts in
/// the initial pose), too small once 8 box–plane contacts reach the constraint solver.
const TINY_STACK: &str = r#"
<mujoco>
  <size nstack="300"/>
  <worldbody>
    <geom type="plane" size="1 1 0.1"/>
    <body pos="0 0 0.3"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="1"/></body>
    <body pos="0.5 0 0.3"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="1"/></body>
  </worldbody>
</mujoco>"#;

fn step_until_error(d: &mut Data, max_steps: usize) -> Result<(), Error> {
    for _ in 0..max_steps {
        d.step()?;
    }
    Ok(())
}

#[test]
fn mju_error_becomes_fatal_then_poisoned_until_reset() {
    let model = load(TINY_STACK);
    let mut d = data(&model);
    match step_until_error(&mut d, 1000) {
        Err(Error::Fatal { message }) => assert!(message.contains("Stack overflow"), "{message}"),
        other => panic!("expected Error::Fatal, got {other:?}"),
    }
    assert!(d.is_poisoned());
    assert_eq!(d.step(), Err(Error::Poisoned));
    assert_eq!(d.forward(), Err(Error::Poisoned));
    // Views stay readable.
    assert_eq!(d.qpos().len(), 14);

    // A second Data of the same model works (the boxes start in the air).
    let mut fresh = data(&model);
    fresh.step().unwrap();
    assert_eq!(fresh.ncon(), 0);

    // reset clears the poison.
    d.reset();
    assert!(!d.is_poisoned());
    assert_eq!(d.time(), 0.0);
    d.step().unwrap();

    // MuJoCo's global XML mutex is not left locked, and other models are unaffected.
    let chain = load(CHAIN3);
    let mut c = data(&chain);
    c.step().unwrap();
    assert!(
        std::path::Path::new("MUJOCO_LOG.TXT").metadata().is_err(),
        "no log file"
    );
}

#[test]
fn fatal_errors_on_many_threads_are_contained() {
    let model = load(TINY_STACK);
    let handles: Vec<_> = (0..4)
        .map(|_| {
            let model = model.clone();
            std::thread::spawn(move || {
                let mut d = Data::new(model).unwrap();
                step_until_error(&mut d, 1000)
            })
        })
        .collect();
    for h in handles {
        assert!(matches!(h.join().unwrap(), Err(Error::Fatal { .. })));
    }
}

#[test]
fn other_panics_pass_through_catch_unwind_unchanged() {
    let model = load(CHAIN3);
    let d = data(&model);
    let mut short = [0.0; 2];
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        d.jac_body(1, &mut short, None)
    }));
    assert!(r.is_err(), "wrong buffer length is a documented panic");
}

#[test]
fn nan_velocity_raises_warning_counted_and_logged_not_printed() {
    let model = load(CHAIN3);
    let mut d = data(&model);
    d.qvel_mut()[0] = f64::NAN;
    d.step().unwrap();
    assert!(d.warning_count(Warning::BadQvel) >= 1);
    assert!(d
        .warnings()
        .iter()
        .any(|&(w, n)| w == Warning::BadQvel && n >= 1));
    assert_eq!(d.warning_count(Warning::ContactFull), 0);
    let log = mujoco::take_warnings();
    assert!(log.iter().any(|w| w.contains("QVEL")), "{log:?}");
    d.reset();
    assert!(d.warnings().is_empty());
}

#[test]
fn version_matches_header() {
    assert_eq!(mujoco::HEADER_VERSION, 222);
    assert_eq!(mujoco::version(), 222);
    assert_eq!(mujoco::version_string(), "2.2.2");
    assert_eq!(mujoco::check_version(), Ok(()));
}

#[test]
fn names_and_ids_round_trip() {
    let model = load(CHAIN3);
    let kinds = [
        (ObjType::Body, vec!["link1", "link2", "link3"]),
        (ObjType::Joint, vec!["j1", "j2", "j3"]),
        (ObjType::Geom, vec!["g1", "g2", "g3"]),
        (ObjType::Site, vec!["tip"]),
        (ObjType::Actuator, vec!["m1", "m2"]),
        (ObjType::Key, vec!["bent"]),
    ];
    for (kind, names) in kinds {
        for name in names {
            let id = model
                .name_to_id(kind, name)
                .unwrap_or_else(|| panic!("{kind:?} {name}"));
            assert_eq!(model.id_to_name(kind, id), Some(name));
        }
        assert_eq!(model.name_to_id(kind, "no_such_name"), None);
        assert_eq!(model.name_to_id(kind, "nul\0name"), None);
        assert_eq!(model.id_to_name(kind, 10_000), None);
    }
    assert_eq!(model.id_to_name(ObjType::Body, 0), Some("world"));
    // Other model queries on the same chain.
    let j2 = model.name_to_id(ObjType::Joint, "j2").unwrap();
    let r = model.jnt_range(j2).unwrap();
    assert!(
        (r[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-12,
        "degrees converted: {r:?}"
    );
    assert_eq!((model.jnt_qposadr(j2), model.jnt_dofadr(j2)), (1, 1));
    assert_eq!(model.actuator_ctrlrange(0), Some([-5.0, 5.0]));
    assert_eq!(model.actuator_ctrlrange(1), None);
    assert_eq!(model.actuator_joint(1), Some(j2));
    assert_eq!(model.key_qpos(0), &[0.1, 0.2, 0.3]);
    let mut d = data(&model);
    d.reset_to_keyframe(0).unwrap();
    assert_eq!(d.qpos(), &[0.1, 0.2, 0.3]);
    assert_eq!(
        d.reset_to_keyframe(1),
        Err(Error::KeyframeOutOfRange { index: 1, nkey: 1 })
    );
}

#[test]
fn model_is_send_sync_and_data_is_send() {
    fn send<T: Send>() {}
    fn sync<T: Sync>() {}
    send::<Model>();
    sync::<Model>();
    send::<Data>();
    send::<Error>();
    sync::<Error>();
}

#[test]
fn data_keeps_model_alive_after_caller_drops_its_arc() {
    let model = load(CHAIN3);
    let weak = Arc::downgrade(&model);
    let mut d = Data::new(model).unwrap(); // the only strong reference moves in
    assert_eq!(weak.strong_count(), 1);
    d.ctrl_mut()[0] = 1.0;
    for _ in 0..10 {
        d.step().unwrap();
    }
    assert!(d.qvel()[0] > 0.0);
    assert_eq!(d.model().nv(), 3);
    // Moving the Data to another thread keeps working.
    let d = std::thread::spawn(move || d.step().map(|()| d).unwrap())
        .join()
        .unwrap();
    drop(d);
    assert_eq!(weak.strong_count(), 0, "model freed with its last Data");
}

#[test]
fn set_timestep_rejects_nonsense() {
    let mut model = Model::from_xml_str(CHAIN3).unwrap();
    assert_eq!(model.timestep(), 0.001);
    model.set_timestep(0.002);
    assert_eq!(model.timestep(), 0.002);
    model.set_timestep(f64::NAN);
    assert_eq!(model.timestep(), 0.002);
    assert!(model.try_set_timestep(-1.0).is_err());
}
