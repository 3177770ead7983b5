//! Wind models: where the air moves to, as a function of time and position.
//!
//! A model is evaluated once per step, at the start of the step, and the
//! value is held over the step (exact for steady wind; for a gust the hold
//! costs an O(dt) error, as the command's hold does). Models may keep
//! state (turbulence filters), hence `&mut self`; each trial owns its own
//! instance, built from the trial's random stream by the campaign crate, so
//! every law of a trial sees the same wind history.

mod composite;
mod constant;
pub mod dryden;
mod gust;
mod trial;

pub use composite::SteadyWithGusts;
pub use constant::ConstantWind;
pub use dryden::{DrydenParams, DrydenTurbulence, Severity};
pub use gust::{GustShape, OneMinusCosineGust};
pub use trial::{MeanWind, TrialWind, WindEstimateError};

use crosswind_core::Vec2;

/// A wind field seen by one trial.
pub trait WindModel {
    /// Wind velocity (direction the air moves to), m/s, at time `time_s` and
    /// position `position_m`. Called with non-decreasing times, once per step.
    fn wind_mps(&mut self, time_s: f64, position_m: Vec2) -> Vec2;

    /// The wind the guidance law is told about, given the true wind
    /// `true_wind_mps` just returned by [`WindModel::wind_mps`] for the same
    /// step. Default: the truth (the paper's perfect knowledge). Called once
    /// per step, after `wind_mps`.
    #[inline]
    fn estimate_mps(&mut self, _time_s: f64, true_wind_mps: Vec2) -> Vec2 {
        true_wind_mps
    }

    /// Returns the model to its state at t = 0 (to replay a trial for another law).
    fn reset(&mut self) {}

    /// Speed of the discrete gusts at `time_s`, m/s: the magnitude of the
    /// sum of the gusts' velocities (what requirements call `gust`).
    /// Turbulence and changes of the mean wind are not gusts; they are in
    /// the total wind only. Default: no gusts. Pure (`&self`): the step loop
    /// calls it only for observers that read it.
    #[inline]
    fn gust_speed_mps(&self, _time_s: f64) -> f64 {
        0.0
    }
}

/// [`WindModel::gust_speed_mps`] of a list of gusts.
#[inline]
pub(crate) fn gust_speed_of(gusts: &[OneMinusCosineGust], time_s: f64) -> f64 {
    match gusts {
        [] => 0.0,
        // One gust: its speed, exactly (a unit direction times the speed
        // need not have that norm to the last bit).
        [g] => g.speed_mps(time_s).abs(),
        _ => gusts.iter().fold(Vec2::ZERO, |v, g| v + g.velocity_mps(time_s)).norm(),
    }
}

impl<T: WindModel + ?Sized> WindModel for Box<T> {
    fn wind_mps(&mut self, time_s: f64, position_m: Vec2) -> Vec2 {
        (**self).wind_mps(time_s, position_m)
    }
    fn estimate_mps(&mut self, time_s: f64, true_wind_mps: Vec2) -> Vec2 {
        (**self).estimate_mps(time_s, true_wind_mps)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn gust_speed_mps(&self, time_s: f64) -> f64 {
        (**self).gust_speed_mps(time_s)
    }
}
