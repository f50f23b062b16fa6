//! `arns.Config`: the nervous system's configuration, from the JSON of
//! `arns replay --print-config` or of a scenario's `arns` section.

use std::path::PathBuf;

use arns_core::ArnsConfig;
use arns_io::replay;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::errors::{config_message, ConfigError};

/// The aRNS configuration (the JSON of a scenario's `arns` section; omitted sections take
/// the paper's defaults, unknown fields are errors), validated as `arns replay --config`
/// validates it.
///
/// `Config()` is the paper's default; `Config(path)` reads a JSON file (str or os.PathLike;
/// errors name the file); `Config(dict)` and `Config.from_json(text)` take the JSON value
/// itself (errors name the JSON path, no file). Raises `arns.ConfigError` with the message
/// the CLI prints.
#[pyclass(name = "Config", module = "arns", frozen)]
#[derive(Debug, Clone)]
pub struct Config {
    pub cfg: ArnsConfig,
    pub n_joints: usize,
}

impl Config {
    fn from_cfg(cfg: ArnsConfig) -> Self {
        let n_joints = replay::implied_joints(&cfg);
        Config { cfg, n_joints }
    }

    fn parse_text(text: &str) -> PyResult<Self> {
        replay::parse_config(text, "")
            .map(Self::from_cfg)
            .map_err(|e| ConfigError::new_err(config_message(&e)))
    }
}

#[pymethods]
impl Config {
    #[new]
    #[pyo3(signature = (source = None))]
    fn new(source: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(src) = source else {
            return Ok(Self::from_cfg(ArnsConfig::default()));
        };
        if src.is_instance_of::<PyDict>() {
            let json = src.py().import("json")?;
            let kwargs = PyDict::new(src.py());
            kwargs.set_item("allow_nan", false)?;
            let text: String = json
                .call_method("dumps", (src,), Some(&kwargs))?
                .extract()?;
            return Self::parse_text(&text);
        }
        if src.is_instance_of::<PyString>() || src.hasattr("__fspath__")? {
            let path: PathBuf = src.extract()?;
            return replay::load_config(&path)
                .map(Self::from_cfg)
                .map_err(|e| crate::errors::replay_error(&e));
        }
        Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "Config(source): got {}, expected None, a dict (the JSON value) or a path (str or os.PathLike) of a JSON file",
            src.get_type().name()?
        )))
    }

    /// A configuration from JSON text (errors name the JSON path, no file).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Self::parse_text(text)
    }

    /// The complete configuration as JSON (the format of `arns replay --print-config`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.cfg)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
    }

    /// The complete configuration as a dict (`json.loads(self.to_json())`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.to_json()?,))
    }

    /// The joint count n its per-joint arrays imply (1 when every per-joint value is a scalar);
    /// `Nervous` may use any n when all are scalars.
    #[getter]
    fn n_joints(&self) -> usize {
        self.n_joints
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.cfg == other.cfg
    }

    fn __repr__(&self) -> String {
        format!(
            "arns.Config(<{} tissue layers, {} pain thresholds, n_joints = {}>)",
            self.cfg.tissue.layers.len(),
            self.cfg.interpretation.thresholds.len(),
            self.n_joints
        )
    }
}
