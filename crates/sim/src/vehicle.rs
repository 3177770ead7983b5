//! The seed paper's point-mass vehicle (eqs. 3, 34, 35):
//! ẋ = v cos ψ + w_x, ẏ = v sin ψ + w_y, ψ̇ = u / v, |u| ≤ v²/r_min,
//! optionally with the roll-lag plant of Stastny's test bed (`tstastny/windy_guidance_test_bed`, `pysrc/simulation_env.py`; docs/modelling-choices.md M19):
//! φ_c = clamp(atan(u/g), ±φ_max), φ̇ = (φ_c − φ)/τ_φ, ψ̇ = g·tan φ/v, and
//! first-order airspeed dynamics V̇ = (V_c − V)/τ_V, V ∈ [V_min, V_max].
//! With both off (the default) it is exactly the paper's model.

use crosswind_core::{InvalidParameter, Vec2, vmath};

/// Standard gravity, m/s².
pub const G_MPS2: f64 = 9.80665;

/// Roll-lag plant (docs/modelling-choices.md M19): the commanded lateral acceleration becomes
/// a bank command φ_c = atan(u/g), clamped to ±`bank_limit_rad`, which the
/// bank follows with a first-order lag of `time_constant_s`; the turn rate
/// is ψ̇ = g·tan φ/v. `time_constant_s = 0` and no limit is the paper's
/// model (ψ̇ = u/v) up to rounding of tan(atan(·)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollDynamics {
    pub time_constant_s: f64,
    pub bank_limit_rad: Option<f64>,
}

impl RollDynamics {
    /// Test-bed default on a line: τ_φ = 0.5 s (Stastny's test bed, `pysrc/simulation_env.py`).
    pub const DEFAULT_TIME_CONSTANT_S: f64 = 0.5;

    /// The exact first-order lag over one held step of `dt_s`: the weight
    /// of the old bank in the new one, e^(−Δt/τ), and in the step's mean,
    /// (τ/Δt)(1 − e^(−Δt/τ)), both from one `exp_m1` (accurate for Δt ≪ τ);
    /// `None` for τ = 0 (the bank is the command). A constant of the
    /// campaign: the SIMD lane groups (`crate::lanes`) compute it once, the
    /// scalar loop at every step, the same bits.
    #[inline]
    pub fn lag_weights(&self, dt_s: f64) -> Option<(f64, f64)> {
        (self.time_constant_s > 0.0).then(|| {
            let x = dt_s / self.time_constant_s;
            let em1 = (-x).exp_m1();
            (1.0 + em1, -em1 / x)
        })
    }
}

/// Where the airspeed command comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AirspeedCommand {
    /// The law's [`airspeed_command_mps`](crosswind_core::GuidanceLaw::airspeed_command_mps)
    /// (NPFG), the nominal airspeed for laws that command none.
    Law,
    /// A fixed command, m/s.
    Fixed(f64),
}

/// First-order airspeed response V̇ = (V_c − V)/τ_V with V_c and V kept in
/// [`min_mps`, `max_mps`] (Stastny's test bed: τ_V = 1 s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AirspeedDynamics {
    pub time_constant_s: f64,
    pub min_mps: f64,
    pub max_mps: f64,
    pub command: AirspeedCommand,
}

/// Vehicle with a lateral-acceleration limit; constant airspeed unless
/// airspeed dynamics are given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParams {
    airspeed_mps: f64,
    u_max_mps2: f64,
    roll: Option<RollDynamics>,
    airspeed: Option<AirspeedDynamics>,
}

impl VehicleParams {
    /// From airspeed and lateral-acceleration limit.
    pub fn new(airspeed_mps: f64, u_max_mps2: f64) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_positive("airspeed_mps", airspeed_mps)?;
        InvalidParameter::require_positive("u_max_mps2", u_max_mps2)?;
        Ok(Self { airspeed_mps, u_max_mps2, roll: None, airspeed: None })
    }

    /// Adds the roll-lag plant.
    pub fn with_roll(mut self, roll: RollDynamics) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_non_negative("roll.time_constant_s", roll.time_constant_s)?;
        if let Some(l) = roll.bank_limit_rad {
            InvalidParameter::require_positive("roll.bank_limit_rad", l)?;
            if l >= std::f64::consts::FRAC_PI_2 {
                return Err(InvalidParameter { name: "roll.bank_limit_rad", value: l, reason: "must be below 90°" });
            }
        }
        self.roll = Some(roll);
        Ok(self)
    }

    /// Adds airspeed dynamics; the nominal airspeed is the initial one.
    pub fn with_airspeed_dynamics(mut self, a: AirspeedDynamics) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_non_negative("airspeed.time_constant_s", a.time_constant_s)?;
        InvalidParameter::require_positive("airspeed.min_mps", a.min_mps)?;
        InvalidParameter::require_positive("airspeed.max_mps", a.max_mps)?;
        if a.min_mps > self.airspeed_mps || a.max_mps < self.airspeed_mps {
            return Err(InvalidParameter {
                name: "airspeed.min_mps",
                value: a.min_mps,
                reason: "[min_mps, max_mps] must contain the nominal airspeed",
            });
        }
        if let AirspeedCommand::Fixed(v) = a.command {
            InvalidParameter::require_positive("airspeed.command_mps", v)?;
        }
        self.airspeed = Some(a);
        Ok(self)
    }

    pub fn roll(&self) -> Option<RollDynamics> {
        self.roll
    }

    pub fn airspeed_dynamics(&self) -> Option<AirspeedDynamics> {
        self.airspeed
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
    /// Bank φ, rad (+ left), used by the roll-lag plant only; starts level.
    pub bank_rad: f64,
    /// Airspeed, m/s; [`Vehicle::new`] sets it to the nominal airspeed.
    pub airspeed_mps: f64,
}

impl VehicleState {
    pub fn new(position_m: Vec2, heading_rad: f64) -> Self {
        Self { position_m, heading: Vec2::from_angle(heading_rad), heading_rad, bank_rad: 0.0, airspeed_mps: 0.0 }
    }
}

/// The vehicle: parameters plus state, advanced by exact arc integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    pub params: VehicleParams,
    pub state: VehicleState,
}

/// The series branch of [`arc_coefficients`], (sinc, versc, cos h, sin h)
/// for |h| < 0.1: Taylor series in Horner form with reciprocal constants
/// (no division in the step loop); the first omitted terms, h¹⁰/11! and
/// h¹¹/12!, are below 1e-16 relative for |h| < 0.1. Also the lane groups'
/// arc (`lanes/group.rs`), which take it at every step.
#[inline(always)]
pub(crate) fn arc_series(h: f64) -> (f64, f64, f64, f64) {
    let h2 = h * h;
    let sinc = 1.0 + h2 * (-1.0 / 6.0 + h2 * (1.0 / 120.0 + h2 * (-1.0 / 5040.0 + h2 * (1.0 / 362_880.0))));
    let versc = h * (0.5 + h2 * (-1.0 / 24.0 + h2 * (1.0 / 720.0 + h2 * (-1.0 / 40_320.0 + h2 * (1.0 / 3_628_800.0)))));
    let cos_h = 1.0 - h * versc;
    let sin_h = h * sinc;
    (sinc, versc, cos_h, sin_h)
}

/// `sin h / h` and `(1 − cos h) / h`, and `cos h`, `sin h`, with series for
/// small `h` (exact to rounding for |h| < 0.1: the first omitted terms are
/// below 1e-16 relative).
#[inline]
fn arc_coefficients(h: f64) -> (f64, f64, f64, f64) {
    if h.abs() < 0.1 {
        arc_series(h)
    } else {
        let (s, c) = h.sin_cos();
        (s / h, (1.0 - c) / h, c, s)
    }
}

impl Vehicle {
    /// The state's airspeed is set to the nominal airspeed.
    pub fn new(params: VehicleParams, mut state: VehicleState) -> Self {
        state.airspeed_mps = params.airspeed_mps;
        Self { params, state }
    }

    /// The lateral acceleration the airframe delivers over the next step
    /// for the (clipped) command `u_mps2`, advancing the bank state.
    ///
    /// Without roll dynamics this is `u_mps2` itself. With them, the bank
    /// follows φ_c exactly over the held step, φ(t+Δt) = φ_c + (φ − φ_c)·e^(−Δt/τ),
    /// and the turn uses the step's mean bank φ̄ = φ_c + (φ − φ_c)·(τ/Δt)(1 − e^(−Δt/τ)):
    /// u_applied = g·tan φ̄.
    #[inline]
    pub fn roll_response(&mut self, u_mps2: f64, dt_s: f64) -> f64 {
        let Some(r) = self.params.roll else {
            return u_mps2;
        };
        // vmath's atan and tan (≤ 1 ulp from libm, docs/modelling-choices.md
        // M27), not libm's: the lane groups (`crate::lanes`) evaluate them for
        // W trials at once, and a trial must be the same bits there and here.
        let mut phi_c = vmath::atan(u_mps2 / G_MPS2);
        if let Some(lim) = r.bank_limit_rad {
            phi_c = phi_c.max(-lim).min(lim);
        }
        let phi0 = self.state.bank_rad;
        let (phi1, mean) = match r.lag_weights(dt_s) {
            Some((decay, mean_weight)) => (phi_c + (phi0 - phi_c) * decay, phi_c + (phi0 - phi_c) * mean_weight),
            None => (phi_c, phi_c),
        };
        self.state.bank_rad = phi1;
        G_MPS2 * vmath::tan(mean)
    }

    /// Advances the airspeed over `dt_s` towards the command (exact
    /// first-order response to a held command, clamped to the limits).
    /// `law_command` is the law's airspeed command for this step, if any.
    #[inline]
    pub fn update_airspeed(&mut self, law_command: Option<f64>, dt_s: f64) {
        let Some(a) = self.params.airspeed else {
            return;
        };
        let vc = match a.command {
            AirspeedCommand::Law => law_command.filter(|v| v.is_finite()).unwrap_or(self.params.airspeed_mps),
            AirspeedCommand::Fixed(v) => v,
        }
        .max(a.min_mps)
        .min(a.max_mps);
        let v = self.state.airspeed_mps;
        self.state.airspeed_mps =
            if a.time_constant_s > 0.0 { vc + (v - vc) * (-dt_s / a.time_constant_s).exp() } else { vc }
                .max(a.min_mps)
                .min(a.max_mps);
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
        self.state.heading * self.state.airspeed_mps + wind_mps
    }

    /// Advances by `dt_s` with the (already clipped) command `u_mps2` and the
    /// wind held constant over the step.
    ///
    /// With u and w held, ψ̇ = u/v is constant and the kinematics integrate in
    /// closed form: the air-relative path is a circular arc of turn h = u·dt/v,
    /// Δp = v·dt·[(sin h/h)·ĉ + ((1 − cos h)/h)·ĉ⊥] + w·dt. This is exact for
    /// the held command (see `constant_turn_follows_the_analytic_circle` below), not an approximation; the only
    /// discretisation error of the closed loop is the zero-order hold itself.
    #[inline]
    pub fn advance(&mut self, u_mps2: f64, wind_mps: Vec2, dt_s: f64) {
        let v = self.state.airspeed_mps;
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

    fn rolling(tau: f64, limit_deg: Option<f64>) -> Vehicle {
        let p = VehicleParams::paper()
            .with_roll(RollDynamics { time_constant_s: tau, bank_limit_rad: limit_deg.map(f64::to_radians) })
            .unwrap();
        Vehicle::new(p, VehicleState::new(Vec2::ZERO, 0.0))
    }

    #[test]
    fn roll_step_response_has_the_time_constant() {
        // Step command to φ_c = 20° from wings level, τ = 0.5 s, dt = 0.01 s.
        let (tau, dt) = (0.5, 0.01);
        let phi_c = 20f64.to_radians();
        let u = G_MPS2 * phi_c.tan();
        let mut v = rolling(tau, None);
        let mut bank = vec![0.0];
        let mut applied = Vec::new();
        for _ in 0..300 {
            applied.push(v.roll_response(u, dt));
            bank.push(v.state.bank_rad);
        }
        // At t = τ the bank has covered 1 − e^(−1) of the step, to rounding.
        let at_tau = bank[(tau / dt).round() as usize];
        assert!((at_tau / phi_c - (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{}", at_tau / phi_c);
        // Time constant measured from the crossing of 63.2 %, interpolated.
        let target = (1.0 - (-1.0f64).exp()) * phi_c;
        let k = bank.iter().position(|&b| b >= target).unwrap();
        let t63 = (k - 1) as f64 * dt + dt * (target - bank[k - 1]) / (bank[k] - bank[k - 1]);
        assert!((t63 - tau).abs() < 1e-3, "t63 = {t63}");
        // The applied acceleration rises monotonically to u.
        assert!(applied.windows(2).all(|w| w[1] >= w[0]));
        assert!(applied[0] > 0.0 && applied[0] < 0.02 * u);
        assert!((applied[299] - u).abs() < 5e-3 * u); // e^(−6) of the step left
    }

    #[test]
    fn bank_limit_is_respected() {
        let mut v = rolling(0.5, Some(35.0));
        let lim = 35f64.to_radians();
        let mut last = 0.0;
        for k in 0..2000 {
            // A command far beyond the bank limit, alternating sign every 5 s.
            let u = if (k / 500) % 2 == 0 { 50.0 } else { -50.0 };
            last = v.roll_response(u, 0.01);
            assert!(v.state.bank_rad.abs() <= lim + 1e-15);
            assert!(last.abs() <= G_MPS2 * lim.tan() + 1e-12);
        }
        assert!((last + G_MPS2 * lim.tan()).abs() < 1e-3, "{last}");
    }

    #[test]
    fn roll_without_lag_or_limit_is_the_paper_model() {
        let mut v = rolling(0.0, None);
        for u in [0.0, 1e-9, -3.7, 8.3333, -8.3333, 0.5] {
            let a = v.roll_response(u, 0.01);
            assert!((a - u).abs() <= 4.0 * f64::EPSILON * u.abs().max(1.0), "{u}: {a}");
        }
    }

    #[test]
    fn airspeed_follows_its_command_with_its_time_constant_and_limits() {
        let a = AirspeedDynamics { time_constant_s: 1.0, min_mps: 18.0, max_mps: 28.0, command: AirspeedCommand::Law };
        let p = VehicleParams::paper().with_airspeed_dynamics(a).unwrap();
        let mut v = Vehicle::new(p, VehicleState::new(Vec2::ZERO, 0.0));
        assert_eq!(v.state.airspeed_mps, 25.0);
        for _ in 0..100 {
            v.update_airspeed(Some(27.0), 0.01);
        }
        // After τ = 1 s: 25 + 2·(1 − e^(−1)).
        assert!((v.state.airspeed_mps - (25.0 + 2.0 * (1.0 - (-1.0f64).exp()))).abs() < 1e-12);
        for _ in 0..2000 {
            v.update_airspeed(Some(40.0), 0.01);
        }
        assert!((v.state.airspeed_mps - 28.0).abs() < 1e-6 && v.state.airspeed_mps <= 28.0);
        for _ in 0..2000 {
            v.update_airspeed(None, 0.01); // no command: back to nominal
        }
        assert!((v.state.airspeed_mps - 25.0).abs() < 1e-6);
        let bad = AirspeedDynamics { min_mps: 26.0, ..a };
        assert!(VehicleParams::paper().with_airspeed_dynamics(bad).is_err());
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(VehicleParams::new(0.0, 1.0).is_err());
        assert!(VehicleParams::from_turn_radius(25.0, -1.0).is_err());
    }
}
