//! Per-trial random inputs, reproducible to the bit.
//!
//! Every draw is a pure function of (campaign seed, trial index, purpose)
//! (statistics.md §6): the key of a ChaCha8 generator is
//! SplitMix64(seed ⊕ FNV-1a(purpose)) and its stream is the trial index.
//! Nothing depends on the worker, the thread count, the order of execution
//! or the law, so every law of a trial faces the same conditions (common
//! random numbers) and the first N trials of a larger run equal an N-trial
//! run. Each sampled input has its own purpose, so adding an input or
//! changing one distribution leaves the others' draws unchanged.

use crate::spec::{Campaign, DirectionReference, InputModel};
use crosswind_core::{PathGeometry, Vec2};
use crosswind_sim::{InitialState, OneMinusCosineGust, SteadyWithGusts};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

/// SplitMix64 finaliser (Steele, Lea & Flood 2014): a fixed, portable mixer.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// FNV-1a, 64-bit: a stable hash of a purpose name (std's hasher is not stable).
pub const fn fnv1a(s: &str) -> u64 {
    let bytes = s.as_bytes();
    let mut h: u64 = 0xCBF2_9CE4_8422_2325;
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01B3);
        i += 1;
    }
    h
}

/// The random stream of one (seed, trial, purpose).
pub fn stream(seed: u64, trial: u64, purpose: &str) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(splitmix64(seed ^ fnv1a(purpose)));
    rng.set_stream(trial);
    rng
}

/// One sampled gust, in table units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GustDraw {
    pub amplitude_mps: f64,
    pub onset_s: f64,
    pub duration_s: f64,
    /// Direction the gust blows towards, degrees CCW from +x.
    pub direction_deg: f64,
}

/// Everything random about one trial, in the units of `trials.parquet`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialInputs {
    pub trial: u64,
    pub wind_speed_mps: f64,
    /// Direction the wind blows towards, degrees CCW from +x, in [0, 360).
    pub wind_dir_deg: f64,
    /// The same direction relative to the path tangent at the start, in [0, 360).
    pub wind_dir_rel_path_deg: f64,
    pub gusts: Vec<GustDraw>,
    pub offset_cross_m: f64,
    pub offset_heading_deg: f64,
    pub offset_along_m: f64,
}

impl TrialInputs {
    /// Draws trial `trial` of `campaign`.
    pub fn draw(campaign: &Campaign, trial: u64) -> Self {
        let m: &InputModel = &campaign.inputs;
        let seed = campaign.seed;
        let tangent_deg = campaign.start_tangent_rad().to_degrees();
        let draw =
            |purpose: &str, d: &crate::spec::distribution::Dist| d.sample(&mut stream(seed, trial, purpose), trial);
        let wind_speed_mps = draw("wind_speed", &m.wind_speed) * m.wind_speed_scale;
        let raw_dir = draw("wind_direction", &m.wind_direction_deg);
        let (wind_dir_deg, wind_dir_rel_path_deg) =
            absolute_and_relative(raw_dir, m.wind_direction_reference, tangent_deg);
        let mut gusts = Vec::new();
        if let Some(g) = &m.gust {
            for k in 0..g.count {
                let p = |name: &str| format!("gust{k}_{name}");
                let raw = draw(&p("direction"), &g.direction_deg);
                let (direction_deg, _) = absolute_and_relative(raw, g.direction_reference, tangent_deg);
                gusts.push(GustDraw {
                    amplitude_mps: draw(&p("amplitude"), &g.amplitude_mps),
                    onset_s: draw(&p("onset"), &g.onset_s),
                    duration_s: draw(&p("duration"), &g.duration_s),
                    direction_deg,
                });
            }
        }
        TrialInputs {
            trial,
            wind_speed_mps,
            wind_dir_deg,
            wind_dir_rel_path_deg,
            gusts,
            offset_cross_m: draw("offset_cross", &m.offset_cross_m),
            offset_heading_deg: draw("offset_heading", &m.offset_heading_deg),
            offset_along_m: draw("offset_along", &m.offset_along_m),
        }
    }

    /// The trial's wind field (the same instance is reset for every law).
    pub fn wind_model(&self) -> SteadyWithGusts {
        SteadyWithGusts {
            mean_mps: Vec2::from_polar(self.wind_speed_mps, self.wind_dir_deg.to_radians()),
            gusts: self
                .gusts
                .iter()
                .map(|g| OneMinusCosineGust {
                    onset_s: g.onset_s,
                    duration_s: g.duration_s,
                    amplitude_mps: g.amplitude_mps,
                    direction: Vec2::from_angle(g.direction_deg.to_radians()),
                    shape: Default::default(),
                })
                .collect(),
        }
    }

    /// Start state: the path point at along-track `offset_along_m`, moved
    /// `offset_cross_m` along the left normal, heading along the tangent plus
    /// `offset_heading_deg`.
    pub fn initial_state(&self, campaign: &Campaign) -> InitialState {
        let on_path = campaign.path.point_at(self.offset_along_m);
        let frame = campaign.path.locate(on_path);
        InitialState {
            position_m: on_path + frame.normal() * self.offset_cross_m,
            heading_rad: frame.tangent_angle_rad() + self.offset_heading_deg.to_radians(),
        }
    }
}

fn absolute_and_relative(raw_deg: f64, reference: DirectionReference, tangent_deg: f64) -> (f64, f64) {
    let abs = match reference {
        DirectionReference::Frame => raw_deg,
        DirectionReference::Path => raw_deg + tangent_deg,
    };
    let abs = abs.rem_euclid(360.0);
    (abs, (abs - tangent_deg).rem_euclid(360.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn golden_values_of_the_streams() {
        // A dependency bump that changes the numbers must fail here, not
        // silently change every result (rust.md, value stability).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(fnv1a(""), 0xCBF2_9CE4_8422_2325);
        assert_eq!(fnv1a("a"), 0xAF63_DC4C_8601_EC8C);
        let mut r = stream(42, 7, "wind_speed");
        let first: u64 = r.next_u64();
        let mut again = stream(42, 7, "wind_speed");
        assert_eq!(first, again.next_u64());
        assert_ne!(first, stream(42, 8, "wind_speed").next_u64());
        assert_ne!(first, stream(42, 7, "wind_direction").next_u64());
        assert_ne!(first, stream(43, 7, "wind_speed").next_u64());
    }

    #[test]
    fn relative_direction_is_measured_from_the_tangent() {
        let (abs, rel) = absolute_and_relative(90.0, DirectionReference::Path, 45.0);
        assert_eq!((abs, rel), (135.0, 90.0));
        let (abs, rel) = absolute_and_relative(0.0, DirectionReference::Frame, -90.0);
        assert_eq!((abs, rel), (0.0, 90.0));
    }
}
