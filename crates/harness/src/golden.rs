//! Golden pain-class transitions: the `<scenario>.transitions.json` file committed beside a
//! scenario, and the comparison of a run's transitions with it (`arns check`, tests/golden.rs).
//!
//! Format (version 1):
//!
//! ```json
//! {"format": 1, "tolerance_s": 0.005,
//!  "transitions": [{"t": 2.253, "channel": "mechanical", "from": 1, "to": 2}]}
//! ```
//!
//! `format` is the version of this layout. Files written before it was versioned have no
//! `format` field and read as version 1, so every existing golden stays valid unchanged. A
//! later version may add fields; a reader refuses a version newer than [`FORMAT_VERSION`]
//! with a message naming it, rather than misreading it.

use serde::{Deserialize, Serialize};

use crate::record::summary::Transition;

/// The newest golden format this program reads and the one it writes.
pub const FORMAT_VERSION: u32 = 1;

/// Tolerance written into new goldens, s: 5 control steps at 1 kHz. The runs are
/// deterministic on one build; the tolerance absorbs floating-point differences between
/// compilers/CPUs (different FMA contraction or libm) that shift a threshold crossing by a few
/// steps.
pub const DEFAULT_TOLERANCE_S: f64 = 0.005;

fn format_v1() -> u32 {
    1
}

/// The contents of a `.transitions.json` file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Golden {
    /// Version of the file layout (absent = 1).
    #[serde(default = "format_v1")]
    pub format: u32,
    /// Allowed |t_run − t_golden| per transition, s.
    pub tolerance_s: f64,
    /// The transitions, in time order.
    pub transitions: Vec<Transition>,
}

/// A golden file that cannot be read: its name and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct GoldenError {
    /// The golden file (or the embedded name).
    pub file: String,
    /// What is wrong, with the JSON path where there is one.
    pub message: String,
}

impl Golden {
    /// A golden of the current format.
    pub fn new(tolerance_s: f64, transitions: Vec<Transition>) -> Self {
        Self {
            format: FORMAT_VERSION,
            tolerance_s,
            transitions,
        }
    }

    /// Parse a golden file's bytes (`origin` names it in errors); checks the format version
    /// and the tolerance.
    pub fn parse(bytes: &[u8], origin: &str) -> Result<Self, GoldenError> {
        let err = |message: String| GoldenError {
            file: origin.to_owned(),
            message,
        };
        let value: serde_json::Value = serde_json::from_slice(bytes)
            .map_err(|e| err(crate::scenario::json_syntax_message(&e)))?;
        // The version first: a newer file's new fields are then reported as a newer version.
        match value.get("format") {
            None => {}
            Some(v) => match v.as_u64() {
                Some(n) if (1..=u64::from(FORMAT_VERSION)).contains(&n) => {}
                _ => {
                    return Err(err(format!(
                        "at `format`: version {v} is not one this program reads (1 to \
                         {FORMAT_VERSION})"
                    )))
                }
            },
        }
        let golden: Golden = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            if path == "." {
                err(inner.to_string())
            } else {
                err(format!("at `{path}`: {inner}"))
            }
        })?;
        if !(golden.tolerance_s.is_finite() && golden.tolerance_s >= 0.0) {
            return Err(err(format!(
                "at `tolerance_s`: {} is not a finite number ≥ 0 (seconds)",
                golden.tolerance_s
            )));
        }
        Ok(golden)
    }

    /// The file's text: pretty JSON and a final newline.
    pub fn to_text(&self) -> String {
        // A struct of numbers, strings and arrays always serializes.
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

/// One difference between a golden and a run.
#[derive(Debug, Clone, PartialEq)]
pub enum Drift {
    /// The same transition (channel, from, to) happened, but further than the tolerance away.
    Moved {
        /// Its index in the golden (0-based).
        index: usize,
        /// The golden transition.
        expected: Transition,
        /// The time it happened in the run, s.
        got_t: f64,
    },
    /// A golden transition the run did not make (at its place in the sequence).
    Missing {
        /// Its index in the golden (0-based).
        index: usize,
        /// The golden transition.
        expected: Transition,
    },
    /// A transition the run made that the golden does not have (at its place in the sequence).
    Unexpected {
        /// Its index in the run's transitions (0-based).
        index: usize,
        /// The run's transition.
        got: Transition,
    },
}

fn channel_word(t: &Transition) -> &'static str {
    match t.channel() {
        crate::record::Channel::Mechanical => "pain",
        crate::record::Channel::Thermal => "thermal",
    }
}

impl Drift {
    /// One line for people: which transition, expected vs got, by how much.
    pub fn describe(&self, tolerance_s: f64) -> String {
        match self {
            Drift::Moved {
                index,
                expected,
                got_t,
            } => format!(
                "transition #{} {} {}: expected t = {} s, got t = {} s ({:+.3} ms, tolerance {:.3} ms)",
                index + 1,
                channel_word(expected),
                expected.change,
                expected.t,
                got_t,
                (got_t - expected.t) * 1e3,
                tolerance_s * 1e3
            ),
            Drift::Missing { index, expected } => format!(
                "transition #{} {} {} at t = {} s: expected, but the run did not make it",
                index + 1,
                channel_word(expected),
                expected.change,
                expected.t
            ),
            Drift::Unexpected { index, got } => format!(
                "run's transition #{} {} {} at t = {} s: not in the golden",
                index + 1,
                channel_word(got),
                got.change,
                got.t
            ),
        }
    }
}

/// Compare a run's transitions with the golden's: the sequences are aligned on
/// (channel, from, to) by a longest common subsequence, so one extra or missing transition is
/// reported as such and the rest still pair up; paired transitions further apart than
/// `tolerance_s` are [`Drift::Moved`]. Empty = no drift.
pub fn compare(expected: &[Transition], got: &[Transition], tolerance_s: f64) -> Vec<Drift> {
    let (n, m) = (expected.len(), got.len());
    // lcs[i][j]: LCS length of expected[i..] and got[j..].
    let mut lcs = vec![vec![0usize; m + 1]; n + 1];
    for i in (0..n).rev() {
        for j in (0..m).rev() {
            lcs[i][j] = if expected[i].change == got[j].change {
                lcs[i + 1][j + 1] + 1
            } else {
                lcs[i + 1][j].max(lcs[i][j + 1])
            };
        }
    }
    let mut drifts = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < n || j < m {
        if i < n && j < m && expected[i].change == got[j].change {
            if (got[j].t - expected[i].t).abs() > tolerance_s {
                drifts.push(Drift::Moved {
                    index: i,
                    expected: expected[i],
                    got_t: got[j].t,
                });
            }
            i += 1;
            j += 1;
        } else if j < m && (i == n || lcs[i][j + 1] >= lcs[i + 1][j]) {
            drifts.push(Drift::Unexpected {
                index: j,
                got: got[j],
            });
            j += 1;
        } else {
            drifts.push(Drift::Missing {
                index: i,
                expected: expected[i],
            });
            i += 1;
        }
    }
    drifts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::ClassChange;
    use arns_core::PainClass;

    fn tr(t: f64, from: PainClass, to: PainClass) -> Transition {
        Transition {
            t,
            change: ClassChange::Mechanical { from, to },
        }
    }

    #[test]
    fn files_without_format_read_as_version_1_and_newer_versions_are_refused() {
        let old = br#"{"tolerance_s": 0.005, "transitions": [{"t": 2.253, "channel": "mechanical", "from": 1, "to": 2}]}"#;
        let g = Golden::parse(old, "old.json").unwrap();
        assert_eq!(g.format, 1);
        assert_eq!(g.transitions, vec![tr(2.253, PainClass::I, PainClass::II)]);
        let newer = br#"{"format": 2, "tolerance_s": 0.005, "transitions": [], "patches": []}"#;
        let e = Golden::parse(newer, "new.json").unwrap_err().to_string();
        assert!(e.contains("new.json") && e.contains("version 2"), "{e}");
        let bad = br#"{"tolerance_s": -1, "transitions": []}"#;
        let e = Golden::parse(bad, "bad.json").unwrap_err().to_string();
        assert!(e.contains("tolerance_s") && e.contains("-1"), "{e}");
        // Written goldens carry the version and read back identically.
        let w = Golden::new(0.005, g.transitions.clone());
        assert!(w.to_text().contains("\"format\": 1"));
        assert_eq!(Golden::parse(w.to_text().as_bytes(), "w").unwrap(), w);
    }

    #[test]
    fn drift_names_moved_missing_and_unexpected_transitions() {
        use PainClass::{I, II, III};
        let golden = [tr(1.0, I, II), tr(1.5, II, III), tr(3.0, III, I)];
        // Within tolerance (4 ms of 5 ms): no drift.
        let near = [tr(1.004, I, II), tr(1.496, II, III), tr(3.0, III, I)];
        assert!(compare(&golden, &near, 0.005).is_empty());
        // 10 ms late: one Moved naming the second transition.
        let late = [tr(1.0, I, II), tr(1.51, II, III), tr(3.0, III, I)];
        let d = compare(&golden, &late, 0.005);
        assert_eq!(
            d,
            vec![Drift::Moved {
                index: 1,
                expected: golden[1],
                got_t: 1.51
            }]
        );
        let text = d[0].describe(0.005);
        assert!(text.contains("#2") && text.contains("II → III"), "{text}");
        assert!(
            text.contains("+10.000 ms") && text.contains("5.000 ms"),
            "{text}"
        );
        // II never reached III: III → I missing too, II → I unexpected.
        let skipped = [tr(1.0, I, II), tr(2.0, II, I)];
        let d = compare(&golden, &skipped, 0.005);
        assert_eq!(d.len(), 3, "{d:?}");
        assert!(d.contains(&Drift::Missing {
            index: 1,
            expected: golden[1]
        }));
        assert!(d.contains(&Drift::Unexpected {
            index: 1,
            got: skipped[1]
        }));
    }
}
