//! One trial: draw its inputs once, fly every law through the same conditions.

use crate::sampling::TrialInputs;
use crate::spec::Campaign;
use crosswind_core::GuidanceLaw;
use crosswind_sim::{NoRecord, Observer, SteadyWithGusts, TrialMetrics, simulate, simulate_lanes};

/// The inputs of a trial and each law's metrics, in the campaign's law order.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialResult {
    pub inputs: TrialInputs,
    pub metrics: Vec<TrialMetrics>,
}

/// Runs trial `trial` of `campaign` for every law.
pub fn run_trial(campaign: &Campaign, trial: u64) -> TrialResult {
    let inputs = TrialInputs::draw(campaign, trial);
    let mut wind = inputs.wind_model();
    let initial = inputs.initial_state(campaign);
    let metrics = campaign
        .laws
        .iter()
        .map(|entry| {
            let mut law = entry.prototype.clone();
            simulate(&campaign.sim, campaign.vehicle, &campaign.path, &mut law, &mut wind, initial, &mut NoRecord)
        })
        .collect();
    TrialResult { inputs, metrics }
}

/// Trials flown in lock-step by [`run_trial_group`].
pub const LANES: usize = 4;

/// Runs trials `first .. first + count` for every law, [`LANES`] trials at a
/// time in lock-step (bit-identical to [`run_trial`], which a test checks;
/// only faster, see `simulate_lanes`).
pub fn run_trial_group(campaign: &Campaign, first: u64, count: u64) -> Vec<TrialResult> {
    if count as usize != LANES {
        return (first..first + count).map(|t| run_trial(campaign, t)).collect();
    }
    let inputs: [TrialInputs; LANES] = std::array::from_fn(|i| TrialInputs::draw(campaign, first + i as u64));
    let initial = std::array::from_fn(|i| inputs[i].initial_state(campaign));
    let mut winds: [SteadyWithGusts; LANES] = std::array::from_fn(|i| inputs[i].wind_model());
    let mut per_law = Vec::with_capacity(campaign.laws.len());
    for entry in &campaign.laws {
        let mut laws = std::array::from_fn(|_| entry.prototype.clone());
        per_law.push(simulate_lanes(&campaign.sim, campaign.vehicle, &campaign.path, &mut laws, &mut winds, &initial));
    }
    inputs
        .into_iter()
        .enumerate()
        .map(|(i, inputs)| TrialResult { inputs, metrics: per_law.iter().map(|m| m[i]).collect() })
        .collect()
}

/// Re-runs one law of one trial with an observer (for replays and plots).
pub fn replay_law<O: Observer>(campaign: &Campaign, trial: u64, law_index: usize, observer: &mut O) -> TrialMetrics {
    let inputs = TrialInputs::draw(campaign, trial);
    let mut wind = inputs.wind_model();
    let mut law = campaign.laws[law_index].prototype.clone();
    law.reset();
    simulate(
        &campaign.sim,
        campaign.vehicle,
        &campaign.path,
        &mut law,
        &mut wind,
        inputs.initial_state(campaign),
        observer,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lock_step_groups_equal_single_trials() {
        let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../campaigns/ci-smoke.toml"));
        let campaign = Campaign::load(path).unwrap();
        let group = run_trial_group(&campaign, 8, LANES as u64);
        for (i, r) in group.iter().enumerate() {
            assert_eq!(*r, run_trial(&campaign, 8 + i as u64), "trial {}", 8 + i);
        }
        // And replaying one law of one trial gives the same metrics.
        let m = replay_law(&campaign, 10, 1, &mut NoRecord);
        assert_eq!(m, group[2].metrics[1]);
    }
}
