//! Statistics for Monte Carlo claims (statistics.md): Clopper–Pearson
//! intervals for violation rates, built on the regularised incomplete beta
//! function.

/// ln Γ(x) for x > 0 (Lanczos, g = 7, n = 9; |ε| < 1e-15 relative).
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

/// Regularised incomplete beta I_x(a, b), by the continued fraction
/// (modified Lentz), using the symmetry I_x(a,b) = 1 − I_{1−x}(b,a) where it
/// converges faster.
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
/// successes in `n` trials (statistics.md §3).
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
/// statistics (h = (n − 1)·q; the "linear" method of numpy and polars).
/// NaN for empty data.
pub fn quantile_linear(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let lo = h.floor() as usize;
    let hi = h.ceil() as usize;
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// ln C(n, k).
fn ln_choose(n: u64, k: u64) -> f64 {
    ln_gamma(n as f64 + 1.0) - ln_gamma(k as f64 + 1.0) - ln_gamma((n - k) as f64 + 1.0)
}

/// P[Bin(n, p) ≤ k], summed term by term in log space (exact enough for the
/// rank searches below; n up to millions costs O(k)).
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
/// (statistics.md §2). Among intervals reaching `conf` the shortest is
/// chosen, ties broken by the midpoint nearest n·p, then by the lower ranks
/// (this reproduces the table of statistics.md §2). `None` when
/// even (X_(1), X_(n)) does not reach `conf`.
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
    // deviations around n·p, clamped to [1, n].
    let sd = (n as f64 * p * (1.0 - p)).sqrt();
    let span = (6.0 * sd + 10.0).ceil() as i64;
    let lo_min = ((centre.floor() as i64) - span).max(1);
    let lo_max = ((centre.ceil() as i64) + 1).min(n as i64);
    for l in lo_min..=lo_max {
        let base = cdf(l - 1);
        // Smallest u ≥ l + 1 with cdf(u − 1) − base ≥ conf, by bisection.
        if cdf(n as i64 - 1) - base < conf {
            continue;
        }
        let (mut a, mut b) = (l + 1, n as i64);
        while a < b {
            let m = (a + b) / 2;
            if cdf(m - 1) - base >= conf { b = m } else { a = m + 1 }
        }
        let u = a;
        let cov = cdf(u - 1) - base;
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
/// P[Bin(n, 1 − γ) ≥ m] ≥ β (statistics.md §1). `None` when n is too small
/// even for the maximum (m = 1).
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

/// The fewest runs for which the m-th largest value is a one-sided
/// `gamma`/`beta` upper tolerance bound (59, 93, 124 at 95/95 for m = 1, 2, 3).
pub fn wilks_min_runs(m: u64, gamma: f64, beta: f64) -> u64 {
    let mut n = m.max(1);
    while 1.0 - binom_cdf(m as i64 - 1, n, 1.0 - gamma) < beta - 1e-12 {
        n += 1;
    }
    n
}

/// Exact two-sided McNemar test on the discordant counts `b` and `c`:
/// p = min(1, 2·BinomCDF(min(b, c); b + c, ½)) (statistics.md §5); 1 when
/// there are no discordant pairs.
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

    #[test]
    fn clopper_pearson_reference_values() {
        // statistics.md §3: 3/100 → [0.62 %, 8.52 %]; 10/1000 → [0.48 %, 1.83 %].
        let (lo, hi) = clopper_pearson(3, 100, 0.05);
        assert!((lo - 0.0062).abs() < 5e-5 && (hi - 0.0852).abs() < 5e-5, "{lo} {hi}");
        let (lo, hi) = clopper_pearson(10, 1000, 0.05);
        assert!((lo - 0.0048).abs() < 5e-5 && (hi - 0.0183).abs() < 5e-5, "{lo} {hi}");
        // Zero failures: the upper bound is 1 − (α/2)^(1/n).
        let (lo, hi) = clopper_pearson(0, 59, 0.05);
        assert_eq!(lo, 0.0);
        assert!((hi - (1.0 - 0.025f64.powf(1.0 / 59.0))).abs() < 1e-9);
        let (lo, hi) = clopper_pearson(20, 20, 0.05);
        assert!((lo - 0.025f64.powf(1.0 / 20.0)).abs() < 1e-9 && hi == 1.0);
    }

    #[test]
    fn binomial_cdf_known_values() {
        // P[Bin(10, 0.5) ≤ 5] = 638/1024.
        assert!((binom_cdf(5, 10, 0.5) - 638.0 / 1024.0).abs() < 1e-12);
        assert!((binom_pmf(3, 10, 0.5) - 120.0 / 1024.0).abs() < 1e-12);
        assert_eq!(binom_cdf(-1, 10, 0.5), 0.0);
        assert_eq!(binom_cdf(10, 10, 0.5), 1.0);
    }

    #[test]
    fn percentile_rank_intervals_match_statistics_md() {
        // statistics.md §2 table.
        let r = quantile_ci_ranks(100, 0.5, 0.95).unwrap();
        assert_eq!((r.lower_rank, r.upper_rank), (40, 60), "{r:?}");
        assert!((r.coverage - 0.954).abs() < 0.001, "{r:?}");
        let r = quantile_ci_ranks(100, 0.9, 0.95).unwrap();
        assert_eq!((r.lower_rank, r.upper_rank), (84, 96), "{r:?}");
        assert!((r.coverage - 0.956).abs() < 0.001, "{r:?}");
        let r = quantile_ci_ranks(1000, 0.95, 0.95).unwrap();
        assert_eq!((r.lower_rank, r.upper_rank), (937, 964), "{r:?}");
        let r = quantile_ci_ranks(1000, 0.99, 0.95).unwrap();
        assert_eq!((r.lower_rank, r.upper_rank), (983, 996), "{r:?}");
        assert!((r.coverage - 0.957).abs() < 0.001, "{r:?}");
        let r = quantile_ci_ranks(10_000, 0.99, 0.95).unwrap();
        assert!(r.lower_rank.abs_diff(9880) <= 2 && r.upper_rank.abs_diff(9921) <= 2, "{r:?}");
        // Too few values for a 95 % interval of the 99th percentile.
        assert!(quantile_ci_ranks(50, 0.99, 0.95).is_none());
    }

    #[test]
    fn wilks_counts_match_statistics_md() {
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
    fn one_sided_clopper_pearson_zero_failures() {
        // statistics.md §3: 0/59 → one-sided U95 = 4.95 %, 0/300 → 0.99 %.
        let u = beta_quantile(0.95, 1.0, 59.0);
        assert!((u - 0.0495).abs() < 5e-5, "{u}");
        let u = beta_quantile(0.95, 1.0, 300.0);
        assert!((u - 0.0099).abs() < 5e-5, "{u}");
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
