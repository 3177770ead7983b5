//! The vector field on a line in the lanes (Beard & McLain, *Small Unmanned
//! Aircraft*, Ch. 10 straight-line field and Ch. 6 course hold, as
//! `crosswind_core::guidance::VectorField` restates them):
//! `u = V_g·k_χ·wrap(χ_q − χ_∞·(2/π)·atan(k_path·d) − χ)`. The course χ's
//! fallback to the heading at zero ground speed is a select of the vector
//! before one `vmath::atan2` (the scalar law's branch, same bits), and
//! `wrap_pi`'s `%` is `vmath::wrap_pi_bounded`, exact for the argument range
//! this law produces on the lines it accepts (below).

use super::angles::speed_and_direction;
use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::{VectorField, finite_command};
use crosswind_core::{Line, vmath};

/// Largest |line angle| the lane form accepts, rad (2¹⁹). The wrapped
/// argument is χ_q − χ_∞·(2/π)·atan(·) − χ with χ_∞ ≤ π/2 and χ ∈ [−π, π],
/// so |·| ≤ |χ_q| + 3π/2 (+ rounding) stays below
/// [`vmath::WRAP_EXACT_LIMIT`] = 2²⁰, where `wrap_pi_bounded` is
/// `wrap_pi` bit for bit. A line at a larger angle flies in the scalar loop.
pub const LINE_ANGLE_LIMIT_RAD: f64 = 524_288.0;

/// The vector field for the lane group: the same bits as [`VectorField`] on a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VectorFieldLanes {
    /// χ_∞·(2/π), the scalar law's left-to-right product.
    chi_scale: f64,
    k_path_per_m: f64,
    k_chi_per_s: f64,
}

impl VectorFieldLanes {
    pub fn new(law: &VectorField) -> Self {
        Self {
            chi_scale: law.chi_inf_rad() * (2.0 / std::f64::consts::PI),
            k_path_per_m: law.k_path_per_m(),
            k_chi_per_s: law.k_chi_per_s(),
        }
    }
}

impl LaneLaw for VectorFieldLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), x: &LaneInput) -> f64 {
        // V_g and the course χ (the heading's direction at zero ground speed).
        let (n, chi) = speed_and_direction(false, x);
        let chi_c = x.line_angle_rad - self.chi_scale * vmath::atan(self.k_path_per_m * x.cross_track_m);
        let error = vmath::wrap_pi_bounded(chi_c - chi);
        let feedback = finite_command(n * self.k_chi_per_s * error);
        // The line's feed-forward is 0.0, added as the scalar law adds it
        // (−0 + 0 = +0).
        finite_command(feedback + 0.0)
    }

    fn supports_line(&self, line: &Line) -> bool {
        line.angle_rad().abs() <= LINE_ANGLE_LIMIT_RAD
    }
}
