//! `arns run --connect`: a real Rerun 0.36 receiver (`rerun --bind … --save`, the PyPI CLI that
//! scripts/test.sh installs, path in `ARNS_RERUN`) gets what the `.rrd` beside it holds; a
//! receiver killed mid-run costs a warning, not the run; an unreachable URL is bad input before
//! anything is simulated or written.

use std::net::{TcpListener, TcpStream};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::common;
use common::stderr;

/// The Rerun CLI: `ARNS_RERUN` (set by scripts/test.sh), else `rerun` from PATH.
fn rerun_cli() -> Command {
    Command::new(std::env::var("ARNS_RERUN").unwrap_or_else(|_| "rerun".into()))
}

/// A scratch directory (removed with the guard) and a free port.
fn setup(name: &str) -> (tempfile::TempDir, std::path::PathBuf, u16) {
    let guard = common::scratch(name);
    let dir = guard.path().to_path_buf();
    (guard, dir, free_port())
}

/// A TCP port nothing listens on right now.
fn free_port() -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind");
    l.local_addr().expect("addr").port()
}

/// A receiver on loopback saving to `save`, once it accepts connections.
fn receiver(port: u16, save: &Path) -> Child {
    let child = rerun_cli()
        .args(["--bind", "127.0.0.1", "--port", &port.to_string(), "--save"])
        .arg(save)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start the Rerun CLI (scripts/setup-rerun.sh installs it; ARNS_RERUN names it)");
    let start = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "receiver on {port} not up"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    child
}

/// Stops a receiver the way a user does (Ctrl-C), so that it closes its file.
fn stop(mut child: Child) {
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let start = Instant::now();
    while child.try_wait().ok().flatten().is_none() {
        if start.elapsed() > Duration::from_secs(20) {
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.wait();
}

/// Runs the Rerun CLI in `dir` and asserts it succeeds (its stderr, shortened, otherwise).
fn rerun_ok(dir: &Path, args: &[&str]) {
    let o = rerun_cli()
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run the Rerun CLI");
    let err: String = String::from_utf8_lossy(&o.stderr)
        .chars()
        .take(2000)
        .collect();
    assert!(o.status.success(), "rerun {}: {err}", args.join(" "));
}

fn url(port: u16) -> String {
    format!("--connect=rerun+http://127.0.0.1:{port}/proxy")
}

#[test]
fn a_live_receiver_saves_what_the_rrd_file_holds() {
    let (_guard, dir, port) = setup("live-receiver");
    let rx = receiver(port, &dir.join("live.rrd"));
    // 8× real time: 3 s of wall clock for the 24 s run.
    let o = common::run_in(
        &[
            "run",
            "finger-press",
            &url(port),
            "--realtime=8",
            "--rrd",
            "file.rrd",
        ],
        &dir,
    );
    stop(rx);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("live: ") && err.contains("messages streamed"),
        "{err}"
    );
    assert!(!err.contains("warning"), "{err}");
    rerun_ok(
        &dir,
        &["rrd", "compare", "--unordered", "live.rrd", "file.rrd"],
    );
    rerun_ok(&dir, &["rrd", "verify", "file.rrd"]);
}

#[test]
fn a_receiver_killed_mid_run_costs_a_warning_not_the_run() {
    let (_guard, dir, port) = setup("live-killed");
    let mut rx = receiver(port, &dir.join("live.rrd"));
    // 24 s at 4× real time: 6 s; the receiver dies after 1.5 s.
    let run = common::spawn_in(
        &[
            "run",
            "finger-press",
            &url(port),
            "--realtime=4",
            "--rrd",
            "file.rrd",
            "--csv",
            "t.csv",
        ],
        &dir,
    );
    std::thread::sleep(Duration::from_millis(1500));
    rx.kill().expect("kill the receiver");
    let _ = rx.wait();
    let start = Instant::now();
    let o = run.wait_with_output().expect("arns");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("warning: live stream to") && err.contains("not delivered"),
        "{err}"
    );
    assert!(err.contains("the run and its files are complete"), "{err}");
    // The run was not held up by the vanished viewer beyond its own pacing (6 s) and the
    // flush timeout.
    assert!(
        start.elapsed() < Duration::from_secs(20),
        "{:?}",
        start.elapsed()
    );
    let (_, rows) = common::read_csv_f64(&dir.join("t.csv"));
    assert_eq!(rows.len(), 24_000, "CSV complete");
    rerun_ok(&dir, &["rrd", "verify", "file.rrd"]);
}

#[test]
fn an_unreachable_url_is_bad_input_before_anything_runs() {
    let (_guard, dir, port) = setup("live-unreachable");
    let start = Instant::now();
    let o = common::run_in(&["run", "finger-press", &url(port), "--csv", "t.csv"], &dir);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("127.0.0.1:{port}/proxy")), "{err}");
    assert!(err.contains("pip install \"rerun-sdk==0.36.*\""), "{err}");
    assert!(
        start.elapsed() < Duration::from_secs(5),
        "{:?}",
        start.elapsed()
    );
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert!(left.is_empty(), "files left: {left:?}");

    // Not a URL at all, and options that need a stream.
    let o = common::run_in(&["run", "finger-press", "--connect=localhost:9876"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not a Rerun gRPC URL"),
        "{}",
        stderr(&o)
    );
    let o = common::run_in(&["run", "finger-press", "--recording-id=x"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--recording-id"), "{}", stderr(&o));
    let o = common::run_in(&["run", "finger-press", "--realtime=-1"], &dir);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--realtime=-1"), "{}", stderr(&o));
    let left: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert!(left.is_empty(), "files left: {left:?}");
}

#[test]
fn compare_streams_both_runs_side_by_side_and_writes_the_same_files() {
    let (_guard, dir, port) = setup("live-compare");
    let rx = receiver(port, &dir.join("live.rrd"));
    let o = common::run_in(
        &[
            "compare",
            "repeated-impact",
            &url(port),
            "--realtime=0",
            "--out",
            "live",
        ],
        &dir,
    );
    stop(rx);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("messages streamed"), "{err}");
    let alone = common::run_in(&["compare", "repeated-impact", "--out", "alone"], &dir);
    assert_eq!(alone.status.code(), Some(0), "{}", stderr(&alone));
    // Lockstep changes neither simulation: the same traces and table as one after the other.
    for f in ["arns.csv", "baseline.csv", "compare.json", "compare.md"] {
        let (a, b) = (dir.join("live").join(f), dir.join("alone").join(f));
        assert!(
            std::fs::read(&a).expect("live file") == std::fs::read(&b).expect("alone file"),
            "{f} differs"
        );
    }
    // One recording, one subtree per controller, each with every step's pain class and the
    // 3D scene.
    let rec = arns_rerun::readback::open(&dir.join("live.rrd")).expect("read live.rrd");
    let (_, rows) = common::read_csv_f64(&dir.join("alone/arns.csv"));
    for root in ["arns", "baseline"] {
        let classes = rec.scalars(&format!("{root}/{}", arns_rerun::ENTITY_PAIN_CLASS));
        assert_eq!(classes.len(), rows.len(), "{root}");
        assert!(
            rec.entity_paths()
                .iter()
                .any(|e| e.starts_with(&format!("{root}/world/bodies/"))),
            "{root}: {:?}",
            rec.entity_paths()
        );
    }
    assert!(
        !rec.entity_paths()
            .iter()
            .any(|e| e.starts_with("signals") || e.starts_with("world")),
        "nothing outside the two subtrees: {:?}",
        rec.entity_paths()
    );
}
