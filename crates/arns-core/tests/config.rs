//! Configuration: defaults validate, errors name JSON paths, serde round trip.

use arns_core::config::{ArnsConfig, ConfigError, PerJoint};
use arns_core::Channel;

fn path_of(e: ConfigError) -> String {
    match e {
        ConfigError::Invalid { path, .. } | ConfigError::Length { path, .. } => path,
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn defaults_validate_for_1_and_7_joints() {
    ArnsConfig::default().validate(1).unwrap();
    ArnsConfig::default().validate(7).unwrap();
    assert!(ArnsConfig::default().validate(0).is_err());
    // Up to 64 joints (√M's largest kernel); 65 is rejected at validation, not at run time.
    ArnsConfig::default().validate(64).unwrap();
    let e = ArnsConfig::default().validate(65).unwrap_err().to_string();
    assert!(
        e.contains("n_joints") && e.contains("65") && e.contains("<= 64"),
        "{e}"
    );
}

#[test]
fn bad_values_name_their_json_path() {
    let mut c = ArnsConfig::default();
    c.tissue.layers[2].density_per_m3 = 1.0e7; // < ρ2 = 1.05e7
    assert_eq!(
        path_of(c.validate(7).unwrap_err()),
        "tissue.layers[2].density_per_m3"
    );

    let mut c = ArnsConfig::default();
    c.tissue.layers[0].thickness_m = f64::NAN;
    assert_eq!(
        path_of(c.validate(7).unwrap_err()),
        "tissue.layers[0].thickness_m"
    );

    let mut c = ArnsConfig::default();
    c.control.classes[1].k_q[Channel::P] = -1.0;
    let e = c.validate(7).unwrap_err();
    assert!(e.to_string().contains("-1"), "{e}");
    assert_eq!(path_of(e), "control.classes[1].k_q.p");

    let mut c = ArnsConfig::default();
    c.interpretation.thresholds[1][Channel::P] = 3.0; // s2 < s1 = 5
    assert_eq!(
        path_of(c.validate(7).unwrap_err()),
        "interpretation.thresholds[1].p"
    );

    let mut c = ArnsConfig::default();
    c.control.torque_limit_nm = PerJoint::Each(vec![176.0; 6]);
    assert_eq!(
        c.validate(7).unwrap_err(),
        ConfigError::Length {
            path: "control.torque_limit_nm".into(),
            got: 6,
            expected: 7
        }
    );

    let mut c = ArnsConfig::default();
    c.control.k_max_nm_per_rad = PerJoint::Each(vec![600.0, 400.0]);
    assert_eq!(
        path_of(c.validate(2).unwrap_err()),
        "control.k_max_nm_per_rad[1]"
    );

    let mut c = ArnsConfig::default();
    c.control.classes[2].q_recovery_accel_rad_per_s2 = PerJoint::Uniform(0.0);
    assert_eq!(
        path_of(c.validate(7).unwrap_err()),
        "control.classes[2].q_recovery_accel_rad_per_s2"
    );

    let mut c = ArnsConfig::default();
    c.thermal.default_sign = PerJoint::Each(vec![1.0, 0.5]);
    assert_eq!(
        path_of(c.validate(2).unwrap_err()),
        "thermal.default_sign[1]"
    );
}

#[test]
fn serde_round_trip_and_unknown_field_rejected() {
    let c = ArnsConfig::default();
    let s = serde_json::to_string_pretty(&c).unwrap();
    let back: ArnsConfig = serde_json::from_str(&s).unwrap();
    assert_eq!(back, c);
    let bad = s.replacen("\"tissue\": {", "\"tissue\": {\n    \"colour\": 1,", 1);
    assert!(serde_json::from_str::<ArnsConfig>(&bad).is_err());
    // Spike-state gains: missing channels are 0, unknown channel names are rejected.
    let k: arns_core::SpikeState = serde_json::from_str(r#"{"p": 0.05}"#).unwrap();
    assert_eq!(k.as_array(), &[0.05, 0.0, 0.0, 0.0]);
    assert!(serde_json::from_str::<arns_core::SpikeState>(r#"{"temp": 1}"#).is_err());
    // Per-joint: scalar or array.
    let pj: PerJoint = serde_json::from_str("[1, 2]").unwrap();
    assert_eq!(pj, PerJoint::Each(vec![1.0, 2.0]));
}

/// A file may ask for either reading of Eq. (5); leaving the field out means the paper's.
#[test]
fn effective_depth_reading_is_chosen_by_name_and_defaults_to_per_layer() {
    use arns_core::tissue::Tissue;
    use arns_core::EffectiveDepthReading;
    let mut v = serde_json::to_value(ArnsConfig::default()).expect("json");
    assert_eq!(v["tissue"]["effective_depth_reading"], "per_layer");
    v["tissue"]
        .as_object_mut()
        .expect("tissue")
        .remove("effective_depth_reading");
    let c: ArnsConfig = serde_json::from_value(v.clone()).expect("field left out");
    assert_eq!(
        c.tissue.effective_depth_reading,
        EffectiveDepthReading::PerLayer
    );
    v["tissue"]["effective_depth_reading"] = "linear_clamped".into();
    let c: ArnsConfig = serde_json::from_value(v).expect("linear_clamped");
    // p at 4.5 mm, r_c = 0.1 m: δ* = 9 mm → 189.6 (per layer: δ* = 6 mm → 128.3).
    let p = Tissue::new(&c.tissue).stress_count(0.0045, 0.1);
    assert!((p - 189.6).abs() < 0.05, "{p}");
}
