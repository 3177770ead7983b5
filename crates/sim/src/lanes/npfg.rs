//! NPFG (PX4's nonlinear path following guidance, Stastny & Siegwart, IROS
//! 2019; `crosswind_core::guidance::Npfg`, after PX4 `npfg.cpp`) on a line
//! in the lanes: `Npfg::evaluate` with the path's curvature κ = 0 and no
//! mission leg, every branch of `adaptPeriod`, `bearingFeasibility`,
//! `refAirVelocity` and the wind triangle computed and selected.
//!
//! What κ = 0 removes, exactly (no bit depends on it):
//! - the feed-forward is the literal 0.0 (`curvature == 0.0`), but it is
//!   still added as the scalar law adds it (feedback + feas·ρ·0.0 when
//!   feas·ρ > 0, which turns a −0 feedback into +0);
//! - the period's upper bound needs |κ·V_a|·f_W > ε: |0·V_a| is 0 or NaN and
//!   f_W ∈ [0, 2] is finite, so that test is false on every line;
//! - the straight-path lower bound's test 0·f_W < ε is always true, so that
//!   bound is a constant; the curved one's |0·V_a|·f_W < ε is kept (it is
//!   false when V_a is not finite).
//!
//! NPFG keeps no state between steps that the lanes need: its last output
//! feeds only `airspeed_command_mps`, which the step loop reads for a vehicle
//! with airspeed dynamics, and `LineLanes::new` refuses those (the lanes fly
//! constant airspeed). The wind it reads is the estimate (`LaneInput::wind_mps`:
//! the truth, or a `WindSeries`' estimate with its errors), the ground
//! velocity the truth's, as the scalar law reads them. The
//! sines are `vmath::sin_cos_bounded`, the scalar law's `vmath::sin`/`sin_cos`
//! bit for bit since every argument is in [0, π/2] or NaN; `hypot` is
//! `vmath::hypot` in both.

use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::npfg::{
    AIRSPEED_BUFFER_MPS, DEFAULT_MAX_TO_NOMINAL_AIRSPEED, EPSILON, MIN_AIRSPEED_SETTING_MPS, NTE_FRACTION,
};
use crosswind_core::guidance::{HeadingReference, Npfg, RegulationReference, finite_command};
use crosswind_core::{Vec2, vmath};
use std::f64::consts::{FRAC_PI_2, PI};

/// NPFG for the lane group: the same bits as [`Npfg`]'s command on a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NpfgLanes {
    period_s: f64,
    damping: f64,
    /// 4π·ζ, the gain's numerator as the scalar law rounds it.
    four_pi_zeta: f64,
    /// The period's lower bound is in force (enabled and τ_φ > ε).
    bounds: bool,
    /// π·τ_φ/ζ, the straight-path lower bound before the safety factor.
    straight_lb_s: f64,
    /// π·τ_φ/ζ·SF.
    lb_straight_s: f64,
    /// ζ·π·τ_φ/ζ·SF, the time constant of the lower bound's track proximity.
    lb_time_constant_s: f64,
    /// 4π·τ_φ·ζ, the curved lower bound's first term before feas_t.
    curved_lb_s: f64,
    safety_factor: f64,
    /// Track keeping in force (enabled and regulating).
    track_keeping: bool,
    track_keeping_max_mps: f64,
    /// g_min when in force, else 0.
    min_ground_speed_mps: f64,
    /// A ground-speed demand is enabled (min ground speed or track keeping).
    demand: bool,
    regulate: bool,
    nominal_given: bool,
    nominal_mps: f64,
    max_given: bool,
    max_mps: f64,
    measured: bool,
    into_wind: bool,
}

impl NpfgLanes {
    pub fn new(law: &Npfg) -> Self {
        let p = law.params();
        let zeta = p.damping;
        let straight = PI * p.roll_time_constant_s / zeta;
        let lb_straight = straight * p.period_safety_factor;
        let regulate = p.enable_wind_excess_regulation;
        Self {
            period_s: p.period_s,
            damping: zeta,
            four_pi_zeta: 4.0 * PI * zeta,
            bounds: p.enable_period_lower_bound && p.roll_time_constant_s > EPSILON,
            straight_lb_s: straight,
            lb_straight_s: lb_straight,
            lb_time_constant_s: zeta * lb_straight,
            curved_lb_s: 4.0 * PI * p.roll_time_constant_s * zeta,
            safety_factor: p.period_safety_factor,
            track_keeping: p.enable_track_keeping && regulate,
            track_keeping_max_mps: p.track_keeping_max_ground_speed_mps,
            min_ground_speed_mps: if p.enable_min_ground_speed && regulate { p.min_ground_speed_mps } else { 0.0 },
            demand: p.enable_min_ground_speed || p.enable_track_keeping,
            regulate,
            nominal_given: p.nominal_airspeed_mps.is_some(),
            nominal_mps: p.nominal_airspeed_mps.unwrap_or(0.0),
            max_given: p.max_airspeed_mps.is_some(),
            max_mps: p.max_airspeed_mps.unwrap_or(0.0),
            measured: p.heading_reference == HeadingReference::MeasuredAirspeed,
            into_wind: p.regulation_reference == RegulationReference::IntoWind,
        }
    }

    /// `Npfg::adapt_period` with κ = 0 (module doc): the lower bound ramped
    /// in with the track proximity; no upper bound on a line.
    #[inline(always)]
    fn adapt_period(&self, ground_speed: f64, airspeed: f64, wind_speed: f64, track_error: f64, feas_t: f64) -> f64 {
        let air_turn_rate = (0.0 * airspeed).abs();
        let wf = wind_factor(airspeed, wind_speed);
        let curved = self.curved_lb_s * feas_t + (1.0 - feas_t) * self.straight_lb_s;
        let straight_here = (air_turn_rate * wf < EPSILON) | (self.damping < 0.5);
        let lb_curved = (if straight_here { self.straight_lb_s } else { curved }) * self.safety_factor;
        let e_b = track_error_bound(ground_speed, self.lb_time_constant_s);
        let rho = track_proximity(look_ahead_angle((track_error / e_b).clamp(0.0, 1.0)));
        let lb = lb_curved * rho + (1.0 - rho) * self.lb_straight_s;
        let adapted = lb.max(self.period_s);
        if self.bounds { adapted } else { self.period_s }
    }
}

/// `bearing_feasibility`: the branch a select, the sine bounded (its
/// argument is in [0, π/2] or NaN).
#[inline(always)]
fn feasibility(wind_cross: f64, wind_dot: f64, airspeed: f64, wind_speed: f64) -> f64 {
    let c = if wind_dot < 0.0 { wind_speed } else { wind_cross.abs() };
    let s = vmath::sin_cos_bounded(FRAC_PI_2 * ((airspeed - c) / AIRSPEED_BUFFER_MPS).clamp(0.0, 1.0)).0;
    s * s
}

/// `bearing_is_feasible` (no short circuit: the operands are pure).
#[inline(always)]
fn feasible(wind_cross: f64, wind_dot: f64, airspeed: f64, wind_speed: f64) -> bool {
    (wind_cross.abs() < airspeed) & ((wind_dot > 0.0) | (wind_speed < airspeed))
}

/// `project_airspeed_on_bearing`.
#[inline(always)]
fn project(airspeed: f64, wind_cross: f64) -> f64 {
    (airspeed * airspeed - wind_cross * wind_cross).max(0.0).sqrt()
}

/// `solve_wind_triangle`.
#[inline(always)]
fn triangle(wind_cross: f64, along: f64, bearing: Vec2) -> Vec2 {
    Vec2::new(along * bearing.x - wind_cross * bearing.y, wind_cross * bearing.x + along * bearing.y)
}

/// `v.try_normalize().unwrap_or(fallback)`.
#[inline(always)]
fn normalize_or(v: Vec2, fallback: Vec2) -> Vec2 {
    let n = v.norm();
    let unit = v * (1.0 / n);
    if (n > f64::MIN_POSITIVE) & n.is_finite() { unit } else { fallback }
}

/// `infeasible_air_velocity`.
#[inline(always)]
fn mitigation(wind: Vec2, bearing: Vec2, wind_speed: f64, airspeed: f64) -> Vec2 {
    let excess = (wind_speed * wind_speed - airspeed * airspeed).max(0.0).sqrt();
    normalize_or(bearing * excess - wind, bearing) * airspeed
}

#[inline(always)]
fn track_error_bound(ground_speed: f64, time_constant: f64) -> f64 {
    let slow = 0.5 * time_constant * (ground_speed * ground_speed + 1.0);
    if ground_speed > 1.0 { ground_speed * time_constant } else { slow }
}

#[inline(always)]
fn look_ahead_angle(nte: f64) -> f64 {
    FRAC_PI_2 * (nte - 1.0) * (nte - 1.0)
}

#[inline(always)]
fn track_proximity(look_ahead_angle: f64) -> f64 {
    let s = vmath::sin_cos_bounded(look_ahead_angle).0;
    s * s
}

#[inline(always)]
fn wind_factor(airspeed: f64, wind_speed: f64) -> f64 {
    let f = 2.0 * (1.0 - (1.0 - (wind_speed / airspeed).min(1.0)).sqrt());
    if (wind_speed > airspeed) | (airspeed < EPSILON) { 2.0 } else { f }
}

/// The air velocity the heading is taken from, as the parameters of one
/// wind triangle, one run-away mitigation and a ±w: step G's
/// `reference_air_velocity` and `heading_for_bearing` each pick one of
/// the three, so the lane computes each once at the speed selected.
#[derive(Clone, Copy)]
struct AirChoice {
    /// The triangle's airspeed (projected on the bearing), unless `zero_along`.
    triangle_mps: f64,
    /// tri(c, 0, b̂): the regulation branch with a tailwind component (the
    /// literal 0 kept: proj(V_nom, c) is +0 there too when |c| ≥ V_nom, but
    /// the select does not rest on that).
    zero_along: bool,
    mitigation_mps: f64,
    mitigate: bool,
    /// ∓w: the regulation branch with a headwind component.
    wind: bool,
}

impl NpfgLanes {
    /// `Npfg::reference_air_velocity`'s branches as an [`AirChoice`].
    #[inline(always)]
    // `!(l <= 0.0)` on purpose: the exact negation of the scalar branch's condition, NaN included.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn reference_choice(&self, c: f64, l: f64, w: f64, g_ref: f64, nominal: f64, maximum: f64) -> AirChoice {
        let first = (g_ref > l) & self.demand & self.regulate;
        let required = vmath::hypot(g_ref - l, c);
        let above_max = required > maximum;
        let raised = if required > nominal { required } else { nominal };
        let first_speed = if above_max { maximum } else { raised };
        let feasible_nominal = feasible(c, l, nominal, w);
        let regulated = !feasible_nominal & self.regulate & feasible(c, l, maximum, w);
        let mitigate_first = above_max & !feasible(c, l, maximum, w);
        let mitigate_second = !feasible_nominal & !regulated;
        AirChoice {
            triangle_mps: if first { first_speed } else { nominal },
            zero_along: !first & regulated & !(l <= 0.0),
            mitigation_mps: if self.regulate { maximum } else { nominal },
            mitigate: if first { mitigate_first } else { mitigate_second },
            wind: !first & regulated & (l <= 0.0),
        }
    }
}

impl LaneLaw for NpfgLanes {
    type State = ();

    #[inline(always)]
    fn command(&self, _: &mut (), x: &LaneInput) -> f64 {
        // A: speeds.
        let wind = x.wind_mps;
        let ground_velocity = x.ground_velocity_mps;
        let ground_speed = ground_velocity.norm();
        let air_velocity = ground_velocity - wind;
        let airspeed = air_velocity.norm();
        let wind_speed = wind.norm();
        let (tangent, d) = (x.tangent, x.cross_track_m);
        // B: feasibility on the track.
        let feas_on_track = feasibility(wind.cross(tangent), wind.dot(tangent), airspeed, wind_speed);
        // C: period and gains.
        let period = self.adapt_period(ground_speed, airspeed, wind_speed, d.abs(), feas_on_track);
        let p_gain = self.four_pi_zeta / period;
        let time_constant = self.damping * period;
        // D: look-ahead and bearing.
        let e_b = track_error_bound(ground_speed, time_constant);
        let nte = (d.abs() / e_b).clamp(0.0, 1.0);
        let theta = look_ahead_angle(nte);
        let towards_track = tangent.perp() * if d < 0.0 { 1.0 } else { -1.0 };
        let (sin_theta, cos_theta) = vmath::sin_cos_bounded(theta);
        let bearing = towards_track * cos_theta + tangent * sin_theta;
        let rho = sin_theta * sin_theta;
        // E: feasibility of the bearing.
        let (c, l) = (wind.cross(bearing), wind.dot(bearing));
        let feas = feasibility(c, l, airspeed, wind_speed) * feas_on_track;
        // F: minimum forward ground-speed demand.
        let g_tk_on = (1.0 - feas) * self.track_keeping_max_mps * (nte / NTE_FRACTION).clamp(0.0, 1.0);
        let g_tk = if self.track_keeping { g_tk_on } else { 0.0 };
        let g_ref = g_tk.max(self.min_ground_speed_mps);
        // G: reference air velocity, and H's heading reference: the
        // triangle at V_a (or the mitigation at V_a) for the measured
        // airspeed, else v_ref's direction.
        let nominal =
            (if self.nominal_given { self.nominal_mps } else { x.airspeed_mps }).max(MIN_AIRSPEED_SETTING_MPS);
        let maximum =
            (if self.max_given { self.max_mps } else { nominal * DEFAULT_MAX_TO_NOMINAL_AIRSPEED }).max(nominal);
        let reference = self.reference_choice(c, l, wind_speed, g_ref, nominal, maximum);
        let measured = AirChoice {
            triangle_mps: airspeed,
            zero_along: false,
            mitigation_mps: airspeed,
            mitigate: !feasible(c, l, airspeed, wind_speed),
            wind: false,
        };
        let pick = |a: bool, b: bool| if self.measured { a } else { b };
        let pick_f = |a: f64, b: f64| if self.measured { a } else { b };
        let choice = AirChoice {
            triangle_mps: pick_f(measured.triangle_mps, reference.triangle_mps),
            zero_along: pick(measured.zero_along, reference.zero_along),
            mitigation_mps: pick_f(measured.mitigation_mps, reference.mitigation_mps),
            mitigate: pick(measured.mitigate, reference.mitigate),
            wind: pick(measured.wind, reference.wind),
        };
        let along = if choice.zero_along { 0.0 } else { project(choice.triangle_mps, c) };
        let solved = triangle(c, along, bearing);
        let mitigated = mitigation(wind, bearing, wind_speed, choice.mitigation_mps);
        let regulated = if self.into_wind { -wind } else { wind };
        let air = if choice.mitigate {
            mitigated
        } else if choice.wind {
            regulated
        } else {
            solved
        };
        let heading_ref = normalize_or(air, bearing);
        // H: lateral acceleration (the feed-forward is 0 on a line).
        let cross = air_velocity.cross(heading_ref);
        let saturated = p_gain * if cross < 0.0 { -airspeed } else { airspeed };
        let feedback = if air_velocity.dot(heading_ref) < 0.0 { saturated } else { p_gain * cross };
        let ff_weight = feas * rho;
        let lateral_accel = if ff_weight > 0.0 { feedback + ff_weight * 0.0 } else { feedback };
        finite_command(lateral_accel)
    }
}
