//! Subcommands beyond `run`/`list`/`validate`/`show`/`schema` (those live in main.rs), one
//! module each.

pub mod check;
pub mod compare;
pub mod figures;
pub mod junit;
pub mod live;
pub mod replay;
pub mod sweep;
pub mod sweep_merge;

/// An error with the exit code it maps to (2 bad input, 1 runtime failure).
#[derive(Debug)]
pub struct Failure {
    pub code: u8,
    pub error: anyhow::Error,
}

/// Bad input: exit code 2.
pub fn bad_input(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: 2,
        error: e.into(),
    }
}

/// Runtime failure: exit code 1.
pub fn runtime(e: impl Into<anyhow::Error>) -> Failure {
    Failure {
        code: 1,
        error: e.into(),
    }
}

/// Install the SIGINT/SIGTERM handlers: the first signal stores its number (2 or 15) in the
/// returned flag, which the run loop checks every step (traces are closed and kept, marked
/// incomplete); a second signal while the first is being handled ends the process at once
/// with 128 + the signal number.
pub fn interrupt_flag() -> Result<std::sync::Arc<std::sync::atomic::AtomicUsize>, Failure> {
    use std::sync::atomic::{AtomicBool, AtomicUsize};
    use std::sync::Arc;
    let signal = Arc::new(AtomicUsize::new(0));
    let seen = Arc::new(AtomicBool::new(false));
    for (sig, value) in [
        (signal_hook::consts::SIGINT, 2usize),
        (signal_hook::consts::SIGTERM, 15usize),
    ] {
        signal_hook::flag::register_conditional_shutdown(sig, 128 + value as i32, seen.clone())
            .map_err(runtime)?;
        signal_hook::flag::register(sig, seen.clone()).map_err(runtime)?;
        signal_hook::flag::register_usize(sig, signal.clone(), value).map_err(runtime)?;
    }
    Ok(signal)
}

/// A scenario name as a directory name: anything but `[A-Za-z0-9._-]` becomes `_`.
pub fn dir_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect()
}
