//! Cost of the requirement monitors per sample, beside a plain step (divan).
//!
//! Run: `cargo bench -p crosswind-sim --bench requirements`. Each iteration
//! is one 60 s trial at dt = 0.01 s (6000 steps): `step_aogl` flies it (the
//! step bench's AOGL case), the `monitor_*` benches push the 6001 samples
//! of a recorded trial through 1, 3 or 4 requirements (a monitor built once,
//! reset per trial, as a campaign would), and `step_aogl_*` fly the trial
//! with the monitors fed from the loop (`Monitored`). The budget:
//! the three typical requirements cost at most 15 % of the step time.

use crosswind_core::guidance::Aogl;
use crosswind_core::{Line, Path, Vec2};
use crosswind_sim::requirement::{Monitor, Monitored, SignalSample, parse};
use crosswind_sim::{ConstantWind, InitialState, NoRecord, Sample, SimConfig, VehicleParams, simulate};
use divan::counter::ItemsCount;
use std::f64::consts::FRAC_PI_4;

fn main() {
    divan::main();
}

const STEPS: usize = 6000;
const DT: f64 = 0.01;

const HOLD: &str = "always[10, end] (abs(d) <= 4)";
const RECOVER: &str = "always (gust > 0.5 -> eventually[0, 15] always[0, 5] (abs(d) <= band))";
const SATURATION: &str = "always (eventually[0, 2] (abs(u_applied) < u_max))";
const CAPTURE: &str = "eventually[0, 20] always (abs(d) <= band)";

#[divan::bench]
fn step_aogl(b: divan::Bencher) {
    let cfg = SimConfig::new(DT, 60.0, 4.0).unwrap();
    let path = Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap());
    let init = InitialState { position_m: Vec2::new(0.0, 2.0), heading_rad: FRAC_PI_4 + 0.1 };
    b.counter(ItemsCount::new(STEPS)).bench(|| {
        let mut wind = ConstantWind::towards(7.5, 2.0);
        let mut law = divan::black_box(Aogl::default());
        simulate(&cfg, VehicleParams::paper(), &path, &mut law, &mut wind, init, &mut NoRecord).peak_abs_error_m
    });
}

/// What a step's sample gives the monitors here (the fields `Sample` does
/// not carry are constants).
fn convert(s: &Sample) -> SignalSample {
    SignalSample {
        t: s.time_s,
        d: s.cross_track_m,
        d_dot: s.cross_track_rate_mps,
        u: s.command_mps2,
        u_applied: s.command_mps2,
        u_max: 4.0,
        wind_speed_mps: s.wind_mps.norm(),
        band: 4.0,
        ..Default::default()
    }
}

fn bench_step_with(b: divan::Bencher, specs: &[&str]) {
    let cfg = SimConfig::new(DT, 60.0, 4.0).unwrap();
    let path = Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).unwrap());
    let init = InitialState { position_m: Vec2::new(0.0, 2.0), heading_rad: FRAC_PI_4 + 0.1 };
    let mut monitors: Vec<Monitor> =
        specs.iter().map(|spec| Monitor::new(&parse(spec).unwrap(), DT, STEPS + 1).unwrap()).collect();
    b.counter(ItemsCount::new(STEPS)).bench_local(|| {
        for m in monitors.iter_mut() {
            m.reset();
        }
        let mut wind = ConstantWind::towards(7.5, 2.0);
        let mut law = divan::black_box(Aogl::default());
        let mut obs = Monitored::new(&mut monitors, NoRecord, convert, DT);
        let peak = simulate(&cfg, VehicleParams::paper(), &path, &mut law, &mut wind, init, &mut obs).peak_abs_error_m;
        drop(obs);
        peak + monitors.iter_mut().map(|m| m.finish().unwrap_or(0.0)).sum::<f64>()
    });
}

/// The step with the hold requirement fed from the loop.
#[divan::bench]
fn step_aogl_hold(b: divan::Bencher) {
    bench_step_with(b, &[HOLD]);
}

/// The step with hold, recover and saturation fed from the loop.
#[divan::bench]
fn step_aogl_three(b: divan::Bencher) {
    bench_step_with(b, &[HOLD, RECOVER, SATURATION]);
}

/// The step with four requirements fed from the loop.
#[divan::bench]
fn step_aogl_four(b: divan::Bencher) {
    bench_step_with(b, &[HOLD, RECOVER, SATURATION, CAPTURE]);
}

/// A trial's samples: a decaying oscillation, gusts every 17 s, a command
/// that saturates now and then.
fn samples() -> Vec<SignalSample> {
    (0..=STEPS)
        .map(|k| {
            let t = k as f64 * DT;
            let u = 9.0 * (1.3 * t).cos();
            SignalSample {
                t,
                d: 6.0 * (0.7 * t).sin() * (-0.05 * t).exp(),
                d_dot: 4.2 * (0.7 * t).cos() * (-0.05 * t).exp(),
                u,
                u_applied: u.clamp(-7.0, 7.0),
                u_max: 7.0,
                gust: if (t % 17.0) < 3.0 { 4.0 } else { 0.0 },
                band: 4.0,
                ..Default::default()
            }
        })
        .collect()
}

/// Samples in the table the monitor benches cycle through: small enough to
/// stay in the first-level cache, as a sample made in the step loop is (a
/// whole recorded trial, 6001 × 96 bytes, would measure memory bandwidth).
const TABLE: usize = 97;

fn bench_monitors(b: divan::Bencher, specs: &[&str]) {
    let all = samples();
    let table: Vec<SignalSample> = all[..TABLE].to_vec();
    let mut monitors: Vec<Monitor> =
        specs.iter().map(|spec| Monitor::new(&parse(spec).unwrap(), DT, all.len()).unwrap()).collect();
    b.counter(ItemsCount::new(STEPS)).bench_local(|| {
        for m in monitors.iter_mut() {
            m.reset();
        }
        for k in 0..all.len() {
            let mut x = table[k % TABLE];
            x.t = k as f64 * DT;
            let x = divan::black_box(&x);
            for m in monitors.iter_mut() {
                m.push(x);
            }
        }
        monitors.iter_mut().map(|m| m.finish().unwrap_or(0.0)).sum::<f64>()
    });
}

/// The loop of the monitor benches with no monitor: their baseline.
#[divan::bench]
fn monitor_none(b: divan::Bencher) {
    bench_monitors(b, &[]);
}

#[divan::bench]
fn monitor_hold(b: divan::Bencher) {
    bench_monitors(b, &[HOLD]);
}

#[divan::bench]
fn monitor_recover(b: divan::Bencher) {
    bench_monitors(b, &[RECOVER]);
}

#[divan::bench]
fn monitor_saturation(b: divan::Bencher) {
    bench_monitors(b, &[SATURATION]);
}

/// hold, recover, saturation: the three typical requirements.
#[divan::bench]
fn monitor_three(b: divan::Bencher) {
    bench_monitors(b, &[HOLD, RECOVER, SATURATION]);
}

/// The three and a capture requirement.
#[divan::bench]
fn monitor_four(b: divan::Bencher) {
    bench_monitors(b, &[HOLD, RECOVER, SATURATION, CAPTURE]);
}
