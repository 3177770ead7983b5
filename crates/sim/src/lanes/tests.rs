use super::test_support::{Uniform, assert_lanes_give, bits};
use super::*;
use crate::metrics::{METRICS, MetricValue, TrialStatus};
use crate::noise::SplitMixGaussian;
use crate::record::NoRecord;
use crate::simulate::simulate;
use crate::vehicle::{AirspeedCommand, AirspeedDynamics, RollDynamics};
use crate::wind::{ConstantWind, GustShape, SteadyWithGusts};
use crate::wind::{DrydenParams, DrydenTurbulence, MeanWind, Severity, TrialWind, WindModel};
use crosswind_core::guidance::{
    Aogl, Carrot, HeadingReference, L1, L1Preset, Lqr, Nlgl, Npfg, NpfgParams, Plos, PlosGains, Q11Form,
    RegulationReference, SpeedReference, VectorField,
};
use crosswind_core::{GuidanceInput, GuidanceLaw, Path, PathGeometry};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};

fn line() -> Line {
    Line::new(Vec2::ZERO, FRAC_PI_4).unwrap()
}

/// The README workload: wind U[0, 0.5v] towards any direction, the vehicle
/// up to 50 m off the line with a heading error of up to ±60°; every
/// `gust_every`-th trial (0: none) also meets a 1 − cos gust.
fn trials(n: usize, seed: u64, gust_every: usize) -> Vec<LineTrial<'static>> {
    trials_in_wind(n, seed, gust_every, 12.5)
}

/// [`trials`] with the wind speed U[0, `max_wind_mps`].
fn trials_in_wind(n: usize, seed: u64, gust_every: usize, max_wind_mps: f64) -> Vec<LineTrial<'static>> {
    let mut u = Uniform(seed);
    (0..n)
        .map(|k| {
            let speed = max_wind_mps * u.next();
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
                initial: InitialState { position_m: Vec2::from_angle(3.0 * FRAC_PI_4) * offset, heading_rad: heading },
                wind_mps: ConstantWind::towards(speed, dir).wind_mps,
                gust,
                turbulence: None,
                wind_series: None,
                navigation: None,
            }
        })
        .collect()
}

fn config() -> SimConfig {
    SimConfig::new(0.01, 60.0, 4.0).unwrap()
}

/// Today's scalar loop on one trial.
fn scalar<L: GuidanceLaw>(cfg: &SimConfig, mut law: L, t: &LineTrial) -> TrialMetrics {
    let path = Path::Line(line());
    match t.gust {
        None => {
            let mut w = ConstantWind { wind_mps: t.wind_mps };
            simulate(cfg, VehicleParams::paper(), &path, &mut law, &mut w, t.initial, &mut NoRecord)
        }
        Some(g) => {
            let mut w = SteadyWithGusts { mean_mps: t.wind_mps, gusts: vec![g] };
            simulate(cfg, VehicleParams::paper(), &path, &mut law, &mut w, t.initial, &mut NoRecord)
        }
    }
}

fn lanes<L: LaneLaw, const W: usize>(isa: Isa, cfg: &SimConfig, law: &L, t: &[LineTrial]) -> Vec<TrialMetrics> {
    simulate_line_trials::<L, W>(isa, cfg, VehicleParams::paper(), &line(), law, t).unwrap()
}

/// 21 trials (two full groups of 8 and a padded one of 5), a third with
/// gusts, some diverging under a 60 m limit.
fn mixed() -> (SimConfig, Vec<LineTrial<'static>>) {
    let cfg = config().with_divergence_limit(60.0).unwrap();
    let mut t = trials(21, 7, 3);
    // Flying away from the line at 90° off its direction: diverges.
    t[4].initial = InitialState { position_m: Vec2::new(-30.0, 30.0), heading_rad: FRAC_PI_4 + 1.6 };
    t[18].initial = InitialState { position_m: Vec2::new(-35.0, 35.0), heading_rad: FRAC_PI_4 + 2.0 };
    (cfg, t)
}

#[test]
fn a_trial_has_the_same_bits_alone_and_in_any_lane_of_any_group() {
    let (cfg, t) = mixed();
    let aogl = AoglLanes::new(&Aogl::default());
    let nlgl = NlglLanes::new(&Nlgl::default());
    fn widths<L: LaneLaw>(cfg: &SimConfig, law: &L, t: &[LineTrial]) -> [Vec<TrialMetrics>; 4] {
        [
            lanes::<_, 1>(Isa::Baseline, cfg, law, t),
            lanes::<_, 4>(Isa::Baseline, cfg, law, t),
            lanes::<_, 8>(Isa::Baseline, cfg, law, t),
            lanes::<_, 16>(Isa::Baseline, cfg, law, t),
        ]
    }
    for (name, [one, four, eight, sixteen]) in [("aogl", widths(&cfg, &aogl, &t)), ("nlgl", widths(&cfg, &nlgl, &t))] {
        assert_eq!(one.len(), 21);
        assert_eq!(bits(&one), bits(&four), "{name}: W = 4");
        assert_eq!(bits(&one), bits(&eight), "{name}: W = 8");
        assert_eq!(bits(&one), bits(&sixteen), "{name}: W = 16");
        // The set is not vacuous: trials diverge, others do not, gusts move d.
        assert!(one.iter().any(|m| m.status == TrialStatus::Diverged), "{name}");
        assert!(one.iter().filter(|m| m.status == TrialStatus::Ok).count() > 10, "{name}");
    }
    // The same trial in another lane of another group (reversed order).
    let rev: Vec<LineTrial> = t.iter().rev().copied().collect();
    let a = lanes::<_, 8>(Isa::Baseline, &cfg, &nlgl, &t);
    let mut b = lanes::<_, 8>(Isa::Baseline, &cfg, &nlgl, &rev);
    b.reverse();
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn every_instruction_set_gives_the_baseline_bits() {
    let (cfg, t) = mixed();
    let laws = (AoglLanes::new(&Aogl::new(4.0, 1.0, Q11Form::Symmetric).unwrap()), NlglLanes::new(&Nlgl::default()));
    let base4 = (lanes::<_, 4>(Isa::Baseline, &cfg, &laws.0, &t), lanes::<_, 4>(Isa::Baseline, &cfg, &laws.1, &t));
    let mut ran = vec![];
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        assert_eq!(bits(&lanes::<_, 8>(isa, &cfg, &laws.0, &t)), bits(&base4.0), "{isa:?} aogl W = 8");
        assert_eq!(bits(&lanes::<_, 4>(isa, &cfg, &laws.1, &t)), bits(&base4.1), "{isa:?} nlgl W = 4");
        assert_eq!(bits(&lanes::<_, 8>(isa, &cfg, &laws.1, &t)), bits(&base4.1), "{isa:?} nlgl W = 8");
        assert_eq!(bits(&lanes::<_, 16>(isa, &cfg, &laws.0, &t)), bits(&base4.0), "{isa:?} aogl W = 16");
        ran.push(isa);
    }
    eprintln!("instruction sets compared: {ran:?}");
    assert!(ran.contains(&Isa::detect()));
    // Asking for one the CPU lacks is an error, never a fault.
    for isa in Isa::ALL.into_iter().filter(|i| !i.available()) {
        let r = simulate_line_trials::<_, 8>(isa, &cfg, VehicleParams::paper(), &line(), &laws.0, &t);
        assert_eq!(r, Err(LaneError::IsaUnavailable(isa)));
    }
}

/// Largest |difference| of every numeric metric between the lanes and
/// the scalar loop, and the number of trials whose metrics differ at all.
fn compare<L: GuidanceLaw + Clone, S: LaneLaw>(
    cfg: &SimConfig,
    scalar_law: &L,
    lane_law: &S,
    t: &[LineTrial],
) -> (f64, usize) {
    let got = lanes::<_, 8>(Isa::detect(), cfg, lane_law, t);
    let mut worst: f64 = 0.0;
    let mut differ = 0;
    for (g, tr) in got.iter().zip(t) {
        let want = scalar(cfg, scalar_law.clone(), tr);
        differ += usize::from(g.bits() != want.bits());
        for c in METRICS {
            match ((c.get)(g), (c.get)(&want)) {
                (MetricValue::F64(a), MetricValue::F64(b)) => worst = worst.max((a - b).abs()),
                (MetricValue::OptionF64(Some(a)), MetricValue::OptionF64(Some(b))) => worst = worst.max((a - b).abs()),
                (a, b) => assert_eq!(a, b, "{}: counts, statuses and first exits agree exactly", c.name),
            }
        }
    }
    (worst, differ)
}

#[test]
fn lanes_are_the_scalar_loops_bits_over_a_thousand_trials() {
    let cfg = config();
    // ECC 2013 Table I's line setting (q22 = 5).
    let lqr = Lqr::new(1.0, 5.0, 1.0).unwrap();
    let t = trials(1000, 2026, 0);
    for (name, (worst, differ)) in [
        ("aogl", compare(&cfg, &Aogl::default(), &AoglLanes::new(&Aogl::default()), &t)),
        ("nlgl", compare(&cfg, &Nlgl::default(), &NlglLanes::new(&Nlgl::default()), &t)),
        ("lqr", compare(&cfg, &lqr, &LqrLanes::new(&lqr), &t)),
    ] {
        assert_eq!(differ, 0, "{name}: {differ} of 1000 trials differ from the scalar loop (largest {worst:e})");
    }
}

#[test]
fn gusts_are_the_scalar_loops_bits() {
    let cfg = config();
    let t = trials(200, 99, 1);
    assert!(t.iter().all(|x| x.gust.is_some()));
    let air = Nlgl::new(120.0, SpeedReference::Air).unwrap();
    for (name, (worst, differ)) in [
        ("aogl", compare(&cfg, &Aogl::default(), &AoglLanes::new(&Aogl::default()), &t)),
        ("nlgl air", compare(&cfg, &air, &NlglLanes::new(&air), &t)),
        (
            "lqr",
            compare(&cfg, &Lqr::new(1.0, 1.0, 1.0).unwrap(), &LqrLanes::new(&Lqr::new(1.0, 1.0, 1.0).unwrap()), &t),
        ),
    ] {
        assert_eq!(differ, 0, "{name} with gusts: {differ} of 200 trials differ (largest {worst:e})");
    }
    // The gust changes the flight (the comparison is not of calm trials).
    let calm: Vec<LineTrial> = t.iter().map(|x| LineTrial { gust: None, ..*x }).collect();
    let a = lanes::<_, 8>(Isa::Baseline, &cfg, &AoglLanes::new(&Aogl::default()), &t);
    let b = lanes::<_, 8>(Isa::Baseline, &cfg, &AoglLanes::new(&Aogl::default()), &calm);
    assert!(a.iter().zip(&b).filter(|(x, y)| x.effort_u2 != y.effort_u2).count() > 150);
}

#[test]
fn unsupported_setups_are_refused() {
    let t = trials(3, 1, 0);
    let law = AoglLanes::new(&Aogl::default());
    let roll = VehicleParams::paper().with_roll(RollDynamics { time_constant_s: 0.5, bank_limit_rad: None }).unwrap();
    let airspeed = roll
        .with_airspeed_dynamics(AirspeedDynamics {
            time_constant_s: 1.0,
            min_mps: 20.0,
            max_mps: 30.0,
            command: AirspeedCommand::Law,
        })
        .unwrap();
    let r = simulate_line_trials::<_, 4>(Isa::Baseline, &config(), airspeed, &line(), &law, &t);
    assert_eq!(r, Err(LaneError::VehicleDynamics));
    // The roll plant alone is taken; with no bank limit its largest applied
    // u is u_max (to rounding), so dt = 0.3 s (h up to 0.1 rad) is refused.
    assert!(simulate_line_trials::<_, 4>(Isa::Baseline, &config(), roll, &line(), &law, &t).is_ok());
    let r =
        simulate_line_trials::<_, 4>(Isa::Baseline, &SimConfig::new(0.3, 60.0, 4.0).unwrap(), roll, &line(), &law, &t);
    assert!(matches!(r, Err(LaneError::TurnPerStep(h)) if (h - 0.1).abs() < 1e-6), "{r:?}");
    // With a 35° bank limit the same step turns at most g·tan 35°·0.3/25 < 0.1 rad.
    let limited = VehicleParams::paper().with_roll(campaign_roll()).unwrap();
    assert!(
        simulate_line_trials::<_, 4>(
            Isa::Baseline,
            &SimConfig::new(0.3, 60.0, 4.0).unwrap(),
            limited,
            &line(),
            &law,
            &t
        )
        .is_ok()
    );
    // A turbulence series shorter than the trial.
    let short = vec![Vec2::ZERO; 10];
    let tt: Vec<LineTrial> = t.iter().map(|x| LineTrial { turbulence: Some(&short), ..*x }).collect();
    let r = simulate_line_trials::<_, 4>(Isa::Baseline, &config(), VehicleParams::paper(), &line(), &law, &tt);
    assert_eq!(r, Err(LaneError::TurbulenceSeries { len: 10, steps: 6000 }));
    // dt = 0.5 s: h up to 8.33·0.5/25 = 0.167 rad per step.
    let coarse = SimConfig::new(0.5, 60.0, 4.0).unwrap();
    let r = simulate_line_trials::<_, 4>(Isa::Baseline, &coarse, VehicleParams::paper(), &line(), &law, &t);
    assert!(matches!(r, Err(LaneError::TurnPerStep(h)) if (h - 25.0 / 75.0 * 0.5).abs() < 1e-12));
}

/// The three laws that steer an angle (atan/atan2 and wrap_pi on a line),
/// with default and non-default parameters.
fn angle_laws() -> (Vec<VectorField>, Vec<Carrot>, Vec<Plos>) {
    (
        vec![VectorField::default(), VectorField::new(FRAC_PI_2, 0.2, 10.0, 2.0).unwrap()],
        vec![
            Carrot::default(),
            Carrot::new(0.0, 0.2, 0.8, SpeedReference::Ground).unwrap(),
            Carrot::new(30.0, 0.2, 0.42, SpeedReference::Air).unwrap(),
        ],
        vec![
            Plos::default(),
            Plos::new(PlosGains { k1_per_s: 2.0, k2_per_m_s: 0.05 }, PlosGains::ORBIT, 200.0, SpeedReference::Air)
                .unwrap(),
        ],
    )
}

/// `law`'s trials in the lanes at W = 1, 8 and 16 on every available
/// instruction set equal the scalar loop's, bit for bit.
fn all_widths_equal_scalar<G: GuidanceLaw + Clone, S: LaneLaw>(
    name: &str,
    scalar_law: &G,
    lane_law: &S,
    t: &[LineTrial],
) {
    let cfg = config();
    let want: Vec<Vec<u64>> = t.iter().map(|x| scalar(&cfg, scalar_law.clone(), x).bits()).collect();
    assert_lanes_give(name, &cfg, VehicleParams::paper(), &line(), lane_law, t, &want);
}

#[test]
fn angle_laws_are_the_scalar_loops_bits_over_a_thousand_trials_calm_and_gusty() {
    let calm = trials(1000, 17, 0);
    let gusty = trials(1000, 18, 1);
    let (vf, carrot, plos) = angle_laws();
    for (k, t) in [calm, gusty].iter().enumerate() {
        let name = |law: &str| format!("{law} ({})", ["calm", "gusty"][k]);
        all_widths_equal_scalar(&name("vector_field"), &vf[0], &VectorFieldLanes::new(&vf[0]), t);
        all_widths_equal_scalar(&name("carrot"), &carrot[0], &CarrotLanes::new(&carrot[0]), t);
        all_widths_equal_scalar(&name("plos"), &plos[0], &PlosLanes::new(&plos[0]), t);
    }
    // The other parameter sets (δ = 0, the air references) on a shorter set
    // with divergences.
    let (cfg, t) = mixed();
    for law in &vf[1..] {
        assert_eq!(
            bits(&lanes::<_, 8>(Isa::detect(), &cfg, &VectorFieldLanes::new(law), &t)),
            scalar_bits(&cfg, law, &t)
        );
    }
    for law in &carrot[1..] {
        assert_eq!(bits(&lanes::<_, 8>(Isa::detect(), &cfg, &CarrotLanes::new(law), &t)), scalar_bits(&cfg, law, &t));
    }
    for law in &plos[1..] {
        assert_eq!(bits(&lanes::<_, 8>(Isa::detect(), &cfg, &PlosLanes::new(law), &t)), scalar_bits(&cfg, law, &t));
    }
}

fn scalar_bits<G: GuidanceLaw + Clone>(cfg: &SimConfig, law: &G, t: &[LineTrial]) -> Vec<Vec<u64>> {
    t.iter().map(|x| scalar(cfg, law.clone(), x).bits()).collect()
}

/// The same situation as the scalar law's `GuidanceInput` and as a
/// `LaneInput` (both from `Line::locate`, as the two loops build them).
fn both_inputs(line: &Line, p: Vec2, vg: Vec2, heading: Vec2, airspeed: f64) -> (LaneInput, Path) {
    let f = line.locate(p);
    let lane = LaneInput {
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
        airspeed_mps: airspeed,
        dt_s: 0.01,
    };
    (lane, Path::Line(*line))
}

fn scalar_command<G: GuidanceLaw + Clone>(law: &G, path: &Path, x: &LaneInput) -> f64 {
    let input = GuidanceInput {
        path,
        frame: path.locate(x.position_m),
        position_m: x.position_m,
        ground_velocity_mps: x.ground_velocity_mps,
        heading: x.heading,
        airspeed_mps: x.airspeed_mps,
        wind_estimate_mps: x.wind_mps,
        time_s: 0.0,
        dt_s: 0.01,
        leg: None,
    };
    law.clone().command(&input)
}

/// Lines, positions, ground velocities and headings chosen to reach every
/// select of the lane forms: zero, subnormal, huge and infinite ground
/// speed, the vehicle on the carrot's target (δ = 0 on the line), angle
/// differences of exactly ±π and ±2π, far and huge cross-track errors,
/// lines at large angles.
fn awkward_inputs() -> Vec<(Line, LaneInput, Path)> {
    let lines = [
        Line::new(Vec2::ZERO, FRAC_PI_4).unwrap(),
        Line::new(Vec2::new(10.0, -20.0), 0.0).unwrap(),
        Line::new(Vec2::new(-3.0, 4.0), PI).unwrap(),
        Line::new(Vec2::ZERO, -PI).unwrap(),
        Line::new(Vec2::new(1e3, 1e3), -2.9).unwrap(),
        Line::new(Vec2::ZERO, 100.0).unwrap(),
        Line::new(Vec2::ZERO, 4.0 * PI).unwrap(),
        Line::new(Vec2::new(5.0, 5.0), -523_000.123).unwrap(),
    ];
    let offsets = [0.0, -0.0, 1e-300, 3.0, -7.5, 150.0, -400.0, 1e6, -1e12, 1e300];
    let alongs = [0.0, -50.0, 1e4];
    let vgs = [
        Vec2::ZERO,
        Vec2::new(-0.0, 0.0),
        Vec2::new(1e-310, 0.0),
        Vec2::new(0.0, -1e-200),
        Vec2::new(25.0, 0.0),
        Vec2::new(-25.0, 0.0),
        Vec2::new(-25.0, -0.0),
        Vec2::new(3.0, -17.0),
        Vec2::new(0.0, 25.0),
        Vec2::new(1e300, -1e300),
        Vec2::new(f64::INFINITY, 1.0),
    ];
    let headings = [Vec2::new(1.0, 0.0), Vec2::new(-1.0, 0.0), Vec2::new(-1.0, -0.0), Vec2::from_angle(2.5)];
    let mut out = vec![];
    for line in &lines {
        let n = line.tangent().perp();
        for &d in &offsets {
            for &s in &alongs {
                let p = line.origin_m() + line.tangent() * s + n * d;
                for &vg in &vgs {
                    for &h in &headings {
                        let (x, path) = both_inputs(line, p, vg, h, 25.0);
                        out.push((*line, x, path));
                    }
                }
                // The ground velocity along, against and across the line.
                for vg in [line.tangent() * 25.0, line.tangent() * -25.0, n * 25.0, -n * 0.5] {
                    let (x, path) = both_inputs(line, p, vg, line.tangent(), 25.0);
                    out.push((*line, x, path));
                }
            }
        }
    }
    out
}

#[test]
fn angle_law_lane_commands_are_the_scalar_commands_on_awkward_inputs() {
    let (vf, carrot, plos) = angle_laws();
    let inputs = awkward_inputs();
    let mut checked = 0;
    for (line, x, path) in &inputs {
        let check = |name: &str, lane: f64, scalar: f64| {
            assert_eq!(lane.to_bits(), scalar.to_bits(), "{name} on {line:?} at {x:?}: {lane:e} vs {scalar:e}");
        };
        for law in &vf {
            let lanes = VectorFieldLanes::new(law);
            if lanes.supports_line(line) {
                check("vector_field", lanes.command(&mut (), x), scalar_command(law, path, x));
                checked += 1;
            }
        }
        for law in &carrot {
            check("carrot", CarrotLanes::new(law).command(&mut (), x), scalar_command(law, path, x));
        }
        for law in &plos {
            check("plos", PlosLanes::new(law).command(&mut (), x), scalar_command(law, path, x));
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn the_vector_field_lanes_refuse_a_line_at_a_huge_angle() {
    let law = VectorFieldLanes::new(&VectorField::default());
    let far = Line::new(Vec2::ZERO, 1e7).unwrap();
    assert!(!law.supports_line(&far) && law.supports_line(&line()));
    let r =
        simulate_line_trials::<_, 4>(Isa::Baseline, &config(), VehicleParams::paper(), &far, &law, &trials(3, 1, 0));
    assert_eq!(r, Err(LaneError::LineAngle(1e7)));
    // The other lane laws take any line.
    assert!(CarrotLanes::new(&Carrot::default()).supports_line(&far));
    assert!(PlosLanes::new(&Plos::default()).supports_line(&far));
}

/// NPFG at PX4's defaults and with every option that changes a branch of
/// the lane form: the literal heading reference, given airspeeds, the
/// literal regulation sign, no period bounds (τ_φ = 0, or the lower bound
/// off), a damping below ½ (the curved lower bound's test), demands and
/// regulation off.
fn npfg_laws() -> Vec<Npfg> {
    let with = |f: &dyn Fn(&mut NpfgParams)| {
        let mut p = NpfgParams::default();
        f(&mut p);
        Npfg::new(p).unwrap()
    };
    vec![
        Npfg::default(),
        with(&|p| p.heading_reference = HeadingReference::AirspeedReference),
        with(&|p| {
            p.heading_reference = HeadingReference::AirspeedReference;
            p.nominal_airspeed_mps = Some(22.0);
            p.max_airspeed_mps = Some(26.0);
            p.regulation_reference = RegulationReference::Px4Literal;
            p.min_ground_speed_mps = 8.0;
        }),
        with(&|p| {
            p.heading_reference = HeadingReference::AirspeedReference;
            p.enable_min_ground_speed = false;
            p.enable_track_keeping = false;
        }),
        with(&|p| {
            p.heading_reference = HeadingReference::AirspeedReference;
            p.enable_min_ground_speed = false;
            p.enable_track_keeping = false;
            p.regulation_reference = RegulationReference::Px4Literal;
        }),
        with(&|p| {
            p.heading_reference = HeadingReference::AirspeedReference;
            p.enable_wind_excess_regulation = false;
            p.nominal_airspeed_mps = Some(30.0);
        }),
        with(&|p| p.roll_time_constant_s = 0.0),
        with(&|p| {
            p.enable_period_lower_bound = false;
            p.period_s = 6.0;
        }),
        with(&|p| {
            p.damping = 0.4;
            p.roll_time_constant_s = 2.0;
            p.period_safety_factor = 2.5;
            p.enable_track_keeping = false;
        }),
    ]
}

/// L1's presets with the optional fallbacks and other gains (the integrator
/// on PX4, a stronger one on ArduPilot, ArduPilot without it).
fn l1_variants() -> Vec<L1> {
    vec![
        L1::from_preset(L1Preset::Px4).with_air_velocity_fallback(true),
        L1::from_preset(L1Preset::Ardupilot).with_moving_forwards_fallback(true),
        L1::from_preset(L1Preset::Ardupilot).with_air_velocity_fallback(true).with_moving_forwards_fallback(true),
        L1::new(L1Preset::Ardupilot, Some(9.0), Some(0.6)).unwrap().with_xtrack_i_gain(0.1).unwrap(),
        L1::new(L1Preset::Px4, Some(30.0), Some(1.2)).unwrap().with_xtrack_i_gain(0.05).unwrap(),
        L1::from_preset(L1Preset::Ardupilot).with_xtrack_i_gain(0.0).unwrap(),
    ]
}

#[test]
fn npfg_is_the_scalar_loops_bits_over_a_thousand_trials_calm_and_gusty() {
    let laws = npfg_laws();
    for (k, t) in [trials(1000, 31, 0), trials(1000, 32, 1)].iter().enumerate() {
        let name = format!("npfg ({})", ["calm", "gusty"][k]);
        all_widths_equal_scalar(&name, &laws[0], &NpfgLanes::new(&laws[0]), t);
    }
    // Winds up to 1.3 V_a (excess wind: the run-away mitigation and the
    // regulation branches) for every parameter set, with divergences.
    let strong = trials_in_wind(200, 33, 2, 32.5);
    let cfg = config().with_divergence_limit(200.0).unwrap();
    for (i, law) in laws.iter().enumerate() {
        let got = lanes::<_, 16>(Isa::detect(), &cfg, &NpfgLanes::new(law), &strong);
        assert_eq!(bits(&got), scalar_bits(&cfg, law, &strong), "npfg law {i} in strong wind");
        let (cfg, t) = mixed();
        let got = lanes::<_, 8>(Isa::detect(), &cfg, &NpfgLanes::new(law), &t);
        assert_eq!(bits(&got), scalar_bits(&cfg, law, &t), "npfg law {i} (mixed)");
    }
    // The strong-wind set is not vacuous: some trials diverge, some hold the line.
    let m = lanes::<_, 16>(Isa::detect(), &cfg, &NpfgLanes::new(&laws[0]), &strong);
    assert!(m.iter().any(|m| m.status == TrialStatus::Diverged));
    assert!(m.iter().filter(|m| m.status == TrialStatus::Ok).count() > 50);
}

#[test]
fn npfg_lane_commands_are_the_scalar_commands_on_awkward_inputs() {
    let laws = npfg_laws();
    let lanes: Vec<NpfgLanes> = laws.iter().map(NpfgLanes::new).collect();
    // Still air, light, at and above the airspeed (25 m/s), along and
    // against the line, a subnormal and a huge wind.
    let winds = |t: Vec2| {
        [
            Vec2::ZERO,
            Vec2::new(3.0, -4.0),
            Vec2::new(-20.0, 5.0),
            t * -25.0,
            t * -26.0,
            t * 24.0,
            t.perp() * 30.0,
            Vec2::new(-40.0, 10.0),
            Vec2::new(1e-310, 0.0),
            Vec2::new(1e300, -1e300),
        ]
    };
    let mut checked = 0;
    for (line, x, path) in awkward_inputs() {
        for wind in winds(line.tangent()) {
            let x = LaneInput { wind_mps: wind, ..x };
            for (law, lane) in laws.iter().zip(&lanes) {
                let (a, b) = (lane.command(&mut (), &x), scalar_command(law, &path, &x));
                assert_eq!(a.to_bits(), b.to_bits(), "{law:?} on {line:?} at {x:?}: {a:e} vs {b:e}");
                checked += 1;
            }
        }
    }
    assert!(checked > 500_000, "{checked}");
}

#[test]
fn l1_is_the_scalar_loops_bits_over_a_thousand_trials_calm_and_gusty() {
    let calm = trials(1000, 27, 0);
    let gusty = trials(1000, 28, 1);
    for (k, t) in [calm, gusty].iter().enumerate() {
        for preset in [L1Preset::Px4, L1Preset::Ardupilot] {
            let law = L1::from_preset(preset);
            let name = format!("l1 {preset:?} ({})", ["calm", "gusty"][k]);
            all_widths_equal_scalar(&name, &law, &L1Lanes::new(&law), t);
        }
    }
    // The variants on the shorter set with divergences, at W = 1, 8 and 16.
    let (cfg, t) = mixed();
    for law in l1_variants() {
        let want = scalar_bits(&cfg, &law, &t);
        let lane = L1Lanes::new(&law);
        assert_eq!(bits(&lanes::<_, 1>(Isa::detect(), &cfg, &lane, &t)), want, "{law:?} W = 1");
        assert_eq!(bits(&lanes::<_, 8>(Isa::detect(), &cfg, &lane, &t)), want, "{law:?} W = 8");
        assert_eq!(bits(&lanes::<_, 16>(Isa::Baseline, &cfg, &lane, &t)), want, "{law:?} W = 16");
    }
}

#[test]
fn l1_lanes_carry_the_integrator_and_ignore_it_once_diverged() {
    // The integrator changes ArduPilot's flights (the state is not vacuous).
    let cfg = config();
    let t = trials(64, 31, 2);
    let on = lanes::<_, 16>(Isa::detect(), &cfg, &L1Lanes::new(&L1::from_preset(L1Preset::Ardupilot)), &t);
    let off_law = L1::from_preset(L1Preset::Ardupilot).with_xtrack_i_gain(0.0).unwrap();
    let off = lanes::<_, 16>(Isa::detect(), &cfg, &L1Lanes::new(&off_law), &t);
    assert!(on.iter().zip(&off).filter(|(a, b)| a.bits() != b.bits()).count() > 50);
    // Trials that diverge early share groups with ones that fly to the end.
    let (cfg, t) = mixed();
    let law = L1::from_preset(L1Preset::Ardupilot);
    let got = lanes::<_, 8>(Isa::detect(), &cfg, &L1Lanes::new(&law), &t);
    assert!(got.iter().any(|m| m.status == TrialStatus::Diverged));
    assert!(got.iter().filter(|m| m.status == TrialStatus::Ok).count() > 10);
    assert_eq!(bits(&got), scalar_bits(&cfg, &law, &t));
}

/// turbulence-line's roll plant (Stastny's test bed: τ_φ = 0.5 s, 35°).
fn campaign_roll() -> RollDynamics {
    RollDynamics { time_constant_s: 0.5, bank_limit_rad: Some(35f64.to_radians()) }
}

/// Trial `k`'s Dryden turbulence at 100 m, moderate and severe in turn,
/// its u axis along the mean wind (as the campaign builds it).
fn dryden(k: usize, wind: Vec2, cfg: &SimConfig) -> DrydenTurbulence<SplitMixGaussian> {
    let severity = [Severity::Moderate, Severity::Severe][k % 2];
    let p = DrydenParams::low_altitude(100.0, severity.w20_mps(), 25.0);
    let (u, v) = (SplitMixGaussian::new(2 * k as u64 + 1), SplitMixGaussian::new(2 * k as u64 + 2));
    DrydenTurbulence::new(p, cfg.dt_s(), wind.angle(), u, v).unwrap()
}

/// The scalar loop on one trial with the campaign's full wind model
/// (`TrialWind`: mean, the gust, the turbulence) and `vehicle`.
fn scalar_trial<L: GuidanceLaw>(
    cfg: &SimConfig,
    vehicle: VehicleParams,
    mut law: L,
    t: &LineTrial,
    turbulence: Option<DrydenTurbulence<SplitMixGaussian>>,
) -> TrialMetrics {
    let mut w = TrialWind::new(MeanWind::Steady(t.wind_mps), t.gust.into_iter().collect(), turbulence, None);
    simulate(cfg, vehicle, &Path::Line(line()), &mut law, &mut w, t.initial, &mut NoRecord)
}

/// `law` on `t` (with trial k's turbulence where `turbulent`) for `vehicle`:
/// the lanes at W = 1, 8 and 16 on every available instruction set equal
/// the scalar loop, bit for bit. Returns the scalar metrics.
fn lanes_equal_scalar_with<G: GuidanceLaw + Clone, S: LaneLaw>(
    name: &str,
    cfg: &SimConfig,
    vehicle: VehicleParams,
    scalar_law: &G,
    lane_law: &S,
    base: &[LineTrial],
    turbulent: bool,
) -> Vec<TrialMetrics> {
    let models: Vec<Option<DrydenTurbulence<SplitMixGaussian>>> =
        base.iter().enumerate().map(|(k, x)| turbulent.then(|| dryden(k, x.wind_mps, cfg))).collect();
    let series: Vec<Option<Vec<Vec2>>> =
        models.iter().map(|m| m.clone().map(|mut m| m.velocity_series(cfg.dt_s(), cfg.steps()))).collect();
    let t: Vec<LineTrial> =
        base.iter().zip(&series).map(|(x, s)| LineTrial { turbulence: s.as_deref(), ..*x }).collect();
    let want: Vec<TrialMetrics> =
        t.iter().zip(&models).map(|(x, m)| scalar_trial(cfg, vehicle, scalar_law.clone(), x, m.clone())).collect();
    let want_bits = bits(&want);
    assert_lanes_give(name, cfg, vehicle, &line(), lane_law, &t, &want_bits);
    want
}

#[test]
fn roll_lag_and_turbulence_are_the_scalar_loops_bits_over_a_thousand_trials() {
    let cfg = config();
    let rolling = VehicleParams::paper().with_roll(campaign_roll()).unwrap();
    let calm = trials(1000, 41, 0);
    let gusty = trials(1000, 42, 1);
    let aogl = Aogl::default();
    let nlgl = Nlgl::default();
    let mut flown = vec![];
    for (what, vehicle, t, turbulent) in [
        ("roll", rolling, &calm, false),
        ("roll + gusts", rolling, &gusty, false),
        ("turbulence", VehicleParams::paper(), &calm, true),
        ("turbulence + gusts", VehicleParams::paper(), &gusty, true),
        ("roll + turbulence", rolling, &calm, true),
        ("roll + turbulence + gusts", rolling, &gusty, true),
    ] {
        let a = lanes_equal_scalar_with(
            &format!("aogl, {what}"),
            &cfg,
            vehicle,
            &aogl,
            &AoglLanes::new(&aogl),
            t,
            turbulent,
        );
        let n = lanes_equal_scalar_with(
            &format!("nlgl, {what}"),
            &cfg,
            vehicle,
            &nlgl,
            &NlglLanes::new(&nlgl),
            t,
            turbulent,
        );
        flown.push((what, a, n));
    }
    // Not vacuous: the roll plant and the turbulence change every flight.
    let paper_calm =
        lanes_equal_scalar_with("aogl", &cfg, VehicleParams::paper(), &aogl, &AoglLanes::new(&aogl), &calm, false);
    for (what, a, _) in &flown {
        if !what.contains("gusts") {
            let moved = a.iter().zip(&paper_calm).filter(|(x, y)| x.effort_u2 != y.effort_u2).count();
            assert!(moved > 990, "{what}: {moved} of 1000 trials moved");
        }
    }
    // The roll plant saturates the bank in some trials (the clamp is reached).
    assert!(flown[0].1.iter().any(|m| m.saturated_fraction > 0.0));
}

#[test]
fn roll_variants_and_divergence_are_the_scalar_loops_bits() {
    // τ = 0 (the bank is the command), no bank limit, a short lag, with
    // divergences (the 60 m limit of `mixed`) and turbulence.
    let (cfg, t) = mixed();
    let aogl = Aogl::default();
    let nlgl = Nlgl::default();
    for roll in [
        RollDynamics { time_constant_s: 0.0, bank_limit_rad: None },
        RollDynamics { time_constant_s: 0.0, bank_limit_rad: Some(0.2) },
        RollDynamics { time_constant_s: 0.5, bank_limit_rad: None },
        RollDynamics { time_constant_s: 0.003, bank_limit_rad: Some(1.5) },
        RollDynamics { time_constant_s: 2.0, bank_limit_rad: Some(1e-3) },
    ] {
        let vehicle = VehicleParams::paper().with_roll(roll).unwrap();
        for turbulent in [false, true] {
            let name = format!("{roll:?}, turbulence {turbulent}");
            let a = lanes_equal_scalar_with(&name, &cfg, vehicle, &aogl, &AoglLanes::new(&aogl), &t, turbulent);
            lanes_equal_scalar_with(&name, &cfg, vehicle, &nlgl, &NlglLanes::new(&nlgl), &t, turbulent);
            assert!(a.iter().any(|m| m.status == TrialStatus::Diverged), "{name}");
        }
    }
}

#[test]
fn the_turbulence_series_is_what_the_trial_wind_adds_at_every_step_and_the_final_state() {
    let cfg = SimConfig::new(0.01, 30.0, 4.0).unwrap();
    let mean = Vec2::new(3.0, -4.0);
    let mut turbulence = dryden(1, mean, &cfg);
    let series = turbulence.velocity_series(cfg.dt_s(), cfg.steps());
    assert_eq!(series.len() as u64, cfg.steps() + 1);
    let mut w: TrialWind<SplitMixGaussian> = TrialWind::new(MeanWind::Steady(mean), vec![], Some(turbulence), None);
    assert_eq!(w.turbulence_series(&cfg).as_deref(), Some(&series[..]));
    w.reset();
    for (k, s) in series.iter().enumerate() {
        let got = w.wind_mps(k as f64 * cfg.dt_s(), Vec2::ZERO);
        assert_eq!(got, mean + *s, "step {k}");
    }
}

/// A law that always asks for the same command, as a lane law and as a
/// scalar one.
#[derive(Debug, Clone, Copy)]
struct Constant(f64);
impl LaneLaw for Constant {
    type State = ();

    fn command(&self, _: &mut (), _x: &LaneInput) -> f64 {
        self.0
    }
}
impl GuidanceLaw for Constant {
    fn name(&self) -> &'static str {
        "constant"
    }
    fn command(&mut self, _input: &GuidanceInput<'_>) -> f64 {
        self.0
    }
}

#[test]
fn awkward_commands_through_the_roll_plant_are_the_scalar_bits() {
    // NaN (clipped to −u_max), ±∞, ±0, subnormal, tiny, exactly ±u_max and
    // just beyond, through the clamp (35° and 1e-3 rad), no limit and τ = 0.
    let cfg = SimConfig::new(0.01, 5.0, 4.0).unwrap();
    let umax = VehicleParams::paper().u_max_mps2();
    let commands = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.0,
        -0.0,
        1e-310,
        -5e-324,
        1e-12,
        umax,
        -umax,
        umax * (1.0 + f64::EPSILON),
        3.7,
        -1e300,
    ];
    let t = trials(3, 5, 0);
    for roll in [
        campaign_roll(),
        RollDynamics { time_constant_s: 0.5, bank_limit_rad: Some(1e-3) },
        RollDynamics { time_constant_s: 0.5, bank_limit_rad: None },
        RollDynamics { time_constant_s: 0.0, bank_limit_rad: None },
    ] {
        let vehicle = VehicleParams::paper().with_roll(roll).unwrap();
        for &c in &commands {
            let name = format!("u = {c:e}, {roll:?}");
            lanes_equal_scalar_with(&name, &cfg, vehicle, &Constant(c), &Constant(c), &t, true);
        }
    }
}
