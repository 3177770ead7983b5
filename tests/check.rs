//! End-to-end: `crosswind check` — gates pass (exit 0), fail (exit 1 with
//! the failing line), or the thresholds file is bad (exit 2, key named);
//! every statistic and filter operator on a table whose values are known;
//! the shipped ci-smoke gates pass on the smoke run and fail, on their lower
//! side, on a run that lost its wind or its saturation.

mod common;

use common::*;
use polars::prelude::*;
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
fn a_thresholds_file_that_is_not_utf8_gives_its_line() {
    let tmp = TempDir::new("check-utf8");
    let dir = result(&tmp);
    let f = tmp.path().join("t.toml");
    let mut bytes = PASSING.as_bytes().to_vec();
    let at = PASSING.find("[[gate]]").unwrap();
    bytes.splice(at..at, b"# caf\xe9\n".iter().copied());
    std::fs::write(&f, bytes).unwrap();
    let line = PASSING[..at].matches('\n').count() + 1;
    let o = crosswind(&["check", dir.to_str().unwrap(), "--thresholds", f.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("not valid UTF-8") && err.contains(&format!("(line {line}, column 6)")), "{err}");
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

/// One PASS/FAIL line of a `check` run, parsed.
#[derive(Debug)]
struct GateLine {
    pass: bool,
    value: String,
    lo: Option<f64>,
    hi: Option<f64>,
    trials: u64,
}

fn gate_lines(text: &str) -> Vec<GateLine> {
    text.lines()
        .filter(|l| l.starts_with("PASS") || l.starts_with("FAIL"))
        .map(|l| {
            let value = l.split(" = ").nth(1).and_then(|r| r.split_whitespace().next()).unwrap_or("").to_string();
            let limit = l.split("limit ").nth(1).and_then(|r| r.split("  [").next()).unwrap_or("");
            let nums: Vec<f64> = limit
                .trim_start_matches("in ")
                .trim_matches(|c| c == '[' || c == ']')
                .split(", ")
                .filter_map(|x| x.trim_start_matches(">= ").trim_start_matches("<= ").parse().ok())
                .collect();
            let (lo, hi) = if limit.starts_with("in ") {
                (Some(nums[0]), Some(nums[1]))
            } else if limit.starts_with(">=") {
                (Some(nums[0]), None)
            } else {
                (None, Some(nums[0]))
            };
            let trials =
                l.rsplit("  [").next().and_then(|r| r.split(' ').next()).and_then(|n| n.parse().ok()).unwrap_or(0);
            GateLine { pass: l.starts_with("PASS"), value, lo, hi, trials }
        })
        .collect()
}

/// A hand-made table: laws "a" and "b", 100 trials each. For "a", peak error
/// and wind speed are both 0..=99 (stored shuffled), effort twice that,
/// `first_exit_s` the peak when even and null when odd; trials with a peak
/// that is a multiple of 10 spend time outside the band, and the trial with
/// peak 5 diverged without doing so (11 violations). "b" is "a" + 1000.
fn gate_table(dir: &Path) {
    let mut cols: [Vec<f64>; 4] = Default::default();
    let (mut trial, mut law, mut status, mut first_exit) = (vec![], vec![], vec![], vec![]);
    for t in 0..100u64 {
        for (name, offset) in [("a", 0.0), ("b", 1000.0)] {
            let x = ((t * 37) % 100) as f64;
            trial.push(t);
            law.push(name);
            cols[0].push(x + offset);
            cols[1].push(x + offset);
            cols[2].push(if x % 10.0 == 0.0 { 1.5 } else { 0.0 });
            cols[3].push(2.0 * x);
            first_exit.push(if x % 2.0 == 0.0 { Some(x) } else { None });
            status.push(if x == 5.0 { "diverged" } else { "ok" });
        }
    }
    let [peak, wind, outside, effort] = cols;
    let n = trial.len();
    let mut df = DataFrame::new(
        n,
        vec![
            Column::new("trial".into(), trial),
            Column::new("law".into(), law),
            Column::new("wind_speed_mps".into(), wind),
            Column::new("peak_abs_error_m".into(), peak),
            Column::new("time_outside_band_s".into(), outside),
            Column::new("first_exit_s".into(), first_exit),
            Column::new("effort_u2".into(), effort),
            Column::new("saturated_fraction".into(), vec![0.0; n]),
            Column::new("status".into(), status),
        ],
    )
    .unwrap();
    write_constructed_result(dir, &mut df, 100);
}

/// Upper end of the two-sided 95 % Clopper–Pearson interval for 11 of 100, from SciPy 1.17.1:
/// `binomtest(11, 100).proportion_ci(confidence_level=0.95, method='exact').high`.
const SCIPY_CP_HI_11_100: f64 = 0.1883011321964426;

/// Every statistic, both limits and every filter operator, on values known
/// in advance: each gate's value, pass/fail and trial count.
#[test]
fn every_statistic_limit_and_filter_on_a_known_table() {
    let tmp = TempDir::new("check-known");
    let dir = tmp.path().join("r");
    gate_table(&dir);
    // (gate body, passes, printed value, trials)
    let m = "metric = \"peak_abs_error_m\"";
    let cases: Vec<(String, bool, &str, u64)> = vec![
        (format!("{m}\nstat = \"mean\"\nmin = 49.5\nmax = 49.5"), true, "49.5000", 100),
        // A lower limit above the value fails, as does an upper one below it.
        (format!("{m}\nstat = \"mean\"\nmin = 49.6"), false, "49.5000", 100),
        (format!("{m}\nstat = \"mean\"\nmax = 49.4"), false, "49.5000", 100),
        (format!("{m}\nstat = \"min\"\nmin = 0.0\nmax = 0.0"), true, "0.0000", 100),
        (format!("{m}\nstat = \"max\"\nmin = 99.0"), true, "99.0000", 100),
        (format!("{m}\nstat = \"median\"\nmin = 49.5\nmax = 49.5"), true, "49.5000", 100),
        // Linear interpolation: h = 99 q.
        (format!("{m}\nstat = \"p90\"\nmin = 89.09\nmax = 89.11"), true, "89.1000", 100),
        (format!("{m}\nstat = \"p99.5\"\nmin = 98.5\nmax = 98.51"), true, "98.5050", 100),
        (format!("{m}\nstat = \"p0\"\nmax = 0.0"), true, "0.0000", 100),
        (format!("{m}\nstat = \"p100\"\nmin = 99.0"), true, "99.0000", 100),
        // 100 runs: the 2nd largest is the 95/95 bound (93 ≤ n < 124).
        (format!("{m}\nstat = \"wilks95\"\nmin = 98.0\nmax = 98.0"), true, "98.0000", 100),
        (format!("{m}\nstat = \"wilks95\"\nmax = 97.0"), false, "98.0000", 100),
        // 10 trials outside the band and one diverged.
        ("stat = \"violation_rate\"\nmin = 0.11\nmax = 0.11".into(), true, "0.1100", 100),
        (
            format!(
                "stat = \"violation_rate_hi95\"\nmin = {}\nmax = {}",
                SCIPY_CP_HI_11_100 - 1e-12,
                SCIPY_CP_HI_11_100 + 1e-12
            ),
            true,
            "0.1883",
            100,
        ),
        ("stat = \"violation_rate_hi95\"\nmin = 0.19".into(), false, "0.1883", 100),
        // Every operator.
        (format!("{m}\nstat = \"mean\"\nmin = 4.5\nmax = 4.5\nfilter = \"wind_speed_mps < 10\""), true, "4.5000", 10),
        (format!("{m}\nstat = \"mean\"\nmin = 5.0\nmax = 5.0\nfilter = \"wind_speed_mps <= 10\""), true, "5.0000", 11),
        (
            format!("{m}\nstat = \"mean\"\nmin = 94.5\nmax = 94.5\nfilter = \"wind_speed_mps > 89\""),
            true,
            "94.5000",
            10,
        ),
        (
            format!("{m}\nstat = \"mean\"\nmin = 94.0\nmax = 94.0\nfilter = \"wind_speed_mps >= 89\""),
            true,
            "94.0000",
            11,
        ),
        (format!("{m}\nstat = \"max\"\nmin = 42.0\nmax = 42.0\nfilter = \"wind_speed_mps == 42\""), true, "42.0000", 1),
        (
            format!("{m}\nstat = \"mean\"\nmin = 49.57\nmax = 49.58\nfilter = \"wind_speed_mps != 42\""),
            true,
            "49.5758",
            99,
        ),
        // A filter on a nullable column keeps only rows with a value, for
        // every operator, `!=` included.
        (format!("{m}\nstat = \"max\"\nmin = 8.0\nmax = 8.0\nfilter = \"first_exit_s < 10\""), true, "8.0000", 5),
        (format!("{m}\nstat = \"max\"\nmin = 98.0\nmax = 98.0\nfilter = \"first_exit_s != 3\""), true, "98.0000", 50),
        // A statistic of a nullable metric is refused while nulls remain …
        ("metric = \"first_exit_s\"\nstat = \"max\"\nmax = 1000.0".into(), false, "n/a", 100),
        // … and is available once a filter keeps the rows with a value.
        (
            "metric = \"first_exit_s\"\nstat = \"max\"\nmin = 98.0\nmax = 98.0\nfilter = \"first_exit_s >= 0\"".into(),
            true,
            "98.0000",
            50,
        ),
    ];
    let mut file = String::from("description = \"known values\"\n");
    for (body, ..) in &cases {
        file.push_str(&format!("\n[[gate]]\nlaw = \"a\"\n{body}\n"));
    }
    // The same statistic of the other law: gates pick their law's rows.
    file.push_str(
        "\n[[gate]]\nlaw = \"b\"\nmetric = \"peak_abs_error_m\"\nstat = \"min\"\nmin = 1000.0\nmax = 1000.0\n",
    );
    let o = check(&dir, &file, &tmp);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{text}{}", stderr(&o));
    let lines = gate_lines(&text);
    assert_eq!(lines.len(), cases.len() + 1, "{text}");
    let raw: Vec<&str> = text.lines().filter(|l| l.starts_with("PASS") || l.starts_with("FAIL")).collect();
    for (k, ((body, pass, value, trials), got)) in cases.iter().zip(&lines).enumerate() {
        assert_eq!(
            (got.pass, got.value.as_str(), got.trials),
            (*pass, *value, *trials),
            "gate {k}:\n{body}\n{}",
            raw[k]
        );
    }
    assert!(lines[cases.len()].pass, "{}", raw[cases.len()]);
    let refused = raw.iter().find(|l| l.contains("= n/a")).unwrap();
    assert!(refused.contains("50 of 100 trials have no value (null or NaN) of first_exit_s"), "{refused}");
    let failed = cases.iter().filter(|c| !c.1).count();
    assert!(stderr(&o).contains(&format!("{failed} of {} gates failed", cases.len() + 1)), "{}", stderr(&o));
}

/// The full smoke run, as CI runs it.
fn smoke(tmp: &TempDir, name: &str, campaign_text: Option<&str>) -> std::path::PathBuf {
    let out = tmp.path().join(name);
    match campaign_text {
        None => {
            run_ok("campaigns/ci-smoke.toml", &out, &[]);
        }
        Some(text) => {
            let file = tmp.path().join(format!("{name}.toml"));
            std::fs::write(&file, text).unwrap();
            run_ok(file.to_str().unwrap(), &out, &[]);
        }
    }
    out
}

fn check_shipped(dir: &Path) -> std::process::Output {
    crosswind(&["check", dir.to_str().unwrap(), "--thresholds", "campaigns/ci-smoke.thresholds.toml"])
}

/// The shipped gates pass on the smoke run, gate every law of it on both
/// sides, and are as tight as the file says: continuous statistics within
/// about ±1 % of their value, violation rates within ±1 trial of 300.
#[test]
fn shipped_ci_smoke_gates_pass_and_are_two_sided() {
    let tmp = TempDir::new("check-ci");
    let dir = smoke(&tmp, "smoke", None);
    let o = check_shipped(&dir);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{text}{}", stderr(&o));
    let lines = gate_lines(&text);
    assert!(lines.len() >= 12, "{text}");
    for GateLine { pass, value, lo, hi, trials } in &lines {
        assert!(*pass && *trials == 300, "{text}");
        let (Some(lo), Some(hi)) = (lo, hi) else { panic!("a one-sided gate:\n{text}") };
        let v: f64 = value.parse().unwrap();
        let tight = hi - lo <= 0.025 * v.abs() || hi - lo <= 2.0 / 300.0 + 2e-4;
        assert!(tight && *lo <= v && v <= *hi, "band [{lo}, {hi}] around {v} is not tight:\n{text}");
    }
    let campaign = std::fs::read_to_string(root().join("campaigns/ci-smoke.toml")).unwrap();
    let laws: Vec<&str> =
        campaign.lines().filter_map(|l| l.strip_prefix("law = \"")).map(|l| l.trim_end_matches('"')).collect();
    assert_eq!(laws, ["aogl", "nlgl", "lqr"]);
    for law in laws {
        let gated: Vec<&str> = text.lines().filter(|l| l.contains(&format!("  {law} "))).collect();
        for stat in ["p95(peak_abs_error_m)", "max(peak_abs_error_m)", "violation_rate", "mean(effort_u2)"] {
            assert!(gated.iter().any(|l| l.contains(stat)), "{law} has no {stat} gate:\n{text}");
        }
    }
}

/// A regression that makes the smoke run look *better* fails the lower
/// gates: the same campaign without wind and gusts (errors drop), and with
/// the turn-rate limit lifted so the command never saturates.
#[test]
fn smoke_runs_that_lost_wind_or_saturation_fail_the_lower_gates() {
    let tmp = TempDir::new("check-mutated");
    let original = std::fs::read_to_string(root().join("campaigns/ci-smoke.toml")).unwrap();
    let no_wind = original
        .replace("wind_fraction = { dist = \"uniform\", min = 0.0, max = 0.4 }", "wind_fraction = 0.0")
        .replace("amplitude_mps = { dist = \"uniform\", min = 0.0, max = 4.0 }", "amplitude_mps = 0.0");
    let no_saturation = original.replace("min_turn_radius_m = 75.0", "min_turn_radius_m = 1.0");
    for (name, text) in [("no-wind", no_wind), ("no-saturation", no_saturation)] {
        assert_ne!(text, original, "{name}: the mutation did not apply");
        let dir = smoke(&tmp, name, Some(&text));
        let o = check_shipped(&dir);
        let out = stdout(&o);
        assert_eq!(o.status.code(), Some(1), "{name}:\n{out}{}", stderr(&o));
        let below: Vec<_> = gate_lines(&out)
            .into_iter()
            .filter(|g| !g.pass && g.lo.is_some_and(|lo| g.value.parse::<f64>().unwrap() < lo))
            .collect();
        assert!(!below.is_empty(), "{name}: no gate failed on its lower side:\n{out}");
    }
}
