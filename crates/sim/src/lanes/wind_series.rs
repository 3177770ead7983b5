//! A trial's whole wind as series over its steps, for the lanes: what the
//! scalar loop's `TrialWind` returns at every step when its wind is not the
//! lanes' own kind (a time-varying mean, several gusts, an estimate error).
//!
//! `TrialWind` is a function of time only (its position argument is
//! unused), so the series are the scalar model's own calls at the scalar
//! loop's times, t = k·dt for k = 0 ..= steps: the same bits by
//! construction, whatever the wind. One series serves every lane law of the
//! trial (a campaign block computes it once), as the turbulence series does.

use crate::noise::GaussianSource;
use crate::simulate::SimConfig;
use crate::wind::{TrialWind, WindModel};
use crosswind_core::Vec2;

/// The true wind, what the law is told, and the gust signal of one trial at
/// every step and at the final state (sample k at t = k·dt, K + 1 samples
/// for K steps).
///
/// Why the estimate can be a series too: the scalar loop calls
/// `WindModel::estimate_mps` once per step flown, after `wind_mps`, with the
/// step's true wind (`Lane::command`), and once more for the final sample
/// (`Lane::record_final`, at t = (steps flown)·dt), so its calls are always
/// those of steps 0, 1, …, n in order, each with the true wind of its
/// step: its first-order lag depends on nothing else. A trial that diverges
/// at step n makes no call at n in the loop, and its final sample makes
/// that call, which is sample n here.
#[derive(Debug, Clone, PartialEq)]
pub struct WindSeries {
    /// `TrialWind::wind_mps` (mean, gusts, turbulence).
    wind_mps: Vec<Vec2>,
    /// `TrialWind::estimate_mps` of each step's true wind, the calls in the
    /// scalar loop's order; empty without an estimate error (the truth).
    estimate_mps: Vec<Vec2>,
    /// `TrialWind::gust_speed_mps` (what an observer's `Sample::gust_mps`
    /// and requirements' `gust` read); empty without gusts (0).
    gust_mps: Vec<f64>,
}

impl WindSeries {
    /// `wind`'s series over a trial flown with `config`, from the model
    /// reset; the model is left reset (for the laws flown in the scalar loop).
    pub fn new<G: GaussianSource + Clone>(wind: &mut TrialWind<G>, config: &SimConfig) -> Self {
        let (dt, steps) = (config.dt_s(), config.steps());
        let n = steps as usize + 1;
        let has_estimate = wind.estimate.is_some();
        let has_gusts = !wind.gusts.is_empty();
        let mut series = Self {
            wind_mps: Vec::with_capacity(n),
            estimate_mps: Vec::with_capacity(if has_estimate { n } else { 0 }),
            gust_mps: Vec::with_capacity(if has_gusts { n } else { 0 }),
        };
        wind.reset();
        for k in 0..=steps {
            // `Lane::step`'s time, the same product.
            let t = k as f64 * dt;
            let w = wind.wind_mps(t, Vec2::ZERO);
            series.wind_mps.push(w);
            if has_estimate {
                series.estimate_mps.push(wind.estimate_mps(t, w));
            }
            if has_gusts {
                series.gust_mps.push(wind.gust_speed_mps(t));
            }
        }
        wind.reset();
        series
    }

    /// Samples in each series (the trial's steps + 1).
    pub fn len(&self) -> usize {
        self.wind_mps.len()
    }

    /// Never true for a series that [`Self::new`] built (it has the final state's sample).
    pub fn is_empty(&self) -> bool {
        self.wind_mps.is_empty()
    }

    /// The true wind, sample k at t = k·dt.
    pub fn wind_mps(&self) -> &[Vec2] {
        &self.wind_mps
    }

    /// What the law is told, sample k at t = k·dt; empty: the truth.
    pub fn estimate_mps(&self) -> &[Vec2] {
        &self.estimate_mps
    }

    /// The gusts' speed, sample k at t = k·dt; empty: 0.
    pub fn gust_mps(&self) -> &[f64] {
        &self.gust_mps
    }
}
