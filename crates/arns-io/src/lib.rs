//! The nervous system's files, without MuJoCo: the configuration JSON (`arns replay --config`,
//! a scenario's `arns` section) with errors that name the file, the JSON path and the value;
//! sensor replay (tissue → spiking → interpretation on a recorded stimulus CSV); and files that
//! only carry their final name once complete. The simulation crate (`harness`) and the Python
//! binding build on it; it depends on `arns-core` alone among this project's crates.

pub mod atomic;
pub mod csv_file;
pub mod hash;
pub mod replay;

/// The message for a JSON syntax error: where, then serde_json's text.
pub fn json_syntax_message(e: &serde_json::Error) -> String {
    format!(
        "invalid JSON at line {}, column {}: {e}",
        e.line(),
        e.column()
    )
}
