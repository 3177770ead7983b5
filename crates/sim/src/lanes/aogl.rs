//! AOGL (Ratnoo, Sujit & Kothari 2011, eq. 29) in the lanes: `Aogl::command_for`
//! with the choice of Q11 form, the same for every lane, made by two
//! loop-invariant selects instead of a `match` (a `match` in the lane loop
//! keeps LLVM from vectorising it: measured, the AOGL group ran at the
//! scalar speed on every instruction set).

use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::{Aogl, Q11Form, finite_command};

/// AOGL for the lane group: the same bits as [`Aogl`] on a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AoglLanes {
    band_m: f64,
    q2_squared: f64,
    q11_max: f64,
    /// Q11 of |d| rather than d (the symmetric forms).
    symmetric: bool,
    /// Q11 = r² rather than r.
    squared: bool,
}

impl AoglLanes {
    pub fn new(law: &Aogl) -> Self {
        Self {
            band_m: law.band_m(),
            q2_squared: law.q2_squared(),
            q11_max: law.q11_max(),
            symmetric: law.q11_form() != Q11Form::Ratnoo2011,
            squared: law.q11_form() == Q11Form::SymmetricSquared,
        }
    }

    /// `Aogl::command_for`, operation for operation.
    #[inline(always)]
    pub fn command_for(&self, d_m: f64, d_dot_mps: f64) -> f64 {
        let db = self.band_m;
        let floor = 1e-9 * db;
        let x = if self.symmetric { d_m.abs() } else { d_m };
        let r = db / (db - x).abs().max(floor);
        let w = if self.squared { r * r } else { r };
        let q1 = w.min(self.q11_max).sqrt();
        let kv = (2.0 * q1 + self.q2_squared).sqrt();
        let pos = finite_command(q1 * d_m);
        let vel = finite_command(kv * d_dot_mps);
        finite_command(-(pos + vel))
    }
}

impl LaneLaw for AoglLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), input: &LaneInput) -> f64 {
        // ḋ = n̂·v_g (eq. 36), as `PathFrame::cross_track_rate`.
        let d_dot = input.tangent.cross(input.ground_velocity_mps);
        self.command_for(input.cross_track_m, d_dot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_bits_as_the_scalar_law_for_every_form() {
        let vals = [
            0.0,
            -0.0,
            1e-300,
            -3.999999,
            4.0,
            -4.0,
            4.0 + 1e-12,
            3.5,
            -7.25,
            1e3,
            -1e9,
            1e300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.37,
            -2.0,
        ];
        for form in [Q11Form::Ratnoo2011, Q11Form::Symmetric, Q11Form::SymmetricSquared] {
            for (band, q2) in [(4.0, 1.0), (2.5, 0.3)] {
                let law = Aogl::new(band, q2, form).unwrap().with_q11_max(1e6).unwrap();
                let lanes = AoglLanes::new(&law);
                for &d in &vals {
                    for &dd in &vals {
                        let (a, b) = (lanes.command_for(d, dd), law.command_for(d, dd));
                        assert_eq!(a.to_bits(), b.to_bits(), "{form:?} d = {d} ḋ = {dd}: {a} vs {b}");
                    }
                }
            }
        }
    }
}
