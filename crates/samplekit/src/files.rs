//! Writing files whole or not at all: the data goes to a hidden temporary file beside the
//! target (`.NAME.tmp-PID`), is flushed to disk, and is renamed over the target, so a reader
//! never sees a partial file.
//!
//! - A failed write removes its temporary file.
//! - The temporary files being written are listed process-wide ([`remove_in_flight`]), so an
//!   interrupt handler (the CLI's Ctrl-C handler) can remove them before the process exits.
//! - A temporary file left by a killed process (its PID no longer runs) is removed by the next
//!   write of the same target.
//! - A target that is a symbolic link is written through: the file it points to is replaced
//!   atomically and the link is kept.

use crate::error::{Error, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files this process is writing (one per `atomic_write` in progress).
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn in_flight() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes every temporary file (and staging directory) this process is writing. For an
/// interrupt handler that then exits: the writes in progress are abandoned, and nothing of
/// them is left on disk.
pub fn remove_in_flight() {
    for tmp in in_flight().drain(..) {
        remove(&tmp);
    }
}

fn remove(path: &Path) {
    if path.is_dir() {
        let _ = std::fs::remove_dir_all(path);
    } else {
        let _ = std::fs::remove_file(path);
    }
}

/// The file a write of `path` replaces: `path` itself, or, when it is a symbolic link, the
/// file the chain of links ends at (which need not exist yet).
fn target_of(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => match std::fs::read_link(&p) {
                Ok(next) => {
                    p = match p.parent() {
                        Some(dir) if next.is_relative() => dir.join(next),
                        _ => next,
                    }
                }
                Err(_) => break,
            },
            _ => break,
        }
    }
    p
}

/// Whether process `pid` is running (on Linux: `/proc/PID` exists). Elsewhere every process is
/// assumed alive, so nothing is removed.
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new(&format!("/proc/{pid}")).exists()
    } else {
        true
    }
}

/// Removes the temporary files of `name` in `dir` whose writer no longer runs.
fn remove_stale(dir: &Path, name: &str) {
    let prefix = format!(".{name}.tmp-");
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
            continue;
        };
        if let Ok(pid) = pid.parse::<u32>() {
            if pid != std::process::id() && !alive(pid) {
                remove(&e.path());
            }
        }
    }
}

/// The file a write of `path` replaces, its directory, and this process's temporary name
/// beside it (`.NAME.tmp-PID`); the temporaries of the same name left by dead processes are
/// removed on the way.
fn temporary(path: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let target = target_of(path);
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let name = target
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("out")
        .to_string();
    remove_stale(&dir, &name);
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    (target, dir, tmp)
}

/// Writes `path` through `f` atomically (temporary file, fsync, rename).
pub fn atomic_write_with(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let (target, _, tmp) = temporary(path);
    in_flight().push(tmp.clone());
    let result = (|| -> std::io::Result<()> {
        let file = std::fs::File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        f(&mut w)?;
        w.flush()?;
        w.get_ref().sync_all()?;
        drop(w);
        std::fs::rename(&tmp, &target)
    })();
    in_flight().retain(|t| t != &tmp);
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::invalid("file", format!("cannot write {}: {e}", path.display()))
    })
}

/// Writes `bytes` to `path` atomically.
pub fn atomic_write(path: &Path, bytes: &[u8]) -> Result<()> {
    atomic_write_with(path, |w| w.write_all(bytes))
}

/// A directory built whole before it is shown: its files are written into a hidden staging
/// directory beside the target (`.NAME.tmp-PID`, removed on interrupt like a temporary file),
/// then [`Staging::commit`] moves them into the target, the one a reader opens first (a
/// report's `index.html`) last. An interrupted build leaves the target as it was.
pub struct Staging {
    target: PathBuf,
    dir: PathBuf,
}

impl Staging {
    /// Creates the staging directory of `target` (and removes those of dead processes).
    pub fn new(target: &Path) -> Result<Staging> {
        let (target, parent, dir) = temporary(target);
        let cannot = |e: std::io::Error| {
            Error::invalid(
                "directory",
                format!("cannot create {}: {e}", target.display()),
            )
        };
        std::fs::create_dir_all(&parent).map_err(cannot)?;
        remove(&dir);
        in_flight().push(dir.clone());
        std::fs::create_dir_all(&dir).map_err(cannot)?;
        Ok(Staging { target, dir })
    }

    /// Where the files are written.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Moves every file into the target directory (creating it and its subdirectories),
    /// `last` (a path relative to the staging directory) after all the others.
    pub fn commit(self, last: &str) -> Result<()> {
        let mut files = Vec::new();
        let mut stack = vec![self.dir.clone()];
        let io = |e: std::io::Error| {
            Error::invalid(
                "directory",
                format!("cannot write {}: {e}", self.target.display()),
            )
        };
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).map_err(io)? {
                let p = e.map_err(io)?.path();
                if p.is_dir() {
                    stack.push(p);
                } else {
                    files.push(p);
                }
            }
        }
        let last = self.dir.join(last);
        files.sort_by_key(|p| (*p == last, p.clone()));
        for f in &files {
            let rel = f.strip_prefix(&self.dir).unwrap_or(f);
            let to = self.target.join(rel);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).map_err(io)?;
            }
            std::fs::rename(f, &to).map_err(io)?;
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        in_flight().retain(|t| t != &self.dir);
        remove(&self.dir);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("samplekit-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_symlinked_target_is_written_through() {
        let d = scratch("link");
        std::fs::write(d.join("real.csv"), "old").unwrap();
        std::os::unix::fs::symlink("real.csv", d.join("link.csv")).unwrap();
        atomic_write(&d.join("link.csv"), b"new").unwrap();
        let m = std::fs::symlink_metadata(d.join("link.csv")).unwrap();
        assert!(
            m.file_type().is_symlink(),
            "the link was replaced by a file"
        );
        assert_eq!(std::fs::read_to_string(d.join("real.csv")).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
    }

    #[test]
    fn a_dead_writers_temporary_is_removed_and_a_live_ones_kept() {
        let d = scratch("stale");
        // pid_max is at most 2^22 on Linux, so 2^22 + 1 never runs; PID 1 always does
        let dead = d.join(".x.csv.tmp-4194305");
        let other = d.join(".y.csv.tmp-4194305");
        std::fs::write(&dead, "partial").unwrap();
        std::fs::write(&other, "partial").unwrap();
        let parent = d.join(format!(".x.csv.tmp-{}", 1));
        std::fs::write(&parent, "init's").unwrap();
        atomic_write(&d.join("x.csv"), b"whole").unwrap();
        assert!(!dead.exists(), "the dead writer's temporary is left");
        assert!(other.exists(), "another target's temporary was removed");
        assert!(parent.exists(), "a running process's temporary was removed");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 3);
        assert_eq!(std::fs::read_to_string(d.join("x.csv")).unwrap(), "whole");
    }

    #[test]
    fn a_staged_directory_appears_whole_and_an_abandoned_one_leaves_nothing() {
        let d = scratch("stage");
        let target = d.join("report");
        std::fs::create_dir_all(&target).unwrap();
        std::fs::write(target.join("mine.txt"), "kept").unwrap();
        let s = Staging::new(&target).unwrap();
        std::fs::create_dir_all(s.path().join("fig")).unwrap();
        std::fs::write(s.path().join("fig/a.png"), "a").unwrap();
        std::fs::write(s.path().join("index.html"), "page").unwrap();
        assert!(!target.join("index.html").exists());
        s.commit("index.html").unwrap();
        assert_eq!(
            std::fs::read_to_string(target.join("fig/a.png")).unwrap(),
            "a"
        );
        assert_eq!(
            std::fs::read_to_string(target.join("index.html")).unwrap(),
            "page"
        );
        assert_eq!(
            std::fs::read_to_string(target.join("mine.txt")).unwrap(),
            "kept"
        );
        let abandoned = Staging::new(&d.join("other")).unwrap();
        std::fs::write(abandoned.path().join("index.html"), "half").unwrap();
        drop(abandoned);
        let left: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("report")]);
    }

    #[test]
    fn a_failed_write_leaves_nothing() {
        let d = scratch("fail");
        let r = atomic_write_with(&d.join("z.csv"), |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(r.unwrap_err().to_string().contains("disk full"));
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
        assert!(!in_flight().iter().any(|t| t.starts_with(&d)));
    }
}
