//! Per-step cost of the simulation loop, per law (divan).
//!
//! Run: `cargo bench -p crosswind-sim --bench step`. Each iteration is one
//! 60 s trial at dt = 0.01 s (6000 steps) on the paper's line in 0.3v
//! crosswind plus a heading error; divan reports the time per trial and the
//! steps per second.

use crosswind_core::guidance::{Aogl, Carrot, L1, L1Preset, Lqr, Nlgl, Npfg, Plos, VectorField};
use crosswind_core::{GuidanceLaw, Line, Path, Vec2};
use crosswind_sim::noise::SplitMixGaussian;
use crosswind_sim::{
    ConstantWind, InitialState, NavigationNoise, NavigationNoiseParams, NoRecord, SimConfig, VehicleParams, simulate,
    simulate_lanes, simulate_with_navigation,
};
use divan::counter::ItemsCount;
use std::f64::consts::FRAC_PI_4;

fn main() {
    divan::main();
}

const STEPS: usize = 6000;

fn run<L: GuidanceLaw>(law: &mut L) -> f64 {
    let cfg = SimConfig::new(0.01, 60.0, 4.0).unwrap();
    let path = Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap());
    let mut wind = ConstantWind::towards(7.5, 2.0);
    let init = InitialState { position_m: Vec2::new(0.0, 2.0), heading_rad: FRAC_PI_4 + 0.1 };
    simulate(&cfg, VehicleParams::paper(), &path, law, &mut wind, init, &mut NoRecord).peak_abs_error_m
}

/// Every law with its default parameters (L1: the PX4 preset).
#[divan::bench(types = [Aogl, Nlgl, Carrot, Plos, VectorField, L1, Npfg])]
fn law<L: GuidanceLaw + Default>(b: divan::Bencher) {
    b.counter(ItemsCount::new(STEPS)).bench(|| run(divan::black_box(&mut L::default())));
}

/// LQR has no default weights: q11 = 1, q22 = 5, r = 1 here.
#[divan::bench]
fn lqr(b: divan::Bencher) {
    let law = Lqr::new(1.0, 5.0, 1.0).unwrap();
    b.counter(ItemsCount::new(STEPS)).bench(|| run(divan::black_box(&mut law.clone())));
}

#[divan::bench]
fn l1_ardupilot(b: divan::Bencher) {
    b.counter(ItemsCount::new(STEPS)).bench(|| run(divan::black_box(&mut L1::from_preset(L1Preset::Ardupilot))));
}

fn run_lanes<L: GuidanceLaw + Clone, const N: usize>(law: &L) -> f64 {
    let cfg = SimConfig::new(0.01, 60.0, 4.0).unwrap();
    let path = Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap());
    let mut winds: [ConstantWind; N] = std::array::from_fn(|i| ConstantWind::towards(7.5, 2.0 + 0.1 * i as f64));
    let inits: [InitialState; N] = std::array::from_fn(|i| InitialState {
        position_m: Vec2::new(0.0, 2.0 + i as f64),
        heading_rad: FRAC_PI_4 + 0.1,
    });
    let mut laws: [L; N] = std::array::from_fn(|_| law.clone());
    let m = simulate_lanes(&cfg, VehicleParams::paper(), &path, &mut laws, &mut winds, &inits);
    m.iter().map(|x| x.peak_abs_error_m).sum()
}

/// Four trials in lock-step (what the campaign runner does).
#[divan::bench(consts = [2, 4])]
fn aogl_lanes<const N: usize>(b: divan::Bencher) {
    b.counter(ItemsCount::new(STEPS * N)).bench(|| run_lanes::<_, N>(divan::black_box(&Aogl::default())));
}

#[divan::bench(consts = [2, 4])]
fn nlgl_lanes<const N: usize>(b: divan::Bencher) {
    b.counter(ItemsCount::new(STEPS * N)).bench(|| run_lanes::<_, N>(divan::black_box(&Nlgl::default())));
}

/// NLGL reading a noisy navigation solution (σ_p 2 m, σ_v 0.3 m/s, τ 1 s):
/// what the noise costs per step (four normal draws and a second `locate`).
#[divan::bench]
fn nlgl_navigation_noise(b: divan::Bencher) {
    let cfg = SimConfig::new(0.01, 60.0, 4.0).unwrap();
    let path = Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap());
    let init = InitialState { position_m: Vec2::new(0.0, 2.0), heading_rad: FRAC_PI_4 + 0.1 };
    let params = NavigationNoiseParams { position_sigma_m: 2.0, velocity_sigma_mps: 0.3, correlation_time_s: 1.0 };
    let mut nav = NavigationNoise::new(params, 0.01, SplitMixGaussian::new(1), SplitMixGaussian::new(2)).unwrap();
    b.counter(ItemsCount::new(STEPS)).bench_local(|| {
        let mut wind = ConstantWind::towards(7.5, 2.0);
        let mut law = divan::black_box(Nlgl::default());
        simulate_with_navigation(
            &cfg,
            VehicleParams::paper(),
            &path,
            &mut law,
            &mut wind,
            &mut nav,
            init,
            &mut NoRecord,
        )
        .peak_abs_error_m
    });
}
