//! `requirements.parquet`: per law and requirement (and with `crosswind
//! summarize --by`, per bin), the satisfaction rate of the requirement and
//! the distribution of its margin. `run`, `merge` and `summarize` compute it
//! with [`RequirementSummary::compute`] and write it with
//! [`write_requirements`], beside `summary.parquet`.
//!
//! A trial satisfies a requirement iff its margin ρ(φ, 0) > 0 (the
//! `req_<name>_ok` column, `crosswind_sim::requirement::satisfied`). Per
//! (law, requirement) the table holds:
//!
//! - the satisfaction rate with its two-sided 95 % Clopper–Pearson interval
//!   (Clopper & Pearson 1934; [`clopper_pearson`]);
//! - the margin's mean (an exactly rounded sum over the count), minimum,
//!   1st and 5th percentiles and median (Hyndman & Fan 1996 definition 7,
//!   numpy's linear interpolation), in the requirement's unit;
//! - the one-sided lower 95/95 Wilks bound of the margin: the
//!   `margin_wilks_order`-th smallest margin, below which at most 5 % of the
//!   population's margins lie, with 95 % confidence (Wilks 1941;
//!   [`wilks_lower_order`]: the minimum from 59 trials, the 2nd smallest from
//!   93, the 3rd from 124…); null below 59 trials.
//!
//! **Byte-determinism** as in [`super::summary`]: counts, exact order statistics and
//! exact sums only, so the bytes follow the multiset of (margin, verdict)
//! pairs, never the row order, polars' threads or sharding.
//!
//! **Infinite margins.** A window holding no sample gives ±∞ (an `always`
//! over an empty window is +∞, an `eventually` or `until` −∞: e.g. a trial
//! that diverged and stopped before `always[10, end]` opens), and a NaN
//! signal gives −∞ before any `not`. They are counted (`margin_neg_inf`,
//! `margin_pos_inf`) and stay in every statistic as the extremes of the
//! total order: the minimum and percentiles can be −∞ (+∞), the mean is −∞
//! or +∞ when only one sign occurs, and NaN — undefined, said so by the
//! counts and printed as "undefined" — when both do. A NaN margin (which the
//! monitors do not produce) makes the mean, minimum, percentiles and Wilks
//! bound NaN, as in [`super::summary`], and is counted in `margin_nan`.
//!
//! Columns, in order: `law`, `requirement`, `margin_column` (its column in
//! `trials.parquet`), `unit` (the margin's unit suffix: `m`, `s`, `mps`,
//! `mps2`, `deg`; null for a unitless margin), `trials`, `satisfied`,
//! `satisfaction_rate`, `satisfaction_rate_lo95`, `satisfaction_rate_hi95`,
//! `margin_mean`, `margin_min`, `margin_p1`, `margin_p5`, `margin_median`,
//! `margin_wilks_95_95_lower`, `margin_wilks_order` (both null below 59
//! trials), `margin_neg_inf`, `margin_pos_inf`, `margin_nan`, `by`,
//! `bin_lo`, `bin_hi` (null for a row over all trials). Rows: every law in
//! campaign order, each with its requirements in campaign order; then, per
//! `--by` column, per law, per bin, each requirement.

use super::summary::{CONFIDENCE, Estimate, WILKS_BETA, WILKS_GAMMA};
use crate::output::trials::requirement_column_names;
use crate::spec::Campaign;
use crate::stats::selection::{Ranked, SortedColumn, quantile};
use crate::stats::{clopper_pearson, wilks_lower_order};
use crate::table::Table;
use anyhow::Result;
use polars::prelude::*;
use serde::Serialize;
use std::path::Path;

/// Where one requirement of a campaign lives in `trials.parquet`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct RequirementColumns {
    pub name: String,
    /// The formula as written in the campaign file.
    pub spec: String,
    /// `req_<name>_margin[_<unit>]` (f64).
    pub margin: String,
    /// `req_<name>_ok` (bool).
    pub ok: String,
    /// The margin's unit suffix (`m`, `s`, …); None for a unitless margin.
    pub unit: Option<String>,
}

/// The requirements of `campaign` (the implicit band one when it names
/// none), in campaign order, with their column names.
pub fn requirement_columns(campaign: &Campaign) -> Vec<RequirementColumns> {
    campaign
        .requirements
        .iter()
        .map(|r| {
            let (margin, ok) = requirement_column_names(&r.name, &r.formula);
            let unit = r.formula.unit().map(|u| u.suffix()).filter(|s| !s.is_empty()).map(String::from);
            RequirementColumns { name: r.name.clone(), spec: r.spec.clone(), margin, ok, unit }
        })
        .collect()
}

/// One row of `requirements.parquet`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RequirementSummary {
    pub law: String,
    pub requirement: String,
    pub margin_column: String,
    pub unit: Option<String>,
    /// The binned column, None for all trials.
    pub by: Option<String>,
    pub bin_lo: Option<f64>,
    pub bin_hi: Option<f64>,
    pub trials: u64,
    /// Trials with `req_<name>_ok` true (margin > 0).
    pub satisfied: u64,
    /// satisfied / trials with its two-sided Clopper–Pearson 95 % interval.
    pub satisfaction_rate: Estimate,
    pub margin_mean: f64,
    pub margin_min: f64,
    pub margin_p1: f64,
    pub margin_p5: f64,
    pub margin_median: f64,
    /// One-sided lower 95/95 Wilks bound: the `margin_wilks_order`-th
    /// smallest margin (None below 59 trials).
    pub margin_wilks_95_95_lower: Option<f64>,
    pub margin_wilks_order: Option<u64>,
    pub margin_neg_inf: u64,
    pub margin_pos_inf: u64,
    pub margin_nan: u64,
}

impl RequirementSummary {
    /// The statistics of requirement `req` for `law` over the rows `idx` of
    /// its `margin` and `ok` columns (every row when None). Depends only on
    /// the multiset of those rows' (margin, verdict) pairs.
    pub fn compute(law: &str, req: &RequirementColumns, margin: &[f64], ok: &[bool], idx: Option<&[usize]>) -> Self {
        let (m, satisfied) = match idx {
            Some(i) => (SortedColumn::new(i.iter().map(|&k| margin[k])), i.iter().filter(|&&k| ok[k]).count() as u64),
            None => (SortedColumn::new(margin.iter().copied()), ok.iter().filter(|&&o| o).count() as u64),
        };
        Self::from_margins(law, req, &m, satisfied)
    }

    /// The statistics of requirement `req` for `law` from its margins, held
    /// or streamed, and the count of trials that satisfied it: the one
    /// definition of a requirement row.
    pub fn from_margins(law: &str, req: &RequirementColumns, m: &dyn Ranked, satisfied: u64) -> Self {
        let facts = m.facts();
        let n = facts.n;
        let (lo, hi) = clopper_pearson(satisfied, n, 1.0 - CONFIDENCE);
        let nan_aware = |x: f64| if facts.has_nan() { f64::NAN } else { x };
        let pct = |p: f64| nan_aware(quantile(m, p));
        let order = wilks_lower_order(n, WILKS_GAMMA, WILKS_BETA);
        RequirementSummary {
            law: law.to_string(),
            requirement: req.name.clone(),
            margin_column: req.margin.clone(),
            unit: req.unit.clone(),
            by: None,
            bin_lo: None,
            bin_hi: None,
            trials: n,
            satisfied,
            satisfaction_rate: Estimate {
                value: if n == 0 { f64::NAN } else { satisfied as f64 / n as f64 },
                lo95: Some(lo),
                hi95: Some(hi),
            },
            margin_mean: facts.mean(),
            margin_min: if n == 0 { f64::NAN } else { nan_aware(m.at(0)) },
            margin_p1: pct(0.01),
            margin_p5: pct(0.05),
            margin_median: pct(0.5),
            margin_wilks_95_95_lower: order.map(|k| nan_aware(m.at(k - 1))),
            margin_wilks_order: order,
            margin_neg_inf: facts.neg_inf,
            margin_pos_inf: facts.pos_inf,
            margin_nan: facts.nan,
        }
    }

    /// Trials that violate the requirement (`req_<name>_ok` false).
    pub fn violations(&self) -> u64 {
        self.trials - self.satisfied
    }

    /// violations / trials with its own two-sided Clopper–Pearson 95 %
    /// interval (computed for the violations, not mirrored from the
    /// satisfaction rate's, so that it is the same number as a band
    /// violation rate of the same counts).
    pub fn violation_rate(&self) -> Estimate {
        let (k, n) = (self.violations(), self.trials);
        let (lo, hi) = clopper_pearson(k, n, 1.0 - CONFIDENCE);
        Estimate { value: if n == 0 { f64::NAN } else { k as f64 / n as f64 }, lo95: Some(lo), hi95: Some(hi) }
    }

    /// The mean when it is defined; None when the margins hold both −∞ and
    /// +∞ (the IEEE mean would be NaN).
    pub fn defined_mean(&self) -> Option<f64> {
        (self.margin_neg_inf == 0 || self.margin_pos_inf == 0).then_some(self.margin_mean)
    }

    /// "hold (m)": the requirement with its margin's unit.
    pub fn label(&self) -> String {
        match &self.unit {
            Some(u) => format!("{} ({u})", self.requirement),
            None => self.requirement.clone(),
        }
    }
}

/// Writes the requirement rows as `requirements.parquet` (atomically): the
/// one writer, for `run`, `merge` and `summarize`.
pub fn write_requirements(path: &Path, rows: &[RequirementSummary]) -> Result<()> {
    let f = |h: &dyn Fn(&RequirementSummary) -> f64| rows.iter().map(h).collect::<Vec<f64>>();
    let o = |h: &dyn Fn(&RequirementSummary) -> Option<f64>| rows.iter().map(h).collect::<Vec<Option<f64>>>();
    let u = |h: &dyn Fn(&RequirementSummary) -> u64| rows.iter().map(h).collect::<Vec<u64>>();
    let s = |h: &dyn Fn(&RequirementSummary) -> Option<String>| rows.iter().map(h).collect::<Vec<Option<String>>>();
    let mut df = DataFrame::new(
        rows.len(),
        vec![
            Column::new("law".into(), rows.iter().map(|r| r.law.clone()).collect::<Vec<_>>()),
            Column::new("requirement".into(), rows.iter().map(|r| r.requirement.clone()).collect::<Vec<_>>()),
            Column::new("margin_column".into(), rows.iter().map(|r| r.margin_column.clone()).collect::<Vec<_>>()),
            Column::new("unit".into(), s(&|r| r.unit.clone())),
            Column::new("trials".into(), u(&|r| r.trials)),
            Column::new("satisfied".into(), u(&|r| r.satisfied)),
            Column::new("satisfaction_rate".into(), f(&|r| r.satisfaction_rate.value)),
            Column::new("satisfaction_rate_lo95".into(), f(&|r| r.satisfaction_rate.lo95.unwrap_or(f64::NAN))),
            Column::new("satisfaction_rate_hi95".into(), f(&|r| r.satisfaction_rate.hi95.unwrap_or(f64::NAN))),
            Column::new("margin_mean".into(), f(&|r| r.margin_mean)),
            Column::new("margin_min".into(), f(&|r| r.margin_min)),
            Column::new("margin_p1".into(), f(&|r| r.margin_p1)),
            Column::new("margin_p5".into(), f(&|r| r.margin_p5)),
            Column::new("margin_median".into(), f(&|r| r.margin_median)),
            Column::new("margin_wilks_95_95_lower".into(), o(&|r| r.margin_wilks_95_95_lower)),
            Column::new(
                "margin_wilks_order".into(),
                rows.iter().map(|r| r.margin_wilks_order).collect::<Vec<Option<u64>>>(),
            ),
            Column::new("margin_neg_inf".into(), u(&|r| r.margin_neg_inf)),
            Column::new("margin_pos_inf".into(), u(&|r| r.margin_pos_inf)),
            Column::new("margin_nan".into(), u(&|r| r.margin_nan)),
            Column::new("by".into(), s(&|r| r.by.clone())),
            Column::new("bin_lo".into(), o(&|r| r.bin_lo)),
            Column::new("bin_hi".into(), o(&|r| r.bin_hi)),
        ],
    )?;
    super::write_frame_atomic(path, &mut df)
}

/// A margin for a table cell: three decimals, and infinities as `-inf` /
/// `+inf` (a NaN as `NaN`).
pub fn format_margin(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "+inf".into() } else { "-inf".into() }
    } else {
        format!("{x:.3}")
    }
}

/// The requirement rows as one table (what `run`, `merge` and `summarize`
/// print, and `report` embeds). `group` names a row's bin ("all" for a row
/// over all trials).
pub fn requirements_table(rows: &[RequirementSummary], group: &dyn Fn(&RequirementSummary) -> String) -> Table {
    let mut t = Table::new(
        "Requirements: satisfaction rate (margin > 0; Clopper–Pearson 95 %), margin in the requirement's unit \
         (Wilks: one-sided 95/95 lower bound, #k-th smallest)",
        &[
            "law",
            "requirement",
            "group",
            "trials",
            "satisfied",
            "rate [95% CI]",
            "mean",
            "min",
            "p1",
            "p5",
            "median",
            "Wilks 95/95 lower",
            "-inf/+inf",
        ],
        3,
    );
    for r in rows {
        let s = &r.satisfaction_rate;
        let wilks = match (r.margin_wilks_95_95_lower, r.margin_wilks_order) {
            (Some(v), Some(k)) => format!("{} (#{k})", format_margin(v)),
            _ => "n < 59".to_string(),
        };
        t.push(vec![
            r.law.clone(),
            r.label(),
            group(r),
            r.trials.to_string(),
            r.satisfied.to_string(),
            s.percent_with_interval(),
            r.defined_mean().map(format_margin).unwrap_or_else(|| "undefined".into()),
            format_margin(r.margin_min),
            format_margin(r.margin_p1),
            format_margin(r.margin_p5),
            format_margin(r.margin_median),
            wilks,
            format!("{}/{}", r.margin_neg_inf, r.margin_pos_inf),
        ]);
    }
    t
}

/// Notes on what the table cannot say plainly: infinite margins (how many,
/// and what they do to the mean), NaN margins, and rows too small for the
/// Wilks bound. `group` names a row's bin ("" for a row over all trials).
pub fn notes(rows: &[RequirementSummary], group: &dyn Fn(&RequirementSummary) -> String) -> Vec<String> {
    let mut out = Vec::new();
    for r in rows.iter().filter(|r| r.by.is_none()) {
        if r.margin_neg_inf + r.margin_pos_inf > 0 {
            let mean = match r.defined_mean() {
                Some(m) => format!("the mean is {}", format_margin(m)),
                None => "the mean is undefined (both signs)".into(),
            };
            out.push(format!(
                "{} {}: {} of {} trials have margin -inf and {} +inf (a window that held no sample — the trial \
                 ended, e.g. diverged, before it opened — or a non-finite signal); they stay in the statistics as \
                 the extremes, {mean}",
                r.law, r.requirement, r.margin_neg_inf, r.trials, r.margin_pos_inf
            ));
        }
        if r.margin_nan > 0 {
            out.push(format!(
                "{} {}: {} of {} trials have a NaN margin; its mean, minimum, percentiles and Wilks bound are NaN",
                r.law, r.requirement, r.margin_nan, r.trials
            ));
        }
    }
    let small: Vec<String> = rows
        .iter()
        .filter(|r| r.margin_wilks_order.is_none() && r.trials > 0)
        .map(|r| {
            let g = group(r);
            format!("{} {}{}", r.law, r.requirement, if g.is_empty() { g } else { format!(" [{g}]") })
        })
        .collect();
    if !small.is_empty() {
        out.push(format!(
            "the Wilks 95/95 lower bound of a margin (the k-th smallest) needs at least 59 trials; not available for: {}",
            small.join(", ")
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req() -> RequirementColumns {
        RequirementColumns {
            name: "hold".into(),
            spec: "always[10, end] (abs(d) <= 4)".into(),
            margin: "req_hold_margin_m".into(),
            ok: "req_hold_ok".into(),
            unit: Some("m".into()),
        }
    }

    fn verdicts(margin: &[f64]) -> Vec<bool> {
        margin.iter().map(|&m| crosswind_sim::requirement::satisfied(m)).collect()
    }

    /// Two-sided 95 % Clopper–Pearson interval of 3 of 100 from SciPy 1.17.1
    /// (`binomtest(3, 100).proportion_ci(method='exact')`, as in `stats.rs`).
    const SCIPY_CP_3_100: (f64, f64) = (0.006229971538306227, 0.08517605297428028);

    #[test]
    fn statistics_of_a_hand_computable_sample() {
        // Margins 1, 2, …, 100 shifted by −3.5: −2.5 … 96.5; 3 violate.
        let margin: Vec<f64> = (1..=100).map(|k| k as f64 - 3.5).collect();
        let ok = verdicts(&margin);
        let s = RequirementSummary::compute("a", &req(), &margin, &ok, None);
        assert_eq!((s.trials, s.satisfied, s.violations()), (100, 97, 3));
        assert_eq!(s.satisfaction_rate.value, 0.97);
        // Mean of 1..=100 is 50.5; minus 3.5 (every value and the sum exact).
        assert_eq!(s.margin_mean, 47.0);
        assert_eq!(s.margin_min, -2.5);
        // Linear percentiles, h = 99 p: p1 at h = 0.99, p5 at h = 4.95, median at 49.5.
        assert!((s.margin_p1 - (-2.5 + 0.99)).abs() < 1e-12, "{}", s.margin_p1);
        assert!((s.margin_p5 - (-2.5 + 4.95)).abs() < 1e-12, "{}", s.margin_p5);
        assert_eq!(s.margin_median, 47.0);
        // 100 trials: the 2nd smallest (93 ≤ n < 124).
        assert_eq!((s.margin_wilks_order, s.margin_wilks_95_95_lower), (Some(2), Some(-1.5)));
        // The violation rate's interval is SciPy's for 3 of 100, the
        // satisfaction rate's (97 of 100) its mirror image.
        let (lo, hi) = SCIPY_CP_3_100;
        let v = s.violation_rate();
        assert_eq!(v.value, 0.03);
        assert!((v.lo95.unwrap() - lo).abs() < 1e-12 && (v.hi95.unwrap() - hi).abs() < 1e-12, "{v:?}");
        let r = s.satisfaction_rate;
        assert!((r.lo95.unwrap() - (1.0 - hi)).abs() < 1e-12 && (r.hi95.unwrap() - (1.0 - lo)).abs() < 1e-12, "{r:?}");
        assert_eq!((s.margin_neg_inf, s.margin_pos_inf, s.margin_nan), (0, 0, 0));
    }

    #[test]
    fn a_row_depends_only_on_the_multiset_of_its_trials() {
        let margin: Vec<f64> = (0..97).map(|i| ((i * 31) % 97) as f64 * 0.1 - 2.0 + 1e-3 * (i as f64).sin()).collect();
        let ok = verdicts(&margin);
        let all = RequirementSummary::compute("a", &req(), &margin, &ok, None);
        let reversed: Vec<usize> = (0..97).rev().collect();
        let picked = RequirementSummary::compute("a", &req(), &margin, &ok, Some(&reversed));
        assert_eq!(format!("{all:?}"), format!("{picked:?}"));
        // A subset: only its rows count.
        let some = RequirementSummary::compute("a", &req(), &margin, &ok, Some(&[0, 1, 2]));
        assert_eq!(some.trials, 3);
        assert_eq!(some.margin_min, margin[..3].iter().copied().fold(f64::INFINITY, f64::min));
        assert_eq!((some.margin_wilks_order, some.margin_wilks_95_95_lower), (None, None));
    }

    #[test]
    fn infinite_margins_are_extremes_and_the_mean_says_so() {
        // One −∞ (e.g. an `eventually` whose window held no sample).
        let margin = [f64::NEG_INFINITY, 1.0, 2.0, 3.0];
        let s = RequirementSummary::compute("a", &req(), &margin, &verdicts(&margin), None);
        assert_eq!(
            (s.margin_min, s.margin_mean, s.defined_mean()),
            (f64::NEG_INFINITY, f64::NEG_INFINITY, Some(f64::NEG_INFINITY))
        );
        // h = 3 · 0.01 = 0.03: between −∞ and 1, so −∞ (never NaN).
        assert_eq!(s.margin_p1, f64::NEG_INFINITY);
        assert_eq!(s.margin_median, 1.5);
        assert_eq!((s.satisfied, s.margin_neg_inf, s.margin_pos_inf), (3, 1, 0));
        // Both signs: the mean is undefined, and said so.
        let margin = [f64::NEG_INFINITY, 1.0, f64::INFINITY];
        let s = RequirementSummary::compute("a", &req(), &margin, &verdicts(&margin), None);
        assert!(s.margin_mean.is_nan() && s.defined_mean().is_none());
        assert_eq!(s.margin_median, 1.0);
        let t = requirements_table(std::slice::from_ref(&s), &|_| "all".into()).plain();
        assert!(t.contains("undefined") && t.contains("-inf") && t.contains("1/1"), "{t}");
        let n = notes(std::slice::from_ref(&s), &|_| String::new());
        assert!(
            n.iter().any(|n| n.contains("1 of 3 trials have margin -inf and 1 +inf") && n.contains("undefined")),
            "{n:?}"
        );
        assert!(n.iter().any(|n| n.contains("at least 59 trials") && n.contains("a hold")), "{n:?}");
        // An empty group: no statistics, an honest [0, 1] interval.
        let e = RequirementSummary::compute("a", &req(), &margin, &verdicts(&margin), Some(&[]));
        assert!(e.satisfaction_rate.value.is_nan() && e.margin_mean.is_nan() && e.margin_min.is_nan());
        assert_eq!((e.satisfaction_rate.lo95, e.satisfaction_rate.hi95), (Some(0.0), Some(1.0)));
    }

    #[test]
    fn a_nan_margin_is_not_hidden() {
        let margin = [1.0, f64::NAN, 3.0];
        let s = RequirementSummary::compute("a", &req(), &margin, &verdicts(&margin), None);
        assert!(s.margin_mean.is_nan() && s.margin_min.is_nan() && s.margin_p5.is_nan() && s.margin_median.is_nan());
        assert_eq!((s.margin_nan, s.satisfied), (1, 2));
        assert!(notes(&[s], &|_| String::new()).iter().any(|n| n.contains("NaN margin")));
    }
}
