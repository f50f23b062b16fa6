//! The configuration a replay runs with: `arns`-section JSON read and validated, errors
//! naming the file and the JSON path.

use std::path::Path;

use arns_core::config::PerJoint;
use arns_core::ArnsConfig;

use super::ReplayError;

pub(super) fn config_error(
    file: &str,
    path: impl Into<String>,
    message: impl Into<String>,
) -> ReplayError {
    ReplayError::Config {
        file: file.to_owned(),
        path: path.into(),
        message: message.into(),
    }
}

/// The number of joints n a configuration's per-joint arrays imply (1 if all are scalars).
/// Validation then checks that every array has this length.
pub fn implied_joints(cfg: &ArnsConfig) -> usize {
    let c = &cfg.control;
    let mut all: Vec<&PerJoint> = vec![
        &cfg.thermal.default_sign,
        &c.k_ref_nm_per_rad,
        &c.k_max_nm_per_rad,
        &c.class_iv_damping_nm_s_per_rad,
        &c.torque_limit_nm,
    ];
    for g in &c.classes {
        all.extend([
            &g.q_recovery_accel_rad_per_s2,
            &g.k_relax_accel_nm_per_rad_s2,
            &g.tau_recovery_accel_nm_per_s2,
            &g.w_comp_nm_per_rad_s,
        ]);
    }
    all.iter()
        .find_map(|p| match p {
            PerJoint::Each(v) => Some(v.len().max(1)),
            PerJoint::Uniform(_) => None,
        })
        .unwrap_or(1)
}

/// Parses and validates configuration JSON (`origin` names the file in messages).
pub fn parse_config(text: &str, origin: &str) -> Result<ArnsConfig, ReplayError> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| config_error(origin, "", crate::json_syntax_message(&e)))?;
    let cfg: ArnsConfig = serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let path = if path == "." { String::new() } else { path };
        config_error(origin, path, e.into_inner().to_string())
    })?;
    validate_config(&cfg, origin)?;
    Ok(cfg)
}

/// Validates a configuration for replay (see the module doc for the joint count).
pub fn validate_config(cfg: &ArnsConfig, origin: &str) -> Result<(), ReplayError> {
    cfg.validate(implied_joints(cfg))
        .map_err(|e| config_error(origin, "", e.to_string()))
}

/// Reads, parses and validates a configuration file.
pub fn load_config(path: &Path) -> Result<ArnsConfig, ReplayError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ReplayError::Read {
        file: file.clone(),
        source,
    })?;
    parse_config(&text, &file)
}
