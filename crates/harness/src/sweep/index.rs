//! The sweep index: how each variant ended and where its files are (`sweep.json`, or one
//! file per shard).

use serde::Serialize;

use super::{Assignment, Axis, Shard};
use crate::record::summary::{Peak, Transition};
use crate::simulation::Status;

/// How a variant ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum VariantStatus {
    /// Not started: the sweep was interrupted first.
    NotRun { signal: i32 },
    /// The variant does not fit its model (bad joint/actuator/geom name, model not loadable).
    Invalid { message: String },
    /// Its trace or summary could not be written.
    IoError { message: String },
    /// It ran: how the run ended, serialized as [`Status`] itself (same `kind` tags:
    /// `completed`, `diverged`, `failed`, `interrupted`).
    #[serde(untagged)]
    Ran(Status),
}

impl VariantStatus {
    /// The variant ran to its end.
    pub const COMPLETED: VariantStatus = VariantStatus::Ran(Status::Completed);

    /// One-line description for the terminal.
    pub fn describe(&self) -> String {
        match self {
            Self::Ran(Status::Completed) => "completed".to_owned(),
            Self::Ran(Status::Diverged { t, reason }) => {
                format!("diverged at t = {t:.4} s: {reason}")
            }
            Self::Ran(Status::Failed { t, message }) => {
                format!("failed at t = {t:.4} s: {message}")
            }
            Self::Ran(Status::Interrupted { t, signal }) => {
                format!("interrupted by signal {signal} at t = {t:.4} s")
            }
            Self::NotRun { signal } => format!("not run (interrupted by signal {signal})"),
            Self::Invalid { message } => format!("invalid: {message}"),
            Self::IoError { message } => format!("I/O error: {message}"),
        }
    }
}

/// One variant in the index.
#[derive(Debug, Clone, Serialize)]
pub struct VariantEntry {
    pub index: usize,
    pub name: String,
    /// The values set (one per axis, in axis order).
    pub set: Vec<Assignment>,
    pub status: VariantStatus,
    /// Summary JSON, relative to the index's directory (absent when not written).
    pub summary: Option<String>,
    /// CSV trace, relative to the index's directory (`vNNN.csv.incomplete` when the run
    /// ended early; absent when not written).
    pub csv: Option<String>,
    pub complete: bool,
    pub transitions: Vec<Transition>,
    /// Peak depth/force/stress (absent when the variant did not run).
    pub peak: Option<Peak>,
}

/// The sweep index (`sweep.json`, or `sweep.shard-K-of-N.json` for one shard). Contains
/// nothing that depends on the number of threads, so it is deterministic too.
#[derive(Debug, Clone, Serialize)]
pub struct SweepIndex {
    /// The base scenario's name.
    pub scenario: String,
    /// The scenario file or embedded name.
    pub source: String,
    pub axes: Vec<Axis>,
    /// Variants in the whole sweep (all shards).
    pub variants_total: usize,
    /// Present when this index covers one shard only.
    pub shard: Option<Shard>,
    /// This index's variants, by index.
    pub variants: Vec<VariantEntry>,
}

impl SweepIndex {
    /// Interrupted (a signal), invalid (bad input), failed (runtime) and I/O-error counts.
    pub fn first_signal(&self) -> Option<i32> {
        self.variants.iter().find_map(|v| match v.status {
            VariantStatus::Ran(Status::Interrupted { signal, .. })
            | VariantStatus::NotRun { signal } => Some(signal),
            _ => None,
        })
    }

    /// Whether any variant did not fit its model.
    pub fn any_invalid(&self) -> bool {
        self.variants
            .iter()
            .any(|v| matches!(v.status, VariantStatus::Invalid { .. }))
    }

    /// Whether any variant did not complete.
    pub fn any_failed(&self) -> bool {
        self.variants
            .iter()
            .any(|v| v.status != VariantStatus::COMPLETED)
    }
}
