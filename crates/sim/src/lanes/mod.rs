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
//! gust, the paper vehicle (no roll or airspeed dynamics), perfect
//! navigation; an observer per lane (`LineLanes::fly_observed`: requirement
//! monitors) sees the scalar loop's samples. The campaign runner flies every flight of that
//! kind here and everything else in the scalar loop (`simulate.rs`,
//! `crosswind_campaign::lane_path`). Every lane does exactly the scalar
//! loop's operations — the heading's unit vector is libm's, computed once
//! per trial, the gust's cosine is `vmath::cos` in both, and so are the
//! angle laws' arctangents (`vmath::atan`, `vmath::atan2`; their `wrap_pi`
//! is `vmath::wrap_pi_bounded` here, the same bits), NPFG's sines and
//! `hypot` (`vmath::sin_cos_bounded` here, the same bits on its bounded
//! arguments) and L1's arcsine and sine (`vmath::asin`, `vmath::sin`, here
//! `vmath::sin_bounded`) — so a trial's
//! metrics are the same bits here (alone, W = 1, or in any lane of any
//! group, on any instruction set) and in [`crate::simulate()`] (tested).

mod angles;
mod aogl;
mod carrot;
mod dispatch;
mod group;
mod l1;
mod lqr;
mod nlgl;
mod npfg;
#[cfg(test)]
mod observed_tests;
mod plos;
#[cfg(test)]
mod tests;
mod vector_field;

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

use crate::metrics::TrialMetrics;
use crate::record::{NoRecord, Observer};
use crate::simulate::{InitialState, SimConfig};
use crate::vehicle::VehicleParams;
use crate::wind::OneMinusCosineGust;
use crosswind_core::{Line, Vec2};
use group::Setup;
use thiserror::Error;

/// One trial of the lane workload.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineTrial {
    pub initial: InitialState,
    /// The steady wind (as `ConstantWind::wind_mps`), m/s.
    pub wind_mps: Vec2,
    /// An optional discrete gust on top of it (as `SteadyWithGusts`).
    pub gust: Option<OneMinusCosineGust>,
}

/// Why a set of trials cannot run in the lanes.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LaneError {
    #[error("the lane groups model the paper vehicle only (no roll or airspeed dynamics)")]
    VehicleDynamics,
    #[error(
        "the turn per step u_max·dt/v = {0} rad reaches 0.1, where the arc needs sin and cos (the scalar loop handles it)"
    )]
    TurnPerStep(f64),
    #[error("this CPU does not run the {} copy of the lane loop", .0.name())]
    IsaUnavailable(Isa),
    #[error("the law's lane form does not give the scalar bits on a line at {0} rad (the scalar loop handles it)")]
    LineAngle(f64),
}

/// The group-wide set-up of line trials in the lanes, checked once: the
/// vehicle, the step, the band, the divergence limit and the instruction set.
#[derive(Debug, Clone, Copy)]
pub struct LineLanes {
    isa: Isa,
    setup: Setup,
}

impl LineLanes {
    /// Refuses what the lanes do not model (roll or airspeed dynamics, a
    /// turn per step where the arc needs sin and cos) and an instruction set
    /// this CPU lacks.
    pub fn new(isa: Isa, config: &SimConfig, vehicle: VehicleParams, line: &Line) -> Result<Self, LaneError> {
        if vehicle.roll().is_some() || vehicle.airspeed_dynamics().is_some() {
            return Err(LaneError::VehicleDynamics);
        }
        let turn = vehicle.u_max_mps2() * (config.dt_s() / vehicle.airspeed_mps());
        // `Vehicle::advance` uses its series for |h| < 0.1, and |h| ≤ u_max·dt/v
        // for every clipped command.
        if turn >= 0.1 || turn.is_nan() {
            return Err(LaneError::TurnPerStep(turn));
        }
        if !isa.available() {
            return Err(LaneError::IsaUnavailable(isa));
        }
        let setup = Setup {
            line: *line,
            dt_s: config.dt_s(),
            steps: config.steps(),
            band_m: config.band_m(),
            divergence_limit_m: config.divergence_limit_m(),
            airspeed_mps: vehicle.airspeed_mps(),
            u_max_mps2: vehicle.u_max_mps2(),
        };
        Ok(Self { isa, setup })
    }

    /// The instruction set the groups run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// Flies one group of W trials of `law` to the end.
    ///
    /// Panics when `law.supports_line` refuses the line (the caller checks).
    pub fn fly<L: LaneLaw, const W: usize>(&self, law: &L, trials: &[LineTrial; W]) -> [TrialMetrics; W] {
        self.fly_observed(law, trials, &mut [NoRecord; W])
    }

    /// [`LineLanes::fly`] with lane i's samples handed to `observers[i]`
    /// (e.g. a trial's requirement monitors): exactly the samples, final
    /// one included, that the scalar loop hands an observer of that trial.
    pub fn fly_observed<L: LaneLaw, O: Observer, const W: usize>(
        &self,
        law: &L,
        trials: &[LineTrial; W],
        observers: &mut [O; W],
    ) -> [TrialMetrics; W] {
        const { assert!(W > 0, "a lane group has at least one lane") };
        assert!(law.supports_line(&self.setup.line), "the lane law does not support this line");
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
    trials: &[LineTrial],
) -> Result<Vec<TrialMetrics>, LaneError> {
    let lanes = LineLanes::new(isa, config, vehicle, line)?;
    if !law.supports_line(line) {
        return Err(LaneError::LineAngle(line.angle_rad()));
    }
    let mut out = Vec::with_capacity(trials.len());
    for chunk in trials.chunks(W) {
        let group: [LineTrial; W] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]));
        out.extend_from_slice(&lanes.fly::<L, W>(law, &group)[..chunk.len()]);
    }
    Ok(out)
}
