//! L1: the nonlinear guidance logic of Park, Deyst & How ("A New Nonlinear
//! Guidance Logic for Trajectory Tracking", AIAA GNC 2004) as Riseborough,
//! Jones & Tridgell recast it for APM ("L1 control for APM", 2013: explicit
//! period and damping, explicit capture angle, PD loiter) and as the two
//! autopilots ship it:
//!
//! - PX4 (legacy): repository `PX4/PX4-Autopilot`, `src/lib/l1/ECL_L1_Pos_Controller.cpp`
//!   (`navigate_waypoints`, `navigate_loiter`, `set_l1_period`, `set_l1_damping`);
//!   the optional air-velocity fallback is `get_nav_speed_2d` of the legacy
//!   `src/modules/fw_pos_control_l1/FixedwingPositionControl.cpp`.
//! - ArduPilot: repository `ArduPilot/ardupilot`, `libraries/AP_L1_Control/AP_L1_Control.cpp`
//!   (`update_waypoint`, `update_loiter`; parameters NAVL1_PERIOD, NAVL1_DAMPING, NAVL1_XTRACK_I).
//!
//! Both sources are NED and right-positive; the formulas below are written in
//! crosswind's convention (x East, y North, d and u positive LEFT). Because the
//! (N, E) → (E, N) swap is a mirror, every dot product, cross product and
//! atan2 keeps its coordinate form, and the sources' circle flag (+1 =
//! clockwise) becomes s = +1 counter-clockwise (README.md, sign conventions).
//!
//! The arctangents, arcsine and sines are `crosswind_core::vmath`'s (≤ 1 ulp
//! from libm; docs/modelling-choices.md M27), on every path, so that the
//! line law's lane form (`crosswind_sim::lanes::L1Lanes`) gives these bits.

use super::{GuidanceInput, GuidanceLaw, LegContext, finite_command};
use crate::error::InvalidParameter;
use crate::path::{Orbit, Path};
use crate::vec2::Vec2;
use crate::vmath;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// PX4 FW_L1_PERIOD default, s (`src/modules/fw_pos_control_l1/fw_pos_control_l1_params.c`).
pub const PX4_PERIOD_S: f64 = 20.0;
/// PX4 FW_L1_DAMPING default (`src/modules/fw_pos_control_l1/fw_pos_control_l1_params.c`).
pub const PX4_DAMPING: f64 = 0.75;
/// ArduPilot NAVL1_PERIOD default, s (`AP_L1_Control.cpp` var_info).
pub const ARDUPILOT_PERIOD_S: f64 = 17.0;
/// ArduPilot NAVL1_DAMPING default (`AP_L1_Control.cpp` var_info).
pub const ARDUPILOT_DAMPING: f64 = 0.75;
/// ArduPilot NAVL1_XTRACK_I default, 1/s (`AP_L1_Control.cpp` var_info).
pub const ARDUPILOT_XTRACK_I_GAIN: f64 = 0.02;
/// ArduPilot's limit on sin η1, i.e. a 45° capture angle, written as the
/// source writes it (0.7071, not exactly 1/√2).
#[allow(clippy::approx_constant)]
pub const ARDUPILOT_CAPTURE_SIN_MAX: f64 = 0.7071;

/// Behind waypoint A (outside ±135° of the segment's direction): cos 45° as the sources write it.
#[allow(clippy::approx_constant)]
const FLY_TO_A_COS: f64 = 0.7071;
/// PX4: within 100° of the segment's direction, seen from B, the vehicle has passed B.
const PX4_PASSED_B_RAD: f64 = 100.0 * PI / 180.0;
/// ArduPilot: more than 3 s of ground speed past B along the segment.
const ARDUPILOT_PASSED_B_S: f64 = 3.0;
/// Both autopilots floor the ground speed at 0.1 m/s on lines (PX4 also on circles).
pub const MIN_GROUND_SPEED_MPS: f64 = 0.1;
/// ArduPilot floors the ground speed at 1 m/s in `update_loiter`.
const ARDUPILOT_LOITER_MIN_GROUND_SPEED_MPS: f64 = 1.0;
/// Both floor the L1 distance at 0.1 m in sin η1 = … / max(L1, 0.1).
pub const MIN_L1_DISTANCE_M: f64 = 0.1;
/// ArduPilot's cross-track integrator: active while |η1| < 5°, |I| ≤ 0.1 rad,
/// dt capped at 0.1 s, reset after an update gap > 1 s.
pub const XTRACK_I_ACTIVE_RAD: f64 = 5.0 * PI / 180.0;
pub const XTRACK_I_MAX_RAD: f64 = 0.1;
pub const XTRACK_I_DT_MAX_S: f64 = 0.1;
pub const XTRACK_I_GAP_S: f64 = 1.0;
/// PX4 `navigate_loiter`: "hard coded max tangential velocity in the opposite direction", m/s.
const PX4_OPPOSITE_TANGENT_SPEED_MPS: f64 = 2.0;
/// PX4 `get_nav_speed_2d`: below this ground speed the air velocity is used, m/s.
pub const PX4_NAV_SPEED_MIN_GROUND_SPEED_MPS: f64 = 3.0;
/// Closer than this to the loiter centre the radial direction is undefined:
/// ArduPilot uses 0.1 m; PX4 normalises down to FLT_EPSILON.
const ARDUPILOT_CENTRE_RADIUS_M: f64 = 0.1;
const PX4_CENTRE_RADIUS_M: f64 = f32::EPSILON as f64;

/// Which autopilot's L1 to reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum L1Preset {
    /// PX4 ECL L1: period 20 s, damping 0.75, capture up to 90°, no integrator;
    /// loiter guard `v_t < −2 m/s and circle mode`, ground speed floored at 0.1 m/s.
    #[default]
    Px4,
    /// ArduPilot AP_L1_Control: period 17 s, damping 0.75, capture limited to
    /// 45°, cross-track integrator NAVL1_XTRACK_I = 0.02; loiter guard
    /// `flying away from the centre and v_t < 0`, ground speed floored at 1 m/s.
    Ardupilot,
}

impl L1Preset {
    /// Default (period s, damping) of the preset.
    pub fn period_and_damping(self) -> (f64, f64) {
        match self {
            L1Preset::Px4 => (PX4_PERIOD_S, PX4_DAMPING),
            L1Preset::Ardupilot => (ARDUPILOT_PERIOD_S, ARDUPILOT_DAMPING),
        }
    }
}

/// L1 guidance with period T and damping ζ (Park, Deyst & How 2004; Riseborough et al. 2013).
///
/// ```text
/// L1 = ζ·T·V_g/π,   K_L1 = 4ζ²,   u = K_L1·V_g²/L1·sin η = (4πζ/T)·V_g·sin η,   |η| ≤ π/2
/// ```
///
/// V_g = max(|v|, 0.1 m/s) where v is the ground velocity (or a fallback, below).
///
/// **Line (waypoint mode).** On a plain path crosswind lines are infinite, so the segment A→B
/// is taken with A infinitely far behind and B infinitely far ahead: the
/// sources' "behind A, fly to A" and "past B, fly back to B" branches can never
/// fire; only the "else" branch runs:
///
/// ```text
/// η2 = atan2(cross(v, t̂), v·t̂)                       velocity relative to the line
/// η1 = asin(clamp(−d / max(L1, 0.1), ±c))            c = 1 (PX4), 0.7071 = sin 45° (ArduPilot)
/// η  = η1 + I + η2                                   I: ArduPilot's cross-track integrator
/// ```
///
/// (cross(p − A, t̂) = −d for every A on the line, so A never appears.)
///
/// **Mission line legs** ([`GuidanceInput::leg`] = [`LegContext::Line`] with
/// waypoints A, B) add the sources' two branches before the "else" one:
///
/// ```text
/// behind A:  |p − A| > L1 and (p − A)·t̂ / max(|p − A|, 1) < −0.7071  ⇒  η = atan2(cross(v, −â), v·(−â)),  â = unit(p − A)
/// passed B:  PX4: |angle(unit(p − B), t̂)| < 100°;  ArduPilot: (p − A)·t̂ > |AB| + 3·V_g
///                                                                     ⇒  η = atan2(cross(v, −b̂), v·(−b̂)),  b̂ = unit(p − B)
/// ```
///
/// (PX4 `navigate_waypoints`, ArduPilot `update_waypoint`); the integrator
/// only moves in the "else" branch, as in ArduPilot. The switch distance
/// ([`GuidanceLaw::switch_distance_m`]) is the L1 distance ζ·T·V_g/π (PX4
/// `switch_distance`, ArduPilot `turn_distance`, both min(wp_radius, L1)).
///
/// **Leg switches** (`on_leg_switch`) keep the state: ArduPilot's integrator
/// survives a waypoint change (`update_waypoint` runs every cycle and resets
/// I only after an update gap), and PX4's circle-mode flag is the loiter's
/// own memory. After a loiter, ArduPilot's next `update_waypoint` sees the
/// update gap and restarts I at 0: crosswind clears I in loiter mode, which
/// changes no orbit command (I is not read there).
///
/// The integrator (ArduPilot, gain k_I = NAVL1_XTRACK_I): while |η1| < 5°,
/// I ← clamp(I + η1·k_I·dt, ±0.1 rad) with dt = min(`input.dt_s`, 0.1 s); a gap
/// dt > 1 s resets I first. `reset()` clears it.
///
/// **Orbit (loiter mode)**, centre c, radius R, direction s, û = (p − c)/|p − c|:
///
/// ```text
/// capture: η_c = clamp(atan2(cross(û, v), −v·û), ±π/2),  u_cap = (4πζ/T)·V_g·sin η_c   (fly at the centre)
/// circle:  ω = 2π/T,  e = |p − c| − R,  ė = v·û,  u_pd = ω²·e + 2ζω·ė
///          v_t = s·cross(û, v),  u_ctr = v_t² / max(R/2, R + e),  u_circ = s·(u_pd + u_ctr)
/// guard:   PX4: v_t < −2 m/s and circle mode at the previous step;  ArduPilot: v·û > 0 and v_t < 0
///          ⇒ u_pd ← max(u_pd, 0)
/// u = u_cap if e > 0 and s·u_cap < s·u_circ (capture mode), else u_circ (circle mode)
/// ```
///
/// ArduPilot floors V_g at 1 m/s here. Within 0.1 m of the centre (PX4:
/// 1.19e-7 m, below which PX4 itself would use a zero vector) û is the
/// direction of v, or of the heading when |v| < 0.1 m/s (ArduPilot's rule, for
/// both presets). ArduPilot's EAS2TAS² radius scaling is 1 at sea level and
/// is not applied.
///
/// **Optional fallbacks** (both off by default, either preset):
/// - PX4 `get_nav_speed_2d` ([`L1::with_air_velocity_fallback`]): v := V_a·(cos ψ, sin ψ)
///   when that air velocity is more than 90° from v_g or |v_g| < 3 m/s (lines and orbits).
/// - ArduPilot "moving forwards" (PR #24834, [`L1::with_moving_forwards_fallback`]):
///   on lines, v := 0.1 m/s·(cos ψ, sin ψ) when |v_g| < 0.1 m/s or v_g is 90° or more from the heading.
///
/// Not implemented: ArduPilot's `_prevent_indecision` (keeps the previous η
/// when |η| > 0.9π flips sign), the loiter-reached hysteresis and
/// MIN_GROUNDSPD (an airspeed demand; crosswind's vehicle flies at constant airspeed).
///
/// **Linearisation** (after Park, Deyst & How 2004): on a line in still air, for small d
/// and heading error, η ≈ −d/L1 − ḋ/V, so u ≈ −(2π/T)²·d − (4πζ/T)·ḋ and,
/// with d̈ = u, the loop is second order with ωn = 2π/T and damping ζ,
/// independent of speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L1 {
    preset: L1Preset,
    period_s: f64,
    damping: f64,
    xtrack_i_gain: f64,
    capture_sin_max: f64,
    air_velocity_fallback: bool,
    moving_forwards_fallback: bool,
    /// Cross-track integrator I, rad (ArduPilot).
    xtrack_i_rad: f64,
    /// Whether the previous loiter step was in circle mode (PX4's guard).
    circle_mode: bool,
}

impl Default for L1 {
    fn default() -> Self {
        Self::from_preset(L1Preset::Px4)
    }
}

impl L1 {
    /// The preset with its default period and damping (and, for ArduPilot,
    /// the cross-track integrator and the 45° capture angle).
    pub fn from_preset(preset: L1Preset) -> Self {
        Self::new(preset, None, None).expect("preset defaults are valid")
    }

    /// The preset with optional overrides of the period (s, > 0) and damping (> 0).
    pub fn new(preset: L1Preset, period_s: Option<f64>, damping: Option<f64>) -> Result<Self, InvalidParameter> {
        let (default_period, default_damping) = preset.period_and_damping();
        let period_s = InvalidParameter::require_positive("period_s", period_s.unwrap_or(default_period))?;
        let damping = InvalidParameter::require_positive("damping", damping.unwrap_or(default_damping))?;
        let (xtrack_i_gain, capture_sin_max) = match preset {
            L1Preset::Px4 => (0.0, 1.0),
            L1Preset::Ardupilot => (ARDUPILOT_XTRACK_I_GAIN, ARDUPILOT_CAPTURE_SIN_MAX),
        };
        Ok(Self {
            preset,
            period_s,
            damping,
            xtrack_i_gain,
            capture_sin_max,
            air_velocity_fallback: false,
            moving_forwards_fallback: false,
            xtrack_i_rad: 0.0,
            circle_mode: false,
        })
    }

    /// Replaces the cross-track integrator gain, 1/s (≥ 0; 0 disables it).
    /// ArduPilot allows 0–0.1.
    pub fn with_xtrack_i_gain(mut self, gain: f64) -> Result<Self, InvalidParameter> {
        self.xtrack_i_gain = InvalidParameter::require_non_negative("xtrack_i_gain", gain)?;
        self.xtrack_i_rad = 0.0;
        Ok(self)
    }

    /// PX4's `get_nav_speed_2d`: fly on the air velocity when the ground
    /// velocity points more than 90° away from it or is below 3 m/s.
    pub fn with_air_velocity_fallback(mut self, enabled: bool) -> Self {
        self.air_velocity_fallback = enabled;
        self
    }

    /// ArduPilot's "moving forwards" check on lines: when not moving
    /// forwards, fly on 0.1 m/s along the heading (wings level on the heading).
    pub fn with_moving_forwards_fallback(mut self, enabled: bool) -> Self {
        self.moving_forwards_fallback = enabled;
        self
    }

    pub fn preset(&self) -> L1Preset {
        self.preset
    }
    pub fn period_s(&self) -> f64 {
        self.period_s
    }
    pub fn damping(&self) -> f64 {
        self.damping
    }
    pub fn xtrack_i_gain(&self) -> f64 {
        self.xtrack_i_gain
    }
    /// The limit on |sin η1| (1 for PX4, 0.7071 for ArduPilot).
    pub fn capture_sin_max(&self) -> f64 {
        self.capture_sin_max
    }
    /// Whether PX4's `get_nav_speed_2d` fallback is on.
    pub fn air_velocity_fallback(&self) -> bool {
        self.air_velocity_fallback
    }
    /// Whether ArduPilot's moving-forwards fallback is on.
    pub fn moving_forwards_fallback(&self) -> bool {
        self.moving_forwards_fallback
    }
    /// Current value of the cross-track integrator I, rad.
    pub fn xtrack_integrator_rad(&self) -> f64 {
        self.xtrack_i_rad
    }

    /// L1 distance ζ·T·V_g/π at ground speed `ground_speed_mps`, m.
    pub fn l1_distance_m(&self, ground_speed_mps: f64) -> f64 {
        self.damping * self.period_s / PI * ground_speed_mps
    }

    /// K_L1·V_g²/L1 per unit V_g: 4πζ/T, 1/s.
    #[inline]
    fn gain_per_s(&self) -> f64 {
        4.0 * PI * self.damping / self.period_s
    }

    /// The velocity and ground speed the line mode flies on (after
    /// ArduPilot's moving-forwards fallback, when enabled).
    #[inline]
    fn line_velocity(&self, input: &GuidanceInput<'_>, velocity: Vec2) -> (Vec2, f64) {
        let mut v = velocity;
        if self.moving_forwards_fallback
            && (v.norm() < MIN_GROUND_SPEED_MPS || input.heading.dot(v) <= 0.0 || !v.is_finite())
        {
            v = input.heading * MIN_GROUND_SPEED_MPS;
        }
        (v, v.norm().max(MIN_GROUND_SPEED_MPS))
    }

    /// Waypoint mode on a mission line leg A → B: fly to A from behind it,
    /// back to B once past it, else the line (see the type's doc).
    fn waypoint_command(&mut self, input: &GuidanceInput<'_>, velocity: Vec2, a: Vec2, b: Vec2) -> f64 {
        let (v, ground_speed) = self.line_velocity(input, velocity);
        let l1 = self.l1_distance_m(ground_speed);
        let t = input.frame.tangent;
        let a_to_p = input.position_m - a;
        let dist_a = a_to_p.norm();
        let along = a_to_p.dot(t);
        let behind_a = dist_a > l1 && along / dist_a.max(1.0) < -FLY_TO_A_COS;
        let passed_b = match self.preset {
            L1Preset::Px4 => (input.position_m - b)
                .try_normalize()
                .is_some_and(|b_to_p| vmath::atan2(b_to_p.cross(t), b_to_p.dot(t)).abs() < PX4_PASSED_B_RAD),
            L1Preset::Ardupilot => along > (b - a).norm() + ARDUPILOT_PASSED_B_S * ground_speed,
        };
        let target = if behind_a {
            Some(a)
        } else if passed_b {
            Some(b)
        } else {
            None
        };
        match target.and_then(|w| (input.position_m - w).try_normalize()) {
            Some(away) => {
                let to_point = -away;
                let eta = vmath::atan2(v.cross(to_point), v.dot(to_point)).clamp(-FRAC_PI_2, FRAC_PI_2);
                self.circle_mode = false;
                self.gain_per_s() * ground_speed * vmath::sin(eta)
            }
            None => self.line_command(input, velocity),
        }
    }

    /// Waypoint mode on an infinite line ("else" branch only, see the type's doc).
    fn line_command(&mut self, input: &GuidanceInput<'_>, velocity: Vec2) -> f64 {
        let (v, ground_speed) = self.line_velocity(input, velocity);
        let l1 = self.l1_distance_m(ground_speed);
        let t = input.frame.tangent;
        let eta2 = vmath::atan2(v.cross(t), v.dot(t));
        let sin_eta1 =
            (-input.frame.cross_track_m / l1.max(MIN_L1_DISTANCE_M)).clamp(-self.capture_sin_max, self.capture_sin_max);
        let mut eta1 = vmath::asin(sin_eta1);
        if self.xtrack_i_gain > 0.0 {
            let mut dt = if input.dt_s.is_finite() { input.dt_s.max(0.0) } else { 0.0 };
            if dt > XTRACK_I_GAP_S {
                self.xtrack_i_rad = 0.0;
            }
            dt = dt.min(XTRACK_I_DT_MAX_S);
            if eta1.abs() < XTRACK_I_ACTIVE_RAD {
                self.xtrack_i_rad =
                    (self.xtrack_i_rad + eta1 * self.xtrack_i_gain * dt).clamp(-XTRACK_I_MAX_RAD, XTRACK_I_MAX_RAD);
            }
            eta1 += self.xtrack_i_rad;
        }
        let eta = (eta1 + eta2).clamp(-FRAC_PI_2, FRAC_PI_2);
        self.circle_mode = false;
        self.gain_per_s() * ground_speed * vmath::sin(eta)
    }

    /// Loiter mode: PD + centripetal with capture.
    fn orbit_command(&mut self, input: &GuidanceInput<'_>, orbit: &Orbit, v: Vec2) -> f64 {
        let (floor, centre_radius) = match self.preset {
            L1Preset::Px4 => (MIN_GROUND_SPEED_MPS, PX4_CENTRE_RADIUS_M),
            L1Preset::Ardupilot => (ARDUPILOT_LOITER_MIN_GROUND_SPEED_MPS, ARDUPILOT_CENTRE_RADIUS_M),
        };
        // ArduPilot restarts the waypoint integrator after a loiter (module doc).
        self.xtrack_i_rad = 0.0;
        let ground_speed = v.norm().max(floor);
        let radius = orbit.radius_m();
        let s = orbit.direction().sign();
        let r = input.position_m - orbit.centre_m();
        let dist = r.norm();
        let u_hat = if dist > centre_radius {
            r * (1.0 / dist)
        } else if v.norm() >= MIN_GROUND_SPEED_MPS {
            v.try_normalize().unwrap_or(input.heading)
        } else {
            input.heading
        };
        // Capture: fly at the centre.
        let xtrack_vel_centre = u_hat.cross(v);
        let ltrack_vel_centre = -v.dot(u_hat);
        let eta = vmath::atan2(xtrack_vel_centre, ltrack_vel_centre).clamp(-FRAC_PI_2, FRAC_PI_2);
        let u_capture = self.gain_per_s() * ground_speed * vmath::sin(eta);
        // Circle: PD on the radial error plus centripetal.
        let omega = TAU / self.period_s;
        let error = dist - radius;
        let error_rate = -ltrack_vel_centre;
        let mut u_pd = omega * omega * error + 2.0 * self.damping * omega * error_rate;
        let tangent_speed = s * xtrack_vel_centre;
        let wrong_way = match self.preset {
            L1Preset::Px4 => tangent_speed < -PX4_OPPOSITE_TANGENT_SPEED_MPS && self.circle_mode,
            L1Preset::Ardupilot => ltrack_vel_centre < 0.0 && tangent_speed < 0.0,
        };
        if wrong_way {
            u_pd = u_pd.max(0.0);
        }
        let u_centripetal = tangent_speed * tangent_speed / (0.5 * radius).max(radius + error);
        let u_circle = s * (u_pd + u_centripetal);
        if error > 0.0 && s * u_capture < s * u_circle {
            self.circle_mode = false;
            u_capture
        } else {
            self.circle_mode = true;
            u_circle
        }
    }
}

impl GuidanceLaw for L1 {
    fn name(&self) -> &'static str {
        match self.preset {
            L1Preset::Px4 => "l1_px4",
            L1Preset::Ardupilot => "l1_ardupilot",
        }
    }

    fn command(&mut self, input: &GuidanceInput<'_>) -> f64 {
        let mut v = input.ground_velocity_mps;
        if self.air_velocity_fallback {
            let air = input.heading * input.airspeed_mps;
            if air.dot(v) < 0.0 || v.norm() < PX4_NAV_SPEED_MIN_GROUND_SPEED_MPS {
                v = air;
            }
        }
        let u = match (input.path, input.leg) {
            (Path::Line(_), Some(LegContext::Line { from_m, to_m, .. })) => {
                self.waypoint_command(input, v, from_m, to_m)
            }
            (Path::Line(_), _) => self.line_command(input, v),
            (Path::Orbit(orbit), _) => self.orbit_command(input, orbit, v),
        };
        finite_command(u)
    }

    fn reset(&mut self) {
        self.xtrack_i_rad = 0.0;
        self.circle_mode = false;
    }

    /// Keeps the integrator and the circle-mode flag (see the type's doc).
    fn on_leg_switch(&mut self) {}

    /// The L1 distance ζ·T·V_g/π at the input's ground speed (floored at 0.1 m/s).
    fn switch_distance_m(&self, input: &GuidanceInput<'_>) -> Option<f64> {
        Some(self.l1_distance_m(input.ground_velocity_mps.norm().max(MIN_GROUND_SPEED_MPS)))
    }
}

#[cfg(test)]
// The tests check ArduPilot's literal 0.7071, which is not exactly 1/√2.
#[allow(clippy::approx_constant)]
mod tests {
    use super::*;
    use crate::guidance::test_support::{assert_finite_on_awkward_inputs, input_at, line, orbit};
    use crate::path::{Line, OrbitDirection};
    use std::f64::consts::FRAC_PI_4;

    /// Left normal of the test line.
    fn left() -> Vec2 {
        Vec2::from_angle(3.0 * FRAC_PI_4)
    }

    fn presets() -> [L1; 2] {
        [L1::from_preset(L1Preset::Px4), L1::from_preset(L1Preset::Ardupilot)]
    }

    #[test]
    fn defaults_match_the_sources() {
        let px4 = L1::default();
        assert_eq!((px4.period_s(), px4.damping(), px4.xtrack_i_gain(), px4.capture_sin_max()), (20.0, 0.75, 0.0, 1.0));
        let ap = L1::from_preset(L1Preset::Ardupilot);
        assert_eq!((ap.period_s(), ap.damping(), ap.xtrack_i_gain(), ap.capture_sin_max()), (17.0, 0.75, 0.02, 0.7071));
        // L1 = ζ·T·V/π ≈ 72 m at T = 20 s, ζ = 0.75, V = 15 m/s (PX4 issue #12406).
        assert!((px4.l1_distance_m(15.0) - 0.75 * 20.0 * 15.0 / PI).abs() < 1e-12);
        assert!((px4.l1_distance_m(15.0) - 71.6).abs() < 0.05);
        let custom = L1::new(L1Preset::Ardupilot, Some(12.0), Some(0.8)).unwrap();
        assert_eq!((custom.period_s(), custom.damping(), custom.xtrack_i_gain()), (12.0, 0.8, 0.02));
        assert_eq!(px4.name(), "l1_px4");
        assert_eq!(ap.name(), "l1_ardupilot");
    }

    #[test]
    fn left_of_the_line_turns_right() {
        let path = line();
        for mut law in presets() {
            for d in [0.5, 10.0, 60.0, 500.0] {
                let u_left = law.command(&input_at(&path, left() * d, FRAC_PI_4, 25.0, Vec2::ZERO));
                law.reset();
                let u_right = law.command(&input_at(&path, left() * -d, FRAC_PI_4, 25.0, Vec2::ZERO));
                law.reset();
                assert!(u_left < 0.0 && u_right > 0.0, "{:?} d = {d}: {u_left}, {u_right}", law.preset());
                assert!((u_left + u_right).abs() < 1e-12 * u_left.abs());
            }
            // On the line, aligned: nothing to do.
            assert!(law.command(&input_at(&path, Vec2::ZERO, FRAC_PI_4, 25.0, Vec2::ZERO)).abs() < 1e-12);
        }
    }

    #[test]
    fn line_command_is_the_l1_formula() {
        // u = K_L1·V²/L1·sin(η1 + η2) with L1 = ζTV/π, K_L1 = 4ζ², at a generic state.
        let path = line();
        let (v, d, heading_error) = (25.0, 30.0, 0.2);
        let inp = input_at(&path, left() * d, FRAC_PI_4 + heading_error, v, Vec2::ZERO);
        let mut law = L1::default();
        let l1 = 0.75 * 20.0 * v / PI;
        let eta = (-d / l1).asin() - heading_error;
        let expected = 4.0 * 0.75 * 0.75 * v * v / l1 * eta.sin();
        let u = law.command(&inp);
        assert!((u - expected).abs() < 1e-12 * expected.abs(), "{u} vs {expected}");
    }

    /// The small-error PD gains of the line mode, measured from the code's
    /// output by central differences about (d, ḋ) = (0, 0) in still air:
    /// k_d = −∂u/∂d at zero heading error, k_v = −∂u/∂ḋ = −(∂u/∂θ)/V at d = 0
    /// (ḋ = V sin θ for a heading error θ). With d̈ = u the loop is
    /// d̈ + k_v·ḋ + k_d·d = 0, so ωn = √k_d and ζ = k_v/(2ωn).
    fn line_pd_gains(law: &L1, v: f64) -> (f64, f64) {
        let path = line();
        let eval = |d: f64, theta: f64| {
            let mut law = *law;
            let mut inp = input_at(&path, left() * d, FRAC_PI_4 + theta, v, Vec2::ZERO);
            inp.dt_s = 0.0; // keep ArduPilot's integrator out of the derivative
            law.command(&inp)
        };
        let (hd, ht) = (1e-3, 1e-6);
        let k_d = -(eval(hd, 0.0) - eval(-hd, 0.0)) / (2.0 * hd);
        let k_v = -(eval(0.0, ht) - eval(0.0, -ht)) / (2.0 * ht) / v;
        (k_d, k_v)
    }

    #[test]
    fn linearised_line_loop_has_the_designed_frequency_and_damping() {
        // Park, Deyst & How 2004: u = (4πζ/T)·V_g·sin η ⇒ ωn = 2π/T, damping ζ, for any speed.
        for law in [
            L1::from_preset(L1Preset::Px4),
            L1::from_preset(L1Preset::Ardupilot),
            L1::new(L1Preset::Px4, Some(12.0), Some(0.6)).unwrap(),
        ] {
            for v in [15.0, 25.0, 40.0] {
                let (k_d, k_v) = line_pd_gains(&law, v);
                let omega_n = k_d.sqrt();
                let zeta = k_v / (2.0 * omega_n);
                let omega_design = TAU / law.period_s();
                assert!((omega_n / omega_design - 1.0).abs() < 1e-7, "{:?} v = {v}: ωn = {omega_n}", law.preset());
                assert!((zeta / law.damping() - 1.0).abs() < 1e-7, "{:?} v = {v}: ζ = {zeta}", law.preset());
                // Equivalently, the gains are (2π/T)² and 4πζ/T.
                assert!((k_v - 4.0 * PI * law.damping() / law.period_s()).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn ardupilot_limits_the_capture_angle_to_45_degrees() {
        let path = line();
        let v = 25.0;
        for (preset, sin_eta) in [(L1Preset::Px4, -0.9), (L1Preset::Ardupilot, -0.7071)] {
            let mut law = L1::from_preset(preset);
            let d = 0.9 * law.l1_distance_m(v);
            let u = law.command(&input_at(&path, left() * d, FRAC_PI_4, v, Vec2::ZERO));
            let expected = 4.0 * PI * 0.75 / law.period_s() * v * sin_eta;
            // The integrator is inactive: |η1| > 5°.
            assert_eq!(law.xtrack_integrator_rad(), 0.0);
            assert!((u - expected).abs() < 1e-9, "{preset:?}: {u} vs {expected}");
        }
    }

    #[test]
    fn ardupilot_cross_track_integrator_accumulates_clamps_and_resets() {
        let path = line();
        let v = 25.0;
        let d = 1.0;
        let mut inp = input_at(&path, left() * d, FRAC_PI_4, v, Vec2::ZERO);
        inp.dt_s = 0.05;
        let mut law = L1::from_preset(L1Preset::Ardupilot);
        let eta1 = (-d / law.l1_distance_m(v)).asin();
        let fresh = law.command(&inp);
        for n in 2..=10 {
            law.command(&inp);
            let expected = n as f64 * eta1 * 0.02 * 0.05;
            assert!((law.xtrack_integrator_rad() - expected).abs() < 1e-15, "n = {n}");
        }
        // The integrator pushes η1 further: a stronger turn back to the line.
        assert!(law.command(&inp) < fresh);
        // dt is capped at 0.1 s.
        let before = law.xtrack_integrator_rad();
        inp.dt_s = 0.5;
        law.command(&inp);
        assert!((law.xtrack_integrator_rad() - before - eta1 * 0.02 * 0.1).abs() < 1e-15);
        // Clamped at 0.1 rad.
        for _ in 0..100_000 {
            law.command(&inp);
        }
        assert_eq!(law.xtrack_integrator_rad(), -0.1);
        // A gap of more than 1 s restarts it (then it integrates one capped step).
        inp.dt_s = 2.0;
        law.command(&inp);
        assert!((law.xtrack_integrator_rad() - eta1 * 0.02 * 0.1).abs() < 1e-15);
        // reset() clears it.
        inp.dt_s = 0.05;
        law.reset();
        assert_eq!(law.xtrack_integrator_rad(), 0.0);
        assert_eq!(law.command(&inp), fresh);
        // PX4 has no integrator; a zero gain disables ArduPilot's.
        let mut px4 = L1::default();
        let mut off = L1::from_preset(L1Preset::Ardupilot).with_xtrack_i_gain(0.0).unwrap();
        for _ in 0..10 {
            px4.command(&inp);
            off.command(&inp);
        }
        assert_eq!(px4.xtrack_integrator_rad(), 0.0);
        assert_eq!(off.xtrack_integrator_rad(), 0.0);
    }

    #[test]
    fn circle_stationary_point() {
        // On the circle, tangent, still air: e = ė = 0, v_t = V, u = s·V²/R exactly.
        for mut law in presets() {
            for dir in [OrbitDirection::Clockwise, OrbitDirection::CounterClockwise] {
                let s = dir.sign();
                let path = orbit(dir);
                for (v, angle) in [(25.0, 0.0), (15.0, 2.0), (25.0, -2.5)] {
                    let p = Vec2::from_angle(angle) * 250.0;
                    let psi = angle + s * FRAC_PI_2;
                    let u = law.command(&input_at(&path, p, psi, v, Vec2::ZERO));
                    assert!((u - s * v * v / 250.0).abs() < 1e-12, "{:?} {dir:?}: u = {u}", law.preset());
                }
            }
        }
    }

    #[test]
    fn orbit_signs_and_capture_mode() {
        for mut law in presets() {
            for dir in [OrbitDirection::Clockwise, OrbitDirection::CounterClockwise] {
                let s = dir.sign();
                let path = orbit(dir);
                let psi = s * FRAC_PI_2; // tangent at (r, 0)
                let at = |law: &mut L1, r: f64| {
                    law.reset();
                    let inp = input_at(&path, Vec2::new(r, 0.0), psi, 25.0, Vec2::ZERO);
                    (inp.cross_track_m(), law.command(&inp))
                };
                let (_, u_on) = at(&mut law, 250.0);
                for offset in [5.0, 20.0] {
                    // Left of travel: inside a CCW orbit, outside a CW one.
                    let (d_out, u_out) = at(&mut law, 250.0 + offset);
                    let (d_in, u_in) = at(&mut law, 250.0 - offset);
                    let (u_left, u_right) = if d_out > 0.0 { (u_out, u_in) } else { (u_in, u_out) };
                    assert!(d_out * d_in < 0.0);
                    assert!(u_left < u_on && u_on < u_right, "{:?} {dir:?} {offset}", law.preset());
                }
                // Far outside, flying the tangent: capture mode, a full-η turn to the centre.
                let (_, u_far) = at(&mut law, 1250.0);
                let expected = s * 4.0 * PI * 0.75 / law.period_s() * 25.0;
                assert!((u_far - expected).abs() < 1e-9, "{:?} {dir:?}: {u_far} vs {expected}", law.preset());
                assert!(!law.circle_mode);
            }
        }
    }

    #[test]
    fn wrong_way_guards() {
        // Flying the wrong way round a CCW orbit, 10 m inside (e = −10 m), v_t ≈ −25 m/s.
        let path = orbit(OrbitDirection::CounterClockwise);
        let u_hat = Vec2::new(1.0, 0.0);
        let expected = |law: &L1, v: Vec2, guarded: bool| {
            let omega = TAU / law.period_s();
            let pd = omega * omega * -10.0 + 2.0 * law.damping() * omega * v.dot(u_hat);
            let pd = if guarded { pd.max(0.0) } else { pd };
            pd + u_hat.cross(v).powi(2) / 240.0
        };
        // Heading slightly towards the centre (v·û < 0).
        let inp = input_at(&path, Vec2::new(240.0, 0.0), -FRAC_PI_2 - 0.05, 25.0, Vec2::ZERO);
        let v = inp.ground_velocity_mps;
        // PX4: the PD term (negative) is cut only once the law is already in circle mode.
        let mut law = L1::default();
        let first = law.command(&inp);
        assert!(law.circle_mode);
        assert!((first - expected(&law, v, false)).abs() < 1e-12, "{first}");
        let second = law.command(&inp);
        assert!((second - expected(&law, v, true)).abs() < 1e-12, "{second}");
        assert!(second > first);
        // ArduPilot: the guard needs v·û > 0 (moving away from the centre) as well; not here.
        let mut ap = L1::from_preset(L1Preset::Ardupilot);
        for _ in 0..2 {
            assert!((ap.command(&inp) - expected(&ap, v, false)).abs() < 1e-12);
        }
        // Heading slightly outwards (v·û > 0): ArduPilot's guard cuts the PD term at once.
        let inp = input_at(&path, Vec2::new(240.0, 0.0), -FRAC_PI_2 + 0.05, 25.0, Vec2::ZERO);
        let v = inp.ground_velocity_mps;
        ap.reset();
        let u = ap.command(&inp);
        assert!(expected(&ap, v, false) < expected(&ap, v, true));
        assert!((u - expected(&ap, v, true)).abs() < 1e-12, "{u}");
    }

    #[test]
    fn air_velocity_fallback_flies_on_the_air_velocity() {
        // 30 m/s headwind against 25 m/s airspeed: blown backwards along the line.
        let path = Path::Line(Line::new(Vec2::ZERO, 0.0).unwrap());
        let inp = input_at(&path, Vec2::ZERO, 0.0, 25.0, Vec2::new(-30.0, 0.0));
        // Plain L1: the ground velocity points backwards, η2 = π → clamped to π/2, a full turn.
        let u_plain = L1::default().command(&inp);
        assert!((u_plain.abs() - 4.0 * PI * 0.75 / 20.0 * 5.0).abs() < 1e-9, "{u_plain}");
        // With get_nav_speed_2d the air velocity is aligned with the line: no command.
        let mut law = L1::default().with_air_velocity_fallback(true);
        assert_eq!(law.command(&inp), 0.0);
        // Slow but forwards (|v_g| = 2 m/s < 3 m/s) also switches to the air velocity.
        let inp = input_at(&path, Vec2::new(0.0, 10.0), 0.0, 25.0, Vec2::new(-23.0, 0.0));
        let u = law.command(&inp);
        let eta1 = (-10.0 / law.l1_distance_m(25.0)).asin();
        assert!((u - 4.0 * PI * 0.75 / 20.0 * 25.0 * eta1.sin()).abs() < 1e-9, "{u}");
    }

    #[test]
    fn moving_forwards_fallback_keeps_the_wings_nearly_level() {
        let path = Path::Line(Line::new(Vec2::ZERO, 0.0).unwrap());
        let inp = input_at(&path, Vec2::new(0.0, 50.0), 0.3, 25.0, Vec2::new(-30.0, 0.0));
        let mut law = L1::from_preset(L1Preset::Ardupilot).with_moving_forwards_fallback(true);
        let u = law.command(&inp);
        // v := 0.1 m/s along the heading: η2 = −0.3 rad, L1 = 0.41 m so η1 is at the 45° limit,
        // and |u| ≤ (4πζ/T)·0.1 m/s ≈ 0.055 m/s² (`AP_L1_Control.cpp`, `update_waypoint`).
        let expected = 4.0 * PI * 0.75 / 17.0 * 0.1 * ((-0.7071f64).asin() - 0.3).sin();
        assert!((u - expected).abs() < 1e-12, "{u} vs {expected}");
        assert!(u.abs() <= 4.0 * PI * 0.75 / 17.0 * 0.1);
        assert!(L1::from_preset(L1Preset::Ardupilot).command(&inp).abs() > 1.0);
    }

    /// An input on the east-bound line A = (0, 0) → B = (1000, 0), as a mission leg.
    fn leg_input(path: &Path, p: Vec2, psi: f64, v: f64) -> GuidanceInput<'_> {
        let mut inp = input_at(path, p, psi, v, Vec2::ZERO);
        inp.leg = Some(LegContext::Line { index: 0, from_m: Vec2::ZERO, to_m: Vec2::new(1000.0, 0.0) });
        inp
    }

    fn east_line() -> Path {
        Path::Line(Line::new(Vec2::ZERO, 0.0).unwrap())
    }

    /// u for flying at `target` from `p` with velocity `v` east-bound: (4πζ/T)·V·sin(clamp(η)).
    fn fly_at(law: &L1, p: Vec2, v: f64, target: Vec2) -> f64 {
        let to = (target - p).try_normalize().unwrap();
        let vel = Vec2::new(v, 0.0);
        let eta = vel.cross(to).atan2(vel.dot(to)).clamp(-FRAC_PI_2, FRAC_PI_2);
        4.0 * PI * law.damping() / law.period_s() * v * eta.sin()
    }

    #[test]
    fn between_the_waypoints_a_leg_is_flown_as_the_plain_line() {
        let path = east_line();
        for mut law in presets() {
            for p in [Vec2::new(100.0, 30.0), Vec2::new(900.0, -60.0), Vec2::new(-50.0, 20.0)] {
                let mut plain = law;
                let a = law.command(&leg_input(&path, p, 0.3, 25.0));
                let b = plain.command(&input_at(&path, p, 0.3, 25.0, Vec2::ZERO));
                assert_eq!(a.to_bits(), b.to_bits(), "{:?} at {p:?}", law.preset());
                assert_eq!(law.xtrack_integrator_rad().to_bits(), plain.xtrack_integrator_rad().to_bits());
            }
        }
    }

    #[test]
    fn behind_a_and_farther_than_l1_flies_to_a() {
        // (−300, 100): 316 m from A (> L1 = 119 m at 25 m/s), 161.6° behind (beyond ±135°).
        let path = east_line();
        let p = Vec2::new(-300.0, 100.0);
        for mut law in presets() {
            let u = law.command(&leg_input(&path, p, 0.0, 25.0));
            let expected = fly_at(&law, p, 25.0, Vec2::ZERO);
            assert!((u - expected).abs() < 1e-12, "{:?}: {u} vs {expected}", law.preset());
            assert!(u < 0.0, "A is to the right of an east-bound vehicle north-west of it");
            let line = law.command(&input_at(&path, p, 0.0, 25.0, Vec2::ZERO));
            assert!((u - line).abs() > 0.1, "the branch must differ from the line: {u} vs {line}");
        }
        // Closer than L1 (100 m behind, 10 m off): the line rule.
        let q = Vec2::new(-100.0, 10.0);
        let mut law = L1::default();
        let mut plain = law;
        assert_eq!(
            law.command(&leg_input(&path, q, 0.0, 25.0)),
            plain.command(&input_at(&path, q, 0.0, 25.0, Vec2::ZERO))
        );
    }

    #[test]
    fn passed_b_flies_back_to_b_by_each_sources_rule() {
        let path = east_line();
        let b = Vec2::new(1000.0, 0.0);
        // (1050, 50): PX4 has passed B (45° < 100°); ArduPilot has not (1050 < 1000 + 3·25).
        let p = Vec2::new(1050.0, 50.0);
        let mut px4 = L1::from_preset(L1Preset::Px4);
        assert!((px4.command(&leg_input(&path, p, 0.0, 25.0)) - fly_at(&px4, p, 25.0, b)).abs() < 1e-12);
        let mut ap = L1::from_preset(L1Preset::Ardupilot);
        let mut plain = ap;
        assert_eq!(
            ap.command(&leg_input(&path, p, 0.0, 25.0)),
            plain.command(&input_at(&path, p, 0.0, 25.0, Vec2::ZERO))
        );
        // (1100, 50): past B by more than 3 s of ground speed: ArduPilot flies back too.
        let q = Vec2::new(1100.0, 50.0);
        let mut ap = L1::from_preset(L1Preset::Ardupilot);
        assert!((ap.command(&leg_input(&path, q, 0.0, 25.0)) - fly_at(&ap, q, 25.0, b)).abs() < 1e-12);
        // PX4: 60 m to the side and 11.7 m short of B, 101° from the segment seen from B: not passed.
        let side = Vec2::new(1000.0 - 60.0 * (11f64.to_radians()).tan(), 60.0);
        let mut px4 = L1::default();
        let mut plain = px4;
        assert_eq!(
            px4.command(&leg_input(&path, side, 0.0, 25.0)),
            plain.command(&input_at(&path, side, 0.0, 25.0, Vec2::ZERO))
        );
    }

    #[test]
    fn leg_switch_keeps_the_integrator_and_a_loiter_clears_it() {
        // ArduPilot: I builds up on a line, survives the switch to the next line, and
        // restarts at 0 after a loiter (update gap in the source).
        let path = east_line();
        let mut law = L1::from_preset(L1Preset::Ardupilot);
        for _ in 0..100 {
            law.command(&leg_input(&path, Vec2::new(100.0, -3.0), 0.0, 25.0));
        }
        let i = law.xtrack_integrator_rad();
        assert!(i > 1e-4, "{i}");
        law.on_leg_switch();
        assert_eq!(law.xtrack_integrator_rad(), i);
        let o = orbit(OrbitDirection::CounterClockwise);
        law.command(&input_at(&o, Vec2::new(260.0, 0.0), FRAC_PI_4, 25.0, Vec2::ZERO));
        assert_eq!(law.xtrack_integrator_rad(), 0.0);
    }

    #[test]
    fn switch_distance_is_the_l1_distance() {
        let path = east_line();
        for law in presets() {
            let inp = input_at(&path, Vec2::new(0.0, 5.0), 0.0, 15.0, Vec2::new(0.0, 3.0));
            let expected = law.damping() * law.period_s() / PI * (15.0f64 * 15.0 + 9.0).sqrt();
            assert!((law.switch_distance_m(&inp).unwrap() - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn finite_for_every_finite_input() {
        let paths = [
            line(),
            orbit(OrbitDirection::Clockwise),
            Path::Orbit(Orbit::new(Vec2::new(3.0, -2.0), 50.0, OrbitDirection::CounterClockwise).unwrap()),
        ];
        let mut laws = vec![];
        for preset in [L1Preset::Px4, L1Preset::Ardupilot] {
            for (air, fwd) in [(false, false), (true, false), (false, true), (true, true)] {
                laws.push(L1::from_preset(preset).with_air_velocity_fallback(air).with_moving_forwards_fallback(fwd));
            }
        }
        for law in &mut laws {
            assert_finite_on_awkward_inputs(law, &paths, 0.5);
            for path in &paths {
                law.reset();
                // Zero ground speed (wind cancels airspeed), exactly on the path and at the centre.
                for p in [Vec2::ZERO, Vec2::new(3.0, -2.0), Vec2::new(250.0, 0.0)] {
                    let inp = input_at(path, p, 0.7, 10.0, Vec2::from_polar(-10.0, 0.7));
                    assert!(inp.ground_velocity_mps.norm() < 1e-12);
                    assert!(law.command(&inp).is_finite());
                    // Wind stronger than the airspeed.
                    let inp = input_at(path, p, 0.7, 25.0, Vec2::new(-40.0, 10.0));
                    assert!(law.command(&inp).is_finite());
                }
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        assert!(L1::new(L1Preset::Px4, Some(0.0), None).is_err());
        assert!(L1::new(L1Preset::Px4, Some(f64::NAN), None).is_err());
        assert!(L1::new(L1Preset::Ardupilot, None, Some(-0.5)).is_err());
        assert!(L1::new(L1Preset::Ardupilot, None, Some(f64::INFINITY)).is_err());
        assert!(L1::default().with_xtrack_i_gain(-0.01).is_err());
    }
}
