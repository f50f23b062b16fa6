//! JUnit XML reports, in the common format CI systems read (one `<testsuite>` in
//! `<testsuites>`, one `<testcase>` per case with `<failure>`, `<error>` or `<skipped>`).
//! `tests/data/junit/junit.xsd` describes the format; a test validates our output against it.

use std::fmt::Write as _;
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

/// `s` as XML character data or attribute value: markup characters escaped, characters that
/// XML 1.0 does not allow (most C0 controls) replaced by U+FFFD.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\n' => out.push_str("&#10;"),
            '\t' | '\r' => {
                let _ = write!(out, "&#{};", c as u32);
            }
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// The report: `<testsuites>` with one `<testsuite name=suite>` of `cases`.
pub fn render(suite: &str, cases: &[Case], elapsed: Duration) -> String {
    let count = |f: fn(&Verdict) -> bool| cases.iter().filter(|c| f(&c.verdict)).count();
    let failures = count(|v| matches!(v, Verdict::Failure { .. }));
    let errors = count(|v| matches!(v, Verdict::Error { .. }));
    let skipped = count(|v| matches!(v, Verdict::Skipped { .. }));
    let totals = format!(
        "tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" skipped=\"{skipped}\" time=\"{:.3}\"",
        cases.len(),
        elapsed.as_secs_f64()
    );
    let suite = escape(suite);
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(x, "<testsuites name=\"{suite}\" {totals}>");
    let _ = writeln!(x, "  <testsuite name=\"{suite}\" {totals}>");
    for c in cases {
        let _ = write!(
            x,
            "    <testcase name=\"{}\" classname=\"{}\" time=\"{:.3}\"",
            escape(&c.name),
            escape(&c.classname),
            c.seconds
        );
        match &c.verdict {
            Verdict::Pass => x.push_str("/>\n"),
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
                let tag = if matches!(c.verdict, Verdict::Failure { .. }) {
                    "failure"
                } else {
                    "error"
                };
                // Text content keeps its line breaks (only attributes need `&#10;`).
                let body = escape(text).replace("&#10;", "\n");
                let _ = write!(
                    x,
                    ">\n      <{tag} message=\"{}\" type=\"{}\">{body}</{tag}>\n    </testcase>\n",
                    escape(message),
                    escape(kind)
                );
            }
            Verdict::Skipped { message } => {
                let _ = write!(
                    x,
                    ">\n      <skipped message=\"{}\"/>\n    </testcase>\n",
                    escape(message)
                );
            }
        }
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_and_control_characters_are_escaped() {
        assert_eq!(
            escape("a<b & \"c\" 'd'>\n\u{1}"),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;&#10;\u{FFFD}"
        );
    }

    #[test]
    fn counts_and_verdicts_appear_in_the_report() {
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
                    message: "m".into(),
                    text: "line 1\nline 2".into(),
                },
            },
        ];
        let x = render("s", &cases, Duration::from_millis(1750));
        assert!(x.contains("tests=\"2\" failures=\"1\" errors=\"0\" skipped=\"0\" time=\"1.750\""));
        assert!(x.contains("<testcase name=\"a\" classname=\"k\" time=\"1.500\"/>"));
        assert!(x.contains("name=\"b&lt;\""));
        assert!(x.contains("<failure message=\"m\" type=\"drift\">line 1\nline 2</failure>"));
    }
}
