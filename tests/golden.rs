//! CI regression on pain-class transitions: every embedded scenario is run and its
//! transitions (time, channel, from, to) compared with the golden committed beside it,
//! `scenarios/<name>.transitions.json`. The sequence must match exactly; times within the
//! golden's `tolerance_s`.
//!
//! To regenerate after an *intended* behaviour change:
//! `ARNS_UPDATE_GOLDENS=1 cargo test --release --test golden`, then justify the change of every
//! golden in the commit message.

mod common;

use harness::record::summary::Transition;
use serde::{Deserialize, Serialize};

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Golden {
    /// Allowed |t_run − t_golden| per transition, s.
    tolerance_s: f64,
    transitions: Vec<Transition>,
}

/// Default tolerance written into new goldens: 5 control steps at 1 kHz. The runs are
/// deterministic on one build; the tolerance absorbs floating-point differences between
/// compilers/CPUs (different FMA contraction or libm) that shift a threshold crossing by a
/// few steps.
const DEFAULT_TOLERANCE_S: f64 = 0.005;

#[test]
fn every_embedded_scenario_matches_its_golden_transitions() {
    let update = std::env::var_os("ARNS_UPDATE_GOLDENS").is_some();
    let names = common::CATALOG.scenario_names();
    assert!(
        names.len() >= 9,
        "expected the documented scenarios, found {names:?}"
    );
    let mut failures = Vec::new();
    for name in names {
        let summary = common::run_named(name);
        assert!(
            summary.complete,
            "{name} did not complete: {:?}",
            summary.status
        );
        let path = format!(
            "{}/scenarios/{name}.transitions.json",
            env!("CARGO_MANIFEST_DIR")
        );
        if update {
            let g = Golden {
                tolerance_s: DEFAULT_TOLERANCE_S,
                transitions: summary.transitions.clone(),
            };
            std::fs::write(&path, serde_json::to_string_pretty(&g).unwrap() + "\n").unwrap();
            continue;
        }
        let Some(bytes) = common::CATALOG.golden(name) else {
            failures.push(format!("{name}: no golden {path}"));
            continue;
        };
        let golden: Golden =
            serde_json::from_slice(bytes).unwrap_or_else(|e| panic!("{path}: {e}"));
        let seq = |v: &[Transition]| v.iter().map(|t| t.change).collect::<Vec<_>>();
        if seq(&golden.transitions) != seq(&summary.transitions) {
            failures.push(format!(
                "{name}: transition sequence changed\n  golden: {:?}\n  now:    {:?}",
                golden.transitions, summary.transitions
            ));
            continue;
        }
        for (g, s) in golden.transitions.iter().zip(&summary.transitions) {
            if (g.t - s.t).abs() > golden.tolerance_s {
                failures.push(format!(
                    "{name}: {} {} at t = {} s, golden {} s (±{} s)",
                    g.channel(),
                    g.change,
                    s.t,
                    g.t,
                    golden.tolerance_s
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
