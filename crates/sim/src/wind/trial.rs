//! The campaign's full per-trial wind: a time-varying mean, discrete gusts,
//! optional Dryden turbulence, and the (possibly wrong) estimate the law sees.
//!
//! With a steady mean, no turbulence and no estimate error it computes
//! exactly what [`SteadyWithGusts`](super::SteadyWithGusts) computes, in the
//! same order (bit-identical; a test checks it).

use super::WindModel;
use super::dryden::DrydenTurbulence;
use super::gust::OneMinusCosineGust;
use crate::noise::GaussianSource;
use crate::simulate::SimConfig;
use crosswind_core::Vec2;

/// The mean wind as a function of time (docs/modelling-choices.md M18).
#[derive(Debug, Clone, PartialEq)]
pub enum MeanWind {
    /// The paper's constant wind.
    Steady(Vec2),
    /// Piecewise constant, re-drawn every `period_s` (ECC 2013): segment k
    /// (k·T ≤ t < (k+1)·T) blows `segments[k]`; the last segment holds to the end.
    Redraw { period_s: f64, segments: Vec<Vec2> },
    /// Linear ramp of the speed, direction fixed (PX4 PR #21764: 5 → 20 m/s
    /// over 15 s): `from_mps` until `start_s`, `to_mps` from `start_s +
    /// duration_s` on, linear in between.
    Ramp { direction: Vec2, from_mps: f64, to_mps: f64, start_s: f64, duration_s: f64 },
}

/// Relative tolerance on segment boundaries: t = k·dt lands on k·T to
/// within rounding, and the switch must happen at that step, not one later.
const BOUNDARY_EPS: f64 = 1e-9;

impl MeanWind {
    #[inline]
    pub fn at(&self, time_s: f64) -> Vec2 {
        match self {
            MeanWind::Steady(w) => *w,
            MeanWind::Redraw { period_s, segments } => {
                let k = (time_s / period_s + BOUNDARY_EPS).floor().max(0.0) as usize;
                segments[k.min(segments.len() - 1)]
            }
            MeanWind::Ramp { direction, from_mps, to_mps, start_s, duration_s } => {
                let f = if *duration_s <= 0.0 {
                    if time_s >= *start_s { 1.0 } else { 0.0 }
                } else {
                    ((time_s - start_s) / duration_s).clamp(0.0, 1.0)
                };
                *direction * (from_mps + (to_mps - from_mps) * f)
            }
        }
    }

    /// The direction at t = 0 (the turbulence's along-wind axis), rad.
    pub fn initial_direction_rad(&self) -> f64 {
        match self {
            MeanWind::Steady(w) => w.angle(),
            MeanWind::Redraw { segments, .. } => segments[0].angle(),
            MeanWind::Ramp { direction, .. } => direction.angle(),
        }
    }
}

/// What the law is told about the wind (a bias and a first-order lag on the true wind): the true
/// wind through a first-order estimator lag, then scaled in magnitude and
/// rotated in direction.
///
/// ŵ_k = ŵ_{k−1} + (1 − e^(−Δt/τ))·(w_k − ŵ_{k−1}), ŵ_0 = w_0 (the exact
/// discretisation of τ·ŵ' = w − ŵ under a held w; the estimator has
/// converged when the trial starts); the law reads scale·R(bias)·ŵ_k.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindEstimateError {
    pub scale: f64,
    pub direction_bias_rad: f64,
    pub lag_s: f64,
    rotation: Vec2,
    gain: f64,
}

impl WindEstimateError {
    /// `lag_s = 0` is no lag.
    pub fn new(scale: f64, direction_bias_rad: f64, lag_s: f64, dt_s: f64) -> Self {
        let gain = if lag_s > 0.0 { -(-dt_s / lag_s).exp_m1() } else { 1.0 };
        Self { scale, direction_bias_rad, lag_s, rotation: Vec2::from_angle(direction_bias_rad), gain }
    }

    #[inline]
    fn bias(&self, w: Vec2) -> Vec2 {
        let r = self.rotation;
        Vec2::new(r.x * w.x - r.y * w.y, r.y * w.x + r.x * w.y) * self.scale
    }
}

/// Steady or time-varying mean + gusts + optional turbulence + estimate error.
#[derive(Debug, Clone)]
pub struct TrialWind<G> {
    pub mean: MeanWind,
    pub gusts: Vec<OneMinusCosineGust>,
    pub turbulence: Option<DrydenTurbulence<G>>,
    pub estimate: Option<WindEstimateError>,
    lagged: Option<Vec2>,
}

impl<G> TrialWind<G> {
    pub fn new(
        mean: MeanWind,
        gusts: Vec<OneMinusCosineGust>,
        turbulence: Option<DrydenTurbulence<G>>,
        estimate: Option<WindEstimateError>,
    ) -> Self {
        Self { mean, gusts, turbulence, estimate, lagged: None }
    }
}

impl<G: GaussianSource + Clone> TrialWind<G> {
    /// The turbulence this wind adds at every step of a trial flown with
    /// `config` and at its final state ([`DrydenTurbulence::velocity_series`]),
    /// `None` without turbulence; the model is left reset.
    pub fn turbulence_series(&mut self, config: &SimConfig) -> Option<Vec<Vec2>> {
        self.turbulence.as_mut().map(|t| t.velocity_series(config.dt_s(), config.steps()))
    }
}

impl<G: GaussianSource + Clone> WindModel for TrialWind<G> {
    #[inline]
    fn wind_mps(&mut self, time_s: f64, _position_m: Vec2) -> Vec2 {
        let mut w = self.mean.at(time_s);
        for g in &self.gusts {
            w += g.velocity_mps(time_s);
        }
        if let Some(t) = &mut self.turbulence {
            w += t.velocity_mps(time_s);
        }
        w
    }

    #[inline]
    fn estimate_mps(&mut self, _time_s: f64, true_wind_mps: Vec2) -> Vec2 {
        let Some(e) = &self.estimate else {
            return true_wind_mps;
        };
        let lagged = match self.lagged {
            None => true_wind_mps,
            Some(prev) => prev + (true_wind_mps - prev) * e.gain,
        };
        self.lagged = Some(lagged);
        e.bias(lagged)
    }

    fn reset(&mut self) {
        if let Some(t) = &mut self.turbulence {
            t.reset();
        }
        self.lagged = None;
    }

    #[inline]
    fn gust_speed_mps(&self, time_s: f64) -> f64 {
        super::gust_speed_of(&self.gusts, time_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::SplitMixGaussian;
    use crate::wind::dryden::{DrydenParams, Severity};
    use crate::wind::{GustShape, SteadyWithGusts};

    type W = TrialWind<SplitMixGaussian>;

    #[test]
    fn steady_without_extras_equals_steady_with_gusts_bit_for_bit() {
        let g = OneMinusCosineGust {
            onset_s: 1.0,
            duration_s: 2.3,
            amplitude_mps: 4.1,
            direction: Vec2::from_angle(0.7),
            shape: GustShape::Pulse,
        };
        let mean = Vec2::from_polar(7.3, 2.1);
        let mut a = SteadyWithGusts { mean_mps: mean, gusts: vec![g, g] };
        let mut b: W = TrialWind::new(MeanWind::Steady(mean), vec![g, g], None, None);
        for k in 0..500 {
            let t = k as f64 * 0.01;
            let w = b.wind_mps(t, Vec2::ZERO);
            assert_eq!(a.wind_mps(t, Vec2::ZERO), w);
            assert_eq!(b.estimate_mps(t, w), w);
        }
    }

    #[test]
    fn redraw_switches_exactly_at_multiples_of_the_period() {
        let segs = vec![Vec2::new(1.0, 0.0), Vec2::new(2.0, 0.0), Vec2::new(3.0, 0.0)];
        let m = MeanWind::Redraw { period_s: 20.0, segments: segs.clone() };
        for dt in [0.01, 0.005, 0.02, 0.003] {
            // The first step with t ≥ k·T sees segment k; the one before sees k − 1.
            let mut prev = m.at(0.0);
            let mut switches = Vec::new();
            for k in 0..(70.0 / dt) as u64 {
                let t = k as f64 * dt;
                let w = m.at(t);
                if w != prev {
                    switches.push(t);
                }
                prev = w;
            }
            assert_eq!(switches.len(), 2, "dt {dt}");
            for (s, want) in switches.iter().zip([20.0, 40.0]) {
                let first_step = (want / dt - 1e-6).ceil() * dt;
                assert!((s - first_step).abs() < 1e-9, "dt {dt}: switch at {s}, want {first_step}");
            }
        }
        assert_eq!(m.at(1e6), segs[2]);
    }

    #[test]
    fn ramp_is_linear_between_its_ends() {
        // PX4 SITL: 5 → 20 m/s over 15 s, here starting at t = 10 s.
        let m = MeanWind::Ramp {
            direction: Vec2::new(0.0, 1.0),
            from_mps: 5.0,
            to_mps: 20.0,
            start_s: 10.0,
            duration_s: 15.0,
        };
        assert_eq!(m.at(0.0), Vec2::new(0.0, 5.0));
        assert_eq!(m.at(10.0), Vec2::new(0.0, 5.0));
        assert!((m.at(17.5).y - 12.5).abs() < 1e-12);
        assert!((m.at(11.0).y - 6.0).abs() < 1e-12);
        assert_eq!(m.at(25.0), Vec2::new(0.0, 20.0));
        assert_eq!(m.at(100.0), Vec2::new(0.0, 20.0));
    }

    #[test]
    fn estimate_is_biased_and_lags_with_its_time_constant() {
        let dt = 0.01;
        let e = WindEstimateError::new(0.8, 30f64.to_radians(), 2.0, dt);
        let mut w: W = TrialWind::new(
            MeanWind::Ramp {
                direction: Vec2::new(1.0, 0.0),
                from_mps: 0.0,
                to_mps: 10.0,
                start_s: 1.0,
                duration_s: 0.0,
            },
            vec![],
            None,
            Some(e),
        );
        // Step from 0 to 10 m/s at t = 1 s: after one lag the estimate has
        // risen by 1 − e^(−1) of the step, then it is scaled and rotated by 30°.
        let mut at_lag = Vec2::ZERO;
        // The first update is at the step of the change (k = 100), so after
        // 200 updates (k = 299) exactly one lag has passed.
        for k in 0..300 {
            let t = k as f64 * dt;
            let truth = w.wind_mps(t, Vec2::ZERO);
            let est = w.estimate_mps(t, truth);
            if k == 299 {
                at_lag = est;
            }
        }
        let expected = 10.0 * (1.0 - (-1.0f64).exp()) * 0.8;
        assert!((at_lag.norm() - expected).abs() < 1e-9, "{} vs {expected}", at_lag.norm());
        assert!((at_lag.angle() - 30f64.to_radians()).abs() < 1e-12);
        // Reset: the estimator starts converged on the true wind again.
        w.reset();
        let est = w.estimate_mps(0.0, Vec2::new(3.0, 4.0));
        assert!((est.norm() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn turbulence_is_added_and_replayed_after_reset() {
        let p = DrydenParams::low_altitude(100.0, Severity::Severe.w20_mps(), 25.0);
        let t = DrydenTurbulence::new(p, 0.01, 0.0, SplitMixGaussian::new(1), SplitMixGaussian::new(2)).unwrap();
        let mut w: W = TrialWind::new(MeanWind::Steady(Vec2::new(5.0, 0.0)), vec![], Some(t), None);
        let a: Vec<Vec2> = (0..1000).map(|k| w.wind_mps(k as f64 * 0.01, Vec2::ZERO)).collect();
        w.reset();
        let b: Vec<Vec2> = (0..1000).map(|k| w.wind_mps(k as f64 * 0.01, Vec2::ZERO)).collect();
        assert_eq!(a, b);
        assert!(a.iter().any(|v| (v.x - 5.0).abs() > 0.5), "severe turbulence should move the wind");
    }
}
