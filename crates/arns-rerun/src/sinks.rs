//! Where a recording's messages go: the `.rrd` file, a live viewer, or both through one
//! stream, and how many steps each batch holds.

use std::path::Path;

use ::rerun::{RecordingStream, RecordingStreamBuilder, RecordingStreamError};

use super::{layout, live, RecordError, RecordingMeta, APPLICATION_ID, BATCH_STEPS};

/// Where a recording goes: a `.rrd` file, a live viewer, or both (one stream, two sinks).
#[derive(Debug, Clone, Default)]
pub struct Destination<'a> {
    /// The `.rrd` file (deterministic recording id).
    pub file: Option<&'a Path>,
    /// A viewer or server to stream to (its own recording id).
    pub live: Option<live::LiveTarget>,
}

/// Simulated time per batch when streaming live at real time: the viewer updates ten times
/// per second ([`live::LiveTarget::paced`] scales it with the pacing factor).
pub const LIVE_BATCH_S: f64 = 0.1;

/// Steps per batch: [`BATCH_STEPS`] for a file, the live target's batch time otherwise.
pub(crate) fn batch_steps(dest: &Destination<'_>, timestep_s: f64) -> usize {
    match &dest.live {
        Some(target) if target.batch_s.is_finite() => {
            ((target.batch_s / timestep_s).round() as usize).clamp(1, BATCH_STEPS)
        }
        _ => BATCH_STEPS,
    }
}

/// The recording stream to `dest` (file, live, or both), and the live stream's counters.
pub(crate) fn open_stream(
    dest: &Destination<'_>,
    meta: &RecordingMeta,
    focus: &[String],
) -> Result<(RecordingStream, Option<live::LiveHandle>), RecordError> {
    use ::rerun::sink::{FileSink, LogSink};
    let builder = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(recording_id_for(meta))
        .enabled(true)
        // Rows sent with `log` (static data, properties, events) are cut into chunks only
        // where this recorder flushes (end of `create`, each batch send with pending
        // events, `finish`), not on the batcher's 200 ms timer: identical runs give
        // identical chunks, so `rerun rrd compare` accepts them.
        .batcher_config(::rerun::log::ChunkBatcherConfig::NEVER)
        .with_blueprint(layout::blueprint(focus));
    let (live_sink, live) = match &dest.live {
        Some(target) => {
            let (sink, handle) = live::LiveSink::new(target);
            (Some(sink), Some(handle))
        }
        None => (None, None),
    };
    let stream = match (dest.file, live_sink) {
        (Some(path), None) => builder.save(path)?,
        (Some(path), Some(sink)) => {
            let file = FileSink::new(path).map_err(RecordingStreamError::from)?;
            let sinks: Vec<Box<dyn LogSink>> = vec![Box::new(file), Box::new(sink)];
            builder.set_sinks(sinks)?
        }
        (None, Some(sink)) => {
            let sinks: Vec<Box<dyn LogSink>> = vec![Box::new(sink)];
            builder.set_sinks(sinks)?
        }
        (None, None) => {
            return Err(RecordError::Invalid {
                what: "a recording needs a file or a live target".into(),
            })
        }
    };
    Ok((stream, live))
}

/// FNV-1a, 64 bit: a hash that is stable across Rust versions and platforms.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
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
    format!("{name}-{:016x}", fnv1a64(meta.scenario_json.as_bytes()))
}
