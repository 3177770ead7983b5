//! `summary.parquet`: per-law statistics computed with polars (lazy) from
//! `trials.parquet`, plus Clopper–Pearson intervals computed here.

use crate::stats::{clopper_pearson, quantile_linear};
use crate::table::Table;
use anyhow::{Result, anyhow};
use polars::prelude::*;
use std::path::Path;

/// One law's row of the summary.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LawSummary {
    pub law: String,
    pub trials: u64,
    pub peak_mean_m: f64,
    pub peak_median_m: f64,
    pub peak_p95_m: f64,
    pub peak_p99_m: f64,
    pub peak_max_m: f64,
    /// Trials with any time outside the band.
    pub violations: u64,
    pub violation_rate: f64,
    pub violation_rate_lo95: f64,
    pub violation_rate_hi95: f64,
    pub effort_u2_mean: f64,
    pub diverged: u64,
}

fn scan(trials_parquet: &Path) -> Result<LazyFrame> {
    LazyFrame::scan_parquet(PlRefPath::new(trials_parquet.to_string_lossy().as_ref()), ScanArgsParquet::default())
        .map_err(|e| anyhow!("reading {}: {e}", trials_parquet.display()))
}

/// Runs a query on polars' streaming engine, which reads the file in morsels.
fn collect_streaming(lf: LazyFrame, what: &Path) -> Result<DataFrame> {
    Ok(lf
        .collect_with_engine(Engine::Streaming)
        .map_err(|e| anyhow!("summarising {}: {e}", what.display()))?
        // A query without sinks has exactly one result.
        .unwrap_single())
}

/// Computes the per-law summary of a trials table, in `law_order`.
///
/// Counts, means and maxima come from one streaming group-by. Percentiles
/// are computed law by law from that law's sorted peak errors (8 bytes per
/// trial), because polars' grouped quantile gathers every group's values at
/// once (≈ 180 MB for a million trials of two laws, measured).
pub fn summarize(trials_parquet: &Path, law_order: &[String]) -> Result<Vec<LawSummary>> {
    let df = collect_streaming(
        scan(trials_parquet)?
            .select([col("law"), col("peak_abs_error_m"), col("time_outside_band_s"), col("effort_u2"), col("status")])
            .group_by([col("law")])
            .agg([
                len().alias("trials"),
                col("peak_abs_error_m").mean().alias("peak_mean_m"),
                col("peak_abs_error_m").max().alias("peak_max_m"),
                col("time_outside_band_s").gt(lit(0.0)).sum().alias("violations"),
                col("effort_u2").mean().alias("effort_u2_mean"),
                col("status").eq(lit("diverged")).sum().alias("diverged"),
            ]),
        trials_parquet,
    )?;

    let laws: Vec<String> = df.column("law")?.str()?.iter().map(|l| l.unwrap_or_default().to_string()).collect();
    let get_f = |name: &str| -> Result<Vec<f64>> {
        let c = df.column(name)?.cast(&DataType::Float64)?;
        Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    };
    let get_u = |name: &str| -> Result<Vec<u64>> {
        let c = df.column(name)?.cast(&DataType::UInt64)?;
        Ok(c.u64()?.iter().map(|v| v.unwrap_or(0)).collect())
    };
    let (trials, violations, diverged) = (get_u("trials")?, get_u("violations")?, get_u("diverged")?);
    let (mean, max, effort) = (get_f("peak_mean_m")?, get_f("peak_max_m")?, get_f("effort_u2_mean")?);
    let mut rows = Vec::with_capacity(laws.len());
    for (i, law) in laws.into_iter().enumerate() {
        let peaks = collect_streaming(
            scan(trials_parquet)?.filter(col("law").eq(lit(law.as_str()))).select([col("peak_abs_error_m")]),
            trials_parquet,
        )?;
        let mut v: Vec<f64> = peaks.column("peak_abs_error_m")?.f64()?.iter().map(|x| x.unwrap_or(f64::NAN)).collect();
        v.sort_by(f64::total_cmp);
        let (lo, hi) = clopper_pearson(violations[i], trials[i], 0.05);
        rows.push(LawSummary {
            law,
            trials: trials[i],
            peak_mean_m: mean[i],
            peak_median_m: quantile_linear(&v, 0.5),
            peak_p95_m: quantile_linear(&v, 0.95),
            peak_p99_m: quantile_linear(&v, 0.99),
            peak_max_m: max[i],
            violations: violations[i],
            violation_rate: violations[i] as f64 / trials[i].max(1) as f64,
            violation_rate_lo95: lo,
            violation_rate_hi95: hi,
            effort_u2_mean: effort[i],
            diverged: diverged[i],
        });
    }
    rows.sort_by_key(|r| law_order.iter().position(|l| *l == r.law).unwrap_or(usize::MAX));
    Ok(rows)
}

/// Writes the summary rows as `summary.parquet` (atomically).
pub fn write_summary(path: &Path, rows: &[LawSummary]) -> Result<()> {
    let f = |g: fn(&LawSummary) -> f64| rows.iter().map(g).collect::<Vec<f64>>();
    let u = |g: fn(&LawSummary) -> u64| rows.iter().map(g).collect::<Vec<u64>>();
    let mut df = DataFrame::new(
        rows.len(),
        vec![
            Column::new("law".into(), rows.iter().map(|r| r.law.clone()).collect::<Vec<_>>()),
            Column::new("trials".into(), u(|r| r.trials)),
            Column::new("peak_mean_m".into(), f(|r| r.peak_mean_m)),
            Column::new("peak_median_m".into(), f(|r| r.peak_median_m)),
            Column::new("peak_p95_m".into(), f(|r| r.peak_p95_m)),
            Column::new("peak_p99_m".into(), f(|r| r.peak_p99_m)),
            Column::new("peak_max_m".into(), f(|r| r.peak_max_m)),
            Column::new("violations".into(), u(|r| r.violations)),
            Column::new("violation_rate".into(), f(|r| r.violation_rate)),
            Column::new("violation_rate_lo95".into(), f(|r| r.violation_rate_lo95)),
            Column::new("violation_rate_hi95".into(), f(|r| r.violation_rate_hi95)),
            Column::new("effort_u2_mean".into(), f(|r| r.effort_u2_mean)),
            Column::new("diverged".into(), u(|r| r.diverged)),
        ],
    )?;
    super::write_frame_atomic(path, &mut df)
}

/// The summary as an aligned text table (what `crosswind run` prints).
pub fn format_table(rows: &[LawSummary]) -> String {
    let mut t = Table::new(
        "Peak |d| (m), band violations (Clopper–Pearson 95 %), effort ∫u² dt (m²/s³)",
        &["law", "trials", "mean", "median", "p95", "p99", "max", "violation rate [95% CI]", "effort u²", "diverged"],
        1,
    );
    let m = |x: f64| format!("{x:.3}");
    for r in rows {
        t.push(vec![
            r.law.clone(),
            r.trials.to_string(),
            m(r.peak_mean_m),
            m(r.peak_median_m),
            m(r.peak_p95_m),
            m(r.peak_p99_m),
            m(r.peak_max_m),
            format!(
                "{:.2} % [{:.2}, {:.2}]",
                100.0 * r.violation_rate,
                100.0 * r.violation_rate_lo95,
                100.0 * r.violation_rate_hi95
            ),
            format!("{:.1}", r.effort_u2_mean),
            r.diverged.to_string(),
        ]);
    }
    t.plain()
}
