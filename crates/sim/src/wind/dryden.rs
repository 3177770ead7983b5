//! Dryden turbulence, low-altitude model (MIL-F-8785C / MIL-HDBK-1797), horizontal
//! components only (the w component is unused in the plane).
//!
//! Forming filters driven by unit-intensity white noise, τ = L/V (MIL-HDBK-1797):
//!
//! ```text
//! H_u(s) = σ_u·√(2τ_u)/(1 + τ_u·s)                    R_u(ξ) = σ_u²·e^(−ξ/L_u)
//! H_v(s) = σ_v·√τ_v·(1 + √3·τ_v·s)/(1 + τ_v·s)²       R_v(ξ) = σ_v²·(1 − ξ/(2L_v))·e^(−ξ/L_v)
//! ```
//!
//! discretised **exactly** for the fixed step Δt (docs/modelling-choices.md
//! M20): u is an Ornstein–Uhlenbeck process, u_{k+1} = a·u_k +
//! σ_u·√(1 − a²)·η_k with a = e^(−Δt/τ_u); v is the critically damped
//! two-state realisation x_{k+1} = Φ·x_k + chol(Q_d)·ξ_k, y = C·x. Both start
//! in their stationary distribution, so there is no transient and the
//! statistics do not depend on Δt (an Euler step or a start at zero would
//! make them). The filters run on the trial's time grid at the *nominal*
//! airspeed, so the gust history is a function of time only and every law of
//! a trial flies the same field.
//!
//! Scale lengths and intensities from altitude (MIL-F-8785C low-altitude
//! model, h in feet, clipped below at 10 ft as JSBSim's `FGWinds.cpp` does):
//! L_u = L_v = h/(0.177 + 0.000823·h)^1.2,
//! σ_w = 0.1·W20, σ_u = σ_v = σ_w/(0.177 + 0.000823·h)^0.4.

use crate::noise::GaussianSource;
use crosswind_core::{InvalidParameter, Vec2};
use serde::{Deserialize, Serialize};

const FT: f64 = 0.3048;
const KT: f64 = 0.514_444;

/// MIL-F-8785C severity, as the wind speed at 20 ft (W20).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// W20 = 15 kt.
    Light,
    /// W20 = 30 kt.
    Moderate,
    /// W20 = 45 kt.
    Severe,
}

impl Severity {
    /// W20, m/s.
    pub fn w20_mps(self) -> f64 {
        KT * match self {
            Severity::Light => 15.0,
            Severity::Moderate => 30.0,
            Severity::Severe => 45.0,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Light => "light",
            Severity::Moderate => "moderate",
            Severity::Severe => "severe",
        }
    }
}

fn altitude_ft(altitude_m: f64) -> f64 {
    (altitude_m / FT).max(10.0)
}

/// L_u = L_v at low altitude (MIL-F-8785C), m.
pub fn low_altitude_length_m(altitude_m: f64) -> f64 {
    let h = altitude_ft(altitude_m);
    h / (0.177 + 0.000823 * h).powf(1.2) * FT
}

/// σ_u/σ_w = σ_v/σ_w at low altitude (MIL-F-8785C).
pub fn low_altitude_sigma_ratio(altitude_m: f64) -> f64 {
    let h = altitude_ft(altitude_m);
    1.0 / (0.177 + 0.000823 * h).powf(0.4)
}

/// Intensities and scale lengths of the two horizontal components.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenParams {
    /// σ_u (along the mean wind), m/s.
    pub sigma_u_mps: f64,
    /// σ_v (lateral), m/s.
    pub sigma_v_mps: f64,
    pub length_u_m: f64,
    pub length_v_m: f64,
    /// Airspeed that converts lengths to times (τ = L/V), m/s.
    pub airspeed_mps: f64,
}

impl DrydenParams {
    /// Low-altitude model from W20 (σ_w = 0.1·W20) and altitude.
    pub fn low_altitude(altitude_m: f64, w20_mps: f64, airspeed_mps: f64) -> Self {
        let sigma = 0.1 * w20_mps * low_altitude_sigma_ratio(altitude_m);
        Self::with_sigma(altitude_m, sigma, airspeed_mps)
    }

    /// σ_u = σ_v = `sigma_mps`, scale lengths from altitude.
    pub fn with_sigma(altitude_m: f64, sigma_mps: f64, airspeed_mps: f64) -> Self {
        let l = low_altitude_length_m(altitude_m);
        Self { sigma_u_mps: sigma_mps, sigma_v_mps: sigma_mps, length_u_m: l, length_v_m: l, airspeed_mps }
    }

    fn validate(&self) -> Result<(), InvalidParameter> {
        InvalidParameter::require_positive("turbulence.length_u_m", self.length_u_m)?;
        InvalidParameter::require_positive("turbulence.length_v_m", self.length_v_m)?;
        InvalidParameter::require_positive("turbulence.airspeed_mps", self.airspeed_mps)?;
        InvalidParameter::require_non_negative("turbulence.sigma_u_mps", self.sigma_u_mps)?;
        InvalidParameter::require_non_negative("turbulence.sigma_v_mps", self.sigma_v_mps)?;
        Ok(())
    }
}

/// ∫₀^Δ sⁿ·e^(−k·s) ds for n = 0, 1, 2, without cancellation for small kΔ:
/// Iₙ = n!/k^(n+1) · e^(−x)·Σ_{j>n} x^j/j!, x = kΔ (the regularised lower
/// incomplete gamma function, whose series has only positive terms).
fn exp_moments(k: f64, delta: f64) -> [f64; 3] {
    let x = k * delta;
    let mut out = [0.0; 3];
    for (n, o) in out.iter_mut().enumerate() {
        let fact = [1.0, 1.0, 2.0][n];
        let tail = if x > 2.0 {
            // Direct: 1 − e^(−x)·Σ_{j≤n} x^j/j! (no cancellation worth the name here).
            let mut partial = 0.0;
            let mut term = 1.0;
            for j in 0..=n {
                if j > 0 {
                    term *= x / j as f64;
                }
                partial += term;
            }
            1.0 - (-x).exp() * partial
        } else {
            let mut term = 1.0;
            for j in 1..=n + 1 {
                term *= x / j as f64;
            }
            let mut sum = 0.0;
            let mut j = n + 1;
            while term > 1e-18 * sum || sum == 0.0 {
                sum += term;
                j += 1;
                term *= x / j as f64;
                if j > 200 {
                    break;
                }
            }
            (-x).exp() * sum
        };
        *o = fact / k.powi(n as i32 + 1) * tail;
    }
    out
}

/// The exact one-step maps of the two filters for one Δt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrydenDiscretisation {
    /// u: a = e^(−Δt/τ_u) and the noise gain σ_u·√(1 − a²).
    pub a_u: f64,
    pub b_u: f64,
    /// v: Φ = e^(AΔt), chol(Q_d) = [[l11, 0], [l21, l22]], output C = [c1, c2].
    pub phi: [[f64; 2]; 2],
    pub l11: f64,
    pub l21: f64,
    pub l22: f64,
    pub c1: f64,
    pub c2: f64,
    /// Stationary standard deviations of the two states: τ^(3/2)/2, τ^(1/2)/2.
    pub x_sd: [f64; 2],
}

impl DrydenDiscretisation {
    /// The exact transition Φ and noise covariance Q_d for step `dt_s`.
    pub fn new(p: &DrydenParams, dt_s: f64) -> Self {
        let tau_u = p.length_u_m / p.airspeed_mps;
        let a_u = (-dt_s / tau_u).exp();
        // 1 − a² = −expm1(−2Δt/τ), accurate for small steps.
        let b_u = p.sigma_u_mps * (-(-2.0 * dt_s / tau_u).exp_m1()).sqrt();
        let tau = p.length_v_m / p.airspeed_mps;
        let r = dt_s / tau;
        let e = (-r).exp();
        let phi = [[e * (1.0 + r), e * dt_s], [-e * dt_s / (tau * tau), e * (1.0 - r)]];
        let [i0, i1, i2] = exp_moments(2.0 / tau, dt_s);
        let q11 = i2;
        let q12 = i1 - i2 / tau;
        let q22 = i0 - 2.0 * i1 / tau + i2 / (tau * tau);
        let l11 = q11.sqrt();
        let l21 = q12 / l11;
        let l22 = (q22 - l21 * l21).max(0.0).sqrt();
        let s = p.sigma_v_mps;
        Self {
            a_u,
            b_u,
            phi,
            l11,
            l21,
            l22,
            c1: s * tau.powf(-1.5),
            c2: 3f64.sqrt() * s / tau.sqrt(),
            x_sd: [0.5 * tau.powf(1.5), 0.5 * tau.sqrt()],
        }
    }
}

/// Dryden gust velocity in the plane, stepped once per simulation step.
///
/// `u` lies along `along` (the mean-wind direction at the start of the
/// trial), `v` along its left normal. `G` supplies the white noise, one
/// stream per component; the pristine sources are kept so that
/// [`DrydenTurbulence::reset`] replays exactly the same history.
#[derive(Debug, Clone)]
pub struct DrydenTurbulence<G> {
    params: DrydenParams,
    disc: DrydenDiscretisation,
    dt_s: f64,
    along: Vec2,
    initial: (G, G),
    noise_u: G,
    noise_v: G,
    u: f64,
    x: [f64; 2],
    /// Step index the state belongs to; `None` before the first evaluation.
    k: Option<u64>,
}

impl<G: GaussianSource + Clone> DrydenTurbulence<G> {
    /// `along_rad`: direction of the u component (the mean wind's, CCW from +x).
    pub fn new(
        params: DrydenParams,
        dt_s: f64,
        along_rad: f64,
        noise_u: G,
        noise_v: G,
    ) -> Result<Self, InvalidParameter> {
        params.validate()?;
        InvalidParameter::require_positive("dt_s", dt_s)?;
        Ok(Self {
            params,
            disc: DrydenDiscretisation::new(&params, dt_s),
            dt_s,
            along: Vec2::from_angle(along_rad),
            initial: (noise_u.clone(), noise_v.clone()),
            noise_u,
            noise_v,
            u: 0.0,
            x: [0.0; 2],
            k: None,
        })
    }

    pub fn params(&self) -> &DrydenParams {
        &self.params
    }

    /// Back to t = 0: the same noise, hence the same history, again.
    pub fn reset(&mut self) {
        self.noise_u = self.initial.0.clone();
        self.noise_v = self.initial.1.clone();
        self.k = None;
    }

    #[inline]
    fn step(&mut self) {
        let d = &self.disc;
        self.u = d.a_u * self.u + d.b_u * self.noise_u.next_standard_normal();
        let (z1, z2) = (self.noise_v.next_standard_normal(), self.noise_v.next_standard_normal());
        let [x1, x2] = self.x;
        self.x = [
            d.phi[0][0] * x1 + d.phi[0][1] * x2 + d.l11 * z1,
            d.phi[1][0] * x1 + d.phi[1][1] * x2 + d.l21 * z1 + d.l22 * z2,
        ];
    }

    /// (u, v) gust components at `time_s` (advanced to step round(t/Δt)).
    #[inline]
    pub fn components_mps(&mut self, time_s: f64) -> (f64, f64) {
        let target = (time_s / self.dt_s).round().max(0.0) as u64;
        match self.k {
            None => {
                // Stationary start (docs/modelling-choices.md M20).
                self.u = self.params.sigma_u_mps * self.noise_u.next_standard_normal();
                self.x = [
                    self.disc.x_sd[0] * self.noise_v.next_standard_normal(),
                    self.disc.x_sd[1] * self.noise_v.next_standard_normal(),
                ];
                for _ in 0..target {
                    self.step();
                }
            }
            Some(k) => {
                for _ in k..target {
                    self.step();
                }
            }
        }
        self.k = Some(target.max(self.k.unwrap_or(0)));
        (self.u, self.disc.c1 * self.x[0] + self.disc.c2 * self.x[1])
    }

    /// Gust velocity in the plan frame, m/s.
    #[inline]
    pub fn velocity_mps(&mut self, time_s: f64) -> Vec2 {
        let (u, v) = self.components_mps(time_s);
        self.along * u + self.along.perp() * v
    }

    /// The history a trial's step loop reads, precomputed: sample k is
    /// [`Self::velocity_mps`] at t = k·`dt_s` (the step loop's time, the
    /// same product), for k = 0 ..= `steps` (the last: the final state's,
    /// which an observer sees). The turbulence is a function of time only,
    /// so one series serves every law of the trial (the SIMD lane groups,
    /// `crate::lanes`). Starts from and leaves the model reset.
    pub fn velocity_series(&mut self, dt_s: f64, steps: u64) -> Vec<Vec2> {
        self.reset();
        let series = (0..=steps).map(|k| self.velocity_mps(k as f64 * dt_s)).collect();
        self.reset();
        series
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::SplitMixGaussian;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn scale_lengths_and_intensities_match_the_reference_table() {
        // The MIL-F-8785C low-altitude formulas at three heights: h [m] → L_u = L_v [m], σ_u/σ_w.
        for (h, l, ratio) in [
            (10.0, 67.4, 1.889),
            (20.0, 116.1, 1.797),
            (50.0, 202.3, 1.593),
            (100.0, 262.8, 1.380),
            (200.0, 298.1, 1.142),
            (300.0, 304.7, 1.005),
        ] {
            assert!(close(low_altitude_length_m(h), l, 0.05), "{h}: {}", low_altitude_length_m(h));
            assert!(close(low_altitude_sigma_ratio(h), ratio, 0.0005), "{h}: {}", low_altitude_sigma_ratio(h));
        }
        // Severity at 100 m: σ_u = 1.065 / 2.130 / 3.195 m/s.
        for (s, sigma) in [(Severity::Light, 1.065), (Severity::Moderate, 2.130), (Severity::Severe, 3.195)] {
            let p = DrydenParams::low_altitude(100.0, s.w20_mps(), 20.0);
            assert!(close(p.sigma_u_mps, sigma, 0.001), "{s:?}: {}", p.sigma_u_mps);
            assert_eq!(p.sigma_u_mps, p.sigma_v_mps);
        }
        // τ_u at 100 m for V = 15 / 25 m/s: 17.5 / 10.5 s.
        assert!(close(low_altitude_length_m(100.0) / 15.0, 17.5, 0.05));
        assert!(close(low_altitude_length_m(100.0) / 25.0, 10.5, 0.05));
    }

    #[test]
    fn discretisation_matches_the_reference_numbers() {
        // a = exp(−Δt·V/L_u): Δt = 0.01 s, V = 20 m/s, h = 100 m → a = 0.999239, √(1 − a²) = 0.038999.
        let p = DrydenParams::with_sigma(100.0, 1.0, 20.0);
        let d = DrydenDiscretisation::new(&p, 0.01);
        assert!(close(d.a_u, 0.999239, 1e-6), "{}", d.a_u);
        assert!(close(d.b_u, 0.038999, 1e-6), "{}", d.b_u);
    }

    #[test]
    fn stationary_covariance_is_a_fixed_point_of_the_discrete_map() {
        // P = Φ·P·Φᵀ + Q_d with P = diag(τ³/4, τ/4): the stationary start stays stationary.
        for dt in [0.001, 0.01, 0.1, 3.0] {
            let p = equal_scales();
            let d = DrydenDiscretisation::new(&p, dt);
            let pd = [d.x_sd[0] * d.x_sd[0], d.x_sd[1] * d.x_sd[1]];
            let f = d.phi;
            let q = [[d.l11 * d.l11, d.l11 * d.l21], [d.l11 * d.l21, d.l21 * d.l21 + d.l22 * d.l22]];
            for i in 0..2 {
                for j in 0..2 {
                    let fpf = f[i][0] * pd[0] * f[j][0] + f[i][1] * pd[1] * f[j][1];
                    let want = if i == j { pd[i] } else { 0.0 };
                    let got = fpf + q[i][j];
                    assert!((got - want).abs() <= 1e-12 * pd[0].max(1.0), "dt {dt} ({i},{j}): {got} vs {want}");
                }
            }
            // And y = C·x has variance σ².
            let var_y = d.c1 * d.c1 * pd[0] + d.c2 * d.c2 * pd[1];
            assert!((var_y - 2.25).abs() < 1e-12, "{var_y}");
            // u: a² σ² + b² = σ².
            assert!((d.a_u * d.a_u * 2.25 + d.b_u * d.b_u - 2.25).abs() < 1e-12);
        }
    }

    /// σ = 1.5 m/s and L = 100 m on both axes at 20 m/s: the two filters'
    /// time constants (5 s) are far above every step tested.
    fn equal_scales() -> DrydenParams {
        DrydenParams { sigma_u_mps: 1.5, sigma_v_mps: 1.5, length_u_m: 100.0, length_v_m: 100.0, airspeed_mps: 20.0 }
    }

    /// Variance and normalised autocorrelation at the given lags (in steps).
    fn statistics(dt: f64, steps: usize, seed: u64, lags: &[usize]) -> [(f64, Vec<f64>); 2] {
        let p = equal_scales();
        let mut t =
            DrydenTurbulence::new(p, dt, 0.0, SplitMixGaussian::new(seed), SplitMixGaussian::new(seed ^ 0xABCD))
                .unwrap();
        let (mut us, mut vs) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
        for k in 0..steps {
            let (u, v) = t.components_mps(k as f64 * dt);
            us.push(u);
            vs.push(v);
        }
        [&us, &vs].map(|x| {
            let n = x.len();
            let mean = x.iter().sum::<f64>() / n as f64;
            let var = x.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / n as f64;
            let acf = lags
                .iter()
                .map(|&l| (0..n - l).map(|i| (x[i] - mean) * (x[i + l] - mean)).sum::<f64>() / ((n - l) as f64 * var))
                .collect();
            (var, acf)
        })
    }

    #[test]
    fn variance_and_autocorrelation_follow_the_dryden_model() {
        // σ = 1.5 m/s, L = 100 m, V = 20 m/s: τ = 5 s. 4·10⁶ steps of 0.01 s
        // (8000 τ). Lags 1, 2.5, 5, 10 s, i.e. ξ/L = 0.2, 0.5, 1, 2.
        let lags_s = [1.0, 2.5, 5.0, 10.0];
        let theory_u = |x: f64| (-x).exp();
        let theory_v = |x: f64| (1.0 - 0.5 * x) * (-x).exp();
        let mut by_dt = Vec::new();
        for (dt, steps) in [(0.01f64, 4_000_000), (0.005, 8_000_000)] {
            let lags: Vec<usize> = lags_s.iter().map(|s| (s / dt).round() as usize).collect();
            let [(var_u, acf_u), (var_v, acf_v)] = statistics(dt, steps, 11, &lags);
            assert!((var_u / 2.25 - 1.0).abs() < 0.05, "dt {dt}: var_u {var_u}");
            assert!((var_v / 2.25 - 1.0).abs() < 0.05, "dt {dt}: var_v {var_v}");
            for (i, s) in lags_s.iter().enumerate() {
                let x = s / 5.0;
                assert!((acf_u[i] - theory_u(x)).abs() < 0.03, "dt {dt} lag {s}: u {} vs {}", acf_u[i], theory_u(x));
                assert!((acf_v[i] - theory_v(x)).abs() < 0.03, "dt {dt} lag {s}: v {} vs {}", acf_v[i], theory_v(x));
            }
            eprintln!("dt {dt}: var_u {var_u:.4} var_v {var_v:.4} (σ² = 2.25); acf_u {acf_u:.4?} acf_v {acf_v:.4?}");
            by_dt.push((var_u, var_v));
        }
        // The exact discretisation has no step dependence: both steps agree
        // to within the sampling error.
        assert!((by_dt[0].0 / by_dt[1].0 - 1.0).abs() < 0.05 && (by_dt[0].1 / by_dt[1].1 - 1.0).abs() < 0.05);
    }

    #[test]
    fn starts_stationary_not_at_zero() {
        // Over many independent realisations the value at t = 0 already has variance σ².
        let p = DrydenParams {
            sigma_u_mps: 2.0,
            sigma_v_mps: 2.0,
            length_u_m: 262.8,
            length_v_m: 262.8,
            airspeed_mps: 25.0,
        };
        let n = 40_000;
        let (mut su, mut sv) = (0.0, 0.0);
        for i in 0..n {
            let mut t =
                DrydenTurbulence::new(p, 0.01, 0.0, SplitMixGaussian::new(2 * i), SplitMixGaussian::new(2 * i + 1))
                    .unwrap();
            let (u, v) = t.components_mps(0.0);
            su += u * u;
            sv += v * v;
        }
        assert!((su / n as f64 / 4.0 - 1.0).abs() < 0.03, "{}", su / n as f64);
        assert!((sv / n as f64 / 4.0 - 1.0).abs() < 0.03, "{}", sv / n as f64);
    }

    #[test]
    fn reset_replays_the_same_history_and_components_are_rotated() {
        let p = DrydenParams::low_altitude(100.0, Severity::Moderate.w20_mps(), 25.0);
        let mut t = DrydenTurbulence::new(p, 0.01, 1.0, SplitMixGaussian::new(5), SplitMixGaussian::new(6)).unwrap();
        let first: Vec<Vec2> = (0..500).map(|k| t.velocity_mps(k as f64 * 0.01)).collect();
        t.reset();
        let again: Vec<Vec2> = (0..500).map(|k| t.velocity_mps(k as f64 * 0.01)).collect();
        assert_eq!(first, again);
        // Calling twice at the same time does not advance the filters.
        let w = t.velocity_mps(4.99);
        assert_eq!(w, again[499]);
        // u lies along the mean-wind direction (1 rad), v to its left.
        t.reset();
        let (u, v) = t.components_mps(0.0);
        t.reset();
        let w = t.velocity_mps(0.0);
        let along = Vec2::from_angle(1.0);
        assert!((w.dot(along) - u).abs() < 1e-12 && (w.dot(along.perp()) - v).abs() < 1e-12);
    }
}
