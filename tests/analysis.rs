//! End-to-end: `crosswind summarize` and `crosswind replay` on a small
//! ci-smoke result; statistics checked against independent computations.

mod common;

use common::*;
use crosswind_campaign::analysis::replay;
use crosswind_campaign::stats::{quantile_ci_ranks, wilks_upper_order};
use polars::prelude::*;
use std::fs::File;
use std::path::Path;

fn read(path: &Path) -> DataFrame {
    ParquetReader::new(File::open(path).unwrap()).finish().unwrap()
}

/// Sorted peak errors and violation flags of one law, straight from the table.
fn law_column(df: &DataFrame, law: &str, column: &str) -> Vec<f64> {
    let laws = df.column("law").unwrap().str().unwrap().clone();
    let v = df.column(column).unwrap().cast(&DataType::Float64).unwrap();
    let v = v.f64().unwrap();
    (0..df.height()).filter(|&i| laws.get(i) == Some(law)).map(|i| v.get(i).unwrap()).collect()
}

#[test]
fn summarize_statistics_match_the_table() {
    let tmp = TempDir::new("summarize");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "150"]);
    let json = tmp.path().join("s.json");
    let o = crosswind(&[
        "summarize",
        out.to_str().unwrap(),
        "--by",
        "wind_speed_mps:0,5,10",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("Wilks") && text.contains("McNemar") && text.contains("aogl vs nlgl"), "{text}");

    let df = read(&out.join("trials.parquet"));
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let groups = s["groups"].as_array().unwrap();
    // 3 laws overall + 3 laws × 2 bins.
    assert_eq!(groups.len(), 3 + 3 * 2);
    let n = 150u64;
    let m = wilks_upper_order(n, 0.95, 0.95).unwrap();
    assert_eq!(m, 3, "150 runs allow the 3rd largest (4th needs 153)");
    let ranks = quantile_ci_ranks(n, 0.95, 0.95).unwrap();
    for law in ["aogl", "nlgl", "lqr"] {
        let g = groups.iter().find(|g| g["law"] == law && g["by"].is_null()).unwrap();
        assert_eq!(g["trials"], n);
        let mut peak = law_column(&df, law, "peak_abs_error_m");
        peak.sort_by(f64::total_cmp);
        assert_eq!(g["peak_max_m"].as_f64().unwrap(), peak[peak.len() - 1]);
        assert_eq!(g["wilks_order"], m);
        assert_eq!(g["wilks_95_95_m"].as_f64().unwrap(), peak[peak.len() - m as usize]);
        let p95 = &g["peak_p95_m"];
        // The interval ends are order statistics (to the last bit but one: the
        // summary's peaks pass through polars' streaming read).
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(p95["lo95"].as_f64().unwrap(), peak[ranks.lower_rank as usize - 1]));
        assert!(close(p95["hi95"].as_f64().unwrap(), peak[ranks.upper_rank as usize - 1]));
        let v = p95["value"].as_f64().unwrap();
        assert!(p95["lo95"].as_f64().unwrap() <= v && v <= p95["hi95"].as_f64().unwrap());
        let viol = law_column(&df, law, "time_outside_band_s").iter().filter(|&&t| t > 0.0).count() as u64;
        assert_eq!(g["violations"], viol);
        let r = &g["violation_rate"];
        assert!(r["lo95"].as_f64().unwrap() <= r["value"].as_f64().unwrap());
        assert!(r["value"].as_f64().unwrap() <= r["hi95"].as_f64().unwrap());
        // Bins partition the trials (wind ≤ 0.4·25 = 10 m/s).
        let binned: u64 = groups
            .iter()
            .filter(|g| g["law"] == law && g["by"] == "wind_speed_mps")
            .map(|g| g["trials"].as_u64().unwrap())
            .sum();
        assert_eq!(binned, n);
    }
    // Paired comparison, recomputed here.
    let c = s["comparisons"].as_array().unwrap();
    assert_eq!(c.len(), 3);
    let ab = c.iter().find(|c| c["law_a"] == "aogl" && c["law_b"] == "nlgl").unwrap();
    let (a, b) = (law_column(&df, "aogl", "peak_abs_error_m"), law_column(&df, "nlgl", "peak_abs_error_m"));
    let better = a.iter().zip(&b).filter(|(x, y)| x < y).count() as f64 / n as f64;
    assert_eq!(ab["a_better_fraction"].as_f64().unwrap(), better);
    let p = ab["mcnemar_p"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));

    // summary.parquet keeps the run's columns and adds the new ones.
    let sum = read(&out.join("summary.parquet"));
    assert_eq!(sum.height(), 9);
    for c in
        ["law", "trials", "peak_p95_m", "violation_rate_hi95", "diverged", "by", "peak_p95_lo95_m", "wilks_95_95_m"]
    {
        assert!(sum.column(c).is_ok(), "summary.parquet lacks {c}");
    }
}

#[test]
fn summarize_says_when_wilks_is_not_available() {
    let tmp = TempDir::new("summarize-small");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "40"]);
    let o = crosswind(&["summarize", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("n < 59") && text.contains("at least 59 trials"), "{text}");
}

#[test]
fn summarize_bad_arguments_exit_2_without_output() {
    let tmp = TempDir::new("summarize-bad");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "8"]);
    let before = std::fs::read(out.join("summary.parquet")).unwrap();
    let json = tmp.path().join("s.json");
    for (by, expect) in [
        ("wind_speedd:0,5", "not an input column"),
        ("wind_speed_mps:5,0", "strictly increasing"),
        ("wind_speed_mps", "COLUMN:EDGE"),
        ("peak_abs_error_m:0,5", "not an input column"),
    ] {
        let o = crosswind(&["summarize", out.to_str().unwrap(), "--by", by, "--json", json.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{by}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{by}: {}", stderr(&o));
        assert_eq!(stderr(&o).trim().lines().count(), 1);
    }
    assert!(!json.exists());
    assert_eq!(std::fs::read(out.join("summary.parquet")).unwrap(), before);
    let o = crosswind(&["summarize", tmp.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no trials.parquet"), "{}", stderr(&o));
}

#[test]
fn replay_is_bit_identical_to_the_table_row() {
    let tmp = TempDir::new("replay");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "12"]);
    let df = read(&out.join("trials.parquet"));

    // Library: every law of trial 9, every metric compared bit for bit with
    // the row read independently here.
    let (_, replays) = replay::replay(&out, 9, None).unwrap();
    assert_eq!(replays.len(), 3);
    let trial = df.column("trial").unwrap().u64().unwrap().clone();
    for r in &replays {
        assert!(r.identical(), "{}: {:?} vs {:?}", r.law, r.metrics, r.table);
        let laws = df.column("law").unwrap().str().unwrap().clone();
        let i = (0..df.height()).find(|&i| trial.get(i) == Some(9) && laws.get(i) == Some(r.law.as_str())).unwrap();
        let col = |c: &str| df.column(c).unwrap().f64().unwrap().get(i).unwrap().to_bits();
        assert_eq!(r.metrics.peak_abs_error_m.to_bits(), col("peak_abs_error_m"));
        assert_eq!(r.metrics.effort_u2.to_bits(), col("effort_u2"));
        assert_eq!(r.metrics.rms_error_m.to_bits(), col("rms_error_m"));
        assert_eq!(r.metrics.time_outside_band_s.to_bits(), col("time_outside_band_s"));
        assert_eq!(r.metrics.saturated_fraction.to_bits(), col("saturated_fraction"));
        // The series is the full trial: peak |d| is its maximum (or the final state).
        let max_d = r.series.samples.iter().map(|s| s.cross_track_m.abs()).fold(0.0, f64::max);
        assert!(max_d <= r.metrics.peak_abs_error_m && max_d > 0.0);
    }

    // CLI: one law, files written.
    let o = crosswind(&["replay", out.to_str().unwrap(), "--trial", "9", "--law", "nlgl"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("nlgl") && text.contains("identical to the table row") && !text.contains("aogl"), "{text}");
    let series = read(&out.join("replay/trial-9.parquet"));
    for c in ["law", "t_s", "x_m", "y_m", "psi_rad", "d_m", "d_dot_mps", "u_mps2", "wind_x_mps", "wind_y_mps"] {
        assert!(series.column(c).is_ok(), "lacks {c}");
    }
    assert_eq!(series.height(), 3000, "30 s at 0.01 s");
    for f in ["trajectory", "error", "command"] {
        let p = out.join(format!("replay/trial-9-{f}.svg"));
        let svg = std::fs::read_to_string(&p).unwrap();
        assert_well_formed_xml(&svg, f);
        assert!(svg.contains("nlgl"), "{f} lacks the legend");
    }
    let traj = std::fs::read_to_string(out.join("replay/trial-9-trajectory.svg")).unwrap();
    assert!(traj.contains("desired path") && traj.contains("x (m)"));
}

#[test]
fn replay_bad_arguments_exit_2() {
    let tmp = TempDir::new("replay-bad");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "4"]);
    let o = crosswind(&["replay", out.to_str().unwrap(), "--trial", "4"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--trial 4") && stderr(&o).contains("no such trial"), "{}", stderr(&o));
    let o = crosswind(&["replay", out.to_str().unwrap(), "--trial", "1", "--law", "pid"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--law pid") && stderr(&o).contains("aogl, nlgl, lqr"), "{}", stderr(&o));
    assert!(!out.join("replay").exists(), "no partial output");
}

#[test]
fn report_writes_markdown_and_labelled_svgs() {
    let tmp = TempDir::new("report");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "30"]);
    let rep = tmp.path().join("rep");
    let o = crosswind(&["report", out.to_str().unwrap(), "--out", rep.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(rep.join("README.md")).unwrap();
    assert!(md.contains("| aogl | all | 30 |") && md.contains("aogl vs nlgl"), "{md}");
    let figures = [
        ("peak_error_cdf.svg", "peak |d| (m)"),
        ("violation_vs_wind_speed.svg", "wind speed (m/s)"),
        ("peak_error_vs_wind_direction.svg", "wind direction relative"),
        ("effort_vs_peak_error.svg", "effort"),
    ];
    for (f, axis) in figures {
        assert!(md.contains(&format!("]({f})")), "{f} not embedded");
        let svg = std::fs::read_to_string(rep.join(f)).unwrap();
        assert_well_formed_xml(&svg, f);
        assert!(svg.contains(axis), "{f} lacks its axis label {axis:?}");
        for law in ["aogl", "nlgl", "lqr"] {
            assert!(svg.contains(law) || svg.contains(&law.to_uppercase()), "{f} lacks the legend entry {law}");
        }
    }
    // Each law's worst trial replayed (laws sharing a worst trial share its
    // figures), trajectory and error embedded, every law in some legend.
    let worst: Vec<String> = std::fs::read_dir(&rep)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("worst-") && n.ends_with("-trajectory.svg"))
        .collect();
    assert!((1..=3).contains(&worst.len()), "{worst:?}");
    assert_eq!(md.matches("### Trial ").count(), worst.len(), "{md}");
    let mut legends = String::new();
    for w in &worst {
        assert!(md.contains(w.as_str()), "{w} not embedded");
        assert!(md.contains(&w.replace("-trajectory", "-error")), "{w}: error figure not embedded");
        let svg = std::fs::read_to_string(rep.join(w)).unwrap();
        assert_well_formed_xml(&svg, w);
        assert!(svg.contains("desired path"));
        legends.push_str(&svg);
    }
    for law in ["aogl", "nlgl", "lqr"] {
        // plotters writes each label on a line of its own inside <text>.
        assert!(legends.contains(&format!("\n{law}\n")), "no worst-trial figure shows {law}");
    }
    assert!(md.contains("Conditions: mean wind"), "{md}");
}

/// The committed reports: every folder under `reports/` is listed in
/// `reports/README.md`, and every figure a report embeds exists and is
/// well-formed SVG (a report regenerated with renamed figures, or a
/// figure deleted by hand, fails here).
#[test]
fn committed_reports_are_listed_and_their_figures_exist() {
    let reports = root().join("reports");
    let index = std::fs::read_to_string(reports.join("README.md")).unwrap();
    let mut folders = 0;
    for entry in std::fs::read_dir(&reports).unwrap() {
        let entry = entry.unwrap();
        if !entry.file_type().unwrap().is_dir() {
            continue;
        }
        folders += 1;
        let name = entry.file_name().to_string_lossy().into_owned();
        assert!(index.contains(&format!("]({name}/README.md)")), "reports/README.md does not list {name}");
        let md = std::fs::read_to_string(entry.path().join("README.md")).unwrap();
        let mut figures = 0;
        for (start, _) in md.match_indices("](") {
            let rest = &md[start + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = &rest[..end];
            if !target.ends_with(".svg") || target.contains("://") {
                continue;
            }
            figures += 1;
            let path = entry.path().join(target);
            let svg = std::fs::read_to_string(&path).unwrap_or_else(|_| panic!("{name}: {target} is missing"));
            assert_well_formed_xml(&svg, target);
        }
        assert!(figures >= 4, "{name}: only {figures} figures");
    }
    assert!(folders >= 5, "{folders} report folders");
}
