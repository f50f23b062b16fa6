//! `arns sweep`: run a family of scenario variants (the cartesian product of `--set` values)
//! in parallel, one CSV trace + summary per variant and an index `sweep.json`.
//! The work is done by [`harness::sweep`]; this module parses arguments, shows progress and
//! maps outcomes to exit codes (0 all completed, 1 a variant failed at run time, 2 bad input
//! or a variant that does not fit its model, 130/143 interrupted).

use std::io::IsTerminal as _;
use std::path::PathBuf;

use harness::sweep::{self, Axis, Plan, Shard, SweepOptions, VariantEntry, VariantStatus};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::{bad_input, dir_name, runtime, Failure};
use crate::CATALOG;
use harness::record::ClassChange;

/// Arguments of `arns sweep`.
#[derive(Debug, clap::Args)]
#[command(after_help = "\
Each --set names a JSON path in the scenario's resolved JSON (`arns show SCENARIO`): \
dot-separated keys and [i] array indices, e.g. arns.control.classes[2].k_q.p. Its values are \
comma-separated JSON (numbers, true/false, null, \"strings\", [arrays], {objects}; commas \
inside brackets or strings do not split); a value that is not JSON and has no JSON \
punctuation is taken as a bare string. Several --set give the cartesian product, the first \
--set varying slowest: variant v000 takes every first value.

Writes DIR/vNNN.csv, DIR/vNNN.summary.json and the index DIR/sweep.json \
(DIR/sweep.shard-K-of-N.json with --shard). Exit codes: 0 all variants completed, 1 a variant \
failed (diverged, MuJoCo error, I/O), 2 bad input (including a variant that does not fit its \
model), 130/143 interrupted.")]
pub struct Args {
    /// Scenario file (JSON) or embedded scenario name (see `arns list`).
    pub scenario: String,
    /// JSON.PATH=V1,V2,... : a parameter to sweep and its values (repeatable).
    #[arg(long = "set", value_name = "JSON.PATH=V1,V2,...", required = true)]
    pub set: Vec<String>,
    /// Worker threads [default: all cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,
    /// Output directory [default: sweep-<scenario name>/].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Run only the variants whose index ≡ K (mod N), 0 ≤ K < N (for job arrays).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
}

fn line(e: &VariantEntry) -> String {
    let mut s = format!("{}  {}", e.name, {
        let set: Vec<String> = e
            .set
            .iter()
            .map(|a| format!("{}={}", a.path, a.value))
            .collect();
        set.join(" ")
    });
    let mech: Vec<String> = e
        .transitions
        .iter()
        .filter_map(|t| match t.change {
            ClassChange::Mechanical { from, to } => Some(format!("{from}→{to} {:.4} s", t.t)),
            ClassChange::Thermal { .. } => None,
        })
        .collect();
    if !mech.is_empty() {
        s.push_str(&format!("  [{}]", mech.join(", ")));
    }
    if let Some(p) = &e.peak {
        s.push_str(&format!("  peak {:.2} N", p.force_n));
    }
    if e.status != VariantStatus::COMPLETED {
        s.push_str(&format!("  {}", e.status.describe()));
    }
    s
}

/// Entry point.
pub fn main(args: Args) -> Result<u8, Failure> {
    let shard = args
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(bad_input)?;
    let axes = args
        .set
        .iter()
        .map(|a| Axis::parse(a))
        .collect::<Result<Vec<_>, _>>()
        .map_err(bad_input)?;
    let loaded = CATALOG.load_scenario(&args.scenario).map_err(bad_input)?;
    let plan = Plan::new(&loaded, axes).map_err(bad_input)?;
    let out_dir = args
        .out
        .unwrap_or_else(|| PathBuf::from(format!("sweep-{}", dir_name(&plan.scenario))));
    std::fs::create_dir_all(&out_dir).map_err(|e| {
        bad_input(anyhow::anyhow!(
            "--out {}: cannot create the directory: {e}",
            out_dir.display()
        ))
    })?;
    crate::check_writable(&out_dir.join(sweep::INDEX_FILE), "--out")?;
    let jobs = match args.jobs {
        Some(j) => j as usize,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };

    // As in `arns run`: the first SIGINT/SIGTERM stops the running variants at their next
    // step (traces kept, marked incomplete) and skips the rest.
    let signal = super::interrupt_flag()?;

    let selected = plan
        .variants
        .iter()
        .filter(|v| shard.is_none_or(|s| s.includes(v.index)))
        .count();
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(selected as u64), target);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} variants (eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let on_done = |e: &VariantEntry| {
        if !matches!(
            e.status,
            VariantStatus::COMPLETED | VariantStatus::NotRun { .. }
        ) {
            bar.suspend(|| eprintln!("warning: {} {}", e.name, e.status.describe()));
        }
        bar.inc(1);
    };
    let opts = SweepOptions {
        jobs,
        out_dir: &out_dir,
        shard,
        interrupt: Some(&signal),
        on_done: Some(&on_done),
    };
    let index = sweep::run(&CATALOG, &plan, &opts).map_err(runtime)?;
    bar.finish_and_clear();

    for e in &index.variants {
        println!("{}", line(e));
    }
    let done = index
        .variants
        .iter()
        .filter(|v| v.status == VariantStatus::COMPLETED)
        .count();
    let index_file = shard.map_or_else(|| sweep::INDEX_FILE.to_owned(), |s| s.index_file());
    println!(
        "sweep {}: {} of {} variants{} completed on {jobs} thread(s); index {}",
        index.scenario,
        done,
        index.variants.len(),
        shard.map_or(String::new(), |s| format!(
            " (shard {}/{} of {})",
            s.index, s.count, index.variants_total
        )),
        out_dir.join(index_file).display()
    );
    Ok(if let Some(sig) = index.first_signal() {
        128 + sig as u8
    } else if index.any_invalid() {
        2
    } else if index.any_failed() {
        1
    } else {
        0
    })
}
