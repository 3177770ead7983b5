//! The seed paper's point-mass vehicle (eqs. 3, 34, 35):
//! ẋ = v cos ψ + w_x, ẏ = v sin ψ + w_y, ψ̇ = u / v, |u| ≤ v²/r_min.

use crosswind_core::{InvalidParameter, Vec2};

/// Constant-airspeed vehicle with a lateral-acceleration limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParams {
    airspeed_mps: f64,
    u_max_mps2: f64,
}

impl VehicleParams {
    /// From airspeed and lateral-acceleration limit.
    pub fn new(airspeed_mps: f64, u_max_mps2: f64) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_positive("airspeed_mps", airspeed_mps)?;
        InvalidParameter::require_positive("u_max_mps2", u_max_mps2)?;
        Ok(Self { airspeed_mps, u_max_mps2 })
    }

    /// From airspeed and minimum turn radius: u_max = v²/r_min (paper §5:
    /// v = 25 m/s, r_min = 75 m give 8.333 m/s²).
    pub fn from_turn_radius(airspeed_mps: f64, min_turn_radius_m: f64) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_positive("airspeed_mps", airspeed_mps)?;
        InvalidParameter::require_positive("min_turn_radius_m", min_turn_radius_m)?;
        Self::new(airspeed_mps, airspeed_mps * airspeed_mps / min_turn_radius_m)
    }

    /// The paper's vehicle: 25 m/s, r_min = 3v = 75 m.
    pub fn paper() -> Self {
        Self::from_turn_radius(25.0, 75.0).expect("paper parameters are valid")
    }

    pub fn airspeed_mps(&self) -> f64 {
        self.airspeed_mps
    }

    pub fn u_max_mps2(&self) -> f64 {
        self.u_max_mps2
    }
}

/// Kinematic state: position and air-relative heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleState {
    pub position_m: Vec2,
    /// Unit vector (cos ψ, sin ψ), propagated by rotation (no trig per step).
    pub heading: Vec2,
    /// ψ, rad, unwrapped (accumulated turn), for recording.
    pub heading_rad: f64,
}

impl VehicleState {
    pub fn new(position_m: Vec2, heading_rad: f64) -> Self {
        Self { position_m, heading: Vec2::from_angle(heading_rad), heading_rad }
    }
}

/// The vehicle: parameters plus state, advanced by exact arc integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    pub params: VehicleParams,
    pub state: VehicleState,
}

/// `sin h / h` and `(1 − cos h) / h`, and `cos h`, `sin h`, with series for
/// small `h` (exact to rounding for |h| < 0.1: the first omitted terms are
/// below 1e-16 relative).
#[inline]
fn arc_coefficients(h: f64) -> (f64, f64, f64, f64) {
    if h.abs() < 0.1 {
        // Taylor series in Horner form with reciprocal constants (no
        // division in the step loop); the first omitted terms, h¹⁰/11! and
        // h¹¹/12!, are below 1e-16 relative for |h| < 0.1.
        let h2 = h * h;
        let sinc = 1.0 + h2 * (-1.0 / 6.0 + h2 * (1.0 / 120.0 + h2 * (-1.0 / 5040.0 + h2 * (1.0 / 362_880.0))));
        let versc =
            h * (0.5 + h2 * (-1.0 / 24.0 + h2 * (1.0 / 720.0 + h2 * (-1.0 / 40_320.0 + h2 * (1.0 / 3_628_800.0)))));
        let cos_h = 1.0 - h * versc;
        let sin_h = h * sinc;
        (sinc, versc, cos_h, sin_h)
    } else {
        let (s, c) = h.sin_cos();
        (s / h, (1.0 - c) / h, c, s)
    }
}

impl Vehicle {
    pub fn new(params: VehicleParams, state: VehicleState) -> Self {
        Self { params, state }
    }

    /// Clips a command to the vehicle's limit.
    #[inline]
    pub fn clip(&self, u_mps2: f64) -> f64 {
        // max/min rather than clamp (no bounds assertion per step); a NaN
        // command becomes −u_max, never NaN.
        u_mps2.max(-self.params.u_max_mps2).min(self.params.u_max_mps2)
    }

    /// Ground velocity v·(cos ψ, sin ψ) + w.
    #[inline]
    pub fn ground_velocity(&self, wind_mps: Vec2) -> Vec2 {
        self.state.heading * self.params.airspeed_mps + wind_mps
    }

    /// Advances by `dt_s` with the (already clipped) command `u_mps2` and the
    /// wind held constant over the step.
    ///
    /// With u and w held, ψ̇ = u/v is constant and the kinematics integrate in
    /// closed form: the air-relative path is a circular arc of turn h = u·dt/v,
    /// Δp = v·dt·[(sin h/h)·ĉ + ((1 − cos h)/h)·ĉ⊥] + w·dt. This is exact for
    /// the held command (performance.md), not an approximation; the only
    /// discretisation error of the closed loop is the zero-order hold itself.
    #[inline]
    pub fn advance(&mut self, u_mps2: f64, wind_mps: Vec2, dt_s: f64) {
        let v = self.params.airspeed_mps;
        let h = u_mps2 * (dt_s / v);
        let (sinc, versc, cos_h, sin_h) = arc_coefficients(h);
        let c = self.state.heading;
        let cp = c.perp();
        self.state.position_m += (c * sinc + cp * versc) * (v * dt_s) + wind_mps * dt_s;
        let rotated = c * cos_h + cp * sin_h;
        // One Newton step towards unit length keeps rounding from accumulating.
        let k = 0.5 * (3.0 - rotated.norm_squared());
        self.state.heading = rotated * k;
        self.state.heading_rad += h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_limit_is_8_333() {
        let p = VehicleParams::paper();
        assert!((p.u_max_mps2() - 25.0 * 25.0 / 75.0).abs() < 1e-12);
        assert!((p.u_max_mps2() - 8.333).abs() < 1e-3);
    }

    #[test]
    fn constant_turn_follows_the_analytic_circle() {
        // Full left turn at u = v²/r for 10 000 steps of 0.01 s.
        let params = VehicleParams::paper();
        let mut v = Vehicle::new(params, VehicleState::new(Vec2::ZERO, 0.0));
        let (speed, u) = (25.0, params.u_max_mps2());
        let r = speed * speed / u;
        let dt = 0.01;
        for _ in 0..10_000 {
            v.advance(u, Vec2::ZERO, dt);
        }
        let t = 100.0;
        let psi = u / speed * t;
        let expected = Vec2::new(r * psi.sin(), r * (1.0 - psi.cos()));
        assert!((v.state.position_m - expected).norm() < 1e-9, "{:?} vs {expected:?}", v.state.position_m);
        assert!((v.state.heading - Vec2::from_angle(psi)).norm() < 1e-12);
        assert!((v.state.heading_rad - psi).abs() < 1e-9);
    }

    #[test]
    fn straight_flight_in_wind_adds_drift() {
        let mut v = Vehicle::new(VehicleParams::paper(), VehicleState::new(Vec2::ZERO, 0.5));
        for _ in 0..1000 {
            v.advance(0.0, Vec2::new(3.0, -4.0), 0.01);
        }
        let expected = Vec2::from_angle(0.5) * 250.0 + Vec2::new(30.0, -40.0);
        assert!((v.state.position_m - expected).norm() < 1e-10);
    }

    #[test]
    fn series_and_trig_agree_at_the_switch() {
        for h in [0.0999999, 0.1, -0.0999999, 1e-8, 0.05] {
            let (a, b, c, s) = arc_coefficients(h);
            assert!((a - h.sin() / h).abs() < 1e-15, "{h}");
            // (1 − cos h)/h = 2 sin²(h/2)/h avoids the cancellation of the naive form.
            assert!((b - 2.0 * (h / 2.0).sin().powi(2) / h).abs() < 1e-15, "{h}");
            assert!((c - h.cos()).abs() < 1e-15 && (s - h.sin()).abs() < 1e-15, "{h}");
        }
        let (a, b, c, s) = arc_coefficients(0.0);
        assert_eq!((a, b, c, s), (1.0, 0.0, 1.0, 0.0));
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(VehicleParams::new(0.0, 1.0).is_err());
        assert!(VehicleParams::from_turn_radius(25.0, -1.0).is_err());
    }
}
