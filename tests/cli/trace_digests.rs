//! The traces of every embedded scenario, kept byte for byte: `arns run NAME --no-rrd --csv
//! --summary` must write the committed summary (`tests/data/traces/NAME.summary.json`,
//! exactly) and a CSV with the committed SHA-256 digest and size
//! (`tests/data/traces/digests.json`). A refactor of the loop, the controllers or the
//! recorders that changes any number of any step fails here, even when the pain-class
//! transitions (`tests/golden.rs`) stay within their tolerance.
//!
//! The runs are deterministic on one build (Rust 1.95, Debian's MuJoCo 2.2.2, x86_64). After
//! an intended change of behaviour, or a toolchain change that moves the last bits, regenerate
//! with `ARNS_UPDATE_GOLDENS=1 cargo test --release --test cli trace_digests::` and say in the commit
//! and in docs/scenarios.md which change moved which trace.

use crate::common;

use std::collections::BTreeMap;
use std::path::PathBuf;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CsvDigest {
    sha256: String,
    bytes: u64,
    rows: u64,
}

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/traces")
}

/// Lower-case hex SHA-256 of `bytes`.
pub(crate) fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn every_embedded_scenario_writes_its_committed_trace_and_summary() {
    let update = std::env::var_os("ARNS_UPDATE_GOLDENS").is_some();
    let digests_path = golden_dir().join("digests.json");
    let committed: BTreeMap<String, CsvDigest> = if update {
        std::fs::create_dir_all(golden_dir()).expect("golden directory");
        BTreeMap::new()
    } else {
        let text = std::fs::read_to_string(&digests_path)
            .unwrap_or_else(|e| panic!("{}: {e}", digests_path.display()));
        serde_json::from_str(&text).expect("digests.json")
    };
    let dir_guard = common::scratch("trace-digests");
    let dir = dir_guard.path().to_path_buf();
    let names = common::CATALOG.scenario_names();
    assert!(
        names.len() >= 9,
        "expected the documented scenarios, found {names:?}"
    );
    let (mut got, mut failures) = (BTreeMap::new(), Vec::new());
    for name in &names {
        let (csv, summary) = (
            dir.join(format!("{name}.csv")),
            dir.join(format!("{name}.json")),
        );
        let o = common::run_in(
            &[
                "run",
                name,
                "--no-rrd",
                "--csv",
                csv.to_str().expect("utf-8"),
                "--summary",
                summary.to_str().expect("utf-8"),
            ],
            &dir,
        );
        assert!(o.status.success(), "{name}: {}", common::stderr(&o));
        let csv_bytes = std::fs::read(&csv).expect("csv");
        let digest = CsvDigest {
            sha256: sha256_hex(&csv_bytes),
            bytes: csv_bytes.len() as u64,
            rows: csv_bytes.iter().filter(|&&b| b == b'\n').count() as u64 - 1,
        };
        let summary_text = std::fs::read_to_string(&summary).expect("summary");
        let golden_summary = golden_dir().join(format!("{name}.summary.json"));
        if update {
            std::fs::write(&golden_summary, &summary_text).expect("write golden summary");
        } else {
            let want = std::fs::read_to_string(&golden_summary)
                .unwrap_or_else(|e| panic!("{}: {e}", golden_summary.display()));
            if want != summary_text {
                let line = common::first_difference(&want, &summary_text);
                failures.push(format!(
                    "{name}: summary differs from {} at {line}",
                    golden_summary.display()
                ));
            }
            match committed.get(*name) {
                Some(d) if *d == digest => {}
                Some(d) => failures.push(format!(
                    "{name}: CSV {} rows / {} bytes / sha256 {}, committed {} rows / {} bytes / {}",
                    digest.rows, digest.bytes, digest.sha256, d.rows, d.bytes, d.sha256
                )),
                None => failures.push(format!("{name}: no committed digest")),
            }
        }
        got.insert((*name).to_owned(), digest);
    }
    if update {
        let text = serde_json::to_string_pretty(&got).expect("json") + "\n";
        std::fs::write(&digests_path, text).expect("write digests");
    } else {
        let extra: Vec<_> = committed.keys().filter(|k| !got.contains_key(*k)).collect();
        assert!(
            extra.is_empty(),
            "digests of scenarios that no longer exist: {extra:?}"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
