//! Fixed-gain LQR (seed paper eqs. 12, 19–21; `crosswind_core::guidance::Lqr`)
//! in the lanes: `u = −(k_d·d + k_v·ḋ)`, each term bounded as the scalar law
//! bounds it. Straight-line code already; the lane form only reads the gains once.

use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::{Lqr, finite_command};

/// LQR for the lane group: the same bits as [`Lqr`] on a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LqrLanes {
    k_d: f64,
    k_v: f64,
}

impl LqrLanes {
    pub fn new(law: &Lqr) -> Self {
        let (k_d, k_v) = law.gains();
        Self { k_d, k_v }
    }
}

impl LaneLaw for LqrLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), input: &LaneInput) -> f64 {
        // ḋ = n̂·v_g, as `PathFrame::cross_track_rate`.
        let d_dot = input.tangent.cross(input.ground_velocity_mps);
        finite_command(-(finite_command(self.k_d * input.cross_track_m) + finite_command(self.k_v * d_dot)))
    }
}
