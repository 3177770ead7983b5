//! Helpers shared by the end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Writes `text` to `dir/name`; its path as a string (for a command line).
pub fn write_file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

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

/// A short campaign of AOGL and NLGL on a line with the paper's vehicle
/// (`sample` holds the `[sample]` table's lines): the end-to-end fixtures
/// vary it by text replacement, so its lines are `key = value` as written.
pub fn line_campaign(name: &str, seed: u64, trials: u64, angle_deg: f64, sample: &str) -> String {
    format!(
        r#"name = "{name}"
seed = {seed}
trials = {trials}
duration_s = 2.0
dt_s = 0.01
band_m = 4.0

[vehicle]
airspeed_mps = 25.0
min_turn_radius_m = 75.0

[path]
type = "line"
angle_deg = {angle_deg:?}

[[law]]
law = "aogl"

[[law]]
law = "nlgl"

[sample]
{sample}
"#
    )
}

/// Runs the built `crosswind` binary from the workspace root.
pub fn crosswind(args: &[&str]) -> Output {
    crosswind_env(args, &[])
}

/// [`crosswind`] with extra environment variables.
pub fn crosswind_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_crosswind"));
    c.args(args).current_dir(root()).env("CI", "1");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run crosswind")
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

/// A minimal XML well-formedness check (tags balanced and properly nested,
/// one root element, attributes quoted): enough to catch a truncated or
/// garbled SVG without an XML crate.
pub fn assert_well_formed_xml(text: &str, what: &str) {
    let mut stack: Vec<String> = Vec::new();
    let mut roots = 0;
    let mut rest = text;
    while let Some(start) = rest.find('<') {
        let after = &rest[start..];
        if after.starts_with("<?") || after.starts_with("<!--") {
            let end = if after.starts_with("<?") { "?>" } else { "-->" };
            let close = after.find(end).unwrap_or_else(|| panic!("{what}: unterminated {end}"));
            rest = &after[close + end.len()..];
            continue;
        }
        let close = after.find('>').unwrap_or_else(|| panic!("{what}: unterminated tag"));
        let tag = &after[1..close];
        assert_eq!(tag.matches('"').count() % 2, 0, "{what}: unbalanced quotes in <{tag}>");
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack.pop().unwrap_or_else(|| panic!("{what}: </{name}> without an opening tag"));
            assert_eq!(open, name.trim(), "{what}: <{open}> closed by </{name}>");
        } else {
            let name = tag.split_whitespace().next().unwrap_or("").trim_end_matches('/').to_string();
            assert!(!name.is_empty(), "{what}: empty tag");
            if stack.is_empty() {
                roots += 1;
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = &after[close + 1..];
    }
    assert!(stack.is_empty(), "{what}: unclosed elements {stack:?}");
    assert_eq!(roots, 1, "{what}: expected one root element");
}

/// Writes a hand-made trials table as a result directory the analysis
/// commands accept: `trials.parquet` with crosswind's footer (campaign text,
/// trial count, laws) beside a matching `campaign.toml`. The table's laws
/// must be labelled "a" and "b" (AOGL and NLGL in the campaign); metric
/// columns it lacks are added as zeros (or nulls) of their type, and the
/// implicit band requirement's columns, when it lacks them, as a real run
/// writes them: `req_band_margin_m` = 4 − `peak_abs_error_m` (the band is
/// 4 m) and `req_band_ok` = margin > 0.
pub fn write_constructed_result(dir: &Path, df: &mut polars::prelude::DataFrame, trials: usize) {
    use crosswind_campaign::analysis::METRICS;
    use crosswind_sim::metrics::MetricType;
    use polars::io::parquet::write::KeyValueMetadata;
    use polars::prelude::*;
    let rows = df.height();
    for m in METRICS {
        if df.column(m.name).is_ok() {
            continue;
        }
        let filler = match m.ty {
            MetricType::U32 => Column::new(m.name.into(), vec![0u32; rows]),
            MetricType::OptionF64 => Column::new(m.name.into(), vec![None::<f64>; rows]),
            MetricType::F64 => Column::new(m.name.into(), vec![0.0f64; rows]),
            MetricType::Status => Column::new(m.name.into(), vec!["ok"; rows]),
        };
        df.with_column(filler).unwrap();
    }
    if df.column("req_band_margin_m").is_err() {
        let peak = df.column("peak_abs_error_m").unwrap().cast(&DataType::Float64).unwrap();
        let margin: Vec<f64> = peak.f64().unwrap().iter().map(|p| 4.0 - p.unwrap_or(f64::NAN)).collect();
        let ok: Vec<bool> = margin.iter().map(|&m| m > 0.0).collect();
        df.with_column(Column::new("req_band_margin_m".into(), margin)).unwrap();
        df.with_column(Column::new("req_band_ok".into(), ok)).unwrap();
    }
    std::fs::create_dir_all(dir).unwrap();
    let campaign = line_campaign("constructed", 1, trials as u64, 0.0, "")
        .replace("law = \"aogl\"\n", "law = \"aogl\"\nlabel = \"a\"\n")
        .replace("law = \"nlgl\"\n", "law = \"nlgl\"\nlabel = \"b\"\n");
    std::fs::write(dir.join("campaign.toml"), &campaign).unwrap();
    let footer = KeyValueMetadata::from_static(vec![
        ("crosswind.campaign_toml".to_string(), campaign),
        ("crosswind.trials".to_string(), trials.to_string()),
        ("crosswind.laws".to_string(), r#"["a","b"]"#.to_string()),
    ]);
    ParquetWriter::new(std::fs::File::create(dir.join("trials.parquet")).unwrap())
        .with_key_value_metadata(Some(footer))
        .finish(df)
        .unwrap();
}

/// The bytes of a file, naming it when it cannot be read.
pub fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `crosswind merge OUT` succeeds, and its `trials.parquet` is the same bytes
/// as a single-process run of `campaign` into `single`.
pub fn assert_merge_equals_single_run(campaign: &str, out: &Path, single: &Path) {
    let o = crosswind(&["merge", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    run_ok(campaign, single, &[]);
    assert_eq!(bytes(&single.join("trials.parquet")), bytes(&out.join("trials.parquet")));
}
