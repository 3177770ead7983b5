//! Which flights the runner sends to the SIMD lane groups
//! (`crosswind_sim::lanes`), and the block of trials that uses them.
//!
//! A law's flights in a campaign go to the lanes when all of this holds;
//! everything else flies in the scalar lock-step loop (`trial::run_trial_group`):
//! - the law has a lane form (AOGL, NLGL, LQR, carrot, PLOS, the vector
//!   field, NPFG, L1 with either preset) that takes the campaign's line (`LaneLaw::supports_line`: the
//!   vector field's only below |angle| = 2¹⁹ rad);
//! - the course is a line (not an orbit, not a mission);
//! - with requirements or without: a lane hands its trial's monitors the
//!   samples the scalar loop hands them (`LineLanes::fly_observed`; the
//!   monitors themselves run per lane, a run of 32 steps at a time); without
//!   named requirements the implicit band margin is read off the metrics, as
//!   in the scalar path;
//! - the vehicle has no airspeed dynamics (the roll-lag plant is modelled)
//!   and an applied command turns less than 0.1 rad per step
//!   (`LineLanes::new`);
//! - per trial: any wind, and perfect navigation or the `[navigation]`
//!   Gauss–Markov errors (trials of every kind share a block). The wind and
//!   the navigation errors are functions of time only, so the block
//!   computes them once per trial for every lane law of the block, final
//!   state included, with the scalar models' own arithmetic: a steady mean
//!   with at most one gust and no estimate error (the shipped steady
//!   campaigns) is the lanes' own kind, the gust's cosine computed in the
//!   lane loop and only the Dryden turbulence as a series
//!   (`TrialWind::turbulence_series`, from the trial's `turb_u` / `turb_v`
//!   streams); any other (a ramped or re-drawn mean, several gusts, an
//!   estimate error: wind-estimate-error) is a `WindSeries`, the trial's
//!   `TrialWind` called at the scalar loop's times (true wind, what the law
//!   is told, the gust signal); navigation errors are
//!   `NavigationNoise::error_series`.
//!
//! The lanes give the scalar loop's bits (tested on whole campaigns below and
//! law by law in crosswind-sim), so the choice changes the speed only, never a
//! number: a resume, a shard, a thread count or `CROSSWIND_LANES=off` (the
//! environment switch that turns the lanes off, for benchmarks' "before")
//! cannot tell.

use crate::laws::LawInstance;
use crate::sampling::{CampaignNavigation, CampaignWind, SampleError, TrialInputs};
use crate::spec::Campaign;
use crate::trial::{LANES, TrialResult, band_margin, fly, fly_group, margins, trial_monitors};
use crosswind_core::{Path, Vec2};
use crosswind_sim::lanes::{
    AoglLanes, CarrotLanes, Isa, L1Lanes, LaneLaw, LineLanes, LineTrial, LqrLanes, NlglLanes, NpfgLanes, PlosLanes,
    VectorFieldLanes, WindSeries,
};
use crosswind_sim::requirement::TrialMonitors;
use crosswind_sim::wind::MeanWind;
use crosswind_sim::{InitialState, NavigationError, NoRecord, TrialMetrics};

/// Trials in one runner block: one lane group of this width per lane law
/// (on AVX-512, two independent 8-wide chains per step, which measured 1.5×
/// one: `crosswind_sim::lanes`), four scalar lock-step groups per other law.
pub const BLOCK: usize = 16;

/// The environment variable that turns the lanes off (`off` or `0`).
pub const LANES_ENV: &str = "CROSSWIND_LANES";

/// A law in its lane form.
#[derive(Debug, Clone, Copy)]
enum LaneForm {
    Aogl(AoglLanes),
    Nlgl(NlglLanes),
    Lqr(LqrLanes),
    Carrot(CarrotLanes),
    Plos(PlosLanes),
    VectorField(VectorFieldLanes),
    Npfg(NpfgLanes),
    L1(L1Lanes),
}

/// `$body` with `$l` bound to the lane law inside `$form`, whichever it is
/// (each arm monomorphises the lane loop for its law).
macro_rules! with_lane_law {
    ($form:expr, $l:ident => $body:expr) => {
        match $form {
            LaneForm::Aogl($l) => $body,
            LaneForm::Nlgl($l) => $body,
            LaneForm::Lqr($l) => $body,
            LaneForm::Carrot($l) => $body,
            LaneForm::Plos($l) => $body,
            LaneForm::VectorField($l) => $body,
            LaneForm::Npfg($l) => $body,
            LaneForm::L1($l) => $body,
        }
    };
}

impl LaneForm {
    fn supports_line(&self, line: &crosswind_core::Line) -> bool {
        with_lane_law!(self, l => l.supports_line(line))
    }

    /// The first `n` trials of `padded`, flown in one lane group, each
    /// lane's samples handed to its trial's monitors when there are any.
    fn fly(
        &self,
        lanes: &LineLanes,
        padded: &[LineTrial<'_>; BLOCK],
        n: usize,
        monitors: Option<&mut [TrialMonitors; BLOCK]>,
    ) -> Vec<TrialMetrics> {
        match monitors {
            None => with_lane_law!(self, l => lanes.fly::<_, BLOCK>(l, padded)[..n].to_vec()),
            Some(monitors) => {
                let mut observers = monitors.each_mut().map(|m| m.observer(NoRecord));
                with_lane_law!(self, l => lanes.fly_observed::<_, _, BLOCK>(l, padded, &mut observers)[..n].to_vec())
            }
        }
    }
}

/// A campaign's use of the lanes: the checked set-up and each law's lane
/// form (None: the law flies in the scalar loop).
#[derive(Debug, Clone)]
pub struct LanePlan {
    lanes: LineLanes,
    laws: Vec<Option<LaneForm>>,
}

impl LanePlan {
    /// None when no flight of the campaign can use the lanes (module doc),
    /// or when they are turned off.
    pub fn for_campaign(campaign: &Campaign) -> Option<Self> {
        if lanes_turned_off() || campaign.mission.is_some() {
            return None;
        }
        let Path::Line(line) = &campaign.path else {
            return None;
        };
        let lanes = LineLanes::new(Isa::detect(), &campaign.sim, campaign.vehicle, line).ok()?;
        let laws: Vec<Option<LaneForm>> = campaign
            .laws
            .iter()
            .map(|l| match l.prototype.line_set() {
                LawInstance::Aogl(a) => Some(LaneForm::Aogl(AoglLanes::new(a))),
                LawInstance::Nlgl(n) => Some(LaneForm::Nlgl(NlglLanes::new(n))),
                LawInstance::Lqr(q) => Some(LaneForm::Lqr(LqrLanes::new(q))),
                LawInstance::Carrot(c) => Some(LaneForm::Carrot(CarrotLanes::new(c))),
                LawInstance::Plos(p) => Some(LaneForm::Plos(PlosLanes::new(p))),
                LawInstance::VectorField(v) => Some(LaneForm::VectorField(VectorFieldLanes::new(v))),
                LawInstance::Npfg(n) => Some(LaneForm::Npfg(NpfgLanes::new(n))),
                LawInstance::L1(l) => Some(LaneForm::L1(L1Lanes::new(l))),
            })
            .map(|form| form.filter(|f| f.supports_line(line)))
            .collect();
        laws.iter().any(Option::is_some).then_some(Self { lanes, laws })
    }

    /// How many of the campaign's laws fly in the lanes.
    pub fn lane_laws(&self) -> usize {
        self.laws.iter().filter(|l| l.is_some()).count()
    }
}

fn lanes_turned_off() -> bool {
    std::env::var_os(LANES_ENV).is_some_and(|v| v == "off" || v == "0")
}

/// The trial as the lanes take it, and whether its wind is to be a
/// [`WindSeries`] (not the lanes' own kind: steady, at most one gust, no
/// estimate error); its series (turbulence or whole wind, navigation
/// errors) are the caller's to attach. Every campaign wind and navigation
/// is of a kind the lanes fly.
fn line_trial(wind: &CampaignWind, initial: InitialState) -> (LineTrial<'static>, bool) {
    let bare =
        LineTrial { initial, wind_mps: Vec2::ZERO, gust: None, turbulence: None, wind_series: None, navigation: None };
    match wind.mean {
        MeanWind::Steady(wind_mps) if wind.estimate.is_none() && wind.gusts.len() <= 1 => {
            (LineTrial { wind_mps, gust: wind.gusts.first().copied(), ..bare }, false)
        }
        _ => (bare, true),
    }
}

/// Puts a wave's trials in the order in which they are cut into blocks: by
/// the onset of their first gust (trials without one last), ties in trial
/// order. A lane group computes the gust's cosine only at steps where one of
/// its lanes is inside its gust (`crosswind_sim::lanes`), so trials whose
/// gusts overlap share a group; which trials share a group changes no bit.
pub fn order_for_blocks(inputs: &mut [TrialInputs]) {
    let key = |i: &TrialInputs| i.gusts.first().map_or(f64::INFINITY, |g| g.onset_s);
    inputs.sort_by(|a, b| key(a).total_cmp(&key(b)));
}

/// Up to [`BLOCK`] trials (any trials, in any order) for every law, results
/// in the inputs' order: the lane laws in one lane group, the others in
/// scalar lock-step groups of [`LANES`]. Every trial of a campaign with a
/// [`LanePlan`] is of a kind the lanes fly (any wind, any navigation).
pub fn run_input_block(
    campaign: &Campaign,
    plan: &LanePlan,
    inputs: Vec<TrialInputs>,
) -> Result<Vec<TrialResult>, SampleError> {
    assert!(inputs.len() <= BLOCK, "a block holds at most {BLOCK} trials");
    if inputs.is_empty() {
        return Ok(Vec::new());
    }
    let mut winds = Vec::with_capacity(inputs.len());
    let mut navs = Vec::with_capacity(inputs.len());
    let mut bare = Vec::with_capacity(inputs.len());
    for i in &inputs {
        let (wind, nav) = (i.wind_model(campaign)?, i.navigation_model(campaign)?);
        bare.push(line_trial(&wind, i.initial_state(campaign)));
        winds.push(wind);
        navs.push(nav);
    }
    // Once per trial for every lane law (the scalar loop regenerates them
    // per law); the models are left reset for the block's scalar laws.
    let turbulence: Vec<Option<Vec<Vec2>>> = winds
        .iter_mut()
        .zip(&bare)
        .map(|(w, (_, whole))| if *whole { None } else { w.turbulence_series(&campaign.sim) })
        .collect();
    let whole: Vec<Option<WindSeries>> =
        winds.iter_mut().zip(&bare).map(|(w, (_, whole))| whole.then(|| WindSeries::new(w, &campaign.sim))).collect();
    let errors: Vec<Option<Vec<NavigationError>>> =
        navs.iter_mut().map(|n| n.as_mut().map(|n| n.error_series(campaign.sim.steps()))).collect();
    let trials: Vec<LineTrial<'_>> = bare
        .iter()
        .zip(&turbulence)
        .zip(&whole)
        .zip(&errors)
        .map(|((((t, _), s), w), e)| LineTrial {
            turbulence: s.as_deref(),
            wind_series: w.as_ref(),
            navigation: e.as_deref(),
            ..*t
        })
        .collect();
    let padded: [LineTrial<'_>; BLOCK] = std::array::from_fn(|i| trials.get(i).copied().unwrap_or(trials[0]));
    let n = trials.len();
    // Monitors only for named requirements: the implicit one is read off the metrics.
    let mut monitors: Option<Box<[TrialMonitors; BLOCK]>> =
        (!campaign.implicit_band_only()).then(|| Box::new(std::array::from_fn(|_| trial_monitors(campaign))));
    let mut per_law: Vec<Vec<TrialMetrics>> = Vec::with_capacity(plan.laws.len());
    let mut margins_per_law: Vec<Vec<Vec<f64>>> = Vec::with_capacity(plan.laws.len());
    for (k, form) in plan.laws.iter().enumerate() {
        if let Some(m) = monitors.as_deref_mut() {
            m.iter_mut().for_each(TrialMonitors::reset);
        }
        let metrics = match form {
            Some(form) => form.fly(&plan.lanes, &padded, n, monitors.as_deref_mut()),
            None => scalar_law(campaign, k, &mut winds, &mut navs, &trials, monitors.as_deref_mut()),
        };
        margins_per_law.push(match monitors.as_deref_mut() {
            Some(m) => m[..n].iter_mut().map(margins).collect(),
            None => metrics.iter().map(|m| vec![band_margin(campaign, m)]).collect(),
        });
        per_law.push(metrics);
    }
    Ok(inputs
        .into_iter()
        .enumerate()
        .map(|(i, inputs)| TrialResult {
            inputs,
            metrics: per_law.iter().map(|m| m[i]).collect(),
            margins: margins_per_law.iter_mut().map(|m| std::mem::take(&mut m[i])).collect(),
            missions: Vec::new(),
        })
        .collect())
}

/// One law without a lane form over the block's trials: lock-step groups of
/// [`LANES`], then single trials (as `run_trial_group` flies them).
fn scalar_law(
    campaign: &Campaign,
    law_index: usize,
    winds: &mut [CampaignWind],
    navs: &mut [CampaignNavigation],
    trials: &[LineTrial<'_>],
    mut monitors: Option<&mut [TrialMonitors; BLOCK]>,
) -> Vec<TrialMetrics> {
    let mut out = Vec::with_capacity(trials.len());
    let full = trials.len() / LANES * LANES;
    for start in (0..full).step_by(LANES) {
        let group = start..start + LANES;
        let w: &mut [CampaignWind; LANES] = (&mut winds[group.clone()]).try_into().expect("a group of LANES");
        let v: &mut [CampaignNavigation; LANES] = (&mut navs[group.clone()]).try_into().expect("a group of LANES");
        let initial: [InitialState; LANES] = std::array::from_fn(|i| trials[start + i].initial);
        let flown = match monitors.as_deref_mut() {
            None => fly_group(campaign, law_index, w, v, &initial, &mut [NoRecord; LANES]),
            Some(m) => {
                let m: &mut [TrialMonitors; LANES] = (&mut m[group]).try_into().expect("a group of LANES");
                fly_group(campaign, law_index, w, v, &initial, &mut m.each_mut().map(|m| m.observer(NoRecord)))
            }
        };
        out.extend(flown.map(|f| f.0));
    }
    for i in full..trials.len() {
        let flown = match monitors.as_deref_mut() {
            None => fly(campaign, law_index, &mut winds[i], &mut navs[i], trials[i].initial, &mut NoRecord),
            Some(m) => {
                fly(campaign, law_index, &mut winds[i], &mut navs[i], trials[i].initial, &mut m[i].observer(NoRecord))
            }
        };
        out.push(flown.0);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::{run_input_group, run_inputs, run_trial};

    /// The block as the scalar runner flies it: lock-step groups of [`LANES`],
    /// then single trials.
    fn scalar_block(campaign: &Campaign, inputs: Vec<TrialInputs>) -> Result<Vec<TrialResult>, SampleError> {
        let mut out = Vec::with_capacity(inputs.len());
        let mut rest = inputs.into_iter();
        loop {
            let group: Vec<TrialInputs> = rest.by_ref().take(LANES).collect();
            match <[TrialInputs; LANES]>::try_from(group) {
                Ok(four) => out.extend(run_input_group(campaign, four)?),
                Err(short) => {
                    for i in short {
                        out.push(run_inputs(campaign, i)?);
                    }
                    return Ok(out);
                }
            }
        }
    }

    /// Trials `first .. first + count` as the runner's block flies them
    /// (with a plan), or as the scalar runner does (without).
    fn run_trial_block(
        campaign: &Campaign,
        plan: Option<&LanePlan>,
        first: u64,
        count: u64,
    ) -> Result<Vec<TrialResult>, SampleError> {
        let inputs = (first..first + count).map(|t| TrialInputs::draw(campaign, t)).collect();
        match plan {
            Some(plan) => run_input_block(campaign, plan, inputs),
            None => scalar_block(campaign, inputs),
        }
    }

    fn load(name: &str, edit: impl Fn(String) -> String) -> Campaign {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns").join(name);
        let text = edit(std::fs::read_to_string(&path).unwrap());
        Campaign::from_text(&text, &path).unwrap()
    }

    /// The shipped file without its `[[requirement]]` tables (the README's
    /// two-law workload).
    fn without_requirements(text: String) -> String {
        text.split("[[requirement]]").next().unwrap().to_string()
    }

    #[test]
    fn lane_blocks_are_the_scalar_trials_bit_for_bit() {
        let c = load("high-wind-line.toml", without_requirements);
        let plan = LanePlan::for_campaign(&c).expect("the two-law line workload flies in the lanes");
        assert_eq!(plan.lane_laws(), 2);
        // Full blocks, a short last block (padded lanes), and a block of one.
        for (first, count) in [(0, 16), (37, 16), (200, 5), (999, 1)] {
            let block = run_trial_block(&c, Some(&plan), first, count).unwrap();
            assert_eq!(block.len(), count as usize);
            for (i, r) in block.iter().enumerate() {
                let alone = run_trial(&c, first + i as u64).unwrap();
                for (a, b) in r.metrics.iter().zip(&alone.metrics) {
                    assert_eq!(a.bits(), b.bits(), "trial {}", first + i as u64);
                }
                assert_eq!(*r, alone, "trial {}", first + i as u64);
            }
        }
    }

    #[test]
    fn blocks_of_any_trials_in_gust_order_are_the_single_trials() {
        let c = load("high-wind-line.toml", without_requirements);
        let plan = LanePlan::for_campaign(&c).unwrap();
        let mut drawn: Vec<TrialInputs> = (0..64).map(|t| TrialInputs::draw(&c, t)).collect();
        order_for_blocks(&mut drawn);
        let order: Vec<u64> = drawn.iter().map(|i| i.trial).collect();
        assert_ne!(order, (0..64).collect::<Vec<_>>(), "the order is not the trial order");
        let onsets: Vec<f64> = drawn.iter().map(|i| i.gusts[0].onset_s).collect();
        assert!(onsets.windows(2).all(|w| w[0] <= w[1]), "{onsets:?}");
        blocks_are_single_trials(&c, &plan, drawn);
    }

    #[test]
    fn every_law_of_all_laws_line_flies_in_the_lanes() {
        // all-laws-line: AOGL, NLGL, LQR, carrot, PLOS, the vector field and
        // NPFG and L1 twice (both presets) in the lanes too: every law of the file.
        let c = load("all-laws-line.toml", without_requirements);
        let plan = LanePlan::for_campaign(&c).expect("its laws have lane forms");
        assert_eq!((plan.lane_laws(), c.laws.len()), (9, 9));
        for (first, count) in [(0, 16), (3, 7)] {
            let block = run_trial_block(&c, Some(&plan), first, count).unwrap();
            for (i, r) in block.iter().enumerate() {
                assert_eq!(*r, run_trial(&c, first + i as u64).unwrap(), "trial {}", first + i as u64);
            }
        }
    }

    #[test]
    fn lines_at_the_largest_campaign_angles_fly_every_lane_law_in_the_lanes() {
        // A campaign's line angle is within ±10⁵° (1745 rad), far inside the
        // vector field lane form's 2¹⁹ rad (`LaneLaw::supports_line`), so the
        // nine lane laws take every campaign line; at ±10⁵° its wrap reduces
        // by some 280 turns, still the scalar bits.
        for angle in ["1e5", "-99999.5"] {
            let c = load("all-laws-line.toml", |t| {
                without_requirements(t).replace("angle_deg = 45.0", &format!("angle_deg = {angle}"))
            });
            let plan = LanePlan::for_campaign(&c).unwrap();
            assert_eq!(plan.lane_laws(), 9);
            let block = run_trial_block(&c, Some(&plan), 10, 16).unwrap();
            for (i, r) in block.iter().enumerate() {
                assert_eq!(*r, run_trial(&c, 10 + i as u64).unwrap(), "{angle}°: trial {}", 10 + i);
            }
        }
    }

    #[test]
    fn requirements_are_monitored_from_the_lanes_bit_for_bit() {
        // The shipped files, requirements and all: hold, recover (reads the
        // gust signal), saturation (reads u before clipping); all-laws-line
        // with its scalar laws monitored beside the lanes.
        for (name, lane_laws) in [("high-wind-line.toml", 2), ("all-laws-line.toml", 9)] {
            let c = load(name, |t| t);
            assert!(!c.implicit_band_only(), "{name} names requirements");
            let plan = LanePlan::for_campaign(&c).expect("requirements do not keep a campaign off the lanes");
            assert_eq!(plan.lane_laws(), lane_laws);
            let mut failed = 0;
            for (first, count) in [(0, 16), (201, 11)] {
                let block = run_trial_block(&c, Some(&plan), first, count).unwrap();
                for (i, r) in block.iter().enumerate() {
                    let alone = run_trial(&c, first + i as u64).unwrap();
                    assert_eq!(r.margins.len(), c.laws.len());
                    for (a, b) in r.margins.iter().flatten().zip(alone.margins.iter().flatten()) {
                        assert_eq!(a.to_bits(), b.to_bits(), "{name}: trial {}", first + i as u64);
                        failed += (*a < 0.0) as usize;
                    }
                    assert_eq!(*r, alone, "{name}: trial {}", first + i as u64);
                }
            }
            // Not vacuous: some margins are negative (failed), most are not.
            assert!(failed > 0, "{name}: no requirement failed");
        }
    }

    #[test]
    fn campaigns_the_lanes_do_not_model_keep_the_scalar_path() {
        // An orbit, a mission.
        assert!(LanePlan::for_campaign(&load("all-laws-orbit.toml", without_requirements)).is_none());
        assert!(LanePlan::for_campaign(&load("ecc-square-mission.toml", without_requirements)).is_none());
    }

    #[test]
    fn navigation_noise_blocks_are_the_single_trials_bit_for_bit() {
        // navigation-noise-line: AOGL, NLGL, LQR (q22 = 5), L1 and NPFG, all
        // in the lanes, each trial's Gauss–Markov errors (σ_p up to 3 m, σ_v
        // up to 0.5 m/s, τ up to 2 s, white near 0) one series per block.
        let c = load("navigation-noise-line.toml", |t| t);
        let plan = LanePlan::for_campaign(&c).expect("the navigation-noise line flies in the lanes");
        assert_eq!((plan.lane_laws(), c.laws.len()), (5, 5));
        let drawn: Vec<TrialInputs> = (0..40).map(|t| TrialInputs::draw(&c, t)).collect();
        assert!(drawn.iter().all(|i| i.navigation_model(&c).unwrap().is_some()));
        // Two full blocks and a short one (padded lanes).
        blocks_are_single_trials(&c, &plan, drawn);
        // With requirements (monitored from the lanes' samples: the truth)
        // and the roll-lag plant, with Dryden turbulence and a gust.
        let monitored = load("navigation-noise-line.toml", |t| {
            t.replace(
                "min_turn_radius_m = 75.0",
                "min_turn_radius_m = 75.0\nroll = { time_constant_s = 0.5, bank_limit_deg = 35.0 }",
            ) + "\n[turbulence]\naltitude_m = 100.0\nseverity = [\"moderate\"]\n\n[gust]\namplitude_mps = { dist = \"uniform\", min = 0.0, max = 4.0 }\nonset_s = { dist = \"uniform\", min = 10.0, max = 40.0 }\nduration_s = { dist = \"uniform\", min = 2.0, max = 6.0 }\ndirection_deg = { dist = \"circle\" }\n\n[[requirement]]\nname = \"hold\"\nspec = \"always[5, end] (abs(d) <= band)\"\n\n[[requirement]]\nname = \"saturation\"\nspec = \"always (eventually[0, 1] (abs(u) < u_max))\"\n"
        });
        assert_eq!(monitored.requirements.len(), 2);
        let plan = LanePlan::for_campaign(&monitored).expect("requirements, roll lag and turbulence fly in the lanes");
        assert_eq!(plan.lane_laws(), 5);
        let block = run_trial_block(&monitored, Some(&plan), 7, 16).unwrap();
        for (i, r) in block.iter().enumerate() {
            assert_eq!(*r, run_trial(&monitored, 7 + i as u64).unwrap(), "monitored: trial {}", 7 + i);
        }
        // Not vacuous: without its navigation errors the trial flies otherwise.
        let perfect = load("navigation-noise-line.toml", |t| t.split("[navigation]").next().unwrap().to_string());
        let (a, b) = (run_trial(&c, 3).unwrap(), run_trial(&perfect, 3).unwrap());
        assert_ne!(a.metrics[2].effort_u2, b.metrics[2].effort_u2);
    }

    #[test]
    fn turbulence_and_roll_lag_blocks_are_the_single_trials_bit_for_bit() {
        // turbulence-line: Dryden turbulence (moderate / severe), a 1 − cos
        // gust, the roll-lag plant (0.5 s, 35°); AOGL, NLGL and NPFG in the
        // lanes, from the same winds.
        let c = load("turbulence-line.toml", without_requirements);
        assert!(c.vehicle.roll().is_some());
        let plan = LanePlan::for_campaign(&c).expect("the turbulent line with roll lag flies in the lanes");
        assert_eq!((plan.lane_laws(), c.laws.len()), (3, 3));
        let drawn: Vec<TrialInputs> = (0..40).map(|t| TrialInputs::draw(&c, t)).collect();
        assert!(drawn.iter().all(|i| i.turbulence.is_some() && i.gusts.len() == 1));
        // Two full blocks and a short one (padded lanes).
        blocks_are_single_trials(&c, &plan, drawn);
        // As shipped, with its three requirements (hold, recover on the
        // gust, saturation): the margins too, from the lanes' samples.
        let shipped = load("turbulence-line.toml", |t| t);
        assert_eq!(shipped.requirements.len(), 3);
        let plan = LanePlan::for_campaign(&shipped).expect("requirements fly in the lanes");
        let block = run_trial_block(&shipped, Some(&plan), 5, 16).unwrap();
        for (i, r) in block.iter().enumerate() {
            assert_eq!(*r, run_trial(&shipped, 5 + i as u64).unwrap(), "shipped: trial {}", 5 + i);
        }
        // Not vacuous: without its turbulence the trial flies otherwise.
        let calm = load("turbulence-line.toml", |t| {
            without_requirements(t)
                .replace("[turbulence]\naltitude_m = 100.0\nseverity = [\"moderate\", \"severe\"]\n", "")
        });
        assert!(calm.inputs.turbulence.is_none());
        let (a, b) = (run_trial(&c, 3).unwrap(), run_trial(&calm, 3).unwrap());
        assert_ne!(a.metrics[0].effort_u2, b.metrics[0].effort_u2);
    }

    /// Blocks of `drawn` (ordered for blocks) are the single trials, margins included.
    fn blocks_are_single_trials(c: &Campaign, plan: &LanePlan, mut drawn: Vec<TrialInputs>) {
        order_for_blocks(&mut drawn);
        for chunk in drawn.chunks(BLOCK) {
            let out = run_input_block(c, plan, chunk.to_vec()).unwrap();
            assert_eq!(out.len(), chunk.len());
            for (r, i) in out.iter().zip(chunk) {
                let alone = run_trial(c, i.trial).unwrap();
                for (a, b) in r.metrics.iter().zip(&alone.metrics) {
                    assert_eq!(a.bits(), b.bits(), "{}: trial {}", c.name, i.trial);
                }
                for (a, b) in r.margins.iter().flatten().zip(alone.margins.iter().flatten()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{}: trial {}", c.name, i.trial);
                }
                assert_eq!(*r, alone, "{}: trial {}", c.name, i.trial);
            }
        }
    }

    #[test]
    fn wind_estimate_error_blocks_are_the_single_trials_bit_for_bit() {
        // A ramped mean, an estimate error (scale, bias, lag), light
        // turbulence, roll lag: NPFG, AOGL and NLGL in the lanes on each
        // trial's `WindSeries`. Two full blocks and a short one.
        let c = load("wind-estimate-error.toml", |t| t);
        let plan = LanePlan::for_campaign(&c).expect("wind-estimate-error flies in the lanes");
        assert_eq!((plan.lane_laws(), c.laws.len()), (3, 3));
        let drawn: Vec<TrialInputs> = (0..37).map(|t| TrialInputs::draw(&c, t)).collect();
        for i in &drawn {
            let wind = i.wind_model(&c).unwrap();
            assert!(matches!(wind.mean, MeanWind::Ramp { .. }) && wind.estimate.is_some());
            assert!(line_trial(&wind, i.initial_state(&c)).1);
        }
        blocks_are_single_trials(&c, &plan, drawn);
        // With requirements (hold, saturation; recover reads a gust signal of 0).
        let reqs = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/turbulence-line.toml"),
        )
        .unwrap();
        let reqs = reqs.split_once("[[requirement]]").unwrap().1.to_string();
        let monitored = load("wind-estimate-error.toml", |t| format!("{t}\n[[requirement]]{reqs}"));
        assert_eq!(monitored.requirements.len(), 3);
        let plan = LanePlan::for_campaign(&monitored).unwrap();
        blocks_are_single_trials(&monitored, &plan, (100..120).map(|t| TrialInputs::draw(&monitored, t)).collect());
    }

    #[test]
    fn redrawn_means_and_several_gusts_fly_in_the_lanes_bit_for_bit() {
        // turbulence-line with three gusts per trial and a mean re-drawn
        // every 20 s, its requirements (recover reads the norm of the three
        // gusts' sum), beside blocks mixing steady one-gust trials (the lanes'
        // own kind) with series trials: both shipped variants in one plan.
        let c = load("turbulence-line.toml", |t| {
            t.replace("[gust]\n", "[gust]\ncount = 3\n")
                .replace("[turbulence]", "[wind_schedule]\ntype = \"redraw\"\nperiod_s = 20.0\n\n[turbulence]")
        });
        let plan = LanePlan::for_campaign(&c).unwrap();
        assert_eq!(plan.lane_laws(), 3);
        let drawn: Vec<TrialInputs> = (0..20).map(|t| TrialInputs::draw(&c, t)).collect();
        for i in &drawn {
            let wind = i.wind_model(&c).unwrap();
            assert!(matches!(wind.mean, MeanWind::Redraw { .. }) && wind.gusts.len() == 3);
        }
        blocks_are_single_trials(&c, &plan, drawn);
        // A block of series trials and the lanes' own kind together.
        let shipped = load("turbulence-line.toml", |t| t);
        let mut mixed: Vec<TrialInputs> = (0..8).map(|t| TrialInputs::draw(&shipped, t)).collect();
        let gusty = load("turbulence-line.toml", |t| t.replace("[gust]\n", "[gust]\ncount = 2\n"));
        mixed.extend((8..16).map(|t| TrialInputs::draw(&gusty, t)));
        let plan = LanePlan::for_campaign(&shipped).unwrap();
        let out = run_input_block(&shipped, &plan, mixed.clone()).unwrap();
        assert_eq!(mixed.iter().filter(|i| i.gusts.len() == 2).count(), 8);
        for (r, i) in out.iter().zip(&mixed) {
            assert_eq!(*r, crate::trial::run_inputs(&shipped, i.clone()).unwrap(), "trial {}", i.trial);
        }
    }

    #[test]
    fn navigation_errors_on_a_wind_series_are_the_single_trials_bit_for_bit() {
        // wind-estimate-error's ramp, estimate error, turbulence and roll lag
        // with navigation-noise-line's errors on the same trials: the law
        // reads the measured frame and the estimated wind at once.
        let nav = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../campaigns/navigation-noise-line.toml"),
        )
        .unwrap();
        let nav = format!("[navigation]{}", nav.split_once("[navigation]").unwrap().1);
        let c = load("wind-estimate-error.toml", |t| format!("{t}\n{nav}"));
        let plan = LanePlan::for_campaign(&c).expect("flies in the lanes");
        assert_eq!(plan.lane_laws(), 3);
        let drawn: Vec<TrialInputs> = (0..20).map(|t| TrialInputs::draw(&c, t)).collect();
        for i in &drawn {
            assert!(i.navigation_model(&c).unwrap().is_some() && i.wind_model(&c).unwrap().estimate.is_some());
        }
        blocks_are_single_trials(&c, &plan, drawn.clone());
        // Not vacuous: the navigation errors change the flights.
        let clean = load("wind-estimate-error.toml", |t| t);
        let (a, b) = (run_trial(&c, 3).unwrap(), run_trial(&clean, 3).unwrap());
        assert_ne!(a.metrics[0].peak_abs_error_m, b.metrics[0].peak_abs_error_m);
    }
}
