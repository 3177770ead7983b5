//! NPFG: PX4's nonlinear path following guidance (T. Stastny, ETH ASL 2021),
//! single-class version, after Stastny & Siegwart, "On Flying
//! Backwards: Preventing Run-away of Small, Low-speed, Fixed-wing UAVs in
//! Strong Winds", IROS 2019 (arXiv 1908.01381).
//!
//! Sources (repository `PX4/PX4-Autopilot`): `src/lib/npfg/npfg.cpp` and
//! `npfg.hpp` (single class: `evaluate`/`guideToPath`, `adaptPeriod`,
//! `bearingFeasibility`, `refAirVelocity`, `lateralAccel`, `lateralAccelFF`,
//! `navigateLoiter`); the 2025 split `src/lib/npfg/DirectionalGuidance.cpp`
//! (the |κ| fix of the effective curvature, `NPFG_EPSILON`) and
//! `CourseToAirspeedRefMapper.cpp`, whose unit tests `NpfgTest.cpp` are
//! reproduced below. Parameter defaults: PX4's
//! `fw_path_navigation_params.c` / `fw_lat_long_params.yaml`.
//!
//! PX4 is NED and right-positive; the (N, E) → (E, N) swap is a mirror, so
//! every formula keeps its coordinate form and its signed outputs become
//! left-positive (README.md). Only compass labels change: a PX4 bearing β
//! is ψ = π/2 − β here.
//!
//! The per-step sines and cosines (the feasibility ramp, the look-ahead
//! angle) and `hypot` are [`crate::vmath`]'s, on every path: the lane form
//! on a line (`crosswind_sim::lanes`) calls the same kernels, so a trial is
//! the same bits in both loops (docs/modelling-choices.md M27).

use super::{GuidanceInput, GuidanceLaw, LegContext, finite_command};
use crate::error::InvalidParameter;
use crate::path::Path;
use crate::vec2::Vec2;
use crate::vmath;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// NPFG_PERIOD default, s.
pub const DEFAULT_PERIOD_S: f64 = 10.0;
/// NPFG_DAMPING default.
pub const DEFAULT_DAMPING: f64 = 0.7;
/// NPFG_SW_DST_MLT default: the waypoint switch distance as a fraction of e_b.
pub const SWITCH_DISTANCE_MULTIPLIER: f64 = 0.32;
/// NPFG_ROLL_TC default, s (0 disables the period bounds).
pub const DEFAULT_ROLL_TIME_CONSTANT_S: f64 = 0.5;
/// NPFG_PERIOD_SF default (safety factor on the period lower bound).
pub const DEFAULT_PERIOD_SAFETY_FACTOR: f64 = 1.5;
/// FW_GND_SPD_MIN default, m/s (minimum forward ground speed).
pub const DEFAULT_MIN_GROUND_SPEED_MPS: f64 = 5.0;
/// NPFG_GSP_MAX_TK default, m/s (maximum track-keeping ground speed demand).
pub const DEFAULT_TRACK_KEEPING_MAX_GROUND_SPEED_MPS: f64 = 5.0;
/// FW_AIRSPD_MAX / FW_AIRSPD_TRIM at PX4 defaults (20/15): the maximum
/// airspeed when none is given, as a multiple of the nominal airspeed.
pub const DEFAULT_MAX_TO_NOMINAL_AIRSPEED: f64 = 20.0 / 15.0;
/// Airspeed buffer B of the bearing feasibility, m/s.
pub const AIRSPEED_BUFFER_MPS: f64 = 1.5;
/// Normalised track error at which the track-keeping demand is full.
pub const NTE_FRACTION: f64 = 0.5;
/// Minimum effective radius of curvature, m.
pub const MIN_RADIUS_M: f64 = 0.5;
/// NPFG_EPSILON of the later single class and of `DirectionalGuidance.hpp`.
pub const EPSILON: f64 = 1.0e-6;
/// `navigateLoiter`: closer than this to the centre the radial direction is replaced, m.
const CENTRE_RADIUS_M: f64 = 0.1;
/// PX4's floor on the nominal and maximum airspeed (`setAirspeedNom`, `setAirspeedMax`), m/s.
pub const MIN_AIRSPEED_SETTING_MPS: f64 = 0.1;

/// Which heading the feedback term steers towards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HeadingReference {
    /// The wind triangle solved at the airspeed the vehicle actually has,
    /// V_a = |v_g − ŵ|: ĥ = tri(w⊥b, proj(V_a, w⊥b), b̂) when the bearing is
    /// feasible at V_a, else the run-away mitigation direction at V_a (the
    /// 2025 `CourseToAirspeedRefMapper` with the airspeed setpoint = V_a).
    /// Identical to [`HeadingReference::AirspeedReference`] whenever the
    /// airspeed reference is the current airspeed; differs only when NPFG
    /// asks for more airspeed than a constant-airspeed vehicle can give, where
    /// it steers to the heading that holds the bearing at the airspeed flown.
    #[default]
    MeasuredAirspeed,
    /// PX4 single class, literal: steer towards the reference air velocity
    /// v_ref of step G (solved at the airspeed *reference*).
    AirspeedReference,
}

/// Step G's "feasible at V_max with a headwind component" branch (`CourseToAirspeedRefMapper.cpp`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RegulationReference {
    /// v_ref = −w: the air velocity that gives zero ground velocity, which is
    /// what the source's comment says the branch is for ("will result in a
    /// zero ground velocity configuration").
    #[default]
    IntoWind,
    /// v_ref = +w, as `npfg.cpp` writes it (`air_vel_ref = wind_vel`; likely a sign slip).
    Px4Literal,
}

/// NPFG tuning. Defaults are PX4's parameters (`fw_path_navigation_params.c`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NpfgParams {
    /// P, s (NPFG_PERIOD).
    pub period_s: f64,
    /// ζ, in (0, 1] (NPFG_DAMPING).
    pub damping: f64,
    /// τ_φ, s (NPFG_ROLL_TC); 0 disables the period bounds.
    pub roll_time_constant_s: f64,
    /// SF ≥ 1 (NPFG_PERIOD_SF).
    pub period_safety_factor: f64,
    /// NPFG_LB_PERIOD.
    pub enable_period_lower_bound: bool,
    /// NPFG_UB_PERIOD (only effective with the lower bound).
    pub enable_period_upper_bound: bool,
    /// NPFG_EN_MIN_GSP.
    pub enable_min_ground_speed: bool,
    /// NPFG_TRACK_KEEP.
    pub enable_track_keeping: bool,
    /// NPFG_WIND_REG (false: the airspeed reference is always nominal).
    pub enable_wind_excess_regulation: bool,
    /// g_min, m/s (FW_GND_SPD_MIN).
    pub min_ground_speed_mps: f64,
    /// g_tk,max, m/s (NPFG_GSP_MAX_TK).
    pub track_keeping_max_ground_speed_mps: f64,
    /// V_nom, m/s; `None`: the vehicle's airspeed (`input.airspeed_mps`) at each step.
    pub nominal_airspeed_mps: Option<f64>,
    /// V_max, m/s; `None`: V_nom × 20/15 (FW_AIRSPD_MAX/FW_AIRSPD_TRIM). Never below V_nom.
    pub max_airspeed_mps: Option<f64>,
    pub heading_reference: HeadingReference,
    pub regulation_reference: RegulationReference,
}

impl Default for NpfgParams {
    fn default() -> Self {
        Self {
            period_s: DEFAULT_PERIOD_S,
            damping: DEFAULT_DAMPING,
            roll_time_constant_s: DEFAULT_ROLL_TIME_CONSTANT_S,
            period_safety_factor: DEFAULT_PERIOD_SAFETY_FACTOR,
            enable_period_lower_bound: true,
            enable_period_upper_bound: true,
            enable_min_ground_speed: true,
            enable_track_keeping: true,
            enable_wind_excess_regulation: true,
            min_ground_speed_mps: DEFAULT_MIN_GROUND_SPEED_MPS,
            track_keeping_max_ground_speed_mps: DEFAULT_TRACK_KEEPING_MAX_GROUND_SPEED_MPS,
            nominal_airspeed_mps: None,
            max_airspeed_mps: None,
            heading_reference: HeadingReference::default(),
            regulation_reference: RegulationReference::default(),
        }
    }
}

/// Everything one NPFG evaluation computed (for tests and diagnostics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NpfgOutput {
    /// u = a_fb + feas·ρ·a_ff, m/s² (before [`finite_command`]).
    pub lateral_accel_mps2: f64,
    /// a_fb, m/s².
    pub feedback_accel_mps2: f64,
    /// a_ff before the feas·ρ factor, m/s².
    pub feedforward_accel_mps2: f64,
    /// b̂, the desired ground-course direction.
    pub bearing: Vec2,
    /// v_ref of step G, m/s.
    pub air_velocity_ref_mps: Vec2,
    /// |v_ref|, m/s: what [`GuidanceLaw::airspeed_command_mps`] returns.
    pub airspeed_ref_mps: f64,
    /// ĥ, the unit heading the feedback steers to.
    pub heading_ref: Vec2,
    /// e_b, m.
    pub track_error_bound_m: f64,
    /// The adapted period, s.
    pub adapted_period_s: f64,
    /// k_P = 4πζ/P_adapted, 1/s.
    pub p_gain_per_s: f64,
    /// ρ = sin²θ.
    pub track_proximity: f64,
    /// feas = feas_b·feas_t.
    pub feasibility: f64,
    /// g_ref, m/s.
    pub min_ground_speed_ref_mps: f64,
}

/// Nonlinear path following guidance (PX4 `npfg.cpp`, single class).
///
/// Inputs: ground velocity v_g, the wind **estimate** ŵ (never the true
/// wind), the path's tangent t̂, curvature κ and cross-track error d.
///
/// ```text
/// A  V_g = |v_g|,  v_a = v_g − ŵ,  V_a = |v_a|,  W = |ŵ|
/// B  F(c, l, V, W) = sin²((π/2)·clamp((V − c*)/B, 0, 1)),  c* = W if l < 0 else |c|      (B = 1.5 m/s)
///    feas_t = F(cross(ŵ, t̂), ŵ·t̂, V_a, W)
/// C  period adaptation (if enabled and τ_φ > ε): P_LB0 = π·τ_φ/ζ; P_LB = 4π·τ_φ·ζ·feas_t + (1 − feas_t)·P_LB0
///    on curved windy paths (ζ ≥ 0.5), ramped in with the track proximity; P ← max(SF·P_LB, P);
///    P_UB = 4πζ/(|κ|·V_a·f_W·feas_t), f_W = 2(1 − √(1 − W/V_a)) (2 if W > V_a);
///    if P > P_UB: P ← ρ·max(SF·P_LB, P_UB) + (1 − ρ)·P.     k_P = 4πζ/P,  T_c = ζ·P
/// D  e_b = V_g·T_c (V_g > 1 m/s) else ½·T_c·(V_g² + 1);  ē = clamp(|d|/e_b, 0, 1)
///    θ = (π/2)(ē − 1)²,  ρ = sin²θ,  b̂ = cos θ·(−sgn d·n̂) + sin θ·t̂
/// E  feas = F(cross(ŵ, b̂), ŵ·b̂, V_a, W)·feas_t
/// F  g_ref = max((1 − feas)·g_tk,max·clamp(ē/0.5, 0, 1) [track keeping], g_min [min ground speed])
/// G  v_ref: wind triangle along b̂ at V_nom, raised towards V_max for g_ref or excess wind,
///    or the run-away mitigation direction (see [`Npfg::reference_air_velocity`])
/// H  a_fb = k_P·V_a·sgn(cross(v_a, ĥ)) if v_a·ĥ < 0, else k_P·cross(v_a, ĥ)       (ĥ: unit heading reference)
///    κ_e = κ/max(1 − κd, |κ|·0.5 m),  s_w = 1 + ŵ·t̂/max(proj(V_a, cross(ŵ, t̂)), ε)
///    a_ff = V_a·s_w·κ_e·max(v_g·t̂, 0);      u = a_fb + feas·ρ·a_ff
/// ```
///
/// **Airspeed reference.** |v_ref| is returned by
/// [`GuidanceLaw::airspeed_command_mps`] after each `command`. The lateral
/// acceleration does not rely on it being flown: a_fb is scaled to the current
/// airspeed V_a (PX4's "airspeed/airspeed_ref" scaling), and by default
/// ([`HeadingReference::MeasuredAirspeed`]) ĥ is the wind-triangle heading at
/// V_a, so a constant-airspeed vehicle steers to a heading it can hold.
///
/// **Choices where the sources differ or are silent** (see also the variants' docs):
/// - e_b is computed after the period adaptation, from this step's T_c (later
///   single class and 2025 code; the oldest single class used the previous
///   step's T_c). NPFG is therefore stateless apart from its last output.
/// - k_P comes from the *adapted* period (single class; the 2025 split uses the nominal one).
/// - κ_e uses |κ|·MIN_RADIUS (the 2025 fix; the single class's κ·MIN_RADIUS misbehaves for κ < 0).
/// - The period bounds need τ_φ > ε (2025 code); the curvature-dependent lower
///   bound is always ramped in with the track proximity (`ramp_in_adapted_period_` on).
/// - The track-keeping demand is full at ē = NTE_FRACTION = 0.5 (clamp(2ē)).
/// - Loiter geometry follows `navigateLoiter`: radius floored at 0.5 m; within
///   0.1 m of the centre û is the ground-velocity direction, or North (+y)
///   below 0.1 m/s. Lines use `input.frame`; `navigateWaypoints`'s "in front of
///   A" logic does not apply to crosswind's infinite lines.
/// - The run-away mitigation direction V·normalize(√(W² − V²)·b̂ − ŵ) is
///   undefined when its argument is zero (PX4 would return NaN); b̂ is used then.
/// - V_nom defaults to the vehicle's airspeed and V_max to V_nom × 20/15 (PX4's trim/max ratio).
/// - At exactly 180° heading error the tie sgn(0) = +1 follows PX4's
///   coordinate form (a left turn here, a right turn in PX4).
/// - Not implemented: roll mapping and slew (the vehicle clips u), PX4's
///   "can-run" blending without a valid wind estimate, waypoint switching.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Npfg {
    params: NpfgParams,
    last: Option<NpfgOutput>,
}

impl Default for Npfg {
    fn default() -> Self {
        Self::new(NpfgParams::default()).expect("defaults are valid")
    }
}

/// Bearing feasibility F(c, l, V, W) ∈ [0, 1] (step B; `bearingFeasibility`).
pub fn bearing_feasibility(wind_cross_bearing: f64, wind_dot_bearing: f64, airspeed: f64, wind_speed: f64) -> f64 {
    let c = if wind_dot_bearing < 0.0 { wind_speed } else { wind_cross_bearing.abs() };
    let s = vmath::sin(FRAC_PI_2 * ((airspeed - c) / AIRSPEED_BUFFER_MPS).clamp(0.0, 1.0));
    s * s
}

/// Whether airspeed V can hold the bearing: |c| < V and (l > 0 or W < V) (`bearingIsFeasible`).
pub fn bearing_is_feasible(wind_cross_bearing: f64, wind_dot_bearing: f64, airspeed: f64, wind_speed: f64) -> bool {
    wind_cross_bearing.abs() < airspeed && (wind_dot_bearing > 0.0 || wind_speed < airspeed)
}

/// proj(V, c) = √max(V² − c², 0): the airspeed component along the bearing.
pub fn project_airspeed_on_bearing(airspeed: f64, wind_cross_bearing: f64) -> f64 {
    (airspeed * airspeed - wind_cross_bearing * wind_cross_bearing).max(0.0).sqrt()
}

/// tri(c, a, b̂) = (a·b_x − c·b_y, c·b_x + a·b_y): the air velocity with
/// component a along b̂ that cancels the crosswind c.
pub fn solve_wind_triangle(wind_cross_bearing: f64, airspeed_dot_bearing: f64, bearing: Vec2) -> Vec2 {
    Vec2::new(
        airspeed_dot_bearing * bearing.x - wind_cross_bearing * bearing.y,
        wind_cross_bearing * bearing.x + airspeed_dot_bearing * bearing.y,
    )
}

/// Run-away mitigation: V·normalize(√max(W² − V², 0)·b̂ − w), the air
/// velocity of magnitude V whose ground velocity is closest to b̂
/// (`infeasibleAirVelRef`); V·b̂ if that direction is undefined.
pub fn infeasible_air_velocity(wind: Vec2, bearing: Vec2, wind_speed: f64, airspeed: f64) -> Vec2 {
    let excess = (wind_speed * wind_speed - airspeed * airspeed).max(0.0).sqrt();
    (bearing * excess - wind).try_normalize().unwrap_or(bearing) * airspeed
}

/// Minimum airspeed for a ground speed of `min_ground_speed` along the
/// bearing, capped at `max_airspeed`; 0 if the wind along the bearing
/// already gives it (`CourseToAirspeedRefMapper::getMinAirspeedForCurrentBearing`).
pub fn minimum_airspeed_for_bearing(wind: Vec2, bearing: Vec2, min_ground_speed: f64, max_airspeed: f64) -> f64 {
    let (c, l) = (wind.cross(bearing), wind.dot(bearing));
    if min_ground_speed > l { required_airspeed(c, l, min_ground_speed).min(max_airspeed) } else { 0.0 }
}

/// The heading (unit vector) that holds the bearing at airspeed V, or the
/// mitigation direction if V cannot (`CourseToAirspeedRefMapper::mapCourseSetpointToHeadingSetpoint`).
pub fn heading_for_bearing(wind: Vec2, bearing: Vec2, airspeed: f64) -> Vec2 {
    let (c, l, w) = (wind.cross(bearing), wind.dot(bearing), wind.norm());
    let air = if bearing_is_feasible(c, l, airspeed, w) {
        solve_wind_triangle(c, project_airspeed_on_bearing(airspeed, c), bearing)
    } else {
        infeasible_air_velocity(wind, bearing, w, airspeed)
    };
    air.try_normalize().unwrap_or(bearing)
}

/// √((g − l)² + c²): the airspeed for ground speed g along the bearing.
#[inline]
fn required_airspeed(wind_cross_bearing: f64, wind_dot_bearing: f64, ground_speed: f64) -> f64 {
    vmath::hypot(ground_speed - wind_dot_bearing, wind_cross_bearing)
}

#[inline]
fn track_error_bound(ground_speed: f64, time_constant: f64) -> f64 {
    if ground_speed > 1.0 {
        ground_speed * time_constant
    } else {
        0.5 * time_constant * (ground_speed * ground_speed + 1.0)
    }
}

#[inline]
fn look_ahead_angle(normalized_track_error: f64) -> f64 {
    FRAC_PI_2 * (normalized_track_error - 1.0) * (normalized_track_error - 1.0)
}

#[inline]
fn track_proximity(look_ahead_angle: f64) -> f64 {
    let s = vmath::sin(look_ahead_angle);
    s * s
}

#[inline]
fn wind_factor(airspeed: f64, wind_speed: f64) -> f64 {
    if wind_speed > airspeed || airspeed < EPSILON {
        2.0
    } else {
        2.0 * (1.0 - (1.0 - (wind_speed / airspeed).min(1.0)).sqrt())
    }
}

impl Npfg {
    pub fn new(params: NpfgParams) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_positive("period_s", params.period_s)?;
        InvalidParameter::require_positive("damping", params.damping)?;
        if params.damping > 1.0 {
            return Err(InvalidParameter { name: "damping", value: params.damping, reason: "must be in (0, 1]" });
        }
        InvalidParameter::require_non_negative("roll_time_constant_s", params.roll_time_constant_s)?;
        if !(params.period_safety_factor.is_finite() && params.period_safety_factor >= 1.0) {
            return Err(InvalidParameter {
                name: "period_safety_factor",
                value: params.period_safety_factor,
                reason: "must be a finite number >= 1",
            });
        }
        InvalidParameter::require_non_negative("min_ground_speed_mps", params.min_ground_speed_mps)?;
        InvalidParameter::require_non_negative(
            "track_keeping_max_ground_speed_mps",
            params.track_keeping_max_ground_speed_mps,
        )?;
        if let Some(v) = params.nominal_airspeed_mps {
            InvalidParameter::require_positive("nominal_airspeed_mps", v)?;
        }
        if let Some(v) = params.max_airspeed_mps {
            InvalidParameter::require_positive("max_airspeed_mps", v)?;
            if let Some(nominal) = params.nominal_airspeed_mps
                && v < nominal
            {
                return Err(InvalidParameter {
                    name: "max_airspeed_mps",
                    value: v,
                    reason: "must be >= nominal_airspeed_mps",
                });
            }
        }
        Ok(Self { params, last: None })
    }

    pub fn params(&self) -> &NpfgParams {
        &self.params
    }

    /// The output of the last `command`, if any.
    pub fn last_output(&self) -> Option<&NpfgOutput> {
        self.last.as_ref()
    }

    /// Step G (`refAirVelocity`): the reference air velocity for bearing b̂
    /// in wind w, given the minimum ground-speed demand g_ref and the
    /// nominal and maximum airspeeds. With c = cross(w, b̂), l = w·b̂:
    ///
    /// ```text
    /// if g_ref > l and (min ground speed or track keeping) and regulation:
    ///     V_req = √((g_ref − l)² + c²)
    ///     V_req > V_max:  feasible(V_max) ? tri(c, proj(V_max, c), b̂) : mitigation(V_max)
    ///     V_req > V_nom:  tri(c, proj(V_req, c), b̂)
    ///     else:           tri(c, proj(V_nom, c), b̂)
    /// else:
    ///     feasible(V_nom):                tri(c, proj(V_nom, c), b̂)
    ///     feasible(V_max) and regulation: l ≤ 0 ? ∓w (see RegulationReference) : tri(c, 0, b̂)
    ///     else:                           mitigation(regulation ? V_max : V_nom)
    /// ```
    pub fn reference_air_velocity(
        &self,
        wind: Vec2,
        bearing: Vec2,
        min_ground_speed_ref: f64,
        nominal_airspeed: f64,
        max_airspeed: f64,
    ) -> Vec2 {
        let p = &self.params;
        let (c, l, w) = (wind.cross(bearing), wind.dot(bearing), wind.norm());
        let regulate = p.enable_wind_excess_regulation;
        if min_ground_speed_ref > l && (p.enable_min_ground_speed || p.enable_track_keeping) && regulate {
            let required = required_airspeed(c, l, min_ground_speed_ref);
            if required > max_airspeed {
                if bearing_is_feasible(c, l, max_airspeed, w) {
                    solve_wind_triangle(c, project_airspeed_on_bearing(max_airspeed, c), bearing)
                } else {
                    infeasible_air_velocity(wind, bearing, w, max_airspeed)
                }
            } else if required > nominal_airspeed {
                solve_wind_triangle(c, project_airspeed_on_bearing(required, c), bearing)
            } else {
                solve_wind_triangle(c, project_airspeed_on_bearing(nominal_airspeed, c), bearing)
            }
        } else if bearing_is_feasible(c, l, nominal_airspeed, w) {
            solve_wind_triangle(c, project_airspeed_on_bearing(nominal_airspeed, c), bearing)
        } else if regulate && bearing_is_feasible(c, l, max_airspeed, w) {
            if l <= 0.0 {
                match p.regulation_reference {
                    RegulationReference::IntoWind => -wind,
                    RegulationReference::Px4Literal => wind,
                }
            } else {
                solve_wind_triangle(c, 0.0, bearing)
            }
        } else {
            infeasible_air_velocity(wind, bearing, w, if regulate { max_airspeed } else { nominal_airspeed })
        }
    }

    /// Period adaptation (step C, `adaptPeriod`).
    fn adapt_period(
        &self,
        ground_speed: f64,
        airspeed: f64,
        wind_speed: f64,
        track_error: f64,
        curvature: f64,
        feas_on_track: f64,
    ) -> f64 {
        let p = &self.params;
        let mut period = p.period_s;
        if !(p.enable_period_lower_bound && p.roll_time_constant_s > EPSILON) {
            return period;
        }
        let zeta = p.damping;
        let air_turn_rate = (curvature * airspeed).abs();
        let wf = wind_factor(airspeed, wind_speed);
        let lower_bound = |turn_rate: f64| {
            let straight = PI * p.roll_time_constant_s / zeta;
            if turn_rate * wf < EPSILON || zeta < 0.5 {
                straight
            } else {
                4.0 * PI * p.roll_time_constant_s * zeta * feas_on_track + (1.0 - feas_on_track) * straight
            }
        };
        let lb_straight = lower_bound(0.0) * p.period_safety_factor;
        let lb_curved = lower_bound(air_turn_rate) * p.period_safety_factor;
        // Track proximity with the straight-path lower-bounded time constant.
        let e_b = track_error_bound(ground_speed, zeta * lb_straight);
        let rho = track_proximity(look_ahead_angle((track_error / e_b).clamp(0.0, 1.0)));
        let lb = lb_curved * rho + (1.0 - rho) * lb_straight;
        period = lb.max(period);
        if p.enable_period_upper_bound && air_turn_rate * wf > EPSILON {
            let ub = 4.0 * PI * zeta / (air_turn_rate * wf * feas_on_track);
            if ub.is_finite() && period > ub {
                period = lb.max(ub) * rho + (1.0 - rho) * period;
            }
        }
        period
    }

    /// Path tangent, cross-track error and curvature as NPFG sees them.
    fn path_frame(input: &GuidanceInput<'_>) -> (Vec2, f64, f64) {
        match input.path {
            Path::Line(_) => (input.frame.tangent, input.frame.cross_track_m, 0.0),
            Path::Orbit(orbit) => {
                let s = orbit.direction().sign();
                let radius = orbit.radius_m().max(MIN_RADIUS_M);
                let r = input.position_m - orbit.centre_m();
                let dist = r.norm();
                let radial = if dist < CENTRE_RADIUS_M {
                    let v = input.ground_velocity_mps;
                    if v.norm() < CENTRE_RADIUS_M {
                        Vec2::new(0.0, 1.0)
                    } else {
                        v.try_normalize().unwrap_or(Vec2::new(0.0, 1.0))
                    }
                } else {
                    r * (1.0 / dist)
                };
                (radial.perp() * s, -s * (dist - radius), s / radius)
            }
        }
    }

    /// On a mission line leg A → B with the vehicle before A ((B − A)·(p − A) < 0),
    /// the unit vector from the vehicle to A.
    fn bearing_to_first_waypoint(input: &GuidanceInput<'_>) -> Option<Vec2> {
        let (Path::Line(_), Some(LegContext::Line { from_m, to_m, .. })) = (input.path, input.leg) else {
            return None;
        };
        let a_to_p = input.position_m - from_m;
        if (to_m - from_m).dot(a_to_p) < 0.0 { (-a_to_p).try_normalize() } else { None }
    }

    fn evaluate(&self, input: &GuidanceInput<'_>) -> NpfgOutput {
        let p = &self.params;
        // A: speeds, from GPS velocity and the wind estimate only.
        let wind = input.wind_estimate_mps;
        let ground_velocity = input.ground_velocity_mps;
        let ground_speed = ground_velocity.norm();
        let air_velocity = ground_velocity - wind;
        let airspeed = air_velocity.norm();
        let wind_speed = wind.norm();
        let (mut tangent, mut d, curvature) = Self::path_frame(input);
        // B: feasibility on the track.
        let (mut wind_cross_t, mut wind_dot_t) = (wind.cross(tangent), wind.dot(tangent));
        let mut feas_on_track = bearing_feasibility(wind_cross_t, wind_dot_t, airspeed, wind_speed);
        // C: period and gains.
        let mut period = self.adapt_period(ground_speed, airspeed, wind_speed, d.abs(), curvature, feas_on_track);
        let mut p_gain = 4.0 * PI * p.damping / period;
        let time_constant = p.damping * period;
        // D: look-ahead and bearing.
        let e_b = track_error_bound(ground_speed, time_constant);
        let mut nte = (d.abs() / e_b).clamp(0.0, 1.0);
        let mut theta = look_ahead_angle(nte);
        let towards_track = tangent.perp() * if d < 0.0 { 1.0 } else { -1.0 };
        let (sin_theta, cos_theta) = vmath::sin_cos(theta);
        let mut bearing = towards_track * cos_theta + tangent * sin_theta;
        // PX4 `navigateWaypoints` on a mission line leg A → B: before A
        // ((B − A)·(p − A) < 0), fly straight at A while the bearing to A is
        // more along the track than the line's bearing (`evaluate` with
        // `in_front_of_wp`): the track becomes the direction to A, on track.
        if let Some(to_a) = Self::bearing_to_first_waypoint(input)
            && tangent.dot(bearing) < tangent.dot(to_a)
        {
            let track_error = d.abs();
            (d, nte, theta, tangent, bearing) = (0.0, 0.0, 0.0, to_a, to_a);
            (wind_cross_t, wind_dot_t) = (wind.cross(tangent), wind.dot(tangent));
            feas_on_track = bearing_feasibility(wind_cross_t, wind_dot_t, airspeed, wind_speed);
            period = self.adapt_period(ground_speed, airspeed, wind_speed, track_error, curvature, feas_on_track);
            p_gain = 4.0 * PI * p.damping / period;
        }
        let rho = track_proximity(theta);
        // E: feasibility of the bearing.
        let feas = bearing_feasibility(wind.cross(bearing), wind.dot(bearing), airspeed, wind_speed) * feas_on_track;
        // F: minimum forward ground-speed demand.
        let regulate = p.enable_wind_excess_regulation;
        let g_tk = if p.enable_track_keeping && regulate {
            (1.0 - feas) * p.track_keeping_max_ground_speed_mps * (nte / NTE_FRACTION).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let g_min = if p.enable_min_ground_speed && regulate { p.min_ground_speed_mps } else { 0.0 };
        let g_ref = g_tk.max(g_min);
        // G: reference air velocity.
        let nominal = p.nominal_airspeed_mps.unwrap_or(input.airspeed_mps).max(MIN_AIRSPEED_SETTING_MPS);
        let maximum = p.max_airspeed_mps.unwrap_or(nominal * DEFAULT_MAX_TO_NOMINAL_AIRSPEED).max(nominal);
        let air_velocity_ref = self.reference_air_velocity(wind, bearing, g_ref, nominal, maximum);
        let airspeed_ref = air_velocity_ref.norm();
        let airspeed_ref = if airspeed_ref.is_finite() { airspeed_ref } else { nominal };
        // H: lateral acceleration.
        let heading_ref = match p.heading_reference {
            HeadingReference::MeasuredAirspeed => heading_for_bearing(wind, bearing, airspeed),
            HeadingReference::AirspeedReference => air_velocity_ref.try_normalize().unwrap_or(bearing),
        };
        let feedback = if air_velocity.dot(heading_ref) < 0.0 {
            p_gain * if air_velocity.cross(heading_ref) < 0.0 { -airspeed } else { airspeed }
        } else {
            p_gain * air_velocity.cross(heading_ref)
        };
        let effective_curvature = curvature / (1.0 - curvature * d).max(curvature.abs() * MIN_RADIUS_M);
        let tangent_ground_speed = ground_velocity.dot(tangent).max(0.0);
        let speed_ratio = 1.0 + wind_dot_t / project_airspeed_on_bearing(airspeed, wind_cross_t).max(EPSILON);
        let feedforward =
            if curvature == 0.0 { 0.0 } else { airspeed * speed_ratio * effective_curvature * tangent_ground_speed };
        let ff_weight = feas * rho;
        let lateral_accel = if ff_weight > 0.0 { feedback + ff_weight * feedforward } else { feedback };
        NpfgOutput {
            lateral_accel_mps2: lateral_accel,
            feedback_accel_mps2: feedback,
            feedforward_accel_mps2: feedforward,
            bearing,
            air_velocity_ref_mps: air_velocity_ref,
            airspeed_ref_mps: airspeed_ref,
            heading_ref,
            track_error_bound_m: e_b,
            adapted_period_s: period,
            p_gain_per_s: p_gain,
            track_proximity: rho,
            feasibility: feas,
            min_ground_speed_ref_mps: g_ref,
        }
    }
}

impl GuidanceLaw for Npfg {
    fn name(&self) -> &'static str {
        "npfg"
    }

    fn command(&mut self, input: &GuidanceInput<'_>) -> f64 {
        let out = self.evaluate(input);
        self.last = Some(out);
        finite_command(out.lateral_accel_mps2)
    }

    fn reset(&mut self) {
        self.last = None;
    }

    /// Keeps the last output: it is only the airspeed reference read after
    /// `command`, and the next command (on the new leg) replaces it; NPFG
    /// has no integrator or filter (PX4's `navigateWaypoints` and
    /// `navigateLoiter` keep nothing across a setpoint change either).
    fn on_leg_switch(&mut self) {}

    /// PX4 `NPFG::switchDistance`: NPFG_SW_DST_MLT · e_b, the track-error
    /// bound of the input (0.32 ≈ 1/π, so about the L1 distance).
    fn switch_distance_m(&self, input: &GuidanceInput<'_>) -> Option<f64> {
        Some(SWITCH_DISTANCE_MULTIPLIER * self.evaluate(input).track_error_bound_m)
    }

    fn airspeed_command_mps(&self) -> Option<f64> {
        self.last.map(|o| o.airspeed_ref_mps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::guidance::l1::{L1, L1Preset};
    use crate::guidance::test_support::{assert_finite_on_awkward_inputs, input_at};
    use crate::path::{Line, Orbit, OrbitDirection};
    use crate::vec2::wrap_pi;
    use std::f64::consts::{FRAC_PI_4, TAU};

    fn line_at(angle: f64) -> Path {
        Path::Line(Line::new(Vec2::ZERO, angle).unwrap())
    }

    fn with(f: impl FnOnce(&mut NpfgParams)) -> Npfg {
        let mut p = NpfgParams::default();
        f(&mut p);
        Npfg::new(p).unwrap()
    }

    /// An input on the east-bound line A = (0, 0) → B = (1000, 0) as a mission leg.
    fn leg_input(path: &Path, p: Vec2) -> GuidanceInput<'_> {
        let mut inp = input_at(path, p, 0.0, 15.0, Vec2::ZERO);
        inp.leg =
            Some(crate::guidance::LegContext::Line { index: 0, from_m: Vec2::ZERO, to_m: Vec2::new(1000.0, 0.0) });
        inp
    }

    #[test]
    fn before_a_flies_at_a_while_that_bearing_is_shallower_than_the_lines() {
        let path = line_at(0.0);
        // (−200, 10): the line's bearing (10 m off, close to the track) is steeper than
        // the bearing to A, which NPFG then flies, on track.
        let p = Vec2::new(-200.0, 10.0);
        let mut law = Npfg::default();
        let u = law.command(&leg_input(&path, p));
        let out = *law.last_output().unwrap();
        let to_a = (-p).try_normalize().unwrap();
        assert!((out.bearing - to_a).norm() < 1e-15, "{:?}", out.bearing);
        assert_eq!(out.track_proximity, 0.0);
        let mut plain = Npfg::default();
        let u_line = plain.command(&input_at(&path, p, 0.0, 15.0, Vec2::ZERO));
        let line_bearing = plain.last_output().unwrap().bearing;
        assert!(line_bearing.x < to_a.x, "the line's bearing is the steeper one");
        assert!((u - u_line).abs() > 0.05, "{u} vs {u_line}");
        // A is right of an east-bound vehicle at y = 10: turn right.
        assert!(u < 0.0);
        // (−10, 50): the line's bearing is the shallower one: the plain line command, bit for bit.
        let q = Vec2::new(-10.0, 50.0);
        let mut a = Npfg::default();
        let mut b = Npfg::default();
        let ua = a.command(&leg_input(&path, q));
        let ub = b.command(&input_at(&path, q, 0.0, 15.0, Vec2::ZERO));
        assert_eq!(ua.to_bits(), ub.to_bits());
        // Past A the leg is the line.
        let r = Vec2::new(300.0, -40.0);
        assert_eq!(
            Npfg::default().command(&leg_input(&path, r)).to_bits(),
            Npfg::default().command(&input_at(&path, r, 0.0, 15.0, Vec2::ZERO)).to_bits()
        );
    }

    #[test]
    fn switch_distance_is_px4s_multiple_of_the_track_error_bound() {
        let path = line_at(0.0);
        let mut law = Npfg::default();
        let inp = input_at(&path, Vec2::new(0.0, 30.0), 0.2, 15.0, Vec2::new(2.0, 1.0));
        law.command(&inp);
        let e_b = law.last_output().unwrap().track_error_bound_m;
        assert!(e_b > 10.0);
        assert_eq!(law.switch_distance_m(&inp), Some(0.32 * e_b));
        // The last output survives a switch (it is replaced by the next command).
        let before = *law.last_output().unwrap();
        law.on_leg_switch();
        assert_eq!(law.last_output(), Some(&before));
    }

    #[test]
    fn defaults_are_px4_parameters() {
        let p = NpfgParams::default();
        assert_eq!((p.period_s, p.damping, p.roll_time_constant_s, p.period_safety_factor), (10.0, 0.7, 0.5, 1.5));
        assert!(p.enable_period_lower_bound && p.enable_period_upper_bound);
        assert!(p.enable_min_ground_speed && p.enable_track_keeping && p.enable_wind_excess_regulation);
        assert_eq!((p.min_ground_speed_mps, p.track_keeping_max_ground_speed_mps), (5.0, 5.0));
        assert_eq!(Npfg::default().name(), "npfg");
    }

    /// Expected heading of a NpfgTest.cpp case.
    #[derive(Debug, Clone, Copy)]
    enum Expect {
        Exactly(f64),
        /// Strictly between, as PX4 checks it.
        Between(f64, f64),
    }

    /// NpfgTest.cpp (CourseToAirspeedRefMapper), converted:
    /// wind (N, E) → w = (E, N), bearing β → ψ_b = π/2 − β. All with V_sp = 15
    /// and g_min = 5 m/s. Columns: name, w, ψ_b, V_max, expected heading,
    /// expected minimum airspeed for the bearing.
    fn px4_cases() -> Vec<(&'static str, Vec2, f64, f64, Expect, f64)> {
        let light = FRAC_PI_2 + (6.0f64 / 15.0).asin(); // = 1.9823
        // ExcessHeadWind, bearing NE, V_max = 20: mitigation direction 20·normalize(15·b̂ − w).
        let ne = (Vec2::from_angle(FRAC_PI_4) * 15.0 - Vec2::new(0.0, -25.0)).angle();
        // ExcessCrossWind, V_max = 25: 25·normalize(√(900 − 625)·b̂ − w).
        let cross25 = (Vec2::new(0.0, 275f64.sqrt()) - Vec2::new(30.0, 0.0)).angle();
        vec![
            ("NoWind, north", Vec2::ZERO, FRAC_PI_2, 20.0, Expect::Exactly(FRAC_PI_2), 5.0),
            ("NoWind, east (PX4 file)", Vec2::ZERO, 0.0, 20.0, Expect::Exactly(0.0), 5.0),
            ("NoWind, south", Vec2::ZERO, -FRAC_PI_2, 20.0, Expect::Exactly(-FRAC_PI_2), 5.0),
            ("LightCrossWind, north", Vec2::new(6.0, 0.0), FRAC_PI_2, 20.0, Expect::Exactly(light), 61f64.sqrt()),
            ("LightCrossWind, south", Vec2::new(6.0, 0.0), -FRAC_PI_2, 20.0, Expect::Exactly(-light), 61f64.sqrt()),
            ("StrongHeadWind", Vec2::new(0.0, -16.0), FRAC_PI_2, 25.0, Expect::Exactly(FRAC_PI_2), 21.0),
            ("StrongTailWind (PX4 file)", Vec2::new(16.0, 0.0), 0.0, 25.0, Expect::Exactly(0.0), 0.0),
            ("StrongTailWind", Vec2::new(0.0, -16.0), -FRAC_PI_2, 25.0, Expect::Exactly(-FRAC_PI_2), 0.0),
            ("ExcessHeadWind, north", Vec2::new(0.0, -25.0), FRAC_PI_2, 25.0, Expect::Exactly(FRAC_PI_2), 25.0),
            (
                "ExcessHeadWind, north, V_max 35",
                Vec2::new(0.0, -25.0),
                FRAC_PI_2,
                35.0,
                Expect::Exactly(FRAC_PI_2),
                30.0,
            ),
            ("ExcessHeadWind, east", Vec2::new(0.0, -25.0), 0.0, 25.0, Expect::Exactly(FRAC_PI_2), 25.0),
            ("ExcessHeadWind, NE", Vec2::new(0.0, -25.0), FRAC_PI_4, 20.0, Expect::Between(FRAC_PI_4, PI), 20.0),
            ("ExcessHeadWind, NE (exact)", Vec2::new(0.0, -25.0), FRAC_PI_4, 20.0, Expect::Exactly(ne), 20.0),
            ("ExcessTailWind (PX4 file)", Vec2::new(25.0, 0.0), 0.0, 25.0, Expect::Exactly(0.0), 0.0),
            ("ExcessTailWind", Vec2::new(0.0, -25.0), -FRAC_PI_2, 25.0, Expect::Exactly(-FRAC_PI_2), 0.0),
            ("ExcessCrossWind, V_max 25", Vec2::new(30.0, 0.0), FRAC_PI_2, 25.0, Expect::Between(FRAC_PI_2, PI), 25.0),
            (
                "ExcessCrossWind, V_max 25 (exact)",
                Vec2::new(30.0, 0.0),
                FRAC_PI_2,
                25.0,
                Expect::Exactly(cross25),
                25.0,
            ),
            ("ExcessCrossWind, V_max 30", Vec2::new(30.0, 0.0), FRAC_PI_2, 30.0, Expect::Exactly(PI), 30.0),
        ]
    }

    fn check_heading(name: &str, psi: f64, expect: Expect, tol: f64) {
        match expect {
            Expect::Exactly(e) => assert!(wrap_pi(psi - e).abs() < tol, "{name}: ψ = {psi}, expected {e}"),
            Expect::Between(lo, hi) => assert!(psi > lo && psi < hi, "{name}: ψ = {psi} not in ({lo}, {hi})"),
        }
    }

    #[test]
    fn px4_npfg_test_vectors() {
        // Single-class step G with V_nom = 15, g_ref = g_min = 5 reproduces the
        // 2025 mapper's heading setpoint and adapted airspeed setpoint
        // clamp(V_sp, V_min, V_max): headings to 1e-12 rad (PX4 checks 0.01),
        // airspeeds to 1e-12 m/s (PX4 checks 0.1 or FLT_EPSILON).
        let law = Npfg::default();
        for (name, w, psi_b, v_max, expect, v_min) in px4_cases() {
            let b = Vec2::from_angle(psi_b);
            let got_min = minimum_airspeed_for_bearing(w, b, 5.0, v_max);
            assert!((got_min - v_min).abs() < 1e-12, "{name}: V_min = {got_min}, expected {v_min}");
            let v_sp = 15f64.clamp(v_min, v_max);
            let v_ref = law.reference_air_velocity(w, b, 5.0, 15.0, v_max);
            check_heading(name, v_ref.angle(), expect, 1e-12);
            assert!((v_ref.norm() - v_sp).abs() < 1e-12, "{name}: |v_ref| = {}, expected {v_sp}", v_ref.norm());
            // The 2025 mapper at the adapted setpoint gives the same heading.
            check_heading(name, heading_for_bearing(w, b, v_sp).angle(), expect, 1e-12);
        }
        // PX4's own numbers, converted: −0.4115168 and −2.73 (NED) are ψ = π/2 + 0.4115168 and π/2 + 2.73.
        let b = Vec2::from_angle(FRAC_PI_2);
        let psi = law.reference_air_velocity(Vec2::new(6.0, 0.0), b, 5.0, 15.0, 20.0).angle();
        assert!((psi - (FRAC_PI_2 + 0.4115168)).abs() < 0.01);
        let psi = law.reference_air_velocity(Vec2::new(6.0, 0.0), -b, 5.0, 15.0, 20.0).angle();
        assert!(wrap_pi(psi - (FRAC_PI_2 + 2.73)).abs() < 0.01);
        assert!((minimum_airspeed_for_bearing(Vec2::new(6.0, 0.0), b, 5.0, 20.0) - 7.8).abs() < 0.1);
    }

    #[test]
    fn px4_vectors_through_the_whole_law() {
        // The same cases flown through command(): on a line along the bearing,
        // on track, heading along it at 15 m/s, literal heading reference.
        for (name, w, psi_b, v_max, expect, v_min) in px4_cases() {
            let mut law = with(|p| {
                p.nominal_airspeed_mps = Some(15.0);
                p.max_airspeed_mps = Some(v_max);
                p.heading_reference = HeadingReference::AirspeedReference;
            });
            let path = line_at(psi_b);
            let inp = input_at(&path, Vec2::ZERO, psi_b, 15.0, w);
            let u = law.command(&inp);
            let out = *law.last_output().unwrap();
            let v_sp = 15f64.clamp(v_min, v_max);
            assert!((law.airspeed_command_mps().unwrap() - v_sp).abs() < 1e-9, "{name}: {out:?}");
            check_heading(name, out.heading_ref.angle(), expect, 1e-9);
            // u = k_P·V_a·sin(ψ_ref − ψ), saturated beyond 90°.
            let delta = out.heading_ref.angle() - psi_b;
            let expected = if delta.cos() < -1e-9 {
                out.p_gain_per_s * 15.0 * delta.sin().signum()
            } else {
                out.p_gain_per_s * 15.0 * delta.sin()
            };
            assert!((u - expected).abs() < 1e-9, "{name}: u = {u}, expected {expected}");
            assert!((out.p_gain_per_s - 4.0 * PI * 0.7 / 10.0).abs() < 1e-12);
        }
    }

    #[test]
    #[allow(clippy::approx_constant)] // NpfgTest.cpp's literal damping 0.7071
    fn px4_heading_control_vectors() {
        // NpfgTest.cpp HeadingControl: p_gain = 0.8885 (P = 10 s, ζ = 0.7071), V = 15 m/s,
        // heading setpoint North (ψ = π/2).
        let mut law = with(|p| p.damping = 0.7071);
        let path = line_at(FRAC_PI_2);
        let k_p = 4.0 * PI * 0.7071 / 10.0;
        assert!((k_p - 0.8885).abs() < 1e-4);
        // Aligned: no command.
        assert!(law.command(&input_at(&path, Vec2::ZERO, FRAC_PI_2, 15.0, Vec2::ZERO)).abs() < 1e-12);
        // Heading 45° NW of North (NED −π/4 → ψ = 3π/4): PX4 expects +15·sin(π/4)·0.8885 (right), here −.
        let u = law.command(&input_at(&path, Vec2::ZERO, 3.0 * FRAC_PI_4, 15.0, Vec2::ZERO));
        assert!((u - k_p * 15.0 * (-FRAC_PI_4).sin()).abs() < 1e-9);
        assert!((u + 15.0 * FRAC_PI_4.sin() * 0.8885).abs() < 0.01);
        // Heading South: saturated at k_P·V (sign: PX4's tie-break in coordinate form).
        let u = law.command(&input_at(&path, Vec2::ZERO, -FRAC_PI_2, 15.0, Vec2::ZERO));
        assert!((u.abs() - k_p * 15.0).abs() < 1e-9 && (u.abs() - 15.0 * 0.8885).abs() < 0.01);
        // Just past 90° either way: saturated, turning the short way to the setpoint
        // (from ψ = π + 0.1 that is a right turn, from ψ = −0.1 a left turn).
        let u = law.command(&input_at(&path, Vec2::ZERO, PI + 0.1, 15.0, Vec2::ZERO));
        assert!((u + k_p * 15.0).abs() < 1e-9, "{u}");
        let u = law.command(&input_at(&path, Vec2::ZERO, -0.1, 15.0, Vec2::ZERO));
        assert!((u - k_p * 15.0).abs() < 1e-9, "{u}");
    }

    /// Central-difference PD gains about (d, ḋ) = (0, 0) on a line in still
    /// air (see l1.rs): k_d = −∂u/∂d, k_v = −(∂u/∂θ)/V.
    fn pd_gains(law: &mut dyn GuidanceLaw, v: f64) -> (f64, f64) {
        let path = line_at(FRAC_PI_4);
        let n = Vec2::from_angle(3.0 * FRAC_PI_4);
        let mut eval = |d: f64, theta: f64| {
            let mut inp = input_at(&path, n * d, FRAC_PI_4 + theta, v, Vec2::ZERO);
            inp.dt_s = 0.0;
            law.reset();
            law.command(&inp)
        };
        let (hd, ht) = (1e-4, 1e-6);
        let k_d = -(eval(hd, 0.0) - eval(-hd, 0.0)) / (2.0 * hd);
        let k_v = -(eval(0.0, ht) - eval(0.0, -ht)) / (2.0 * ht) / v;
        (k_d, k_v)
    }

    #[test]
    fn zero_wind_small_errors_behave_like_l1() {
        // In still air NPFG(P, ζ) and L1(T = P, ζ) share the
        // feedback core (4πζ/P)·V·sin η with e_b = ζ·P·V_g = π·L1; so their
        // small-error line loops both have ωn = 2π/P and damping ζ.
        for (period, damping) in [(20.0, 0.75), (10.0, 0.7)] {
            let mut npfg = with(|p| {
                p.period_s = period;
                p.damping = damping;
            });
            let mut l1 = L1::new(L1Preset::Px4, Some(period), Some(damping)).unwrap();
            for v in [15.0, 25.0] {
                let (kd_n, kv_n) = pd_gains(&mut npfg, v);
                let (kd_l, kv_l) = pd_gains(&mut l1, v);
                let omega = TAU / period;
                assert!((kd_n.sqrt() / omega - 1.0).abs() < 1e-6, "P = {period}, v = {v}: {kd_n}");
                assert!((kv_n / (2.0 * omega) / damping - 1.0).abs() < 1e-6, "P = {period}, v = {v}: {kv_n}");
                assert!((kd_n / kd_l - 1.0).abs() < 1e-6 && (kv_n / kv_l - 1.0).abs() < 1e-6);
                // Track-error boundary = π × L1 distance.
                let path = line_at(FRAC_PI_4);
                npfg.command(&input_at(&path, Vec2::ZERO, FRAC_PI_4, v, Vec2::ZERO));
                let e_b = npfg.last_output().unwrap().track_error_bound_m;
                assert!((e_b / (PI * l1.l1_distance_m(v)) - 1.0).abs() < 1e-12);
                // Small but finite errors: the commands agree to second order.
                let n = Vec2::from_angle(3.0 * FRAC_PI_4);
                for (d, theta) in [(0.5, 0.0), (-0.5, 0.002), (0.2, -0.003), (0.0, 0.004)] {
                    let inp = input_at(&path, n * d, FRAC_PI_4 + theta, v, Vec2::ZERO);
                    let (un, ul) = (npfg.command(&inp), l1.command(&inp));
                    let scale = kd_l * d.abs() + kv_l * v * theta.abs();
                    assert!((un - ul).abs() < 5e-3 * scale, "d = {d}, θ = {theta}: {un} vs {ul}");
                }
            }
        }
    }

    #[test]
    fn left_of_the_path_turns_right() {
        let path = line_at(FRAC_PI_4);
        let n = Vec2::from_angle(3.0 * FRAC_PI_4);
        let mut law = Npfg::default();
        for d in [0.5, 20.0, 150.0, 1000.0] {
            let u_left = law.command(&input_at(&path, n * d, FRAC_PI_4, 25.0, Vec2::ZERO));
            let u_right = law.command(&input_at(&path, n * -d, FRAC_PI_4, 25.0, Vec2::ZERO));
            assert!(u_left < 0.0 && u_right > 0.0, "d = {d}: {u_left}, {u_right}");
            assert!((u_left + u_right).abs() < 1e-12 * u_left.abs());
        }
        // Beyond e_b the bearing points straight at the path.
        law.command(&input_at(&path, n * 1000.0, FRAC_PI_4, 25.0, Vec2::ZERO));
        let out = law.last_output().unwrap();
        assert!((out.bearing - (-n)).norm() < 1e-12 && out.track_proximity < 1e-30);
    }

    #[test]
    fn circle_stationary_point_and_feed_forward() {
        for dir in [OrbitDirection::Clockwise, OrbitDirection::CounterClockwise] {
            let s = dir.sign();
            let path = Path::Orbit(Orbit::new(Vec2::ZERO, 250.0, dir).unwrap());
            let mut law = Npfg::default();
            // Still air, on the circle, tangent: u = s·V²/R (all feed-forward).
            for (v, angle) in [(25.0, 0.0), (15.0, 2.0), (25.0, -2.5)] {
                let p = Vec2::from_angle(angle) * 250.0;
                let u = law.command(&input_at(&path, p, angle + s * FRAC_PI_2, v, Vec2::ZERO));
                assert!((u - s * v * v / 250.0).abs() < 1e-9, "{dir:?}: u = {u}");
            }
            // Radial (cross) wind of 5 m/s, heading crabbed so that v_g is tangent:
            // u = V_g²/(R·cos crab) with V_g = V_a·cos crab.
            let p = Vec2::new(250.0, 0.0);
            let wind = Vec2::new(5.0, 0.0);
            let crab = (5.0f64 / 25.0).asin();
            let psi = s * (FRAC_PI_2 + crab);
            let inp = input_at(&path, p, psi, 25.0, wind);
            assert!(inp.frame.tangent.cross(inp.ground_velocity_mps).abs() < 1e-12);
            let vg = inp.ground_velocity_mps.norm();
            let u = law.command(&inp);
            assert!((u - s * vg * vg / (250.0 * crab.cos())).abs() < 1e-9, "{dir:?}: u = {u}");
            // Tailwind of 5 m/s along the tangent: u = V_g²/R.
            let inp = input_at(&path, p, s * FRAC_PI_2, 25.0, Vec2::new(0.0, 5.0 * s));
            let u = law.command(&inp);
            assert!((u - s * 30.0 * 30.0 / 250.0).abs() < 1e-9, "{dir:?}: u = {u}");
        }
    }

    #[test]
    fn airspeed_reference_is_reported_and_constant_airspeed_steering_is_correct() {
        // 25 m/s vehicle on an eastbound line, 20 m/s headwind and 5 m/s crosswind
        // (w = (−20, 5)): reaching g_min = 5 m/s needs √(25² + 5²) = 25.50 m/s > V_nom = 25.
        let path = line_at(0.0);
        let wind = Vec2::new(-20.0, 5.0);
        let mut law = Npfg::default();
        assert_eq!(law.airspeed_command_mps(), None);
        // The heading that holds the line at 25 m/s.
        let psi = (-5.0f64).atan2(600f64.sqrt());
        let inp = input_at(&path, Vec2::ZERO, psi, 25.0, wind);
        assert!(inp.ground_velocity_mps.y.abs() < 1e-12 && inp.ground_velocity_mps.x > 4.0);
        let u = law.command(&inp);
        assert!((law.airspeed_command_mps().unwrap() - 650f64.sqrt()).abs() < 1e-12);
        // Default (measured airspeed): already on the right heading, no command.
        assert!(u.abs() < 1e-9, "u = {u}");
        // Literal PX4 steering aims at the heading for 25.5 m/s and would turn.
        let mut literal = with(|p| p.heading_reference = HeadingReference::AirspeedReference);
        assert!(literal.command(&inp).abs() > 0.05);
        assert_eq!(literal.airspeed_command_mps(), law.airspeed_command_mps());
        law.reset();
        assert_eq!(law.airspeed_command_mps(), None);
    }

    #[test]
    fn regulation_branch_sign() {
        // Min ground speed and track keeping off, regulation on; 16 m/s headwind
        // along the bearing at V_nom = 15 < 16 < V_max = 20: the branch of `CourseToAirspeedRefMapper.cpp`.
        let b = Vec2::new(1.0, 0.0);
        let wind = Vec2::new(-16.0, 0.0);
        let make = |r| {
            with(|p| {
                p.enable_min_ground_speed = false;
                p.enable_track_keeping = false;
                p.regulation_reference = r;
            })
        };
        let into = make(RegulationReference::IntoWind).reference_air_velocity(wind, b, 0.0, 15.0, 20.0);
        assert_eq!(into, Vec2::new(16.0, 0.0), "zero ground velocity");
        let literal = make(RegulationReference::Px4Literal).reference_air_velocity(wind, b, 0.0, 15.0, 20.0);
        assert_eq!(literal, wind);
        // With a tailwind component the branch solves tri(c, 0, b̂): the air velocity only cancels the crosswind.
        let w = Vec2::new(3.0, 16.0);
        let v = make(RegulationReference::IntoWind).reference_air_velocity(w, b, 0.0, 15.0, 20.0);
        assert!((v - Vec2::new(0.0, -16.0)).norm() < 1e-12 && (v + w).y.abs() < 1e-12);
        // Regulation off: mitigation at V_nom.
        let off = with(|p| p.enable_wind_excess_regulation = false).reference_air_velocity(wind, b, 5.0, 15.0, 20.0);
        assert!((off - Vec2::new(15.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn period_bounds() {
        // Lower bound: τ_φ = 2 s on a line, P = 10 < SF·π·τ_φ/ζ = 13.46 s.
        let mut law = with(|p| p.roll_time_constant_s = 2.0);
        law.command(&input_at(&line_at(0.0), Vec2::ZERO, 0.0, 15.0, Vec2::ZERO));
        let out = law.last_output().unwrap();
        assert!((out.adapted_period_s - 1.5 * PI * 2.0 / 0.7).abs() < 1e-12);
        assert!((out.p_gain_per_s - 4.0 * PI * 0.7 / out.adapted_period_s).abs() < 1e-12);
        // τ_φ = 0 disables the bounds.
        let mut law = with(|p| p.roll_time_constant_s = 0.0);
        law.command(&input_at(&line_at(0.0), Vec2::ZERO, 0.0, 15.0, Vec2::ZERO));
        assert_eq!(law.last_output().unwrap().adapted_period_s, 10.0);
        // Upper bound: R = 15 m at V_a = 15 m/s (ω_A = 1 rad/s) in 12 m/s crosswind
        // (f_W = 2(1 − √0.2), feas_t = 1), on track: P = 4πζ/(ω_A·f_W) = 7.96 s.
        let path = Path::Orbit(Orbit::new(Vec2::ZERO, 15.0, OrbitDirection::CounterClockwise).unwrap());
        let mut law = Npfg::default();
        law.command(&input_at(&path, Vec2::new(15.0, 0.0), FRAC_PI_2 + 0.3, 15.0, Vec2::new(12.0, 0.0)));
        let out = law.last_output().unwrap();
        let f_w = 2.0 * (1.0 - 0.2f64.sqrt());
        assert!((out.adapted_period_s - 4.0 * PI * 0.7 / f_w).abs() < 1e-9, "{out:?}");
        // Still air: f_W = 0, no upper bound.
        law.command(&input_at(&path, Vec2::new(15.0, 0.0), FRAC_PI_2, 15.0, Vec2::ZERO));
        assert_eq!(law.last_output().unwrap().adapted_period_s, 10.0);
    }

    #[test]
    fn uses_the_wind_estimate() {
        // Eastbound line, 5 m/s southward wind, heading crabbed so that v_g is
        // along the line. On track with the right estimate NPFG is at its
        // equilibrium (u = 0). 20 m off track, the same GPS velocity and heading
        // give a different command when only the estimate changes: the law sees
        // the wind through the estimate alone (the input carries no true wind).
        let path = line_at(0.0);
        let wind = Vec2::new(0.0, -5.0);
        let psi = (5.0f64 / 25.0).asin();
        let mut law = Npfg::default();
        let inp = input_at(&path, Vec2::ZERO, psi, 25.0, wind);
        assert!(inp.ground_velocity_mps.y.abs() < 1e-12);
        assert!(law.command(&inp).abs() < 1e-9);
        let mut inp = input_at(&path, Vec2::new(0.0, 20.0), psi, 25.0, wind);
        let u_right = law.command(&inp);
        // With the estimate: k_P·cross(v_a, ĥ), ĥ the wind-triangle heading for the bearing.
        let out = *law.last_output().unwrap();
        let h = heading_for_bearing(wind, out.bearing, 25.0);
        assert!((u_right - out.p_gain_per_s * Vec2::from_polar(25.0, psi).cross(h)).abs() < 1e-9);
        inp.wind_estimate_mps = Vec2::ZERO;
        let u_zero = law.command(&inp);
        // Without: it takes v_g for the air velocity and steers it onto the bearing itself.
        let out = *law.last_output().unwrap();
        assert!((u_zero - out.p_gain_per_s * inp.ground_velocity_mps.cross(out.bearing)).abs() < 1e-9);
        assert!((u_right - u_zero).abs() > 0.1, "{u_right} vs {u_zero}");
    }

    #[test]
    fn finite_for_every_finite_input() {
        let paths = [
            line_at(FRAC_PI_4),
            Path::Orbit(Orbit::new(Vec2::ZERO, 250.0, OrbitDirection::Clockwise).unwrap()),
            Path::Orbit(Orbit::new(Vec2::new(3.0, -2.0), 50.0, OrbitDirection::CounterClockwise).unwrap()),
            Path::Orbit(Orbit::new(Vec2::ZERO, 0.1, OrbitDirection::Clockwise).unwrap()),
        ];
        let laws = [
            Npfg::default(),
            with(|p| p.heading_reference = HeadingReference::AirspeedReference),
            with(|p| {
                p.nominal_airspeed_mps = Some(15.0);
                p.max_airspeed_mps = Some(20.0);
                p.enable_min_ground_speed = false;
                p.enable_track_keeping = false;
                p.regulation_reference = RegulationReference::Px4Literal;
            }),
            with(|p| p.roll_time_constant_s = 0.0),
        ];
        for mut law in laws {
            assert_finite_on_awkward_inputs(&mut law, &paths, -0.3);
            for path in &paths {
                // Zero ground speed, on the path and at the centre; wind above airspeed.
                for p in [Vec2::ZERO, Vec2::new(3.0, -2.0), Vec2::new(250.0, 0.0), Vec2::new(0.05, 0.0)] {
                    for (v, wind) in [
                        (10.0, Vec2::from_polar(-10.0, 0.7)),
                        (25.0, Vec2::new(-40.0, 10.0)),
                        (25.0, Vec2::ZERO),
                        (0.0, Vec2::ZERO),
                    ] {
                        let inp = input_at(path, p, 0.7, v, wind);
                        let u = law.command(&inp);
                        assert!(u.is_finite() && law.airspeed_command_mps().unwrap().is_finite(), "{p:?} {v} {wind:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let bad = |f: fn(&mut NpfgParams)| {
            let mut p = NpfgParams::default();
            f(&mut p);
            Npfg::new(p).is_err()
        };
        assert!(bad(|p| p.period_s = 0.0));
        assert!(bad(|p| p.damping = 1.2));
        assert!(bad(|p| p.damping = 0.0));
        assert!(bad(|p| p.roll_time_constant_s = -1.0));
        assert!(bad(|p| p.period_safety_factor = 0.5));
        assert!(bad(|p| p.min_ground_speed_mps = f64::NAN));
        assert!(bad(|p| p.nominal_airspeed_mps = Some(0.0)));
        assert!(bad(|p| {
            p.nominal_airspeed_mps = Some(20.0);
            p.max_airspeed_mps = Some(15.0);
        }));
    }
}
