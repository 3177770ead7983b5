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
        // The interval ends are order statistics (to the last bit but one:
        // serde_json's default float parser, without its `float_roundtrip`
        // feature, may miss the nearest f64 by one unit in the last place).
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs().max(1.0);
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

    // summary.parquet: every group (the schema is the run's: see one_summary_schema_…).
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

/// The sample of the multi-wave campaigns below: wind, direction and offsets.
const SAMPLE: &str = "wind_fraction = { dist = \"uniform\", min = 0.0, max = 0.4 }\n\
                      wind_direction_deg = { dist = \"circle\" }\n\
                      offset_cross_m = { dist = \"uniform\", min = -3.0, max = 3.0 }\n\
                      offset_heading_deg = { dist = \"uniform\", min = -10.0, max = 10.0 }";

/// `summary.parquet` (and `requirements.parquet`) is the same bytes however it was computed: 1 or 2
/// worker threads, polars on one thread or on every core, three shards
/// merged, `crosswind summarize` on the run, or on the unmerged shards.
/// 10 000 trials make three 4 096-trial waves, so a reduction that followed
/// the workers' waves or polars' threads or chunks would show here.
#[test]
fn summary_bytes_do_not_depend_on_threads_shards_or_polars_threads() {
    let tmp = TempDir::new("summary-bytes");
    let file = tmp.path().join("waves.toml");
    std::fs::write(&file, line_campaign("waves", 11, 10_000, 30.0, SAMPLE)).unwrap();
    let f = file.to_str().unwrap();
    let dir = |n: &str| tmp.path().join(n);
    let run = |name: &str, extra: &[&str], env: &[(&str, &str)]| {
        let out = dir(name);
        let mut args = vec!["run", f, "--out", out.to_str().unwrap(), "--no-progress"];
        args.extend_from_slice(extra);
        let o = crosswind_env(&args, env);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        out
    };
    // summary.parquet and requirements.parquet, one after the other.
    let both = |d: &Path| [bytes(&d.join("summary.parquet")), bytes(&d.join("requirements.parquet"))].concat();
    let reference = both(&run("t1", &["--threads", "1"], &[]));
    let mut cases: Vec<(&str, Vec<u8>)> = vec![
        ("--threads 2", both(&run("t2", &["--threads", "2"], &[]))),
        ("POLARS_MAX_THREADS=1", both(&run("p1", &["--threads", "2"], &[("POLARS_MAX_THREADS", "1")]))),
        ("POLARS_MAX_THREADS=2", both(&run("p2", &["--threads", "1"], &[("POLARS_MAX_THREADS", "2")]))),
    ];
    // Three shards, merged; and summarize on the unmerged shards first.
    let sharded = dir("sharded");
    for k in 0..3 {
        let shard = format!("{k}/3");
        let o = crosswind(&["run", f, "--out", sharded.to_str().unwrap(), "--no-progress", "--shard", &shard]);
        assert!(o.status.success(), "shard {shard}: {}", stderr(&o));
    }
    let o = crosswind_env(&["summarize", sharded.to_str().unwrap()], &[("POLARS_MAX_THREADS", "1")]);
    assert!(o.status.success(), "{}", stderr(&o));
    cases.push(("summarize on unmerged shards", both(&sharded)));
    let o = crosswind(&["merge", sharded.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    cases.push(("3 shards merged", both(&sharded)));
    // summarize rewrites the run's summary.parquet: the same bytes.
    for env in [&[][..], &[("POLARS_MAX_THREADS", "1")][..]] {
        let o = crosswind_env(&["summarize", dir("t2").to_str().unwrap()], env);
        assert!(o.status.success(), "{}", stderr(&o));
        cases.push(("summarize on the run", both(&dir("t2"))));
    }
    for (what, b) in &cases {
        assert!(
            b == &reference,
            "summary.parquet or requirements.parquet of {what} differs from the --threads 1 run's"
        );
    }
    // And it summarises this table: three waves, two laws.
    let s = read(&dir("t1").join("summary.parquet"));
    let n: Vec<u64> = s.column("trials").unwrap().u64().unwrap().no_null_iter().collect();
    assert_eq!(n, [10_000, 10_000]);
    // The implicit band requirement's rows count the table's verdicts.
    let r = read(&dir("t1").join("requirements.parquet"));
    let trials = read(&dir("t1").join("trials.parquet"));
    for (row, law) in ["aogl", "nlgl"].into_iter().enumerate() {
        let ok = law_column(&trials, law, "req_band_ok").iter().filter(|&&x| x == 1.0).count() as u64;
        assert_eq!(r.column("satisfied").unwrap().u64().unwrap().get(row), Some(ok), "{law}");
        assert_eq!(r.column("requirement").unwrap().str().unwrap().get(row), Some("band"));
    }
}

/// One schema: `run`'s summary.parquet and `summarize`'s (with and without
/// `--by`) have the same columns and types, and for the same trials the same
/// rows; the `--by` rows come after the laws' rows.
#[test]
fn run_and_summarize_write_one_summary_schema() {
    let tmp = TempDir::new("summary-schema");
    let out = tmp.path().join("r");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "70"]);
    let path = out.join("summary.parquet");
    let after_run = bytes(&path);
    let run_df = read(&path);
    assert_eq!(run_df.width(), 26, "{:?}", run_df.get_column_names());
    let o = crosswind(&["summarize", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(bytes(&path) == after_run, "summarize without --by rewrote different bytes");
    let o = crosswind(&["summarize", out.to_str().unwrap(), "--by", "wind_speed_mps:0,5,10"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let binned = read(&path);
    assert_eq!(binned.schema(), run_df.schema());
    assert_eq!(binned.height(), 3 + 3 * 2);
    assert!(binned.slice(0, 3).equals_missing(&run_df), "the laws' rows come first, unchanged");
    let by = binned.column("by").unwrap().str().unwrap().clone();
    assert_eq!(by.null_count(), 3);
    assert!((3..9).all(|i| by.get(i) == Some("wind_speed_mps")));
    // The run prints the same numbers it wrote.
    let text = stdout(&run_ok("campaigns/ci-smoke.toml", &tmp.path().join("again"), &["--trials", "70"]));
    let p95 = run_df.column("peak_p95_m").unwrap().f64().unwrap().get(0).unwrap();
    assert!(text.contains(&format!("{p95:.3}")), "{text}");
}

/// Two-sided 95 % Clopper–Pearson intervals from SciPy 1.17.1:
/// `python -c "from scipy.stats import binomtest; ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method='exact'); print(repr(ci.low), repr(ci.high))"`
/// (SciPy in a throwaway venv: `python3 -m venv /tmp/sp && /tmp/sp/bin/pip install scipy`).
const SCIPY_CP_22_300: (f64, f64) = (0.04652566438478499, 0.10892446451692687);
const SCIPY_CP_27_300: (f64, f64) = (0.06014952983765171, 0.1282425087732983);
/// `scipy.stats.binomtest(9, 23, 0.5).pvalue`: the exact McNemar p for 9 and 14 discordant pairs.
const SCIPY_MCNEMAR_9_14: f64 = 0.4048728942871094;
/// Ranks of the 95 % interval of the 95th percentile of 300 values, by brute
/// force with SciPy's exact `binom.cdf` (the script is in `stats.rs`'s
/// `percentile_rank_intervals_match_scipy_brute_force`): X_(278) to X_(293),
/// coverage 0.9548491407306194.
const SCIPY_P95_RANKS_300: (usize, usize) = (278, 293);

const N: usize = 300;

/// A hand-made trials table of two laws, "a" and "b", over 300 trials, with
/// everything the summary reads known in advance:
/// - violations: both laws in trials 0..13, only "a" in 13..22, only "b" in
///   22..36: 22 and 27 violations, 9 and 14 discordant pairs;
/// - trials 20 and 21 of "a" diverged before a step outside the band (time
///   outside 0, peak +∞): they are among "a"'s violations all the same;
/// - peaks, efforts and saturation are multiples of 1/64 (exact sums);
/// - `wind_speed_mps` runs over -1..=11 (below, on and above the edges of
///   `--by wind_speed_mps:0,5,10`), `gust_onset_s` is null in every third trial.
fn constructed_table(dir: &Path) -> DataFrame {
    let trial: Vec<u64> = (0..N as u64).flat_map(|t| [t, t]).collect();
    let law: Vec<&str> = (0..N).flat_map(|_| ["a", "b"]).collect();
    let mut peak = Vec::new();
    let mut outside = Vec::new();
    let mut status = Vec::new();
    let mut effort = Vec::new();
    let mut saturated = Vec::new();
    let mut wind = Vec::new();
    let mut onset = Vec::new();
    for t in 0..N {
        let va = t < 22;
        let vb = t < 13 || (22..36).contains(&t);
        for (k, violated) in [va, vb].into_iter().enumerate() {
            let diverged = k == 0 && (t == 20 || t == 21);
            // A permutation of 0..300, so every value is distinct.
            let j = ((t * 7 + k * 3) % N) as f64;
            peak.push(if diverged { f64::INFINITY } else { 1.0 + j / 64.0 });
            outside.push(if violated && !diverged { 0.25 + j / 64.0 } else { 0.0 });
            status.push(if diverged { "diverged" } else { "ok" });
            effort.push(10.0 + ((t * 11 + k) % N) as f64 / 64.0);
            saturated.push((t % 64) as f64 / 64.0);
            wind.push((t % 13) as f64 - 1.0);
            onset.push(if t % 3 == 0 { None } else { Some((t % 20) as f64) });
        }
    }
    let mut df = DataFrame::new(
        2 * N,
        vec![
            Column::new("trial".into(), trial),
            Column::new("law".into(), law),
            Column::new("wind_speed_mps".into(), wind),
            Column::new("gust_onset_s".into(), onset),
            Column::new("peak_abs_error_m".into(), peak),
            Column::new("time_outside_band_s".into(), outside),
            Column::new("effort_u2".into(), effort),
            Column::new("saturated_fraction".into(), saturated),
            Column::new("status".into(), status),
        ],
    )
    .unwrap();
    write_constructed_result(dir, &mut df, N);
    df
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The summary of a constructed table against values computed independently:
/// Clopper–Pearson bounds and the McNemar p from SciPy, order-statistic
/// intervals at the ranks SciPy's exact binomial gives, diverged trials as
/// violations with +∞ peaks, and `--by` rows below, on and above the edges.
#[test]
fn summary_of_a_constructed_table_matches_independent_values() {
    let tmp = TempDir::new("constructed");
    let dir = tmp.path().join("r");
    let df = constructed_table(&dir);
    let json = tmp.path().join("s.json");
    let o = crosswind(&[
        "summarize",
        dir.to_str().unwrap(),
        "--by",
        "wind_speed_mps:0,5,10",
        "--by",
        "gust_onset_s:0,10,20",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let groups = s["groups"].as_array().unwrap();
    let group = |law: &str| groups.iter().find(|g| g["law"] == law && g["by"].is_null()).unwrap();
    let sum = read(&dir.join("summary.parquet"));
    let col = |c: &str, row: usize| sum.column(c).unwrap().f64().unwrap().get(row);

    // Violations and their Clopper–Pearson intervals (SciPy).
    for (row, law, k, (lo, hi)) in [(0, "a", 22u64, SCIPY_CP_22_300), (1, "b", 27, SCIPY_CP_27_300)] {
        let g = group(law);
        assert_eq!(g["violations"], k, "{law}");
        assert_eq!(f(&g["violation_rate"]["value"]), k as f64 / N as f64);
        assert!((f(&g["violation_rate"]["lo95"]) - lo).abs() < 1e-12, "{law}: {} vs SciPy {lo}", g["violation_rate"]);
        assert!((f(&g["violation_rate"]["hi95"]) - hi).abs() < 1e-12, "{law}: {} vs SciPy {hi}", g["violation_rate"]);
        let (file_lo, file_hi) = (col("violation_rate_lo95", row).unwrap(), col("violation_rate_hi95", row).unwrap());
        assert!((file_lo - lo).abs() < 1e-12 && (file_hi - hi).abs() < 1e-12, "{law}: {file_lo} {file_hi}");
    }
    // Diverged trials: counted, violations although never outside the band,
    // +∞ peaks (JSON has no infinity; the Parquet file keeps it).
    assert_eq!(group("a")["diverged"], 2);
    assert_eq!(group("b")["diverged"], 0);
    assert_eq!(col("peak_max_m", 0), Some(f64::INFINITY));
    assert!(group("a")["peak_max_m"].is_null(), "serde_json writes +inf as null");
    assert_eq!(col("peak_mean_m", 0), Some(f64::INFINITY));
    assert!(text.contains("a: 2 of 300 trials diverged"), "{text}");
    // The order statistics of "a" below its two +∞ values stay finite.
    let peaks = |law: &str| -> Vec<f64> {
        let mut v = law_column(&df, law, "peak_abs_error_m");
        v.sort_by(f64::total_cmp);
        v
    };
    for (row, law) in [(0, "a"), (1, "b")] {
        let p = peaks(law);
        let g = group(law);
        // numpy's linear percentile: h = 299 · 0.95 = 284.05.
        let expected = p[284] + (299.0 * 0.95 - 284.0) * (p[285] - p[284]);
        assert!((f(&g["peak_p95_m"]["value"]) - expected).abs() < 1e-12, "{law}");
        let (l, u) = SCIPY_P95_RANKS_300;
        assert_eq!(f(&g["peak_p95_m"]["lo95"]), p[l - 1], "{law}");
        assert_eq!(f(&g["peak_p95_m"]["hi95"]), p[u - 1], "{law}");
        assert_eq!(col("peak_p95_hi95_m", row), Some(p[u - 1]));
        assert_eq!(col("peak_median_m", row), Some((p[149] + p[150]) / 2.0));
        // Wilks 95/95 with 300 runs: the 9th largest, since with SciPy
        // `1 - binom.cdf(m - 1, 300, 0.05)` = 0.9659 for m = 9 and 0.9350 for m = 10.
        assert_eq!(g["wilks_order"], 9);
        assert_eq!(f(&g["wilks_95_95_m"]), p[N - 9]);
    }
    let pb = peaks("b");
    assert_eq!(col("peak_mean_m", 1), Some(pb.iter().sum::<f64>() / N as f64), "multiples of 1/64 sum exactly");
    // McNemar: 9 trials where only a violates, 14 where only b does (SciPy p).
    let c = &s["comparisons"][0];
    assert_eq!((c["law_a"].as_str(), c["law_b"].as_str()), (Some("a"), Some("b")));
    assert_eq!((c["a_only_violations"].as_u64(), c["b_only_violations"].as_u64()), (Some(9), Some(14)));
    assert!((f(&c["mcnemar_p"]) - SCIPY_MCNEMAR_9_14).abs() < 1e-12, "{c}");
    assert_eq!(c["pairs"], 300);

    // --by: [0, 5), [5, 10] (closed: 10 is in it); -1 and 11 are in no bin;
    // null gust onsets are in no gust_onset_s bin.
    let wind = law_column(&df, "a", "wind_speed_mps");
    let bin = |law: &str, by: &str, lo: f64| {
        groups.iter().find(|g| g["law"] == law && g["by"] == by && f(&g["bin_lo"]) == lo).unwrap()["trials"].as_u64()
    };
    let count = |keep: &dyn Fn(f64) -> bool| Some(wind.iter().filter(|&&w| keep(w)).count() as u64);
    assert_eq!(bin("a", "wind_speed_mps", 0.0), count(&|w| (0.0..5.0).contains(&w)));
    assert_eq!(bin("a", "wind_speed_mps", 5.0), count(&|w| (5.0..=10.0).contains(&w)));
    let below = wind.iter().filter(|&&w| w < 0.0).count();
    let above = wind.iter().filter(|&&w| w > 10.0).count();
    assert_eq!((below, above), (24, 23), "the table has rows on both sides");
    let note = format!(
        "a: {} trials have wind_speed_mps outside [0, 10] ({below} below 0, {above} above 10) and are in no bin",
        below + above
    );
    assert!(text.contains(&note), "{note}\n{text}");
    let onset_nulls = N / 3;
    assert!(
        text.contains(&format!("b: {onset_nulls} trials have gust_onset_s outside [0, 20] ({onset_nulls} null)")),
        "{text}"
    );
    assert_eq!(
        bin("b", "gust_onset_s", 0.0).unwrap() + bin("b", "gust_onset_s", 10.0).unwrap(),
        (N - onset_nulls) as u64
    );

    // The run's summary path (`crosswind run` / `merge`) on the same table:
    // the same rows, the same bytes as `summarize` without --by.
    let o = crosswind(&["summarize", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let campaign = crosswind_campaign::spec::Campaign::load(&dir.join("campaign.toml")).unwrap();
    let reqs = crosswind_campaign::output::requirements::requirement_columns(&campaign);
    let rows =
        crosswind_campaign::output::summary::summarize(&dir.join("trials.parquet"), &["a".into(), "b".into()], &reqs)
            .unwrap();
    let lib = tmp.path().join("lib");
    std::fs::create_dir_all(&lib).unwrap();
    crosswind_campaign::result_dir::write_summaries(&lib, &rows).unwrap();
    assert!(
        bytes(&lib.join("summary.parquet")) == bytes(&dir.join("summary.parquet")),
        "run's and summarize's summaries differ"
    );
    assert!(
        bytes(&lib.join("requirements.parquet")) == bytes(&dir.join("requirements.parquet")),
        "run's and summarize's requirement tables differ"
    );
}
