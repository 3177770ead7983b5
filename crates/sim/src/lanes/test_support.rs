//! What the lanes' test modules share: their uniform stream and an observer
//! that keeps every sample's bits.

use super::{Isa, LaneLaw, LineTrial, simulate_line_trials};
use crate::metrics::TrialMetrics;
use crate::record::{Observer, Sample};
use crate::simulate::SimConfig;
use crate::vehicle::VehicleParams;
use crosswind_core::Line;

/// SplitMix64 as a uniform source in [0, 1) (the tests' own stream).
pub(super) struct Uniform(pub(super) u64);

impl Uniform {
    pub(super) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    pub(super) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Every sample as its fields' bits, the final one marked. The lanes fly
/// lines only: a sample on another leg or a loiter is a failure at once.
#[derive(Debug, Default, Clone, PartialEq)]
pub(super) struct Recorder(pub(super) Vec<(bool, Vec<u64>)>);

fn sample_bits(s: &Sample) -> Vec<u64> {
    let f = [
        s.time_s,
        s.position_m.x,
        s.position_m.y,
        s.heading_rad,
        s.cross_track_m,
        s.cross_track_rate_mps,
        s.command_mps2,
        s.wind_mps.x,
        s.wind_mps.y,
        s.command_unclipped_mps2,
        s.u_max_mps2,
        s.heading.x,
        s.heading.y,
        s.path_tangent.x,
        s.path_tangent.y,
        s.airspeed_mps,
        s.ground_velocity_mps.x,
        s.ground_velocity_mps.y,
        s.gust_mps,
    ];
    let mut b: Vec<u64> = f.iter().map(|x| x.to_bits()).collect();
    b.extend([s.leg as u64, s.on_loiter as u64]);
    b
}

impl Observer for Recorder {
    fn record(&mut self, sample: &Sample) {
        assert!(sample.leg == 0 && !sample.on_loiter);
        self.0.push((false, sample_bits(sample)));
    }
    fn record_final(&mut self, sample: &Sample) {
        self.0.push((true, sample_bits(sample)));
    }
}

/// Each trial's metrics as bits.
pub(super) fn bits(m: &[TrialMetrics]) -> Vec<Vec<u64>> {
    m.iter().map(TrialMetrics::bits).collect()
}

/// The lanes at W = 1, 8 and 16 on every available instruction set fly
/// `trials` of `lane_law` on `line` to `want`, the scalar loop's bits.
pub(super) fn assert_lanes_give<S: LaneLaw>(
    name: &str,
    cfg: &SimConfig,
    vehicle: VehicleParams,
    line: &Line,
    lane_law: &S,
    trials: &[LineTrial],
    want: &[Vec<u64>],
) {
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        for (w, got) in [
            (1, simulate_line_trials::<_, 1>(isa, cfg, vehicle, line, lane_law, trials).unwrap()),
            (8, simulate_line_trials::<_, 8>(isa, cfg, vehicle, line, lane_law, trials).unwrap()),
            (16, simulate_line_trials::<_, 16>(isa, cfg, vehicle, line, lane_law, trials).unwrap()),
        ] {
            let differ = bits(&got).iter().zip(want).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "{name} on {isa:?}, W = {w}: {differ} of {} trials differ", trials.len());
        }
    }
}
