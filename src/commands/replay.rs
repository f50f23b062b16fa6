//! `arns replay`: the aRNS perception (tissue → spiking → interpretation, no MuJoCo) on a
//! recorded stimulus CSV. The file contract is documented in `arns_io::replay`.

use std::path::PathBuf;

use arns_core::ArnsConfig;
use arns_io::replay::{self, ReplayError};

use super::{bad_input, runtime, Failure};

/// Arguments of `arns replay`.
///
/// Input columns: `t` (s, strictly increasing, uniform step), `depth_m` (m, ≥ 0), optional
/// `radius_m` (object radius r_c, m, default 0.1) and `t_ac` (BioTac counts, default 1700 =
/// no thermal stimulus). Output columns:
/// `t,depth_m,r_delta,r_eff,r_v,p_sigma,xi,pain_class,thermal_class`.
///
/// With `--scenario` of a whole-arm skin (`robot.patches`): one stimulus per patch,
/// `depth_m.<patch>` and optional `radius_m.<patch>` (a patch without a depth column feels
/// nothing), and the output gains each patch's columns (`arns_io::replay::skin`).
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Stimulus CSV (header; columns t, depth_m [, radius_m, t_ac] in any order).
    #[arg(value_name = "STIMULUS.csv", required_unless_present = "print_config")]
    stimulus: Option<PathBuf>,
    /// Output trace CSV (written as OUT.partial, renamed when complete).
    #[arg(
        long,
        value_name = "TRACE.csv",
        required_unless_present_any = ["print_config", "dt_check"]
    )]
    out: Option<PathBuf>,
    /// aRNS configuration JSON (a scenario's `arns` section; omitted sections = defaults).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Take the configuration from a scenario (file or embedded name): its `arns` section
    /// and, for a whole-arm skin, its patches (one stimulus column per patch:
    /// `depth_m.<patch>`, optional `radius_m.<patch>`).
    #[arg(long, value_name = "SCENARIO", conflicts_with = "config")]
    scenario: Option<String>,
    /// Only check the stimulus (values, strictly increasing uniform t) and print its step
    /// T_s and row count; write nothing.
    #[arg(long, conflicts_with = "out")]
    dt_check: bool,
    /// Print the default aRNS configuration (the paper's values) as JSON and exit.
    #[arg(long, conflicts_with_all = ["stimulus", "out", "config", "scenario", "dt_check"])]
    print_config: bool,
}

fn failure(e: ReplayError) -> Failure {
    if e.is_bad_input() {
        bad_input(e)
    } else {
        runtime(e)
    }
}

/// Entry point.
pub fn main(args: Args) -> Result<u8, Failure> {
    if args.print_config {
        let text = serde_json::to_string_pretty(&ArnsConfig::default()).map_err(runtime)?;
        println!("{text}");
        return Ok(0);
    }
    let Some(stimulus) = args.stimulus else {
        return Err(bad_input(anyhow::anyhow!("missing STIMULUS.csv")));
    };
    // The skin's patches (name, the whole configuration each perceives with), if any.
    let mut patches: Vec<(String, ArnsConfig)> = Vec::new();
    let cfg = match (&args.config, &args.scenario) {
        (Some(p), _) => replay::load_config(p).map_err(failure)?,
        (None, Some(name)) => {
            let sc = crate::CATALOG
                .load_scenario(name)
                .map_err(bad_input)?
                .scenario;
            for (n, p) in &sc.robot.patches {
                patches.push((n.clone(), p.spec(&sc.arns).config(&sc.arns)));
            }
            sc.arns
        }
        (None, None) => ArnsConfig::default(),
    };
    let names: Vec<&str> = patches.iter().map(|(n, _)| n.as_str()).collect();
    if args.dt_check {
        let s = if patches.is_empty() {
            replay::check_file(&stimulus)
        } else {
            replay::check_file_patches(&stimulus, &names)
        }
        .map_err(failure)?;
        println!(
            "{}: ok, {} rows, T_s = {:?} s ({:.6} Hz), t from {:?} to {:?} s",
            stimulus.display(),
            s.rows,
            s.dt_s,
            1.0 / s.dt_s,
            s.t_first_s,
            s.t_last_s
        );
        return Ok(0);
    }
    let Some(out) = args.out else {
        return Err(bad_input(anyhow::anyhow!("missing --out TRACE.csv")));
    };
    if let (Ok(a), Ok(b)) = (stimulus.canonicalize(), out.canonicalize()) {
        if a == b {
            return Err(bad_input(anyhow::anyhow!(
                "--out {}: is the stimulus file itself, expected a different path",
                out.display()
            )));
        }
    }
    crate::check_writable(&out, "--out")?;
    let s = if patches.is_empty() {
        replay::replay_file(&stimulus, &out, &cfg)
    } else {
        replay::skin::replay_skin_file(&stimulus, &out, &patches)
    }
    .map_err(failure)?;
    println!(
        "replayed {} rows of T_s = {:?} s (t {:?} … {:?} s) into {}",
        s.rows,
        s.dt_s,
        s.t_first_s,
        s.t_last_s,
        out.display()
    );
    if !patches.is_empty() {
        // Say which patches had no stimulus, so that a misspelt column is not silent.
        let has = arns_io::replay::StimulusReader::open_patches(&stimulus, &names)
            .map(|r| r.has_depth())
            .map_err(failure)?;
        let idle: Vec<&str> = names
            .iter()
            .zip(has)
            .filter(|(_, h)| !h)
            .map(|(n, _)| *n)
            .collect();
        if !idle.is_empty() {
            println!(
                "  no depth column for patch(es) {} (they felt nothing)",
                idle.join(", ")
            );
        }
    }
    Ok(0)
}
