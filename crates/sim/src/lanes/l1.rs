//! L1 on a line in the lanes (Park, Deyst & How, AIAA GNC 2004, as PX4's
//! `ECL_L1_Pos_Controller::navigate_waypoints` and ArduPilot's
//! `AP_L1_Control::update_waypoint` ship it; `crosswind_core::guidance::L1`,
//! its "else" branch, the only one an infinite line reaches):
//!
//! ```text
//! η2 = atan2(cross(v, t̂), v·t̂),  η1 = asin(clamp(−d / max(L1, 0.1), ±c)) + I,
//! u = (4πζ/T)·V_g·sin(clamp(η1 + η2, ±π/2)),  L1 = ζ·T·V_g/π
//! ```
//!
//! Both presets: PX4 (c = 1, no integrator) and ArduPilot (c = 0.7071, the
//! cross-track integrator I, the lane's [`LaneLaw::State`]), and either
//! optional fallback (PX4's air velocity, ArduPilot's moving-forwards). Every
//! `if` of the scalar law — the fallbacks, the integrator's update gap, its
//! 5° active angle, its clamps, the preset's "integrator on" — is computed
//! and selected; the trigonometry is vmath's, as the scalar law's, with
//! `vmath::sin_bounded` for sin η (|η| ≤ π/2, where it is `vmath::sin`
//! bit for bit, without `sin`'s huge-argument branch).

use super::group::{LaneInput, LaneLaw};
use crosswind_core::guidance::l1::{
    MIN_GROUND_SPEED_MPS, MIN_L1_DISTANCE_M, PX4_NAV_SPEED_MIN_GROUND_SPEED_MPS, XTRACK_I_ACTIVE_RAD,
    XTRACK_I_DT_MAX_S, XTRACK_I_GAP_S, XTRACK_I_MAX_RAD,
};
use crosswind_core::guidance::{L1, finite_command};
use crosswind_core::vmath;
use std::f64::consts::{FRAC_PI_2, PI};

/// L1 for the lane group: the same bits as [`L1`] on a line, either preset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L1Lanes {
    /// ζ·T/π (the scalar `l1_distance_m`'s left-to-right product before V_g).
    l1_per_mps: f64,
    /// 4πζ/T (the scalar `gain_per_s`).
    gain_per_s: f64,
    capture_sin_max: f64,
    xtrack_i_gain: f64,
    /// The scalar law's `xtrack_i_gain > 0`: the integrator runs.
    integrating: bool,
    air_velocity_fallback: bool,
    moving_forwards_fallback: bool,
}

impl L1Lanes {
    /// The law's parameters; its integrator starts at 0 in every lane (the
    /// scalar loop resets the law at the start of each trial).
    pub fn new(law: &L1) -> Self {
        Self {
            l1_per_mps: law.damping() * law.period_s() / PI,
            gain_per_s: 4.0 * PI * law.damping() / law.period_s(),
            capture_sin_max: law.capture_sin_max(),
            xtrack_i_gain: law.xtrack_i_gain(),
            integrating: law.xtrack_i_gain() > 0.0,
            air_velocity_fallback: law.air_velocity_fallback(),
            moving_forwards_fallback: law.moving_forwards_fallback(),
        }
    }
}

/// `f64::clamp(x, lo, hi)` as its two selects (the same bits, NaN kept), with
/// no bounds assertion in the lane loop.
#[inline(always)]
fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    let x = if x < lo { lo } else { x };
    if x > hi { hi } else { x }
}

impl LaneLaw for L1Lanes {
    /// ArduPilot's cross-track integrator I, rad (0 for PX4).
    type State = f64;

    #[inline(always)]
    fn command(&self, xtrack_i_rad: &mut f64, x: &LaneInput) -> f64 {
        // `L1::command`: PX4's `get_nav_speed_2d`.
        let vg = x.ground_velocity_mps;
        let air = x.heading * x.airspeed_mps;
        let use_air = (air.dot(vg) < 0.0) | (vg.norm() < PX4_NAV_SPEED_MIN_GROUND_SPEED_MPS);
        let v = if self.air_velocity_fallback & use_air { air } else { vg };
        // `L1::line_velocity`: ArduPilot's moving-forwards check.
        let backwards = (v.norm() < MIN_GROUND_SPEED_MPS) | (x.heading.dot(v) <= 0.0) | !v.is_finite();
        let v = if self.moving_forwards_fallback & backwards { x.heading * MIN_GROUND_SPEED_MPS } else { v };
        let ground_speed = v.norm().max(MIN_GROUND_SPEED_MPS);
        // `L1::line_command`.
        let l1 = self.l1_per_mps * ground_speed;
        let t = x.tangent;
        let eta2 = vmath::atan2(v.cross(t), v.dot(t));
        let sin_eta1 = clamp(-x.cross_track_m / l1.max(MIN_L1_DISTANCE_M), -self.capture_sin_max, self.capture_sin_max);
        let eta1 = vmath::asin(sin_eta1);
        // The integrator: a gap > 1 s restarts it, dt capped at 0.1 s, it
        // moves only while |η1| < 5°, clamped at ±0.1 rad.
        let dt = if x.dt_s.is_finite() { x.dt_s.max(0.0) } else { 0.0 };
        let i0 = if dt > XTRACK_I_GAP_S { 0.0 } else { *xtrack_i_rad };
        let dt = dt.min(XTRACK_I_DT_MAX_S);
        let moved = clamp(i0 + eta1 * self.xtrack_i_gain * dt, -XTRACK_I_MAX_RAD, XTRACK_I_MAX_RAD);
        let i1 = if eta1.abs() < XTRACK_I_ACTIVE_RAD { moved } else { i0 };
        *xtrack_i_rad = if self.integrating { i1 } else { *xtrack_i_rad };
        // PX4 adds nothing (not + 0.0, which would turn −0 into +0).
        let eta1 = if self.integrating { eta1 + i1 } else { eta1 };
        let eta = clamp(eta1 + eta2, -FRAC_PI_2, FRAC_PI_2);
        finite_command(self.gain_per_s * ground_speed * vmath::sin_bounded(eta))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crosswind_core::guidance::L1Preset;
    use crosswind_core::{GuidanceInput, GuidanceLaw, Line, Path, PathGeometry, Vec2};

    /// Every preset and fallback combination, and non-default parameters.
    fn l1_laws() -> Vec<L1> {
        let mut out = vec![];
        for preset in [L1Preset::Px4, L1Preset::Ardupilot] {
            for (air, fwd) in [(false, false), (true, false), (false, true), (true, true)] {
                out.push(L1::from_preset(preset).with_air_velocity_fallback(air).with_moving_forwards_fallback(fwd));
            }
        }
        out.push(L1::new(L1Preset::Ardupilot, Some(9.0), Some(0.6)).unwrap().with_xtrack_i_gain(0.1).unwrap());
        out.push(L1::new(L1Preset::Px4, Some(30.0), Some(1.2)).unwrap().with_xtrack_i_gain(0.05).unwrap());
        out.push(L1::from_preset(L1Preset::Ardupilot).with_xtrack_i_gain(0.0).unwrap());
        out
    }

    fn lane_input(line: &Line, p: Vec2, vg: Vec2, heading: Vec2, dt: f64) -> LaneInput {
        let f = line.locate(p);
        LaneInput {
            position_m: p,
            closest_m: f.closest_m,
            origin_m: line.origin_m(),
            line_angle_rad: line.angle_rad(),
            tangent: f.tangent,
            along_track_m: f.along_track_m,
            cross_track_m: f.cross_track_m,
            ground_velocity_mps: vg,
            wind_mps: Vec2::ZERO,
            heading,
            airspeed_mps: 25.0,
            dt_s: dt,
        }
    }

    fn scalar_input<'a>(path: &'a Path, x: &LaneInput) -> GuidanceInput<'a> {
        GuidanceInput {
            path,
            frame: path.locate(x.position_m),
            position_m: x.position_m,
            ground_velocity_mps: x.ground_velocity_mps,
            heading: x.heading,
            airspeed_mps: x.airspeed_mps,
            wind_estimate_mps: Vec2::ZERO,
            time_s: 0.0,
            dt_s: x.dt_s,
            leg: None,
        }
    }

    /// Sequences of awkward inputs (zero, subnormal, backwards, huge and
    /// infinite ground speeds; cross-track errors at and around the 5° and
    /// capture limits; steps of 0, NaN, ∞, a gap > 1 s, above 0.1 s), each
    /// fed to the scalar law and the lane form in turn: the commands and the
    /// integrator are the same bits at every call.
    #[test]
    fn same_bits_as_the_scalar_law_on_awkward_inputs_and_steps() {
        let lines = [Line::new(Vec2::ZERO, 0.7).unwrap(), Line::new(Vec2::new(5.0, -3.0), -3.0).unwrap()];
        let offsets = [0.0, -0.0, 1e-300, 0.5, -3.0, 8.0, 9.4, -10.0, 60.0, -150.0, 1e6, -1e300];
        let vgs = [
            Vec2::ZERO,
            Vec2::new(-0.0, 0.0),
            Vec2::new(1e-310, 0.0),
            Vec2::new(0.05, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(25.0, 0.0),
            Vec2::new(-25.0, 3.0),
            Vec2::new(3.0, -17.0),
            Vec2::new(1e300, -1e300),
            Vec2::new(f64::INFINITY, 1.0),
            Vec2::new(f64::NAN, 1.0),
        ];
        let headings = [Vec2::new(1.0, 0.0), Vec2::new(-1.0, -0.0), Vec2::from_angle(2.5), Vec2::from_angle(0.7)];
        let dts = [0.01, 0.05, 0.5, 2.0, 0.0, -1.0, f64::NAN, f64::INFINITY, 0.01];
        let mut checked = 0;
        for law in l1_laws() {
            let lanes = L1Lanes::new(&law);
            for line in &lines {
                let path = Path::Line(*line);
                let n = line.tangent().perp();
                for &vg in &vgs {
                    for &h in &headings {
                        // One flight-like sequence per (law, line, vg, heading):
                        // the state carries over between the calls.
                        let mut scalar = law;
                        scalar.reset();
                        let mut state = 0.0;
                        for (k, &d) in offsets.iter().enumerate() {
                            let dt = dts[k % dts.len()];
                            let p = line.origin_m() + line.tangent() * (k as f64 * 10.0) + n * d;
                            let x = lane_input(line, p, vg, h, dt);
                            let want = scalar.command(&scalar_input(&path, &x));
                            let got = lanes.command(&mut state, &x);
                            assert_eq!(got.to_bits(), want.to_bits(), "{law:?} at {x:?}: {got:e} vs {want:e}");
                            assert_eq!(state.to_bits(), scalar.xtrack_integrator_rad().to_bits(), "{law:?} at {x:?}");
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }

    #[test]
    fn the_integrator_moves_near_the_line_and_stays_put_far_from_it() {
        let law = L1::from_preset(L1Preset::Ardupilot);
        let lanes = L1Lanes::new(&law);
        let line = Line::new(Vec2::ZERO, 0.0).unwrap();
        let mut i = 0.0;
        // 3 m left at 25 m/s: η1 ≈ −1.8°, inside the 5° window.
        lanes.command(&mut i, &lane_input(&line, Vec2::new(0.0, 3.0), Vec2::new(25.0, 0.0), Vec2::new(1.0, 0.0), 0.01));
        assert!(i < 0.0);
        // 40 m off: |η1| > 5°, I stays.
        let before = i;
        lanes
            .command(&mut i, &lane_input(&line, Vec2::new(0.0, 40.0), Vec2::new(25.0, 0.0), Vec2::new(1.0, 0.0), 0.01));
        assert_eq!(i, before);
        // PX4: no integrator.
        let mut j = 0.0;
        L1Lanes::new(&L1::default())
            .command(&mut j, &lane_input(&line, Vec2::new(0.0, 3.0), Vec2::new(25.0, 0.0), Vec2::new(1.0, 0.0), 0.01));
        assert_eq!(j.to_bits(), 0.0f64.to_bits());
    }
}
