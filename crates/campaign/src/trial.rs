//! One trial: draw its inputs once, fly every law through the same conditions.

use crate::sampling::{CampaignNavigation, CampaignWind, SampleError, TrialInputs};
use crate::spec::Campaign;
use crosswind_sim::requirement::TrialMonitors;
use crosswind_sim::{
    Course, GaussianSource, InitialState, MissionMetrics, Navigation, NoRecord, Observer, TrialMetrics, WindModel,
    simulate_course_lanes_observed, simulate_course_with_navigation,
};

/// The inputs of a trial, each law's metrics and each law's requirement
/// margins, in the campaign's law order.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    pub inputs: TrialInputs,
    pub metrics: Vec<TrialMetrics>,
    /// `margins[law][r]` = ρ(φ_r, 0) of requirement r (campaign order) for that law's flight.
    pub margins: Vec<Vec<f64>>,
    /// Each law's mission metrics, in law order (empty unless the campaign flies a mission).
    pub missions: Vec<MissionMetrics>,
}

/// What the campaign's trials follow: its path, or its mission.
pub fn course(campaign: &Campaign) -> Course<'_> {
    match &campaign.mission {
        Some(m) => Course::Mission(&m.mission),
        None => Course::Path(&campaign.path),
    }
}

/// The monitors of the campaign's requirements, sized for its trials.
pub fn trial_monitors(campaign: &Campaign) -> TrialMonitors {
    TrialMonitors::new(campaign.requirements.iter().map(|r| &r.formula), &campaign.sim, campaign.sim.band_m())
        // Every formula was discretised for this configuration when the campaign was validated.
        .unwrap_or_else(|e| unreachable!("requirements validated at load: {e}"))
}

/// The implicit band requirement's margin from the metrics: ρ(always
/// (abs(d) <= band), 0) = band − max |d| over the K + 1 samples = band −
/// peak (the same subtraction of the same numbers, so the same bits).
pub(crate) fn band_margin(campaign: &Campaign, m: &TrialMetrics) -> f64 {
    campaign.sim.band_m() - m.peak_abs_error_m
}

/// ρ(φ, 0) of each monitor (a monitor always sees the final state, so it has a value).
pub(crate) fn margins(monitors: &mut TrialMonitors) -> Vec<f64> {
    monitors.margins().map(|m| m.unwrap_or(f64::NAN)).collect()
}

/// Runs trial `trial` of `campaign` for every law.
pub fn run_trial(campaign: &Campaign, trial: u64) -> Result<TrialResult, SampleError> {
    run_inputs(campaign, TrialInputs::draw(campaign, trial))
}

/// Flies every law through the given inputs (drawn by any source; the noise
/// streams come from the campaign's seed and `inputs.trial`).
pub fn run_inputs(campaign: &Campaign, inputs: TrialInputs) -> Result<TrialResult, SampleError> {
    let wind = inputs.wind_model(campaign)?;
    let nav = inputs.navigation_model(campaign)?;
    fly_every_law(campaign, inputs, wind, nav)
}

/// The white noise of a trial's models (turbulence, navigation errors), one
/// source per stream purpose.
#[derive(Debug, Clone)]
pub struct Noise<G> {
    pub turb_u: G,
    pub turb_v: G,
    pub nav_position: G,
    pub nav_velocity: G,
}

/// [`run_inputs`] with the white noise taken from `noise` instead of the
/// trial's streams (the estimate's standard normal vector, `normal_space`).
pub fn run_inputs_with_noise<G: GaussianSource + Clone>(
    campaign: &Campaign,
    inputs: TrialInputs,
    noise: Noise<G>,
) -> Result<TrialResult, SampleError> {
    let wind = inputs.wind_model_with(campaign, noise.turb_u, noise.turb_v)?;
    let nav = inputs.navigation_model_with(campaign, noise.nav_position, noise.nav_velocity)?;
    fly_every_law(campaign, inputs, wind, nav)
}

fn fly_every_law<W: WindModel, N: Navigation>(
    campaign: &Campaign,
    inputs: TrialInputs,
    mut wind: W,
    mut nav: N,
) -> Result<TrialResult, SampleError> {
    let initial = inputs.initial_state(campaign);
    // Monitors only for named requirements: the implicit one is read off the metrics.
    let mut monitors = (!campaign.implicit_band_only()).then(|| trial_monitors(campaign));
    let mut metrics = Vec::with_capacity(campaign.laws.len());
    let mut per_law = Vec::with_capacity(campaign.laws.len());
    let mut missions = Vec::new();
    for k in 0..campaign.laws.len() {
        let ((m, mission), margins) = match monitors.as_mut() {
            None => {
                let m = fly(campaign, k, &mut wind, &mut nav, initial, &mut NoRecord);
                let margin = band_margin(campaign, &m.0);
                (m, vec![margin])
            }
            Some(monitors) => {
                monitors.reset();
                let m = fly(campaign, k, &mut wind, &mut nav, initial, &mut monitors.observer(NoRecord));
                (m, margins(monitors))
            }
        };
        metrics.push(m);
        missions.extend(mission);
        per_law.push(margins);
    }
    Ok(TrialResult { inputs, metrics, margins: per_law, missions })
}

/// One law through one trial's conditions; `wind` and `nav` are reset by the
/// loop, so the same instances serve every law (common random numbers).
pub(crate) fn fly<W: WindModel, N: Navigation, O: Observer>(
    campaign: &Campaign,
    law_index: usize,
    wind: &mut W,
    nav: &mut N,
    initial: InitialState,
    observer: &mut O,
) -> (TrialMetrics, Option<MissionMetrics>) {
    let mut law = campaign.laws[law_index].prototype.clone();
    simulate_course_with_navigation(
        &campaign.sim,
        campaign.vehicle,
        course(campaign),
        &mut law,
        wind,
        nav,
        initial,
        observer,
    )
}

/// Trials flown in lock-step by [`run_trial_group`].
pub const LANES: usize = 4;

/// Runs trials `first .. first + count` for every law, [`LANES`] trials at a
/// time in lock-step (bit-identical to [`run_trial`], which a test checks;
/// only faster, see `simulate_lanes`).
pub fn run_trial_group(campaign: &Campaign, first: u64, count: u64) -> Result<Vec<TrialResult>, SampleError> {
    if count as usize != LANES {
        return (first..first + count).map(|t| run_trial(campaign, t)).collect();
    }
    run_input_group(campaign, std::array::from_fn(|i| TrialInputs::draw(campaign, first + i as u64)))
}

/// [`run_inputs`] for [`LANES`] sets of inputs in lock-step (bit-identical to
/// flying each alone).
pub fn run_input_group(campaign: &Campaign, inputs: [TrialInputs; LANES]) -> Result<Vec<TrialResult>, SampleError> {
    let initial = std::array::from_fn(|i| inputs[i].initial_state(campaign));
    let [w0, w1, w2, w3] = &inputs;
    let mut winds: [CampaignWind; LANES] =
        [w0.wind_model(campaign)?, w1.wind_model(campaign)?, w2.wind_model(campaign)?, w3.wind_model(campaign)?];
    let mut navs: [CampaignNavigation; LANES] = [
        w0.navigation_model(campaign)?,
        w1.navigation_model(campaign)?,
        w2.navigation_model(campaign)?,
        w3.navigation_model(campaign)?,
    ];
    let mut monitors: Option<[TrialMonitors; LANES]> =
        (!campaign.implicit_band_only()).then(|| std::array::from_fn(|_| trial_monitors(campaign)));
    let mut per_law = Vec::with_capacity(campaign.laws.len());
    let mut margins_per_law: Vec<[Vec<f64>; LANES]> = Vec::with_capacity(campaign.laws.len());
    let mut missions_per_law: Vec<[Option<MissionMetrics>; LANES]> = Vec::with_capacity(campaign.laws.len());
    for k in 0..campaign.laws.len() {
        let (flown, margins) = match monitors.as_mut() {
            None => {
                let m = fly_group(campaign, k, &mut winds, &mut navs, &initial, &mut [NoRecord; LANES]);
                let margins = std::array::from_fn(|i| vec![band_margin(campaign, &m[i].0)]);
                (m, margins)
            }
            Some(monitors) => {
                monitors.iter_mut().for_each(TrialMonitors::reset);
                let [m0, m1, m2, m3] = monitors;
                let mut observers =
                    [m0.observer(NoRecord), m1.observer(NoRecord), m2.observer(NoRecord), m3.observer(NoRecord)];
                let m = fly_group(campaign, k, &mut winds, &mut navs, &initial, &mut observers);
                drop(observers);
                (m, std::array::from_fn(|i| margins(&mut monitors[i])))
            }
        };
        let [f0, f1, f2, f3] = flown;
        per_law.push([f0.0, f1.0, f2.0, f3.0]);
        missions_per_law.push([f0.1, f1.1, f2.1, f3.1]);
        margins_per_law.push(margins);
    }
    Ok(inputs
        .into_iter()
        .enumerate()
        .map(|(i, inputs)| TrialResult {
            inputs,
            metrics: per_law.iter().map(|m| m[i]).collect(),
            margins: margins_per_law.iter_mut().map(|m| std::mem::take(&mut m[i])).collect(),
            missions: missions_per_law.iter_mut().filter_map(|m| m[i].take()).collect(),
        })
        .collect())
}

/// One law through [`LANES`] trials' conditions in lock-step (bit-identical
/// to [`fly`] on each); the winds and navigations are reset by the loop.
pub(crate) fn fly_group<O: Observer>(
    campaign: &Campaign,
    law_index: usize,
    winds: &mut [CampaignWind; LANES],
    navs: &mut [CampaignNavigation; LANES],
    initial: &[InitialState; LANES],
    observers: &mut [O; LANES],
) -> [(TrialMetrics, Option<MissionMetrics>); LANES] {
    let mut laws = std::array::from_fn(|_| campaign.laws[law_index].prototype.clone());
    simulate_course_lanes_observed(
        &campaign.sim,
        campaign.vehicle,
        course(campaign),
        &mut laws,
        winds,
        navs,
        initial,
        observers,
    )
}

/// Re-runs one law of one trial with an observer (for replays and plots).
pub fn replay_law<O: Observer>(
    campaign: &Campaign,
    trial: u64,
    law_index: usize,
    observer: &mut O,
) -> Result<TrialMetrics, SampleError> {
    Ok(replay_law_mission(campaign, trial, law_index, observer)?.0)
}

/// [`replay_law`] with the flight's mission metrics (None for a plain path).
pub fn replay_law_mission<O: Observer>(
    campaign: &Campaign,
    trial: u64,
    law_index: usize,
    observer: &mut O,
) -> Result<(TrialMetrics, Option<MissionMetrics>), SampleError> {
    let inputs = TrialInputs::draw(campaign, trial);
    let (mut wind, mut nav) = (inputs.wind_model(campaign)?, inputs.navigation_model(campaign)?);
    Ok(fly(campaign, law_index, &mut wind, &mut nav, inputs.initial_state(campaign), observer))
}

/// [`replay_law`] for given inputs and white noise (an estimate's sample,
/// `crosswind replay DIR --sample K`): the flight [`run_inputs_with_noise`]
/// makes for law `law_index`, with an observer.
pub fn replay_law_with_noise<G: GaussianSource + Clone, O: Observer>(
    campaign: &Campaign,
    inputs: &TrialInputs,
    noise: Noise<G>,
    law_index: usize,
    observer: &mut O,
) -> Result<TrialMetrics, SampleError> {
    let mut wind = inputs.wind_model_with(campaign, noise.turb_u, noise.turb_v)?;
    let mut nav = inputs.navigation_model_with(campaign, noise.nav_position, noise.nav_velocity)?;
    Ok(fly(campaign, law_index, &mut wind, &mut nav, inputs.initial_state(campaign), observer).0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crosswind_sim::TrialMetrics;

    #[test]
    fn lock_step_groups_equal_single_trials() {
        let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../campaigns/ci-smoke.toml"));
        let campaign = Campaign::load(path).unwrap();
        let group = run_trial_group(&campaign, 8, LANES as u64).unwrap();
        for (i, r) in group.iter().enumerate() {
            assert_eq!(*r, run_trial(&campaign, 8 + i as u64).unwrap(), "trial {}", 8 + i);
        }
        // And replaying one law of one trial gives the same metrics.
        let m = replay_law(&campaign, 10, 1, &mut NoRecord).unwrap();
        assert_eq!(m, group[2].metrics[1]);
    }

    fn load(name: &str) -> Campaign {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns").join(name);
        Campaign::load(&path).unwrap()
    }

    #[test]
    fn turbulent_trials_replay_for_every_law_and_in_lock_step() {
        use crosswind_sim::WindModel;
        let campaign = load("turbulence-line.toml");
        // Lanes and single trials agree with turbulence, gusts and roll lag on.
        let group = run_trial_group(&campaign, 4, LANES as u64).unwrap();
        for (i, r) in group.iter().enumerate() {
            assert_eq!(*r, run_trial(&campaign, 4 + i as u64).unwrap(), "trial {}", 4 + i);
        }
        // Common random numbers: the wind history after a reset (what the
        // next law sees) is the same, and it is turbulent.
        let inputs = TrialInputs::draw(&campaign, 5);
        let mut w = inputs.wind_model(&campaign).unwrap();
        let dt = campaign.sim.dt_s();
        let first: Vec<_> = (0..3000).map(|k| w.wind_mps(k as f64 * dt, crosswind_core::Vec2::ZERO)).collect();
        w.reset();
        let again: Vec<_> = (0..3000).map(|k| w.wind_mps(k as f64 * dt, crosswind_core::Vec2::ZERO)).collect();
        assert_eq!(first, again);
        let mean = crosswind_core::Vec2::from_polar(inputs.wind_speed_mps, inputs.wind_dir_deg.to_radians());
        assert!(first.iter().any(|v| (*v - mean).norm() > 0.5));
        // Severity alternates with the trial index; σ_u at 100 m from MIL-F-8785C's
        // low-altitude forms: 0.1·W20/(0.177 + 0.000823·h_ft)^0.4 with W20 = 30 / 45 kt.
        let t4 = TrialInputs::draw(&campaign, 4).turbulence.unwrap();
        let t5 = inputs.turbulence.unwrap();
        assert_eq!(t4.severity, Some(crosswind_sim::Severity::Moderate));
        assert_eq!(t5.severity, Some(crosswind_sim::Severity::Severe));
        assert!((t4.params.sigma_u_mps - 2.130).abs() < 1e-3 && (t5.params.sigma_u_mps - 3.195).abs() < 1e-3);
        // Another trial has another realisation.
        let mut other = TrialInputs::draw(&campaign, 7).wind_model(&campaign).unwrap();
        let o: Vec<_> = (0..3000).map(|k| other.wind_mps(k as f64 * dt, crosswind_core::Vec2::ZERO)).collect();
        assert_ne!(first, o);
    }

    #[test]
    fn wind_estimate_campaign_draws_its_errors_and_runs() {
        let campaign = load("wind-estimate-error.toml");
        let r = run_trial(&campaign, 3).unwrap();
        let e = r.inputs.wind_estimate.unwrap();
        assert!((0.7..=1.3).contains(&e.scale) && (-30.0..=30.0).contains(&e.direction_bias_deg));
        assert!((0.0..=5.0).contains(&e.lag_s));
        let ramp = r.inputs.wind_ramp.unwrap();
        assert!((15.0..=20.0).contains(&ramp.to_speed_mps) && ramp.duration_s == 15.0);
        assert_eq!(r.metrics.len(), 3);
        assert_eq!(run_trial_group(&campaign, 0, LANES as u64).unwrap()[3], run_trial(&campaign, 3).unwrap());
        // With a perfect estimate NPFG flies differently (the estimate reaches the law).
        let text = campaign.source_text.replace(
            "scale = { dist = \"uniform\", min = 0.7, max = 1.3 }\ndirection_bias_deg = { dist = \"uniform\", min = -30.0, max = 30.0 }\nlag_s = { dist = \"uniform\", min = 0.0, max = 5.0 }",
            "",
        );
        assert_ne!(text, campaign.source_text);
        let perfect = Campaign::from_text(&text, &campaign.source_path).unwrap();
        let p = run_trial(&perfect, 3).unwrap();
        assert_eq!(p.inputs.wind_estimate.unwrap().scale, 1.0);
        assert_ne!(p.metrics[0], r.metrics[0], "NPFG must see the estimate");
        assert_eq!(p.metrics[1], r.metrics[1], "AOGL ignores the estimate");
    }

    #[test]
    fn optional_inputs_are_validated_with_key_paths() {
        let base = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/turbulence-line.toml"),
        )
        .unwrap();
        let p = std::path::Path::new("t.toml");
        let err = |text: String| Campaign::from_text(&text, p).unwrap_err().to_string();
        let e = err(base.replace("severity = [\"moderate\", \"severe\"]", "severity = \"moderate\"\nsigma_mps = 1.0"));
        assert!(e.contains("turbulence"), "{e}");
        let e = err(base.replace("altitude_m = 100.0", "altitude_m = -1.0"));
        assert!(e.contains("turbulence.altitude_m"), "{e}");
        let e = err(base.replace("bank_limit_deg = 35.0", "bank_limit_deg = 95.0"));
        assert!(e.contains("vehicle.roll.bank_limit_deg"), "{e}");
        let e = err(base.replace(
            "severity = [\"moderate\", \"severe\"]",
            "sigma_mps = { dist = \"uniform\", min = -1.0, max = 1.0 }",
        ));
        assert!(e.contains("turbulence.sigma_mps"), "{e}");
        let e = err(format!("{base}\n[wind_schedule]\ntype = \"redraw\"\nperiod_s = 0.0\n"));
        assert!(e.contains("wind_schedule.period_s"), "{e}");
    }

    #[test]
    fn redraw_segments_follow_the_period() {
        let base = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/ci-smoke.toml"),
        )
        .unwrap();
        let c = Campaign::from_text(
            &format!("{base}\n[wind_schedule]\ntype = \"redraw\"\nperiod_s = 7.0\n"),
            std::path::Path::new("r.toml"),
        )
        .unwrap();
        // 30 s / 7 s → 5 segments: the first is the [sample] draw, four re-draws.
        let inp = TrialInputs::draw(&c, 2);
        assert_eq!(inp.wind_segments.len(), 4);
        // The first segment's draw is unchanged by the schedule (own purposes).
        let plain = Campaign::from_text(&base, std::path::Path::new("p.toml")).unwrap();
        assert_eq!(TrialInputs::draw(&plain, 2).wind_speed_mps, inp.wind_speed_mps);
        use crosswind_sim::WindModel;
        let mut w = inp.wind_model(&c).unwrap();
        let seg1 = crosswind_core::Vec2::from_polar(inp.wind_segments[0].0, inp.wind_segments[0].1.to_radians());
        let z = crosswind_core::Vec2::ZERO;
        // Compare the mean part (the gusts subtracted).
        let g: crosswind_core::Vec2 = w.gusts.iter().map(|g| g.velocity_mps(7.0)).fold(z, |a, b| a + b);
        assert!((w.wind_mps(7.0, z) - g - seg1).norm() < 1e-12);
        let g: crosswind_core::Vec2 = w.gusts.iter().map(|g| g.velocity_mps(6.99)).fold(z, |a, b| a + b);
        let seg0 = crosswind_core::Vec2::from_polar(inp.wind_speed_mps, inp.wind_dir_deg.to_radians());
        assert!((w.wind_mps(6.99, z) - g - seg0).norm() < 1e-12);
    }

    fn smoke_text() -> String {
        std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/ci-smoke.toml"))
            .unwrap()
    }

    #[test]
    fn navigation_noise_reaches_the_laws_and_is_common_to_them() {
        let base = smoke_text();
        let noisy = Campaign::from_text(
            &format!(
                "{base}\n[navigation]\nposition_sigma_m = {{ dist = \"uniform\", min = 1.0, max = 3.0 }}\nvelocity_sigma_mps = 0.3\ncorrelation_s = 1.0\n"
            ),
            std::path::Path::new("n.toml"),
        )
        .unwrap();
        let plain = Campaign::from_text(&base, std::path::Path::new("p.toml")).unwrap();
        let (r, p) = (run_trial(&noisy, 6).unwrap(), run_trial(&plain, 6).unwrap());
        let n = r.inputs.navigation.unwrap();
        assert!((1.0..=3.0).contains(&n.position_sigma_m) && n.velocity_sigma_mps == 0.3 && n.correlation_s == 1.0);
        // The wind and start of the trial are unchanged; the flights are not.
        assert_eq!(
            (r.inputs.wind_speed_mps, r.inputs.offset_cross_m),
            (p.inputs.wind_speed_mps, p.inputs.offset_cross_m)
        );
        for k in 0..3 {
            assert_ne!(r.metrics[k], p.metrics[k], "law {k} did not see the noise");
        }
        // Lanes, single trials and replays agree with noise on (the errors are
        // replayed for every law from the trial's nav streams).
        let group = run_trial_group(&noisy, 4, LANES as u64).unwrap();
        assert_eq!(group[2], run_trial(&noisy, 6).unwrap());
        assert_eq!(replay_law(&noisy, 6, 2, &mut NoRecord).unwrap(), r.metrics[2]);
        // Zero σ is perfect navigation, bit for bit.
        let zero = Campaign::from_text(
            &format!("{base}\n[navigation]\nposition_sigma_m = 0.0\nvelocity_sigma_mps = 0.0\n"),
            std::path::Path::new("z.toml"),
        )
        .unwrap();
        assert_eq!(run_trial(&zero, 6).unwrap().metrics, p.metrics);
        // Negative σ is refused with its key path.
        let e = Campaign::from_text(
            &format!("{base}\n[navigation]\nposition_sigma_m = {{ dist = \"normal\", mean = 0.0, std = 1.0 }}\n"),
            std::path::Path::new("bad.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("navigation.position_sigma_m"), "{e}");
    }

    #[test]
    fn airspeed_dynamics_follow_npfg_and_leave_constant_airspeed_laws_alone() {
        // A 20–22 m/s headwind against a 25 m/s aircraft: NPFG asks for more
        // airspeed to keep ground speed (PX4 `npfg.cpp`, the airspeed reference
        // of Stastny & Siegwart, IROS 2019), the plant follows.
        let base = smoke_text()
            .replace(
                "wind_fraction = { dist = \"uniform\", min = 0.0, max = 0.4 }",
                "wind_speed_mps = { dist = \"uniform\", min = 20.0, max = 22.0 }",
            )
            .replace("wind_direction_deg = { dist = \"circle\" }", "wind_direction_deg = 170.0")
            .replace("law = \"lqr\"\nq22 = 5.0", "law = \"npfg\"");
        assert!(base.contains("npfg") && base.contains("170.0"));
        let dynamic = base.replace(
            "min_turn_radius_m = 75.0",
            "min_turn_radius_m = 75.0\nairspeed_dynamics = { time_constant_s = 1.0, min_mps = 18.0, max_mps = 32.0 }",
        );
        let c = |t: &str| Campaign::from_text(t, std::path::Path::new("a.toml")).unwrap();
        let (fixed, dynamic) = (c(&base), c(&dynamic));
        assert!(fixed.vehicle.airspeed_dynamics().is_none() && dynamic.vehicle.airspeed_dynamics().is_some());
        for trial in [0, 1, 2] {
            let (a, b) = (run_trial(&fixed, trial).unwrap(), run_trial(&dynamic, trial).unwrap());
            // AOGL and NLGL command no airspeed: the plant holds the nominal one exactly.
            assert_eq!(a.metrics[..2], b.metrics[..2], "trial {trial}");
            // NPFG's airspeed reference changes its flight.
            assert_ne!(a.metrics[2], b.metrics[2], "trial {trial}");
        }
        let group = run_trial_group(&dynamic, 0, LANES as u64).unwrap();
        assert_eq!(group[1], run_trial(&dynamic, 1).unwrap());
    }

    #[test]
    fn u_max_mps2_is_the_limit_the_vehicle_flies_with() {
        let base = smoke_text();
        let c = |t: &str| Campaign::from_text(t, std::path::Path::new("u.toml")).unwrap();
        // u_max = v²/r_min = 625/75 given directly: the same flights, bit for bit.
        let u = 25.0f64 * 25.0 / 75.0;
        let direct = base.replace("min_turn_radius_m = 75.0", &format!("u_max_mps2 = {u:?}"));
        assert_ne!(direct, base);
        let (plain, direct) = (c(&base), c(&direct));
        assert_eq!(direct.vehicle.u_max_mps2(), u);
        assert_eq!(run_trial(&direct, 5).unwrap(), run_trial(&plain, 5).unwrap());
        // A quarter of the turn capability: the laws saturate more and stray
        // further (summed over trials: the expected direction, not per trial).
        let weak = c(&base.replace("min_turn_radius_m = 75.0", &format!("u_max_mps2 = {:?}", u / 4.0)));
        let total = |c: &Campaign, f: fn(&TrialMetrics) -> f64| -> f64 {
            (0..8).flat_map(|t| run_trial(c, t).unwrap().metrics).map(|m| f(&m)).sum()
        };
        let (sat_weak, sat_plain) = (total(&weak, |m| m.saturated_fraction), total(&plain, |m| m.saturated_fraction));
        let (peak_weak, peak_plain) = (total(&weak, |m| m.peak_abs_error_m), total(&plain, |m| m.peak_abs_error_m));
        assert!(sat_weak > sat_plain, "saturated fraction {sat_weak} vs {sat_plain}");
        assert!(peak_weak > peak_plain, "peak error {peak_weak} vs {peak_plain}");
        // Validated: positive, within range, and exclusive with min_turn_radius_m.
        let err = |t: String| Campaign::from_text(&t, std::path::Path::new("u.toml")).unwrap_err().to_string();
        let e = err(base.replace("min_turn_radius_m = 75.0", "u_max_mps2 = 0.0"));
        assert!(e.contains("vehicle.u_max_mps2") && e.contains("(0, 1e5]") && e.contains("line 13"), "{e}");
        let e = err(base.replace("min_turn_radius_m = 75.0", "u_max_mps2 = 1e6"));
        assert!(e.contains("vehicle.u_max_mps2"), "{e}");
        let e = err(base.replace("min_turn_radius_m = 75.0", "min_turn_radius_m = 75.0\nu_max_mps2 = 3.0"));
        assert!(e.contains("vehicle: give exactly one of"), "{e}");
        // A tiny radius would make u_max = v²/r overflow the range: blamed on the radius.
        let e = err(base.replace("min_turn_radius_m = 75.0", "min_turn_radius_m = 1e-6"));
        assert!(e.contains("vehicle.min_turn_radius_m") && e.contains("u_max"), "{e}");
    }

    #[test]
    fn divergence_limit_m_stops_and_classifies_the_trial() {
        let base = smoke_text()
            .replace("offset_cross_m = { dist = \"uniform\", min = -2.0, max = 2.0 }", "offset_cross_m = 3.0");
        assert!(base.contains("offset_cross_m = 3.0"));
        let c = |t: &str| Campaign::from_text(t, std::path::Path::new("d.toml")).unwrap();
        let default = c(&base);
        assert_eq!(default.sim.divergence_limit_m(), 5000.0, "the documented default");
        // The start is 3 m off the path: a 1 m limit stops every law at once.
        let tight = c(&base.replace("band_m = 4.0", "band_m = 4.0\ndivergence_limit_m = 1.0"));
        assert_eq!(tight.sim.divergence_limit_m(), 1.0);
        for t in 0..4 {
            let (d, k) = (run_trial(&default, t).unwrap(), run_trial(&tight, t).unwrap());
            for (a, b) in d.metrics.iter().zip(&k.metrics) {
                assert_eq!(a.status, crosswind_sim::TrialStatus::Ok, "trial {t}");
                assert_eq!(a.simulated_s, default.sim.duration_s());
                assert_eq!(b.status, crosswind_sim::TrialStatus::Diverged, "trial {t}");
                assert!(b.simulated_s < 1.0, "trial {t}: stopped after {} s", b.simulated_s);
            }
        }
        let err = |t: String| Campaign::from_text(&t, std::path::Path::new("d.toml")).unwrap_err().to_string();
        for bad in ["0.0", "-5.0", "1e300", "nan"] {
            let e = err(base.replace("band_m = 4.0", &format!("band_m = 4.0\ndivergence_limit_m = {bad}")));
            assert!(
                e.contains("divergence_limit_m") && e.contains("(0, 1e7] m") && e.contains("line 10"),
                "{bad}: {e}"
            );
        }
    }
}
