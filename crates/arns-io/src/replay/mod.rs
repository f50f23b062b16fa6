//! Sensor replay: the aRNS perception (tissue → spiking → interpretation, no MuJoCo, no
//! controller) on a recorded stimulus CSV. This is the stable file contract for users with a
//! real sensor (`arns replay`).
//!
//! # Input (stimulus CSV)
//! A header line, then one row per sample; columns in any order, separated by `,`
//! (surrounding spaces and a trailing `\r` are ignored):
//!
//! | column | unit | required | meaning |
//! |---|---|---|---|
//! | `t` | s | yes | sample time, strictly increasing with a uniform step T_s = t₁ − t₀ (each step within 1e-9 s of T_s) |
//! | `depth_m` | m | yes | penetration depth δ ≥ 0 (0 = no contact) |
//! | `radius_m` | m | no | object radius r_c > 0 of Eq. (2); default [`DEFAULT_RADIUS_M`] = 0.1 m |
//! | `t_ac` | BioTac counts | no | thermal signal T_AC; default [`DEFAULT_T_AC_COUNTS`] = 1700, the simulated sensor's baseline (no heat flux: no thermal stimulus) |
//!
//! Any other column is an error (a misspelt name is reported with the accepted ones). At
//! least two rows are needed (T_s). Values must be finite.
//! Errors name the file, the line (1-based, the header is line 1), the column, the value and
//! what was expected. Trailing blank lines are ignored; a blank line followed by data is an
//! error.
//!
//! # Output (trace CSV)
//! `t,depth_m,r_delta,r_eff,r_v,p_sigma,xi,pain_class,thermal_class`, one row per input row;
//! floats in Rust's shortest round-trip form (`{:?}`), so they read back bit for bit, and in
//! the same form as `arns run --csv` writes the same quantities. `t` and `depth_m` are the
//! input values; r(δ), r_eff, r_v (counts, counts, counts/s), p(σ) (counts), ξ; the pain
//! class 1..=4 (I..IV) and the thermal class 1 (normal) or 2 (hot).
//!
//! The perception steps once per row with T_s as its step. Without a controller, the return
//! to pain class I needs s = 0 only (see [`arns_core::Perception`]); in a closed-loop run it
//! also needs the controller's adaptations back at nominal, so a replayed pain class can go
//! back to I earlier than the run's (never later), while the spike columns are identical.
//!
//! # Configuration
//! The JSON of a scenario's `arns` section ([`ArnsConfig`]; sections may be left out and take
//! the paper's defaults; unknown fields are errors). Control and the thermal retraction are
//! not used by replay, but the whole configuration is validated: per-joint arrays
//! (`[176, 176, 100, …]`) must all have one length n (the scenario's joint count), and the
//! configuration is validated as for an n-joint robot (n = 1 when every per-joint value is a
//! scalar). A scenario's `arns` section can therefore be used as it is.
//!
//! # Other inputs
//! - A whole-arm skin's stimulus, one depth (and radius) column per patch: [`skin`].
//! - A run's own CSV (`arns run S --csv`), recognised by its `felt_key.<patch>.<k>` columns
//!   ([`run::is_run_csv`]): what every contact slot felt, fed to the same skin perception as
//!   in the run with the scenario's patches, step and human resets ([`run::SkinSetup`]);
//!   every column it does not need is ignored, and it gives every patch's class of the run
//!   bit for bit: [`run`].
//!
//! Memory is O(1) in the length of the recording: the input is streamed line by line.

use std::path::Path;

use arns_core::spiking::Channel;
use arns_core::{ArnsConfig, Perception};

use crate::atomic::{with_suffix, PARTIAL};
use crate::csv_file::CsvFile;

mod check;
mod config;
mod reader;
pub mod run;
pub mod skin;

pub use check::{check_depth, check_finite, check_radius, TimeCheck};
use config::config_error;
pub use config::{implied_joints, load_config, parse_config, validate_config};
pub use reader::StimulusReader;

/// Object radius r_c used when the stimulus has no `radius_m` column, m.
pub const DEFAULT_RADIUS_M: f64 = 0.1;

/// T_AC used when the stimulus has no `t_ac` column, counts: the baseline of the simulated
/// BioTac-like sensor (the simulation's `thermal_sensor.baseline_counts`), i.e. no thermal
/// stimulus.
pub const DEFAULT_T_AC_COUNTS: f64 = 1700.0;

/// Tolerance on the uniformity of the time step, s.
pub const DT_TOLERANCE_S: f64 = 1e-9;

/// The output header.
pub const OUTPUT_HEADER: &str = "t,depth_m,r_delta,r_eff,r_v,p_sigma,xi,pain_class,thermal_class";

/// The accepted input columns.
pub const INPUT_COLUMNS: [&str; 4] = ["t", "depth_m", "radius_m", "t_ac"];

/// A replay failure. Everything but [`ReplayError::Write`] is bad input (exit 2).
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The stimulus or configuration file cannot be opened or read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The file.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A problem with one line of the stimulus (header, field count, blank line).
    #[error("{file}: line {line}: {message}")]
    Line {
        /// The stimulus file.
        file: String,
        /// 1-based line number (header = 1).
        line: u64,
        /// The value and what was expected.
        message: String,
    },
    /// A bad value in one cell of the stimulus.
    #[error("{file}: line {line}, column `{column}`: {message}")]
    Value {
        /// The stimulus file.
        file: String,
        /// 1-based line number (header = 1).
        line: u64,
        /// The column name.
        column: String,
        /// The value and what was expected.
        message: String,
    },
    /// A bad value in one row of in-memory columns ([`replay_columns`]).
    #[error("{origin}: row {row}, column `{column}`: {message}")]
    Cell {
        /// What the columns came from (e.g. `DataFrame`).
        origin: String,
        /// 0-based row index.
        row: usize,
        /// The column name.
        column: String,
        /// The value and what was expected.
        message: String,
    },
    /// In-memory columns of the wrong shape ([`replay_columns`]).
    #[error("{origin}: {message}")]
    Columns {
        /// What the columns came from.
        origin: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A bad configuration file.
    #[error("{file}: {}{message}", if path.is_empty() { String::new() } else { format!("at `{path}`: ") })]
    Config {
        /// The configuration file.
        file: String,
        /// JSON path of the offending value (empty if none).
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The output cannot be written (runtime failure, exit 1).
    #[error("{file}: cannot write: {source}")]
    Write {
        /// The output file.
        file: String,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

impl ReplayError {
    /// True for errors in the user's input (exit code 2); false for output I/O (exit 1).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, ReplayError::Write { .. })
    }
}

/// One validated stimulus sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time, s.
    pub t_s: f64,
    /// Penetration depth δ ≥ 0, m.
    pub depth_m: f64,
    /// Object radius r_c > 0, m.
    pub radius_m: f64,
    /// T_AC, counts.
    pub t_ac_counts: f64,
}

/// One output row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Time, s (the input's).
    pub t_s: f64,
    /// Penetration depth, m (the input's).
    pub depth_m: f64,
    /// r(δ), Eq. (1), counts.
    pub r_delta: f64,
    /// Effective firing count r_eff, Eq. (11), counts.
    pub r_eff: f64,
    /// Velocity spiking r_v, Eq. (3), counts/s.
    pub r_v: f64,
    /// Stress spiking p(σ), Eq. (4), counts.
    pub p_sigma: f64,
    /// Repetitiveness ξ, Eq. (7).
    pub xi: f64,
    /// Pain class (1..=4 in the CSV).
    pub pain_class: arns_core::PainClass,
    /// Thermal class (1 = normal, 2 = hot in the CSV).
    pub thermal_class: arns_core::ThermalClass,
}

impl Row {
    /// The row of a perception's output `o` for the sample (`t_s`, `depth_m`).
    pub fn from_output(t_s: f64, depth_m: f64, o: &arns_core::PerceptionOutput) -> Self {
        Row {
            t_s,
            depth_m,
            r_delta: o.spikes[Channel::R],
            r_eff: o.r_eff,
            r_v: o.spikes[Channel::Rv],
            p_sigma: o.spikes[Channel::P],
            xi: o.spikes[Channel::Xi],
            pain_class: o.pain,
            thermal_class: o.thermal,
        }
    }

    /// Appends the row in the output format ([`OUTPUT_HEADER`]'s columns) and ends it.
    pub fn write_csv(&self, out: &mut CsvFile) -> std::io::Result<()> {
        self.write_fields(out)?;
        out.end_row()
    }

    /// Appends [`OUTPUT_HEADER`]'s fields without ending the row.
    pub fn write_fields(&self, out: &mut CsvFile) -> std::io::Result<()> {
        out.floats(&[
            self.t_s,
            self.depth_m,
            self.r_delta,
            self.r_eff,
            self.r_v,
            self.p_sigma,
            self.xi,
        ])?;
        let classes = [self.pain_class.as_number(), self.thermal_class.as_number()];
        out.ints(&classes.map(u64::from))
    }
}

/// One field of an output row: a float (written in shortest round-trip form) or a class
/// (1..=4, or thermal 1..=2). The skin and run outputs hand their rows out field by field
/// ([`skin::skin_fields`], [`run::RunReplayer::fields`]), so that the CSV writer and the
/// Python binding's arrays take the same values in the same order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Field {
    /// A float column.
    Float(f64),
    /// A class column.
    Class(u8),
}

impl Field {
    /// Appends the field to the current row of `out`.
    pub fn write(self, out: &mut CsvFile) -> std::io::Result<()> {
        match self {
            Field::Float(v) => out.floats(&[v]),
            Field::Class(c) => out.ints(&[u64::from(c)]),
        }
    }
}

/// What a replay (or a check) saw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// Data rows.
    pub rows: u64,
    /// Step T_s, s.
    pub dt_s: f64,
    /// First t, s.
    pub t_first_s: f64,
    /// Last t, s.
    pub t_last_s: f64,
}

/// The replayed perception: one [`Row`] per [`Sample`].
#[derive(Debug, Clone)]
pub struct Replayer {
    perception: Perception,
}

impl Replayer {
    /// A quiet perception with step `dt_s` (s) from a configuration validated for replay.
    pub fn new(cfg: &ArnsConfig, dt_s: f64) -> Result<Self, ReplayError> {
        let perception = Perception::new(cfg, implied_joints(cfg), dt_s)
            .map_err(|e| config_error("configuration", "", e.to_string()))?;
        Ok(Self { perception })
    }

    /// One step. The sample must be valid (as [`StimulusReader`] returns them); an invalid
    /// one gives `None` (the perception would have faulted into class IV).
    pub fn step(&mut self, s: &Sample) -> Option<Row> {
        let o = self.perception.step(s.depth_m, s.radius_m, s.t_ac_counts);
        if o.fault.is_some() {
            return None;
        }
        Some(Row::from_output(s.t_s, s.depth_m, &o))
    }
}

/// Replays a stimulus stream, handing each output row to `sink` (in order). Streams: memory
/// is O(1) in the number of rows.
pub fn replay<R: std::io::Read>(
    reader: &mut StimulusReader<R>,
    cfg: &ArnsConfig,
    mut sink: impl FnMut(&Row) -> Result<(), ReplayError>,
) -> Result<Stats, ReplayError> {
    let file = reader.file().to_owned();
    let Some(first) = reader.next_sample()? else {
        return Err(reader.too_short());
    };
    let first_line = reader.line();
    let Some(second) = reader.next_sample()? else {
        return Err(reader.too_short());
    };
    let second_line = reader.line();
    let dt = second.t_s - first.t_s;
    let mut rep = Replayer::new(cfg, dt)?;
    let mut last = second;
    let mut feed = |rep: &mut Replayer, s: &Sample, line: u64| -> Result<(), ReplayError> {
        let row = rep.step(s).ok_or_else(|| ReplayError::Line {
            file: file.clone(),
            line,
            message: "the perception rejected this sample (out-of-range stimulus)".into(),
        })?;
        sink(&row)
    };
    feed(&mut rep, &first, first_line)?;
    feed(&mut rep, &second, second_line)?;
    while let Some(s) = reader.next_sample()? {
        let line = reader.line();
        feed(&mut rep, &s, line)?;
        last = s;
    }
    Ok(Stats {
        rows: reader.rows(),
        dt_s: dt,
        t_first_s: first.t_s,
        t_last_s: last.t_s,
    })
}

/// A stimulus held in memory, one slice per input column (the CSV's columns, same units and
/// defaults: [`DEFAULT_RADIUS_M`], [`DEFAULT_T_AC_COUNTS`] for a missing optional column).
#[derive(Debug, Clone, Copy)]
pub struct Columns<'a> {
    /// `t`, s.
    pub t: &'a [f64],
    /// `depth_m`, m.
    pub depth_m: &'a [f64],
    /// `radius_m`, m.
    pub radius_m: Option<&'a [f64]>,
    /// `t_ac`, counts.
    pub t_ac: Option<&'a [f64]>,
}

impl Columns<'_> {
    /// Row `i` validated as the CSV reader validates a row (same checks in the same order,
    /// same messages), with `times` carrying the time checks across rows.
    fn sample(&self, i: usize, times: &mut TimeCheck, origin: &str) -> Result<Sample, ReplayError> {
        let err = |column: &str, message: String| ReplayError::Cell {
            origin: origin.to_owned(),
            row: i,
            column: column.to_owned(),
            message,
        };
        let get = |name: &str, xs: &[f64]| -> Result<f64, ReplayError> {
            let v = xs[i];
            check_finite(v).map_err(|m| err(name, m))?;
            Ok(v)
        };
        let t = get("t", self.t)?;
        let depth_m = get("depth_m", self.depth_m)?;
        check_depth(depth_m).map_err(|m| err("depth_m", m))?;
        let radius_m = match self.radius_m {
            Some(xs) => {
                let r = get("radius_m", xs)?;
                check_radius(r).map_err(|m| err("radius_m", m))?;
                r
            }
            None => DEFAULT_RADIUS_M,
        };
        let t_ac_counts = match self.t_ac {
            Some(xs) => get("t_ac", xs)?,
            None => DEFAULT_T_AC_COUNTS,
        };
        times.check(t).map_err(|m| err("t", m))?;
        Ok(Sample {
            t_s: t,
            depth_m,
            radius_m,
            t_ac_counts,
        })
    }
}

/// Replays in-memory columns (`origin` names them in messages), handing each output row to
/// `sink`: the rows [`replay`] gives for a CSV file of the same values.
pub fn replay_columns(
    cols: &Columns<'_>,
    cfg: &ArnsConfig,
    origin: &str,
    mut sink: impl FnMut(&Row) -> Result<(), ReplayError>,
) -> Result<Stats, ReplayError> {
    let n = cols.t.len();
    let lengths = [
        ("depth_m", Some(cols.depth_m.len())),
        ("radius_m", cols.radius_m.map(<[f64]>::len)),
        ("t_ac", cols.t_ac.map(<[f64]>::len)),
    ];
    for (name, len) in lengths {
        if let Some(len) = len.filter(|&l| l != n) {
            return Err(ReplayError::Columns {
                origin: origin.to_owned(),
                message: format!("column `{name}` has {len} rows, expected {n} (as `t`)"),
            });
        }
    }
    if n < 2 {
        return Err(ReplayError::Columns {
            origin: origin.to_owned(),
            message: format!(
                "{n} row(s), expected at least 2 (the step T_s = t[1] − t[0] needs two)"
            ),
        });
    }
    let mut times = TimeCheck::default();
    let first = cols.sample(0, &mut times, origin)?;
    let second = cols.sample(1, &mut times, origin)?;
    let dt = second.t_s - first.t_s;
    let mut rep = Replayer::new(cfg, dt)?;
    let mut last = first;
    for i in 0..n {
        let s = match i {
            0 => first,
            1 => second,
            _ => cols.sample(i, &mut times, origin)?,
        };
        let row = rep.step(&s).ok_or_else(|| ReplayError::Cell {
            origin: origin.to_owned(),
            row: i,
            column: "depth_m".into(),
            message: "the perception rejected this sample (out-of-range stimulus)".into(),
        })?;
        sink(&row)?;
        last = s;
    }
    Ok(Stats {
        rows: n as u64,
        dt_s: dt,
        t_first_s: first.t_s,
        t_last_s: last.t_s,
    })
}

/// Writes replayed rows to `output` in the trace format ([`OUTPUT_HEADER`]) as `OUTPUT.partial`,
/// renamed to `OUTPUT` when all are written (the file `arns replay --out` writes).
pub fn write_rows(output: &Path, rows: &[Row]) -> Result<(), ReplayError> {
    let out_name = output.display().to_string();
    let mut out =
        CsvFile::create(output, OUTPUT_HEADER.split(',')).map_err(|source| ReplayError::Write {
            file: with_suffix(output, PARTIAL).display().to_string(),
            source,
        })?;
    let write_err = |source| ReplayError::Write {
        file: out_name.clone(),
        source,
    };
    for row in rows {
        if let Err(e) = row.write_csv(&mut out) {
            let _ = out.discard();
            return Err(write_err(e));
        }
    }
    out.commit().map(|_| ()).map_err(write_err)
}

/// Validates a stimulus file completely without replaying it (`arns replay --dt-check`).
pub fn check_file(input: &Path) -> Result<Stats, ReplayError> {
    check_reader(StimulusReader::open(input)?, 1)
}

/// [`check_file`] for a stimulus of several patches ([`StimulusReader::with_patches`]).
pub fn check_file_patches(input: &Path, patches: &[&str]) -> Result<Stats, ReplayError> {
    check_reader(StimulusReader::open_patches(input, patches)?, patches.len())
}

fn check_reader<R: std::io::Read>(
    mut reader: StimulusReader<R>,
    patches: usize,
) -> Result<Stats, ReplayError> {
    let (mut depth, mut radius) = (vec![0.0; patches], vec![0.0; patches]);
    let mut first = None;
    let mut last = None;
    while let Some((t, _)) = reader.next_row(&mut depth, &mut radius)? {
        first.get_or_insert(t);
        last = Some(t);
    }
    match (first, last, reader.dt_s()) {
        (Some(a), Some(b), Some(dt)) if reader.rows() >= 2 => Ok(Stats {
            rows: reader.rows(),
            dt_s: dt,
            t_first_s: a,
            t_last_s: b,
        }),
        _ => Err(reader.too_short()),
    }
}

/// The error of a failed write to the trace `output`.
pub(crate) fn write_error(output: &Path) -> impl Fn(std::io::Error) -> ReplayError + '_ {
    move |source| ReplayError::Write {
        file: output.display().to_string(),
        source,
    }
}

/// Writes a trace: creates `OUTPUT.partial` with `header`, lets `fill` write the rows, and
/// renames the file to `OUTPUT` when `fill` succeeds; on any error the partial file is
/// removed, so no file that looks complete is left.
pub(crate) fn write_trace(
    output: &Path,
    header: impl IntoIterator<Item = String>,
    fill: impl FnOnce(&mut CsvFile) -> Result<Stats, ReplayError>,
) -> Result<Stats, ReplayError> {
    let mut out = CsvFile::create(output, header).map_err(|source| ReplayError::Write {
        file: with_suffix(output, PARTIAL).display().to_string(),
        source,
    })?;
    match fill(&mut out) {
        Ok(stats) => out.commit().map(|_| stats).map_err(|e| {
            let _ = std::fs::remove_file(with_suffix(output, PARTIAL));
            write_error(output)(e)
        }),
        Err(e) => {
            // The reader's or the writer's error is the one reported; removing the partial
            // file is best effort.
            let _ = out.discard();
            Err(e)
        }
    }
}

/// Replays `input` into `output`: writes `OUTPUT.partial` and renames it to `OUTPUT` on
/// success; on any error the partial file is removed, so no file that looks complete is left.
pub fn replay_file(input: &Path, output: &Path, cfg: &ArnsConfig) -> Result<Stats, ReplayError> {
    let mut reader = StimulusReader::open(input)?;
    let header = OUTPUT_HEADER.split(',').map(str::to_owned);
    write_trace(output, header, |out| {
        replay(&mut reader, cfg, |row| {
            row.write_csv(out).map_err(write_error(output))
        })
    })
}
