//! End-to-end: the analysis commands (`summarize`, `replay`, `report`,
//! `check`) on bad inputs — a trial index out of range, a truncated or
//! foreign `trials.parquet`, a `campaign.toml` swapped after the run —
//! exit with status 2 and one message naming the file, and write nothing.

mod common;

use common::*;
use polars::prelude::*;
use std::path::{Path, PathBuf};

const GATES: &str = "[[gate]]\nlaw = \"aogl\"\nmetric = \"peak_abs_error_m\"\nstat = \"max\"\nmax = 1000.0\n";

/// A small finished result in `tmp/r`, and a thresholds file beside it.
fn result(tmp: &TempDir) -> (PathBuf, PathBuf) {
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, line_campaign("a", 1, 3, 0.0, "wind_speed_mps = 3.0")).unwrap();
    let out = tmp.path().join("r");
    run_ok(file.to_str().unwrap(), &out, &[]);
    let gates = tmp.path().join("g.toml");
    std::fs::write(&gates, GATES).unwrap();
    (out, gates)
}

/// Runs every analysis command on `dir`; each must exit 2 with one line
/// containing every fragment of `expect`, and leave `dir` as it was.
fn every_command_refuses(dir: &Path, gates: &Path, expect: &[&str]) {
    let listing = |d: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name()).collect();
        v.sort();
        v
    };
    let before = listing(dir);
    let report_out = dir.with_file_name("report-out");
    let d = dir.to_str().unwrap();
    let commands: [Vec<&str>; 4] = [
        vec!["summarize", d],
        vec!["replay", d, "--trial", "0"],
        vec!["report", d, "--out", report_out.to_str().unwrap()],
        vec!["check", d, "--thresholds", gates.to_str().unwrap()],
    ];
    for args in commands {
        let o = crosswind(&args);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: expected exit 2:\n{err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: one message expected:\n{err}");
        for e in expect {
            assert!(err.contains(e), "{args:?}: message lacks {e:?}:\n{err}");
        }
        assert!(!err.contains("--by"), "{args:?}: blames a --by that was not given:\n{err}");
        assert!(!report_out.exists(), "{args:?}: wrote a report");
    }
    assert_eq!(listing(dir), before, "the result directory changed");
}

#[test]
fn replay_refuses_trials_outside_the_table_before_querying_it() {
    let tmp = TempDir::new("replay-range");
    let (out, _) = result(&tmp);
    for n in ["3", "9223372036854775807", "9223372036854775808", "18446744073709551615"] {
        let o = crosswind(&["replay", out.to_str().unwrap(), "--trial", n]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "--trial {n}: {err}");
        assert!(err.contains(&format!("--trial {n}")) && err.contains("trials 0 to 2"), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!out.join("replay").exists(), "a refused replay wrote its folder");
    // The last trial is still there.
    let o = crosswind(&["replay", out.to_str().unwrap(), "--trial", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_truncated_table_is_an_input_error_naming_it() {
    let tmp = TempDir::new("truncated");
    let (out, gates) = result(&tmp);
    let table = out.join("trials.parquet");
    let bytes = std::fs::read(&table).unwrap();
    std::fs::write(&table, &bytes[..bytes.len() / 2]).unwrap();
    every_command_refuses(&out, &gates, &["trials.parquet", "not a readable Parquet file"]);
}

#[test]
fn a_foreign_table_is_an_input_error_naming_it() {
    let tmp = TempDir::new("foreign");
    let (out, gates) = result(&tmp);
    // A Parquet file of another program: no crosswind footer, other columns.
    let mut df = df!("x" => [1.0f64, 2.0], "y" => ["a", "b"]).unwrap();
    let f = std::fs::File::create(out.join("trials.parquet")).unwrap();
    ParquetWriter::new(f).finish(&mut df).unwrap();
    every_command_refuses(&out, &gates, &["trials.parquet", "not a crosswind trials table"]);
}

#[test]
fn a_swapped_campaign_file_is_refused_by_every_command() {
    let tmp = TempDir::new("swapped");
    let (out, gates) = result(&tmp);
    // Another campaign of the same name and shape (another seed): the rows
    // would be replayed, reported and gated as if it had made them.
    let other = line_campaign("a", 2, 3, 0.0, "wind_speed_mps = 3.0");
    std::fs::write(out.join("campaign.toml"), other).unwrap();
    every_command_refuses(&out, &gates, &["campaign.toml", "does not match", "trials.parquet"]);
}
