//! JUnit XML reports, in the common format CI systems read (one `<testsuite>` in
//! `<testsuites>`, one `<testcase>` per case with `<failure>`, `<error>` or `<skipped>`).
//! `tests/data/junit/junit.xsd` describes the format; a test validates our output against it.
//! The XML is written by the maintained `quick-junit` crate; this module maps `arns check`'s
//! verdicts onto it.

use std::time::Duration;

/// How a case ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Passed.
    Pass,
    /// The check ran and found a difference (JUnit `<failure>`).
    Failure {
        kind: String,
        message: String,
        text: String,
    },
    /// The check could not run (JUnit `<error>`).
    Error {
        kind: String,
        message: String,
        text: String,
    },
    /// Not run to its end (JUnit `<skipped>`).
    Skipped { message: String },
}

/// One test case.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub name: String,
    pub classname: String,
    pub seconds: f64,
    pub verdict: Verdict,
}

/// The report: `<testsuites>` with one `<testsuite name=suite>` of `cases`, written by the
/// `quick-junit` crate (nextest's JUnit writer: escaping, counts, times). An error only if
/// the XML cannot be written.
pub fn render(suite: &str, cases: &[Case], elapsed: Duration) -> anyhow::Result<String> {
    use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
    let mut ts = TestSuite::new(suite);
    ts.set_time(elapsed);
    for c in cases {
        let status = match &c.verdict {
            Verdict::Pass => TestCaseStatus::success(),
            Verdict::Failure {
                kind,
                message,
                text,
            }
            | Verdict::Error {
                kind,
                message,
                text,
            } => {
                let k = if matches!(c.verdict, Verdict::Failure { .. }) {
                    NonSuccessKind::Failure
                } else {
                    NonSuccessKind::Error
                };
                let mut s = TestCaseStatus::non_success(k);
                s.set_message(message.as_str())
                    .set_type(kind.as_str())
                    .set_description(text.as_str());
                s
            }
            Verdict::Skipped { message } => {
                let mut s = TestCaseStatus::skipped();
                s.set_message(message.as_str());
                s
            }
        };
        let mut tc = TestCase::new(c.name.as_str(), status);
        tc.set_classname(c.classname.as_str())
            .set_time(Duration::from_secs_f64(c.seconds.max(0.0)));
        ts.add_test_case(tc);
    }
    let mut report = Report::new(suite);
    report.set_time(elapsed).add_test_suite(ts);
    report
        .to_string()
        .map_err(|e| anyhow::anyhow!("writing the JUnit report: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_verdicts_and_escaped_text_appear_in_the_report() {
        let cases = vec![
            Case {
                name: "a".into(),
                classname: "k".into(),
                seconds: 1.5,
                verdict: Verdict::Pass,
            },
            Case {
                name: "b<".into(),
                classname: "k".into(),
                seconds: 0.25,
                verdict: Verdict::Failure {
                    kind: "drift".into(),
                    message: "m & n".into(),
                    text: "line 1\nline 2".into(),
                },
            },
            Case {
                name: "c".into(),
                classname: "k".into(),
                seconds: 0.0,
                verdict: Verdict::Skipped {
                    message: "interrupted".into(),
                },
            },
        ];
        let x = render("s", &cases, Duration::from_millis(1750)).unwrap();
        assert!(x.contains("tests=\"3\""), "{x}");
        assert!(x.contains("failures=\"1\""), "{x}");
        assert!(x.contains("errors=\"0\""), "{x}");
        // quick-junit counts skipped cases as `disabled` (the JUnit schema's attribute).
        assert!(x.contains("disabled=\"1\""), "{x}");
        assert!(x.contains("time=\"1.750\""), "{x}");
        assert!(x.contains("name=\"b&lt;\""), "{x}");
        assert!(x.contains("message=\"m &amp; n\""), "{x}");
        assert!(x.contains("type=\"drift\""), "{x}");
        assert!(x.contains("line 1\nline 2"), "{x}");
        assert!(x.contains("<skipped message=\"interrupted\""), "{x}");
    }
}
