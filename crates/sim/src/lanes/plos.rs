//! PLOS on a line in the lanes (pure pursuit plus line of sight after
//! Kothari et al., as evaluated by Sujit, Saripalli & Sousa, ECC 2013, in
//! the reconstruction of `crosswind_core::guidance::Plos`):
//! `u = V·(k1·wrap(θ_d − χ) − k2·d)` with θ_d towards the line point
//! `pursuit_m` ahead. The fallbacks and the speed reference are the selects
//! it shares with the carrot's lane form (`angles.rs`); the wrap is `vmath::wrap_pi_bounded`,
//! exact since θ_d and χ are atan2's, in [−π, π].

use super::angles::{direction_to_point_ahead, speed_and_direction};
use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::{Plos, SpeedReference, finite_command};
use crosswind_core::vmath;

/// PLOS for the lane group: the same bits as [`Plos`] on a line (its line gains).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlosLanes {
    k1_per_s: f64,
    k2_per_m_s: f64,
    pursuit_m: f64,
    air: bool,
}

impl PlosLanes {
    pub fn new(law: &Plos) -> Self {
        let g = law.line_gains();
        Self {
            k1_per_s: g.k1_per_s,
            k2_per_m_s: g.k2_per_m_s,
            pursuit_m: law.pursuit_m(),
            air: law.speed_reference() == SpeedReference::Air,
        }
    }
}

impl LaneLaw for PlosLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), x: &LaneInput) -> f64 {
        let (v, angle) = speed_and_direction(self.air, x);
        let pursuit = self.k1_per_s * vmath::wrap_pi_bounded(direction_to_point_ahead(x, self.pursuit_m) - angle);
        let turn = pursuit - finite_command(self.k2_per_m_s * x.cross_track_m);
        finite_command(v * turn)
    }
}
