//! Analysis of a finished result directory: `crosswind summarize`,
//! `replay`, `check` and `report`. Everything here reads
//! `DIR/trials.parquet` (and `DIR/campaign.toml` for replays); nothing
//! writes into the result until every input has been validated.

pub mod check;
pub mod replay;
pub mod report;
pub mod summarize;

use crate::error::InputError;
use crate::runner::TRIALS_FILE;
use anyhow::anyhow;
use polars::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The metric columns of `trials.parquet` (everything else that is a
/// floating-point column is an input of the trial).
pub const METRIC_COLUMNS: [&str; 12] = [
    "peak_abs_error_m",
    "rms_error_m",
    "mean_abs_error_m",
    "time_outside_band_s",
    "band_exits",
    "first_exit_s",
    "settle_time_s",
    "effort_u2",
    "effort_abs_u",
    "saturated_fraction",
    "final_abs_error_m",
    "simulated_s",
];

/// The path of a result's trials table, or an input error if it is missing.
pub fn trials_path(dir: &Path) -> Result<PathBuf, InputError> {
    let p = dir.join(TRIALS_FILE);
    if !p.is_file() {
        return Err(InputError::Argument(format!(
            "{}: no {TRIALS_FILE} here; give a result directory written by `crosswind run`",
            dir.display()
        )));
    }
    Ok(p)
}

fn scan(path: &Path) -> anyhow::Result<LazyFrame> {
    LazyFrame::scan_parquet(PlRefPath::new(path.to_string_lossy().as_ref()), ScanArgsParquet::default())
        .map_err(|e| anyhow!("reading {}: {e}", path.display()))
}

/// The column names and types of a trials table.
pub fn schema(path: &Path) -> anyhow::Result<Vec<(String, DataType)>> {
    let mut lf = scan(path)?;
    let s = lf.collect_schema().map_err(|e| anyhow!("reading {}: {e}", path.display()))?;
    Ok(s.iter().map(|(n, t)| (n.to_string(), t.clone())).collect())
}

/// Numeric columns that are neither metrics nor the trial index: the
/// sampled inputs (wind, gusts, offsets, and whatever a newer `run` adds).
pub fn input_columns(schema: &[(String, DataType)]) -> Vec<String> {
    schema
        .iter()
        .filter(|(n, t)| t.is_primitive_numeric() && n != "trial" && !METRIC_COLUMNS.contains(&n.as_str()))
        .map(|(n, _)| n.clone())
        .collect()
}

/// Every numeric column except `trial` (inputs and metrics), for filters and gates.
pub fn numeric_columns(schema: &[(String, DataType)]) -> Vec<String> {
    schema.iter().filter(|(n, t)| t.is_primitive_numeric() && n != "trial").map(|(n, _)| n.clone()).collect()
}

/// One law's rows, in trial order.
#[derive(Debug, Clone, Default)]
pub struct LawRows {
    pub law: String,
    pub trial: Vec<u64>,
    pub diverged: Vec<bool>,
    /// Numeric columns, as f64 (null → NaN).
    pub columns: BTreeMap<String, Vec<f64>>,
}

impl LawRows {
    pub fn col(&self, name: &str) -> &[f64] {
        self.columns.get(name).map(|v| v.as_slice()).unwrap_or(&[])
    }
    pub fn len(&self) -> usize {
        self.trial.len()
    }
    pub fn is_empty(&self) -> bool {
        self.trial.is_empty()
    }
    /// Band violation: any time outside the band.
    pub fn violated(&self, i: usize) -> bool {
        self.col("time_outside_band_s")[i] > 0.0
    }
}

/// The rows of a trials table, split by law in the order laws first appear
/// (the campaign's order). Reads only `columns` (plus trial, law, status).
pub fn load(path: &Path, columns: &[String]) -> anyhow::Result<Vec<LawRows>> {
    let mut wanted: Vec<String> = vec!["trial".into(), "law".into(), "status".into()];
    for c in columns {
        if !wanted.contains(c) {
            wanted.push(c.clone());
        }
    }
    let df = scan(path)?
        .select(wanted.iter().map(|c| col(c.as_str())).collect::<Vec<_>>())
        .collect_with_engine(Engine::Streaming)
        .map_err(|e| anyhow!("reading {}: {e}", path.display()))?
        .unwrap_single();
    let trial: Vec<u64> = df.column("trial")?.cast(&DataType::UInt64)?.u64()?.iter().map(|v| v.unwrap_or(0)).collect();
    let law: Vec<String> = df.column("law")?.str()?.iter().map(|v| v.unwrap_or_default().to_string()).collect();
    let status: Vec<bool> = df.column("status")?.str()?.iter().map(|v| v == Some("diverged")).collect();
    let mut values: Vec<(String, Vec<f64>)> = Vec::new();
    for c in columns {
        let s = df.column(c)?.cast(&DataType::Float64)?;
        values.push((c.clone(), s.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect()));
    }
    let mut out: Vec<LawRows> = Vec::new();
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    for i in 0..trial.len() {
        let k = *index.entry(law[i].clone()).or_insert_with(|| {
            out.push(LawRows {
                law: law[i].clone(),
                columns: values.iter().map(|(n, _)| (n.clone(), Vec::new())).collect(),
                ..Default::default()
            });
            out.len() - 1
        });
        let r = &mut out[k];
        r.trial.push(trial[i]);
        r.diverged.push(status[i]);
        for (n, v) in &values {
            r.columns.get_mut(n).expect("column").push(v[i]);
        }
    }
    Ok(out)
}
