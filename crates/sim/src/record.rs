//! Optional time-series recording, for plots and replays.
//!
//! The loop is generic over an [`Observer`]; campaigns pass [`NoRecord`],
//! whose empty methods the compiler removes, and for which the loop skips
//! the work only observers need ([`Observer::enabled`]), so the hot loop
//! pays nothing.

use crosswind_core::Vec2;

/// One step of a trial, as seen at the start of the step (t = k·dt), or the
/// state after the last step ([`Observer::record_final`]).
///
/// Everything here is the truth (the metrics' view), not the navigation
/// solution the law reads. The fields are those the loop has at hand;
/// derived quantities (speeds, the heading error) are computed by whoever
/// needs them (e.g. [`crate::requirement::Conversion`]), so a sample costs
/// the loop nothing it does not already compute, except `gust_mps`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub time_s: f64,
    pub position_m: Vec2,
    /// ψ, rad, unwrapped (the accumulated turn).
    pub heading_rad: f64,
    pub cross_track_m: f64,
    pub cross_track_rate_mps: f64,
    /// Applied (clipped) lateral acceleration, m/s².
    pub command_mps2: f64,
    /// True wind at the vehicle, m/s.
    pub wind_mps: Vec2,
    /// The law's lateral-acceleration command before saturation, m/s².
    pub command_unclipped_mps2: f64,
    /// The saturation limit the command was clipped to, m/s².
    pub u_max_mps2: f64,
    /// Unit vector (cos ψ, sin ψ) of the air-relative heading.
    pub heading: Vec2,
    /// Unit tangent of the path at the closest point, in the direction of travel.
    pub path_tangent: Vec2,
    /// Airspeed, m/s (changes only with airspeed dynamics).
    pub airspeed_mps: f64,
    /// Ground velocity (airspeed along the heading plus the true wind), m/s.
    pub ground_velocity_mps: Vec2,
    /// Speed of the discrete gusts ([`crate::WindModel::gust_speed_mps`]),
    /// m/s; computed only for an [`Observer::enabled`] observer (0 for
    /// [`NoRecord`], which never reads it).
    pub gust_mps: f64,
    /// Index of the mission leg whose segment `cross_track_m` refers to (0 on a plain path).
    pub leg: usize,
    /// Whether that segment is an orbit (a loiter leg, or a plain orbit path).
    pub on_loiter: bool,
}

/// Receives every sample of a trial.
pub trait Observer {
    /// Sample k = 0, 1, …, K − 1: the state at the start of each step
    /// (a diverged trial stops before recording the step at which it
    /// diverged).
    fn record(&mut self, sample: &Sample);

    /// [`Observer::record`] of each sample of `samples`, in order: what the
    /// lane groups call, a chunk of a lane's steps at a time. Observers
    /// that do better with a run at a time (requirement monitors: one
    /// dispatch per run, not per sample) override it, with the same result.
    #[inline]
    fn record_run(&mut self, samples: &[Sample]) {
        for s in samples {
            self.record(s);
        }
    }

    /// The state after the last step, once per trial, after the last
    /// [`Observer::record`]: t = K·dt for a trial that ran its K steps, or
    /// the state at which a diverged trial stopped (the step it did not
    /// record). Its command is the one the law gives at that state (the law
    /// is asked as at the start of a step; nothing is advanced and no
    /// metric changes), so sample K is what step K would have recorded.
    /// With it, an observer sees every state `peak_abs_error_m` counts.
    #[inline(always)]
    fn record_final(&mut self, _final_sample: &Sample) {}

    /// Whether the loop should do the work only observers need: computing
    /// [`Sample::gust_mps`] every step and the final sample (one more wind,
    /// navigation and law evaluation per trial). Only [`NoRecord`] says no.
    #[inline(always)]
    fn enabled(&self) -> bool {
        true
    }
}

/// Records nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoRecord;

impl Observer for NoRecord {
    #[inline(always)]
    fn record(&mut self, _sample: &Sample) {}
    #[inline(always)]
    fn enabled(&self) -> bool {
        false
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    #[inline(always)]
    fn record(&mut self, sample: &Sample) {
        (**self).record(sample)
    }
    #[inline(always)]
    fn record_run(&mut self, samples: &[Sample]) {
        (**self).record_run(samples)
    }
    #[inline(always)]
    fn record_final(&mut self, final_sample: &Sample) {
        (**self).record_final(final_sample)
    }
    #[inline(always)]
    fn enabled(&self) -> bool {
        (**self).enabled()
    }
}

/// Keeps every `every`-th sample in memory, and the final state.
#[derive(Debug, Clone, Default)]
pub struct TimeSeries {
    every: usize,
    seen: usize,
    /// The step samples kept (k = 0, every, 2·every, …).
    pub samples: Vec<Sample>,
    /// The state after the last step ([`Observer::record_final`]), always kept.
    pub final_sample: Option<Sample>,
}

impl TimeSeries {
    /// Keeps one sample in `every` (1 = all).
    pub fn new(every: usize) -> Self {
        Self { every: every.max(1), seen: 0, samples: Vec::new(), final_sample: None }
    }

    /// The step samples kept, then the final state: with `every = 1`, the
    /// K + 1 samples k = 0 … K a requirement monitor sees.
    pub fn with_final(&self) -> impl Iterator<Item = &Sample> {
        self.samples.iter().chain(self.final_sample.as_ref())
    }
}

impl Observer for TimeSeries {
    fn record(&mut self, sample: &Sample) {
        if self.seen.is_multiple_of(self.every) {
            self.samples.push(*sample);
        }
        self.seen += 1;
    }

    fn record_final(&mut self, final_sample: &Sample) {
        self.final_sample = Some(*final_sample);
    }
}
