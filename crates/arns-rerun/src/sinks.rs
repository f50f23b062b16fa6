//! Where a recording's messages go: the `.rrd` file, a live viewer, or both through one
//! stream, and how many steps each batch holds.

use std::path::Path;

use ::rerun::{RecordingStream, RecordingStreamBuilder};

use ::rerun::blueprint::Blueprint;

use super::file::{FileErrors, RrdFile};
use super::send::POSE_BATCHES;
use super::{live, RecordError, RecordingMeta, APPLICATION_ID, BATCH_STEPS};

/// Where a recording goes: a `.rrd` file, a live viewer, or both (one stream, two sinks).
#[derive(Debug, Clone, Default)]
pub struct Destination<'a> {
    /// The `.rrd` file (deterministic recording id).
    pub file: Option<&'a Path>,
    /// A viewer or server to stream to (its own recording id).
    pub live: Option<live::LiveTarget>,
    /// Whether the file's messages are LZ4-compressed (see the `file` module for the cost).
    pub compression: FileCompression,
}

/// Compression of a `.rrd` file's messages.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum FileCompression {
    /// Uncompressed: ~1.12× the instructions of a run without a recording, ~2.7 GB per
    /// simulated hour of finger-press.
    #[default]
    Off,
    /// LZ4, as Rerun's own file sink: ~12 % more instructions, ~1.1 GB per simulated hour.
    Lz4,
}

/// Simulated time per batch when streaming live at real time: the viewer updates ten times
/// per second ([`live::LiveTarget::paced`] scales it with the pacing factor).
pub const LIVE_BATCH_S: f64 = 0.1;

/// How long a recording's batches are.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Batches {
    /// Steps between two sends of a per-step entity.
    pub(crate) steps: usize,
    /// Batches of `steps` between two sends of a body's poses.
    pub(crate) pose_batches: usize,
}

/// [`BATCH_STEPS`] steps and poses every [`POSE_BATCHES`] batches for a file; live, the
/// target's batch time for both (so that the viewer's 3D view moves as often as its plots).
pub(crate) fn batches(dest: &Destination<'_>, timestep_s: f64) -> Batches {
    match &dest.live {
        Some(target) if target.batch_s.is_finite() => Batches {
            steps: ((target.batch_s / timestep_s).round() as usize).clamp(1, BATCH_STEPS),
            pose_batches: 1,
        },
        _ => Batches {
            steps: BATCH_STEPS,
            pose_batches: POSE_BATCHES,
        },
    }
}

/// An open recording stream and what its sinks report.
pub(crate) struct Opened {
    pub(crate) stream: RecordingStream,
    /// The live stream's counters.
    pub(crate) live: Option<live::LiveHandle>,
    /// The file sink's write errors.
    pub(crate) file_errors: Option<FileErrors>,
}

/// The recording stream to `dest` (file, live, or both), with file recording id `id` and
/// `blueprint`. No wall-clock or tick timelines.
pub(crate) fn open_stream(
    dest: &Destination<'_>,
    id: &str,
    blueprint: Blueprint,
) -> Result<Opened, RecordError> {
    use ::rerun::sink::LogSink;
    let builder = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(id)
        .enabled(true)
        // Rows sent with `log` (static data, properties, events) are cut into chunks only
        // where this recorder flushes (end of `create`, each batch send with pending
        // events, `finish`), not on the batcher's 200 ms timer: identical runs give
        // identical chunks, so `rerun rrd compare` accepts them.
        .batcher_config(::rerun::log::ChunkBatcherConfig::NEVER)
        .with_blueprint(blueprint);
    let (live_sink, live) = match &dest.live {
        Some(target) => {
            let (sink, handle) = live::LiveSink::new(target);
            (Some(sink), Some(handle))
        }
        None => (None, None),
    };
    let mut sinks: Vec<Box<dyn LogSink>> = Vec::with_capacity(2);
    let mut file_errors = None;
    if let Some(path) = dest.file {
        let (file, errors) = RrdFile::create(path, dest.compression)?;
        sinks.push(Box::new(file));
        file_errors = Some(errors);
    }
    if let Some(sink) = live_sink {
        sinks.push(Box::new(sink));
    }
    if sinks.is_empty() {
        return Err(RecordError::Invalid {
            what: "a recording needs a file or a live target".into(),
        });
    }
    let stream = builder.set_sinks(sinks)?;
    stream.set_log_time_enabled(false);
    stream.set_log_tick_enabled(false);
    Ok(Opened {
        stream,
        live,
        file_errors,
    })
}

/// The deterministic recording id: `<scenario name>-<fnv1a64 of the resolved JSON, hex>`.
pub fn recording_id_for(meta: &RecordingMeta) -> String {
    let name: String = meta
        .scenario_name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let hash = arns_io::hash::stable_hash64([meta.scenario_json.as_bytes()]);
    format!("{name}-{hash:016x}")
}
