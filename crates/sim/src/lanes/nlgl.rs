//! NLGL (Park, Deyst & How 2007, eq. 1) on a line in the lanes:
//! `Nlgl::command` with its two reference points (the forward intersection
//! of the L1 circle with the line, or the closest point when the circle
//! misses it, docs/modelling-choices.md M10) both computed and selected, and
//! its early returns (no direction, non-finite speed) as a zero select.

use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::{Nlgl, SpeedReference, finite_command};

/// NLGL for the lane group: the same bits as [`Nlgl`] on a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NlglLanes {
    l1_m: f64,
    inv_l1: f64,
    air: bool,
}

impl NlglLanes {
    pub fn new(law: &Nlgl) -> Self {
        Self { l1_m: law.l1_m(), inv_l1: 1.0 / law.l1_m(), air: law.speed_reference() == SpeedReference::Air }
    }
}

impl LaneLaw for NlglLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), x: &LaneInput) -> f64 {
        let velocity = if self.air { x.heading * x.airspeed_mps } else { x.ground_velocity_mps };
        // `Line::forward_intersection_from`: q = closest + t̂·√(L1² − d²)
        // when 0 ≤ L1² − d² < ∞.
        let d = x.cross_track_m;
        let gap = self.l1_m * self.l1_m - d * d;
        let meets = (0.0..f64::INFINITY).contains(&gap);
        let q = x.closest_m + x.tangent * gap.sqrt();
        let to_closest = x.closest_m - x.position_m;
        let n = to_closest.norm();
        let los = if meets { q - x.position_m } else { to_closest };
        let inv_los_norm = if meets { self.inv_l1 } else { 1.0 / n };
        let no_reference = !meets & ((n <= 0.0) | !n.is_finite());
        let speed = velocity.norm();
        let u = finite_command(2.0 * speed * velocity.cross(los) * self.inv_l1 * inv_los_norm);
        if no_reference | !speed.is_finite() { 0.0 } else { u }
    }
}
