//! What a recording says about its run ([`RecordingMeta`]), its parts side by side
//! ([`Part`]), and why one could not be made ([`RecordError`]).

use ::rerun::{RecordingStreamError, SerializationError};

use crate::SceneGeometry;

/// Descriptive data about the run, stored as recording properties.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingMeta {
    pub scenario_name: String,
    /// The resolved scenario, as JSON.
    pub scenario_json: String,
    pub program_version: String,
    pub mujoco_version: String,
    /// Control time step T_s, seconds.
    pub timestep_s: f64,
    /// One name per joint, in the order of `StepRecord::q` etc.
    pub joint_names: Vec<String>,
}

/// Why a recording could not be created or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// The Rerun SDK refused to create or write the stream (e.g. the file cannot be created).
    #[error("rerun stream: {0}")]
    Stream(#[from] RecordingStreamError),
    /// Data could not be serialised to Arrow.
    #[error("rerun serialisation: {0}")]
    Serialization(#[from] SerializationError),
    /// An argument is out of range (`what` says which).
    #[error("invalid recorder setting: {what}")]
    Invalid { what: String },
    /// The file sink could not write everything out.
    #[error("writing the rrd file: {message}")]
    Sink { message: String },
    /// The recorder was already finished.
    #[error("recorder already finished")]
    Finished,
    /// The input slices are shorter than the scene or the joint list needs.
    #[error("step record too short: {what}")]
    ShortRecord { what: String },
}

impl From<RecordError> for std::io::Error {
    fn from(err: RecordError) -> Self {
        let kind = match err {
            RecordError::ShortRecord { .. } | RecordError::Invalid { .. } => {
                std::io::ErrorKind::InvalidInput
            }
            _ => std::io::ErrorKind::Other,
        };
        std::io::Error::new(kind, err)
    }
}

/// One run of a side-by-side recording ([`crate::RerunRecorder::create_side_by_side`]): the root
/// entity its recorder writes under, and what the run is.
#[derive(Debug, Clone, Copy)]
pub struct Part<'a> {
    /// Root entity name (e.g. `arns`, `baseline`); empty only for a single-run recording.
    pub root: &'a str,
    pub meta: &'a RecordingMeta,
    pub scene: &'a SceneGeometry,
}
