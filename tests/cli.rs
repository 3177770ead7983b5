//! End-to-end: the `crosswind` command line — bad input gets one clear
//! message naming the file and key, exit status 2, and writes nothing.

mod common;

use common::*;
use std::path::Path;
use std::sync::LazyLock;

static GOOD: LazyLock<String> = LazyLock::new(|| {
    line_campaign(
        "t",
        1,
        3,
        0.0,
        "wind_speed_mps = { dist = \"uniform\", min = 0.0, max = 5.0 }\n\
         offset_cross_m = { dist = \"normal\", mean = 0.0, std = 1.0 }",
    )
});

/// Writes `text` as a campaign, runs it, and expects exit 2 with a message
/// containing every fragment of `expect`, and no result folder.
fn expect_bad(tag: &str, text: &str, expect: &[&str]) {
    let tmp = TempDir::new(tag);
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, text).unwrap();
    let out = tmp.path().join("out");
    let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{tag}: expected exit 2, got {:?}\n{err}", o.status.code());
    assert!(err.contains("c.toml"), "{tag}: message does not name the file:\n{err}");
    for e in expect {
        assert!(err.contains(e), "{tag}: message lacks {e:?}:\n{err}");
    }
    assert_eq!(err.trim().lines().count(), 1, "{tag}: one message expected:\n{err}");
    assert!(!out.exists(), "{tag}: output was written");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1, "{tag}: stray files");
}

fn with(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "fixture lacks {from:?}");
    GOOD.replacen(from, to, 1)
}

#[test]
fn the_good_fixture_runs() {
    let tmp = TempDir::new("good");
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, &*GOOD).unwrap();
    run_ok(file.to_str().unwrap(), &tmp.path().join("out"), &[]);
    assert!(tmp.path().join("out/trials.parquet").exists());
}

#[test]
fn missing_file() {
    let o = crosswind(&["run", "campaigns/does-not-exist.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("campaigns/does-not-exist.toml: cannot read"), "{}", stderr(&o));
}

#[test]
fn toml_syntax_error() {
    expect_bad("syntax", &with("seed = 1", "seed = = 1"), &["line 2"]);
}

#[test]
fn unknown_keys() {
    expect_bad("unknown-top", &with("seed = 1", "seed = 1\nsed = 2"), &["unknown field `sed`"]);
    expect_bad(
        "unknown-nested",
        &with("min_turn_radius_m = 75.0", "min_turn_radius_m = 75.0\nmass_kg = 3"),
        &["vehicle", "unknown field `mass_kg`"],
    );
    expect_bad(
        "unknown-dist-key",
        &with("std = 1.0", "std = 1.0, sdt = 2.0"),
        &["sample.offset_cross_m", "unknown field `sdt`"],
    );
    expect_bad(
        "unknown-law-param",
        &with("law = \"nlgl\"", "law = \"nlgl\"\nl1 = 100.0"),
        &["law[1]", "unknown field `l1`"],
    );
}

#[test]
fn unknown_law() {
    expect_bad("law", &with("law = \"nlgl\"", "law = \"nlgll\""), &["law[1]", "unknown variant `nlgll`"]);
}

#[test]
fn wrong_type() {
    expect_bad("type", &with("trials = 3", "trials = \"three\""), &["trials", "invalid type"]);
    expect_bad("type-dist", &with("max = 5.0 }", "max = \"5\" }"), &["sample.wind_speed_mps", "invalid type"]);
}

#[test]
fn out_of_domain_values() {
    expect_bad("trials0", &with("trials = 3", "trials = 0"), &["trials: must be at least 1"]);
    expect_bad("dt0", &with("dt_s = 0.01", "dt_s = 0.0"), &["dt_s: must be in (0, 1e9] s, got 0"]);
    expect_bad("dtneg", &with("dt_s = 0.01", "dt_s = -0.01"), &["dt_s: must be in (0, 1e9] s, got -0.01"]);
    expect_bad("band", &with("band_m = 4.0", "band_m = 0.0"), &["band_m: must be in (0, 1e7] m, got 0"]);
    expect_bad("std", &with("std = 1.0", "std = -1.0"), &["sample.offset_cross_m.std: must be >= 0"]);
    expect_bad(
        "minmax",
        &with("min = 0.0, max = 5.0", "min = 6.0, max = 5.0"),
        &["sample.wind_speed_mps.max: must be >= min"],
    );
    expect_bad("airspeed", &with("airspeed_mps = 25.0", "airspeed_mps = -25.0"), &["vehicle.airspeed_mps"]);
    expect_bad("l1", &with("law = \"nlgl\"", "law = \"nlgl\"\nl1_m = 0.0"), &["law[1].l1_m"]);
    expect_bad("band-law", &with("law = \"aogl\"", "law = \"aogl\"\nband_m = -1.0"), &["law[0].band_m"]);
    expect_bad("dup-label", &with("law = \"nlgl\"", "law = \"aogl\""), &["law[1].label", "used twice"]);
    expect_bad(
        "both-winds",
        &with("[sample]", "[sample]\nwind_fraction = 0.1"),
        &["wind_speed_mps` or `wind_fraction"],
    );
    expect_bad(
        "radius",
        &with("angle_deg = 0.0", "angle_deg = 0.0\nradius_m = 3.0"),
        &["path", "unknown field `radius_m`"],
    );
    expect_bad(
        "gust",
        &with(
            "[sample]",
            "[gust]\namplitude_mps = 1.0\nonset_s = 1.0\nduration_s = 0.0\ndirection_deg = 0.0\n\n[sample]",
        ),
        &["gust.duration_s"],
    );
}

#[test]
fn wind_at_airspeed_is_allowed_with_a_warning() {
    let tmp = TempDir::new("excess");
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, with("max = 5.0 }", "max = 30.0 }")).unwrap();
    let o = run_ok(file.to_str().unwrap(), &tmp.path().join("out"), &[]);
    let err = stderr(&o);
    assert!(err.contains("warning:") && err.contains("sample.wind_speed_mps") && err.contains("airspeed"), "{err}");
}

#[test]
fn refuses_to_overwrite_without_force() {
    let tmp = TempDir::new("force");
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, &*GOOD).unwrap();
    let out = tmp.path().join("out");
    run_ok(file.to_str().unwrap(), &out, &[]);
    let before = std::fs::read(out.join("trials.parquet")).unwrap();
    let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    // --force replaces it with a complete new result.
    run_ok(file.to_str().unwrap(), &out, &["--force", "--trials", "2"]);
    let after = std::fs::read(out.join("trials.parquet")).unwrap();
    assert_ne!(before, after);
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 2, "stray folders left");
}

#[test]
fn bad_arguments_exit_2() {
    let o = crosswind(&["run", "campaigns/ci-smoke.toml", "--threads", "zero"]);
    assert_eq!(o.status.code(), Some(2));
    let o = crosswind(&["run", "campaigns/ci-smoke.toml", "--trials", "0", "--out", "/tmp/never-written-crosswind"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!Path::new("/tmp/never-written-crosswind").exists());
    let o = crosswind(&["frobnicate"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn paper_command_prints_the_table_and_json() {
    let tmp = TempDir::new("paper");
    let json = tmp.path().join("paper.json");
    let o = crosswind(&["paper", "--no-figures", "--json", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("figure") && text.contains("aogl") && text.contains("nlgl"), "{text}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(rows.len(), 16);
    for r in &rows {
        let keys: Vec<&str> = r.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        let mut keys = keys.clone();
        keys.sort();
        assert_eq!(keys, ["figure", "law", "max_error_m", "paper_max_error_m", "path", "wind_fraction"]);
        assert!(["aogl", "nlgl"].contains(&r["law"].as_str().unwrap()));
    }
    let fig3_nlgl = rows.iter().find(|r| r["figure"] == "3" && r["law"] == "nlgl").unwrap();
    let v = fig3_nlgl["max_error_m"].as_f64().unwrap();
    assert!((v - 9.5).abs() < 0.05 * 9.5, "{v}");
}

#[test]
fn paper_command_writes_figures() {
    let tmp = TempDir::new("paperfig");
    let o = crosswind(&["paper", "--out-dir", tmp.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "README.md",
        "fig3_line_0.20v_trajectory.svg",
        "fig3_line_0.20v_error.svg",
        "fig3_line_0.20v_accel.svg",
        "fig5_circle_0.30v_trajectory.svg",
        "max_error_comparison.svg",
    ] {
        let p = tmp.path().join(f);
        assert!(p.exists(), "{f} missing");
        if f.ends_with(".svg") {
            let svg = std::fs::read_to_string(&p).unwrap();
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{f} is not an SVG document");
            assert!(svg.contains("AOGL") && svg.contains("NLGL"), "{f} lacks the legend");
        }
    }
}

/// The same as [`expect_bad`], and the message gives the line of the key.
fn expect_bad_at_line(tag: &str, text: &str, expect: &[&str]) {
    let mut e = expect.to_vec();
    e.push("(line ");
    expect_bad(tag, text, &e);
}

fn orbit() -> String {
    with("type = \"line\"\nangle_deg = 0.0", "type = \"orbit\"\nradius_m = 250.0\ndirection = \"counter_clockwise\"")
}

/// Issue 11 item A: each of these crashed the run (panic or abort) or gave
/// a silently wrong table; each must be refused at load time, naming the
/// innermost key, with exit 2 and nothing written.
#[test]
fn distributions_that_can_draw_outside_their_input_are_refused() {
    let turb = |body: &str| format!("{}\n[turbulence]\n{body}\n", *GOOD);
    expect_bad_at_line(
        "turb-altitude",
        &turb("altitude_m = 1e300\nseverity = \"severe\""),
        &["turbulence.altitude_m", "(0, 20000] m", "1e300"],
    );
    expect_bad_at_line(
        "turb-sigma",
        &turb("altitude_m = 100\nsigma_mps = { dist = \"lognormal\", mu = 800, sigma = 1 }"),
        &["turbulence.sigma_mps.mu", "[-700, 700]"],
    );
    expect_bad_at_line(
        "turb-w20",
        &turb("altitude_m = 100\nw20_mps = { dist = \"weibull\", scale = 1e308, shape = 0.1 }"),
        &["turbulence.w20_mps.scale", "[0, 1000] m/s"],
    );
    let nav = |body: &str| format!("{}\n[navigation]\n{body}\n", *GOOD);
    expect_bad_at_line(
        "nav-position",
        &nav("position_sigma_m = { dist = \"lognormal\", mu = 800, sigma = 1 }"),
        &["navigation.position_sigma_m.mu"],
    );
    expect_bad_at_line(
        "nav-velocity",
        &nav("velocity_sigma_mps = { dist = \"weibull\", scale = 1e308, shape = 0.1 }"),
        &["navigation.velocity_sigma_mps.scale"],
    );
    expect_bad_at_line(
        "nav-correlation",
        &nav("correlation_s = { dist = \"lognormal\", mu = 800, sigma = 1 }"),
        &["navigation.correlation_s.mu"],
    );
    let heading = "[sample]\noffset_heading_deg = { dist = \"lognormal\", mu = 800, sigma = 1 }\n";
    for (tag, base) in [("heading-line", GOOD.clone()), ("heading-orbit", orbit())] {
        let text = base.replacen("[sample]\n", heading, 1);
        expect_bad_at_line(tag, &text, &["sample.offset_heading_deg.mu", "[-700, 700]"]);
        // Finite but beyond the input's range: e^(20 + 13.75) ≈ 4.5e14 degrees.
        let text = text.replacen("mu = 800", "mu = 20", 1);
        expect_bad_at_line(tag, &text, &["sample.offset_heading_deg.mu", "[-1e5, 1e5] degrees"]);
    }
    // An untruncated normal reaches ±13.75 σ (the sampler's largest draw):
    // a wind speed with σ = 1 and mean 5 can draw a negative speed.
    expect_bad_at_line(
        "normal-wind",
        &with(
            "wind_speed_mps = { dist = \"uniform\", min = 0.0, max = 5.0 }",
            "wind_speed_mps = { dist = \"normal\", mean = 5.0, std = 1.0 }",
        ),
        &["sample.wind_speed_mps.min", "[0, 1000] m/s"],
    );
}

#[test]
fn trial_and_step_counts_are_bounded() {
    for n in ["9223372036854775807", "1099511627776"] {
        expect_bad_at_line(n, &with("trials = 3", &format!("trials = {n}")), &["trials", "at most 1e12"]);
    }
    expect_bad_at_line("dt", &with("dt_s = 0.01", "dt_s = 1e-9"), &["dt_s", "2e9 steps per trial", "at most 1e8"]);
    // --trials goes through the same bound, before anything is written.
    let tmp = TempDir::new("trials-arg");
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, &*GOOD).unwrap();
    let out = tmp.path().join("out");
    let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--trials", "1099511627776"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--trials: 1099511627776 is more than") && stderr(&o).contains("1e12"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

/// Issue 11 item C: the messages that named only the parent table, blamed
/// a key not in the file, leaked serde's internals or printed 309 digits.
#[test]
fn messages_name_the_innermost_key_and_its_line() {
    let law = |body: &str| with("law = \"nlgl\"", &format!("law = \"nlgl\"\n{body}"));
    expect_bad_at_line("law-bool", &law("l1_m = true"), &["law[1].l1_m", "invalid type: boolean"]);
    expect_bad_at_line("law-missing", &with("law = \"nlgl\"", "label = \"x\""), &["law[1].law", "missing", "`nlgl`"]);
    expect_bad_at_line(
        "widdershins",
        &orbit().replacen("counter_clockwise", "widdershins", 1),
        &["path.direction", "unknown variant `widdershins`", "`clockwise`"],
    );
    expect_bad_at_line(
        "dist-mean",
        &with("mean = 0.0, std = 1.0", "mean = \"abc\", std = 1.0"),
        &["sample.offset_cross_m.mean", "invalid type: string \"abc\""],
    );
    expect_bad_at_line(
        "airspeed",
        &with("airspeed_mps = 25.0", "airspeed_mps = 1e300"),
        &["vehicle.airspeed_mps", "(0, 1000] m/s", "got 1e300"],
    );
    expect_bad_at_line(
        "severity",
        &format!("{}\n[turbulence]\naltitude_m = 100\nseverity = 3\n", *GOOD),
        &["turbulence.severity", "`light`, `moderate` or `severe`"],
    );
    expect_bad_at_line(
        "severity-list",
        &format!("{}\n[turbulence]\naltitude_m = 100\nseverity = [\"light\", \"stormy\"]\n", *GOOD),
        &["turbulence.severity[1]", "unknown variant `stormy`"],
    );
    expect_bad_at_line("big", &with("trials = 3", "trials = 1e308"), &["trials", "1e308"]);
    for (tag, text) in [
        ("law-bool", law("l1_m = true")),
        ("severity", format!("{}\n[turbulence]\naltitude_m = 100\nseverity = 3\n", *GOOD)),
        ("big", with("trials = 3", "trials = 1e308")),
        ("no-law-key", with("law = \"nlgl\"", "l1_m = 3.0")),
    ] {
        let tmp = TempDir::new(tag);
        let file = tmp.path().join("c.toml");
        std::fs::write(&file, text).unwrap();
        let err = stderr(&crosswind(&["run", file.to_str().unwrap(), "--out", tmp.path().join("o").to_str().unwrap()]));
        for leak in ["untagged", "internally tagged", "variant of", "000000000000000000"] {
            assert!(!err.contains(leak), "{tag}: {leak:?} in {err}");
        }
    }
}

#[test]
fn invalid_utf8_gives_its_line() {
    let tmp = TempDir::new("utf8");
    let file = tmp.path().join("c.toml");
    let mut bytes = GOOD.clone().into_bytes();
    let at = GOOD.find("[vehicle]").unwrap();
    bytes.splice(at..at, b"# caf\xe9\n".iter().copied());
    std::fs::write(&file, bytes).unwrap();
    let line = GOOD[..at].matches('\n').count() + 1;
    let out = tmp.path().join("out");
    let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("not valid UTF-8") && err.contains(&format!("(line {line}, column 6)")), "{err}");
    assert!(!out.exists());
}

#[test]
fn campaign_names_must_make_folder_names() {
    expect_bad_at_line("nul", &with("name = \"t\"", "name = \"a\\u0000b\""), &["name", "'\\0'", "folder name"]);
    let long = "x".repeat(300);
    expect_bad_at_line(
        "long",
        &with("name = \"t\"", &format!("name = \"{long}\"")),
        &["name", "300 bytes", "at most 100"],
    );
    expect_bad_at_line("slash", &with("name = \"t\"", "name = \"a/b\""), &["name", "'/'"]);
    expect_bad_at_line("dot", &with("name = \"t\"", "name = \".hidden\""), &["name", "starts with '.'"]);
}

/// A requirement whose spec does not parse: exit 2, the key path, the spec
/// with a caret under the offending column, nothing written.
#[test]
fn a_bad_requirement_spec_gets_a_caret_and_exit_2() {
    let tmp = TempDir::new("bad-req");
    let file = tmp.path().join("c.toml");
    let text = format!("{}\n[[requirement]]\nname = \"hold\"\nspec = \"always[10, end] (abs(d) <= 4 and)\"\n", &*GOOD);
    std::fs::write(&file, text).unwrap();
    let out = tmp.path().join("out");
    let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("c.toml") && err.contains("requirement[0].spec"), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    let at = lines.iter().position(|l| *l == "always[10, end] (abs(d) <= 4 and)").expect("the spec on its own line");
    // The caret sits under the `)` that ends the `and` too early (column 33).
    let caret = lines[at + 1];
    assert_eq!(caret.find('^'), Some(32), "{err}");
    assert!(!out.exists(), "output was written");
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1, "stray files");
    // A duplicate name is refused the same way, naming the second table.
    let twice = "\n[[requirement]]\nname = \"a\"\nspec = \"always (abs(d) <= 4)\"\n";
    std::fs::write(&file, format!("{}{twice}{twice}", &*GOOD)).unwrap();
    let o = crosswind(&["run", file.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("requirement[1].name") && err.contains("used twice"), "{err}");
    assert!(!out.exists(), "output was written");
}
