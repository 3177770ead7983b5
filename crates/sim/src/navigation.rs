//! What the guidance law is told about where the aircraft is and how it
//! moves over the ground (issue #5 item 7).
//!
//! The paper's laws read the true position and ground velocity. A real
//! autopilot reads a navigation solution (GNSS/INS) with errors, and laws
//! that differentiate the cross-track error or project the ground velocity
//! (LQR's ḋ, NLGL's L1 point, NPFG's bearing feasibility) react to them
//! differently — which is what a robustness campaign wants to see.
//!
//! The metrics always use the truth: noise changes what the law does, not
//! how the flight is scored.

use crate::noise::GaussianSource;
use crosswind_core::{InvalidParameter, Vec2};

/// Source of the navigation solution a law reads.
pub trait Navigation {
    /// The measured (position, ground velocity) for the step at `time_s`,
    /// given the truth, or `None` when the measurement is the truth (the
    /// loop then reuses the path frame it already computed). Called once
    /// per step, with non-decreasing times.
    fn measure(&mut self, time_s: f64, position_m: Vec2, ground_velocity_mps: Vec2) -> Option<(Vec2, Vec2)>;

    /// Returns to the state at t = 0, so that every law of a trial sees the
    /// same error history (common random numbers).
    fn reset(&mut self) {}
}

/// The paper's perfect knowledge.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PerfectNavigation;

impl Navigation for PerfectNavigation {
    #[inline(always)]
    fn measure(&mut self, _time_s: f64, _position_m: Vec2, _ground_velocity_mps: Vec2) -> Option<(Vec2, Vec2)> {
        None
    }
}

/// Absent noise is perfect navigation: lets a campaign switch the effect by
/// configuration without a second monomorphised loop.
impl<N: Navigation> Navigation for Option<N> {
    #[inline(always)]
    fn measure(&mut self, time_s: f64, position_m: Vec2, ground_velocity_mps: Vec2) -> Option<(Vec2, Vec2)> {
        match self {
            Some(n) => n.measure(time_s, position_m, ground_velocity_mps),
            None => None,
        }
    }
    fn reset(&mut self) {
        if let Some(n) = self {
            n.reset()
        }
    }
}

/// One step's navigation error: what the solution adds to the true
/// position and ground velocity (`NavigationNoise::measure` returns
/// p + position_m and v_ground + velocity_mps).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NavigationError {
    pub position_m: Vec2,
    pub velocity_mps: Vec2,
}

/// Error statistics of the navigation solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavigationNoiseParams {
    /// Standard deviation of each horizontal position component, m.
    pub position_sigma_m: f64,
    /// Standard deviation of each ground-velocity component, m/s.
    pub velocity_sigma_mps: f64,
    /// Correlation time of both errors, s; 0 = white (independent every step).
    pub correlation_time_s: f64,
}

impl NavigationNoiseParams {
    pub fn validate(&self) -> Result<(), InvalidParameter> {
        InvalidParameter::require_non_negative("position_sigma_m", self.position_sigma_m)?;
        InvalidParameter::require_non_negative("velocity_sigma_mps", self.velocity_sigma_mps)?;
        InvalidParameter::require_non_negative("correlation_time_s", self.correlation_time_s)?;
        Ok(())
    }
}

/// Gaussian navigation errors, each component a first-order Gauss–Markov
/// process e' = −e/τ + w (white when τ = 0).
///
/// Exact discretisation for the fixed step (the same construction as the
/// Dryden u filter, docs/modelling-choices.md M20): e_k = a·e_{k−1} + σ·√(1 − a²)·ξ_k with
/// a = e^(−Δt/τ), started in the stationary distribution e_0 = σ·ξ_0, so
/// the error variance is σ² at every step and for every Δt. With τ = 0,
/// a = 0 and the errors are independent N(0, σ²) draws per step.
///
/// Position and velocity errors are drawn independently, from two streams
/// (x then y component per step); GNSS position and velocity errors are in
/// truth correlated, which this model does not claim to capture.
#[derive(Debug, Clone)]
pub struct NavigationNoise<G> {
    params: NavigationNoiseParams,
    a: f64,
    /// σ·√(1 − a²) for position and velocity.
    b_position: f64,
    b_velocity: f64,
    position: G,
    velocity: G,
    initial: (G, G),
    error_position_m: Vec2,
    error_velocity_mps: Vec2,
    started: bool,
}

impl<G: GaussianSource + Clone> NavigationNoise<G> {
    pub fn new(params: NavigationNoiseParams, dt_s: f64, position: G, velocity: G) -> Result<Self, InvalidParameter> {
        params.validate()?;
        InvalidParameter::require_positive("dt_s", dt_s)?;
        let (a, one_minus_a2) = if params.correlation_time_s > 0.0 {
            let r = dt_s / params.correlation_time_s;
            // 1 − a² = −expm1(−2Δt/τ), accurate when Δt ≪ τ.
            ((-r).exp(), -(-2.0 * r).exp_m1())
        } else {
            (0.0, 1.0)
        };
        let s = one_minus_a2.sqrt();
        Ok(Self {
            params,
            a,
            b_position: params.position_sigma_m * s,
            b_velocity: params.velocity_sigma_mps * s,
            initial: (position.clone(), velocity.clone()),
            position,
            velocity,
            error_position_m: Vec2::ZERO,
            error_velocity_mps: Vec2::ZERO,
            started: false,
        })
    }

    pub fn params(&self) -> &NavigationNoiseParams {
        &self.params
    }

    fn draw(g: &mut G) -> Vec2 {
        let x = g.next_standard_normal();
        Vec2::new(x, g.next_standard_normal())
    }

    /// The next step's errors (one [`Navigation::measure`] call's draws and
    /// Gauss–Markov update).
    #[inline]
    fn next_error(&mut self) -> NavigationError {
        let (xp, xv) = (Self::draw(&mut self.position), Self::draw(&mut self.velocity));
        if self.started {
            self.error_position_m = self.error_position_m * self.a + xp * self.b_position;
            self.error_velocity_mps = self.error_velocity_mps * self.a + xv * self.b_velocity;
        } else {
            self.error_position_m = xp * self.params.position_sigma_m;
            self.error_velocity_mps = xv * self.params.velocity_sigma_mps;
            self.started = true;
        }
        NavigationError { position_m: self.error_position_m, velocity_mps: self.error_velocity_mps }
    }

    /// The errors of measurements 0 ..= `steps` after a reset: what
    /// [`Navigation::measure`] adds at step k (one call per step the trial
    /// flies) and, at index (steps flown), at the final sample (the loop's
    /// one more call). The errors do not depend on the truth or the time,
    /// so one series serves every law of the trial (the SIMD lane groups,
    /// `crate::lanes`, as `DrydenTurbulence::velocity_series`). Starts from
    /// and leaves the model reset.
    pub fn error_series(&mut self, steps: u64) -> Vec<NavigationError> {
        self.reset();
        let series = (0..=steps).map(|_| self.next_error()).collect();
        self.reset();
        series
    }
}

impl<G: GaussianSource + Clone> Navigation for NavigationNoise<G> {
    #[inline]
    fn measure(&mut self, _time_s: f64, position_m: Vec2, ground_velocity_mps: Vec2) -> Option<(Vec2, Vec2)> {
        let e = self.next_error();
        Some((position_m + e.position_m, ground_velocity_mps + e.velocity_mps))
    }

    fn reset(&mut self) {
        self.position = self.initial.0.clone();
        self.velocity = self.initial.1.clone();
        self.started = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::SplitMixGaussian;

    fn noise(sigma_p: f64, sigma_v: f64, tau: f64, dt: f64) -> NavigationNoise<SplitMixGaussian> {
        let p =
            NavigationNoiseParams { position_sigma_m: sigma_p, velocity_sigma_mps: sigma_v, correlation_time_s: tau };
        NavigationNoise::new(p, dt, SplitMixGaussian::new(11), SplitMixGaussian::new(12)).unwrap()
    }

    /// Errors of `n` steps: (position x, position y, velocity x, velocity y).
    fn errors(nav: &mut NavigationNoise<SplitMixGaussian>, n: usize, dt: f64) -> [Vec<f64>; 4] {
        let mut out: [Vec<f64>; 4] = Default::default();
        let truth_p = Vec2::new(100.0, -50.0);
        let truth_v = Vec2::new(20.0, 5.0);
        for k in 0..n {
            let (p, v) = nav.measure(k as f64 * dt, truth_p, truth_v).unwrap();
            let (ep, ev) = (p - truth_p, v - truth_v);
            for (c, e) in out.iter_mut().zip([ep.x, ep.y, ev.x, ev.y]) {
                c.push(e);
            }
        }
        out
    }

    fn variance(x: &[f64]) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64
    }

    fn autocorrelation(x: &[f64], lag: usize) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let c0: f64 = x.iter().map(|v| (v - m) * (v - m)).sum();
        let c: f64 = x.iter().zip(&x[lag..]).map(|(a, b)| (a - m) * (b - m)).sum();
        c / c0
    }

    #[test]
    fn perfect_navigation_is_the_truth() {
        assert_eq!(PerfectNavigation.measure(0.0, Vec2::new(1.0, 2.0), Vec2::new(3.0, 4.0)), None);
        assert_eq!(None::<PerfectNavigation>.measure(0.0, Vec2::ZERO, Vec2::ZERO), None);
    }

    #[test]
    fn white_errors_have_the_given_variance_and_no_memory() {
        let dt = 0.01;
        let e = errors(&mut noise(2.0, 0.3, 0.0, dt), 200_000, dt);
        for (c, sigma) in e.iter().zip([2.0, 2.0, 0.3, 0.3]) {
            let ratio = variance(c) / (sigma * sigma);
            assert!((ratio - 1.0).abs() < 0.02, "variance ratio {ratio}");
            assert!(autocorrelation(c, 1).abs() < 0.01);
        }
        // Position x and velocity x come from different streams.
        let cross: f64 = e[0].iter().zip(&e[2]).map(|(a, b)| a * b).sum::<f64>() / e[0].len() as f64 / (2.0 * 0.3);
        assert!(cross.abs() < 0.01, "{cross}");
    }

    #[test]
    fn gauss_markov_errors_follow_the_exponential_autocorrelation() {
        // R(τ_lag) = exp(−τ_lag/τ), variance σ² whatever the step.
        let tau = 2.0;
        for dt in [0.01, 0.005] {
            // 10 000 correlation times: the sample variance is then within ±1.4 % (1σ).
            let steps = (20_000.0 / dt) as usize;
            let e = errors(&mut noise(1.5, 0.2, tau, dt), steps, dt);
            for (c, sigma) in e.iter().zip([1.5, 1.5, 0.2, 0.2]) {
                let ratio = variance(c) / (sigma * sigma);
                assert!((ratio - 1.0).abs() < 0.05, "dt {dt}: variance ratio {ratio}");
                for lag_s in [0.5, 1.0, 2.0] {
                    let r = autocorrelation(c, (lag_s / dt).round() as usize);
                    let expected = (-lag_s / tau).exp();
                    assert!((r - expected).abs() < 0.05, "dt {dt} lag {lag_s}: {r} vs {expected}");
                }
            }
        }
    }

    #[test]
    fn starts_stationary_not_at_zero() {
        // Across independent realisations the first error already has variance σ².
        let p = NavigationNoiseParams { position_sigma_m: 3.0, velocity_sigma_mps: 0.5, correlation_time_s: 10.0 };
        let first: Vec<f64> = (0..20_000u64)
            .map(|s| {
                let mut n =
                    NavigationNoise::new(p, 0.01, SplitMixGaussian::new(2 * s + 1), SplitMixGaussian::new(2 * s + 2))
                        .unwrap();
                n.measure(0.0, Vec2::ZERO, Vec2::ZERO).unwrap().0.x
            })
            .collect();
        let ratio = variance(&first) / 9.0;
        assert!((ratio - 1.0).abs() < 0.05, "{ratio}");
    }

    #[test]
    fn reset_replays_the_same_errors() {
        let dt = 0.01;
        let mut n = noise(1.0, 0.1, 1.0, dt);
        let a = errors(&mut n, 1000, dt);
        n.reset();
        let b = errors(&mut n, 1000, dt);
        assert_eq!(a, b);
    }

    #[test]
    fn the_error_series_is_what_measure_adds_at_every_step() {
        // White and correlated, σ = 0 too; awkward truths (−0, huge, tiny).
        let truths = [
            (Vec2::new(-0.0, 0.0), Vec2::new(0.0, -0.0)),
            (Vec2::new(1e300, -3.5), Vec2::new(-1e-310, 25.0)),
            (Vec2::new(100.0, -50.0), Vec2::new(20.0, 5.0)),
        ];
        for (sp, sv, tau) in [(2.0, 0.3, 0.0), (1.5, 0.2, 2.0), (0.0, 0.0, 0.0), (0.0, 0.4, 0.7)] {
            let dt = 0.01;
            let mut n = noise(sp, sv, tau, dt);
            n.measure(0.0, Vec2::ZERO, Vec2::ZERO);
            let series = n.error_series(500);
            assert_eq!(series.len(), 501);
            // Left reset: the next measurement is the series' first.
            for (k, e) in series.iter().enumerate() {
                let (p, v) = truths[k % truths.len()];
                let (pm, vm) = n.measure(k as f64 * dt, p, v).unwrap();
                let (want_p, want_v) = (p + e.position_m, v + e.velocity_mps);
                let b = |x: Vec2| (x.x.to_bits(), x.y.to_bits());
                assert_eq!((b(pm), b(vm)), (b(want_p), b(want_v)), "σ {sp} {sv} τ {tau}: step {k}");
            }
        }
    }

    #[test]
    fn zero_sigma_is_the_truth_and_negative_is_refused() {
        let dt = 0.01;
        let e = errors(&mut noise(0.0, 0.0, 0.0, dt), 100, dt);
        assert!(e.iter().flatten().all(|&x| x == 0.0));
        let p = NavigationNoiseParams { position_sigma_m: -1.0, velocity_sigma_mps: 0.0, correlation_time_s: 0.0 };
        assert!(NavigationNoise::new(p, dt, SplitMixGaussian::new(1), SplitMixGaussian::new(2)).is_err());
    }
}
