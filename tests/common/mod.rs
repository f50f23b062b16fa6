//! Shared helpers for the root package's integration tests.
#![allow(dead_code)]

use harness::catalog::{Catalog, Loaded};
use harness::prepare::Prepared;
use harness::record::summary::Summary;
use harness::record::Recorder;
use harness::run::{self, RunOptions};

mod embedded {
    include!(concat!(env!("OUT_DIR"), "/embedded.rs"));
}

/// The same catalog the binary embeds.
pub const CATALOG: Catalog = Catalog {
    models: embedded::MODELS,
    scenarios: embedded::SCENARIOS,
};

/// Load an embedded scenario (panics with the message: tests only).
pub fn load(name: &str) -> Loaded {
    CATALOG
        .load_scenario(name)
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Run a loaded scenario with the given recorders.
pub fn run_loaded(loaded: Loaded, recorders: &mut [&mut dyn Recorder]) -> Summary {
    let prep = Prepared::new(&CATALOG, loaded).unwrap_or_else(|e| panic!("{e}"));
    run::run(&prep, recorders, &RunOptions::default()).expect("recorders")
}

/// Run an embedded scenario with no recorders.
pub fn run_named(name: &str) -> Summary {
    run_loaded(load(name), &mut [])
}

/// The `arns` binary built for these tests.
pub fn arns() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_arns"))
}

/// A fresh scratch directory under the target dir.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("arns-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Run `arns ARGS` in `cwd`, capturing its output.
pub fn run_in(args: &[&str], cwd: &std::path::Path) -> std::process::Output {
    arns()
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("spawn arns")
}

/// A process's stderr as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A process's stdout as text.
pub fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Header and rows of a CSV trace as text cells (panics with the path: tests only).
pub fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("header")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    (header, rows)
}

/// Header and rows of a CSV trace of numbers.
pub fn read_csv_f64(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let (header, rows) = read_csv(path);
    let rows = rows
        .iter()
        .map(|r| r.iter().map(|v| v.parse().expect("number")).collect())
        .collect();
    (header, rows)
}

/// Where two texts first differ: `line N` (1-based), or `length` when one is a prefix of the
/// other.
pub fn first_difference(a: &str, b: &str) -> String {
    a.lines()
        .zip(b.lines())
        .position(|(x, y)| x != y)
        .map_or_else(|| "length".to_owned(), |i| format!("line {}", i + 1))
}
