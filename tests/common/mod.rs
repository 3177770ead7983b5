//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (tests run with the package directory as cwd).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().expect("workspace root")
}

/// A fresh, empty folder under the system temp dir, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> Self {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let p = std::env::temp_dir().join(format!(
            "crosswind-test-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs the built `crosswind` binary from the workspace root.
pub fn crosswind(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_crosswind"))
        .args(args)
        .current_dir(root())
        .env("CI", "1")
        .output()
        .expect("run crosswind")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Runs a campaign into `out` and panics with its stderr on failure.
pub fn run_ok(campaign: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", campaign, "--out", out.to_str().unwrap(), "--no-progress"];
    args.extend_from_slice(extra);
    let o = crosswind(&args);
    assert!(o.status.success(), "crosswind {args:?} failed:\n{}", stderr(&o));
    o
}
