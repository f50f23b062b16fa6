//! Streaming a recording to a running viewer or server over gRPC, without ever holding up the
//! simulation or the `.rrd` file.
//!
//! Rerun's own `GrpcSink` blocks its caller when its queue is full or the viewer is gone,
//! and a multi-sink stream sends to its sinks in turn, so a slow or vanished viewer would
//! stall the file and the loop. [`LiveSink`] puts a bounded queue in front of it: `send`
//! only tries to enqueue and counts what it had to drop; a worker thread forwards the queue to
//! a gRPC client (and is the only thread that may block on it); the stream is sent
//! uncompressed. Messages of the recording
//! store are re-addressed to the live recording id, so that re-running a scenario into an
//! open viewer gives a second recording instead of merging into the first, while the file
//! keeps its deterministic id.

use std::net::{TcpStream, ToSocketAddrs};
use std::str::FromStr as _;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use ::rerun::external::re_grpc_client::write::{Client, ClientConnectionState, Options};
use ::rerun::external::re_log_encoding::Compression;
use ::rerun::external::re_log_types::{LogMsg, StoreKind};
use ::rerun::external::re_uri::ProxyUri;
use ::rerun::sink::{LogSink, SinkFlushError};

/// The URL `--connect` uses when none is given: a viewer or `rerun --serve-grpc` on this machine.
pub const DEFAULT_CONNECT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

/// Messages that may wait for the viewer before further ones are dropped. A batch (0.1 s of
/// simulated time) is about 27 messages, so this holds about 4 s of a live run, a few MB.
pub const QUEUE_MESSAGES: usize = 1024;

/// How long [`probe`] waits for the receiver to accept a connection.
pub const PROBE_TIMEOUT: Duration = Duration::from_secs(2);

/// How long finishing a run waits for the viewer to take the queued messages.
pub const FLUSH_TIMEOUT: Duration = Duration::from_secs(5);

/// Why a live stream could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LiveError {
    /// The URL is not a Rerun proxy URL.
    #[error("{url}: not a Rerun gRPC URL ({message}), expected e.g. {DEFAULT_CONNECT_URL}")]
    BadUrl { url: String, message: String },
    /// Nothing accepted a connection at the URL's address within [`PROBE_TIMEOUT`].
    #[error(
        "{url}: no Rerun viewer or server is listening ({message}); start one with `rerun` or \
         `rerun --serve-grpc` (pip install \"rerun-sdk==0.36.*\"), or use --spawn"
    )]
    Unreachable { url: String, message: String },
    /// `--spawn` could not start a viewer.
    #[error(
        "cannot start a Rerun viewer ({message}); install one with \
         pip install \"rerun-sdk==0.36.*\", or use --connect=URL"
    )]
    Spawn { message: String },
}

/// Starts `rerun` from PATH listening on the default port (or reuses a viewer already
/// listening there); returns its URL.
pub fn spawn_viewer() -> Result<String, LiveError> {
    let opts = ::rerun::SpawnOptions::default();
    ::rerun::spawn(&opts).map_err(|e| LiveError::Spawn {
        message: e.to_string(),
    })?;
    Ok(format!("rerun+http://127.0.0.1:{}/proxy", opts.port))
}

/// A probed live target.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveTarget {
    /// The proxy URL, as given.
    pub url: String,
    /// The parsed URL ([`probe`]).
    pub uri: ProxyUri,
    /// The recording id of the live stream.
    pub recording_id: String,
    /// Simulated time per batch, s: the viewer gets new data every `batch_s` of simulated
    /// time ([`crate::LIVE_BATCH_S`] by default; the recorder never batches more than
    /// [`crate::BATCH_STEPS`] steps).
    pub batch_s: f64,
}

impl LiveTarget {
    /// Probes `url` ([`probe`]) and names the live recording `recording_id`.
    pub fn new(url: &str, recording_id: String) -> Result<Self, LiveError> {
        Ok(LiveTarget {
            url: url.to_owned(),
            uri: probe(url)?,
            recording_id,
            batch_s: crate::LIVE_BATCH_S,
        })
    }

    /// Batches that keep the viewer's updates at [`crate::LIVE_BATCH_S`] of wall-clock time
    /// for a run paced at `factor` × real time; an unpaced run (`factor` 0) sends the file's
    /// batches, since a viewer cannot follow it anyway and fewer, larger messages keep up.
    pub fn paced(mut self, factor: f64) -> Self {
        self.batch_s = if factor > 0.0 {
            crate::LIVE_BATCH_S * factor
        } else {
            f64::INFINITY
        };
        self
    }
}

/// Parses `url` and checks within [`PROBE_TIMEOUT`] that something accepts TCP connections at
/// its address, so that a run does not start streaming into nothing.
pub fn probe(url: &str) -> Result<ProxyUri, LiveError> {
    let uri = ProxyUri::from_str(url).map_err(|e| LiveError::BadUrl {
        url: url.to_owned(),
        message: e.to_string(),
    })?;
    let host = uri.origin.host.to_string();
    let host = host.trim_start_matches('[').trim_end_matches(']');
    let unreachable = |message: String| LiveError::Unreachable {
        url: url.to_owned(),
        message,
    };
    let addrs: Vec<_> = (host, uri.origin.port)
        .to_socket_addrs()
        .map_err(|e| unreachable(format!("cannot resolve {host}: {e}")))?
        .collect();
    let deadline = Instant::now() + PROBE_TIMEOUT;
    let mut last = String::from("no address");
    for addr in addrs {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            break;
        }
        match TcpStream::connect_timeout(&addr, left) {
            Ok(_) => return Ok(uri),
            Err(e) => last = format!("{addr}: {e}"),
        }
    }
    Err(unreachable(last))
}

/// A fresh recording id for a live stream: the scenario's name, the wall-clock time and the
/// process id (unique per run on one machine).
pub fn fresh_recording_id(scenario: &str) -> String {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    format!(
        "{scenario}-live-{}-{:09}-{}",
        now.as_secs(),
        now.subsec_nanos(),
        std::process::id()
    )
}

/// What a live stream delivered.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LiveReport {
    /// The URL streamed to.
    pub url: String,
    /// The live recording id.
    pub recording_id: String,
    /// Messages handed to the gRPC client.
    pub sent: u64,
    /// Messages dropped because the queue was full or the viewer was gone.
    pub dropped: u64,
    /// The connection was lost (or never made) before the run finished.
    pub lost: bool,
}

#[derive(Debug, Default)]
struct Counters {
    sent: AtomicU64,
    dropped: AtomicU64,
    lost: AtomicBool,
}

/// A [`LogSink`] that never blocks: see the module doc.
#[derive(Debug)]
pub struct LiveSink {
    /// `None` once dropped (closes the queue).
    tx: Option<SyncSender<LogMsg>>,
    /// The worker's end signal (a `Receiver` is not `Sync`, a sink must be).
    done: Mutex<Option<Receiver<()>>>,
    counters: Arc<Counters>,
    recording_id: String,
}

/// A handle on a [`LiveSink`]'s counters that outlives the sink (the stream owns the sink).
#[derive(Debug, Clone)]
pub struct LiveHandle {
    counters: Arc<Counters>,
    url: String,
    recording_id: String,
}

impl LiveHandle {
    /// What the stream delivered so far.
    pub fn report(&self) -> LiveReport {
        LiveReport {
            url: self.url.clone(),
            recording_id: self.recording_id.clone(),
            sent: self.counters.sent.load(Ordering::Relaxed),
            dropped: self.counters.dropped.load(Ordering::Relaxed),
            lost: self.counters.lost.load(Ordering::Relaxed),
        }
    }
}

impl LiveSink {
    /// A sink streaming to `target` under its recording id, and a handle on its counters.
    pub fn new(target: &LiveTarget) -> (Self, LiveHandle) {
        let uri = target.uri.clone();
        let (tx, rx) = std::sync::mpsc::sync_channel::<LogMsg>(QUEUE_MESSAGES);
        let (done_tx, done_rx) = std::sync::mpsc::sync_channel::<()>(1);
        let counters = Arc::new(Counters::default());
        let worker_counters = Arc::clone(&counters);
        std::thread::Builder::new()
            .name("arns-live".into())
            .spawn(move || {
                // Uncompressed: the viewer runs on this machine or its network, and LZ4 would
                // cost the simulating machine about as much again as the file's compression.
                let options = Options {
                    compression: Compression::Off,
                    ..Options::default()
                };
                forward(&rx, &Client::new(uri, options), &worker_counters);
                let _ = done_tx.send(());
            })
            .ok();
        let handle = LiveHandle {
            counters: Arc::clone(&counters),
            url: target.url.clone(),
            recording_id: target.recording_id.clone(),
        };
        let sink = LiveSink {
            tx: Some(tx),
            done: Mutex::new(Some(done_rx)),
            counters,
            recording_id: target.recording_id.clone(),
        };
        (sink, handle)
    }

    fn drop_one(&self) {
        self.counters.dropped.fetch_add(1, Ordering::Relaxed);
    }
}

/// The worker: forwards queued messages to the gRPC client until the queue closes; once the
/// connection is gone, counts the rest as dropped. Then flushes what the client holds.
fn forward(rx: &Receiver<LogMsg>, grpc: &Client, counters: &Counters) {
    for msg in rx {
        if let ClientConnectionState::Disconnected(_) = grpc.status() {
            counters.lost.store(true, Ordering::Relaxed);
            counters.dropped.fetch_add(1, Ordering::Relaxed);
            continue;
        }
        grpc.send_blocking(msg);
        counters.sent.fetch_add(1, Ordering::Relaxed);
    }
    if grpc.flush_blocking(FLUSH_TIMEOUT).is_err() {
        counters.lost.store(true, Ordering::Relaxed);
    }
}

impl LogSink for LiveSink {
    fn send(&self, mut msg: LogMsg) {
        if msg.store_id().kind() == StoreKind::Recording {
            let id = msg
                .store_id()
                .clone()
                .with_recording_id(self.recording_id.clone());
            msg.set_store_id(id);
        }
        // Full (the viewer is slow) or closed (the worker has stopped): drop and count.
        let sent = self.tx.as_ref().is_some_and(|tx| tx.try_send(msg).is_ok());
        if !sent {
            self.drop_one();
        }
    }

    /// Returns at once: the queue is handed over when the sink is dropped (see `Drop`), and a
    /// lost viewer is reported by the counters, never by failing the run or its file.
    fn flush_blocking(&self, _timeout: Duration) -> Result<(), SinkFlushError> {
        Ok(())
    }
}

impl Drop for LiveSink {
    /// Closes the queue and gives the worker [`FLUSH_TIMEOUT`] to forward the rest and flush;
    /// a worker still blocked on a vanished viewer after that is left to the process exit.
    fn drop(&mut self) {
        drop(self.tx.take());
        let done = self
            .done
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
        if let Some(done) = done {
            if done.recv_timeout(FLUSH_TIMEOUT + PROBE_TIMEOUT).is_err() {
                self.counters.lost.store(true, Ordering::Relaxed);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn target() -> LiveTarget {
        LiveTarget {
            url: DEFAULT_CONNECT_URL.into(),
            uri: ProxyUri::from_str(DEFAULT_CONNECT_URL).unwrap(),
            recording_id: "r".into(),
            batch_s: crate::LIVE_BATCH_S,
        }
    }

    #[test]
    fn live_batches_are_a_tenth_of_a_wall_clock_second_and_unpaced_runs_use_the_files() {
        assert_eq!(target().batch_s, 0.1);
        assert!((target().paced(8.0).batch_s - 0.8).abs() < 1e-12);
        assert!((target().paced(0.5).batch_s - 0.05).abs() < 1e-12);
        assert!(target().paced(0.0).batch_s.is_infinite());
    }

    #[test]
    fn urls_that_are_not_rerun_proxies_are_refused_and_closed_ports_unreachable() {
        let e = probe("localhost:9876").unwrap_err().to_string();
        assert!(e.contains("not a Rerun gRPC URL"), "{e}");
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let url = format!("rerun+http://127.0.0.1:{port}/proxy");
        let start = Instant::now();
        let e = probe(&url).unwrap_err();
        assert!(matches!(e, LiveError::Unreachable { .. }), "{e}");
        assert!(start.elapsed() <= PROBE_TIMEOUT + Duration::from_millis(500));
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let port = listener.local_addr().unwrap().port();
        assert!(probe(&format!("rerun+http://127.0.0.1:{port}/proxy")).is_ok());
    }
}
