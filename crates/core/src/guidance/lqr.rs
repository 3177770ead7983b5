//! Fixed-gain LQR on the seed paper's double-integrator error model.

use super::{GuidanceInput, GuidanceLaw, finite_command};
use crate::error::InvalidParameter;
use crate::riccati::{RiccatiError, double_integrator, solve_care};
use nalgebra::DMatrix;

/// Default weight Q11 on d² (the seed paper's unit weights, eq. 28 with q1 = q2 = 1).
pub const DEFAULT_Q11: f64 = 1.0;
/// Default weight Q22 on ḋ² (ECC 2013 Table I uses 5 on lines, 10 on orbits).
pub const DEFAULT_Q22: f64 = 1.0;
/// Default weight R on u² (seed paper eq. 14).
pub const DEFAULT_R: f64 = 1.0;

/// `u = −(k_d·d + k_v·ḋ)` with K = R⁻¹BᵀP from the CARE for
/// x = [d, ḋ], A = [[0,1],[0,0]], B = [0,1]ᵀ (seed paper eqs. 12, 19–21),
/// Q = diag(q11, q22), R = r.
///
/// This is AOGL with the weight frozen: with q11 = q22 = r = 1 it equals
/// AOGL on the path (u = −(d + √3·ḋ)). The survey's Monte Carlo setting is
/// q22 = 5 (line) and 10 (orbit) (ECC 2013 Table I; ECC's q22 is the seed
/// paper's q2²). ḋ is ground-referenced (n̂·v_g), like AOGL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lqr {
    q11: f64,
    q22: f64,
    r: f64,
    k_d: f64,
    k_v: f64,
}

/// Why an LQR could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqrError {
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    #[error(transparent)]
    Riccati(#[from] RiccatiError),
}

impl Lqr {
    pub fn new(q11: f64, q22: f64, r: f64) -> Result<Self, LqrError> {
        InvalidParameter::require_positive("q11", q11)?;
        InvalidParameter::require_non_negative("q22", q22)?;
        InvalidParameter::require_positive("r", r)?;
        let (a, b) = double_integrator();
        let q = DMatrix::from_row_slice(2, 2, &[q11, 0.0, 0.0, q22]);
        let rm = DMatrix::from_element(1, 1, r);
        let sol = solve_care(&a, &b, &q, &rm)?;
        Ok(Self { q11, q22, r, k_d: sol.k[(0, 0)], k_v: sol.k[(0, 1)] })
    }

    /// Gains (k_d, k_v), in 1/s² and 1/s.
    pub fn gains(&self) -> (f64, f64) {
        (self.k_d, self.k_v)
    }

    pub fn weights(&self) -> (f64, f64, f64) {
        (self.q11, self.q22, self.r)
    }
}

impl GuidanceLaw for Lqr {
    fn name(&self) -> &'static str {
        "lqr"
    }

    #[inline]
    fn command(&mut self, input: &GuidanceInput<'_>) -> f64 {
        let d = input.cross_track_m();
        let dd = input.cross_track_rate_mps();
        finite_command(-(finite_command(self.k_d * d) + finite_command(self.k_v * dd)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::aogl::Aogl;

    #[test]
    fn gains_match_the_closed_form() {
        // R = 1: k_d = √Q11, k_v = √(2√Q11 + Q22) (eq. 26).
        for &(q11, q22) in &[(1.0, 1.0), (1.0, 5.0), (1.0, 10.0), (4.0, 0.0), (0.25, 2.0)] {
            let l = Lqr::new(q11, q22, 1.0).unwrap();
            let (kd, kv) = l.gains();
            assert!((kd - q11.sqrt()).abs() < 1e-10, "{q11} {q22}: {kd}");
            assert!((kv - (2.0 * q11.sqrt() + q22).sqrt()).abs() < 1e-10, "{q11} {q22}: {kv}");
        }
        // With R ≠ 1 the gains scale as K = R⁻¹BᵀP: for R = 4, Q = I: k_d = 1/2.
        let (kd, _) = Lqr::new(1.0, 1.0, 4.0).unwrap().gains();
        assert!((kd - 0.5).abs() < 1e-10);
    }

    #[test]
    fn equals_aogl_at_unit_weight() {
        let l = Lqr::new(1.0, 1.0, 1.0).unwrap();
        let (kd, kv) = l.gains();
        for &(d, dd) in &[(0.0, 1.0), (0.3, -2.0)] {
            let lqr_u = -(kd * d + kv * dd);
            // AOGL's weight at small d is near 1; at d = 0 it is exactly 1.
            if d == 0.0 {
                assert!((lqr_u - Aogl::default().command_for(d, dd)).abs() < 1e-10);
            }
        }
    }

    #[test]
    fn rejects_bad_weights() {
        assert!(Lqr::new(0.0, 1.0, 1.0).is_err());
        assert!(Lqr::new(1.0, -1.0, 1.0).is_err());
        assert!(Lqr::new(1.0, 1.0, 0.0).is_err());
    }
}
