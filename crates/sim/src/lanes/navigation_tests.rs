//! Navigation errors in the lanes (`LineTrial::navigation`) give the scalar
//! loop's bits (`simulate_with_navigation` with `NavigationNoise`): the
//! laws of campaigns/navigation-noise-line.toml (AOGL, NLGL, LQR q22 = 5,
//! L1, NPFG) and the others, white (τ = 0) and Gauss–Markov errors, σ = 0,
//! trials without errors in the same groups, with gusts, turbulence, the
//! roll plant and divergence; W = 1, 8, 16 on every available instruction
//! set; the observers' samples too.

use super::test_support::{Recorder, Uniform, assert_lanes_give, bits};
use super::*;
use crate::metrics::TrialStatus;
use crate::navigation::{NavigationNoise, NavigationNoiseParams};
use crate::noise::SplitMixGaussian;
use crate::record::{NoRecord, Observer};
use crate::simulate::simulate_with_navigation;
use crate::vehicle::RollDynamics;
use crate::wind::{ConstantWind, DrydenParams, DrydenTurbulence, GustShape, MeanWind, Severity, TrialWind};
use crosswind_core::guidance::{Aogl, Carrot, L1, L1Preset, Lqr, Nlgl, Npfg, Plos, VectorField};
use crosswind_core::{GuidanceLaw, Path};
use std::f64::consts::{FRAC_PI_4, TAU};

type Nav = NavigationNoise<SplitMixGaussian>;

fn line() -> Line {
    Line::new(Vec2::new(3.0, -2.0), FRAC_PI_4).unwrap()
}

fn config() -> SimConfig {
    SimConfig::new(0.01, 60.0, 4.0).unwrap()
}

/// Wind U[0, 0.5v] towards any direction, up to 50 m off the line with a
/// heading error of up to ±60°; every `gust_every`-th trial (0: none) meets
/// a 1 − cos gust.
fn trials(n: usize, seed: u64, gust_every: usize) -> Vec<LineTrial<'static>> {
    let mut u = Uniform(seed);
    (0..n)
        .map(|k| {
            let speed = 12.5 * u.next();
            let dir = TAU * u.next();
            let offset = 100.0 * u.next() - 50.0;
            let heading = FRAC_PI_4 + (u.next() - 0.5) * 2.0 * 60f64.to_radians();
            let gust = (gust_every > 0 && k % gust_every == 0).then(|| OneMinusCosineGust {
                onset_s: 5.0 + 20.0 * u.next(),
                duration_s: 1.0 + 5.0 * u.next(),
                amplitude_mps: 8.0 * u.next(),
                direction: Vec2::from_angle(TAU * u.next()),
                shape: if k % 2 == 0 { GustShape::Pulse } else { GustShape::RampHold },
            });
            LineTrial {
                initial: InitialState {
                    position_m: Vec2::new(3.0, -2.0) + Vec2::from_angle(3.0 * FRAC_PI_4) * offset,
                    heading_rad: heading,
                },
                wind_mps: ConstantWind::towards(speed, dir).wind_mps,
                gust,
                turbulence: None,
                wind_series: None,
                navigation: None,
            }
        })
        .collect()
}

/// Trial `k`'s navigation errors, by k mod 6: none, white (τ = 0), Gauss–
/// Markov (τ up to 2 s, the campaign's range), σ = 0 white, σ = 0
/// correlated, and large fast errors (3 m, 0.5 m/s, τ = 0.05 s). With
/// `all`, every trial has errors (kind 0 becomes white).
fn nav_model(k: usize, cfg: &SimConfig, all: bool) -> Option<Nav> {
    let mut u = Uniform(1000 + k as u64);
    let (sp, sv) = (3.0 * u.next(), 0.5 * u.next());
    let tau = 2.0 * u.next();
    let params = match (k % 6, all) {
        (0, false) => return None,
        (0, true) | (1, _) => (sp, sv, 0.0),
        (2, _) => (sp, sv, tau),
        (3, _) => (0.0, 0.0, 0.0),
        (4, _) => (0.0, 0.0, tau),
        _ => (3.0, 0.5, 0.05),
    };
    let p = NavigationNoiseParams {
        position_sigma_m: params.0,
        velocity_sigma_mps: params.1,
        correlation_time_s: params.2,
    };
    let (a, b) = (SplitMixGaussian::new(2 * k as u64 + 101), SplitMixGaussian::new(2 * k as u64 + 102));
    Some(NavigationNoise::new(p, cfg.dt_s(), a, b).unwrap())
}

/// Trial `k`'s Dryden turbulence at 100 m, moderate and severe in turn.
fn dryden(k: usize, wind: Vec2, cfg: &SimConfig) -> DrydenTurbulence<SplitMixGaussian> {
    let severity = [Severity::Moderate, Severity::Severe][k % 2];
    let p = DrydenParams::low_altitude(100.0, severity.w20_mps(), 25.0);
    let (u, v) = (SplitMixGaussian::new(2 * k as u64 + 1), SplitMixGaussian::new(2 * k as u64 + 2));
    DrydenTurbulence::new(p, cfg.dt_s(), wind.angle(), u, v).unwrap()
}

/// The scalar loop on one trial: `TrialWind` (mean, gust, turbulence) and
/// the navigation model, observed by `observer`.
#[allow(clippy::too_many_arguments)]
fn scalar_trial<L: GuidanceLaw, O: Observer>(
    cfg: &SimConfig,
    vehicle: VehicleParams,
    mut law: L,
    t: &LineTrial,
    turbulence: Option<DrydenTurbulence<SplitMixGaussian>>,
    mut nav: Option<Nav>,
    observer: &mut O,
) -> TrialMetrics {
    let mut w = TrialWind::new(MeanWind::Steady(t.wind_mps), t.gust.into_iter().collect(), turbulence, None);
    let path = Path::Line(line());
    simulate_with_navigation(cfg, vehicle, &path, &mut law, &mut w, &mut nav, t.initial, observer)
}

/// The trials' models and the lanes' series of them.
struct Models {
    turbulence: Vec<Option<DrydenTurbulence<SplitMixGaussian>>>,
    navigation: Vec<Option<Nav>>,
    turbulence_series: Vec<Option<Vec<Vec2>>>,
    navigation_series: Vec<Option<Vec<NavigationError>>>,
}

impl Models {
    fn new(cfg: &SimConfig, base: &[LineTrial], turbulent: bool, all: bool) -> Self {
        let turbulence: Vec<_> =
            base.iter().enumerate().map(|(k, x)| turbulent.then(|| dryden(k, x.wind_mps, cfg))).collect();
        let navigation: Vec<_> = (0..base.len()).map(|k| nav_model(k, cfg, all)).collect();
        let turbulence_series =
            turbulence.iter().map(|m| m.clone().map(|mut m| m.velocity_series(cfg.dt_s(), cfg.steps()))).collect();
        let navigation_series = navigation.iter().map(|m| m.clone().map(|mut m| m.error_series(cfg.steps()))).collect();
        Self { turbulence, navigation, turbulence_series, navigation_series }
    }

    fn trials<'a>(&'a self, base: &[LineTrial]) -> Vec<LineTrial<'a>> {
        base.iter()
            .enumerate()
            .map(|(k, x)| LineTrial {
                turbulence: self.turbulence_series[k].as_deref(),
                navigation: self.navigation_series[k].as_deref(),
                wind_series: None,
                ..*x
            })
            .collect()
    }
}

/// `law` on `base` with navigation errors (every trial's when `all`, else
/// five of six) and turbulence where `turbulent`: the lanes at W = 1, 8 and
/// 16 on every available instruction set equal the scalar loop, bit for
/// bit. Returns the scalar metrics.
#[allow(clippy::too_many_arguments)]
fn lanes_equal_scalar<G: GuidanceLaw + Clone, S: LaneLaw>(
    name: &str,
    cfg: &SimConfig,
    vehicle: VehicleParams,
    scalar_law: &G,
    lane_law: &S,
    base: &[LineTrial],
    turbulent: bool,
    all: bool,
) -> Vec<TrialMetrics> {
    let models = Models::new(cfg, base, turbulent, all);
    let t = models.trials(base);
    let want: Vec<TrialMetrics> = t
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let (turb, nav) = (models.turbulence[k].clone(), models.navigation[k].clone());
            scalar_trial(cfg, vehicle, scalar_law.clone(), x, turb, nav, &mut NoRecord)
        })
        .collect();
    let want_bits = bits(&want);
    assert_lanes_give(name, cfg, vehicle, &line(), lane_law, &t, &want_bits);
    want
}

/// navigation-noise-line's LQR (ECC 2013 Table I's line setting, q22 = 5).
fn lqr() -> Lqr {
    Lqr::new(1.0, 5.0, 1.0).unwrap()
}

#[test]
fn the_navigation_campaigns_laws_are_the_scalar_loops_bits_over_a_thousand_trials() {
    let cfg = config();
    let calm = trials(1000, 51, 0);
    let gusty = trials(1000, 52, 1);
    let paper = VehicleParams::paper();
    for (what, t) in [("calm", &calm), ("gusty", &gusty)] {
        let a = lanes_equal_scalar(
            &format!("aogl {what}"),
            &cfg,
            paper,
            &Aogl::default(),
            &AoglLanes::new(&Aogl::default()),
            t,
            false,
            false,
        );
        lanes_equal_scalar(
            &format!("nlgl {what}"),
            &cfg,
            paper,
            &Nlgl::default(),
            &NlglLanes::new(&Nlgl::default()),
            t,
            false,
            false,
        );
        lanes_equal_scalar(&format!("lqr {what}"), &cfg, paper, &lqr(), &LqrLanes::new(&lqr()), t, false, false);
        lanes_equal_scalar(
            &format!("l1 {what}"),
            &cfg,
            paper,
            &L1::default(),
            &L1Lanes::new(&L1::default()),
            t,
            false,
            false,
        );
        lanes_equal_scalar(
            &format!("npfg {what}"),
            &cfg,
            paper,
            &Npfg::default(),
            &NpfgLanes::new(&Npfg::default()),
            t,
            false,
            false,
        );
        // Not vacuous: the errors change the flights that have them (σ > 0),
        // and σ = 0 or none fly as the paper's perfect navigation.
        let perfect: Vec<TrialMetrics> =
            t.iter().map(|x| scalar_trial(&cfg, paper, Aogl::default(), x, None, None, &mut NoRecord)).collect();
        for (k, (m, p)) in a.iter().zip(&perfect).enumerate() {
            match k % 6 {
                0 | 3 | 4 => assert_eq!(m.bits(), p.bits(), "{what}: trial {k} without errors"),
                _ => assert_ne!(m.effort_u2, p.effort_u2, "{what}: trial {k}'s errors changed nothing"),
            }
        }
    }
}

#[test]
fn navigation_errors_with_turbulence_roll_lag_and_divergence_are_the_scalar_loops_bits() {
    // Every trial with errors, and mixed groups; the 60 m divergence limit
    // with trials that fly away (the final sample's measurement index is
    // then the steps flown); Dryden turbulence; the roll-lag plant.
    let cfg = config().with_divergence_limit(60.0).unwrap();
    let mut t = trials(45, 7, 3);
    t[4].initial = InitialState { position_m: Vec2::new(-30.0, 30.0), heading_rad: FRAC_PI_4 + 1.6 };
    t[18].initial = InitialState { position_m: Vec2::new(-35.0, 35.0), heading_rad: FRAC_PI_4 + 2.0 };
    let rolling = VehicleParams::paper()
        .with_roll(RollDynamics { time_constant_s: 0.5, bank_limit_rad: Some(35f64.to_radians()) })
        .unwrap();
    let ardupilot = L1::from_preset(L1Preset::Ardupilot);
    for vehicle in [VehicleParams::paper(), rolling] {
        for (turbulent, all) in [(false, true), (true, false), (true, true)] {
            let name =
                |law: &str| format!("{law}, roll {}, turbulence {turbulent}, all {all}", vehicle.roll().is_some());
            let a = lanes_equal_scalar(
                &name("aogl"),
                &cfg,
                vehicle,
                &Aogl::default(),
                &AoglLanes::new(&Aogl::default()),
                &t,
                turbulent,
                all,
            );
            assert!(a.iter().any(|m| m.status == TrialStatus::Diverged), "{}", name("aogl"));
            lanes_equal_scalar(
                &name("nlgl"),
                &cfg,
                vehicle,
                &Nlgl::default(),
                &NlglLanes::new(&Nlgl::default()),
                &t,
                turbulent,
                all,
            );
            lanes_equal_scalar(&name("lqr"), &cfg, vehicle, &lqr(), &LqrLanes::new(&lqr()), &t, turbulent, all);
            lanes_equal_scalar(
                &name("l1 ardupilot"),
                &cfg,
                vehicle,
                &ardupilot,
                &L1Lanes::new(&ardupilot),
                &t,
                turbulent,
                all,
            );
            lanes_equal_scalar(
                &name("npfg"),
                &cfg,
                vehicle,
                &Npfg::default(),
                &NpfgLanes::new(&Npfg::default()),
                &t,
                turbulent,
                all,
            );
        }
    }
    // The other lane laws read the measured frame too.
    let (carrot, plos, field) = (Carrot::default(), Plos::default(), VectorField::default());
    lanes_equal_scalar("carrot", &cfg, VehicleParams::paper(), &carrot, &CarrotLanes::new(&carrot), &t, true, false);
    lanes_equal_scalar("plos", &cfg, VehicleParams::paper(), &plos, &PlosLanes::new(&plos), &t, true, false);
    lanes_equal_scalar(
        "vector field",
        &cfg,
        VehicleParams::paper(),
        &field,
        &VectorFieldLanes::new(&field),
        &t,
        true,
        false,
    );
}

/// The lanes' observers see the scalar loop's samples (the truth's d, ground
/// velocity and position; the command from the measurement), the final one
/// from the measurement at index (steps flown).
fn observed_equal_scalar<G: GuidanceLaw + Clone, S: LaneLaw>(name: &str, scalar_law: G, lane_law: S) {
    let cfg = SimConfig::new(0.01, 20.0, 4.0).unwrap().with_divergence_limit(60.0).unwrap();
    let mut base = trials(40, 9, 2);
    base[5].initial = InitialState { position_m: Vec2::new(-30.0, 30.0), heading_rad: FRAC_PI_4 + 1.6 };
    base[13].initial = InitialState { position_m: Vec2::new(-35.0, 35.0), heading_rad: FRAC_PI_4 + 2.0 };
    let models = Models::new(&cfg, &base, true, false);
    let t = models.trials(&base);
    let lanes = LineLanes::new(Isa::detect(), &cfg, VehicleParams::paper(), &line()).unwrap();
    let mut diverged = 0;
    for (c, chunk) in t.chunks(16).enumerate() {
        let group: [LineTrial; 16] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]));
        let mut recs: [Recorder; 16] = Default::default();
        let m = lanes.fly_observed(&lane_law, &group, &mut recs);
        for (i, trial) in chunk.iter().enumerate() {
            let k = 16 * c + i;
            let mut rec = Recorder::default();
            let (turb, nav) = (models.turbulence[k].clone(), models.navigation[k].clone());
            let want = scalar_trial(&cfg, VehicleParams::paper(), scalar_law.clone(), trial, turb, nav, &mut rec);
            assert_eq!(m[i].bits(), want.bits(), "{name}: metrics of trial {k}");
            assert_eq!(recs[i].0.len(), rec.0.len(), "{name}: samples of trial {k}");
            assert_eq!(recs[i], rec, "{name}: trial {k}");
            diverged += (want.status == TrialStatus::Diverged) as usize;
        }
    }
    assert!(diverged > 0, "{name}: the set holds diverging trials");
}

#[test]
fn observers_see_the_scalar_loops_samples_with_navigation_errors() {
    observed_equal_scalar("aogl", Aogl::default(), AoglLanes::new(&Aogl::default()));
    observed_equal_scalar("lqr", lqr(), LqrLanes::new(&lqr()));
    observed_equal_scalar("npfg", Npfg::default(), NpfgLanes::new(&Npfg::default()));
    for preset in [L1Preset::Px4, L1Preset::Ardupilot] {
        let law = L1::from_preset(preset);
        observed_equal_scalar(&format!("l1 {preset:?}"), law, L1Lanes::new(&law));
    }
}

#[test]
fn a_short_navigation_series_is_refused() {
    let cfg = SimConfig::new(0.01, 1.0, 4.0).unwrap();
    let short = vec![NavigationError::default(); cfg.steps() as usize];
    let t: Vec<LineTrial> = trials(3, 1, 0).iter().map(|x| LineTrial { navigation: Some(&short), ..*x }).collect();
    let law = AoglLanes::new(&Aogl::default());
    let r = simulate_line_trials::<_, 4>(Isa::Baseline, &cfg, VehicleParams::paper(), &line(), &law, &t);
    assert_eq!(r, Err(LaneError::NavigationSeries { len: 100, steps: 100 }));
}
