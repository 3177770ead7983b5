//! Closed-loop convergence of the ECC 2013 survey laws (carrot chasing, PLOS,
//! Beard & McLain vector field) with their default parameters, on the seed
//! paper's vehicle (25 m/s, u_max = 8.33 m/s²) in still air.
//!
//! Each law starts 20 m off the path, heading along the local path tangent,
//! on a line (from either side) and on a 250 m orbit flown counter-clockwise
//! and clockwise (from outside and inside). Lines must be captured to
//! sub-millimetre residuals. On orbits, carrot and PLOS have no curvature
//! feed-forward and settle on a concentric circle whose offset follows from
//! their equations; the tests compute that offset independently and compare
//! it with the simulation. The vector field has an orbit feed-forward and
//! settles on the orbit.

use crosswind_core::guidance::{Carrot, Plos, VectorField, carrot, plos};
use crosswind_core::{GuidanceLaw, Line, Orbit, OrbitDirection, Path, Vec2};
use crosswind_sim::{
    ConstantWind, InitialState, NoRecord, SimConfig, TrialMetrics, TrialStatus, VehicleParams, simulate,
};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

const V: f64 = 25.0;
const R: f64 = 250.0;
const OFFSET_M: f64 = 20.0;

fn run<L: GuidanceLaw>(law: &mut L, path: &Path, init: InitialState, duration_s: f64) -> TrialMetrics {
    // A 10 m band: status Ok then means "inside 10 m at least once", which
    // every law's steady state (carrot's 6.7 m orbit offset included) satisfies.
    let cfg = SimConfig::new(0.01, duration_s, 10.0).unwrap();
    let m = simulate(&cfg, VehicleParams::paper(), path, law, &mut ConstantWind::calm(), init, &mut NoRecord);
    assert_eq!(m.status, TrialStatus::Ok, "{m:?}");
    // Every capture is monotone enough never to exceed the initial offset.
    assert!(m.peak_abs_error_m <= OFFSET_M + 1e-6, "{m:?}");
    m
}

/// The line y = x travelled north-east, from 20 m left and 20 m right, for `duration_s`.
fn line_residuals<L: GuidanceLaw>(make: impl Fn() -> L, duration_s: f64) -> [f64; 2] {
    let path = Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap());
    let n = Vec2::from_angle(3.0 * FRAC_PI_4);
    [OFFSET_M, -OFFSET_M].map(|d0| {
        let init = InitialState { position_m: n * d0, heading_rad: FRAC_PI_4 };
        run(&mut make(), &path, init, duration_s).final_abs_error_m
    })
}

/// The 250 m orbit about the origin, CCW and CW, from 20 m outside and inside,
/// heading tangent in the sense of travel: (direction, start radius, |d| at the end).
fn orbit_residuals<L: GuidanceLaw>(make: impl Fn() -> L, duration_s: f64) -> Vec<(OrbitDirection, f64, f64)> {
    let mut out = Vec::new();
    for dir in [OrbitDirection::CounterClockwise, OrbitDirection::Clockwise] {
        let path = Path::Orbit(Orbit::new(Vec2::ZERO, R, dir).unwrap());
        for r0 in [R + OFFSET_M, R - OFFSET_M] {
            let init = InitialState { position_m: Vec2::new(r0, 0.0), heading_rad: dir.sign() * FRAC_PI_2 };
            out.push((dir, r0, run(&mut make(), &path, init, duration_s).final_abs_error_m));
        }
    }
    out
}

#[test]
fn carrot_captures_the_line_from_either_side() {
    // Linearised: d̈ + κ·ḋ + (κ·V/δ)·d = 0, ω_n = 0.32 rad/s, ζ = 0.65.
    // Measured at 60 s: 3.18e-6 m from both sides.
    for r in line_residuals(Carrot::default, 60.0) {
        assert!(r < 1e-5, "residual {r} m");
    }
}

#[test]
fn carrot_settles_on_the_predicted_circle_in_both_directions() {
    // Steady state on a concentric circle of radius r: the VTP is λ ahead on
    // the orbit, the pursuit angle is e = atan2(r − R·cos λ, R·sin λ), and
    // u = V·κ·e must equal V²/r. Solve by bisection on r ∈ [R, R + 50].
    let (kappa, lambda) = (carrot::DEFAULT_KAPPA_PER_S, carrot::DEFAULT_LAMBDA_RAD);
    let f = |r: f64| V * kappa * (r - R * lambda.cos()).atan2(R * lambda.sin()) - V * V / r;
    let (mut lo, mut hi) = (R, R + 50.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { hi = mid } else { lo = mid }
    }
    let predicted = 0.5 * (lo + hi) - R; // 6.7425 m outside
    assert!((predicted - 6.7425).abs() < 1e-3, "{predicted}");
    // Measured: 6.742489 m for all four starts after 180 s.
    for (dir, r0, r) in orbit_residuals(Carrot::default, 180.0) {
        assert!((r - predicted).abs() < 1e-3, "{dir:?} from r0 = {r0}: {r} m vs {predicted} m");
    }
}

#[test]
fn plos_captures_the_line_from_either_side() {
    // Linearised: the heading settles at θ_d − k2·d/k1 within ~1/k1 s, so
    // ḋ ≈ −V·(k2/k1 + 1/L_p)·d = −0.3·d. Measured at 60 s: 3.17e-7 m.
    for r in line_residuals(Plos::default, 60.0) {
        assert!(r < 3e-6, "residual {r} m");
    }
}

#[test]
fn plos_settles_on_the_predicted_circle_in_both_directions() {
    // No feed-forward: on a concentric circle of radius r the heading equals
    // the tangent at the bearing, so k2·(r − R) = V/r,
    // r = (R + √(R² + 4V/k2))/2 (0.996 m outside at k2 = 0.1). The offset
    // decays with time constant k1/(V·k2) = 40 s, hence the long run.
    let k2 = plos::DEFAULT_ORBIT_K2_PER_M_S;
    let predicted = 0.5 * (R + (R * R + 4.0 * V / k2).sqrt()) - R;
    assert!((predicted - 0.996).abs() < 1e-3, "{predicted}");
    // Measured after 600 s: 0.996037 m (outside starts), 0.996026 m (inside
    // starts), against the predicted 0.996031 m.
    for (dir, r0, r) in orbit_residuals(Plos::default, 600.0) {
        assert!((r - predicted).abs() < 1e-3, "{dir:?} from r0 = {r0}: {r} m vs {predicted} m");
    }
}

#[test]
fn vector_field_captures_the_line_from_either_side() {
    // Linearised: d̈ + k_χ·ḋ + k_χ·V·χ_∞·(2/π)·k_path·d = 0, ω_n = 0.91 rad/s,
    // ζ = 0.55. Measured at 60 s: 5.2e-12 m.
    for r in line_residuals(VectorField::default, 60.0) {
        assert!(r < 1e-9, "residual {r} m");
    }
}

#[test]
fn vector_field_converges_onto_the_orbit_in_both_directions() {
    // With the feed-forward s·V²/ρ the orbit itself is the equilibrium.
    // Measured after 180 s: below 1e-13 m from all four starts.
    for (dir, r0, r) in orbit_residuals(VectorField::default, 180.0) {
        assert!(r < 1e-9, "{dir:?} from r0 = {r0}: {r} m");
    }
}
