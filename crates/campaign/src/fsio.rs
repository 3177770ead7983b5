//! Durable files: every file crosswind writes whole goes through here, and
//! nothing here imports the rest of the crate.
//!
//! A result must survive a crash or a power cut in one of two states — the
//! old one or the new one, never half of each. The sequence is the one
//! POSIX leaves to applications (see the Linux `rename(2)` and `fsync(2)`
//! manual pages, and PostgreSQL's `durable_rename` in
//! `src/backend/storage/file/fd.c`): write a temporary file beside the
//! target, `fsync` it, `rename` it over the target, then `fsync` the
//! directory so that the rename itself is on disk.

use anyhow::{Context, Result};
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// `.NAME.tmp` beside `path`: a hidden name no reader looks for.
pub fn tmp_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.tmp"))
}

/// The folder holding `path` (`.` for a bare file name).
pub fn parent_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// `fsync` of a directory, so that the names created, renamed or removed
/// in it are on disk. Directories cannot be opened for writing; a
/// read-only handle is what `fsync` needs on Linux.
pub fn sync_dir(dir: &Path) -> Result<()> {
    File::open(dir).and_then(|d| d.sync_all()).with_context(|| format!("syncing the folder {}", dir.display()))
}

/// Makes `tmp` (already written and closed) durable as `path`: `fsync` the
/// file, rename it over `path`, `fsync` the folder. `fsync` reaches the data
/// written through any handle of the same file, so a writer that consumed
/// its `File` (polars' Parquet writers do) needs no handle of its own here.
pub fn commit(tmp: &Path, path: &Path) -> Result<()> {
    File::open(tmp).and_then(|f| f.sync_all()).with_context(|| format!("syncing {}", tmp.display()))?;
    rename_durable(tmp, path)
}

/// `rename` followed by an `fsync` of the folder(s) involved: for files and
/// for whole directories (a finished `.NAME.partial` becoming the result).
pub fn rename_durable(from: &Path, to: &Path) -> Result<()> {
    std::fs::rename(from, to).with_context(|| format!("renaming {} to {}", from.display(), to.display()))?;
    let (a, b) = (parent_of(from), parent_of(to));
    sync_dir(b)?;
    if a != b {
        sync_dir(a)?;
    }
    Ok(())
}

/// Writes `bytes` to `path` durably: a reader sees nothing or the whole file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |mut f| f.write_all(bytes).map_err(Into::into))
}

/// Writes `path` durably through `write`, which gets the temporary file.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(File) -> Result<()>) -> Result<()> {
    let tmp = tmp_path(path);
    let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
    if let Err(e) = write(file) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e.context(format!("writing {}", tmp.display())));
    }
    commit(&tmp, path)
}

/// Removes a file that may be absent; anything but "absent" is an error.
pub fn remove_if_present(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("removing {}", path.display()))
        }
        _ => Ok(()),
    }
}

/// FNV-1a 64 (Fowler, Noll & Vo; IETF draft-eastlake-fnv, offset basis
/// 0xcbf29ce484222325, prime 0x100000001b3) of `bytes`, continuing from `h`.
pub fn fnv1a64_update(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
    }
    h
}

/// The FNV-1a 64 offset basis.
pub const FNV1A64_BASIS: u64 = 0xCBF2_9CE4_8422_2325;

/// FNV-1a 64 of a file's bytes, as 16 hex digits: what a part's manifest
/// records, so that a truncated or modified part is never trusted.
pub fn file_checksum(path: &Path) -> Result<String> {
    let mut f = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut h = FNV1A64_BASIS;
    let mut buf = vec![0u8; 1 << 20];
    loop {
        let n = f.read(&mut buf).with_context(|| format!("reading {}", path.display()))?;
        if n == 0 {
            break;
        }
        h = fnv1a64_update(h, &buf[..n]);
    }
    Ok(format!("{h:016x}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_writes_replace_whole_files_and_leave_no_temporary() {
        let dir = std::env::temp_dir().join(format!("crosswind-fsio-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.bin");
        write_atomic(&p, b"hello").unwrap();
        let a = file_checksum(&p).unwrap();
        // FNV-1a 64 of "hello" (the draft's reference implementation gives the same).
        assert_eq!(a, "a430d84680aabd0b");
        write_atomic(&p, b"hellp").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hellp");
        assert_ne!(file_checksum(&p).unwrap(), a);
        assert!(!tmp_path(&p).exists());
        // A writer that fails leaves the old file as it was.
        let failed = write_atomic_with(&p, |_| anyhow::bail!("disk full"));
        assert!(failed.is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"hellp");
        remove_if_present(&p).unwrap();
        remove_if_present(&p).unwrap();
        assert!(!p.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
