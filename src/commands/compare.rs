//! `arns compare SCENARIO [--out DIR]`: run a scenario once with the aRNS and once with the
//! baseline threshold reflex (`harness::baseline`), and tabulate what each did.
//!
//! Writes `DIR/arns.csv`, `DIR/baseline.csv` (the usual CSV traces), `DIR/compare.json` and
//! `DIR/compare.md`, and prints the table. Every number of the table is computed in memory,
//! as each run goes, from the step records its CSV recorder writes ([`MetricsRecorder`], a
//! recorder beside the CSV's; the files are not read back). The definitions are stated on
//! the CSV's columns ([`DEFINITIONS`], `arns compare --help`), so every number can be
//! recomputed from the two files; for a whole-arm skin the depth, force and contact are the
//! whole skin's (the deepest patch, the sum of the patches' forces).
//!
//! With `--connect`/`--spawn` the two runs are stepped in lockstep
//! ([`harness::run::run_lockstep`]) and streamed as one live recording with `arns/…` and
//! `baseline/…` subtrees, shown side by side ([`arns_rerun::RerunRecorder::create_side_by_side`];
//! a whole-arm skin's columns have each run's skin views, as a single run's recording: the
//! per-patch plots and pain lanes); the metrics recorders are fed the same records as the
//! CSV recorders there, so the files and the table are the same as without.
//!
//! Exit codes: 0 both runs completed, 1 a run failed (diverged, MuJoCo error, I/O; the table
//! is still written from the steps it recorded), 2 bad input (scenario, model, output
//! directory).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use harness::baseline::{BaselineConfig, Reaction};
use harness::catalog::Loaded;
use harness::prepare::Prepared;
use harness::record::csv::CsvRecorder;
use harness::record::{Event, PainClass, Recorder, StepRecord};
use harness::run::{self, RunOptions};
use harness::scenario::ControllerKind;
use harness::simulation::Status;
use serde::Serialize;

use super::live::{LiveArgs, Pace};
use super::{bad_input, dir_name, runtime, Failure};
use crate::CATALOG;

/// Position tolerance of "returned to the task": 0.1° per joint, rad.
pub const RETURN_POSITION_TOL_RAD: f64 = 0.1 * std::f64::consts::PI / 180.0;
/// Speed tolerance of "returned to the task" (finite difference of q), rad/s.
pub const RETURN_SPEED_TOL_RAD_PER_S: f64 = 0.01;

/// Arguments of `arns compare`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Runs SCENARIO with the aRNS (\"controller\": \"arns\") and with the baseline threshold reflex \
(\"controller\": {\"baseline\": {...}}; the scenario's own baseline parameters if it sets \
them, else the defaults), and writes DIR/arns.csv, DIR/baseline.csv, DIR/compare.json and \
DIR/compare.md. Every number is computed from each run's step records as it runs (the rows \
of its CSV file, which is not read back), so it can be recomputed from the two CSV files:
  peak force / depth    max of force_n / depth_m over all rows (a whole-arm skin: of the sum of
                        its force_n.<patch> columns / the largest depth_m.<patch>)
  time in contact       (rows with depth_m > 0) × T_s (a skin: any depth_m.<patch> > 0)
  time to return        from the first row after the last contact row to the first row from \
which on, to the end of the run, max_i |q_i − q_task,i| < 0.1° and \
max_i |q_i(k) − q_i(k−1)| / T_s < 0.01 rad/s (q_task = the qd_i of the first row); \
none if the run ends in contact, has no contact, or never settles
  final state           aRNS: pain class of the last row; baseline: task (last qd = q_task), \
returning (qd moved in the last step), else stopped (reaction stop) / holding (retract)
With --connect or --spawn the two simulations are stepped in lockstep and streamed as one \
live recording, arns/… and baseline/… side by side (a whole-arm skin: with each run's \
per-patch plots and pain lanes); the files are the same.
Exit codes: 0 both runs completed, 1 a run failed, 2 bad input (also: viewer unreachable).")]
pub struct Args {
    /// Scenario file (JSON) or embedded scenario name (see `arns list`).
    pub scenario: String,
    /// Output directory [default: compare-<scenario name>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub live: LiveArgs,
}

/// One row of the table: what one run did ([`MetricsRecorder::metrics`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// `arns` or `baseline`.
    pub controller: String,
    /// The CSV file (name inside the output directory).
    pub csv: String,
    /// How the run ended (`completed`, `diverged`, `failed`, `interrupted`).
    pub status: String,
    /// max force_n, N.
    pub peak_force_n: f64,
    /// max depth_m, m.
    pub peak_depth_m: f64,
    /// (rows with depth_m > 0) × T_s, s.
    pub time_in_contact_s: f64,
    /// t of the first row after the last contact row, s (None: no contact, or in contact at
    /// the end).
    pub last_contact_end_s: Option<f64>,
    /// Time from `last_contact_end_s` to the settled return to the task, s.
    pub time_to_return_s: Option<f64>,
    /// Highest pain_class in the trace (always 1 for the baseline).
    pub max_pain_class: PainClass,
    /// `pain I`…`pain IV` (aRNS); `task`, `returning`, `stopped`, `holding` (baseline).
    pub final_state: String,
}

/// The whole skin's penetration depth and normal force in one step: the deepest of the
/// patches' depths and the sum of their forces, in patch order (a record without patches:
/// its leading `depth_m`, `force_n`).
///
/// These are the values of the CSV's columns (written in shortest round-trip form, so a
/// value read back is the same f64): for a whole-arm skin the largest `depth_m.<patch>` and
/// the sum of the `force_n.<patch>` columns, for the one fingertip its leading `depth_m` and
/// `force_n` (`patches[0]`, the same values). The record's own [`StepRecord::skin`] has the
/// same depth, but sums its force over the contacts in their (deepest first) order, which
/// can differ from the sum by patch in the last bit when several patches are touched.
fn skin_depth_force(r: &StepRecord<'_>) -> (f64, f64) {
    if r.patches.is_empty() {
        return (r.depth_m, r.force_n);
    }
    let depth = r.patches.iter().fold(0.0_f64, |m, p| m.max(p.depth_m));
    let force = r.patches.iter().map(|p| p.force_n).sum();
    (depth, force)
}

/// Computes one run's table row from its step records as the run goes: a [`Recorder`] fed
/// the records its [`CsvRecorder`] writes, row for row, so that every number is the one its
/// definition ([`DEFINITIONS`], `arns compare --help`) gives on the CSV's columns, without
/// reading the file back. Per record (= CSV row): t = `t_s`, depth and force =
/// [`skin_depth_force`], q_i = `q`, qd_i = `q_d`, pain_class = `pain_class`.
///
/// Its memory does not grow with the run: the time to return is the later of the row
/// after the last contact and the first row of the settled rows that reach the last row,
/// both kept as they happen.
#[derive(Debug)]
pub struct MetricsRecorder {
    /// Control step T_s, s.
    dt_s: f64,
    rows: usize,
    peak_force_n: f64,
    peak_depth_m: f64,
    contact_rows: usize,
    /// Index of the last row in contact.
    last_contact: Option<usize>,
    /// (index, t) of the row after the last row in contact; `None` while in contact or
    /// before any contact.
    contact_end: Option<(usize, f64)>,
    /// (index, t) of the first row of the settled rows that reach the last row; `None`
    /// when the last row is not settled.
    settled_from: Option<(usize, f64)>,
    max_pain_class: PainClass,
    last_pain_class: PainClass,
    /// q_task: the qd of the first row.
    q_task: Vec<f64>,
    /// q and qd of the last row.
    q_last: Vec<f64>,
    qd_last: Vec<f64>,
    /// Whether qd changed between the last two rows.
    qd_changed: bool,
}

impl MetricsRecorder {
    /// A recorder for a run with control step `dt_s`.
    pub fn new(dt_s: f64) -> Self {
        Self {
            dt_s,
            rows: 0,
            peak_force_n: 0.0,
            peak_depth_m: 0.0,
            contact_rows: 0,
            last_contact: None,
            contact_end: None,
            settled_from: None,
            max_pain_class: PainClass::I,
            last_pain_class: PainClass::I,
            q_task: Vec::new(),
            q_last: Vec::new(),
            qd_last: Vec::new(),
            qd_changed: false,
        }
    }

    /// Whether row `k` with joint positions `q` is settled: at the task within
    /// [`RETURN_POSITION_TOL_RAD`] and, against the row before, slower than
    /// [`RETURN_SPEED_TOL_RAD_PER_S`] in every joint (never the first row).
    fn settled(&self, k: usize, q: &[f64]) -> bool {
        k >= 1
            && q.iter()
                .zip(&self.q_task)
                .all(|(q, t)| (q - t).abs() < RETURN_POSITION_TOL_RAD)
            && q.iter()
                .zip(&self.q_last)
                .all(|(a, b)| ((a - b) / self.dt_s).abs() < RETURN_SPEED_TOL_RAD_PER_S)
    }

    /// The table row of the run recorded so far, named `controller`, with its CSV file
    /// `csv`, its status name, and (`baseline`) the reaction of the baseline run, `None` for
    /// the aRNS.
    pub fn metrics(
        &self,
        controller: &str,
        csv: &Path,
        baseline: Option<Reaction>,
        status: &str,
    ) -> Metrics {
        // From the row after the last contact to the first row from which on every row to
        // the end is settled (that row itself when the settled rows began earlier).
        let time_to_return_s = self.contact_end.and_then(|(k0, t0)| {
            self.settled_from
                .map(|(k, t)| if k >= k0 { t } else { t0 })
                .map(|t| t - t0)
        });
        let final_state = match (baseline, self.rows) {
            (_, 0) => "empty".to_owned(),
            (None, _) => format!("pain {}", self.last_pain_class),
            (Some(reaction), _) => {
                if self.qd_last == self.q_task {
                    "task".to_owned()
                } else if self.qd_changed {
                    "returning".to_owned()
                } else {
                    match reaction {
                        Reaction::Stop => "stopped".to_owned(),
                        Reaction::Retract => "holding".to_owned(),
                    }
                }
            }
        };
        Metrics {
            controller: controller.to_owned(),
            csv: csv
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            status: status.to_owned(),
            peak_force_n: self.peak_force_n,
            peak_depth_m: self.peak_depth_m,
            time_in_contact_s: self.contact_rows as f64 * self.dt_s,
            last_contact_end_s: self.contact_end.map(|(_, t)| t),
            time_to_return_s,
            max_pain_class: self.max_pain_class,
            final_state,
        }
    }
}

impl Recorder for MetricsRecorder {
    fn record_step(&mut self, r: &StepRecord<'_>) -> std::io::Result<()> {
        let k = self.rows;
        let (depth, force) = skin_depth_force(r);
        self.peak_force_n = self.peak_force_n.max(force);
        self.peak_depth_m = self.peak_depth_m.max(depth);
        if depth > 0.0 {
            self.contact_rows += 1;
            self.last_contact = Some(k);
            self.contact_end = None;
        } else if k >= 1 && self.last_contact == Some(k - 1) {
            self.contact_end = Some((k, r.t_s));
        }
        if k == 0 {
            self.q_task.extend_from_slice(r.q_d);
        }
        self.settled_from = if self.settled(k, r.q) {
            self.settled_from.or(Some((k, r.t_s)))
        } else {
            None
        };
        self.qd_changed = k >= 1 && self.qd_last.as_slice() != r.q_d;
        self.q_last.clear();
        self.q_last.extend_from_slice(r.q);
        self.qd_last.clear();
        self.qd_last.extend_from_slice(r.q_d);
        self.max_pain_class = self.max_pain_class.max(r.pain_class);
        self.last_pain_class = r.pain_class;
        self.rows += 1;
        Ok(())
    }

    fn record_event(&mut self, _ev: &Event) -> std::io::Result<()> {
        Ok(())
    }

    fn finish(&mut self, _complete: bool) -> std::io::Result<()> {
        Ok(())
    }
}

/// `compare.json`.
#[derive(Debug, Serialize)]
struct Report {
    scenario: String,
    timestep_s: f64,
    baseline: BaselineConfig,
    return_position_tol_rad: f64,
    return_speed_tol_rad_per_s: f64,
    definitions: Definitions,
    rows: Vec<Metrics>,
}

#[derive(Debug, Serialize)]
struct Definitions {
    peak_force_n: &'static str,
    peak_depth_m: &'static str,
    time_in_contact_s: &'static str,
    time_to_return_s: &'static str,
    final_state: &'static str,
}

const DEFINITIONS: Definitions = Definitions {
    peak_force_n: "max of the force_n column (with skin patches: of the sum of the \
        force_n.<patch> columns)",
    peak_depth_m: "max of the depth_m column (with skin patches: of the largest \
        depth_m.<patch>)",
    time_in_contact_s: "number of rows with depth_m > 0 (with skin patches: any \
        depth_m.<patch> > 0), times timestep_s",
    time_to_return_s: "t[k*] - t[k0]: k0 = first row after the last row with depth_m > 0; k* = \
        first row >= k0 from which on every row k has max_i |q_i - q_task,i| < \
        return_position_tol_rad and max_i |q_i[k] - q_i[k-1]| / timestep_s < \
        return_speed_tol_rad_per_s, q_task = the qd_i of the first row; null if there is no \
        contact, the run ends in contact, or the last row is not settled",
    final_state: "aRNS: pain class of the last row; baseline: task (last qd == q_task), \
        returning (qd changed in the last step), else stopped (reaction stop) or holding \
        (reaction retract)",
};

fn opt(v: Option<f64>, prec: usize) -> String {
    v.map_or_else(|| "—".to_owned(), |x| format!("{x:.prec$}"))
}

fn table(rows: &[Metrics]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| controller | peak force (N) | peak depth (m) | time in contact (s) | time to return (s) | final state | max pain class |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---|---:|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.6} | {:.3} | {} | {} | {} |",
            r.controller,
            r.peak_force_n,
            r.peak_depth_m,
            r.time_in_contact_s,
            opt(r.time_to_return_s, 3),
            r.final_state,
            r.max_pain_class,
        );
    }
    s
}

/// What one run left: how it ended, its CSV's final path, its table row's recorder.
struct RunResult {
    status: Status,
    csv: PathBuf,
    metrics: MetricsRecorder,
}

/// Run one prepared scenario into `csv` and its metrics.
fn run_one(prep: &Prepared, csv: &Path, opts: &RunOptions<'_>) -> Result<RunResult, Failure> {
    let mut rec = csv_recorder(prep, csv)?;
    let mut metrics = MetricsRecorder::new(prep.scenario.timestep_s);
    let summary = {
        let mut sinks: [&mut dyn Recorder; 2] = [&mut rec, &mut metrics];
        run::run(prep, &mut sinks, opts)
            .with_context(|| format!("writing {}", csv.display()))
            .map_err(runtime)?
    };
    Ok(RunResult {
        status: summary.status,
        csv: rec.final_path().to_path_buf(),
        metrics,
    })
}

fn csv_recorder(prep: &Prepared, csv: &Path) -> Result<CsvRecorder, Failure> {
    CsvRecorder::for_scenario(csv, prep)
        .with_context(|| format!("{}", csv.display()))
        .map_err(bad_input)
}

/// The runs `(label, prep)` stepped in lockstep into their CSVs, their metrics and one
/// side-by-side live recording (one root entity per label), paced by `pace`; what each run
/// left.
fn run_live(
    runs: &[(&str, &Prepared)],
    out: &Path,
    target: arns_rerun::live::LiveTarget,
    mut pace: Pace,
    opts: &RunOptions<'_>,
) -> Result<Vec<RunResult>, Failure> {
    let described = runs
        .iter()
        .map(|(_, prep)| crate::recording_meta_scene(prep))
        .collect::<Result<Vec<_>, _>>()?;
    let parts: Vec<arns_rerun::Part<'_>> = runs
        .iter()
        .zip(&described)
        .map(|((label, _), (meta, scene))| arns_rerun::Part {
            root: label,
            meta,
            scene,
        })
        .collect();
    let mut csvs = runs
        .iter()
        .map(|(label, prep)| csv_recorder(prep, &out.join(format!("{label}.csv"))))
        .collect::<Result<Vec<_>, _>>()?;
    let mut metrics: Vec<MetricsRecorder> = runs
        .iter()
        .map(|(_, prep)| MetricsRecorder::new(prep.scenario.timestep_s))
        .collect();
    let dest = arns_rerun::Destination {
        live: Some(target),
        ..arns_rerun::Destination::default()
    };
    let name = format!("compare-{}", runs[0].1.scenario.name);
    let mut recorders = match arns_rerun::RerunRecorder::create_side_by_side(
        &dest,
        &name,
        &parts,
        crate::POSE_RATE_HZ,
    ) {
        Ok(r) => r,
        Err(e) => {
            for c in csvs {
                let _ = c.discard();
            }
            return Err(bad_input(anyhow::Error::new(e).context("--connect")));
        }
    };
    let handle = recorders.first().and_then(|r| r.live_handle());
    let summaries = {
        let mut lockstep = Vec::with_capacity(runs.len());
        let mut pace = Some(&mut pace);
        for ((((_, prep), csv), m), rec) in runs
            .iter()
            .zip(&mut csvs)
            .zip(&mut metrics)
            .zip(&mut recorders)
        {
            let mut sinks: Vec<&mut dyn Recorder> = vec![csv, m, rec];
            // One pacer: the runs advance together.
            if let Some(p) = pace.take() {
                sinks.push(p);
            }
            lockstep.push((*prep, sinks));
        }
        run::run_lockstep(lockstep, opts)
            .context("writing the traces")
            .map_err(runtime)?
    };
    drop(recorders);
    super::live::report(&pace, handle.as_ref());
    Ok(summaries
        .into_iter()
        .zip(&csvs)
        .zip(metrics)
        .map(|((s, c), metrics)| RunResult {
            status: s.status,
            csv: c.final_path().to_path_buf(),
            metrics,
        })
        .collect())
}

/// The runs `(label, prep)` one after the other into their CSVs and metrics; an interrupted
/// run is the last (the next is not started). What each run left.
fn run_in_turn(
    runs: &[(&str, &Prepared)],
    out: &Path,
    opts: &RunOptions<'_>,
) -> Result<Vec<RunResult>, Failure> {
    let mut results = Vec::with_capacity(runs.len());
    for (label, prep) in runs {
        let result = run_one(prep, &out.join(format!("{label}.csv")), opts)?;
        let stop = matches!(result.status, Status::Interrupted { .. });
        results.push(result);
        if stop {
            break;
        }
    }
    Ok(results)
}

/// Writes `compare.json` and `compare.md` into `out`; returns the table.
fn write_report(out: &Path, report: &Report) -> Result<String, Failure> {
    let (name, dt) = (&report.scenario, report.timestep_s);
    let t = table(&report.rows);
    let b = &report.baseline;
    let mut md = format!(
        "# aRNS vs. baseline: {name}\n\nBaseline: threshold reflex, force > {} N or ‖J_cᵀF‖ > {} N·m → {} \
         (retract {} m), return after {} s without contact over {} s. Traces: arns.csv, baseline.csv \
         (T_s = {dt} s).\n\n{t}\n",
        b.force_threshold_n,
        b.torque_threshold_nm,
        b.reaction.name(),
        b.retract_m,
        b.hold_s,
        b.return_s,
    );
    md.push_str(
        "Time to return: from the first row after the last contact row until, from then on, \
         max_i |q_i − q_task,i| < 0.1° and max_i |Δq_i|/T_s < 0.01 rad/s (q_task = first row's qd); \
         — = no contact, in contact at the end, or not settled by the end.\n",
    );
    let json = serde_json::to_string_pretty(&report).map_err(runtime)?;
    arns_io::atomic::write(&out.join("compare.json"), (json + "\n").as_bytes())
        .with_context(|| format!("{}", out.join("compare.json").display()))
        .map_err(runtime)?;
    arns_io::atomic::write(&out.join("compare.md"), md.as_bytes())
        .with_context(|| format!("{}", out.join("compare.md").display()))
        .map_err(runtime)?;
    Ok(t)
}

/// Entry point.
pub fn main(args: Args) -> Result<u8, Failure> {
    let loaded = CATALOG.load_scenario(&args.scenario).map_err(bad_input)?;
    let baseline_cfg = match loaded.scenario.controller {
        ControllerKind::Baseline(c) => c,
        ControllerKind::Arns => BaselineConfig::default(),
    };
    let variant = |kind: ControllerKind| {
        let mut scenario = loaded.scenario.clone();
        scenario.controller = kind;
        Prepared::new(
            &CATALOG,
            Loaded {
                scenario,
                origin: loaded.origin.clone(),
            },
        )
        .map_err(bad_input)
    };
    let prep_arns = variant(ControllerKind::Arns)?;
    let prep_base = variant(ControllerKind::Baseline(baseline_cfg))?;
    let name = loaded.scenario.name.clone();
    let dt = loaded.scenario.timestep_s;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("compare-{}", dir_name(&name))));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("--out {}: cannot create the directory", out.display()))
        .map_err(bad_input)?;
    crate::check_writable(&out.join("compare.json"), "--out")?;

    // SIGINT/SIGTERM stop the running simulation at a step boundary (its CSV is kept as
    // `.incomplete`); the other is not started (lockstep: stopped at the same step) and no
    // report is written.
    let pace_factor = args.live.pace_factor()?;
    // Before any file exists: an unreachable viewer is bad input and leaves nothing behind.
    let target = args.live.target(&format!("compare-{name}"), pace_factor)?;
    let signal = crate::commands::interrupt_flag()?;
    let opts = RunOptions {
        interrupt: Some(&signal),
    };
    let runs = [
        ("arns", &prep_arns, None),
        ("baseline", &prep_base, Some(baseline_cfg.reaction)),
    ];
    let results = match target {
        Some(target) => run_live(
            &[("arns", &prep_arns), ("baseline", &prep_base)],
            &out,
            target,
            Pace::new(pace_factor, loaded.scenario.duration_s),
            &opts,
        )?,
        None => run_in_turn(
            &[("arns", &prep_arns), ("baseline", &prep_base)],
            &out,
            &opts,
        )?,
    };
    let mut rows = Vec::new();
    let mut all_ok = true;
    for (
        (label, _, reaction),
        RunResult {
            status,
            csv,
            metrics,
        },
    ) in runs.iter().zip(&results)
    {
        if let Status::Interrupted { t, signal } = status {
            eprintln!(
                "{label}: interrupted at t = {t:.4} s; trace kept as {}, no comparison written",
                csv.display()
            );
            return Ok(128 + *signal as u8);
        }
        all_ok &= *status == Status::Completed;
        if let Status::Diverged { t, reason } = status {
            eprintln!("{label}: diverged at t = {t:.4} s: {reason}");
        } else if let Status::Failed { t, message } = status {
            eprintln!("{label}: failed at t = {t:.4} s: {message}");
        }
        rows.push(metrics.metrics(label, csv, *reaction, status.kind()));
    }

    let report = Report {
        scenario: name.clone(),
        timestep_s: dt,
        baseline: baseline_cfg,
        return_position_tol_rad: RETURN_POSITION_TOL_RAD,
        return_speed_tol_rad_per_s: RETURN_SPEED_TOL_RAD_PER_S,
        definitions: DEFINITIONS,
        rows,
    };
    let t = write_report(&out, &report)?;
    let b = &baseline_cfg;
    println!("scenario {name}: aRNS vs. baseline ({})", b.reaction.name());
    print!("{t}");
    println!(
        "  written: {}/{{arns.csv, baseline.csv, compare.json, compare.md}}",
        out.display()
    );
    Ok(if all_ok { 0 } else { 1 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use harness::record::{PatchReading, SpikeState, ThermalClass};

    /// One step of a synthetic run: depth, force, pain class, q, qd.
    struct Row {
        t: f64,
        patches: Vec<PatchReading>,
        pain: PainClass,
        q: Vec<f64>,
        qd: Vec<f64>,
    }

    fn record(k: usize, r: &Row) -> StepRecord<'_> {
        let first = r.patches.first().copied().unwrap_or_default();
        StepRecord {
            step: k as u64,
            t_s: r.t,
            depth_m: first.depth_m,
            force_n: first.force_n,
            stress_pa: 0.0,
            skin: PatchReading::default(),
            t_ac: 0.0,
            spikes: SpikeState::default(),
            r_eff: 0.0,
            pain_class: r.pain,
            patch_classes: &[],
            patches: &r.patches,
            skin_contacts: &[],
            overflow: &[],
            felt: &[],
            thermal_class: ThermalClass::Normal,
            q: &r.q,
            q_d: &r.qd,
            k_d: &r.q,
            tau_ff: &r.q,
            tau: &r.q,
            saturated: 0,
            contact: None,
            xpos: &[],
            xquat: &[],
        }
    }

    /// The metrics of the whole trace at once, as `arns compare` computed them from the CSV
    /// it read back before it had [`MetricsRecorder`] (the same steps, on rows in memory).
    fn whole_trace(rows: &[Row], dt_s: f64, baseline: Option<Reaction>) -> Metrics {
        let n = rows.len();
        let depth: Vec<f64> = rows
            .iter()
            .map(|r| r.patches.iter().fold(0.0_f64, |m, p| m.max(p.depth_m)))
            .collect();
        let force: Vec<f64> = rows
            .iter()
            .map(|r| r.patches.iter().map(|p| p.force_n).sum())
            .collect();
        let peak_force_n = force.iter().fold(0.0_f64, |m, v| m.max(*v));
        let peak_depth_m = depth.iter().fold(0.0_f64, |m, v| m.max(*v));
        let contact_rows = depth.iter().filter(|d| **d > 0.0).count();
        let last_contact = depth.iter().rposition(|d| *d > 0.0);
        let end_row = last_contact.map(|k| k + 1).filter(|&k| k < n);
        let q_task: &[f64] = rows.first().map_or(&[], |r| r.qd.as_slice());
        let settled = |k: usize| {
            k >= 1
                && rows[k]
                    .q
                    .iter()
                    .zip(q_task)
                    .all(|(q, t)| (q - t).abs() < RETURN_POSITION_TOL_RAD)
                && rows[k]
                    .q
                    .iter()
                    .zip(&rows[k - 1].q)
                    .all(|(a, b)| ((a - b) / dt_s).abs() < RETURN_SPEED_TOL_RAD_PER_S)
        };
        let time_to_return_s = end_row.and_then(|k0| {
            let mut k = n;
            while k > k0 && settled(k - 1) {
                k -= 1;
            }
            (k < n).then(|| rows[k].t - rows[k0].t)
        });
        let final_state = match (baseline, n) {
            (_, 0) => "empty".to_owned(),
            (None, _) => format!("pain {}", rows[n - 1].pain),
            (Some(reaction), _) => {
                let last = &rows[n - 1].qd;
                if last.as_slice() == q_task {
                    "task".to_owned()
                } else if n >= 2 && rows[n - 2].qd != *last {
                    "returning".to_owned()
                } else {
                    match reaction {
                        Reaction::Stop => "stopped".to_owned(),
                        Reaction::Retract => "holding".to_owned(),
                    }
                }
            }
        };
        Metrics {
            controller: "x".to_owned(),
            csv: "x.csv".to_owned(),
            status: "completed".to_owned(),
            peak_force_n,
            peak_depth_m,
            time_in_contact_s: contact_rows as f64 * dt_s,
            last_contact_end_s: end_row.map(|k| rows[k].t),
            time_to_return_s,
            max_pain_class: rows.iter().map(|r| r.pain).max().unwrap_or(PainClass::I),
            final_state,
        }
    }

    #[test]
    fn metrics_recorder_matches_the_whole_trace_metrics() {
        let dt_s = 0.001;
        // A small LCG: reproducible runs of contacts, settling and q_d moves.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = |m: u64| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) % m
        };
        let offsets = [0.0, 0.0, 0.0, 1e-4, 0.01];
        let (mut returned, mut none) = (0, 0);
        for case in 0..3000 {
            let n = next(40) as usize;
            let patches = 1 + next(3) as usize;
            let mut rows: Vec<Row> = Vec::with_capacity(n);
            for k in 0..n {
                let reading = |d: u64, f: u64| PatchReading {
                    depth_m: [0.0, 0.0, 0.002, -0.0][d as usize],
                    force_n: [0.0, 0.1, 0.7, 3.3][f as usize],
                    stress_pa: 0.0,
                };
                let q0 = offsets[next(offsets.len() as u64) as usize];
                let hold = k > 0 && next(4) > 0;
                let q = if hold {
                    rows[k - 1].q.clone()
                } else {
                    vec![0.3 + q0, -0.2]
                };
                let qd = if next(5) == 0 {
                    vec![0.3 + 0.001 * next(3) as f64, -0.2]
                } else {
                    vec![0.3, -0.2]
                };
                rows.push(Row {
                    t: k as f64 * dt_s,
                    patches: (0..patches).map(|_| reading(next(4), next(4))).collect(),
                    pain: PainClass::from_number(1 + next(4) as u8).unwrap(),
                    q,
                    qd,
                });
            }
            for baseline in [None, Some(Reaction::Stop), Some(Reaction::Retract)] {
                let mut rec = MetricsRecorder::new(dt_s);
                for (k, r) in rows.iter().enumerate() {
                    rec.record_step(&record(k, r)).unwrap();
                }
                let got = rec.metrics("x", Path::new("out/x.csv"), baseline, "completed");
                let want = whole_trace(&rows, dt_s, baseline);
                assert_eq!(got, want, "case {case}, {n} rows");
                // Bit for bit, as compare.json writes them.
                assert_eq!(
                    serde_json::to_string(&got).unwrap(),
                    serde_json::to_string(&want).unwrap()
                );
                match want.time_to_return_s {
                    Some(_) => returned += 1,
                    None => none += 1,
                }
            }
        }
        // Both outcomes of the return were exercised.
        assert!(
            returned > 100 && none > 100,
            "{returned} returned, {none} not"
        );
    }
}
