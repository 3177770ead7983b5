//! Structure-of-arrays lane groups: the prototype for issue 17 item 1.
//!
//! A group of W trials (a const generic: 1, 4, 8, 16…) is held as arrays
//! `[f64; W]`, one per quantity, and advanced in lock-step by one loop over
//! the lanes whose body has no branch per lane — saturation, divergence,
//! band entry and exit are masks and selects — so that LLVM vectorises it
//! (`group.rs`). The instruction set is picked at run time (`dispatch.rs`:
//! baseline, AVX2, AVX-512F copies of the same loop).
//!
//! One group step is still a serial chain (a division and two or three
//! square roots feed the next step's position), so one vector of lanes is
//! latency-bound: measured with `benches/lanes.rs`, W = 16 on AVX-512 (two
//! independent 8-wide chains per step) runs about 1.5× W = 8, and W = 32
//! adds nothing more. The default x86-64 build (SSE2) is not vectorised by
//! LLVM (its speed is the scalar loop's); it is the fallback only.
//!
//! Scope: AOGL (`aogl.rs`), NLGL (`nlgl.rs`), LQR (`lqr.rs`), carrot
//! (`carrot.rs`), PLOS (`plos.rs`), the vector field (`vector_field.rs`),
//! NPFG (`npfg.rs`) and L1, both presets (`l1.rs`: ArduPilot's cross-track
//! integrator is the lane's [`LaneLaw::State`], kept only while the lane
//! flies) on a [`Line`], constant wind per trial plus an optional 1 − cos
//! gust and optional Dryden turbulence (a precomputed series per trial,
//! [`LineTrial::turbulence`]) or any other `TrialWind` — a ramped or
//! re-drawn mean, several gusts, an estimate error — as precomputed series
//! of its true wind, estimate and gust signal ([`WindSeries`],
//! `wind_series.rs`), the paper vehicle with or without the
//! roll-lag plant (no airspeed dynamics), perfect navigation or
//! Gauss–Markov navigation errors (a precomputed series per trial,
//! [`LineTrial::navigation`]: the law reads p + e_p and v_ground + e_v and
//! their line frame, the metrics and observers the truth); an observer
//! per lane (`LineLanes::fly_observed`: requirement monitors) sees the
//! scalar loop's samples. The campaign runner flies every flight of that
//! kind here and everything else in the scalar loop (`simulate.rs`,
//! `crosswind_campaign::lane_path`). Every lane does exactly the scalar
//! loop's operations — the heading's unit vector is libm's, computed once
//! per trial, the gust's cosine is `vmath::cos` in both, and so are the
//! angle laws' arctangents (`vmath::atan`, `vmath::atan2`; their `wrap_pi`
//! is `vmath::wrap_pi_bounded` here, the same bits), NPFG's sines and
//! `hypot` (`vmath::sin_cos_bounded` here, the same bits on its bounded
//! arguments), L1's arcsine and sine (`vmath::asin`, `vmath::sin`, here
//! `vmath::sin_bounded`) and the roll plant's atan and tan (`vmath` in
//! `Vehicle::roll_response` too) — so a trial's
//! metrics are the same bits here (alone, W = 1, or in any lane of any
//! group, on any instruction set) and in [`crate::simulate()`] (tested).

mod angles;
mod aogl;
mod carrot;
mod dispatch;
mod group;
mod l1;
mod lqr;
#[cfg(test)]
mod navigation_tests;
mod nlgl;
mod npfg;
#[cfg(test)]
mod observed_tests;
mod plos;
#[cfg(test)]
mod test_support;
#[cfg(test)]
mod tests;
mod vector_field;
mod wind_series;
#[cfg(test)]
mod wind_tests;

pub use aogl::AoglLanes;
pub use carrot::CarrotLanes;
pub use dispatch::Isa;
pub use group::{LaneInput, LaneLaw};
pub use l1::L1Lanes;
pub use lqr::LqrLanes;
pub use nlgl::NlglLanes;
pub use npfg::NpfgLanes;
pub use plos::PlosLanes;
pub use vector_field::VectorFieldLanes;
pub use wind_series::WindSeries;

use crate::metrics::TrialMetrics;
use crate::navigation::NavigationError;
use crate::record::{NoRecord, Observer};
use crate::simulate::{InitialState, SimConfig};
use crate::vehicle::{G_MPS2, VehicleParams};
use crate::wind::OneMinusCosineGust;
use crosswind_core::{Line, Vec2};
use group::{RollSetup, Setup};
use thiserror::Error;

/// One trial of the lane workload.
///
/// `Copy`: the turbulence and the navigation errors are borrowed, so that
/// the trials of a block share the series that the block computed once for
/// every law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineTrial<'a> {
    pub initial: InitialState,
    /// The steady wind (as `ConstantWind::wind_mps`), m/s.
    pub wind_mps: Vec2,
    /// An optional discrete gust on top of it (as `SteadyWithGusts`).
    pub gust: Option<OneMinusCosineGust>,
    /// Optional Dryden turbulence on top of both (as `TrialWind`): the
    /// velocity at every step and at the final state, sample k at t = k·dt,
    /// at least K + 1 samples for K steps (`DrydenTurbulence::velocity_series`).
    pub turbulence: Option<&'a [Vec2]>,
    /// The trial's whole wind as series ([`WindSeries`]: a time-varying
    /// mean, several gusts, an estimate error): when present the lane reads
    /// it, and `wind_mps`, `gust` and `turbulence` are ignored.
    pub wind_series: Option<&'a WindSeries>,
    /// Optional navigation errors (as `NavigationNoise`): what the law's
    /// position and ground velocity carry at every step and at the final
    /// state, sample k at step k, at least K + 1 samples for K steps
    /// (`NavigationNoise::error_series`); `None` is perfect navigation.
    pub navigation: Option<&'a [NavigationError]>,
}

/// Why a set of trials cannot run in the lanes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LaneError {
    #[error("the lane groups do not model airspeed dynamics")]
    VehicleDynamics,
    #[error(
        "the turn per step (largest applied u)·dt/v = {0} rad reaches 0.1, where the arc needs sin and cos (the scalar loop handles it)"
    )]
    TurnPerStep(f64),
    #[error("this CPU does not run the {} copy of the lane loop", .0.name())]
    IsaUnavailable(Isa),
    #[error("the law's lane form does not give the scalar bits on a line at {0} rad (the scalar loop handles it)")]
    LineAngle(f64),
    #[error("a turbulence series of {len} samples is shorter than the trial's {steps} steps and its final state")]
    TurbulenceSeries { len: usize, steps: u64 },
    #[error("a wind series of {len} samples is shorter than the trial's {steps} steps and its final state")]
    WindSeries { len: usize, steps: u64 },
    #[error("a navigation error series of {len} samples is shorter than the trial's {steps} steps and its final state")]
    NavigationSeries { len: usize, steps: u64 },
}

/// The group-wide set-up of line trials in the lanes, checked once: the
/// vehicle, the step, the band, the divergence limit and the instruction set.
#[derive(Debug, Clone, Copy)]
pub struct LineLanes {
    isa: Isa,
    setup: Setup,
}

/// Relative slack on the largest applied lateral acceleration of the roll
/// plant in the turn-per-step check: the bank reaches its bound only to
/// within rounding (a few dozen ulps through the lag's fixed point, and
/// vmath's atan and tan are ≤ 1 ulp from libm's), far below 10⁻⁶.
const ROLL_TURN_SLACK: f64 = 1e-6;

impl LineLanes {
    /// Refuses what the lanes do not model (airspeed dynamics, a turn per
    /// step where the arc needs sin and cos) and an instruction set this CPU
    /// lacks. With the roll-lag plant the turn is g·tan φ̄/v, and the
    /// step's mean bank φ̄ lies between the banks commanded so far (a convex
    /// combination of them, from level), each within ±min(φ_max,
    /// atan(u_max/g)): the largest applied u is g·tan of that bound, u_max
    /// itself (to rounding) without a bank limit.
    pub fn new(isa: Isa, config: &SimConfig, vehicle: VehicleParams, line: &Line) -> Result<Self, LaneError> {
        if vehicle.airspeed_dynamics().is_some() {
            return Err(LaneError::VehicleDynamics);
        }
        let largest_u = match vehicle.roll() {
            None => vehicle.u_max_mps2(),
            Some(r) => {
                let bank = (vehicle.u_max_mps2() / G_MPS2).atan();
                let bank = r.bank_limit_rad.map_or(bank, |l| bank.min(l));
                G_MPS2 * bank.tan() * (1.0 + ROLL_TURN_SLACK)
            }
        };
        let turn = largest_u * (config.dt_s() / vehicle.airspeed_mps());
        // `Vehicle::advance` uses its series for |h| < 0.1, and |h| ≤
        // largest_u·dt/v for every applied command.
        if turn >= 0.1 || turn.is_nan() {
            return Err(LaneError::TurnPerStep(turn));
        }
        if !isa.available() {
            return Err(LaneError::IsaUnavailable(isa));
        }
        let roll = vehicle.roll().map(|r| {
            let lag = r.lag_weights(config.dt_s());
            RollSetup {
                // ±∞: the clamp is the identity (the command is never NaN).
                bank_limit_rad: r.bank_limit_rad.unwrap_or(f64::INFINITY),
                lag: lag.is_some(),
                decay: lag.map_or(0.0, |l| l.0),
                mean_weight: lag.map_or(0.0, |l| l.1),
            }
        });
        let setup = Setup {
            line: *line,
            dt_s: config.dt_s(),
            steps: config.steps(),
            band_m: config.band_m(),
            divergence_limit_m: config.divergence_limit_m(),
            airspeed_mps: vehicle.airspeed_mps(),
            u_max_mps2: vehicle.u_max_mps2(),
            roll,
        };
        Ok(Self { isa, setup })
    }

    /// The instruction set the groups run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// The trial's steps: a turbulence series has one sample more (the final state's).
    pub fn steps(&self) -> u64 {
        self.setup.steps
    }

    /// Flies one group of W trials of `law` to the end.
    ///
    /// Panics when `law.supports_line` refuses the line (the caller checks)
    /// or a turbulence, wind or navigation series has fewer than [`Self::steps`] + 1 samples.
    pub fn fly<L: LaneLaw, const W: usize>(&self, law: &L, trials: &[LineTrial<'_>; W]) -> [TrialMetrics; W] {
        self.fly_observed(law, trials, &mut [NoRecord; W])
    }

    /// [`LineLanes::fly`] with lane i's samples handed to `observers[i]`
    /// (e.g. a trial's requirement monitors): exactly the samples, final
    /// one included, that the scalar loop hands an observer of that trial.
    pub fn fly_observed<L: LaneLaw, O: Observer, const W: usize>(
        &self,
        law: &L,
        trials: &[LineTrial<'_>; W],
        observers: &mut [O; W],
    ) -> [TrialMetrics; W] {
        const { assert!(W > 0, "a lane group has at least one lane") };
        assert!(law.supports_line(&self.setup.line), "the lane law does not support this line");
        for t in trials {
            if let Some(s) = t.turbulence {
                assert!(s.len() as u64 > self.setup.steps, "a turbulence series covers every step and the final state");
            }
            if let Some(s) = t.wind_series {
                assert!(s.len() as u64 > self.setup.steps, "a wind series covers every step and the final state");
            }
            if let Some(s) = t.navigation {
                assert!(s.len() as u64 > self.setup.steps, "a navigation series covers every step and the final state");
            }
        }
        dispatch::fly_group(self.isa, &self.setup, law, trials, observers)
    }
}

/// Runs `trials` in groups of `W` on `isa` and returns their metrics in
/// order; the last group is padded with copies of its first trial, whose
/// results are dropped.
pub fn simulate_line_trials<L: LaneLaw, const W: usize>(
    isa: Isa,
    config: &SimConfig,
    vehicle: VehicleParams,
    line: &Line,
    law: &L,
    trials: &[LineTrial<'_>],
) -> Result<Vec<TrialMetrics>, LaneError> {
    let lanes = LineLanes::new(isa, config, vehicle, line)?;
    if !law.supports_line(line) {
        return Err(LaneError::LineAngle(line.angle_rad()));
    }
    if let Some(len) =
        trials.iter().filter_map(|t| t.turbulence.map(<[Vec2]>::len)).find(|&n| (n as u64) <= lanes.steps())
    {
        return Err(LaneError::TurbulenceSeries { len, steps: lanes.steps() });
    }
    if let Some(len) =
        trials.iter().filter_map(|t| t.wind_series.map(WindSeries::len)).find(|&n| (n as u64) <= lanes.steps())
    {
        return Err(LaneError::WindSeries { len, steps: lanes.steps() });
    }
    if let Some(len) =
        trials.iter().filter_map(|t| t.navigation.map(<[NavigationError]>::len)).find(|&n| (n as u64) <= lanes.steps())
    {
        return Err(LaneError::NavigationSeries { len, steps: lanes.steps() });
    }
    let mut out = Vec::with_capacity(trials.len());
    for chunk in trials.chunks(W) {
        let group: [LineTrial<'_>; W] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]));
        out.extend_from_slice(&lanes.fly::<L, W>(law, &group)[..chunk.len()]);
    }
    Ok(out)
}
