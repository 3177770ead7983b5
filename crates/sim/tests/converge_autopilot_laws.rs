//! Closed-loop checks of the autopilot laws (PX4 L1, ArduPilot L1, PX4 NPFG)
//! on the paper's vehicle (25 m/s, u_max = 8.33 m/s²) in still air, dt = 0.01 s.
//!
//! Residuals measured when these tests were written (final |d| after 300 s
//! from a 20 m offset, both sides of the line, outside and inside the orbit):
//!
//! | law          | line                   | orbit R = 250 m, CW and CCW |
//! |--------------|------------------------|-----------------------------|
//! | l1_px4       | 1.1e-11 m              | 2.8e-14 m                   |
//! | l1_ardupilot | 5.32e-4 m (integrator) | 5.7e-14 m                   |
//! | npfg         | 7.3e-12 m              | 1.7e-13 m                   |
//!
//! The thresholds below keep a margin of two (ArduPilot line) or many orders
//! of magnitude (floating-point floor) over these numbers; each would fail
//! for a law that settled off the path or diverged.

use crosswind_core::guidance::{L1, L1Preset, Npfg};
use crosswind_core::{GuidanceLaw, Line, Orbit, OrbitDirection, Path, Vec2};
use crosswind_sim::{
    ConstantWind, InitialState, NoRecord, SimConfig, TimeSeries, TrialMetrics, TrialStatus, VehicleParams, simulate,
};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

const OFFSET_M: f64 = 20.0;
const DURATION_S: f64 = 300.0;
/// Residual allowed where the measured one is at the floating-point floor (≤ 1.7e-13 m), m.
const FLOOR_RESIDUAL_M: f64 = 1e-6;
/// Residual allowed for ArduPilot's line after 300 s (measured 5.32e-4 m), m.
const ARDUPILOT_LINE_RESIDUAL_M: f64 = 1e-3;

fn line() -> Path {
    Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap())
}

fn laws() -> Vec<Box<dyn GuidanceLaw>> {
    vec![
        Box::new(L1::from_preset(L1Preset::Px4)),
        Box::new(L1::from_preset(L1Preset::Ardupilot)),
        Box::new(Npfg::default()),
    ]
}

fn fly(law: &mut dyn GuidanceLaw, path: &Path, init: InitialState) -> TrialMetrics {
    let cfg = SimConfig::new(0.01, DURATION_S, 1.0).unwrap();
    simulate(&cfg, VehicleParams::paper(), path, law, &mut ConstantWind::calm(), init, &mut NoRecord)
}

fn check(name: &str, case: &str, m: &TrialMetrics, residual_m: f64) {
    assert_eq!(m.status, TrialStatus::Ok, "{name} {case}: {m:?}");
    assert!(m.final_abs_error_m < residual_m, "{name} {case}: final |d| = {} m", m.final_abs_error_m);
    // Captured without ever going further out than the start, and inside 1 m within 30 s.
    assert!(m.peak_abs_error_m <= OFFSET_M + 1e-9, "{name} {case}: {m:?}");
    assert!(m.settle_time_s < 30.0, "{name} {case}: {m:?}");
}

#[test]
fn converge_on_a_line_from_either_side() {
    for mut law in laws() {
        let residual = if law.name() == "l1_ardupilot" { ARDUPILOT_LINE_RESIDUAL_M } else { FLOOR_RESIDUAL_M };
        for d0 in [OFFSET_M, -OFFSET_M] {
            let init = InitialState { position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * d0, heading_rad: FRAC_PI_4 };
            let m = fly(law.as_mut(), &line(), init);
            check(law.name(), &format!("line, d0 = {d0} m"), &m, residual);
        }
    }
}

#[test]
fn converge_on_an_orbit_in_both_directions() {
    for mut law in laws() {
        for dir in [OrbitDirection::Clockwise, OrbitDirection::CounterClockwise] {
            let path = Path::Orbit(Orbit::new(Vec2::ZERO, 250.0, dir).unwrap());
            for r0 in [250.0 + OFFSET_M, 250.0 - OFFSET_M] {
                // Tangent heading at (r0, 0) in the sense of travel.
                let init = InitialState { position_m: Vec2::new(r0, 0.0), heading_rad: dir.sign() * FRAC_PI_2 };
                let m = fly(law.as_mut(), &path, init);
                check(law.name(), &format!("{dir:?} orbit, start radius {r0} m"), &m, FLOOR_RESIDUAL_M);
            }
        }
    }
}

#[test]
fn small_error_line_response_has_the_designed_damping_and_period() {
    // From d0 = 1 m, aligned with the line (ḋ0 = 0), the linearised loop
    // d̈ + 2ζωn·ḋ + ωn²·d = 0 with ωn = 2π/P (l1.rs, npfg.rs) first reaches its
    // opposite extreme at t = π/ωd = P/(2√(1 − ζ²)), with d/d0 = −exp(−ζπ/√(1 − ζ²)).
    // Measured (dt = 0.01 s): PX4 L1 −0.028345 at 15.10 s (theory −0.028375 at
    // 15.119 s); ArduPilot L1 without integrator −0.028340 at 12.84 s (−0.028375
    // at 12.851 s); NPFG −0.045814 at 7.00 s (−0.045988 at 7.001 s). Checked: the
    // ratio to 1 %, the time to 0.05 s (the extremum is flat at 0.01 s sampling).
    let cases: Vec<(Box<dyn GuidanceLaw>, f64, f64)> = vec![
        (Box::new(L1::from_preset(L1Preset::Px4)), 20.0, 0.75),
        (Box::new(L1::from_preset(L1Preset::Ardupilot).with_xtrack_i_gain(0.0).unwrap()), 17.0, 0.75),
        (Box::new(Npfg::default()), 10.0, 0.7),
    ];
    for (mut law, period, zeta) in cases {
        let init = InitialState { position_m: Vec2::from_angle(3.0 * FRAC_PI_4), heading_rad: FRAC_PI_4 };
        let cfg = SimConfig::new(0.01, 3.0 * period, 1.0).unwrap();
        let mut rec = TimeSeries::new(1);
        simulate(&cfg, VehicleParams::paper(), &line(), law.as_mut(), &mut ConstantWind::calm(), init, &mut rec);
        let lowest = rec.samples.iter().min_by(|a, b| a.cross_track_m.total_cmp(&b.cross_track_m)).unwrap();
        let root = (1.0 - zeta * zeta).sqrt();
        let ratio = -(-zeta * PI / root).exp();
        let time = period / (2.0 * root);
        assert!((lowest.cross_track_m / ratio - 1.0).abs() < 0.01, "{}: {lowest:?}, expected {ratio}", law.name());
        assert!((lowest.time_s - time).abs() < 0.05, "{}: {lowest:?}, expected t = {time}", law.name());
    }
}

#[test]
fn ardupilot_integrator_mode_decays_at_the_predicted_rate() {
    // With the cross-track integrator I (İ = k_I·η1, η = η1 + I + η2) the small-
    // error line loop is s³ + k_v·s² + k_d·s + k_I·k_d = 0, k_d = (2π/T)²,
    // k_v = 4πζ/T. Its slow real root (−0.02186 1/s at T = 17 s, ζ = 0.75,
    // k_I = 0.02) dominates once captured: measured d(300 s)/d(250 s) = 0.3352,
    // i.e. −0.021856 1/s. Checked to 1 %.
    let (period, zeta, k_i) = (17.0, 0.75, 0.02);
    let (k_d, k_v) = ((TAU / period).powi(2), 4.0 * PI * zeta / period);
    let mut s = -k_i;
    for _ in 0..50 {
        // Fixed point of s = −k_I·k_d / (s² + k_v·s + k_d).
        s = -k_i * k_d / (s * s + k_v * s + k_d);
    }
    assert!((s + 0.02186).abs() < 1e-5, "{s}");
    let init = InitialState { position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * OFFSET_M, heading_rad: FRAC_PI_4 };
    let cfg = SimConfig::new(0.01, 300.5, 1.0).unwrap();
    let mut rec = TimeSeries::new(100);
    let mut law = L1::from_preset(L1Preset::Ardupilot);
    simulate(&cfg, VehicleParams::paper(), &line(), &mut law, &mut ConstantWind::calm(), init, &mut rec);
    let (d250, d300) = (rec.samples[250].cross_track_m, rec.samples[300].cross_track_m);
    assert!((rec.samples[300].time_s - 300.0).abs() < 1e-9);
    let measured = (d300 / d250).ln() / 50.0;
    assert!((measured / s - 1.0).abs() < 0.01, "measured {measured} 1/s, predicted {s} 1/s");
}
