//! The Python exceptions: every error carries the message `arns` (the CLI) prints.

use arns_io::replay::ReplayError;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::PyErr;

create_exception!(
    arns,
    ConfigError,
    PyValueError,
    "A bad configuration: the message names the file (when read from one), the JSON path, the value and what was expected."
);
create_exception!(
    arns,
    StimulusError,
    PyValueError,
    "A bad replay stimulus: the message names the file and line (CSV) or the row (arrays), the column, the value and what was expected."
);

/// The message without a file name (configuration given as a dict or JSON text).
pub fn config_message(e: &ReplayError) -> String {
    match e {
        ReplayError::Config { path, message, .. } if path.is_empty() => message.clone(),
        ReplayError::Config { path, message, .. } => format!("at `{path}`: {message}"),
        other => other.to_string(),
    }
}

/// A replay error as the Python exception of its kind.
pub fn replay_error(e: &ReplayError) -> PyErr {
    match e {
        ReplayError::Config { .. } => ConfigError::new_err(e.to_string()),
        ReplayError::Write { .. } | ReplayError::Read { .. } => PyOSError::new_err(e.to_string()),
        _ => StimulusError::new_err(e.to_string()),
    }
}

/// A shape or type problem of an argument.
pub fn value_error(message: String) -> PyErr {
    PyValueError::new_err(message)
}
