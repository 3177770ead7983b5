//! End-to-end: `crosswind check` — gates pass (exit 0), fail (exit 1 with
//! the failing line), or the thresholds file is bad (exit 2, key named).

mod common;

use common::*;
use std::path::Path;

fn result(tmp: &TempDir) -> std::path::PathBuf {
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "60"]);
    out
}

fn check(dir: &Path, thresholds: &str, tmp: &TempDir) -> std::process::Output {
    let f = tmp.path().join("t.toml");
    std::fs::write(&f, thresholds).unwrap();
    crosswind(&["check", dir.to_str().unwrap(), "--thresholds", f.to_str().unwrap()])
}

const PASSING: &str = r#"
description = "generous limits"

[[gate]]
law = "aogl"
metric = "peak_abs_error_m"
stat = "p95"
max = 1000.0

[[gate]]
law = "nlgl"
stat = "violation_rate"
max = 1.0

[[gate]]
law = "lqr"
metric = "effort_u2"
stat = "mean"
max = 1e9
min = 0.0
filter = "wind_speed_mps < 10"

[[gate]]
law = "aogl"
metric = "peak_abs_error_m"
stat = "max"
max = 1000.0
"#;

#[test]
fn passing_gates_exit_0() {
    let tmp = TempDir::new("check-pass");
    let dir = result(&tmp);
    let o = check(&dir, PASSING, &tmp);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{text}{}", stderr(&o));
    assert_eq!(text.lines().filter(|l| l.starts_with("PASS")).count(), 4, "{text}");
    assert!(text.contains("4 of 4 gates passed"), "{text}");
    assert!(text.contains("where wind_speed_mps < 10"), "{text}");
}

#[test]
fn a_failing_gate_exits_1_with_its_line() {
    let tmp = TempDir::new("check-fail");
    let dir = result(&tmp);
    let failing = format!(
        "{PASSING}\n[[gate]]\nlaw = \"nlgl\"\nmetric = \"peak_abs_error_m\"\nstat = \"median\"\nmax = 0.000001\n"
    );
    let o = check(&dir, &failing, &tmp);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{text}{}", stderr(&o));
    let fails: Vec<&str> = text.lines().filter(|l| l.starts_with("FAIL")).collect();
    assert_eq!(fails.len(), 1, "{text}");
    assert!(fails[0].contains("nlgl median(peak_abs_error_m)") && fails[0].contains("<= 0.000001"), "{text}");
    assert_eq!(text.lines().filter(|l| l.starts_with("PASS")).count(), 4);
    assert!(stderr(&o).contains("1 of 5 gates failed"), "{}", stderr(&o));
    // A filter that keeps no trial fails rather than passing vacuously.
    let empty = "[[gate]]\nlaw = \"aogl\"\nstat = \"violation_rate\"\nmax = 1.0\nfilter = \"wind_speed_mps > 1000\"\n";
    let o = check(&dir, empty, &tmp);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("no trials pass the filter"), "{}", stdout(&o));
}

#[test]
fn malformed_thresholds_exit_2_naming_the_key() {
    let tmp = TempDir::new("check-bad");
    let dir = result(&tmp);
    let gate = |body: &str| format!("[[gate]]\nlaw = \"aogl\"\n{body}\n");
    let cases: Vec<(String, &[&str])> = vec![
        (gate("metric = \"peak_abs_error_m\"\nstat = \"p95\"\nmax = = 7"), &["line 5"]),
        (
            gate("metric = \"peak_abs_error_m\"\nstat = \"p95\"\nmax = 7.0\nmaxx = 3"),
            &["gate[0]", "unknown field `maxx`"],
        ),
        (gate("metric = \"peak_abs_error_m\"\nstat = \"p95\"\nmax = \"7\""), &["gate[0].max", "invalid type"]),
        (gate("metric = \"peak_abs_error_m\"\nstat = \"p955x\"\nmax = 7.0"), &["gate[0].stat", "unknown statistic"]),
        (gate("metric = \"peak_error\"\nstat = \"p95\"\nmax = 7.0"), &["gate[0].metric", "peak_error"]),
        (gate("stat = \"p95\"\nmax = 7.0"), &["gate[0].metric", "required"]),
        (gate("metric = \"peak_abs_error_m\"\nstat = \"p95\""), &["gate[0].max", "max` and/or `min"]),
        (gate("metric = \"peak_abs_error_m\"\nstat = \"p95\"\nmax = 7.0\nfilter = \"wind < 3\""), &["gate[0].filter"]),
        (
            gate("metric = \"peak_abs_error_m\"\nstat = \"p95\"\nmax = 7.0\nfilter = \"wind_speed_mps ~ 3\""),
            &["gate[0].filter", "COLUMN OP NUMBER"],
        ),
        (
            "[[gate]]\nlaw = \"pid\"\nstat = \"violation_rate\"\nmax = 0.1\n".to_string(),
            &["gate[0].law", "aogl, nlgl, lqr"],
        ),
        ("description = \"none\"\n".to_string(), &["gate", "no [[gate]]"]),
    ];
    for (text, expect) in cases {
        let o = check(&dir, &text, &tmp);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{text}\n{err}");
        assert!(err.contains("t.toml"), "names the file: {err}");
        for e in expect {
            assert!(err.contains(e), "{text}\nlacks {e:?}: {err}");
        }
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(stdout(&o).is_empty(), "no gate lines on bad input: {}", stdout(&o));
    }
    let o = crosswind(&["check", dir.to_str().unwrap(), "--thresholds", "/nonexistent/t.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/t.toml: cannot read"));
}

#[test]
fn ci_smoke_thresholds_file_is_valid() {
    // The CI gates parse against a ci-smoke result (the values themselves
    // are gated by .ci/run on the full 300 trials).
    let tmp = TempDir::new("check-ci");
    let dir = result(&tmp);
    let o = crosswind(&["check", dir.to_str().unwrap(), "--thresholds", "campaigns/ci-smoke.thresholds.toml"]);
    assert_ne!(o.status.code(), Some(2), "{}", stderr(&o));
}
