//! `arns.replay`: the perception on a recorded stimulus — a CSV file (as `arns replay`), a
//! numpy structured array, a pandas DataFrame or a dict of columns — and, with a scenario
//! (the resolved JSON `arns show S` prints), a whole-arm skin's stimulus CSV or a run's own
//! CSV (`arns run S --csv`, `arns_io::replay::run`), as `arns replay --scenario` replays them.

use std::path::{Path, PathBuf};

use arns_core::ArnsConfig;
use arns_io::csv_file::CsvFile;
use arns_io::replay::run::{self as run_csv, RunReader, SkinSetup};
use arns_io::replay::{
    self as io, skin, Columns, Field, ReplayError, Row, StimulusReader, INPUT_COLUMNS,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::arrays::Vector;
use crate::config::Config;
use crate::errors::{replay_error, value_error, StimulusError};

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

/// An output table filled field by field ([`Field`]): the skin and run replays' rows.
#[derive(Debug)]
struct Table {
    names: Vec<String>,
    floats: Vec<Vec<f64>>,
    classes: Vec<Vec<u8>>,
    /// Per column: a class column, and its index in `floats` or `classes`.
    kinds: Vec<(bool, usize)>,
    col: usize,
}

impl Table {
    fn new(names: Vec<String>) -> Self {
        Table {
            names,
            floats: Vec::new(),
            classes: Vec::new(),
            kinds: Vec::new(),
            col: 0,
        }
    }

    /// The next field of the current row (the first row fixes each column's kind).
    fn push(&mut self, f: Field) {
        if self.kinds.len() == self.col {
            let kind = match f {
                Field::Float(_) => (false, self.floats.len()),
                Field::Class(_) => (true, self.classes.len()),
            };
            if kind.0 {
                self.classes.push(Vec::new());
            } else {
                self.floats.push(Vec::new());
            }
            self.kinds.push(kind);
        }
        match (self.kinds[self.col], f) {
            ((false, i), Field::Float(v)) => self.floats[i].push(v),
            ((true, i), Field::Class(c)) => self.classes[i].push(c),
            // A field of another kind than its column's: the writers never give one.
            ((false, i), Field::Class(c)) => self.floats[i].push(f64::from(c)),
            ((true, i), Field::Float(_)) => self.classes[i].push(0),
        }
        self.col += 1;
    }

    fn end_row(&mut self) {
        self.col = 0;
    }

    fn rows(&self) -> usize {
        match self.kinds.first() {
            Some((false, i)) => self.floats[*i].len(),
            Some((true, i)) => self.classes[*i].len(),
            None => 0,
        }
    }

    /// Writes the table as `path` (`PATH.partial`, renamed when complete): the bytes the CLI
    /// writes for the same rows.
    fn write(&self, path: &Path) -> Result<(), ReplayError> {
        let err = |source| ReplayError::Write {
            file: path.display().to_string(),
            source,
        };
        let mut out = CsvFile::create(path, &self.names).map_err(err)?;
        let mut row = || -> std::io::Result<()> {
            for k in 0..self.rows() {
                for &(class, i) in &self.kinds {
                    let f = if class {
                        Field::Class(self.classes[i][k])
                    } else {
                        Field::Float(self.floats[i][k])
                    };
                    f.write(&mut out)?;
                }
                out.end_row()?;
            }
            Ok(())
        };
        if let Err(e) = row() {
            let _ = out.discard();
            return Err(err(e));
        }
        out.commit().map(|_| ()).map_err(err)
    }

    /// A numpy structured array of the columns (float64; classes uint8).
    fn structured<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let np = py.import("numpy")?;
        let dtype: Vec<(&str, &str)> = self
            .names
            .iter()
            .zip(&self.kinds)
            .map(|(n, (class, _))| (n.as_str(), if *class { "u1" } else { "f8" }))
            .collect();
        let out = np.call_method1("empty", (self.rows(), dtype))?;
        for (name, &(class, i)) in self.names.iter().zip(&self.kinds) {
            if class {
                out.set_item(name, PyArray1::from_slice(py, &self.classes[i]))?;
            } else {
                out.set_item(name, PyArray1::from_slice(py, &self.floats[i]))?;
            }
        }
        Ok(out)
    }
}

/// A scenario argument: the resolved JSON of `arns show S`, as a path or a dict. Returns its
/// setup and whether it is a whole-arm skin (`robot.patches`).
fn scenario_setup(scenario: &Bound<'_, PyAny>) -> PyResult<(SkinSetup, bool)> {
    let (text, origin) = if scenario.is_instance_of::<PyDict>() {
        let json = scenario.py().import("json")?;
        let kwargs = PyDict::new(scenario.py());
        kwargs.set_item("allow_nan", false)?;
        let text: String = json
            .call_method("dumps", (scenario,), Some(&kwargs))?
            .extract()?;
        (text, "scenario".to_owned())
    } else if scenario.is_instance_of::<PyString>() || scenario.hasattr("__fspath__")? {
        let path: PathBuf = scenario.extract()?;
        let file = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|source| {
            replay_error(&ReplayError::Read {
                file: file.clone(),
                source,
            })
        })?;
        (text, file)
    } else {
        return Err(value_error(
            "scenario: expected the resolved scenario JSON of `arns show S`, as a path (str or os.PathLike) or a dict".into(),
        ));
    };
    let setup = SkinSetup::from_scenario_json(&text, &origin).map_err(|e| replay_error(&e))?;
    let whole_arm = serde_json::from_str::<serde_json::Value>(&text)
        .ok()
        .and_then(|v| v.pointer("/robot/patches").cloned())
        .is_some_and(|p| p.as_object().is_some_and(|m| !m.is_empty()));
    Ok((setup, whole_arm))
}

/// A run's CSV through the skin perception of its scenario.
fn replay_run_path(path: &Path, setup: &SkinSetup) -> Result<Table, ReplayError> {
    let mut reader = RunReader::open(path, setup)?;
    let mut table = Table::new(run_csv::run_output_header(setup));
    run_csv::replay_run(&mut reader, setup, |rep, t, t_ac| {
        rep.fields(t, t_ac, |f| table.push(f));
        table.end_row();
        Ok(())
    })?;
    Ok(table)
}

/// A whole-arm skin's stimulus CSV (`depth_m.<patch>` columns).
fn replay_skin_path(path: &Path, setup: &SkinSetup) -> Result<Table, ReplayError> {
    let names = setup.patch_names();
    let specs: Vec<_> = setup.patches.iter().map(|(_, p)| p.clone()).collect();
    let mut reader = StimulusReader::open_patches(path, &names)?;
    let mut table = Table::new(skin::output_header(&names));
    skin::replay_skin(&mut reader, &setup.arns, &specs, |robot, rows| {
        skin::skin_fields(robot, rows, |f| table.push(f));
        table.end_row();
        Ok(())
    })?;
    Ok(table)
}

/// With a scenario: a run's CSV, or a whole-arm skin's stimulus CSV, as a table; `None` for
/// the one-patch stimulus (replayed with the scenario's `arns`).
fn replay_with_scenario(
    stimulus: &Bound<'_, PyAny>,
    setup: &SkinSetup,
    whole_arm: bool,
) -> PyResult<Option<Table>> {
    let path: Option<PathBuf> =
        if stimulus.is_instance_of::<PyString>() || stimulus.hasattr("__fspath__")? {
            Some(stimulus.extract()?)
        } else {
            None
        };
    let table = match path {
        Some(p) if run_csv::is_run_csv(&p) => replay_run_path(&p, setup),
        Some(p) if whole_arm => replay_skin_path(&p, setup),
        None if whole_arm => {
            return Err(StimulusError::new_err(
                "a whole-arm skin's stimulus (depth_m.<patch> columns) is replayed from a CSV path, not from arrays",
            ))
        }
        _ => return Ok(None),
    };
    table.map(Some).map_err(|e| replay_error(&e))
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
/// `scenario` (instead of `config`): the resolved scenario JSON that `arns show S` prints,
/// as a path or a dict (its `arns`, `timestep_s`, `robot.patches` / `robot.tissue_geoms` and
/// human resets are read, other fields ignored), as `arns replay --scenario S` takes it:
/// a run's own CSV path (`arns run S --csv`, recognised by its `felt_key.<patch>.<k>`
/// columns; every other column ignored) is replayed through the scenario's skin and gives
/// every patch's `pain_class.<patch>` of the run bit for bit; a whole-arm skin's stimulus CSV
/// path has `depth_m.<patch>` columns; otherwise the stimulus is one patch with the
/// scenario's `arns`.
///
/// Returns the columns `t, depth_m, r_delta, r_eff, r_v, p_sigma, xi, pain_class,
/// thermal_class` (floats as float64, classes as uint8): a pandas DataFrame for a DataFrame
/// input, a numpy structured array otherwise; for a run's CSV or a skin's stimulus the
/// columns of the CLI's output (`t, t_ac, …, pain_class.<patch>, …`) as a structured array.
/// Bad input raises `arns.StimulusError` naming the file and line (CSV) or the row (0-based)
/// and the column; a bad scenario `arns.ConfigError`.
#[pyfunction]
#[pyo3(signature = (stimulus, config = None, out = None, scenario = None))]
pub fn replay<'py>(
    py: Python<'py>,
    stimulus: &Bound<'py, PyAny>,
    config: Option<&Config>,
    out: Option<PathBuf>,
    scenario: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let default;
    let from_scenario;
    let cfg = match (config, scenario) {
        (Some(_), Some(_)) => {
            return Err(value_error(
                "config and scenario: give one (as `arns replay` takes --config or --scenario)"
                    .into(),
            ))
        }
        (Some(c), None) => &c.cfg,
        (None, Some(sc)) => {
            let (setup, whole_arm) = scenario_setup(sc)?;
            if let Some(table) = replay_with_scenario(stimulus, &setup, whole_arm)? {
                if let Some(path) = out {
                    table.write(&path).map_err(|e| replay_error(&e))?;
                }
                return table.structured(py);
            }
            from_scenario = setup.arns;
            &from_scenario
        }
        (None, None) => {
            default = ArnsConfig::default();
            &default
        }
    };
    let ty = stimulus.get_type();
    let is_frame = ty.name()?.extract::<String>()? == "DataFrame"
        && ty.module()?.extract::<String>()?.starts_with("pandas");
    let rows = if stimulus.is_instance_of::<PyString>() || stimulus.hasattr("__fspath__")? {
        let path: PathBuf = stimulus.extract()?;
        if run_csv::is_run_csv(&path) {
            return Err(StimulusError::new_err(format!(
                "{}: a run's CSV (it has felt_key.<patch>.<k> columns): replay it with scenario=, the resolved scenario it ran (`arns show S`)",
                path.display()
            )));
        }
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
