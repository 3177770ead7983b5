//! Trial-steps per second of the structure-of-arrays lane groups
//! (`crosswind_sim::lanes`, issue 17 item 1) against today's lock-step
//! loop (`simulate_lanes`, four scalar chains interleaved), one thread.
//!
//! Run: `cargo bench -p crosswind-sim --bench lanes`. Each iteration flies
//! the same 32 trials of 60 s at dt = 0.01 s (6000 steps) on the paper's
//! line, wind U[0, 0.5v] towards any direction, up to 50 m off the line
//! with up to ±60° of heading error; divan's items are trial-steps. The
//! `*_rollturb_*` benches fly the same trials with turbulence-line's roll-lag
//! plant (τ_φ = 0.5 s, 35°) and Dryden turbulence (moderate / severe at
//! 100 m) on every trial: today's loop generates the turbulence as it flies,
//! once per law (as the campaign's scalar path does); the lanes read series
//! computed once outside the timed loop (as a campaign block computes them
//! once for all its lane laws). The `*_series_*` benches fly them with
//! wind-estimate-error's wind instead: the mean ramps from its speed to
//! 15–20 m/s over 15 s, an estimate error (scale 0.7–1.3, bias ±30°, lag
//! 0–5 s), light turbulence, the roll-lag plant; the lanes read each trial's
//! `WindSeries`, computed once outside the timed loop.
//! The `*_nav_*` benches fly the steady wind with navigation-noise-line's
//! errors (Gauss–Markov, σ_p up to 3 m, σ_v up to 0.5 m/s, τ up to 2 s,
//! every third trial white) on every trial: today's loop draws them as it
//! flies, the lanes read `error_series` computed once.

use crosswind_core::guidance::{Aogl, Carrot, L1, L1Preset, Lqr, Nlgl, Npfg, Plos, VectorField};
use crosswind_core::{GuidanceLaw, Line, Path, Vec2};
use crosswind_sim::lanes::{
    AoglLanes, CarrotLanes, Isa, L1Lanes, LaneLaw, LineTrial, LqrLanes, NlglLanes, NpfgLanes, PlosLanes,
    VectorFieldLanes, WindSeries, simulate_line_trials,
};
use crosswind_sim::noise::SplitMixGaussian;
use crosswind_sim::vehicle::RollDynamics;
use crosswind_sim::wind::{DrydenParams, DrydenTurbulence, MeanWind, Severity, TrialWind, WindEstimateError};
use crosswind_sim::{
    ConstantWind, InitialState, NavigationError, NavigationNoise, NavigationNoiseParams, SimConfig, TrialMetrics,
    VehicleParams, simulate_lanes, simulate_lanes_with_navigation,
};
use divan::black_box;
use divan::counter::ItemsCount;
use std::f64::consts::{FRAC_PI_4, TAU};

fn main() {
    divan::main();
}

const TRIALS: usize = 32;
const STEPS: usize = 6000;

/// A fixed pseudo-random set (a Weyl sequence; no RNG crate in sim).
fn trials() -> Vec<LineTrial<'static>> {
    let frac = |k: usize, a: f64| (k as f64 * a).fract();
    (0..TRIALS)
        .map(|k| LineTrial {
            initial: InitialState {
                position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * (100.0 * frac(k, 0.618_033_988_7) - 50.0),
                heading_rad: FRAC_PI_4 + (frac(k, 0.754_877_666_2) - 0.5) * 2.0 * 60f64.to_radians(),
            },
            wind_mps: ConstantWind::towards(12.5 * frac(k, 0.569_840_290_9), TAU * frac(k, 0.412_454_033_6)).wind_mps,
            gust: None,
            turbulence: None,
            wind_series: None,
            navigation: None,
        })
        .collect()
}

fn setup() -> (SimConfig, Line) {
    (SimConfig::new(0.01, 60.0, 4.0).unwrap(), Line::new(Vec2::ZERO, FRAC_PI_4).unwrap())
}

/// Today's path: groups of four through `simulate_lanes`.
fn today<L: GuidanceLaw + Clone>(law: &L, t: &[LineTrial]) -> f64 {
    let (cfg, line) = setup();
    let path = Path::Line(line);
    let mut sum = 0.0;
    for g in t.chunks(4) {
        let mut winds: [ConstantWind; 4] = std::array::from_fn(|i| ConstantWind { wind_mps: g[i].wind_mps });
        let inits: [InitialState; 4] = std::array::from_fn(|i| g[i].initial);
        let mut laws: [L; 4] = std::array::from_fn(|_| law.clone());
        let m: [TrialMetrics; 4] = simulate_lanes(&cfg, VehicleParams::paper(), &path, &mut laws, &mut winds, &inits);
        sum += m.iter().map(|x| x.peak_abs_error_m).sum::<f64>();
    }
    sum
}

fn soa<L: LaneLaw, const W: usize>(isa: Isa, law: &L, t: &[LineTrial]) -> f64 {
    let (cfg, line) = setup();
    let m = simulate_line_trials::<L, W>(isa, &cfg, VehicleParams::paper(), &line, law, t).unwrap();
    m.iter().map(|x| x.peak_abs_error_m).sum()
}

/// Today's path for `law`, as a bench.
fn bench_today<L: GuidanceLaw + Clone>(b: divan::Bencher, law: L) {
    let t = trials();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| today(black_box(&law), &t));
}

fn bench_soa<L: LaneLaw, const W: usize>(b: divan::Bencher, isa: Isa, law: L) {
    if !isa.available() {
        eprintln!("{} not available on this CPU: skipped", isa.name());
        return;
    }
    let t = trials();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| soa::<L, W>(isa, black_box(&law), &t));
}

/// One law's benches: today's path, and the lane groups at the widths
/// `[W, ...]` on each instruction set (skipped where the CPU lacks it).
macro_rules! law_benches {
    ($today:ident, $baseline:ident, $avx2:ident, $avx512:ident, [$($w:literal),*], $law:expr, $lanes:path) => {
        #[divan::bench]
        fn $today(b: divan::Bencher) {
            bench_today(b, $law);
        }
        #[divan::bench(consts = [$($w),*])]
        fn $baseline<const W: usize>(b: divan::Bencher) {
            bench_soa::<_, W>(b, Isa::Baseline, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx2<const W: usize>(b: divan::Bencher) {
            bench_soa::<_, W>(b, Isa::Avx2, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx512<const W: usize>(b: divan::Bencher) {
            bench_soa::<_, W>(b, Isa::Avx512, $lanes(&$law));
        }
    };
}

/// turbulence-line's vehicle: the paper's with the roll-lag plant.
fn rolling() -> VehicleParams {
    VehicleParams::paper()
        .with_roll(RollDynamics { time_constant_s: 0.5, bank_limit_rad: Some(35f64.to_radians()) })
        .unwrap()
}

/// Trial k's turbulence, moderate and severe in turn, along the mean wind.
fn dryden(k: usize, t: &LineTrial) -> DrydenTurbulence<SplitMixGaussian> {
    let (cfg, _) = setup();
    let severity = [Severity::Moderate, Severity::Severe][k % 2];
    let p = DrydenParams::low_altitude(100.0, severity.w20_mps(), 25.0);
    let (u, v) = (SplitMixGaussian::new(2 * k as u64), SplitMixGaussian::new(2 * k as u64 + 1));
    DrydenTurbulence::new(p, cfg.dt_s(), t.wind_mps.angle(), u, v).unwrap()
}

/// Today's path with roll lag and turbulence: groups of four, each wind
/// regenerating its turbulence as it flies.
fn today_rollturb<L: GuidanceLaw + Clone>(law: &L, t: &[LineTrial]) -> f64 {
    let (cfg, line) = setup();
    let path = Path::Line(line);
    let mut sum = 0.0;
    for (c, g) in t.chunks(4).enumerate() {
        let mut winds: [TrialWind<SplitMixGaussian>; 4] = std::array::from_fn(|i| {
            TrialWind::new(MeanWind::Steady(g[i].wind_mps), vec![], Some(dryden(4 * c + i, &g[i])), None)
        });
        let inits: [InitialState; 4] = std::array::from_fn(|i| g[i].initial);
        let mut laws: [L; 4] = std::array::from_fn(|_| law.clone());
        let m: [TrialMetrics; 4] = simulate_lanes(&cfg, rolling(), &path, &mut laws, &mut winds, &inits);
        sum += m.iter().map(|x| x.peak_abs_error_m).sum::<f64>();
    }
    sum
}

fn bench_today_rollturb<L: GuidanceLaw + Clone>(b: divan::Bencher, law: L) {
    let t = trials();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| today_rollturb(black_box(&law), &t));
}

fn bench_soa_rollturb<L: LaneLaw, const W: usize>(b: divan::Bencher, isa: Isa, law: L) {
    if !isa.available() {
        eprintln!("{} not available on this CPU: skipped", isa.name());
        return;
    }
    let (cfg, line) = setup();
    let base = trials();
    let series: Vec<Vec<Vec2>> =
        base.iter().enumerate().map(|(k, x)| dryden(k, x).velocity_series(cfg.dt_s(), cfg.steps())).collect();
    let t: Vec<LineTrial> = base.iter().zip(&series).map(|(x, s)| LineTrial { turbulence: Some(s), ..*x }).collect();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| {
        let m = simulate_line_trials::<L, W>(isa, &cfg, rolling(), &line, black_box(&law), &t).unwrap();
        m.iter().map(|x| x.peak_abs_error_m).sum::<f64>()
    });
}

/// One law's benches with the roll-lag plant and turbulence.
macro_rules! rollturb_benches {
    ($today:ident, $baseline:ident, $avx2:ident, $avx512:ident, [$($w:literal),*], $law:expr, $lanes:path) => {
        #[divan::bench]
        fn $today(b: divan::Bencher) {
            bench_today_rollturb(b, $law);
        }
        #[divan::bench(consts = [$($w),*])]
        fn $baseline<const W: usize>(b: divan::Bencher) {
            bench_soa_rollturb::<_, W>(b, Isa::Baseline, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx2<const W: usize>(b: divan::Bencher) {
            bench_soa_rollturb::<_, W>(b, Isa::Avx2, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx512<const W: usize>(b: divan::Bencher) {
            bench_soa_rollturb::<_, W>(b, Isa::Avx512, $lanes(&$law));
        }
    };
}

/// Trial k's wind-estimate-error wind: the mean ramps from the trial's
/// wind to 15–20 m/s over 15 s from 20–50 s on, an estimate error, light
/// turbulence along the mean.
fn series_wind(k: usize, t: &LineTrial) -> TrialWind<SplitMixGaussian> {
    let (cfg, _) = setup();
    let frac = |a: f64| (k as f64 * a).fract();
    let mean = MeanWind::Ramp {
        direction: t.wind_mps.try_normalize().unwrap_or(Vec2::new(1.0, 0.0)),
        from_mps: t.wind_mps.norm(),
        to_mps: 15.0 + 5.0 * frac(0.381_966_011_2),
        start_s: 20.0 + 30.0 * frac(0.236_067_977_5),
        duration_s: 15.0,
    };
    let estimate = WindEstimateError::new(
        0.7 + 0.6 * frac(0.145_898_033_7),
        (60.0 * frac(0.090_169_943_7) - 30.0).to_radians(),
        5.0 * frac(0.055_728_090_0),
        cfg.dt_s(),
    );
    let p = DrydenParams::low_altitude(100.0, Severity::Light.w20_mps(), 25.0);
    let (u, v) = (SplitMixGaussian::new(2 * k as u64), SplitMixGaussian::new(2 * k as u64 + 1));
    let turbulence = DrydenTurbulence::new(p, cfg.dt_s(), mean.initial_direction_rad(), u, v).unwrap();
    TrialWind::new(mean, vec![], Some(turbulence), Some(estimate))
}

/// Today's path with wind-estimate-error's wind: groups of four, each wind
/// computed as it flies.
fn today_series<L: GuidanceLaw + Clone>(law: &L, t: &[LineTrial]) -> f64 {
    let (cfg, line) = setup();
    let path = Path::Line(line);
    let mut sum = 0.0;
    for (c, g) in t.chunks(4).enumerate() {
        let mut winds: [TrialWind<SplitMixGaussian>; 4] = std::array::from_fn(|i| series_wind(4 * c + i, &g[i]));
        let inits: [InitialState; 4] = std::array::from_fn(|i| g[i].initial);
        let mut laws: [L; 4] = std::array::from_fn(|_| law.clone());
        let m: [TrialMetrics; 4] = simulate_lanes(&cfg, rolling(), &path, &mut laws, &mut winds, &inits);
        sum += m.iter().map(|x| x.peak_abs_error_m).sum::<f64>();
    }
    sum
}

fn bench_today_series<L: GuidanceLaw + Clone>(b: divan::Bencher, law: L) {
    let t = trials();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| today_series(black_box(&law), &t));
}

fn bench_soa_series<L: LaneLaw, const W: usize>(b: divan::Bencher, isa: Isa, law: L) {
    if !isa.available() {
        eprintln!("{} not available on this CPU: skipped", isa.name());
        return;
    }
    let (cfg, line) = setup();
    let base = trials();
    let series: Vec<WindSeries> =
        base.iter().enumerate().map(|(k, x)| WindSeries::new(&mut series_wind(k, x), &cfg)).collect();
    let t: Vec<LineTrial> = base.iter().zip(&series).map(|(x, s)| LineTrial { wind_series: Some(s), ..*x }).collect();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| {
        let m = simulate_line_trials::<L, W>(isa, &cfg, rolling(), &line, black_box(&law), &t).unwrap();
        m.iter().map(|x| x.peak_abs_error_m).sum::<f64>()
    });
}

/// One law's benches with wind-estimate-error's wind (a `WindSeries` in the lanes).
macro_rules! series_benches {
    ($today:ident, $baseline:ident, $avx2:ident, $avx512:ident, [$($w:literal),*], $law:expr, $lanes:path) => {
        #[divan::bench]
        fn $today(b: divan::Bencher) {
            bench_today_series(b, $law);
        }
        #[divan::bench(consts = [$($w),*])]
        fn $baseline<const W: usize>(b: divan::Bencher) {
            bench_soa_series::<_, W>(b, Isa::Baseline, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx2<const W: usize>(b: divan::Bencher) {
            bench_soa_series::<_, W>(b, Isa::Avx2, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx512<const W: usize>(b: divan::Bencher) {
            bench_soa_series::<_, W>(b, Isa::Avx512, $lanes(&$law));
        }
    };
}

/// ECC 2013 Table I's line setting (q22 = 5).
fn lqr() -> Lqr {
    Lqr::new(1.0, 5.0, 1.0).unwrap()
}

law_benches!(
    aogl_today_lanes4,
    aogl_soa_baseline,
    aogl_soa_avx2,
    aogl_soa_avx512,
    [4, 8, 16, 32],
    Aogl::default(),
    AoglLanes::new
);
law_benches!(
    nlgl_today_lanes4,
    nlgl_soa_baseline,
    nlgl_soa_avx2,
    nlgl_soa_avx512,
    [4, 8, 16, 32],
    Nlgl::default(),
    NlglLanes::new
);
law_benches!(lqr_today_lanes4, lqr_soa_baseline, lqr_soa_avx2, lqr_soa_avx512, [8, 16], lqr(), LqrLanes::new);
// The laws that steer an angle (vmath atan/atan2 and the exact wrap in the
// lane loop), at their defaults.
law_benches!(
    vector_field_today_lanes4,
    vector_field_soa_baseline,
    vector_field_soa_avx2,
    vector_field_soa_avx512,
    [8, 16],
    VectorField::default(),
    VectorFieldLanes::new
);
law_benches!(
    carrot_today_lanes4,
    carrot_soa_baseline,
    carrot_soa_avx2,
    carrot_soa_avx512,
    [8, 16],
    Carrot::default(),
    CarrotLanes::new
);
law_benches!(
    plos_today_lanes4,
    plos_soa_baseline,
    plos_soa_avx2,
    plos_soa_avx512,
    [8, 16],
    Plos::default(),
    PlosLanes::new
);
// NPFG at PX4's defaults (vmath sin_cos and hypot in the lane loop, every
// branch of the wind triangle selected).
law_benches!(
    npfg_today_lanes4,
    npfg_soa_baseline,
    npfg_soa_avx2,
    npfg_soa_avx512,
    [8, 16],
    Npfg::default(),
    NpfgLanes::new
);
// L1 (vmath atan2, asin and sin), both presets: ArduPilot carries its
// cross-track integrator per lane (`LaneLaw::State`).
law_benches!(
    l1_px4_today_lanes4,
    l1_px4_soa_baseline,
    l1_px4_soa_avx2,
    l1_px4_soa_avx512,
    [8, 16],
    L1::from_preset(L1Preset::Px4),
    L1Lanes::new
);
law_benches!(
    l1_ardupilot_today_lanes4,
    l1_ardupilot_soa_baseline,
    l1_ardupilot_soa_avx2,
    l1_ardupilot_soa_avx512,
    [8, 16],
    L1::from_preset(L1Preset::Ardupilot),
    L1Lanes::new
);
// turbulence-line's vehicle and wind (roll lag, Dryden turbulence).
rollturb_benches!(
    aogl_rollturb_today_lanes4,
    aogl_rollturb_soa_baseline,
    aogl_rollturb_soa_avx2,
    aogl_rollturb_soa_avx512,
    [8, 16],
    Aogl::default(),
    AoglLanes::new
);
rollturb_benches!(
    nlgl_rollturb_today_lanes4,
    nlgl_rollturb_soa_baseline,
    nlgl_rollturb_soa_avx2,
    nlgl_rollturb_soa_avx512,
    [8, 16],
    Nlgl::default(),
    NlglLanes::new
);
// wind-estimate-error's wind (ramp, estimate error, light turbulence, roll lag).
series_benches!(
    npfg_series_today_lanes4,
    npfg_series_soa_baseline,
    npfg_series_soa_avx2,
    npfg_series_soa_avx512,
    [8, 16],
    Npfg::default(),
    NpfgLanes::new
);
series_benches!(
    aogl_series_today_lanes4,
    aogl_series_soa_baseline,
    aogl_series_soa_avx2,
    aogl_series_soa_avx512,
    [8, 16],
    Aogl::default(),
    AoglLanes::new
);

/// Trial k's navigation errors (navigation-noise-line's ranges, a Weyl sequence).
fn nav(k: usize) -> NavigationNoise<SplitMixGaussian> {
    let (cfg, _) = setup();
    let frac = |a: f64| (k as f64 * a).fract();
    let p = NavigationNoiseParams {
        position_sigma_m: 3.0 * frac(0.323_606_797_7),
        velocity_sigma_mps: 0.5 * frac(0.543_689_012_7),
        correlation_time_s: if k.is_multiple_of(3) { 0.0 } else { 2.0 * frac(0.271_828_182_8) },
    };
    let (a, b) = (SplitMixGaussian::new(2 * k as u64 + 50), SplitMixGaussian::new(2 * k as u64 + 51));
    NavigationNoise::new(p, cfg.dt_s(), a, b).unwrap()
}

/// Today's path with navigation errors: groups of four, each model drawing
/// its errors as the trial flies.
fn today_nav<L: GuidanceLaw + Clone>(law: &L, t: &[LineTrial]) -> f64 {
    let (cfg, line) = setup();
    let path = Path::Line(line);
    let mut sum = 0.0;
    for (c, g) in t.chunks(4).enumerate() {
        let mut winds: [ConstantWind; 4] = std::array::from_fn(|i| ConstantWind { wind_mps: g[i].wind_mps });
        let mut navs: [NavigationNoise<SplitMixGaussian>; 4] = std::array::from_fn(|i| nav(4 * c + i));
        let inits: [InitialState; 4] = std::array::from_fn(|i| g[i].initial);
        let mut laws: [L; 4] = std::array::from_fn(|_| law.clone());
        let m: [TrialMetrics; 4] = simulate_lanes_with_navigation(
            &cfg,
            VehicleParams::paper(),
            &path,
            &mut laws,
            &mut winds,
            &mut navs,
            &inits,
        );
        sum += m.iter().map(|x| x.peak_abs_error_m).sum::<f64>();
    }
    sum
}

fn bench_today_nav<L: GuidanceLaw + Clone>(b: divan::Bencher, law: L) {
    let t = trials();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| today_nav(black_box(&law), &t));
}

fn bench_soa_nav<L: LaneLaw, const W: usize>(b: divan::Bencher, isa: Isa, law: L) {
    if !isa.available() {
        eprintln!("{} not available on this CPU: skipped", isa.name());
        return;
    }
    let (cfg, line) = setup();
    let base = trials();
    let series: Vec<Vec<NavigationError>> = (0..base.len()).map(|k| nav(k).error_series(cfg.steps())).collect();
    let t: Vec<LineTrial> = base.iter().zip(&series).map(|(x, s)| LineTrial { navigation: Some(s), ..*x }).collect();
    b.counter(ItemsCount::new(TRIALS * STEPS)).bench_local(|| {
        let m = simulate_line_trials::<L, W>(isa, &cfg, VehicleParams::paper(), &line, black_box(&law), &t).unwrap();
        m.iter().map(|x| x.peak_abs_error_m).sum::<f64>()
    });
}

/// One law's benches with navigation errors.
macro_rules! nav_benches {
    ($today:ident, $baseline:ident, $avx2:ident, $avx512:ident, [$($w:literal),*], $law:expr, $lanes:path) => {
        #[divan::bench]
        fn $today(b: divan::Bencher) {
            bench_today_nav(b, $law);
        }
        #[divan::bench(consts = [$($w),*])]
        fn $baseline<const W: usize>(b: divan::Bencher) {
            bench_soa_nav::<_, W>(b, Isa::Baseline, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx2<const W: usize>(b: divan::Bencher) {
            bench_soa_nav::<_, W>(b, Isa::Avx2, $lanes(&$law));
        }
        #[divan::bench(consts = [$($w),*])]
        fn $avx512<const W: usize>(b: divan::Bencher) {
            bench_soa_nav::<_, W>(b, Isa::Avx512, $lanes(&$law));
        }
    };
}

// navigation-noise-line's errors (the law reads the measured frame).
nav_benches!(
    aogl_nav_today_lanes4,
    aogl_nav_soa_baseline,
    aogl_nav_soa_avx2,
    aogl_nav_soa_avx512,
    [8, 16],
    Aogl::default(),
    AoglLanes::new
);
nav_benches!(
    lqr_nav_today_lanes4,
    lqr_nav_soa_baseline,
    lqr_nav_soa_avx2,
    lqr_nav_soa_avx512,
    [8, 16],
    lqr(),
    LqrLanes::new
);
