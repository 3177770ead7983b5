//! End-to-end: shards, merge and resume give exactly the single-process table.

mod common;

use common::*;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// Short trials of AOGL and NLGL (two laws: row groups of 16 384 trials,
/// four 4 096-trial waves).
fn campaign(trials: u64) -> String {
    line_campaign(
        "shards",
        99,
        trials,
        30.0,
        r#"wind_fraction = { dist = "uniform", min = 0.0, max = 0.5 }
wind_direction_deg = { dist = "circle" }
offset_cross_m = { dist = "uniform", min = -3.0, max = 3.0 }"#,
    )
}

fn write_campaign(dir: &Path, text: &str) -> String {
    let p = dir.join("c.toml");
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn run_shards(file: &str, out: &Path, n: u64) {
    for k in 0..n {
        run_ok(file, out, &["--shard", &format!("{k}/{n}")]);
        assert!(out.join(format!("shard={k}/part.parquet")).exists());
        assert!(out.join(format!("shard={k}/_part.json")).exists());
    }
}

#[test]
fn union_of_shards_equals_the_single_run() {
    let tmp = TempDir::new("shards");
    // 36 000 trials: three row groups (16 384, 16 384, 3 232 trials), which
    // no shard boundary of 3 or 7 shards falls on, so the merge re-cuts them.
    let file = write_campaign(tmp.path(), &campaign(36_000));
    let single = tmp.path().join("single");
    run_ok(&file, &single, &[]);
    use polars::prelude::{ParquetReader, SerReader};
    let meta =
        ParquetReader::new(std::fs::File::open(single.join("trials.parquet")).unwrap()).get_metadata().unwrap().clone();
    let rows: Vec<usize> = meta.row_groups.iter().map(|g| g.num_rows()).collect();
    assert_eq!(rows, [32_768, 32_768, 6_464], "row groups of two laws' rows");
    for n in [1u64, 3, 7] {
        let out = tmp.path().join(format!("n{n}"));
        run_shards(&file, &out, n);
        let o = crosswind(&["merge", out.to_str().unwrap()]);
        assert!(o.status.success(), "merge {n}: {}", stderr(&o));
        assert_eq!(bytes(&single.join("trials.parquet")), bytes(&out.join("trials.parquet")), "N = {n}");
        assert_eq!(bytes(&single.join("summary.parquet")), bytes(&out.join("summary.parquet")), "N = {n}");
    }
}

#[test]
fn shards_come_from_the_scheduler_environment() {
    let tmp = TempDir::new("envshard");
    let file = write_campaign(tmp.path(), &campaign(300));
    let out = tmp.path().join("out");
    for k in 0..3 {
        let o = Command::new(env!("CARGO_BIN_EXE_crosswind"))
            .args(["run", &file, "--out", out.to_str().unwrap(), "--no-progress"])
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = Command::new(env!("CARGO_BIN_EXE_crosswind"))
        .args(["run", &file, "--out", tmp.path().join("k8s").to_str().unwrap(), "--no-progress", "--shards", "2"])
        .env("JOB_COMPLETION_INDEX", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(tmp.path().join("k8s/shard=1/part.parquet").exists());
    assert_merge_equals_single_run(&file, &out, &tmp.path().join("single"));
}

#[test]
fn merge_refuses_missing_foreign_and_truncated_shards() {
    let tmp = TempDir::new("mergebad");
    let small = campaign(200);
    let file = write_campaign(tmp.path(), &small);
    let out = tmp.path().join("out");
    // Missing: only shards 0 and 2 of 3.
    run_ok(&file, &out, &["--shard", "0/3"]);
    run_ok(&file, &out, &["--shard", "2/3"]);
    let o = crosswind(&["merge", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("shard 1 of 3") && stderr(&o).contains("missing"), "{}", stderr(&o));
    assert!(!out.join("trials.parquet").exists());
    run_ok(&file, &out, &["--shard", "1/3"]);

    // Truncated: cut a shard's file short.
    let part = out.join("shard=1/part.parquet");
    let good = bytes(&part);
    std::fs::write(&part, &good[..good.len() / 2]).unwrap();
    let o = crosswind(&["merge", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("shard 1 of 3") && stderr(&o).contains("checksum"), "{}", stderr(&o));
    std::fs::write(&part, &good).unwrap();

    // Foreign: a shard of another campaign (another seed) in its place.
    let other_dir = tmp.path().join("other");
    std::fs::create_dir_all(&other_dir).unwrap();
    let other = write_campaign(&other_dir, &small.replace("seed = 99", "seed = 100"));
    let other_out = tmp.path().join("other-out");
    run_ok(&other, &other_out, &["--shard", "1/3"]);
    std::fs::remove_dir_all(out.join("shard=1")).unwrap();
    std::fs::rename(other_out.join("shard=1"), out.join("shard=1")).unwrap();
    let o = crosswind(&["merge", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another campaign"), "{}", stderr(&o));

    // And a shard run into a folder of another campaign is refused up front.
    let o = crosswind(&["run", &other, "--out", out.to_str().unwrap(), "--shard", "0/3", "--no-progress"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// `merge` also refuses a shard whose bytes changed (same length) and shards
/// of two different splits of the trials (a shard outside the count, a
/// shard of another count in place of one), and writes nothing.
#[test]
fn merge_refuses_corrupted_shards_and_mixed_shard_counts() {
    let tmp = TempDir::new("mergebad2");
    let file = write_campaign(tmp.path(), &campaign(200));
    let out = tmp.path().join("out");
    let dir = out.to_str().unwrap();
    run_shards(&file, &out, 2);
    let merge_refused = |expect: &[&str]| {
        let o = crosswind(&["merge", dir]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        for e in expect {
            assert!(stderr(&o).contains(e), "lacks {e:?}: {}", stderr(&o));
        }
        assert!(!out.join("trials.parquet").exists() && !out.join("summary.parquet").exists());
    };
    // One byte flipped in the middle of shard 0: same length, other bytes.
    let part = out.join("shard=0/part.parquet");
    let good = bytes(&part);
    let mut b = good.clone();
    let mid = b.len() / 2;
    b[mid] ^= 0x01;
    std::fs::write(&part, &b).unwrap();
    merge_refused(&["shard 0 of 2", "checksum"]);
    std::fs::write(&part, &good).unwrap();
    // A shard of a three-way split beside the two-way one.
    run_ok(&file, &out, &["--shard", "2/3"]);
    merge_refused(&["shard 2 is outside the shard count 2"]);
    std::fs::remove_dir_all(out.join("shard=2")).unwrap();
    // Shard 1 of three in the place of shard 1 of two.
    std::fs::remove_dir_all(out.join("shard=1")).unwrap();
    run_ok(&file, &out, &["--shard", "1/3"]);
    merge_refused(&["shard 1 of 2", "covers trials [66, 133], expected [100, 200]"]);
    // Put right, the merge goes through.
    std::fs::remove_dir_all(out.join("shard=1")).unwrap();
    run_ok(&file, &out, &["--shard", "1/2"]);
    let o = crosswind(&["merge", dir]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn rewriting_a_shard_removes_the_merged_table() {
    let tmp = TempDir::new("restale");
    let file = write_campaign(tmp.path(), &campaign(90));
    let out = tmp.path().join("out");
    run_shards(&file, &out, 2);
    let o = crosswind(&["merge", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let merged = bytes(&out.join("trials.parquet"));
    assert!(out.join("campaign.toml").exists() && out.join("summary.parquet").exists());
    // Redoing a shard invalidates the merge: the analysis commands read the
    // shards again (and agree), and a new merge gives the same table.
    run_ok(&file, &out, &["--shard", "1/2", "--force"]);
    assert!(!out.join("trials.parquet").exists() && !out.join("summary.parquet").exists());
    let o = crosswind(&["summarize", out.to_str().unwrap()]);
    assert!(o.status.success() && stdout(&o).contains("aogl"), "{}", stderr(&o));
    let o = crosswind(&["merge", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(bytes(&out.join("trials.parquet")), merged);
}

/// Starts a run, kills it once `waves` parts are saved, returns the partial folder.
fn kill_after_parts(file: &str, out: &Path, waves: usize, signal: &str) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crosswind"))
        .args(["run", file, "--out", out.to_str().unwrap(), "--no-progress", "--threads", "1"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let parts = out.with_file_name(format!(".{}.partial/parts", out.file_name().unwrap().to_string_lossy()));
    let t0 = Instant::now();
    loop {
        let n = std::fs::read_dir(&parts)
            .map(|d| d.filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().starts_with("_wave")).count())
            .unwrap_or(0);
        if n >= waves {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "no part appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    let _ = child.wait();
    child.wait_with_output().unwrap()
}

#[test]
fn resume_after_a_kill_equals_an_uninterrupted_run() {
    let tmp = TempDir::new("resume");
    // Three waves of 4096 trials; killed after the first is saved.
    let file = write_campaign(tmp.path(), &campaign(10000));
    let full = tmp.path().join("full");
    run_ok(&file, &full, &[]);
    let out = tmp.path().join("out");
    kill_after_parts(&file, &out, 1, "-KILL");
    assert!(!out.exists(), "a killed run must not look complete");
    let o = run_ok(&file, &out, &["--resume"]);
    assert!(stderr(&o).contains("resumed"), "{}", stderr(&o));
    assert_eq!(bytes(&full.join("trials.parquet")), bytes(&out.join("trials.parquet")));
    assert_eq!(bytes(&full.join("summary.parquet")), bytes(&out.join("summary.parquet")));
    // No partial folder remains.
    assert!(!tmp.path().join(".out.partial").exists());
}

#[test]
fn ctrl_c_stops_cleanly_and_says_how_to_resume() {
    let tmp = TempDir::new("sigint");
    let file = write_campaign(tmp.path(), &campaign(20000));
    let out = tmp.path().join("out");
    let o = kill_after_parts(&file, &out, 1, "-INT");
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    assert!(!out.exists());
    run_ok(&file, &out, &["--resume"]);
    let full = tmp.path().join("full");
    run_ok(&file, &full, &[]);
    assert_eq!(bytes(&full.join("trials.parquet")), bytes(&out.join("trials.parquet")));
}

/// Every file of a folder (not recursive), by name.
fn files_of(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), bytes(&e.path())))
        .collect()
}

/// `summarize`, `check`, `replay` and `report` on `run --shard K/3` output,
/// without a merge, give what they give on the single run; a missing shard
/// is refused by each of them.
#[test]
fn analysis_commands_read_an_unmerged_sharded_directory() {
    use crosswind_campaign::analysis::{TrialsTable, load};
    let tmp = TempDir::new("sharded-analysis");
    let (single, sharded) = (tmp.path().join("single"), tmp.path().join("sharded"));
    let (s1, ss) = (single.to_str().unwrap(), sharded.to_str().unwrap());
    let campaign = "campaigns/ci-smoke.toml";
    run_ok(campaign, &single, &["--trials", "120"]);
    for k in 0..3 {
        run_ok(campaign, &sharded, &["--trials", "120", "--shard", &format!("{k}/3")]);
    }
    assert!(!sharded.join("trials.parquet").exists());

    // The shards read as one table in trial order (0..120 for every law; no
    // `shard` column from the `shard=K` folder names).
    let table = TrialsTable::open(&sharded).unwrap();
    assert_eq!(table.files.len(), 3);
    let laws = load(&table, &[]).unwrap();
    assert_eq!(laws.len(), 3);
    for l in &laws {
        assert_eq!(l.trial, (0..120).collect::<Vec<u64>>(), "{}", l.law);
    }
    let schema = crosswind_campaign::analysis::schema(&table).unwrap();
    assert!(schema.iter().all(|(n, _)| n != "shard"), "{schema:?}");

    // summarize: the same JSON, the same tables, the same summary.parquet.
    let summarize = |dir: &str, json: &Path| {
        let o = crosswind(&["summarize", dir, "--by", "wind_speed_mps:0,5,10", "--json", json.to_str().unwrap()]);
        assert!(o.status.success(), "summarize {dir}: {}", stderr(&o));
        (stdout(&o), std::fs::read_to_string(json).unwrap())
    };
    let (text_1, json_1) = summarize(s1, &tmp.path().join("s1.json"));
    let (text_s, json_s) = summarize(ss, &tmp.path().join("ss.json"));
    assert_eq!(json_1, json_s);
    assert_eq!(text_1, text_s);
    assert_eq!(bytes(&single.join("summary.parquet")), bytes(&sharded.join("summary.parquet")));

    // check: the same gate lines and exit status.
    let check = |dir: &str| {
        let o = crosswind(&["check", dir, "--thresholds", "campaigns/ci-smoke.thresholds.toml"]);
        (o.status.code(), stdout(&o))
    };
    let (c1, cs) = (check(s1), check(ss));
    assert!(cs.1.contains("gates passed"), "{}", cs.1);
    assert_eq!(c1, cs);

    // replay: trials of the first and last shards, identical to their rows.
    for trial in ["5", "97"] {
        let replay = |dir: &str| {
            let o = crosswind(&["replay", dir, "--trial", trial]);
            assert!(o.status.success(), "replay {dir} --trial {trial}: {}", stderr(&o));
            stdout(&o).lines().filter(|l| !l.starts_with("wrote ")).map(String::from).collect::<Vec<_>>()
        };
        let lines = replay(ss);
        assert_eq!(lines.len(), 3, "{lines:?}");
        assert!(lines.iter().all(|l| l.contains("identical to the table row")), "{lines:?}");
        assert_eq!(replay(s1), lines);
    }
    let o = crosswind(&["replay", ss, "--trial", "120"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));

    // report: the same Markdown (but for the folder named) and figures.
    let report = |dir: &str, out: &Path| {
        let o = crosswind(&["report", dir, "--out", out.to_str().unwrap()]);
        assert!(o.status.success(), "report {dir}: {}", stderr(&o));
        let mut files = files_of(out);
        let md = String::from_utf8(files.remove("README.md").unwrap()).unwrap().replace(dir, "DIR");
        (md, files)
    };
    let (md_1, figures_1) = report(s1, &tmp.path().join("rep1"));
    let (md_s, figures_s) = report(ss, &tmp.path().join("reps"));
    assert_eq!(md_1, md_s);
    // Four summary figures and at least one worst-trial set of three.
    assert!(figures_s.len() >= 4 + 3, "{:?}", figures_s.keys());
    assert_eq!(figures_1, figures_s);

    // A sharded directory analysed in place still merges to the single run.
    let o = crosswind(&["merge", ss]);
    assert!(o.status.success(), "merge: {}", stderr(&o));
    assert_eq!(bytes(&single.join("trials.parquet")), bytes(&sharded.join("trials.parquet")));
    std::fs::remove_file(sharded.join("trials.parquet")).unwrap();

    // A missing shard: every analysis command refuses, naming it (exit 2).
    std::fs::remove_file(sharded.join("shard=1/part.parquet")).unwrap();
    for args in [
        vec!["summarize", ss],
        vec!["check", ss, "--thresholds", "campaigns/ci-smoke.thresholds.toml"],
        vec!["replay", ss, "--trial", "5"],
        vec!["report", ss, "--out", tmp.path().join("rep-bad").to_str().unwrap()],
    ] {
        let o = crosswind(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("shard 1 of 3") && e.contains("shard=1") && e.contains("missing"), "{args:?}: {e}");
    }
    assert!(!tmp.path().join("rep-bad").exists());
}

/// `file` run into `out` on `threads` threads with `CROSSWIND_LANES=lanes`.
fn run_lanes(file: &str, out: &Path, lanes: &str, threads: &str) {
    let args = ["run", file, "--out", out.to_str().unwrap(), "--no-progress", "--threads", threads];
    let o = crosswind_env(&args, &[("CROSSWIND_LANES", lanes)]);
    assert!(o.status.success(), "CROSSWIND_LANES={lanes} {args:?}: {}", stderr(&o));
}

/// `text` run with the lanes and with `CROSSWIND_LANES=off` (2 threads
/// each): `files` of the two results are the same bytes.
fn assert_lanes_write_the_scalar_bytes(dir: &Path, text: &str, files: &[&str]) {
    let file = write_campaign(dir, text);
    let (lanes, scalar) = (dir.join("lanes"), dir.join("scalar"));
    run_lanes(&file, &lanes, "on", "2");
    run_lanes(&file, &scalar, "off", "2");
    for f in files {
        assert_eq!(bytes(&lanes.join(f)), bytes(&scalar.join(f)), "{f}");
    }
}

/// The SIMD lane groups (AOGL and NLGL on a line, gusts, trials grouped by
/// gust onset across a wave boundary) and the scalar loop
/// (`CROSSWIND_LANES=off`) write the same bytes, on one thread or two.
#[test]
fn lanes_and_the_scalar_loop_write_the_same_bytes() {
    let tmp = TempDir::new("lanes");
    let text = campaign(4200).replace("duration_s = 2.0", "duration_s = 6.0")
        + r#"
[gust]
count = 1
shape = "pulse"
amplitude_mps = { dist = "uniform", min = 0.0, max = 6.0 }
onset_s = { dist = "uniform", min = 0.5, max = 5.0 }
duration_s = { dist = "uniform", min = 0.5, max = 3.0 }
direction_deg = { dist = "circle" }

[[requirement]]
name = "hold"
spec = "always[2, end] (abs(d) <= band)"

[[requirement]]
name = "recover"
spec = "always (gust > 0.5 -> eventually[0, 2] always[0, 1] (abs(d) <= band))"
"#;
    let file = write_campaign(tmp.path(), &text);
    let lanes = tmp.path().join("lanes");
    run_ok(&file, &lanes, &["--threads", "2"]);
    for (name, lanes_env, threads) in [("scalar-2", "off", "2"), ("scalar-1", "0", "1"), ("lanes-1", "on", "1")] {
        let out = tmp.path().join(name);
        run_lanes(&file, &out, lanes_env, threads);
        for f in ["trials.parquet", "summary.parquet", "requirements.parquet"] {
            assert_eq!(bytes(&lanes.join(f)), bytes(&out.join(f)), "{name}: {f}");
        }
    }
}

/// Navigation errors (each trial's `[navigation]` Gauss–Markov series built
/// once per block for the lane laws: AOGL, NLGL, LQR, L1, NPFG) with a
/// requirement: the lanes and `CROSSWIND_LANES=off` write the same bytes.
#[test]
fn lanes_with_navigation_errors_write_the_scalar_bytes() {
    let tmp = TempDir::new("lanes-nav");
    let text = campaign(300).replace("duration_s = 2.0", "duration_s = 6.0").replace(
        "[sample]",
        "[[law]]\nlaw = \"lqr\"\nq22 = 5.0\n\n[[law]]\nlaw = \"l1\"\n\n[[law]]\nlaw = \"npfg\"\n\n[sample]",
    ) + r#"
[navigation]
position_sigma_m = { dist = "uniform", min = 0.0, max = 3.0 }
velocity_sigma_mps = { dist = "uniform", min = 0.0, max = 0.5 }
correlation_s = { dist = "uniform", min = 0.0, max = 2.0 }

[[requirement]]
name = "hold"
spec = "always[2, end] (abs(d) <= band)"
"#;
    assert_lanes_write_the_scalar_bytes(
        tmp.path(),
        &text,
        &["trials.parquet", "summary.parquet", "requirements.parquet"],
    );
}

/// The same with the roll-lag plant and Dryden turbulence (each trial's
/// series built once per block for the lane laws) and NPFG beside AOGL and
/// NLGL in the scalar loop: the lanes and `CROSSWIND_LANES=off` write the
/// same bytes.
#[test]
fn lanes_with_roll_lag_and_turbulence_write_the_scalar_bytes() {
    let tmp = TempDir::new("lanes-rollturb");
    let text = campaign(600)
        .replace("duration_s = 2.0", "duration_s = 8.0")
        .replace(
            "min_turn_radius_m = 75.0",
            "min_turn_radius_m = 75.0\nroll = { time_constant_s = 0.5, bank_limit_deg = 35.0 }",
        )
        .replace("[sample]", "[[law]]\nlaw = \"npfg\"\n\n[sample]")
        + r#"
[turbulence]
altitude_m = 100.0
severity = ["moderate", "severe"]

[gust]
amplitude_mps = { dist = "uniform", min = 0.0, max = 5.0 }
onset_s = { dist = "uniform", min = 1.0, max = 6.0 }
duration_s = { dist = "uniform", min = 0.5, max = 3.0 }
direction_deg = { dist = "circle" }
"#;
    assert_lanes_write_the_scalar_bytes(tmp.path(), &text, &["trials.parquet", "summary.parquet"]);
}

/// The same for winds the lanes read as a `WindSeries`: a ramped mean, two
/// gusts, an estimate error with a lag (NPFG reads it), turbulence and roll
/// lag, with requirements (recover reads the two gusts' signal): the lanes
/// and `CROSSWIND_LANES=off` write the same bytes.
#[test]
fn lanes_with_wind_series_write_the_scalar_bytes() {
    let tmp = TempDir::new("lanes-wind-series");
    let text = campaign(600)
        .replace("duration_s = 2.0", "duration_s = 8.0")
        .replace(
            "min_turn_radius_m = 75.0",
            "min_turn_radius_m = 75.0\nroll = { time_constant_s = 0.5, bank_limit_deg = 35.0 }",
        )
        .replace("[sample]", "[[law]]\nlaw = \"npfg\"\n\n[sample]")
        + r#"
[wind_schedule]
type = "ramp"
to_speed_mps = { dist = "uniform", min = 10.0, max = 15.0 }
start_s = { dist = "uniform", min = 1.0, max = 5.0 }
duration_s = 2.0

[wind_estimate]
scale = { dist = "uniform", min = 0.7, max = 1.3 }
direction_bias_deg = { dist = "uniform", min = -30.0, max = 30.0 }
lag_s = { dist = "uniform", min = 0.0, max = 3.0 }

[turbulence]
altitude_m = 100.0
severity = "light"

[gust]
count = 2
amplitude_mps = { dist = "uniform", min = 0.0, max = 5.0 }
onset_s = { dist = "uniform", min = 1.0, max = 6.0 }
duration_s = { dist = "uniform", min = 0.5, max = 3.0 }
direction_deg = { dist = "circle" }

[[requirement]]
name = "recover"
spec = "always (gust > 0.5 -> eventually[0, 2] always[0, 1] (abs(d) <= band))"
"#;
    assert_lanes_write_the_scalar_bytes(
        tmp.path(),
        &text,
        &["trials.parquet", "summary.parquet", "requirements.parquet"],
    );
}
