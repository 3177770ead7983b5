//! Distributions of sampled campaign inputs.
//!
//! In a campaign file a distribution is either a bare number (a constant)
//! or a table tagged by `dist`:
//!
//! ```toml
//! wind_speed_mps = { dist = "uniform", min = 0.0, max = 12.5 }
//! offset_cross_m = { dist = "normal", mean = 0.0, std = 5.0, min = -20.0, max = 20.0 }
//! wind_direction_deg = { dist = "circle" }          # uniform on [0, 360)
//! wind_fraction = { dist = "cycle", values = [0.2, 0.3, 0.4, 0.5] }  # trial i takes values[i % n]
//! ```

use rand::Rng;
use rand_distr::{Distribution, LogNormal, Normal, Uniform, UnitCircle, Weibull};
use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};
use std::fmt;

/// A distribution as written in a campaign file (not yet validated).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "dist", rename_all = "snake_case")]
pub enum DistSpec {
    Constant { value: f64 },
    Uniform { min: f64, max: f64 },
    Normal { mean: f64, std: f64, min: Option<f64>, max: Option<f64> },
    Lognormal { mu: f64, sigma: f64 },
    Weibull { scale: f64, shape: f64 },
    Circle,
    Cycle { values: Vec<f64> },
}

#[derive(Deserialize)]
#[serde(tag = "dist", rename_all = "snake_case", deny_unknown_fields)]
enum DistTable {
    Constant { value: f64 },
    Uniform { min: f64, max: f64 },
    Normal { mean: f64, std: f64, min: Option<f64>, max: Option<f64> },
    Lognormal { mu: f64, sigma: f64 },
    Weibull { scale: f64, shape: f64 },
    Circle {},
    Cycle { values: Vec<f64> },
}

impl From<DistTable> for DistSpec {
    fn from(t: DistTable) -> Self {
        match t {
            DistTable::Constant { value } => DistSpec::Constant { value },
            DistTable::Uniform { min, max } => DistSpec::Uniform { min, max },
            DistTable::Normal { mean, std, min, max } => DistSpec::Normal { mean, std, min, max },
            DistTable::Lognormal { mu, sigma } => DistSpec::Lognormal { mu, sigma },
            DistTable::Weibull { scale, shape } => DistSpec::Weibull { scale, shape },
            DistTable::Circle {} => DistSpec::Circle,
            DistTable::Cycle { values } => DistSpec::Cycle { values },
        }
    }
}

impl<'de> Deserialize<'de> for DistSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = DistSpec;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a table with a `dist` key")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<DistSpec, E> {
                Ok(DistSpec::Constant { value: v })
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<DistSpec, E> {
                Ok(DistSpec::Constant { value: v as f64 })
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<DistSpec, E> {
                Ok(DistSpec::Constant { value: v as f64 })
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<DistSpec, A::Error> {
                DistTable::deserialize(de::value::MapAccessDeserializer::new(map)).map(Into::into)
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// Why a distribution is invalid; the caller adds the key path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct DistError {
    /// Sub-key within the distribution (`max`, `std`, ...), or empty.
    pub key: &'static str,
    pub message: String,
}

fn err(key: &'static str, message: impl Into<String>) -> DistError {
    DistError { key, message: message.into() }
}

fn finite(key: &'static str, v: f64) -> Result<f64, DistError> {
    if v.is_finite() { Ok(v) } else { Err(err(key, format!("must be finite, got {v}"))) }
}

/// A validated distribution, ready to sample.
#[derive(Debug, Clone)]
pub enum Dist {
    Constant(f64),
    Uniform(Uniform<f64>, f64, f64),
    Normal {
        normal: Normal<f64>,
        min: f64,
        max: f64,
    },
    LogNormal(LogNormal<f64>),
    Weibull(Weibull<f64>),
    /// Uniform angle on [0, 360) degrees.
    Circle,
    Cycle(Vec<f64>),
}

/// Smallest probability mass a truncated normal may keep; below it,
/// rejection sampling would crawl (and the user almost surely made a typo).
const MIN_TRUNCATED_MASS: f64 = 1e-4;

impl DistSpec {
    /// Checks the parameters and builds the sampler.
    pub fn validate(&self) -> Result<Dist, DistError> {
        Ok(match *self {
            DistSpec::Constant { value } => Dist::Constant(finite("value", value)?),
            DistSpec::Uniform { min, max } => {
                finite("min", min)?;
                finite("max", max)?;
                if min > max {
                    return Err(err("max", format!("must be >= min (min = {min}, max = {max})")));
                }
                if min == max {
                    Dist::Constant(min)
                } else {
                    let u = Uniform::new(min, max).map_err(|e| err("max", e.to_string()))?;
                    Dist::Uniform(u, min, max)
                }
            }
            DistSpec::Normal { mean, std, min, max } => {
                finite("mean", mean)?;
                finite("std", std)?;
                if std < 0.0 {
                    return Err(err("std", format!("must be >= 0, got {std}")));
                }
                let lo = min.unwrap_or(f64::NEG_INFINITY);
                let hi = max.unwrap_or(f64::INFINITY);
                if let Some(m) = min {
                    finite("min", m)?;
                }
                if let Some(m) = max {
                    finite("max", m)?;
                }
                if lo > hi {
                    return Err(err("max", format!("must be >= min (min = {lo}, max = {hi})")));
                }
                if std == 0.0 {
                    if !(lo..=hi).contains(&mean) {
                        return Err(err("mean", "with std = 0 the mean must lie within [min, max]"));
                    }
                    Dist::Constant(mean)
                } else {
                    let mass = normal_cdf((hi - mean) / std) - normal_cdf((lo - mean) / std);
                    if mass < MIN_TRUNCATED_MASS {
                        return Err(err(
                            "min",
                            format!(
                                "[min, max] keeps only {mass:.2e} of the normal's probability (needs >= {MIN_TRUNCATED_MASS:e})"
                            ),
                        ));
                    }
                    let normal = Normal::new(mean, std).map_err(|e| err("std", e.to_string()))?;
                    Dist::Normal { normal, min: lo, max: hi }
                }
            }
            DistSpec::Lognormal { mu, sigma } => {
                finite("mu", mu)?;
                finite("sigma", sigma)?;
                if sigma < 0.0 {
                    return Err(err("sigma", format!("must be >= 0, got {sigma}")));
                }
                Dist::LogNormal(LogNormal::new(mu, sigma).map_err(|e| err("sigma", e.to_string()))?)
            }
            DistSpec::Weibull { scale, shape } => {
                if !(scale.is_finite() && scale > 0.0) {
                    return Err(err("scale", format!("must be > 0, got {scale}")));
                }
                if !(shape.is_finite() && shape > 0.0) {
                    return Err(err("shape", format!("must be > 0, got {shape}")));
                }
                Dist::Weibull(Weibull::new(scale, shape).map_err(|e| err("shape", e.to_string()))?)
            }
            DistSpec::Circle => Dist::Circle,
            DistSpec::Cycle { ref values } => {
                if values.is_empty() {
                    return Err(err("values", "must hold at least one value"));
                }
                for &v in values {
                    finite("values", v)?;
                }
                Dist::Cycle(values.clone())
            }
        })
    }
}

impl Dist {
    /// Draws one value for trial `trial` (the cycle design uses the index,
    /// every other distribution the stream `rng`).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R, trial: u64) -> f64 {
        match self {
            Dist::Constant(v) => *v,
            Dist::Uniform(u, _, _) => u.sample(rng),
            Dist::Normal { normal, min, max } => loop {
                // Rejection: the validated interval keeps ≥ 1e-4 of the mass.
                let x = normal.sample(rng);
                if (*min..=*max).contains(&x) {
                    break x;
                }
            },
            Dist::LogNormal(d) => d.sample(rng),
            Dist::Weibull(d) => d.sample(rng),
            Dist::Circle => {
                let [x, y]: [f64; 2] = UnitCircle.sample(rng);
                y.atan2(x).to_degrees().rem_euclid(360.0)
            }
            Dist::Cycle(values) => values[(trial % values.len() as u64) as usize],
        }
    }

    /// Largest value the distribution can produce (∞ for unbounded ones).
    pub fn upper_bound(&self) -> f64 {
        match self {
            Dist::Constant(v) => *v,
            Dist::Uniform(_, _, max) => *max,
            Dist::Normal { max, .. } => *max,
            Dist::LogNormal(_) | Dist::Weibull(_) => f64::INFINITY,
            Dist::Circle => 360.0,
            Dist::Cycle(values) => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// Smallest value the distribution can produce.
    pub fn lower_bound(&self) -> f64 {
        match self {
            Dist::Constant(v) => *v,
            Dist::Uniform(_, min, _) => *min,
            Dist::Normal { min, .. } => *min,
            Dist::LogNormal(_) | Dist::Weibull(_) | Dist::Circle => 0.0,
            Dist::Cycle(values) => values.iter().copied().fold(f64::INFINITY, f64::min),
        }
    }
}

/// Standard normal CDF through erfc (W. J. Cody's rational approximations are
/// overkill here: only the truncation-mass check uses it, to ~1e-7).
fn normal_cdf(z: f64) -> f64 {
    if z == f64::INFINITY {
        return 1.0;
    }
    if z == f64::NEG_INFINITY {
        return 0.0;
    }
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// Complementary error function, Numerical Recipes' Chebyshev fit (|ε| < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98 + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    fn moments(d: &Dist, n: usize) -> (f64, f64) {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let xs: Vec<f64> = (0..n).map(|i| d.sample(&mut rng, i as u64)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        (mean, var)
    }

    /// Checks the sample mean within 4 standard errors and the variance within
    /// 4 standard errors of the variance (σ²·√(2/(n−1)) for a normal; for others
    /// the fourth moment `m4` is given).
    fn check(spec: DistSpec, mean: f64, var: f64, m4: f64) {
        let n = 200_000;
        let d = spec.validate().unwrap();
        let (m, v) = moments(&d, n);
        let se_mean = (var / n as f64).sqrt();
        let se_var = ((m4 - var * var) / n as f64).sqrt();
        assert!((m - mean).abs() < 4.0 * se_mean, "{spec:?}: mean {m} vs {mean} (se {se_mean})");
        assert!((v - var).abs() < 4.0 * se_var, "{spec:?}: var {v} vs {var} (se {se_var})");
    }

    #[test]
    fn uniform_moments() {
        let (a, b) = (2.0, 12.5);
        let var = (b - a) * (b - a) / 12.0;
        check(DistSpec::Uniform { min: a, max: b }, (a + b) / 2.0, var, (b - a).powi(4) / 80.0);
    }

    #[test]
    fn normal_moments() {
        check(DistSpec::Normal { mean: 3.0, std: 2.0, min: None, max: None }, 3.0, 4.0, 3.0 * 16.0);
    }

    #[test]
    fn truncated_normal_stays_inside_and_is_symmetric() {
        let d = DistSpec::Normal { mean: 0.0, std: 10.0, min: Some(-5.0), max: Some(5.0) }.validate().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let xs: Vec<f64> = (0..50_000).map(|i| d.sample(&mut rng, i)).collect();
        assert!(xs.iter().all(|x| (-5.0..=5.0).contains(x)));
        // Nearly uniform on [−5, 5] (σ ≫ width): mean 0 ± 4·se, se = √(25/3/n).
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 4.0 * (25.0 / 3.0 / 50_000.0f64).sqrt());
    }

    #[test]
    fn lognormal_moments() {
        let (mu, s): (f64, f64) = (0.5, 0.25);
        let mean = (mu + s * s / 2.0).exp();
        let var = ((s * s).exp() - 1.0) * (2.0 * mu + s * s).exp();
        // Fourth central moment of the lognormal.
        let w = (s * s).exp();
        let m4 = (w.powi(4) + 2.0 * w.powi(3) + 3.0 * w * w - 3.0) * var * var;
        check(DistSpec::Lognormal { mu, sigma: s }, mean, var, m4);
    }

    #[test]
    fn weibull_moments() {
        // Shape 2 (Rayleigh): mean = λ·Γ(1.5) = λ√π/2, var = λ²(1 − π/4).
        let l = 8.0;
        let mean = l * std::f64::consts::PI.sqrt() / 2.0;
        let var = l * l * (1.0 - std::f64::consts::PI / 4.0);
        // E[X⁴] = λ⁴Γ(3) = 2λ⁴; central m4 from raw moments.
        let (m1, m2, m3, m4r) = (mean, l * l, l.powi(3) * 1.329_340_388_179_137, 2.0 * l.powi(4));
        let m4 = m4r - 4.0 * m1 * m3 + 6.0 * m1 * m1 * m2 - 3.0 * m1.powi(4);
        check(DistSpec::Weibull { scale: l, shape: 2.0 }, mean, var, m4);
    }

    #[test]
    fn circle_is_uniform_on_0_360() {
        check(DistSpec::Circle, 180.0, 360.0 * 360.0 / 12.0, 360f64.powi(4) / 80.0);
    }

    #[test]
    fn cycle_follows_the_trial_index() {
        let d = DistSpec::Cycle { values: vec![1.0, 2.0, 3.0] }.validate().unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let xs: Vec<f64> = (0..7).map(|i| d.sample(&mut rng, i)).collect();
        assert_eq!(xs, vec![1.0, 2.0, 3.0, 1.0, 2.0, 3.0, 1.0]);
    }

    #[test]
    fn invalid_parameters_name_their_key() {
        let e = DistSpec::Uniform { min: 5.0, max: 3.0 }.validate().unwrap_err();
        assert_eq!(e.key, "max");
        let e = DistSpec::Normal { mean: 0.0, std: -1.0, min: None, max: None }.validate().unwrap_err();
        assert_eq!(e.key, "std");
        let e = DistSpec::Normal { mean: 0.0, std: 1.0, min: Some(50.0), max: Some(60.0) }.validate().unwrap_err();
        assert_eq!(e.key, "min");
        let e = DistSpec::Weibull { scale: 0.0, shape: 2.0 }.validate().unwrap_err();
        assert_eq!(e.key, "scale");
        let e = DistSpec::Cycle { values: vec![] }.validate().unwrap_err();
        assert_eq!(e.key, "values");
    }

    #[test]
    fn normal_cdf_is_accurate_enough() {
        assert!((normal_cdf(0.0) - 0.5).abs() < 1e-7);
        assert!((normal_cdf(1.959_963_985) - 0.975).abs() < 1e-6);
        assert!((normal_cdf(-3.0) - 0.001_349_898).abs() < 1e-7);
    }
}
