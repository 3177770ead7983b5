//! Advisory locks on small files, so that two processes never share a
//! result directory's work.
//!
//! The lock is the operating system's (`File::try_lock`: `flock(2)` on Unix,
//! `LockFileEx` on Windows), held through an open handle: it is released
//! when the holder exits, however it exits, so a crash never leaves a stale
//! lock behind. An exclusive holder writes its process id into the file, so
//! that a refused process can name it, and removes the file when it lets go
//! normally (a crash leaves the file, harmless: only the lock on it counts).
//! Removing a lock file is safe only together with a check on the taker's
//! side: a process that locked a file which was removed meanwhile (it
//! opened the name just before) holds a lock nobody else sees, so after
//! locking, the taker checks that the name still leads to the file it holds
//! and otherwise tries again — the scheme of BSD `lockf(1)` and Python's
//! `filelock`. Nothing here imports the rest of the crate.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// Exclusive (one holder) or shared (any number of shared holders, no
/// exclusive one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Exclusive,
    Shared,
}

/// A held lock; dropping it releases it (and an exclusive holder removes
/// the file first).
#[derive(Debug)]
pub struct Held {
    file: File,
    mode: Mode,
    pub path: PathBuf,
}

impl Held {
    /// Releases the lock now.
    pub fn release(self) {
        drop(self);
    }
}

impl Drop for Held {
    fn drop(&mut self) {
        if self.mode == Mode::Exclusive && same_file(&self.file, &self.path) {
            let _ = std::fs::remove_file(&self.path);
        }
        let _ = self.file.unlock();
    }
}

/// Whether `path` still names the file open as `file`.
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Elsewhere an open file cannot be removed, so the name is the file.
#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Why a lock was not taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds it; `pid` is the exclusive holder's, when it
    /// wrote one (shared holders write none).
    #[error("{} is held by {}", path.display(), holder(*pid))]
    Busy { path: PathBuf, pid: Option<u32> },
    /// The filesystem has no locks (Lustre mounted without `flock`, NFS
    /// without a lock daemon).
    #[error("{}: the filesystem does not support file locks: {source}", path.display())]
    Unsupported { path: PathBuf, source: std::io::Error },
    #[error("{}: cannot lock: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
}

fn holder(pid: Option<u32>) -> String {
    match pid {
        Some(p) => format!("process {p}"),
        None => "other processes".into(),
    }
}

/// Tries to take the lock on `path` (created if absent) without waiting.
pub fn try_lock(path: &Path, mode: Mode) -> Result<Held, LockError> {
    let io = |source| LockError::Io { path: path.to_path_buf(), source };
    loop {
        let mut file = OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path).map_err(io)?;
        let taken = match mode {
            Mode::Exclusive => file.try_lock(),
            Mode::Shared => file.try_lock_shared(),
        };
        match taken {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut text = String::new();
                let _ = file.read_to_string(&mut text);
                // An exclusive holder has written its id; shared holders none.
                return Err(LockError::Busy { path: path.to_path_buf(), pid: text.trim().parse().ok() });
            }
            Err(TryLockError::Error(e)) if e.kind() == std::io::ErrorKind::Unsupported => {
                return Err(LockError::Unsupported { path: path.to_path_buf(), source: e });
            }
            Err(TryLockError::Error(e)) => return Err(io(e)),
        }
        if !same_file(&file, path) {
            // Removed by its last holder between our open and our lock.
            continue;
        }
        // Holding the lock: whatever id the file holds is a dead holder's.
        // An exclusive holder writes its own; shared holders leave it empty.
        file.set_len(0).map_err(io)?;
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        if mode == Mode::Exclusive {
            writeln!(file, "{}", std::process::id()).map_err(io)?;
            file.flush().map_err(io)?;
        }
        return Ok(Held { file, mode, path: path.to_path_buf() });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exclusive_excludes_and_shared_shares_within_one_process() {
        // flock(2) locks belong to the open file description, so two handles
        // in one process exclude each other as two processes would.
        let dir = std::env::temp_dir().join(format!("crosswind-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(".x.lock");
        let a = try_lock(&p, Mode::Exclusive).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap().trim(), std::process::id().to_string());
        match try_lock(&p, Mode::Exclusive) {
            Err(LockError::Busy { pid, .. }) => assert_eq!(pid, Some(std::process::id())),
            other => panic!("{other:?}"),
        }
        assert!(matches!(try_lock(&p, Mode::Shared), Err(LockError::Busy { .. })));
        a.release();
        let s1 = try_lock(&p, Mode::Shared).unwrap();
        let s2 = try_lock(&p, Mode::Shared).unwrap();
        // The dead exclusive holder's id is gone: nobody is named wrongly.
        match try_lock(&p, Mode::Exclusive) {
            Err(LockError::Busy { pid, .. }) => assert_eq!(pid, None),
            other => panic!("{other:?}"),
        }
        drop(s1);
        drop(s2);
        // Shared holders leave the file; an exclusive one removes it.
        assert!(p.exists());
        let b = try_lock(&p, Mode::Exclusive).unwrap();
        drop(b);
        assert!(!p.exists());
        // A handle opened before the removal does not give a lock that
        // excludes nobody: the taker notices and locks the new file.
        let stale = std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(&p).unwrap();
        std::fs::remove_file(&p).unwrap();
        stale.try_lock().unwrap();
        let c = try_lock(&p, Mode::Exclusive).unwrap();
        assert!(matches!(try_lock(&p, Mode::Exclusive), Err(LockError::Busy { .. })));
        drop(c);
        drop(stale);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
