//! `arns compare SCENARIO [--out DIR]`: run a scenario once with the aRNS and once with the
//! baseline threshold reflex (`harness::baseline`), and tabulate what each did.
//!
//! Writes `DIR/arns.csv`, `DIR/baseline.csv` (the usual CSV traces), `DIR/compare.json` and
//! `DIR/compare.md`, and prints the table. Every number of the table is computed from the two
//! CSV files after they are written (see [`Metrics::from_csv`] for the definitions), so it can
//! be recomputed from them.
//!
//! With `--connect`/`--spawn` the two runs are stepped in lockstep
//! ([`harness::run::run_lockstep`]) and streamed as one live recording with `arns/…` and
//! `baseline/…` subtrees, shown side by side ([`arns_rerun::RerunRecorder::create_side_by_side`]);
//! the files and the table are the same as without.
//!
//! Exit codes: 0 both runs completed, 1 a run failed (diverged, MuJoCo error, I/O; the table
//! is still written from the traces kept), 2 bad input (scenario, model, output directory).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use arns_io::csv_file::NumberTable;
use harness::baseline::{BaselineConfig, Reaction};
use harness::catalog::Loaded;
use harness::prepare::Prepared;
use harness::record::csv::CsvRecorder;
use harness::record::{PainClass, Recorder};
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
DIR/compare.md. Every number is computed from the two CSV files:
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
live recording, arns/… and baseline/… side by side (the files are the same).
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

/// One row of the table, computed from one CSV trace.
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

/// The columns of a CSV trace this module needs.
struct Trace {
    t: Vec<f64>,
    depth: Vec<f64>,
    force: Vec<f64>,
    pain: Vec<PainClass>,
    q: Vec<Vec<f64>>,
    qd: Vec<Vec<f64>>,
}

fn read_trace(path: &Path) -> anyhow::Result<Trace> {
    let table = NumberTable::read(path)?;
    let col = |name: &str| table.column(name);
    let (ct, cd, cf, cp) = (
        col("t")?,
        col("depth_m")?,
        col("force_n")?,
        col("pain_class")?,
    );
    let n = table.header.iter().filter(|h| h.starts_with("q_")).count();
    let cq: Vec<usize> = (1..=n)
        .map(|i| col(&format!("q_{i}")))
        .collect::<Result<_, _>>()?;
    let cqd: Vec<usize> = (1..=n)
        .map(|i| col(&format!("qd_{i}")))
        .collect::<Result<_, _>>()?;
    let pick = |r: &[f64], cols: &[usize]| cols.iter().map(|&c| r[c]).collect::<Vec<f64>>();
    // A whole-arm skin: the leading columns are its first patch's; the whole skin's depth is
    // the deepest patch's, its force the sum of the patches'.
    let of_patches = |prefix: &str| -> Vec<usize> {
        (0..table.header.len())
            .filter(|&i| table.header[i].starts_with(prefix))
            .collect()
    };
    let (pd, pf) = (of_patches("depth_m."), of_patches("force_n."));
    let depth_of = |r: &[f64]| {
        if pd.is_empty() {
            r[cd]
        } else {
            pd.iter().fold(0.0_f64, |m, &c| m.max(r[c]))
        }
    };
    let force_of = |r: &[f64]| {
        if pf.is_empty() {
            r[cf]
        } else {
            pf.iter().map(|&c| r[c]).sum()
        }
    };
    let mut pain = Vec::with_capacity(table.rows.len());
    for (i, r) in table.rows.iter().enumerate() {
        let class = r[cp];
        let typed =
            PainClass::from_number(class as u8).filter(|c| f64::from(c.as_number()) == class);
        pain.push(typed.with_context(|| {
            format!(
                "{}: line {}: pain_class {class} is not 1..=4",
                path.display(),
                i + 2
            )
        })?);
    }
    Ok(Trace {
        t: table.rows.iter().map(|r| r[ct]).collect(),
        depth: table.rows.iter().map(|r| depth_of(r)).collect(),
        force: table.rows.iter().map(|r| force_of(r)).collect(),
        pain,
        q: table.rows.iter().map(|r| pick(r, &cq)).collect(),
        qd: table.rows.iter().map(|r| pick(r, &cqd)).collect(),
    })
}

impl Metrics {
    /// The table row of one CSV trace (`baseline`: the reaction of the baseline run, None for
    /// the aRNS), with control step `dt_s`.
    pub fn from_csv(
        controller: &str,
        path: &Path,
        dt_s: f64,
        baseline: Option<Reaction>,
        status: &str,
    ) -> anyhow::Result<Self> {
        let tr = read_trace(path)?;
        let rows = tr.t.len();
        let peak_force_n = tr.force.iter().fold(0.0_f64, |m, v| m.max(*v));
        let peak_depth_m = tr.depth.iter().fold(0.0_f64, |m, v| m.max(*v));
        let contact_rows = tr.depth.iter().filter(|d| **d > 0.0).count();
        let last_contact = tr.depth.iter().rposition(|d| *d > 0.0);
        let end_row = last_contact.map(|k| k + 1).filter(|&k| k < rows);
        let q_task: &[f64] = tr.qd.first().map(|v| v.as_slice()).unwrap_or(&[]);
        let settled = |k: usize| {
            k >= 1
                && tr.q[k]
                    .iter()
                    .zip(q_task)
                    .all(|(q, t)| (q - t).abs() < RETURN_POSITION_TOL_RAD)
                && tr.q[k]
                    .iter()
                    .zip(&tr.q[k - 1])
                    .all(|(a, b)| ((a - b) / dt_s).abs() < RETURN_SPEED_TOL_RAD_PER_S)
        };
        let time_to_return_s = end_row.and_then(|k0| {
            // The first row from which on every row to the end is settled.
            let mut k = rows;
            while k > k0 && settled(k - 1) {
                k -= 1;
            }
            (k < rows).then(|| tr.t[k] - tr.t[k0])
        });
        let max_pain_class = tr.pain.iter().copied().max().unwrap_or(PainClass::I);
        let final_state = match (baseline, rows) {
            (_, 0) => "empty".to_owned(),
            (None, _) => format!("pain {}", tr.pain[rows - 1]),
            (Some(reaction), _) => {
                let last = &tr.qd[rows - 1];
                if last.as_slice() == q_task {
                    "task".to_owned()
                } else if rows >= 2 && tr.qd[rows - 2] != *last {
                    "returning".to_owned()
                } else {
                    match reaction {
                        Reaction::Stop => "stopped".to_owned(),
                        Reaction::Retract => "holding".to_owned(),
                    }
                }
            }
        };
        Ok(Metrics {
            controller: controller.to_owned(),
            csv: path
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
            status: status.to_owned(),
            peak_force_n,
            peak_depth_m,
            time_in_contact_s: contact_rows as f64 * dt_s,
            last_contact_end_s: end_row.map(|k| tr.t[k]),
            time_to_return_s,
            max_pain_class,
            final_state,
        })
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

/// Run one prepared scenario into `csv`; returns its status name and the CSV's final path.
fn run_one(
    prep: &Prepared,
    csv: &Path,
    opts: &RunOptions<'_>,
) -> Result<(Status, PathBuf), Failure> {
    let mut rec = csv_recorder(prep, csv)?;
    let summary = {
        let mut sinks: [&mut dyn Recorder; 1] = [&mut rec];
        run::run(prep, &mut sinks, opts)
            .with_context(|| format!("writing {}", csv.display()))
            .map_err(runtime)?
    };
    Ok((summary.status, rec.final_path().to_path_buf()))
}

fn csv_recorder(prep: &Prepared, csv: &Path) -> Result<CsvRecorder, Failure> {
    CsvRecorder::for_scenario(csv, prep)
        .with_context(|| format!("{}", csv.display()))
        .map_err(bad_input)
}

/// The runs `(label, prep)` stepped in lockstep into their CSVs and one side-by-side live
/// recording (one root entity per label), paced by `pace`; each run's status and final CSV.
fn run_live(
    runs: &[(&str, &Prepared)],
    out: &Path,
    target: arns_rerun::live::LiveTarget,
    mut pace: Pace,
    opts: &RunOptions<'_>,
) -> Result<Vec<(Status, PathBuf)>, Failure> {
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
        for (((_, prep), csv), rec) in runs.iter().zip(&mut csvs).zip(&mut recorders) {
            let mut sinks: Vec<&mut dyn Recorder> = vec![csv, rec];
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
        .map(|(s, c)| (s.status, c.final_path().to_path_buf()))
        .collect())
}

/// The runs `(label, prep)` one after the other into their CSVs; an interrupted run is the
/// last (the next is not started). Each run's status and final CSV.
fn run_in_turn(
    runs: &[(&str, &Prepared)],
    out: &Path,
    opts: &RunOptions<'_>,
) -> Result<Vec<(Status, PathBuf)>, Failure> {
    let mut results = Vec::with_capacity(runs.len());
    for (label, prep) in runs {
        let result = run_one(prep, &out.join(format!("{label}.csv")), opts)?;
        let stop = matches!(result.0, Status::Interrupted { .. });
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
    for ((label, _, reaction), (status, csv)) in runs.iter().zip(&results) {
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
        rows.push(Metrics::from_csv(label, csv, dt, *reaction, status.kind()).map_err(runtime)?);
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
