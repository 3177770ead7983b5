//! Advisory locks on small files, so that two processes never share a
//! result directory's work.
//!
//! The lock is the operating system's (`File::try_lock`: `flock(2)` on Unix,
//! `LockFileEx` on Windows), held through an open handle: it is released
//! when the holder exits, however it exits, so a crash never leaves a stale
//! lock behind (a lock *file* stays, harmless: only the lock on it counts,
//! and removing the file could let two processes lock two different files
//! of the same name). An exclusive holder writes its process id into the
//! file, so that the refused process can name it. Nothing here imports the
//! rest of the crate.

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

/// A held lock; dropping it (or exiting) releases it.
#[derive(Debug)]
pub struct Held {
    file: File,
    pub path: PathBuf,
}

impl Held {
    /// Releases the lock now, before the handle is dropped.
    pub fn release(self) {
        let _ = self.file.unlock();
    }
}

/// Why a lock was not taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds it; `pid` is the exclusive holder's, when it
    /// wrote one (shared holders write none).
    #[error("{} is held by {}", path.display(), holder(*pid))]
    Busy { path: PathBuf, pid: Option<u32> },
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
        Err(TryLockError::Error(e)) => return Err(io(e)),
    }
    // Holding the lock: whatever id the file holds is a dead holder's (or,
    // for a shared lock, one that no longer holds it). An exclusive holder
    // writes its own; shared holders leave the file empty.
    file.set_len(0).map_err(io)?;
    file.seek(SeekFrom::Start(0)).map_err(io)?;
    if mode == Mode::Exclusive {
        writeln!(file, "{}", std::process::id()).map_err(io)?;
        file.flush().map_err(io)?;
    }
    Ok(Held { file, path: path.to_path_buf() })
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
        assert!(try_lock(&p, Mode::Exclusive).is_ok());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
