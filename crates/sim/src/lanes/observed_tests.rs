//! The lanes hand an observer exactly the samples the scalar loop hands it.

use super::test_support::Recorder;
use super::*;
use crate::noise::SplitMixGaussian;
use crate::simulate::simulate;
use crate::vehicle::RollDynamics;
use crate::wind::{
    ConstantWind, DrydenParams, DrydenTurbulence, GustShape, MeanWind, Severity, SteadyWithGusts, TrialWind,
};
use crosswind_core::guidance::{Aogl, Carrot, L1, L1Preset, Nlgl, Npfg};
use crosswind_core::{GuidanceLaw, Path};
use std::f64::consts::{FRAC_PI_4, TAU};

fn line() -> Line {
    Line::new(Vec2::new(3.0, -2.0), FRAC_PI_4).unwrap()
}

/// 20 trials: calm, gusty (pulse and ramp-hold, some gusts still blowing at
/// the end), and two that diverge under the 60 m limit.
fn trials() -> Vec<LineTrial<'static>> {
    (0..20)
        .map(|k| {
            let a = k as f64;
            let gust = (k % 3 != 0).then(|| OneMinusCosineGust {
                onset_s: 2.0 + 1.7 * a % 17.0,
                duration_s: 1.0 + 0.3 * a,
                amplitude_mps: 1.0 + 0.5 * a,
                direction: Vec2::from_angle(0.9 * a),
                shape: if k % 2 == 0 { GustShape::Pulse } else { GustShape::RampHold },
            });
            let (position_m, heading_rad) = match k {
                5 => (Vec2::new(-30.0, 30.0), FRAC_PI_4 + 1.6),
                13 => (Vec2::new(-35.0, 35.0), FRAC_PI_4 + 2.0),
                _ => (Vec2::from_angle(3.0 * FRAC_PI_4) * (4.0 * a - 40.0), FRAC_PI_4 + 0.05 * a - 0.5),
            };
            LineTrial {
                initial: InitialState { position_m, heading_rad },
                wind_mps: ConstantWind::towards(0.6 * a, TAU * a / 20.0).wind_mps,
                gust,
                turbulence: None,
                wind_series: None,
                navigation: None,
            }
        })
        .collect()
}

fn scalar<L: GuidanceLaw>(cfg: &SimConfig, mut law: L, t: &LineTrial) -> (TrialMetrics, Recorder) {
    let path = Path::Line(line());
    let mut rec = Recorder::default();
    let m = match t.gust {
        None => simulate(
            cfg,
            VehicleParams::paper(),
            &path,
            &mut law,
            &mut ConstantWind { wind_mps: t.wind_mps },
            t.initial,
            &mut rec,
        ),
        Some(g) => simulate(
            cfg,
            VehicleParams::paper(),
            &path,
            &mut law,
            &mut SteadyWithGusts { mean_mps: t.wind_mps, gusts: vec![g] },
            t.initial,
            &mut rec,
        ),
    };
    (m, rec)
}

fn check<G: GuidanceLaw + Clone, L: LaneLaw>(name: &str, scalar_law: G, lane_law: L) {
    let cfg = SimConfig::new(0.01, 20.0, 4.0).unwrap().with_divergence_limit(60.0).unwrap();
    let t = trials();
    let lanes = LineLanes::new(Isa::detect(), &cfg, VehicleParams::paper(), &line()).unwrap();
    let mut diverged = 0;
    for chunk in t.chunks(16) {
        let group: [LineTrial; 16] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]));
        let mut recs: [Recorder; 16] = Default::default();
        let m = lanes.fly_observed(&lane_law, &group, &mut recs);
        for (i, trial) in chunk.iter().enumerate() {
            let (want_m, want_rec) = scalar(&cfg, scalar_law.clone(), trial);
            assert_eq!(m[i].bits(), want_m.bits(), "{name}: metrics of lane {i}");
            assert_eq!(recs[i].0.len(), want_rec.0.len(), "{name}: samples of lane {i}");
            assert_eq!(recs[i], want_rec, "{name}: lane {i}");
            assert!(want_rec.0.last().is_some_and(|s| s.0), "{name}: the final sample comes last");
            diverged += (want_m.status == crate::metrics::TrialStatus::Diverged) as usize;
        }
    }
    assert_eq!(diverged, 2, "{name}: the set holds diverging trials");
}

#[test]
fn observers_see_the_scalar_loops_samples_bit_for_bit() {
    check("aogl", Aogl::default(), AoglLanes::new(&Aogl::default()));
    check("nlgl", Nlgl::default(), NlglLanes::new(&Nlgl::default()));
    check("carrot", Carrot::default(), CarrotLanes::new(&Carrot::default()));
    check("npfg", Npfg::default(), NpfgLanes::new(&Npfg::default()));
    // A law with per-lane state: the final sample's command reads the
    // integrator the last step left.
    for preset in [L1Preset::Px4, L1Preset::Ardupilot] {
        let law = L1::from_preset(preset);
        check(&format!("l1 {preset:?}"), law, L1Lanes::new(&law));
    }
}

/// `check` with turbulence-line's roll-lag plant and Dryden turbulence on
/// every trial (the scalar loop's `TrialWind`, the lanes' series): the same
/// samples, the final one's wind with the series' last sample.
fn check_rolling_turbulent<G: GuidanceLaw + Clone, L: LaneLaw>(name: &str, scalar_law: G, lane_law: L) {
    let cfg = SimConfig::new(0.01, 20.0, 4.0).unwrap().with_divergence_limit(60.0).unwrap();
    let roll = RollDynamics { time_constant_s: 0.5, bank_limit_rad: Some(35f64.to_radians()) };
    let vehicle = VehicleParams::paper().with_roll(roll).unwrap();
    let base = trials();
    let models: Vec<DrydenTurbulence<SplitMixGaussian>> = base
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let p = DrydenParams::low_altitude(100.0, Severity::Severe.w20_mps(), 25.0);
            let (u, v) = (SplitMixGaussian::new(2 * k as u64 + 7), SplitMixGaussian::new(2 * k as u64 + 8));
            DrydenTurbulence::new(p, cfg.dt_s(), x.wind_mps.angle(), u, v).unwrap()
        })
        .collect();
    let series: Vec<Vec<Vec2>> = models.iter().map(|m| m.clone().velocity_series(cfg.dt_s(), cfg.steps())).collect();
    let t: Vec<LineTrial> = base.iter().zip(&series).map(|(x, s)| LineTrial { turbulence: Some(s), ..*x }).collect();
    let lanes = LineLanes::new(Isa::detect(), &cfg, vehicle, &line()).unwrap();
    let mut diverged = 0;
    for (c, chunk) in t.chunks(16).enumerate() {
        let group: [LineTrial; 16] = std::array::from_fn(|i| chunk.get(i).copied().unwrap_or(chunk[0]));
        let mut recs: [Recorder; 16] = Default::default();
        let m = lanes.fly_observed(&lane_law, &group, &mut recs);
        for (i, trial) in chunk.iter().enumerate() {
            let mut wind = TrialWind::new(
                MeanWind::Steady(trial.wind_mps),
                trial.gust.into_iter().collect(),
                Some(models[16 * c + i].clone()),
                None,
            );
            let mut rec = Recorder::default();
            let want_m = simulate(
                &cfg,
                vehicle,
                &Path::Line(line()),
                &mut scalar_law.clone(),
                &mut wind,
                trial.initial,
                &mut rec,
            );
            assert_eq!(m[i].bits(), want_m.bits(), "{name}: metrics of lane {i}");
            assert_eq!(recs[i].0.len(), rec.0.len(), "{name}: samples of lane {i}");
            assert_eq!(recs[i], rec, "{name}: lane {i}");
            diverged += (want_m.status == crate::metrics::TrialStatus::Diverged) as usize;
        }
    }
    assert!(diverged > 0, "{name}: the set holds diverging trials");
}

#[test]
fn observers_see_the_scalar_loops_samples_with_roll_lag_and_turbulence() {
    check_rolling_turbulent("aogl", Aogl::default(), AoglLanes::new(&Aogl::default()));
    check_rolling_turbulent("nlgl", Nlgl::default(), NlglLanes::new(&Nlgl::default()));
}
