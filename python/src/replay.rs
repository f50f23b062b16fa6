//! `arns.replay`: the perception on a recorded stimulus — a CSV file (as `arns replay`), a
//! numpy structured array, a pandas DataFrame or a dict of columns.

use std::path::PathBuf;

use arns_core::ArnsConfig;
use arns_io::replay::{self as io, Columns, ReplayError, Row, StimulusReader, INPUT_COLUMNS};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arrays::Vector;
use crate::config::Config;
use crate::errors::{replay_error, StimulusError};

/// The stimulus columns of a table-like input: (name, column) pairs.
fn table_columns<'py>(
    stimulus: &Bound<'py, PyAny>,
    origin: &str,
) -> PyResult<Vec<(String, Bound<'py, PyAny>)>> {
    let names: Vec<String> = if stimulus.is_instance_of::<PyDict>() {
        stimulus
            .call_method0("keys")?
            .try_iter()?
            .map(|k| k?.extract())
            .collect::<PyResult<_>>()?
    } else if let Ok(fields) = stimulus.getattr("dtype").and_then(|d| d.getattr("names")) {
        if fields.is_none() {
            return Err(StimulusError::new_err(format!(
                "{origin}: a numpy array without named fields, expected a structured array with fields t, depth_m [, radius_m, t_ac]"
            )));
        }
        fields.extract()?
    } else {
        stimulus
            .getattr("columns")?
            .try_iter()?
            .map(|k| k?.str()?.extract())
            .collect::<PyResult<_>>()?
    };
    names
        .into_iter()
        .map(|n| {
            let col = stimulus.get_item(&n)?;
            Ok((n, col))
        })
        .collect()
}

/// Rows of a table-like input, checked as the CSV reader checks its header and rows.
fn replay_table(stimulus: &Bound<'_, PyAny>, cfg: &ArnsConfig, origin: &str) -> PyResult<Vec<Row>> {
    let cols = table_columns(stimulus, origin)?;
    let mut found: [Option<Vector>; 4] = [None, None, None, None];
    for (name, col) in &cols {
        let Some(c) = INPUT_COLUMNS.iter().position(|c| c == name) else {
            return Err(StimulusError::new_err(format!(
                "{origin}: unknown column `{name}`: expected only t, depth_m, radius_m, t_ac"
            )));
        };
        // A pandas Series gives its values with to_numpy (a view for float64).
        let values = if col.hasattr("to_numpy")? {
            col.call_method0("to_numpy")?
        } else {
            col.clone()
        };
        found[c] = Some(values.extract::<Vector>().map_err(|e| {
            StimulusError::new_err(format!(
                "{origin}: column `{name}`: {e}, expected a 1-D column of numbers"
            ))
        })?);
    }
    let mut owned: [Vec<f64>; 4] = Default::default();
    for (i, f) in found.iter().enumerate() {
        if let Some(a) = f {
            if a.as_slice().is_err() {
                owned[i] = a.as_array().to_vec();
            }
        }
    }
    let view = |i: usize| -> Option<&[f64]> {
        found[i]
            .as_ref()
            .map(|a| a.as_slice().unwrap_or(owned[i].as_slice()))
    };
    let need = |i: usize| {
        view(i).ok_or_else(|| {
            StimulusError::new_err(format!(
                "{origin}: missing column `{}`: t and depth_m are required",
                INPUT_COLUMNS[i]
            ))
        })
    };
    let columns = Columns {
        t: need(0)?,
        depth_m: need(1)?,
        radius_m: view(2),
        t_ac: view(3),
    };
    let mut rows = Vec::with_capacity(columns.t.len());
    io::replay_columns(&columns, cfg, origin, |r| {
        rows.push(*r);
        Ok(())
    })
    .map_err(|e| replay_error(&e))?;
    Ok(rows)
}

fn replay_path(path: &std::path::Path, cfg: &ArnsConfig) -> Result<Vec<Row>, ReplayError> {
    let mut reader = StimulusReader::open(path)?;
    let mut rows = Vec::new();
    io::replay(&mut reader, cfg, |r| {
        rows.push(*r);
        Ok(())
    })?;
    Ok(rows)
}

/// The output columns as numpy arrays, in `OUTPUT_COLUMNS` order.
fn output_columns<'py>(py: Python<'py>, rows: &[Row]) -> Vec<(&'static str, Bound<'py, PyAny>)> {
    let f = |get: fn(&Row) -> f64| PyArray1::from_iter(py, rows.iter().map(get)).into_any();
    let u = |get: fn(&Row) -> u8| PyArray1::from_iter(py, rows.iter().map(get)).into_any();
    vec![
        ("t", f(|r| r.t_s)),
        ("depth_m", f(|r| r.depth_m)),
        ("r_delta", f(|r| r.r_delta)),
        ("r_eff", f(|r| r.r_eff)),
        ("r_v", f(|r| r.r_v)),
        ("p_sigma", f(|r| r.p_sigma)),
        ("xi", f(|r| r.xi)),
        ("pain_class", u(|r| r.pain_class.as_number())),
        ("thermal_class", u(|r| r.thermal_class.as_number())),
    ]
}

/// A numpy structured array of the output columns.
fn structured<'py>(py: Python<'py>, rows: &[Row]) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let cols = output_columns(py, rows);
    let dtype: Vec<(&str, &str)> = cols
        .iter()
        .map(|(n, _)| (*n, if n.ends_with("_class") { "u1" } else { "f8" }))
        .collect();
    let out = np.call_method1("empty", (rows.len(), dtype))?;
    for (name, col) in cols {
        out.set_item(name, col)?;
    }
    Ok(out)
}

/// Replays a recorded stimulus through the perception (tissue → spiking → interpretation):
/// the rows `arns replay` writes, bit for bit.
///
/// `stimulus`: a CSV path (str or os.PathLike, the `arns replay` input format), a numpy
/// structured array, a pandas DataFrame or a dict of 1-D columns, with columns `t` (s,
/// strictly increasing, uniform step), `depth_m` (m, ≥ 0) and optionally `radius_m` (m,
/// > 0, default 0.1) and `t_ac` (counts, default 1700); no other column. `config`: an
/// `arns.Config` (default: the paper's). `out`: also write the trace CSV there (the file
/// `arns replay --out` writes).
///
/// Returns the columns `t, depth_m, r_delta, r_eff, r_v, p_sigma, xi, pain_class,
/// thermal_class` (floats as float64, classes as uint8): a pandas DataFrame for a DataFrame
/// input, a numpy structured array otherwise. Bad input raises `arns.StimulusError` naming
/// the file and line (CSV) or the row (0-based) and the column.
#[pyfunction]
#[pyo3(signature = (stimulus, config = None, out = None))]
pub fn replay<'py>(
    py: Python<'py>,
    stimulus: &Bound<'py, PyAny>,
    config: Option<&Config>,
    out: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let default;
    let cfg = match config {
        Some(c) => &c.cfg,
        None => {
            default = ArnsConfig::default();
            &default
        }
    };
    let ty = stimulus.get_type();
    let is_frame = ty.name()?.extract::<String>()? == "DataFrame"
        && ty.module()?.extract::<String>()?.starts_with("pandas");
    let rows = if stimulus.is_instance_of::<PyString>() || stimulus.hasattr("__fspath__")? {
        let path: PathBuf = stimulus.extract()?;
        replay_path(&path, cfg).map_err(|e| replay_error(&e))?
    } else {
        let origin = if is_frame { "DataFrame" } else { "stimulus" };
        replay_table(stimulus, cfg, origin)?
    };
    if let Some(path) = out {
        io::write_rows(&path, &rows).map_err(|e| replay_error(&e))?;
    }
    if is_frame {
        let cols = PyDict::new(py);
        for (name, col) in output_columns(py, &rows) {
            cols.set_item(name, col)?;
        }
        return py.import("pandas")?.call_method1("DataFrame", (cols,));
    }
    structured(py, &rows)
}
