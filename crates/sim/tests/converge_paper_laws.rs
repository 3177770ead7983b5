//! Closed-loop convergence of the seed paper's laws — AOGL (Ratnoo, Sujit &
//! Kothari 2011, eq. 29), NLGL (Park, Deyst & How 2007, eq. 1) and the
//! fixed-gain LQR (eqs. 12, 19–21) — with their default parameters, on the
//! paper's vehicle (25 m/s, u_max = 8.33 m/s²), dt = 0.01 s.
//!
//! Each law starts 20 m off the path, heading along the local tangent: on a
//! line from either side, in still air and in a steady 5 m/s (0.2v) wind
//! across the line; on a 250 m orbit, counter-clockwise and clockwise, from
//! outside and inside. AOGL and LQR have no curvature feed-forward: on the
//! orbit they settle on the concentric circle where their command equals the
//! centripetal acceleration, and the tests compute that circle from the
//! laws' equations (independently of the simulation) and compare. NLGL's
//! reference point keeps the orbit itself an equilibrium (on the circle its
//! command is exactly V²/R). In a steady wind on the orbit the required
//! acceleration varies around the circle, so the error settles into a
//! periodic cycle; the tests pin its size.

use crosswind_core::guidance::{Aogl, Lqr, Nlgl};
use crosswind_core::{GuidanceLaw, Line, Orbit, OrbitDirection, Path, Vec2};
use crosswind_sim::{
    ConstantWind, InitialState, NoRecord, SimConfig, TimeSeries, TrialMetrics, TrialStatus, VehicleParams, simulate,
};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

const V: f64 = 25.0;
const R: f64 = 250.0;
const OFFSET_M: f64 = 20.0;

fn laws() -> Vec<Box<dyn GuidanceLaw>> {
    vec![Box::new(Aogl::default()), Box::new(Nlgl::default()), Box::new(Lqr::new(1.0, 1.0, 1.0).unwrap())]
}

fn fly(law: &mut dyn GuidanceLaw, path: &Path, wind: &mut ConstantWind, init: InitialState, t_s: f64) -> TrialMetrics {
    // A 10 m band: status Ok means "inside 10 m at least once".
    let cfg = SimConfig::new(0.01, t_s, 10.0).unwrap();
    let m = simulate(&cfg, VehicleParams::paper(), path, law, wind, init, &mut NoRecord);
    assert_eq!(m.status, TrialStatus::Ok, "{}: {m:?}", law.name());
    m
}

fn line() -> Path {
    Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap())
}

fn line_start(d0: f64) -> InitialState {
    InitialState { position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * d0, heading_rad: FRAC_PI_4 }
}

#[test]
fn capture_the_line_from_either_side_in_still_air_and_in_crosswind() {
    // Linearised on the line: AOGL/LQR d̈ + √3·ḋ + d = 0 (ζ = 0.87, ω_n = 1);
    // NLGL d̈ + 2(V/L1)·ḋ + 2(V/L1)²·d = 0 (ζ = 0.71, ω_n = 0.24 rad/s). The
    // wind (5 m/s towards 135°, straight across the line) is removed by the
    // ground-referenced ḋ and velocity: the line itself stays the equilibrium.
    // Measured after 120 s: AOGL and LQR below 4.1e-12 m, NLGL below 2.3e-7 m
    // (its slower loop); peaks 21.50 m (AOGL, LQR) and 25.43 m (NLGL) when
    // the wind pushes outwards during the first turn.
    for mut law in laws() {
        for wind in [ConstantWind::calm(), ConstantWind::towards(5.0, 3.0 * FRAC_PI_4)] {
            for d0 in [OFFSET_M, -OFFSET_M] {
                let mut w = wind;
                let m = fly(law.as_mut(), &line(), &mut w, line_start(d0), 120.0);
                let case = format!("{} d0 = {d0} m, wind {:?}", law.name(), wind.wind_mps);
                assert!(m.final_abs_error_m < 1e-6, "{case}: final |d| = {}", m.final_abs_error_m);
                // Inside the 10 m band for good within 15 s (measured ≤ 9.95 s),
                // never further out than the start plus what the wind adds.
                assert!(m.settle_time_s < 15.0, "{case}: {m:?}");
                assert!(m.peak_abs_error_m < OFFSET_M + 8.0, "{case}: {m:?}");
            }
        }
    }
}

/// Steady offset of a PD law u = −(k_d(d)·d) on a concentric circle (ḋ = 0),
/// for orbit direction `sign` (+1 CCW, −1 CW; d positive left): the command
/// must supply the centripetal acceleration sign·V²/ρ with ρ = R − sign·d.
/// Bisection on d between the orbit and 50 m outside.
fn pd_orbit_offset(k_d: impl Fn(f64) -> f64, sign: f64) -> f64 {
    let f = |d: f64| -k_d(d) * d - sign * V * V / (R - sign * d);
    // Outside is −sign·d > 0; f changes sign between d = 0 and d = −sign·50.
    let (mut a, mut b) = (0.0, -sign * 50.0);
    for _ in 0..200 {
        let mid = 0.5 * (a + b);
        if f(mid).signum() == f(a).signum() { a = mid } else { b = mid }
    }
    0.5 * (a + b)
}

fn orbit_runs(law: &mut dyn GuidanceLaw, wind: ConstantWind, t_s: f64) -> Vec<(OrbitDirection, f64, TimeSeries)> {
    let mut out = Vec::new();
    for dir in [OrbitDirection::CounterClockwise, OrbitDirection::Clockwise] {
        let path = Path::Orbit(Orbit::new(Vec2::ZERO, R, dir).unwrap());
        for r0 in [R + OFFSET_M, R - OFFSET_M] {
            let init = InitialState { position_m: Vec2::new(r0, 0.0), heading_rad: dir.sign() * FRAC_PI_2 };
            let cfg = SimConfig::new(0.01, t_s, 10.0).unwrap();
            let mut rec = TimeSeries::new(10);
            let mut w = wind;
            let m = simulate(&cfg, VehicleParams::paper(), &path, law, &mut w, init, &mut rec);
            assert_eq!(m.status, TrialStatus::Ok, "{} {dir:?} r0 = {r0}: {m:?}", law.name());
            out.push((dir, r0, rec));
        }
    }
    out
}

/// The signed cross-track error over the last `window_s` seconds.
fn tail(rec: &TimeSeries, window_s: f64) -> impl Iterator<Item = f64> + '_ {
    let end = rec.samples.last().map(|s| s.time_s).unwrap_or(0.0);
    rec.samples.iter().filter(move |s| s.time_s >= end - window_s).map(|s| s.cross_track_m)
}

#[test]
fn aogl_and_lqr_settle_on_the_predicted_circle_in_both_directions() {
    // AOGL: k_d = q1 = |d_b/(d_b − d)|^(1/2) (eq. 27, d signed, d_b = 4 m),
    // so the offset differs between directions: CCW settles outside at
    // d < 0 (weight below 1), CW at d > 0 (weight above 1). LQR with unit
    // weights: k_d = 1 and d² + R·|d| − V² = 0 (2.475 m outside).
    let aogl_k = |d: f64| (4.0 / (4.0 - d)).abs().sqrt();
    type Gain = Box<dyn Fn(f64) -> f64>;
    let cases: Vec<(Box<dyn GuidanceLaw>, Gain)> = vec![
        (Box::new(Aogl::default()), Box::new(aogl_k)),
        (Box::new(Lqr::new(1.0, 1.0, 1.0).unwrap()), Box::new(|_| 1.0)),
    ];
    let lqr_closed_form = 0.5 * (-R + (R * R + 4.0 * V * V).sqrt());
    assert!((pd_orbit_offset(|_| 1.0, 1.0) + lqr_closed_form).abs() < 1e-9);
    for (mut law, k_d) in cases {
        for (dir, r0, rec) in orbit_runs(law.as_mut(), ConstantWind::calm(), 120.0) {
            let predicted = pd_orbit_offset(&k_d, dir.sign());
            for d in tail(&rec, 10.0) {
                assert!((d - predicted).abs() < 1e-4, "{} {dir:?} r0 = {r0}: d = {d} m vs {predicted} m", law.name());
            }
        }
    }
}

#[test]
fn nlgl_converges_onto_the_orbit_in_both_directions() {
    // Flying the circle, the L1 point subtends η = asin(L1/2R) and the command
    // 2V²/L1·sin η = V²/R is exactly the centripetal acceleration.
    for (dir, r0, rec) in orbit_runs(&mut Nlgl::default(), ConstantWind::calm(), 180.0) {
        for d in tail(&rec, 10.0) {
            assert!(d.abs() < 1e-4, "{dir:?} r0 = {r0}: d = {d} m");
        }
    }
}

#[test]
fn orbit_error_in_a_steady_wind_settles_into_a_limit_cycle_of_the_recorded_size() {
    // 5 m/s (0.2v) wind towards +x: the ground speed, hence the centripetal
    // acceleration needed, varies between (V − w)²/R and (V + w)²/R around the
    // circle; no law here cancels it, so d oscillates once per lap. After
    // three laps the lap peaks repeat (a limit cycle, not a drift) and have
    // the sizes recorded when this test was written (sampled every 0.1 s):
    // AOGL 5.311 m counter-clockwise and 2.316 m clockwise (eq. 27's signed
    // weight is asymmetric: outside a CCW orbit d < 0 and the weight falls),
    // NLGL 0.865 m and LQR 3.541 m in both directions. Checked to 2 %.
    let lap_s = 2.0 * std::f64::consts::PI * R / V;
    let recorded = |law: &str, dir: OrbitDirection| match (law, dir) {
        ("aogl", OrbitDirection::CounterClockwise) => 5.311,
        ("aogl", OrbitDirection::Clockwise) => 2.316,
        ("nlgl", _) => 0.865,
        ("lqr", _) => 3.541,
        _ => unreachable!("{law}"),
    };
    for mut law in laws() {
        for (dir, r0, rec) in orbit_runs(law.as_mut(), ConstantWind::towards(5.0, 0.0), 5.0 * lap_s) {
            let end = rec.samples.last().unwrap().time_s;
            let case = format!("{} {dir:?} r0 = {r0}", law.name());
            let lap = |k: f64| {
                rec.samples
                    .iter()
                    .filter(move |s| s.time_s >= end - k * lap_s && s.time_s < end - (k - 1.0) * lap_s)
                    .fold(0.0f64, |a, s| a.max(s.cross_track_m.abs()))
            };
            let want = recorded(law.name(), dir);
            for k in [1.0, 2.0] {
                assert!((lap(k) / want - 1.0).abs() < 0.02, "{case}: lap -{k} peak {} m, recorded {want} m", lap(k));
            }
        }
    }
}
