//! Files that never carry their final name before they are complete.
//!
//! An [`AtomicFile`] for `PATH` is written as `PATH.partial` (buffered). [`AtomicFile::commit`]
//! flushes it, syncs it to disk and renames it to `PATH`; [`AtomicFile::keep_incomplete`]
//! does the same to `PATH.incomplete` (a run that stopped early keeps what it wrote, under a
//! name that says so); [`AtomicFile::discard`] removes it. A reader therefore finds either no
//! `PATH`, or a complete one.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Suffix of a file being written.
pub const PARTIAL: &str = ".partial";
/// Suffix of a file whose writer stopped early (interrupted or failed run).
pub const INCOMPLETE: &str = ".incomplete";

/// `PATH` with `suffix` appended to its file name.
pub fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut s = path.as_os_str().to_owned();
    s.push(suffix);
    PathBuf::from(s)
}

/// A file written as `PATH.partial` until it is committed (see the module doc).
#[derive(Debug)]
pub struct AtomicFile {
    out: BufWriter<File>,
    path: PathBuf,
    partial: PathBuf,
}

impl AtomicFile {
    /// Creates `PATH.partial` (truncating an old one) with a 64 KiB write buffer.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let partial = with_suffix(path, PARTIAL);
        let out = BufWriter::with_capacity(1 << 16, File::create(&partial)?);
        Ok(AtomicFile {
            out,
            path: path.to_path_buf(),
            partial,
        })
    }

    /// The final path, `PATH`.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The path written to now, `PATH.partial`.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Flushes, syncs and renames to `target`.
    fn finish_as(self, target: PathBuf) -> std::io::Result<PathBuf> {
        let file = self.out.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&self.partial, &target)?;
        Ok(target)
    }

    /// Complete: flushed, synced and renamed to `PATH`, which it returns.
    pub fn commit(self) -> std::io::Result<PathBuf> {
        let target = self.path.clone();
        self.finish_as(target)
    }

    /// Stopped early: flushed, synced and renamed to `PATH.incomplete`, which it returns.
    pub fn keep_incomplete(self) -> std::io::Result<PathBuf> {
        let target = with_suffix(&self.path, INCOMPLETE);
        self.finish_as(target)
    }

    /// Never used: closed and `PATH.partial` removed.
    pub fn discard(self) -> std::io::Result<()> {
        let partial = self.partial.clone();
        drop(self.out);
        std::fs::remove_file(partial)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.out.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Writes `bytes` to `PATH` through `PATH.partial` (synced, then renamed); on an error the
/// partial file is removed.
pub fn write(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    match f.write_all(bytes) {
        Ok(()) => f.commit().map(|_| ()),
        Err(e) => {
            let _ = f.discard();
            Err(e)
        }
    }
}

/// Marker file of a directory written by [`write_dir`]: present only in a complete copy.
pub const COMPLETE_MARKER: &str = ".complete";

/// Writes `files` (paths relative to `dir`, contents) into the directory `dir` so that `dir`
/// appears only complete: into a staging directory beside it (unique per process and call),
/// marked [`COMPLETE_MARKER`], then renamed to `dir`. A `dir` that is already complete is
/// kept as it is (the contents are the caller's to make unique, e.g. a hash in the name);
/// when another process or thread wins the rename race, its copy is used and the staging
/// directory removed. Returns `dir`.
pub fn write_dir<'a>(
    dir: &Path,
    files: impl IntoIterator<Item = (&'a str, &'a [u8])>,
) -> std::io::Result<PathBuf> {
    if dir.join(COMPLETE_MARKER).is_file() {
        return Ok(dir.to_path_buf());
    }
    static STAGING: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let nth = STAGING.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let staging = with_suffix(dir, &format!(".{}.{nth}", std::process::id()));
    for (p, c) in files {
        let target = staging.join(p);
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent)?;
        }
        std::fs::write(&target, c)?;
    }
    std::fs::write(staging.join(COMPLETE_MARKER), b"")?;
    match std::fs::rename(&staging, dir) {
        Ok(()) => Ok(dir.to_path_buf()),
        // Another process won the race: use its copy.
        Err(_) if dir.join(COMPLETE_MARKER).is_file() => {
            let _ = std::fs::remove_dir_all(&staging);
            Ok(dir.to_path_buf())
        }
        Err(e) => Err(e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_appears_complete_once() {
        let root = std::env::temp_dir().join(format!("arns-atomic-dir-{}", std::process::id()));
        let dir = root.join("models");
        let files = [("a.xml", &b"<a/>"[..]), ("sub/b.xml", &b"<b/>"[..])];
        assert_eq!(write_dir(&dir, files).unwrap(), dir);
        assert_eq!(std::fs::read(dir.join("sub/b.xml")).unwrap(), b"<b/>");
        assert!(dir.join(COMPLETE_MARKER).is_file());
        // A second call keeps the complete copy and leaves no staging directory behind.
        write_dir(&dir, [("a.xml", &b"other"[..])]).unwrap();
        assert_eq!(std::fs::read(dir.join("a.xml")).unwrap(), b"<a/>");
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1);
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn the_final_name_appears_only_when_complete() {
        let dir = std::env::temp_dir().join(format!("arns-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.csv");
        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"x,y\n").unwrap();
        assert!(!path.exists() && dir.join("a.csv.partial").exists());
        assert_eq!(f.commit().unwrap(), path);
        assert_eq!(std::fs::read(&path).unwrap(), b"x,y\n");
        assert!(!dir.join("a.csv.partial").exists());

        let mut g = AtomicFile::create(&dir.join("b.csv")).unwrap();
        g.write_all(b"1\n").unwrap();
        assert_eq!(g.keep_incomplete().unwrap(), dir.join("b.csv.incomplete"));
        assert!(!dir.join("b.csv").exists());

        AtomicFile::create(&dir.join("c.csv"))
            .unwrap()
            .discard()
            .unwrap();
        assert!(!dir.join("c.csv.partial").exists() && !dir.join("c.csv").exists());

        write(&dir.join("d.json"), b"{}\n").unwrap();
        assert_eq!(std::fs::read(dir.join("d.json")).unwrap(), b"{}\n");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
