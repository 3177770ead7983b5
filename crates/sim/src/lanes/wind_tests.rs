//! The lanes with a `WindSeries` (a ramped or re-drawn mean, several gusts,
//! an estimate error, turbulence) give the scalar loop's bits on the
//! scalar loop's own `TrialWind`.

use super::test_support::{Recorder, Uniform, assert_lanes_give, bits};
use super::*;
use crate::metrics::TrialStatus;
use crate::noise::SplitMixGaussian;
use crate::record::{NoRecord, Observer};
use crate::simulate::simulate;
use crate::vehicle::RollDynamics;
use crate::wind::{
    DrydenParams, DrydenTurbulence, GustShape, MeanWind, Severity, TrialWind, WindEstimateError, WindModel,
};
use crosswind_core::guidance::{Aogl, Carrot, L1, L1Preset, Nlgl, Npfg};
use crosswind_core::{GuidanceLaw, Path};
use std::f64::consts::{FRAC_PI_4, TAU};

type Wind = TrialWind<SplitMixGaussian>;

fn line() -> Line {
    Line::new(Vec2::ZERO, FRAC_PI_4).unwrap()
}

fn config() -> SimConfig {
    SimConfig::new(0.01, 60.0, 4.0).unwrap()
}

/// turbulence-line's and wind-estimate-error's roll plant (τ_φ = 0.5 s, 35°).
fn rolling() -> VehicleParams {
    VehicleParams::paper()
        .with_roll(RollDynamics { time_constant_s: 0.5, bank_limit_rad: Some(35f64.to_radians()) })
        .unwrap()
}

/// One trial: its initial state and its full wind.
#[derive(Clone)]
struct Trial {
    initial: InitialState,
    wind: Wind,
}

/// Trial `k` of a set that goes through every kind the fast path refuses:
/// the mean steady, ramped (PX4 PR #21764 style, some steps of zero
/// duration) or re-drawn (ECC 2013) by k mod 3; 0 to 3 gusts (pulse and
/// ramp-hold, overlapping) by ⌊k/3⌋ mod 4; no estimate error, one without
/// lag, or one with a lag of up to 5 s by ⌊k/12⌋ mod 3 (wind-estimate-error's
/// ranges); Dryden turbulence (light to severe) where `turbulent`.
fn trial(k: usize, u: &mut Uniform, cfg: &SimConfig, turbulent: bool) -> Trial {
    let speed = u.range(0.0, 10.0);
    let direction = Vec2::from_angle(TAU * u.next());
    let mean = match k % 3 {
        0 => MeanWind::Steady(direction * speed),
        1 => MeanWind::Ramp {
            direction,
            from_mps: speed,
            to_mps: u.range(10.0, 20.0),
            start_s: u.range(2.0, 40.0),
            duration_s: if k.is_multiple_of(7) { 0.0 } else { u.range(1.0, 15.0) },
        },
        _ => MeanWind::Redraw {
            period_s: u.range(3.0, 20.0),
            segments: (0..25).map(|_| Vec2::from_polar(u.range(0.0, 14.0), TAU * u.next())).collect(),
        },
    };
    let gusts = (0..(k / 3) % 4)
        .map(|j| OneMinusCosineGust {
            onset_s: u.range(1.0, 45.0),
            duration_s: u.range(0.5, 8.0),
            amplitude_mps: u.range(0.0, 8.0),
            direction: Vec2::from_angle(TAU * u.next()),
            shape: if (k + j).is_multiple_of(2) { GustShape::Pulse } else { GustShape::RampHold },
        })
        .collect();
    let estimate = match (k / 12) % 3 {
        0 => None,
        1 => Some(WindEstimateError::new(u.range(0.7, 1.3), u.range(-30.0, 30.0).to_radians(), 0.0, cfg.dt_s())),
        _ => Some(WindEstimateError::new(
            u.range(0.7, 1.3),
            u.range(-30.0, 30.0).to_radians(),
            u.range(0.01, 5.0),
            cfg.dt_s(),
        )),
    };
    let turbulence = turbulent.then(|| {
        let severity = [Severity::Light, Severity::Moderate, Severity::Severe][k % 3];
        let p = DrydenParams::low_altitude(100.0, severity.w20_mps(), 25.0);
        let (a, b) = (SplitMixGaussian::new(2 * k as u64 + 11), SplitMixGaussian::new(2 * k as u64 + 12));
        DrydenTurbulence::new(p, cfg.dt_s(), mean.initial_direction_rad(), a, b).unwrap()
    });
    let offset = u.range(-50.0, 50.0);
    let heading = FRAC_PI_4 + u.range(-1.0, 1.0) * 60f64.to_radians();
    Trial {
        initial: InitialState { position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * offset, heading_rad: heading },
        wind: TrialWind::new(mean, gusts, turbulence, estimate),
    }
}

fn trials(n: usize, seed: u64, cfg: &SimConfig, turbulent: impl Fn(usize) -> bool) -> Vec<Trial> {
    let mut u = Uniform(seed);
    (0..n).map(|k| trial(k, &mut u, cfg, turbulent(k))).collect()
}

/// The scalar loop on one trial, on its own copy of the wind.
fn scalar<L: GuidanceLaw, O: Observer>(
    cfg: &SimConfig,
    vehicle: VehicleParams,
    mut law: L,
    t: &Trial,
    observer: &mut O,
) -> TrialMetrics {
    let mut w = t.wind.clone();
    simulate(cfg, vehicle, &Path::Line(line()), &mut law, &mut w, t.initial, observer)
}

fn series(cfg: &SimConfig, t: &[Trial]) -> Vec<WindSeries> {
    t.iter().map(|x| WindSeries::new(&mut x.wind.clone(), cfg)).collect()
}

fn lane_trials<'a>(t: &[Trial], s: &'a [WindSeries]) -> Vec<LineTrial<'a>> {
    t.iter()
        .zip(s)
        .map(|(x, s)| LineTrial {
            initial: x.initial,
            // Ignored with a series (it reads the series for the whole wind).
            wind_mps: Vec2::new(1e3, -1e3),
            gust: None,
            turbulence: None,
            wind_series: Some(s),
            navigation: None,
        })
        .collect()
}

/// `law` on `t` for `vehicle`: the lanes at W = 1, 8 and 16 on every
/// available instruction set equal the scalar loop, bit for bit. Returns
/// the scalar metrics.
fn lanes_equal_scalar<G: GuidanceLaw + Clone, S: LaneLaw>(
    name: &str,
    cfg: &SimConfig,
    vehicle: VehicleParams,
    scalar_law: &G,
    lane_law: &S,
    t: &[Trial],
) -> Vec<TrialMetrics> {
    let s = series(cfg, t);
    let lt = lane_trials(t, &s);
    let want: Vec<TrialMetrics> =
        t.iter().map(|x| scalar(cfg, vehicle, scalar_law.clone(), x, &mut NoRecord)).collect();
    let want_bits = bits(&want);
    assert_lanes_give(name, cfg, vehicle, &line(), lane_law, &lt, &want_bits);
    want
}

#[test]
fn the_series_are_the_trial_winds_calls_in_the_scalar_loops_order() {
    let cfg = SimConfig::new(0.01, 30.0, 4.0).unwrap();
    for t in trials(36, 5, &cfg, |k| k % 2 == 0) {
        let mut w = t.wind.clone();
        let s = WindSeries::new(&mut w, &cfg);
        assert_eq!(s.len() as u64, cfg.steps() + 1);
        assert_eq!(s.estimate_mps().is_empty(), w.estimate.is_none());
        assert_eq!(s.gust_mps().is_empty(), w.gusts.is_empty());
        // Left reset: the scalar loop's calls replay the series.
        for k in 0..=cfg.steps() as usize {
            let time = k as f64 * cfg.dt_s();
            let truth = w.wind_mps(time, Vec2::new(1.0, 2.0));
            assert_eq!(truth, s.wind_mps()[k], "step {k}");
            let told = w.estimate_mps(time, truth);
            assert_eq!(told, s.estimate_mps().get(k).copied().unwrap_or(truth), "step {k}");
            assert_eq!(w.gust_speed_mps(time).to_bits(), s.gust_mps().get(k).copied().unwrap_or(0.0).to_bits());
        }
    }
}

#[test]
fn series_winds_are_the_scalar_loops_bits_over_a_thousand_trials() {
    // Roll lag (wind-estimate-error's plant), turbulence on every other
    // trial; NPFG (reads the estimate), AOGL and NLGL (do not), an angle law
    // (carrot) and L1 with its integrator.
    let cfg = config();
    let t = trials(1000, 2027, &cfg, |k| k % 2 == 1);
    let (npfg, aogl, nlgl, carrot) = (Npfg::default(), Aogl::default(), Nlgl::default(), Carrot::default());
    let l1 = L1::from_preset(L1Preset::Ardupilot);
    let n = lanes_equal_scalar("npfg", &cfg, rolling(), &npfg, &NpfgLanes::new(&npfg), &t);
    let a = lanes_equal_scalar("aogl", &cfg, rolling(), &aogl, &AoglLanes::new(&aogl), &t);
    lanes_equal_scalar("nlgl", &cfg, rolling(), &nlgl, &NlglLanes::new(&nlgl), &t);
    lanes_equal_scalar("carrot", &cfg, rolling(), &carrot, &CarrotLanes::new(&carrot), &t);
    lanes_equal_scalar("l1", &cfg, rolling(), &l1, &L1Lanes::new(&l1), &t);
    // Not vacuous: the estimate error moves NPFG's flights and no other
    // law's (AOGL reads only the ground velocity).
    let told_the_truth: Vec<Trial> = t
        .iter()
        .map(|x| Trial {
            wind: TrialWind::new(x.wind.mean.clone(), x.wind.gusts.clone(), x.wind.turbulence.clone(), None),
            ..x.clone()
        })
        .collect();
    let n0 = lanes_equal_scalar("npfg, no error", &cfg, rolling(), &npfg, &NpfgLanes::new(&npfg), &told_the_truth);
    let a0 = lanes_equal_scalar("aogl, no error", &cfg, rolling(), &aogl, &AoglLanes::new(&aogl), &told_the_truth);
    assert_eq!(bits(&a), bits(&a0));
    let with_error = t.iter().filter(|x| x.wind.estimate.is_some()).count();
    let moved = n.iter().zip(&n0).filter(|(x, y)| x.bits() != y.bits()).count();
    assert!(with_error > 600 && moved > with_error * 9 / 10, "{moved} of {with_error}");
}

#[test]
fn series_winds_without_roll_lag_and_with_divergence_are_the_scalar_loops_bits() {
    // The paper vehicle, a 60 m divergence limit: the lanes that stop early
    // share groups with the rest (and NPFG's estimate lag stops with them).
    let cfg = config().with_divergence_limit(60.0).unwrap();
    let mut t = trials(120, 77, &cfg, |k| k % 3 == 0);
    for k in [4, 37, 38, 90] {
        t[k].initial =
            InitialState { position_m: Vec2::new(-30.0, 30.0), heading_rad: FRAC_PI_4 + 1.6 + k as f64 * 0.01 };
    }
    let (npfg, aogl, nlgl) = (Npfg::default(), Aogl::default(), Nlgl::default());
    for m in [
        lanes_equal_scalar("npfg", &cfg, VehicleParams::paper(), &npfg, &NpfgLanes::new(&npfg), &t),
        lanes_equal_scalar("aogl", &cfg, VehicleParams::paper(), &aogl, &AoglLanes::new(&aogl), &t),
        lanes_equal_scalar("nlgl", &cfg, VehicleParams::paper(), &nlgl, &NlglLanes::new(&nlgl), &t),
    ] {
        assert!(m.iter().any(|x| x.status == TrialStatus::Diverged));
        assert!(m.iter().filter(|x| x.status == TrialStatus::Ok).count() > 100);
    }
}

#[test]
fn a_group_mixing_series_and_fast_lanes_is_each_trials_bits() {
    // Every other lane of each group on the fast path (steady, ≤ 1 gust,
    // turbulence as its own series), the others on series.
    let cfg = config();
    let mut t = trials(48, 123, &cfg, |k| k % 4 < 2);
    for x in t.iter_mut().step_by(2) {
        let w = &x.wind;
        x.wind = TrialWind::new(
            MeanWind::Steady(w.mean.at(0.0)),
            w.gusts.iter().take(1).copied().collect(),
            w.turbulence.clone(),
            None,
        );
    }
    let s = series(&cfg, &t);
    let turb: Vec<Option<Vec<Vec2>>> = t.iter().map(|x| x.wind.clone().turbulence_series(&cfg)).collect();
    let lt: Vec<LineTrial> = t
        .iter()
        .enumerate()
        .map(|(k, x)| match (k % 2, &x.wind.mean) {
            (0, MeanWind::Steady(w)) => LineTrial {
                initial: x.initial,
                wind_mps: *w,
                gust: x.wind.gusts.first().copied(),
                turbulence: turb[k].as_deref(),
                wind_series: None,
                navigation: None,
            },
            _ => lane_trials(std::slice::from_ref(x), std::slice::from_ref(&s[k]))[0],
        })
        .collect();
    assert!(lt.iter().filter(|x| x.wind_series.is_none() && x.gust.is_some()).count() >= 10);
    let npfg = Npfg::default();
    let want: Vec<Vec<u64>> = t.iter().map(|x| scalar(&cfg, rolling(), npfg, x, &mut NoRecord).bits()).collect();
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let got = simulate_line_trials::<_, 16>(isa, &cfg, rolling(), &line(), &NpfgLanes::new(&npfg), &lt).unwrap();
        assert_eq!(bits(&got), want, "{isa:?}");
    }
}

#[test]
fn awkward_series_winds_are_the_scalar_bits() {
    // Winds with −0 components (a ramp from 0 along −x, a steady (−0, −0)),
    // exactly 0, a huge one, a ramp of zero duration at t = 0, and an
    // estimate scaled by 0 (NPFG told there is no wind), each with a lag.
    let cfg = SimConfig::new(0.01, 20.0, 4.0).unwrap().with_divergence_limit(200.0).unwrap();
    let means = [
        MeanWind::Ramp { direction: Vec2::new(-1.0, 0.0), from_mps: 0.0, to_mps: 0.0, start_s: 5.0, duration_s: 3.0 },
        MeanWind::Ramp { direction: Vec2::new(-1.0, -0.0), from_mps: 0.0, to_mps: 9.0, start_s: 5.0, duration_s: 3.0 },
        MeanWind::Steady(Vec2::new(-0.0, -0.0)),
        MeanWind::Steady(Vec2::ZERO),
        MeanWind::Steady(Vec2::new(1e300, -1e300)),
        MeanWind::Ramp { direction: Vec2::new(0.0, 1.0), from_mps: 3.0, to_mps: 30.0, start_s: 0.0, duration_s: 0.0 },
        MeanWind::Redraw { period_s: 0.01, segments: vec![Vec2::new(-0.0, 2.0), Vec2::new(5.0, -0.0)] },
    ];
    let estimates = [
        None,
        Some(WindEstimateError::new(0.0, 0.0, 0.0, cfg.dt_s())),
        Some(WindEstimateError::new(-1.0, 3.0, 1e-9, cfg.dt_s())),
        Some(WindEstimateError::new(1.3, -0.5, 1e9, cfg.dt_s())),
    ];
    let mut t = vec![];
    for (i, mean) in means.iter().enumerate() {
        for (j, e) in estimates.iter().enumerate() {
            let initial = InitialState {
                position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * (5.0 * (i + j) as f64 - 20.0),
                heading_rad: FRAC_PI_4 + 0.1 * j as f64,
            };
            t.push(Trial { initial, wind: TrialWind::new(mean.clone(), vec![], None, *e) });
        }
    }
    let (npfg, aogl, nlgl) = (Npfg::default(), Aogl::default(), Nlgl::default());
    for vehicle in [VehicleParams::paper(), rolling()] {
        lanes_equal_scalar("npfg", &cfg, vehicle, &npfg, &NpfgLanes::new(&npfg), &t);
        lanes_equal_scalar("aogl", &cfg, vehicle, &aogl, &AoglLanes::new(&aogl), &t);
        lanes_equal_scalar("nlgl", &cfg, vehicle, &nlgl, &NlglLanes::new(&nlgl), &t);
    }
}

#[test]
fn a_short_wind_series_is_refused() {
    let cfg = config();
    let t = trials(3, 1, &cfg, |_| false);
    let short = series(&SimConfig::new(0.01, 1.0, 4.0).unwrap(), &t);
    let lt = lane_trials(&t, &short);
    let law = AoglLanes::new(&Aogl::default());
    let r = simulate_line_trials::<_, 4>(Isa::Baseline, &cfg, VehicleParams::paper(), &line(), &law, &lt);
    assert_eq!(r, Err(LaneError::WindSeries { len: 101, steps: 6000 }));
}

#[test]
fn observers_see_the_scalar_loops_samples_with_series_winds() {
    // The true wind, the gust signal of 2 and 3 gusts (the norm of their
    // sum), the final sample's command from the estimate's next call, for
    // trials that fly to the end and ones that diverge.
    let cfg = SimConfig::new(0.01, 25.0, 4.0).unwrap().with_divergence_limit(60.0).unwrap();
    let mut t = trials(40, 99, &cfg, |k| k % 2 == 0);
    for k in [5, 18, 30] {
        t[k].initial = InitialState { position_m: Vec2::new(-35.0, 35.0), heading_rad: FRAC_PI_4 + 2.0 };
    }
    let s = series(&cfg, &t);
    let lt = lane_trials(&t, &s);
    fn check<G: GuidanceLaw + Clone, L: LaneLaw>(cfg: &SimConfig, t: &[Trial], lt: &[LineTrial], g: G, l: L) {
        let lanes = LineLanes::new(Isa::detect(), cfg, rolling(), &line()).unwrap();
        let (mut diverged, mut gusty) = (0, 0);
        for (c, chunk) in lt.chunks(16).enumerate() {
            let group: [LineTrial; 16] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]));
            let mut recs: [Recorder; 16] = Default::default();
            let m = lanes.fly_observed(&l, &group, &mut recs);
            for i in 0..chunk.len() {
                let trial = &t[16 * c + i];
                let mut rec = Recorder::default();
                let want = scalar(cfg, rolling(), g.clone(), trial, &mut rec);
                assert_eq!(m[i].bits(), want.bits(), "trial {}", 16 * c + i);
                assert_eq!(recs[i], rec, "trial {}", 16 * c + i);
                assert!(rec.0.last().is_some_and(|x| x.0));
                diverged += (want.status == TrialStatus::Diverged) as usize;
                gusty += (trial.wind.gusts.len() >= 2 && rec.0.iter().any(|x| f64::from_bits(x.1[18]) > 0.0)) as usize;
            }
        }
        assert!(diverged >= 3 && gusty >= 10, "{diverged} diverged, {gusty} with several gusts blowing");
    }
    check(&cfg, &t, &lt, Npfg::default(), NpfgLanes::new(&Npfg::default()));
    check(&cfg, &t, &lt, Aogl::default(), AoglLanes::new(&Aogl::default()));
    let l1 = L1::from_preset(L1Preset::Ardupilot);
    check(&cfg, &t, &lt, l1, L1Lanes::new(&l1));
}
