//! Optional time-series recording, for plots and replays.
//!
//! The loop is generic over an [`Observer`]; campaigns pass [`NoRecord`],
//! whose empty method the compiler removes, so the hot loop pays nothing.

use crosswind_core::Vec2;

/// One step of a trial, as seen at the start of the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub position_m: Vec2,
    pub heading_rad: f64,
    pub cross_track_m: f64,
    pub cross_track_rate_mps: f64,
    /// Applied (clipped) lateral acceleration, m/s².
    pub command_mps2: f64,
    pub wind_mps: Vec2,
}

/// Receives every sample of a trial.
pub trait Observer {
    fn record(&mut self, sample: &Sample);
}

/// Records nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoRecord;

impl Observer for NoRecord {
    #[inline(always)]
    fn record(&mut self, _sample: &Sample) {}
}

/// Keeps every `every`-th sample in memory.
#[derive(Debug, Clone, Default)]
pub struct TimeSeries {
    every: usize,
    seen: usize,
    pub samples: Vec<Sample>,
}

impl TimeSeries {
    /// Keeps one sample in `every` (1 = all).
    pub fn new(every: usize) -> Self {
        Self { every: every.max(1), seen: 0, samples: Vec::new() }
    }
}

impl Observer for TimeSeries {
    fn record(&mut self, sample: &Sample) {
        if self.seen.is_multiple_of(self.every) {
            self.samples.push(*sample);
        }
        self.seen += 1;
    }
}
