//! Carrot chasing on a line in the lanes (Sujit, Saripalli & Sousa, ECC
//! 2013, Algorithm 1 as corrected in `crosswind_core::guidance::Carrot`):
//! `u = V·κ·wrap(ψ_d − χ)` towards the virtual target δ ahead of the foot
//! of the perpendicular. The two fallbacks of the scalar law — the path
//! tangent when the target coincides with the vehicle, the heading when
//! the ground velocity has no direction — and the speed reference are
//! selects of the vector before one `vmath::atan2` each; `wrap_pi`'s `%` is
//! `vmath::wrap_pi_bounded`, exact here since both angles are atan2's, in
//! [−π, π], so their difference is within ±2π.

use super::angles::{direction_to_point_ahead, speed_and_direction};
use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::{Carrot, SpeedReference, finite_command};
use crosswind_core::vmath;

/// Carrot chasing for the lane group: the same bits as [`Carrot`] on a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarrotLanes {
    delta_m: f64,
    kappa_per_s: f64,
    air: bool,
}

impl CarrotLanes {
    pub fn new(law: &Carrot) -> Self {
        Self {
            delta_m: law.delta_m(),
            kappa_per_s: law.kappa_per_s(),
            air: law.speed_reference() == SpeedReference::Air,
        }
    }
}

impl LaneLaw for CarrotLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), x: &LaneInput) -> f64 {
        let (v, angle) = speed_and_direction(self.air, x);
        let error = vmath::wrap_pi_bounded(direction_to_point_ahead(x, self.delta_m) - angle);
        finite_command(v * self.kappa_per_s * error)
    }
}
