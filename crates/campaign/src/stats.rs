//! Statistics for Monte Carlo claims, each from its primary source:
//!
//! - violation rates: the exact binomial interval of Clopper & Pearson (1934),
//!   "The use of confidence or fiducial limits illustrated in the case of the
//!   binomial", Biometrika 26(4), 404–413, in its beta-quantile form (the
//!   same numbers as R's `binom.test` and SciPy's
//!   `binomtest(k, n).proportion_ci(method="exact")`);
//! - percentiles: Hyndman & Fan (1996), "Sample quantiles in statistical
//!   packages", The American Statistician 50(4), 361–365, definition 7 (numpy's
//!   and pandas' default), with the distribution-free order-statistic interval
//!   of Hahn & Meeker (1991), *Statistical Intervals*, Wiley, §5.2 (also
//!   David & Nagaraja, *Order Statistics*, 3rd ed. 2003, §7.1);
//! - tolerance bounds: Wilks (1941), "Determination of sample sizes for
//!   setting tolerance limits", Ann. Math. Statist. 12(1), 91–96;
//! - paired comparisons: McNemar (1947), "Note on the sampling error of the
//!   difference between correlated proportions or percentages",
//!   Psychometrika 12(2), 153–157, in its exact (binomial) form;
//! - sums: exactly rounded (Shewchuk 1997), so that a mean does not depend on
//!   the order in which the values arrive.
//!
//! Order statistics of a column too long to hold come from exact selection
//! in passes ([`selection`]).
//!
//! Everything rests on ln Γ and the regularised incomplete beta function,
//! implemented here (no dependency).

pub mod selection;

/// ln Γ(x) for x > 0: Lanczos (1964), "A precision approximation of the
/// gamma function", SIAM J. Numer. Anal. B 1, 86–96, with the widely used
/// g = 7, n = 9 coefficients (Godfrey 2001); |ε| < 1e-15 relative.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Regularised incomplete beta I_x(a, b), by its continued fraction
/// (Abramowitz & Stegun 26.5.8) evaluated with the modified Lentz method
/// (Press et al., *Numerical Recipes*, 3rd ed. 2007, §5.2 and §6.4), using
/// the symmetry I_x(a,b) = 1 − I_{1−x}(b,a) where it converges faster.
pub fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_cf(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_cf(1.0 - x, b, a) / b
    }
}

fn beta_cf(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..10_000 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Quantile of Beta(a, b) by bisection on the incomplete beta (monotone, so
/// bisection is safe; 200 halvings reach the resolution of f64).
pub fn beta_quantile(p: f64, a: f64, b: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if incomplete_beta(mid, a, b) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-16 {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Two-sided Clopper–Pearson interval at confidence `1 − alpha` for `k`
/// successes in `n` trials: the α/2 quantile of Beta(k, n − k + 1) and the
/// 1 − α/2 quantile of Beta(k + 1, n − k) (Clopper & Pearson 1934), with 0 for
/// k = 0 and 1 for k = n: R's `binom.test` computes exactly these two beta
/// quantiles (`src/library/stats/R/binom.test.R`, `qbeta`).
pub fn clopper_pearson(k: u64, n: u64, alpha: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (kf, nf) = (k as f64, n as f64);
    let lo = if k == 0 { 0.0 } else { beta_quantile(alpha / 2.0, kf, nf - kf + 1.0) };
    let hi = if k == n { 1.0 } else { beta_quantile(1.0 - alpha / 2.0, kf + 1.0, nf - kf) };
    (lo, hi)
}

/// The `q`-quantile of sorted data by linear interpolation between order
/// statistics: h = (n − 1)·q, x_⌊h⌋ + (h − ⌊h⌋)(x_⌈h⌉ − x_⌊h⌋) (Hyndman &
/// Fan 1996, definition 7; numpy's and pandas' default "linear" method).
/// NaN for empty data. A quantile that lands on an infinite order statistic
/// is that infinity (the formula alone would give ∞ − ∞ = NaN), and one
/// between a finite value and +∞ is +∞, between −∞ and a finite value −∞
/// (the limit of the interpolation): a diverged trial's infinite peak error,
/// or a requirement's −∞ margin, stays an unbounded percentile, never a NaN.
/// Only a quantile strictly between −∞ and +∞ is NaN (undefined).
pub fn quantile_linear(sorted: &[f64], q: f64) -> f64 {
    quantile_linear_by(sorted.len() as u64, q, |r| sorted[r as usize])
}

/// [`quantile_linear`] of `n` values known by rank (`at(r)`, 0-based,
/// ascending): it reads ranks ⌊h⌋ and ⌈h⌉ only, which is what lets a
/// summary find just those two ([`selection::Selection`]).
pub fn quantile_linear_by(n: u64, q: f64, at: impl Fn(u64) -> f64) -> f64 {
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor(), h.ceil());
    let frac = h - lo;
    let (x_lo, x_hi) = (at(lo as u64), at(hi as u64));
    if frac == 0.0 || x_lo == x_hi {
        return x_lo;
    }
    if x_lo == f64::NEG_INFINITY && x_hi < f64::INFINITY {
        return f64::NEG_INFINITY;
    }
    x_lo + frac * (x_hi - x_lo)
}

/// The values sorted ascending in IEEE 754 total order (−NaN < −∞ < … < +∞ <
/// +NaN): a sort whose result depends only on the multiset of values, not on
/// the order they arrived in.
pub fn sorted(values: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.into_iter().collect();
    v.sort_unstable_by(f64::total_cmp);
    v
}

/// Whether sorted data (as from [`sorted`]) holds a NaN: total order puts
/// every NaN at one end or the other.
pub fn has_nan(sorted: &[f64]) -> bool {
    sorted.first().is_some_and(|x| x.is_nan()) || sorted.last().is_some_and(|x| x.is_nan())
}

/// The exactly rounded sum of `values` ([`ExactSum`]): a function of the
/// multiset of values, whatever their order, chunking or thread count.
pub fn exact_sum(values: &[f64]) -> f64 {
    let mut sum = ExactSum::default();
    values.iter().for_each(|&x| sum.add(x));
    sum.value()
}

/// 2⁶⁴: the scale of [`ExactSum`]'s second accumulator.
const SUM_SCALE: f64 = 18_446_744_073_709_551_616.0;

/// An exactly rounded sum, one value at a time: Shewchuk (1997), "Adaptive
/// precision floating-point arithmetic and fast robust geometric
/// predicates", Discrete Comput. Geom. 18, 305–363 (non-overlapping partials
/// grown by two-sum), with the half-even correction of CPython's
/// `math.fsum` (`Modules/mathmodule.c`, `math_fsum_impl`). Exact rounding
/// makes the sum a function of the multiset of values: any order, any
/// chunking, any thread count gives the same bits, which is what a
/// byte-deterministic summary needs; being a stream, it sums a column that
/// is never held (the summary's one pass over the written table).
///
/// Non-finite values as IEEE addition would treat them: a NaN, or +∞ with −∞,
/// gives NaN (the canonical one, whatever NaNs came in); otherwise an
/// infinity wins. A sum beyond the f64 range (CPython raises "intermediate
/// overflow") comes from a second accumulator of the values scaled by 2⁻⁶⁴,
/// scaled back: ±∞ when it really overflows, else the sum to within the
/// rounding of the scaled-down smallest values. The second accumulator is
/// kept from the first value on, because an overflow can come at any value
/// and the values before it are not held.
#[derive(Debug, Clone, Default)]
pub struct ExactSum {
    partials: Vec<f64>,
    scaled: Vec<f64>,
    overflowed: bool,
    scaled_overflowed: bool,
    nan: bool,
    pos_inf: bool,
    neg_inf: bool,
}

impl ExactSum {
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() {
            self.nan |= x.is_nan();
            self.pos_inf |= x == f64::INFINITY;
            self.neg_inf |= x == f64::NEG_INFINITY;
            return;
        }
        if !self.overflowed {
            self.overflowed = !grow_partials(&mut self.partials, x);
        }
        if !self.scaled_overflowed {
            self.scaled_overflowed = !grow_partials(&mut self.scaled, x / SUM_SCALE);
        }
    }

    /// The exactly rounded sum of the values added so far (0 for none).
    pub fn value(&self) -> f64 {
        if self.nan || (self.pos_inf && self.neg_inf) {
            f64::NAN
        } else if self.pos_inf {
            f64::INFINITY
        } else if self.neg_inf {
            f64::NEG_INFINITY
        } else if !self.overflowed {
            round_partials(&self.partials)
        } else if !self.scaled_overflowed {
            round_partials(&self.scaled) * SUM_SCALE
        } else {
            f64::NAN
        }
    }
}

/// Adds finite `x` to the non-overlapping `partials`; false on intermediate
/// overflow, after which the partials are garbage and the caller drops them.
fn grow_partials(partials: &mut Vec<f64>, mut x: f64) -> bool {
    let mut i = 0;
    for j in 0..partials.len() {
        let mut y = partials[j];
        if x.abs() < y.abs() {
            std::mem::swap(&mut x, &mut y);
        }
        let hi = x + y;
        let lo = y - (hi - x);
        if lo != 0.0 {
            partials[i] = lo;
            i += 1;
        }
        x = hi;
    }
    if !x.is_finite() {
        return false;
    }
    partials.truncate(i);
    partials.push(x);
    true
}

/// The exactly rounded value of non-overlapping partials (ascending).
fn round_partials(partials: &[f64]) -> f64 {
    let Some(mut n) = partials.len().checked_sub(1) else { return 0.0 };
    let mut hi = partials[n];
    let mut lo = 0.0;
    // Add the partials from the top until the sum becomes inexact.
    while n > 0 {
        let x = hi;
        n -= 1;
        let y = partials[n];
        hi = x + y;
        lo = y - (hi - x);
        if lo != 0.0 {
            break;
        }
    }
    // Half-even rounding across partials: when the rest lies exactly on a
    // tie, the partial below decides the direction.
    if n > 0 && ((lo < 0.0 && partials[n - 1] < 0.0) || (lo > 0.0 && partials[n - 1] > 0.0)) {
        let y = lo * 2.0;
        let x = hi + y;
        if y == x - hi {
            hi = x;
        }
    }
    hi
}

/// The mean as the exactly rounded sum ([`exact_sum`]) divided by the count:
/// independent of the values' order. NaN for no values.
pub fn exact_mean(values: &[f64]) -> f64 {
    if values.is_empty() { f64::NAN } else { exact_sum(values) / values.len() as f64 }
}

/// ln C(n, k).
fn ln_choose(n: u64, k: u64) -> f64 {
    ln_gamma(n as f64 + 1.0) - ln_gamma(k as f64 + 1.0) - ln_gamma((n - k) as f64 + 1.0)
}

/// P[Bin(n, p) ≤ k] = I_{1−p}(n − k, k + 1) (Abramowitz & Stegun 26.5.24):
/// one incomplete-beta evaluation, whatever n and k (no term-by-term sum).
pub fn binom_cdf(k: i64, n: u64, p: f64) -> f64 {
    if k < 0 {
        return 0.0;
    }
    if k as u64 >= n {
        return 1.0;
    }
    if p <= 0.0 {
        return 1.0;
    }
    if p >= 1.0 {
        return 0.0;
    }
    // I_{1-p}(n - k, k + 1) = P[X ≤ k].
    incomplete_beta(1.0 - p, (n - k as u64) as f64, k as f64 + 1.0)
}

/// P[Bin(n, p) = k].
pub fn binom_pmf(k: u64, n: u64, p: f64) -> f64 {
    if k > n {
        return 0.0;
    }
    if p <= 0.0 {
        return if k == 0 { 1.0 } else { 0.0 };
    }
    if p >= 1.0 {
        return if k == n { 1.0 } else { 0.0 };
    }
    (ln_choose(n, k) + k as f64 * p.ln() + (n - k) as f64 * (1.0 - p).ln()).exp()
}

/// A distribution-free confidence interval for the `p`-quantile from `n`
/// sorted values: 1-based ranks `(l, u)` with
/// P(X_(l) ≤ ξ_p ≤ X_(u)) = BinomCDF(u−1; n, p) − BinomCDF(l−1; n, p) ≥ `conf`
/// for any continuous distribution (Hahn & Meeker 1991, §5.2; David &
/// Nagaraja 2003, §7.1). Among intervals reaching `conf` the shortest is
/// chosen, ties broken by the midpoint nearest n·p, then by the lower ranks.
/// `None` when even (X_(1), X_(n)) does not reach `conf`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RankInterval {
    pub lower_rank: u64,
    pub upper_rank: u64,
    pub coverage: f64,
}

pub fn quantile_ci_ranks(n: u64, p: f64, conf: f64) -> Option<RankInterval> {
    if n == 0 {
        return None;
    }
    let cdf = |r: i64| binom_cdf(r, n, p);
    let full = cdf(n as i64 - 1) - cdf(0);
    if full < conf {
        return None;
    }
    let centre = n as f64 * p;
    let mut best: Option<(u64, f64, RankInterval)> = None;
    // For each lower rank, the smallest upper rank that reaches `conf`
    // (coverage grows with u); the search window is a few standard
    // deviations around n·p, clamped to [1, n]. As l grows, cdf(l − 1)
    // grows, so that smallest u never decreases: one forward scan of u
    // serves every l (O(window) CDF evaluations, not O(window · log n)).
    let sd = (n as f64 * p * (1.0 - p)).sqrt();
    let span = (6.0 * sd + 10.0).ceil() as i64;
    let lo_min = ((centre.floor() as i64) - span).max(1);
    let lo_max = ((centre.ceil() as i64) + 1).min(n as i64);
    let top = cdf(n as i64 - 1);
    let mut u = lo_min + 1;
    let mut cdf_u = cdf(u - 1);
    for l in lo_min..=lo_max {
        let base = cdf(l - 1);
        // No u ≤ n reaches `conf` from here on (base only grows).
        if top - base < conf {
            break;
        }
        if u < l + 1 {
            u = l + 1;
            cdf_u = cdf(u - 1);
        }
        // Ends at u = n at the latest, where cdf_u = top.
        while cdf_u - base < conf && u < n as i64 {
            u += 1;
            cdf_u = cdf(u - 1);
        }
        let cov = cdf_u - base;
        let width = (u - l) as u64;
        let off = ((l + u) as f64 / 2.0 - centre).abs();
        let cand = RankInterval { lower_rank: l as u64, upper_rank: u as u64, coverage: cov };
        let better = match &best {
            None => true,
            Some((w, o, _)) => width < *w || (width == *w && off < *o),
        };
        if better {
            best = Some((width, off, cand));
        }
    }
    best.map(|b| b.2)
}

/// The largest order m (1-based from the top) such that X_(n−m+1) is a
/// one-sided upper tolerance bound covering `gamma` with confidence `beta`:
/// P[Bin(n, 1 − γ) ≥ m] ≥ β (Wilks 1941; the m-th largest of n values
/// exceeds the γ-quantile unless fewer than m of them fall above it). `None`
/// when n is too small even for the maximum (m = 1).
pub fn wilks_upper_order(n: u64, gamma: f64, beta: f64) -> Option<u64> {
    // P[Bin(n, 1−γ) ≥ m] = 1 − BinomCDF(m − 1) decreases with m.
    let ok = |m: u64| 1.0 - binom_cdf(m as i64 - 1, n, 1.0 - gamma) >= beta - 1e-12;
    if n == 0 || !ok(1) {
        return None;
    }
    let (mut a, mut b) = (1u64, n);
    while a < b {
        let m = (a + b).div_ceil(2);
        if ok(m) { a = m } else { b = m - 1 }
    }
    Some(a)
}

/// The largest order m (1-based from the bottom) such that X_(m), the m-th
/// smallest of n values, is a one-sided *lower* tolerance bound: at least a
/// fraction `gamma` of the population lies above it, with confidence
/// `beta`. The mirror of [`wilks_upper_order`] (Wilks 1941): X_(m) exceeds
/// the (1 − γ)-quantile only if fewer than m of the n values fall below it,
/// and that count is Bin(n, 1 − γ), the same condition P[Bin(n, 1 − γ) ≥ m]
/// ≥ β. So the order is the same number as the upper bound's, counted from
/// the other end: the minimum from 59 values at 95/95, the 2nd smallest from
/// 93, the 3rd from 124. `None` below 59 values (at 95/95).
pub fn wilks_lower_order(n: u64, gamma: f64, beta: f64) -> Option<u64> {
    wilks_upper_order(n, gamma, beta)
}

/// The fewest runs for which the m-th largest value is a one-sided
/// `gamma`/`beta` upper tolerance bound (59, 93, 124 at 95/95 for m = 1, 2, 3).
pub fn wilks_min_runs(m: u64, gamma: f64, beta: f64) -> u64 {
    let mut n = m.max(1);
    while 1.0 - binom_cdf(m as i64 - 1, n, 1.0 - gamma) < beta - 1e-12 {
        n += 1;
    }
    n
}

/// Exact two-sided McNemar test on the discordant counts `b` and `c`: under
/// the null hypothesis each discordant pair falls either way with
/// probability ½ (McNemar 1947), so p = min(1, 2·BinomCDF(min(b, c); b + c, ½))
/// — R's `binom.test(b, b + c)` and SciPy's `binomtest(b, b + c).pvalue`; 1
/// when there are no discordant pairs.
pub fn mcnemar_exact(b: u64, c: u64) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    let k = b.min(c);
    let s: f64 = (0..=k).map(|j| binom_pmf(j, n, 0.5)).sum();
    (2.0 * s).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_quantiles_match_numpy() {
        // numpy.quantile([1, 2, 3, 4, 10], [0, 0.5, 0.95, 1]) = [1, 3, 8.8, 10].
        let v = [1.0, 2.0, 3.0, 4.0, 10.0];
        assert_eq!(quantile_linear(&v, 0.0), 1.0);
        assert_eq!(quantile_linear(&v, 0.5), 3.0);
        assert!((quantile_linear(&v, 0.95) - 8.8).abs() < 1e-12);
        assert_eq!(quantile_linear(&v, 1.0), 10.0);
        assert!(quantile_linear(&[], 0.5).is_nan());
    }

    #[test]
    fn linear_quantiles_keep_infinities() {
        // A diverged trial's +∞ peak: the quantiles on it or past it are +∞,
        // never ∞ − ∞ = NaN; those below it stay finite.
        let v = [1.0, 2.0, f64::INFINITY, f64::INFINITY];
        assert_eq!(quantile_linear(&v, 1.0), f64::INFINITY);
        assert_eq!(quantile_linear(&v, 2.0 / 3.0), f64::INFINITY);
        assert_eq!(quantile_linear(&v, 0.5), f64::INFINITY);
        assert_eq!(quantile_linear(&v, 1.0 / 3.0), 2.0);
        assert!((quantile_linear(&v, 1.0 / 6.0) - 1.5).abs() < 1e-12);
        // A −∞ margin: the quantiles on it or below the next value are −∞.
        let v = [f64::NEG_INFINITY, 1.0, 2.0];
        assert_eq!(quantile_linear(&v, 0.0), f64::NEG_INFINITY);
        assert_eq!(quantile_linear(&v, 0.25), f64::NEG_INFINITY);
        assert_eq!(quantile_linear(&v, 0.5), 1.0);
        assert_eq!(quantile_linear(&v, 0.75), 1.5);
        // Strictly between −∞ and +∞: undefined.
        let v = [f64::NEG_INFINITY, f64::INFINITY];
        assert!(quantile_linear(&v, 0.5).is_nan());
        assert_eq!((quantile_linear(&v, 0.0), quantile_linear(&v, 1.0)), (f64::NEG_INFINITY, f64::INFINITY));
    }

    #[test]
    fn sorting_is_a_total_order_with_nan_at_the_ends() {
        let v = sorted([3.0, f64::NAN, -1.0, f64::INFINITY, -0.0, 0.0]);
        assert_eq!(&v[..5], &[-1.0, -0.0, 0.0, 3.0, f64::INFINITY]);
        assert!(v[0].is_sign_negative() && v[1].is_sign_negative() && v[2].is_sign_positive());
        assert!(has_nan(&v) && !has_nan(&v[..5]));
        assert!(has_nan(&sorted([-f64::NAN, 1.0])));
    }

    #[test]
    fn exact_sum_matches_python_fsum() {
        // Expected values from CPython 3.11's math.fsum (and its test_math cases).
        assert_eq!(exact_sum(&[0.1; 10]), 1.0, "math.fsum([0.1] * 10) == 1.0; naive: 0.9999999999999999");
        assert_eq!(exact_sum(&[1e100, 1.0, -1e100, 1e-100, 1e50, -1.0, -1e50]), 1e-100);
        assert_eq!(exact_sum(&[1.0, 1e100, 1.0, -1e100]), 2.0);
        // Half-even rounding across partials: 1 + 2^-53 + 2^-106 rounds up.
        assert_eq!(exact_sum(&[1.0, 2f64.powi(-53), 2f64.powi(-106)]), 1.0 + 2f64.powi(-52));
        assert_eq!(exact_sum(&[2f64.powi(53), -0.5, -2f64.powi(-54)]), 2f64.powi(53) - 1.0);
        assert_eq!(exact_sum(&[]), 0.0);
        // Special values as IEEE addition; an intermediate overflow is not an error.
        assert_eq!(exact_sum(&[1.0, f64::INFINITY]), f64::INFINITY);
        assert!(exact_sum(&[f64::INFINITY, f64::NEG_INFINITY]).is_nan());
        assert!(exact_sum(&[1.0, f64::NAN]).is_nan());
        assert_eq!(exact_sum(&[1e308, 1e308, -1e308]), 1e308);
        assert_eq!(exact_sum(&[1e308, 1e308]), f64::INFINITY);
    }

    #[test]
    fn exact_sum_does_not_depend_on_the_order() {
        // Values of very different sizes, summed in 200 orders (a fixed
        // xorshift shuffle): one result, bit for bit, and it is the exact one.
        let mut v: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.731).sin() * 10f64.powi(i % 17 - 8)).collect();
        let reference = exact_sum(&v);
        let mut naive = std::collections::BTreeSet::new();
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200 {
            for i in (1..v.len()).rev() {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                v.swap(i, (state % (i as u64 + 1)) as usize);
            }
            assert_eq!(exact_sum(&v).to_bits(), reference.to_bits());
            naive.insert(v.iter().sum::<f64>().to_bits());
        }
        assert!(naive.len() > 1, "the data should make a naive sum order-dependent");
        assert_eq!(exact_mean(&v), reference / 1000.0);
        assert!(exact_mean(&[]).is_nan());
    }

    #[test]
    fn ln_gamma_known_values() {
        assert!((ln_gamma(1.0)).abs() < 1e-14);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-13);
        assert!((ln_gamma(0.5) - std::f64::consts::PI.sqrt().ln()).abs() < 1e-13);
        assert!((ln_gamma(100.0) - 359.134_205_369_575_4).abs() < 1e-9);
    }

    #[test]
    fn incomplete_beta_known_values() {
        // I_x(1, 1) = x; I_x(2, 1) = x²; I_0.5(a, a) = 0.5.
        assert!((incomplete_beta(0.3, 1.0, 1.0) - 0.3).abs() < 1e-14);
        assert!((incomplete_beta(0.3, 2.0, 1.0) - 0.09).abs() < 1e-14);
        assert!((incomplete_beta(0.5, 7.5, 7.5) - 0.5).abs() < 1e-13);
    }

    /// Two-sided 95 % Clopper–Pearson intervals from SciPy 1.17.1, computed
    /// independently of this crate with
    /// `python -c "from scipy.stats import binomtest; ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method='exact'); print(repr(ci.low), repr(ci.high))"`
    /// (in a throwaway venv: `python3 -m venv /tmp/sp && /tmp/sp/bin/pip install scipy`).
    const SCIPY_CLOPPER_PEARSON: [(u64, u64, f64, f64); 12] = [
        (11, 100, 0.056207020285487484, 0.1883011321964426),
        (27, 300, 0.06014952983765171, 0.1282425087732983),
        (0, 59, 0.0, 0.060608900950339835),
        (3, 100, 0.006229971538306227, 0.08517605297428028),
        (10, 1000, 0.004805510691058102, 0.018313243055112373),
        (22, 300, 0.04652566438478499, 0.10892446451692687),
        (181, 300, 0.5455112567341274, 0.6590933120013602),
        (21, 300, 0.04385034475542933, 0.10501399955004978),
        (150, 150, 0.975707402833878, 1.0),
        (1, 1, 0.025000000000000022, 1.0),
        (7, 20, 0.1539092047845412, 0.5921885345328283),
        (0, 1, 0.0, 0.975),
    ];

    #[test]
    fn clopper_pearson_matches_scipy() {
        for (k, n, lo_ref, hi_ref) in SCIPY_CLOPPER_PEARSON {
            let (lo, hi) = clopper_pearson(k, n, 0.05);
            assert!((lo - lo_ref).abs() <= 1e-12, "{k}/{n}: lower {lo} vs SciPy {lo_ref}");
            assert!((hi - hi_ref).abs() <= 1e-12, "{k}/{n}: upper {hi} vs SciPy {hi_ref}");
        }
        // Zero failures: the upper bound is 1 − (α/2)^(1/n) in closed form.
        let (lo, hi) = clopper_pearson(0, 59, 0.05);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - 0.025f64.powf(1.0 / 59.0))).abs() < 1e-12);
        let (lo, hi) = clopper_pearson(20, 20, 0.05);
        assert!((lo - 0.025f64.powf(1.0 / 20.0)).abs() < 1e-12 && hi == 1.0);
    }

    #[test]
    fn binomial_cdf_known_values() {
        // P[Bin(10, 0.5) ≤ 5] = 638/1024.
        assert!((binom_cdf(5, 10, 0.5) - 638.0 / 1024.0).abs() < 1e-12);
        assert!((binom_pmf(3, 10, 0.5) - 120.0 / 1024.0).abs() < 1e-12);
        assert_eq!(binom_cdf(-1, 10, 0.5), 0.0);
        assert_eq!(binom_cdf(10, 10, 0.5), 1.0);
    }

    /// (n, p, the ranks (l, u) and their coverage; None when no interval reaches 95 %).
    type RankCase = (u64, f64, Option<(u64, u64, f64)>);

    /// The shortest distribution-free rank interval for the p-quantile,
    /// found by brute force over every pair of ranks with SciPy 1.17.1's
    /// exact binomial CDF: for each l, the smallest u with
    /// `binom.cdf(u-1, n, p) - binom.cdf(l-1, n, p) >= 0.95`; the narrowest
    /// pair wins, ties to the midpoint nearest n·p, then the lower ranks
    /// (script in the test below's doc).
    const SCIPY_RANK_INTERVALS: [RankCase; 10] = [
        (59, 0.5, Some((21, 37, 0.9571091501600545))),
        (100, 0.5, Some((40, 60, 0.9539559330706572))),
        (100, 0.9, Some((84, 96, 0.955690107191223))),
        (150, 0.5, Some((62, 87, 0.9564100967825443))),
        (150, 0.95, Some((137, 148, 0.9631578057795196))),
        (150, 0.99, None),
        (300, 0.95, Some((278, 293, 0.9548491407306194))),
        (300, 0.99, Some((290, 300, 0.950694262223382))),
        (1000, 0.95, Some((937, 964, 0.9504167703041977))),
        (1000, 0.99, Some((983, 996, 0.9574810182709868))),
    ];

    /// Against [`SCIPY_RANK_INTERVALS`], computed with
    /// ```python
    /// import numpy as np; from scipy.stats import binom
    /// def ranks(n, p, conf=0.95):
    ///     c = binom.cdf(np.arange(-1, n), n, p)        # c[r + 1] = P[X <= r]
    ///     best = None
    ///     for l in range(1, n + 1):
    ///         for u in range(l + 1, n + 1):
    ///             if c[u] - c[l] >= conf:
    ///                 key = (u - l, abs((l + u) / 2 - n * p), l)
    ///                 if best is None or key < best[0]: best = (key, l, u, c[u] - c[l])
    ///                 break
    ///     return best and best[1:]
    /// ```
    #[test]
    fn percentile_rank_intervals_match_scipy_brute_force() {
        for (n, p, expected) in SCIPY_RANK_INTERVALS {
            let got = quantile_ci_ranks(n, p, 0.95);
            match (got, expected) {
                (None, None) => {}
                (Some(r), Some((l, u, cov))) => {
                    assert_eq!((r.lower_rank, r.upper_rank), (l, u), "n = {n}, p = {p}: {r:?}");
                    assert!((r.coverage - cov).abs() < 1e-12, "n = {n}, p = {p}: {} vs {cov}", r.coverage);
                }
                _ => panic!("n = {n}, p = {p}: {got:?} vs SciPy {expected:?}"),
            }
        }
        let r = quantile_ci_ranks(10_000, 0.99, 0.95).unwrap();
        assert!(r.lower_rank.abs_diff(9880) <= 2 && r.upper_rank.abs_diff(9921) <= 2, "{r:?}");
        // Too few values for a 95 % interval of the 99th percentile.
        assert!(quantile_ci_ranks(50, 0.99, 0.95).is_none());
    }

    #[test]
    fn wilks_counts_match_the_published_sample_sizes() {
        // For the maximum (m = 1) Wilks' condition is 1 − γⁿ ≥ β in closed
        // form: n ≥ ln(1 − β)/ln γ, i.e. 59 at 95/95 and 459 at 99/99; for the
        // second largest, 1 − γⁿ − n(1 − γ)γⁿ⁻¹ ≥ β. Both computed here
        // without the binomial code, then the tabulated 124 and 181.
        let closed_form_1 = |g: f64, b: f64| ((1.0 - b).ln() / g.ln()).ceil() as u64;
        assert_eq!(closed_form_1(0.95, 0.95), 59);
        assert_eq!(closed_form_1(0.99, 0.99), 459);
        let second = (2u64..).find(|&n| {
            let nf = n as f64;
            1.0 - 0.95f64.powf(nf) - nf * 0.05 * 0.95f64.powf(nf - 1.0) >= 0.95
        });
        assert_eq!(second, Some(93));
        assert_eq!(wilks_min_runs(1, 0.95, 0.95), 59);
        assert_eq!(wilks_min_runs(2, 0.95, 0.95), 93);
        assert_eq!(wilks_min_runs(3, 0.95, 0.95), 124);
        assert_eq!(wilks_min_runs(5, 0.95, 0.95), 181);
        assert_eq!(wilks_min_runs(1, 0.99, 0.99), 459);
        assert_eq!(wilks_upper_order(58, 0.95, 0.95), None);
        assert_eq!(wilks_upper_order(59, 0.95, 0.95), Some(1));
        assert_eq!(wilks_upper_order(92, 0.95, 0.95), Some(1));
        assert_eq!(wilks_upper_order(93, 0.95, 0.95), Some(2));
        assert_eq!(wilks_upper_order(124, 0.95, 0.95), Some(3));
        assert_eq!(wilks_upper_order(180, 0.95, 0.95), Some(4));
        assert_eq!(wilks_upper_order(181, 0.95, 0.95), Some(5));
    }

    #[test]
    fn wilks_lower_bound_is_the_mirrored_order_statistic() {
        // Same orders as the upper bound, counted from the bottom.
        assert_eq!(wilks_lower_order(58, 0.95, 0.95), None);
        assert_eq!(wilks_lower_order(59, 0.95, 0.95), Some(1));
        assert_eq!(wilks_lower_order(100, 0.95, 0.95), Some(2));
        assert_eq!(wilks_lower_order(300, 0.95, 0.95), Some(9));
        // Coverage by simulation: the 2nd smallest of 100 uniforms lies below
        // the 5 % quantile (0.05) with probability 1 − 0.95¹⁰⁰ − 100·0.05·0.95⁹⁹
        // = 0.96292 in closed form; a lower bound on the wrong side (the 2nd
        // largest) would almost never be below it.
        let exact = 1.0 - 0.95f64.powi(100) - 100.0 * 0.05 * 0.95f64.powi(99);
        assert!((exact - 0.962_92).abs() < 1e-5, "{exact}");
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = || {
            // splitmix64 (Steele, Lea & Flood 2014), top 53 bits.
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let reps = 20_000;
        let m = wilks_lower_order(100, 0.95, 0.95).unwrap() as usize;
        let covered = (0..reps)
            .filter(|_| {
                let v = sorted((0..100).map(|_| uniform()));
                v[m - 1] <= 0.05
            })
            .count();
        let rate = covered as f64 / reps as f64;
        // Within 4 standard errors (0.0013 each) of the exact coverage.
        assert!((rate - exact).abs() < 4.0 * (exact * (1.0 - exact) / reps as f64).sqrt(), "{rate} vs {exact}");
    }

    #[test]
    fn one_sided_clopper_pearson_zero_failures() {
        // 0 of n: the one-sided 95 % upper bound is 1 − 0.05^(1/n) in closed
        // form (4.95 % for 59, 0.99 % for 300: the "rule of three", 3/n).
        for n in [59.0, 300.0] {
            let u = beta_quantile(0.95, 1.0, n);
            assert!((u - (1.0 - 0.05f64.powf(1.0 / n))).abs() < 1e-12, "{n}: {u}");
        }
    }

    /// `scipy.stats.binomtest(b, b + c, 0.5).pvalue` (SciPy 1.17.1), the
    /// exact McNemar test on the discordant counts b and c.
    const SCIPY_MCNEMAR: [(u64, u64, f64); 7] = [
        (0, 6, 0.03125),
        (2, 10, 0.03857421875),
        (3, 3, 1.0),
        (5, 1, 0.21875),
        (7, 0, 0.015625),
        (9, 14, 0.4048728942871094),
        (12, 3, 0.03515625),
    ];

    #[test]
    fn mcnemar_matches_scipy() {
        for (b, c, p) in SCIPY_MCNEMAR {
            assert!((mcnemar_exact(b, c) - p).abs() < 1e-12, "b = {b}, c = {c}: {} vs {p}", mcnemar_exact(b, c));
        }
    }

    #[test]
    fn mcnemar_exact_values() {
        // b = 0, c = 6: p = 2·(½)^6 = 1/32.
        assert!((mcnemar_exact(0, 6) - 1.0 / 32.0).abs() < 1e-12);
        // b = 3, c = 3: capped at 1.
        assert_eq!(mcnemar_exact(3, 3), 1.0);
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        // b = 2, c = 10: 2·P[Bin(12, ½) ≤ 2] = 2·79/4096.
        assert!((mcnemar_exact(2, 10) - 2.0 * 79.0 / 4096.0).abs() < 1e-12);
    }
}
