//! The settings of an `arns.Skin`: each patch's settings read with the rules of a scenario's
//! `robot.patches.<name>`, and the task pose.

use arns_core::{ArnsConfig, PatchSpec};
use arns_io::replay::{self as io, ReplayError};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyInt};

use crate::arrays::Vector;
use crate::errors::{config_message, value_error, ConfigError};

/// Contacts a patch feels at once when its settings do not say (a scenario's default).
const DEFAULT_MAX_CONTACTS: usize = io::run::DEFAULT_MAX_CONTACTS;
/// The largest pool of a patch (a scenario's limit).
const MAX_MAX_CONTACTS: usize = 64;

/// The name of `obj`'s type, for messages.
pub(super) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// `obj` as a JSON value (`json.dumps`: the rules of `arns.Config(dict)`); a value JSON
/// cannot hold (NaN, infinity) is a `ConfigError` naming `at`.
fn json_value(obj: &Bound<'_, PyAny>, at: &str) -> PyResult<serde_json::Value> {
    let py = obj.py();
    let kwargs = PyDict::new(py);
    kwargs.set_item("allow_nan", false)?;
    let text: String = py
        .import("json")?
        .call_method("dumps", (obj,), Some(&kwargs))
        .map_err(|e| {
            if e.is_instance_of::<PyValueError>(py) {
                ConfigError::new_err(format!("{at}: {}", e.value(py)))
            } else {
                e
            }
        })?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| ConfigError::new_err(format!("{at}: {e}")))
}

/// The settings of patch `name` (None or a mapping, as a scenario's `robot.patches.<name>`),
/// merged over `robot` (its JSON value `robot_json`) and validated for `n` joints.
pub(super) fn patch_spec(
    robot: &ArnsConfig,
    robot_json: &serde_json::Value,
    name: &str,
    settings: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<PatchSpec> {
    let at = format!("patches.{name}");
    let mut max_contacts = DEFAULT_MAX_CONTACTS;
    let mut merged = robot_json.clone();
    if !settings.is_none() {
        let items = settings.call_method0("items").map_err(|_| {
            PyTypeError::new_err(format!(
                "{at}: got {}, expected None or a mapping of patch settings (tissue, spiking, interpretation, max_contacts)",
                type_name(settings)
            ))
        })?;
        for item in items.try_iter()? {
            let (field, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract()?;
            let field: String = field
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{at}: setting names are str")))?;
            match field.as_str() {
                // None: the robot's (as a scenario's null).
                "tissue" | "spiking" | "interpretation" if value.is_none() => {}
                "tissue" | "spiking" | "interpretation" => {
                    let section = json_value(&value, &format!("{at}.{field}"))?;
                    if let Some(cfg) = merged.as_object_mut() {
                        cfg.insert(field, section);
                    }
                }
                "max_contacts" => {
                    let int = value.is_instance_of::<PyInt>() && !value.is_instance_of::<PyBool>();
                    let pool = if int {
                        value.extract::<usize>().ok()
                    } else {
                        None
                    };
                    let pool = pool.filter(|m| (1..=MAX_MAX_CONTACTS).contains(m));
                    max_contacts = pool.ok_or_else(|| {
                        ConfigError::new_err(format!(
                            "{at}.max_contacts = {}: expected an int in 1..={MAX_MAX_CONTACTS}",
                            value.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                        ))
                    })?;
                }
                // A scenario's geom selection: the caller's loop maps its contacts to patches.
                "geoms" | "bodies" | "group" => {}
                other => {
                    return Err(ConfigError::new_err(format!(
                        "{at}: unknown field `{other}`, expected one of `tissue`, `spiking`, `interpretation`, `max_contacts`"
                    )))
                }
            }
        }
    }
    let text = merged.to_string();
    let parsed = match io::parse_config(&text, "") {
        Ok(cfg) => cfg,
        // A value that does not deserialize: its JSON path, within the patch.
        Err(ReplayError::Config { path, message, .. }) if !path.is_empty() => {
            return Err(ConfigError::new_err(format!("at `{at}.{path}`: {message}")))
        }
        Err(e) => match serde_json::from_str::<ArnsConfig>(&text) {
            Ok(cfg) => cfg,
            Err(_) => {
                return Err(ConfigError::new_err(format!(
                    "{at}: {}",
                    config_message(&e)
                )))
            }
        },
    };
    let spec = PatchSpec {
        tissue: parsed.tissue,
        spiking: parsed.spiking,
        interpretation: parsed.interpretation,
        max_contacts,
    };
    spec.config(robot)
        .validate(n)
        .map_err(|e| ConfigError::new_err(e.within(&at).to_string()))?;
    Ok(spec)
}

/// q_task as a vector: a 1-D array-like of floats.
pub(super) fn task_pose(q_task: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let py = q_task.py();
    match q_task.extract::<Vector>() {
        Ok(v) => Ok(v.as_array().to_vec()),
        Err(e) => {
            let shape = q_task
                .getattr("shape")
                .and_then(|s| s.extract::<Vec<usize>>());
            Err(match shape {
                Ok(dims) if dims.len() != 1 => {
                    let dims: Vec<String> = dims.iter().map(usize::to_string).collect();
                    value_error(format!(
                        "q_task: shape ({}), expected (n,)",
                        dims.join(", ")
                    ))
                }
                _ => value_error(format!(
                    "q_task: {}, expected a 1-D array (n,) of joint positions, rad",
                    e.value(py)
                )),
            })
        }
    }
}
