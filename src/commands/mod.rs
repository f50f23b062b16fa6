//! Subcommands beyond `run`/`list`/`validate`/`show` (those live in main.rs), one module each.

pub mod compare;
pub mod figures;
pub mod replay;
pub mod sweep;

/// An error with the exit code it maps to (2 bad input, 1 runtime failure).
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub error: anyhow::Error,
}

/// Bad input: exit code 2.
pub fn bad_input(e: impl Into<anyhow::Error>) -> Failure {
    Failure { code: 2, error: e.into() }
}

/// Runtime failure: exit code 1.
pub fn runtime(e: impl Into<anyhow::Error>) -> Failure {
    Failure { code: 1, error: e.into() }
}
