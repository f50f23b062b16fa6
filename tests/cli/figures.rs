//! `arns figures`: writes the five PNG figures; a bad `--out` is bad input (exit 2) before
//! anything runs.

use crate::common;

use common::{arns, scratch};

const FILES: [&str; 5] = ["fig5.png", "fig7.png", "fig8.png", "fig9.png", "fig11.png"];

/// Width and height from a PNG's signature and IHDR chunk; `None` if it is not a PNG.
fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
    const SIG: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    if bytes.len() < 33 || bytes[..8] != SIG || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    if be(8) != 13 {
        return None;
    }
    Some((be(16), be(20)))
}

#[test]
fn figures_writes_five_pngs() {
    let dir_guard = scratch("figures");
    let dir = dir_guard.path().to_path_buf();
    // A directory that does not exist yet but whose parent does is created.
    let out_dir = dir.join("out");
    let out = arns()
        .args(["figures", "--out"])
        .arg(&out_dir)
        .output()
        .expect("spawn arns");
    assert!(
        out.status.success(),
        "arns figures failed: {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    for f in FILES {
        let path = out_dir.join(f);
        let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let (w, h) = png_size(&bytes).unwrap_or_else(|| panic!("{} is not a PNG", path.display()));
        assert!(w >= 800 && h >= 500, "{f}: {w}×{h} is smaller than 800×500");
        assert!(bytes.len() < 400_000, "{f}: {} bytes", bytes.len());
        assert!(stdout.contains(f), "{f} not reported on stdout:\n{stdout}");
    }
    // No temporary files are left behind.
    let mut names: Vec<String> = std::fs::read_dir(&out_dir)
        .expect("read out dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(names, want);
}

#[test]
fn figures_bad_out_is_exit_2_before_running() {
    let dir_guard = scratch("figures-bad-out");
    let dir = dir_guard.path().to_path_buf();
    let bad = dir.join("no-such-parent").join("figs");
    let start = std::time::Instant::now();
    let figures_into = |out: &std::path::Path| {
        arns()
            .args(["figures", "--out"])
            .arg(out)
            .output()
            .expect("spawn arns")
    };
    let out = figures_into(&bad);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("--out"), "stderr: {stderr}");
    assert!(stderr.contains("does not exist"), "stderr: {stderr}");
    assert!(!bad.exists());
    // Nothing was simulated: the simulations take seconds, the check milliseconds.
    assert!(
        !stderr.contains("simulations"),
        "ran before checking --out: {stderr}"
    );
    assert!(start.elapsed() < std::time::Duration::from_secs(20));

    // A file where the directory should be is bad input too.
    let file = dir.join("a-file");
    std::fs::write(&file, b"x").expect("write");
    let out = figures_into(&file);
    assert_eq!(out.status.code(), Some(2), "{out:?}");
}
