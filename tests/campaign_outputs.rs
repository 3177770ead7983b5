//! End-to-end: `crosswind run` writes tables that polars reads back, and they
//! are deterministic, prefix-stable and fair (common random numbers).

mod common;

use common::*;
use polars::prelude::*;
use std::fs::File;
use std::path::Path;

fn read(path: &Path) -> DataFrame {
    ParquetReader::new(File::open(path).unwrap()).finish().unwrap()
}

const INPUT_COLUMNS: [&str; 10] = [
    "wind_speed_mps",
    "wind_dir_deg",
    "wind_dir_rel_path_deg",
    "gust_amplitude_mps",
    "gust_onset_s",
    "gust_duration_s",
    "gust_dir_deg",
    "offset_cross_m",
    "offset_heading_deg",
    "offset_along_m",
];

#[test]
fn ci_smoke_writes_readable_tables_with_metadata() {
    let tmp = TempDir::new("smoke");
    let out = tmp.path().join("ci-smoke");
    let o = run_ok("campaigns/ci-smoke.toml", &out, &[]);
    let summary_text = stdout(&o);
    for law in ["aogl", "nlgl", "lqr"] {
        assert!(summary_text.contains(law), "summary table lacks {law}:\n{summary_text}");
    }
    assert!(stderr(&o).contains("300 trials × 3 laws"), "{}", stderr(&o));

    let trials_path = out.join("trials.parquet");
    let df = read(&trials_path);
    assert_eq!(df.height(), 300 * 3);
    let expected = [
        ("trial", DataType::UInt64),
        ("law", DataType::String),
        ("peak_abs_error_m", DataType::Float64),
        ("rms_error_m", DataType::Float64),
        ("mean_abs_error_m", DataType::Float64),
        ("time_outside_band_s", DataType::Float64),
        ("band_exits", DataType::UInt32),
        ("first_exit_s", DataType::Float64),
        ("effort_u2", DataType::Float64),
        ("effort_abs_u", DataType::Float64),
        ("saturated_fraction", DataType::Float64),
        ("final_abs_error_m", DataType::Float64),
        ("status", DataType::String),
    ];
    for (name, dtype) in expected {
        assert_eq!(df.column(name).unwrap().dtype(), &dtype, "column {name}");
    }
    for name in INPUT_COLUMNS {
        assert_eq!(df.column(name).unwrap().dtype(), &DataType::Float64, "column {name}");
    }
    // Rows in (trial, law) order.
    let trial: Vec<u64> = df.column("trial").unwrap().u64().unwrap().no_null_iter().collect();
    let law: Vec<String> = df.column("law").unwrap().str().unwrap().no_null_iter().map(String::from).collect();
    for (i, (t, l)) in trial.iter().zip(&law).enumerate() {
        assert_eq!(*t, (i / 3) as u64);
        assert_eq!(l, ["aogl", "nlgl", "lqr"][i % 3]);
    }
    // Sampled inputs lie in their declared ranges.
    let ws = df.column("wind_speed_mps").unwrap().f64().unwrap();
    assert!(ws.no_null_iter().all(|v| (0.0..=10.0).contains(&v)));
    let peak = df.column("peak_abs_error_m").unwrap().f64().unwrap();
    assert!(peak.no_null_iter().all(|v| v.is_finite() && v >= 0.0));
    // first_exit_s is null exactly when there was no exit.
    let exits = df.column("band_exits").unwrap().u32().unwrap();
    let first = df.column("first_exit_s").unwrap().f64().unwrap();
    for (e, f) in exits.iter().zip(first.iter()) {
        assert_eq!(e.unwrap() == 0, f.is_none());
    }

    // Footer metadata: the campaign text, the seed and the version.
    let mut reader = ParquetReader::new(File::open(&trials_path).unwrap());
    let md = reader.get_metadata().unwrap().clone();
    let kv = md.key_value_metadata().clone().unwrap();
    let get = |k: &str| kv.iter().find(|x| x.key == k).and_then(|x| x.value.clone()).unwrap_or_default();
    let text = std::fs::read_to_string(root().join("campaigns/ci-smoke.toml")).unwrap();
    assert_eq!(get("crosswind.campaign_toml"), text);
    assert_eq!(get("crosswind.seed"), "7");
    assert_eq!(get("crosswind.version"), env!("CARGO_PKG_VERSION"));

    // The summary has one row per law, in the campaign's order.
    let s = read(&out.join("summary.parquet"));
    assert_eq!(s.height(), 3);
    let laws: Vec<&str> = s.column("law").unwrap().str().unwrap().no_null_iter().collect();
    assert_eq!(laws, ["aogl", "nlgl", "lqr"]);
    let n: Vec<u64> = s.column("trials").unwrap().u64().unwrap().no_null_iter().collect();
    assert_eq!(n, [300, 300, 300]);
    // Its violation rate agrees with the trials table.
    let aogl = df.clone().lazy().filter(col("law").eq(lit("aogl"))).collect().unwrap();
    let viol = aogl.column("time_outside_band_s").unwrap().f64().unwrap().no_null_iter().filter(|&t| t > 0.0).count();
    let rate = s.column("violation_rate").unwrap().f64().unwrap().get(0).unwrap();
    assert!((rate - viol as f64 / 300.0).abs() < 1e-12);
    let lo = s.column("violation_rate_lo95").unwrap().f64().unwrap().get(0).unwrap();
    let hi = s.column("violation_rate_hi95").unwrap().f64().unwrap().get(0).unwrap();
    assert!(lo <= rate && rate <= hi);
    // Its percentiles equal polars' own linear quantiles of the trials table.
    for (i, law) in ["aogl", "nlgl", "lqr"].iter().enumerate() {
        let q = df
            .clone()
            .lazy()
            .filter(col("law").eq(lit(*law)))
            .select([
                col("peak_abs_error_m").quantile(lit(0.5), QuantileMethod::Linear).alias("p50"),
                col("peak_abs_error_m").quantile(lit(0.95), QuantileMethod::Linear).alias("p95"),
                col("peak_abs_error_m").quantile(lit(0.99), QuantileMethod::Linear).alias("p99"),
            ])
            .collect()
            .unwrap();
        for (ours, theirs) in [("peak_median_m", "p50"), ("peak_p95_m", "p95"), ("peak_p99_m", "p99")] {
            let a = s.column(ours).unwrap().f64().unwrap().get(i).unwrap();
            let b = q.column(theirs).unwrap().f64().unwrap().get(0).unwrap();
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{law} {ours}: {a} vs polars {b}");
        }
    }
    // No partial folder is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(leftovers.len(), 1, "{leftovers:?}");
}

#[test]
fn identical_tables_whatever_the_thread_count() {
    let tmp = TempDir::new("threads");
    let a = tmp.path().join("one");
    let b = tmp.path().join("two");
    let c = tmp.path().join("again");
    run_ok("campaigns/ci-smoke.toml", &a, &["--threads", "1", "--trials", "120"]);
    run_ok("campaigns/ci-smoke.toml", &b, &["--threads", "2", "--trials", "120"]);
    run_ok("campaigns/ci-smoke.toml", &c, &["--threads", "2", "--trials", "120"]);
    for f in ["trials.parquet", "summary.parquet"] {
        let x = std::fs::read(a.join(f)).unwrap();
        assert_eq!(x, std::fs::read(b.join(f)).unwrap(), "{f}: 1 vs 2 threads");
        assert_eq!(x, std::fs::read(c.join(f)).unwrap(), "{f}: rerun");
    }
}

#[test]
fn first_trials_of_a_larger_run_equal_a_smaller_run() {
    let tmp = TempDir::new("prefix");
    let small = tmp.path().join("small");
    let large = tmp.path().join("large");
    run_ok("campaigns/ci-smoke.toml", &small, &["--trials", "40"]);
    run_ok("campaigns/ci-smoke.toml", &large, &["--trials", "100"]);
    let s = read(&small.join("trials.parquet"));
    let l = read(&large.join("trials.parquet")).slice(0, s.height());
    assert!(s.equals_missing(&l), "the first 40 trials differ");
}

#[test]
fn every_law_of_a_trial_faces_the_same_conditions() {
    let tmp = TempDir::new("crn");
    let out = tmp.path().join("crn");
    run_ok("campaigns/ci-smoke.toml", &out, &["--trials", "60"]);
    let df = read(&out.join("trials.parquet"));
    let by_trial = df
        .lazy()
        .group_by([col("trial")])
        .agg(INPUT_COLUMNS.iter().map(|c| col(*c).n_unique().alias(*c)).collect::<Vec<_>>())
        .collect()
        .unwrap();
    assert_eq!(by_trial.height(), 60);
    for c in INPUT_COLUMNS {
        let u = by_trial.column(c).unwrap().cast(&DataType::UInt32).unwrap();
        assert!(u.u32().unwrap().no_null_iter().all(|n| n == 1), "column {c} differs between laws of a trial");
    }
}

#[test]
fn paper_campaigns_reproduce_the_paper_command() {
    use crosswind_sim::NoRecord;
    use crosswind_sim::paper::{PaperLaw, PaperPath, scenarios};
    let tmp = TempDir::new("paper");
    for (file, path) in
        [("campaigns/paper-line.toml", PaperPath::Line), ("campaigns/paper-orbit.toml", PaperPath::Circle)]
    {
        let out = tmp.path().join(path.as_str());
        run_ok(file, &out, &[]);
        let df = read(&out.join("trials.parquet"));
        let cases: Vec<_> = scenarios().into_iter().filter(|s| s.path == path).collect();
        assert_eq!(df.height(), cases.len() * 2);
        let peak: Vec<f64> = df.column("peak_abs_error_m").unwrap().f64().unwrap().no_null_iter().collect();
        let speed: Vec<f64> = df.column("wind_speed_mps").unwrap().f64().unwrap().no_null_iter().collect();
        for (i, s) in cases.iter().enumerate() {
            assert!((speed[2 * i] - s.wind_speed_mps()).abs() < 1e-12);
            for (j, law) in [PaperLaw::Aogl, PaperLaw::Nlgl].into_iter().enumerate() {
                let direct = s.run(law, &mut NoRecord).peak_abs_error_m;
                let via_campaign = peak[2 * i + j];
                // Same code; only the start state is built differently (angles
                // through degrees), hence rounding-level differences at most.
                assert!((direct - via_campaign).abs() < 1e-6, "{file} case {i} {law:?}: {direct} vs {via_campaign}");
            }
        }
    }
}

/// ci-smoke with the issue's three requirements.
fn three_requirements_campaign(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join("campaigns/ci-smoke.toml")).unwrap()
        + r#"
[[requirement]]
name = "hold"
spec = "always[10, end] (abs(d) <= 4)"

[[requirement]]
name = "recover"
spec = "always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))"

[[requirement]]
name = "saturation"
spec = "always (eventually[0, 2] (abs(u_applied) < u_max))"
"#;
    let file = dir.join("three.toml");
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn requirement_columns_are_deterministic_and_replay_recomputes_them_offline() {
    let tmp = TempDir::new("req-threads");
    let file = three_requirements_campaign(tmp.path());
    let f = file.to_str().unwrap();
    let (a, b) = (tmp.path().join("one"), tmp.path().join("two"));
    run_ok(f, &a, &["--threads", "1", "--trials", "40"]);
    run_ok(f, &b, &["--threads", "2", "--trials", "40"]);
    for name in ["trials.parquet", "summary.parquet"] {
        assert_eq!(bytes(&a.join(name)), bytes(&b.join(name)), "{name}: 1 vs 2 threads");
    }
    let df = read(&a.join("trials.parquet"));
    let margins = ["req_hold_margin_m", "req_recover_margin", "req_saturation_margin_mps2"];
    for n in margins {
        assert_eq!(df.column(n).unwrap().dtype(), &DataType::Float64, "{n}");
    }
    for n in ["req_hold_ok", "req_recover_ok", "req_saturation_ok"] {
        assert_eq!(df.column(n).unwrap().dtype(), &DataType::Boolean, "{n}");
    }
    // Replay: margins recomputed offline from the recorded series equal the
    // table's, read here independently, bit for bit; a changed table value is caught.
    let trial = df.column("trial").unwrap().u64().unwrap().clone();
    let laws = df.column("law").unwrap().str().unwrap().clone();
    for t in [3u64, 22, 39] {
        let (_, replays) = crosswind_campaign::analysis::replay::replay(&a, t, None).unwrap();
        assert_eq!(replays.len(), 3);
        for r in &replays {
            assert!(r.identical(), "trial {t} {}: {:?} vs {:?}", r.law, r.margins, r.table_margins);
            let i = (0..df.height()).find(|&i| trial.get(i) == Some(t) && laws.get(i) == Some(r.law.as_str())).unwrap();
            for (k, n) in margins.iter().enumerate() {
                let v = df.column(n).unwrap().f64().unwrap().get(i).unwrap();
                assert_eq!(r.margins[k].to_bits(), v.to_bits(), "trial {t} {} {n}", r.law);
            }
            let mut altered = r.clone();
            if let Some(m) = altered.table_margins.as_mut() {
                m[1] = f64::from_bits(m[1].to_bits() ^ 1);
            }
            assert!(!altered.identical(), "a one-ulp margin difference must be caught");
        }
    }
}
