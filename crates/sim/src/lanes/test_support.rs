//! What the lanes' test modules share: their uniform stream and an observer
//! that keeps every sample's bits.

use crate::record::{Observer, Sample};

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
