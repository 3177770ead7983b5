//! `summary.parquet`: the one summary of a result — one row per law, and
//! with `crosswind summarize --by` one more per (law, bin). `run`, `merge`
//! and `summarize` all compute it with [`LawSummary::compute`] and write it
//! with [`write_summary`], so the file has one schema whichever command wrote
//! it, and the same bytes for the same trials.
//!
//! **Memory.** `run` and `merge` summarise the written table without
//! holding it: per law, sums and counts in one pass, and the order
//! statistics by exact selection in at most three more
//! ([`crate::stats::selection`]; one pass in all up to 65 536 trials per
//! law). `summarize`, whose bins and paired comparisons need the rows
//! together, holds its laws' columns.
//!
//! **Byte-determinism.** Every statistic is a symmetric function of the
//! law's values — counts, maxima, exact order statistics (the values an
//! exact sort would put at those ranks), and means as exactly rounded sums
//! ([`crate::stats::ExactSum`]) over the count — so neither
//! the order in which polars delivers the rows, nor its thread count
//! (`POLARS_MAX_THREADS`, the machine's cores), nor `--threads`, nor sharding
//! can change a bit. polars only reads the columns; it reduces nothing.
//! (Like the trials table itself, the bytes assume the same `libm`: the
//! Clopper–Pearson bounds go through `ln` and `exp`.)
//!
//! **Diverged trials** (status `diverged`: a state became non-finite or |d|
//! passed `divergence_limit_m`, and the trial was stopped) stay in every
//! statistic. Their peak error is |d| where they were stopped — a lower bound
//! of what they would have reached — or +∞ when the state was no longer
//! finite; +∞ sorts above every number, so percentiles past the diverged
//! share are +∞ and the mean is +∞, never a silently finite number. A
//! diverged trial counts as a band violation even if it stopped before
//! spending a step outside the band. The `diverged` column counts them.
//!
//! **NaN** (which no summarised metric holds for a finished trial) makes the
//! means and percentiles of that metric NaN, as numpy's would be, rather
//! than being skipped.
//!
//! The same pass over the table computes the requirements' rows
//! ([`super::requirements`], written as `requirements.parquet`).
//!
//! Columns, in order: `law`, `trials`, `peak_mean_m`, `peak_median_m`,
//! `peak_p95_m`, `peak_p99_m`, `peak_max_m`, `violations`, `violation_rate`,
//! `violation_rate_lo95`, `violation_rate_hi95`, `effort_u2_mean`,
//! `diverged`, `by`, `bin_lo`, `bin_hi` (null for a row over all trials),
//! `peak_{median,p95,p99}_{lo95,hi95}_m` (95 % order-statistic interval, null
//! when n is too small for one), `wilks_95_95_m`, `wilks_order` (null below
//! 59 trials), `effort_u2_p95`, `saturated_fraction_mean`.

use super::requirements::{RequirementColumns, RequirementSummary, requirements_table};
use crate::stats::selection::{COLLECT_LIMIT, ColumnFacts, RankRecorder, Ranked, Selection, SortedColumn, quantile};
use crate::stats::{clopper_pearson, quantile_ci_ranks, wilks_upper_order};
use crate::table::Table;
use anyhow::{Context, Result, anyhow};
use polars::io::parquet::read::ParallelStrategy;
use polars::prelude::*;
use serde::Serialize;
use std::fs::File;
use std::path::Path;

/// Confidence of every interval in the summary.
pub const CONFIDENCE: f64 = 0.95;
/// Coverage and confidence of the Wilks bound.
pub const WILKS_GAMMA: f64 = 0.95;
pub const WILKS_BETA: f64 = 0.95;

/// The metric columns of `trials.parquet` a summary reads (with `law` and
/// `status`).
pub const SUMMARY_METRICS: [&str; 4] = ["peak_abs_error_m", "time_outside_band_s", "effort_u2", "saturated_fraction"];

/// A value with its 95 % interval (None when n is too small for one).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    pub lo95: Option<f64>,
    pub hi95: Option<f64>,
}

impl Estimate {
    /// A rate as the tables print it: `12.34 % [10.00, 15.00]`.
    pub fn percent_with_interval(&self) -> String {
        format!(
            "{:.2} % [{:.2}, {:.2}]",
            100.0 * self.value,
            100.0 * self.lo95.unwrap_or(f64::NAN),
            100.0 * self.hi95.unwrap_or(f64::NAN)
        )
    }
}

/// One row of `summary.parquet`: the statistics of one law over all its
/// trials (`by` None) or over one `--by` bin.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawSummary {
    pub law: String,
    /// The binned column, None for all trials.
    pub by: Option<String>,
    pub bin_lo: Option<f64>,
    pub bin_hi: Option<f64>,
    pub trials: u64,
    pub peak_mean_m: f64,
    pub peak_median_m: Estimate,
    pub peak_p95_m: Estimate,
    pub peak_p99_m: Estimate,
    pub peak_max_m: f64,
    /// One-sided 95/95 Wilks upper bound of peak error: the `wilks_order`-th
    /// largest value (None with fewer than 59 trials).
    pub wilks_95_95_m: Option<f64>,
    pub wilks_order: Option<u64>,
    /// Trials with any time outside the band, or diverged.
    pub violations: u64,
    /// violations / trials with its two-sided Clopper–Pearson 95 % interval.
    pub violation_rate: Estimate,
    pub effort_u2_mean: f64,
    pub effort_u2_p95: f64,
    /// Mean over trials of the fraction of steps that saturated.
    pub saturated_fraction_mean: f64,
    pub diverged: u64,
}

/// One law's values of the [`SUMMARY_METRICS`], in any row order (null read
/// as NaN), and whether each trial diverged.
#[derive(Debug, Clone, Copy)]
pub struct LawValues<'a> {
    pub peak_abs_error_m: &'a [f64],
    pub time_outside_band_s: &'a [f64],
    pub effort_u2: &'a [f64],
    pub saturated_fraction: &'a [f64],
    pub diverged: &'a [bool],
}

impl LawValues<'_> {
    /// A band violation: any time outside the band, or a diverged trial
    /// (which may have been stopped before its first step outside).
    pub fn violated(&self, i: usize) -> bool {
        self.time_outside_band_s[i] > 0.0 || self.diverged[i]
    }
}

/// A percentile with its order-statistic interval; NaN if the data hold one.
fn percentile(column: &dyn Ranked, p: f64) -> Estimate {
    if column.facts().has_nan() {
        return Estimate { value: f64::NAN, lo95: None, hi95: None };
    }
    let ci = quantile_ci_ranks(column.facts().n, p, CONFIDENCE);
    Estimate {
        value: quantile(column, p),
        lo95: ci.map(|r| column.at(r.lower_rank - 1)),
        hi95: ci.map(|r| column.at(r.upper_rank - 1)),
    }
}

/// What a law's summary row is computed from: its two ranked columns, and
/// sums and counts of the others.
pub struct LawColumnStats<'a> {
    pub peak_abs_error_m: &'a dyn Ranked,
    pub effort_u2: &'a dyn Ranked,
    pub saturated_fraction_mean: f64,
    pub violations: u64,
    pub diverged: u64,
}

impl LawSummary {
    /// The statistics of `law` over the rows `idx` of `v` (every row when
    /// None). Depends only on the multiset of those rows (see the module doc).
    pub fn compute(law: &str, v: &LawValues, idx: Option<&[usize]>) -> Self {
        let pick = |column: &[f64]| -> SortedColumn {
            match idx {
                Some(i) => SortedColumn::new(i.iter().map(|&k| column[k])),
                None => SortedColumn::new(column.iter().copied()),
            }
        };
        let count = |keep: &dyn Fn(usize) -> bool| match idx {
            Some(i) => i.iter().filter(|&&k| keep(k)).count() as u64,
            None => (0..v.diverged.len()).filter(|&k| keep(k)).count() as u64,
        };
        let mut saturated = ColumnFacts::default();
        match idx {
            Some(i) => i.iter().for_each(|&k| saturated.push(v.saturated_fraction[k])),
            None => v.saturated_fraction.iter().for_each(|&x| saturated.push(x)),
        }
        let (peak, effort) = (pick(v.peak_abs_error_m), pick(v.effort_u2));
        Self::from_columns(
            law,
            &LawColumnStats {
                peak_abs_error_m: &peak,
                effort_u2: &effort,
                saturated_fraction_mean: saturated.mean(),
                violations: count(&|k| v.violated(k)),
                diverged: count(&|k| v.diverged[k]),
            },
        )
    }

    /// The statistics of `law` from its columns, held or streamed: the one
    /// definition of a summary row.
    pub fn from_columns(law: &str, c: &LawColumnStats) -> Self {
        let (peak, effort) = (c.peak_abs_error_m, c.effort_u2);
        let n = peak.facts().n;
        let (lo, hi) = clopper_pearson(c.violations, n, 1.0 - CONFIDENCE);
        let nan_aware = |s: &dyn Ranked, x: f64| if s.facts().has_nan() { f64::NAN } else { x };
        let wilks_order = wilks_upper_order(n, WILKS_GAMMA, WILKS_BETA);
        LawSummary {
            law: law.to_string(),
            by: None,
            bin_lo: None,
            bin_hi: None,
            trials: n,
            peak_mean_m: peak.facts().mean(),
            peak_median_m: percentile(peak, 0.5),
            peak_p95_m: percentile(peak, 0.95),
            peak_p99_m: percentile(peak, 0.99),
            peak_max_m: if n == 0 { f64::NAN } else { nan_aware(peak, peak.at(n - 1)) },
            wilks_95_95_m: wilks_order.map(|m| nan_aware(peak, peak.at(n - m))),
            wilks_order,
            violations: c.violations,
            violation_rate: Estimate {
                value: if n == 0 { f64::NAN } else { c.violations as f64 / n as f64 },
                lo95: Some(lo),
                hi95: Some(hi),
            },
            effort_u2_mean: effort.facts().mean(),
            effort_u2_p95: nan_aware(effort, quantile(effort, 0.95)),
            saturated_fraction_mean: c.saturated_fraction_mean,
            diverged: c.diverged,
        }
    }
}

/// One law's summary, streamed from the trials table: the ranked columns
/// are [`Selection`]s, the others sums and counts, so memory does not grow
/// with the number of trials (see [`crate::stats::selection`]).
#[derive(Debug)]
struct LawStream {
    peak: Selection,
    effort: Selection,
    saturated: ColumnFacts,
    violations: u64,
    diverged: u64,
    /// Per requirement (campaign order): the margins and the verdicts' count.
    margins: Vec<Selection>,
    satisfied: Vec<u64>,
}

impl LawStream {
    /// `limit`: the values a selection keeps or collects at a time
    /// ([`Selection::with_limit`]).
    fn new(requirements: usize, limit: usize) -> Self {
        Self {
            peak: Selection::with_limit(limit),
            effort: Selection::with_limit(limit),
            saturated: ColumnFacts::default(),
            violations: 0,
            diverged: 0,
            margins: (0..requirements).map(|_| Selection::with_limit(limit)).collect(),
            satisfied: vec![0; requirements],
        }
    }

    fn law_stats(&self) -> LawColumnStats<'_> {
        LawColumnStats {
            peak_abs_error_m: &self.peak,
            effort_u2: &self.effort,
            saturated_fraction_mean: self.saturated.mean(),
            violations: self.violations,
            diverged: self.diverged,
        }
    }

    /// Ends the first pass: runs the statistics on [`RankRecorder`]s to
    /// learn which ranks each selection must find.
    fn plan(&mut self, law: &str, requirements: &[RequirementColumns]) {
        let (peak, effort) = (RankRecorder::new(self.peak.facts()), RankRecorder::new(self.effort.facts()));
        LawSummary::from_columns(
            law,
            &LawColumnStats { peak_abs_error_m: &peak, effort_u2: &effort, ..self.law_stats() },
        );
        let (peak, effort) = (peak.ranks(), effort.ranks());
        self.peak.plan(&peak);
        self.effort.plan(&effort);
        for (k, r) in requirements.iter().enumerate() {
            let margin = RankRecorder::new(self.margins[k].facts());
            RequirementSummary::from_margins(law, r, &margin, self.satisfied[k]);
            let ranks = margin.ranks();
            self.margins[k].plan(&ranks);
        }
    }
}

/// Reads the columns `wanted` of `law`'s rows, one row group at a time (only
/// those columns and `law` are decoded), and hands each group's frame with
/// the mask of the law's rows to `each`.
fn for_each_row_group(
    trials_parquet: &Path,
    meta: &FileMetadataRef,
    law: &str,
    wanted: &[String],
    mut each: impl FnMut(&DataFrame, &[bool]) -> Result<()>,
) -> Result<()> {
    let what = || format!("reading {}", trials_parquet.display());
    let mut columns = vec!["law".to_string()];
    columns.extend(wanted.iter().filter(|c| *c != "law").cloned());
    let mut offset = 0usize;
    for group in &meta.row_groups {
        let rows = group.num_rows();
        let mut reader = ParquetReader::new(File::open(trials_parquet).with_context(what)?)
            .with_columns(Some(columns.clone()))
            .with_slice(Some((offset, rows)))
            .read_parallel(ParallelStrategy::Auto);
        reader.set_metadata(meta.clone());
        let df = reader.finish().map_err(|e| anyhow!("{}: {e}", what()))?;
        offset += rows;
        let keep: Vec<bool> = df.column("law")?.str()?.iter().map(|l| l == Some(law)).collect();
        each(&df, &keep)?;
    }
    Ok(())
}

/// The law's rows of a float column (null read as NaN).
fn law_floats(df: &DataFrame, name: &str, keep: &[bool], mut each: impl FnMut(f64)) -> Result<()> {
    let c = df.column(name)?.cast(&DataType::Float64)?;
    c.f64()?.iter().zip(keep).filter(|(_, k)| **k).for_each(|(v, _)| each(v.unwrap_or(f64::NAN)));
    Ok(())
}

/// One law's summary and requirement rows, in as many passes over the table
/// as its selections need (one when the law has at most
/// [`crate::stats::selection::COLLECT_LIMIT`] trials, at most four).
fn summarize_law(
    trials_parquet: &Path,
    meta: &FileMetadataRef,
    law: &str,
    requirements: &[RequirementColumns],
    limit: usize,
) -> Result<(LawSummary, Vec<RequirementSummary>)> {
    let mut s = LawStream::new(requirements.len(), limit);
    let mut wanted: Vec<String> = vec!["status".into()];
    wanted.extend(SUMMARY_METRICS.map(String::from));
    for r in requirements {
        wanted.extend([r.margin.clone(), r.ok.clone()]);
    }
    let [peak, outside, effort, saturated] = SUMMARY_METRICS;
    for_each_row_group(trials_parquet, meta, law, &wanted, |df, keep| {
        law_floats(df, peak, keep, |x| s.peak.push(x))?;
        law_floats(df, effort, keep, |x| s.effort.push(x))?;
        law_floats(df, saturated, keep, |x| s.saturated.push(x))?;
        let status = df.column("status")?.str()?;
        let outside = df.column(outside)?.cast(&DataType::Float64)?;
        let rows = outside.f64()?.iter().zip(status.iter()).zip(keep).filter(|(_, k)| **k);
        for ((t, status), _) in rows {
            let diverged = status == Some("diverged");
            s.diverged += u64::from(diverged);
            s.violations += u64::from(t.unwrap_or(f64::NAN) > 0.0 || diverged);
        }
        for (k, r) in requirements.iter().enumerate() {
            law_floats(df, &r.margin, keep, |x| s.margins[k].push(x))?;
            let ok = df.column(&r.ok)?.bool()?.iter().zip(keep).filter(|(v, k)| **k && *v == Some(true));
            s.satisfied[k] += ok.count() as u64;
        }
        Ok(())
    })?;
    s.plan(law, requirements);
    loop {
        // The ranked columns whose selections need another pass, by name.
        let mut pending: Vec<(&str, &mut Selection)> = [(peak, &mut s.peak), (effort, &mut s.effort)]
            .into_iter()
            .chain(requirements.iter().map(|r| r.margin.as_str()).zip(&mut s.margins))
            .filter(|(_, sel)| sel.needs_pass())
            .collect();
        if pending.is_empty() {
            break;
        }
        let wanted: Vec<String> = pending.iter().map(|(name, _)| name.to_string()).collect();
        for_each_row_group(trials_parquet, meta, law, &wanted, |df, keep| {
            for (name, sel) in pending.iter_mut() {
                law_floats(df, name, keep, |x| sel.push(x))?;
            }
            Ok(())
        })?;
        pending.into_iter().for_each(|(_, sel)| sel.end_pass());
    }
    let summary = LawSummary::from_columns(law, &s.law_stats());
    let reqs = requirements
        .iter()
        .enumerate()
        .map(|(k, r)| RequirementSummary::from_margins(law, r, &s.margins[k], s.satisfied[k]))
        .collect();
    Ok((summary, reqs))
}

/// What `run` and `merge` write beside the trials: `summary.parquet`'s rows
/// and `requirements.parquet`'s.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ResultSummary {
    pub laws: Vec<LawSummary>,
    pub requirements: Vec<RequirementSummary>,
}

/// Computes the per-law summary and the per-(law, requirement) rows of a
/// trials table, in `law_order` and the order of `requirements`, one law at
/// a time. Memory does not grow with the number of trials: the percentiles
/// are found by exact selection in passes over the written table
/// ([`crate::stats::selection`]), and the rows are read one row group at a
/// time.
pub fn summarize(
    trials_parquet: &Path,
    law_order: &[String],
    requirements: &[RequirementColumns],
) -> Result<ResultSummary> {
    summarize_with_limit(trials_parquet, law_order, requirements, COLLECT_LIMIT)
}

/// [`summarize`] with selections that keep at most `limit` values (the
/// tests reach the later passes on small tables).
fn summarize_with_limit(
    trials_parquet: &Path,
    law_order: &[String],
    requirements: &[RequirementColumns],
    limit: usize,
) -> Result<ResultSummary> {
    let file = File::open(trials_parquet).with_context(|| format!("opening {}", trials_parquet.display()))?;
    let meta = ParquetReader::new(file)
        .get_metadata()
        .map_err(|e| anyhow!("reading {}: {e}", trials_parquet.display()))?
        .clone();
    let mut out = ResultSummary {
        laws: Vec::with_capacity(law_order.len()),
        requirements: Vec::with_capacity(law_order.len() * requirements.len()),
    };
    let mut seen = 0usize;
    for law in law_order {
        let (summary, reqs) = summarize_law(trials_parquet, &meta, law, requirements, limit)?;
        seen += summary.trials as usize;
        out.laws.push(summary);
        out.requirements.extend(reqs);
    }
    if meta.num_rows != seen {
        return Err(anyhow!(
            "summarising {}: {} rows belong to none of the laws {}",
            trials_parquet.display(),
            meta.num_rows.saturating_sub(seen),
            law_order.join(", ")
        ));
    }
    Ok(out)
}

/// Writes the summary rows as `summary.parquet` (atomically): the one
/// writer, for `run`, `merge` and `summarize`.
pub fn write_summary(path: &Path, rows: &[LawSummary]) -> Result<()> {
    let f = |h: &dyn Fn(&LawSummary) -> f64| rows.iter().map(h).collect::<Vec<f64>>();
    let o = |h: &dyn Fn(&LawSummary) -> Option<f64>| rows.iter().map(h).collect::<Vec<Option<f64>>>();
    let u = |h: &dyn Fn(&LawSummary) -> u64| rows.iter().map(h).collect::<Vec<u64>>();
    let mut df = DataFrame::new(
        rows.len(),
        vec![
            Column::new("law".into(), rows.iter().map(|r| r.law.clone()).collect::<Vec<_>>()),
            Column::new("trials".into(), u(&|r| r.trials)),
            Column::new("peak_mean_m".into(), f(&|r| r.peak_mean_m)),
            Column::new("peak_median_m".into(), f(&|r| r.peak_median_m.value)),
            Column::new("peak_p95_m".into(), f(&|r| r.peak_p95_m.value)),
            Column::new("peak_p99_m".into(), f(&|r| r.peak_p99_m.value)),
            Column::new("peak_max_m".into(), f(&|r| r.peak_max_m)),
            Column::new("violations".into(), u(&|r| r.violations)),
            Column::new("violation_rate".into(), f(&|r| r.violation_rate.value)),
            Column::new("violation_rate_lo95".into(), f(&|r| r.violation_rate.lo95.unwrap_or(f64::NAN))),
            Column::new("violation_rate_hi95".into(), f(&|r| r.violation_rate.hi95.unwrap_or(f64::NAN))),
            Column::new("effort_u2_mean".into(), f(&|r| r.effort_u2_mean)),
            Column::new("diverged".into(), u(&|r| r.diverged)),
            Column::new("by".into(), rows.iter().map(|r| r.by.clone()).collect::<Vec<Option<String>>>()),
            Column::new("bin_lo".into(), o(&|r| r.bin_lo)),
            Column::new("bin_hi".into(), o(&|r| r.bin_hi)),
            Column::new("peak_median_lo95_m".into(), o(&|r| r.peak_median_m.lo95)),
            Column::new("peak_median_hi95_m".into(), o(&|r| r.peak_median_m.hi95)),
            Column::new("peak_p95_lo95_m".into(), o(&|r| r.peak_p95_m.lo95)),
            Column::new("peak_p95_hi95_m".into(), o(&|r| r.peak_p95_m.hi95)),
            Column::new("peak_p99_lo95_m".into(), o(&|r| r.peak_p99_m.lo95)),
            Column::new("peak_p99_hi95_m".into(), o(&|r| r.peak_p99_m.hi95)),
            Column::new("wilks_95_95_m".into(), o(&|r| r.wilks_95_95_m)),
            Column::new("wilks_order".into(), rows.iter().map(|r| r.wilks_order).collect::<Vec<Option<u64>>>()),
            Column::new("effort_u2_p95".into(), f(&|r| r.effort_u2_p95)),
            Column::new("saturated_fraction_mean".into(), f(&|r| r.saturated_fraction_mean)),
        ],
    )?;
    super::write_frame_atomic(path, &mut df)
}

/// The summary as aligned text tables (what `crosswind run` and `merge`
/// print): the laws' table, then the requirements' (the same table as
/// `crosswind summarize` prints, which adds the laws' intervals).
pub fn format_tables(s: &ResultSummary) -> String {
    let mut out = format_table(&s.laws);
    if !s.requirements.is_empty() {
        out.push('\n');
        out.push_str(&requirements_table(&s.requirements, &|_| "all".into()).plain());
    }
    out
}

/// The laws' summary as an aligned text table.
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
            m(r.peak_median_m.value),
            m(r.peak_p95_m.value),
            m(r.peak_p99_m.value),
            m(r.peak_max_m),
            r.violation_rate.percent_with_interval(),
            format!("{:.1}", r.effort_u2_mean),
            r.diverged.to_string(),
        ]);
    }
    t.plain()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values<'a>(peak: &'a [f64], outside: &'a [f64], effort: &'a [f64], diverged: &'a [bool]) -> LawValues<'a> {
        LawValues {
            peak_abs_error_m: peak,
            time_outside_band_s: outside,
            effort_u2: effort,
            saturated_fraction: effort,
            diverged,
        }
    }

    #[test]
    fn a_row_depends_only_on_the_multiset_of_its_trials() {
        let peak: Vec<f64> = (0..97).map(|i| ((i * 31) % 97) as f64 * 0.1 + 1e-3 * (i as f64).sin()).collect();
        let outside: Vec<f64> = (0..97).map(|i| if i % 7 == 0 { 0.5 } else { 0.0 }).collect();
        let effort: Vec<f64> = (0..97).map(|i| 1e6 * (i as f64).cos().powi(2) + 1e-9 * i as f64).collect();
        let diverged: Vec<bool> = (0..97).map(|i| i == 40).collect();
        let all = LawSummary::compute("x", &values(&peak, &outside, &effort, &diverged), None);
        // The same trials in reverse order, picked by index: identical bits.
        let reversed: Vec<usize> = (0..97).rev().collect();
        let picked = LawSummary::compute("x", &values(&peak, &outside, &effort, &diverged), Some(&reversed));
        assert_eq!(format!("{all:?}"), format!("{picked:?}"));
        // 14 trials outside the band, and trial 40 diverged without leaving it.
        assert_eq!((all.violations, all.diverged, all.trials), (15, 1, 97));
    }

    /// A trials table in row groups of 500 rows: two laws interleaved, a
    /// requirement, and columns that make the selection narrow every digit
    /// (equal values, values a few ulps apart, ±∞, NaN in one law only).
    fn write_table(path: &Path, rows: usize) -> RequirementColumns {
        let law: Vec<&str> = (0..rows).map(|i| if i % 2 == 0 { "a" } else { "b" }).collect();
        let peak: Vec<f64> = (0..rows)
            .map(|i| match i % 5 {
                0 => 7.0,
                1 => 7.0 + ((i * 7919) % 1000) as f64 * 1e-15,
                2 if i % 2 == 1 && i % 7 == 0 => f64::INFINITY,
                _ => ((i as f64) * 0.618_034).fract() * 30.0,
            })
            .collect();
        let outside: Vec<f64> = (0..rows).map(|i| if i % 11 == 0 { 0.25 } else { 0.0 }).collect();
        let effort: Vec<Option<f64>> =
            (0..rows).map(|i| if i == 1 { None } else { Some(1e6 * (i as f64).cos().powi(2)) }).collect();
        let saturated: Vec<f64> = (0..rows).map(|i| (i % 13) as f64 / 13.0).collect();
        let status: Vec<&str> = (0..rows).map(|i| if i % 97 == 3 { "diverged" } else { "completed" }).collect();
        let margin: Vec<f64> = (0..rows)
            .map(|i| match i % 4 {
                0 => f64::NEG_INFINITY,
                1 => 0.5,
                _ => 4.0 - peak[i].min(9.0),
            })
            .collect();
        let ok: Vec<bool> = margin.iter().map(|&m| m > 0.0).collect();
        let mut df = DataFrame::new(
            rows,
            vec![
                Column::new("law".into(), law),
                Column::new("status".into(), status),
                Column::new("peak_abs_error_m".into(), peak),
                Column::new("time_outside_band_s".into(), outside),
                Column::new("effort_u2".into(), effort),
                Column::new("saturated_fraction".into(), saturated),
                Column::new("req_hold_margin_m".into(), margin),
                Column::new("req_hold_ok".into(), ok),
            ],
        )
        .unwrap();
        ParquetWriter::new(File::create(path).unwrap()).with_row_group_size(Some(500)).finish(&mut df).unwrap();
        RequirementColumns {
            name: "hold".into(),
            spec: "always (abs(d) <= band)".into(),
            margin: "req_hold_margin_m".into(),
            ok: "req_hold_ok".into(),
            unit: Some("m".into()),
        }
    }

    #[test]
    fn the_streamed_summary_is_the_in_memory_one_to_the_bit() {
        let dir = std::env::temp_dir().join(format!("crosswind-summary-stream-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trials.parquet");
        let req = write_table(&path, 6_001);
        let table = ParquetReader::new(File::open(&path).unwrap()).finish().unwrap();
        let laws = ["a".to_string(), "b".to_string()];
        let column = |df: &DataFrame, name: &str| -> Vec<f64> {
            let c = df.column(name).unwrap().cast(&DataType::Float64).unwrap();
            c.f64().unwrap().iter().map(|v| v.unwrap_or(f64::NAN)).collect()
        };
        // The reference: each law's whole columns in memory, sorted.
        let mut want = ResultSummary::default();
        for law in &laws {
            let df = table.clone().lazy().filter(col("law").eq(lit(law.as_str()))).collect().unwrap();
            let [peak, outside, effort, saturated] = SUMMARY_METRICS.map(|m| column(&df, m));
            let diverged: Vec<bool> =
                df.column("status").unwrap().str().unwrap().iter().map(|s| s == Some("diverged")).collect();
            let v = LawValues {
                peak_abs_error_m: &peak,
                time_outside_band_s: &outside,
                effort_u2: &effort,
                saturated_fraction: &saturated,
                diverged: &diverged,
            };
            want.laws.push(LawSummary::compute(law, &v, None));
            let ok: Vec<bool> =
                df.column("req_hold_ok").unwrap().bool().unwrap().iter().map(|o| o == Some(true)).collect();
            want.requirements.push(RequirementSummary::compute(law, &req, &column(&df, &req.margin), &ok, None));
        }
        assert!(want.laws[1].peak_p99_m.value.is_infinite() && want.laws[1].effort_u2_mean.is_nan());
        // Streamed with every limit from "one pass" down to "every digit".
        for limit in [COLLECT_LIMIT, 1_000, 50, 1] {
            let got = summarize_with_limit(&path, &laws, std::slice::from_ref(&req), limit).unwrap();
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "limit {limit}");
        }
        // A row of a law not named is an error, not a silently short summary.
        let err = summarize(&path, &laws[..1], &[]).unwrap_err().to_string();
        assert!(err.contains("3000 rows belong to none of the laws a"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn infinite_and_nan_values_are_not_hidden() {
        let peak = [1.0, 2.0, 3.0, f64::INFINITY];
        let effort = [1.0, f64::NAN, 3.0, 4.0];
        let s = LawSummary::compute("x", &values(&peak, &[0.0; 4], &effort, &[false, false, false, true]), None);
        // +∞ (a non-finite diverged trial) is the largest value, not a NaN.
        assert_eq!((s.peak_max_m, s.peak_mean_m, s.peak_p99_m.value), (f64::INFINITY, f64::INFINITY, f64::INFINITY));
        assert_eq!(s.peak_median_m.value, 2.5);
        // A NaN makes its metric's mean and percentile NaN, as in numpy.
        assert!(s.effort_u2_mean.is_nan() && s.effort_u2_p95.is_nan() && s.saturated_fraction_mean.is_nan());
        assert_eq!(s.violations, 1, "the diverged trial");
        // An empty group: no statistics, and an honest [0, 1] interval.
        let e = LawSummary::compute("x", &values(&peak, &[0.0; 4], &effort, &[false; 4]), Some(&[]));
        assert_eq!(e.trials, 0);
        assert!(e.peak_mean_m.is_nan() && e.peak_max_m.is_nan() && e.violation_rate.value.is_nan());
        assert_eq!((e.violation_rate.lo95, e.violation_rate.hi95), (Some(0.0), Some(1.0)));
    }
}
