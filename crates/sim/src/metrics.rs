//! Per-trial metrics, accumulated while stepping (no history is stored).
//!
//! Integrals use the sampled values at the start of each step times dt: for
//! the command this is exact (it is held over the step), for the error it
//! is the rectangle rule at the simulation step. The step `dt_s` is recorded
//! with every campaign result so the numbers can be compared (docs/modelling-choices.md
//! M17).

use serde::{Deserialize, Serialize};

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialStatus {
    /// Ran to the end and was inside the band at least once.
    Ok,
    /// A state became non-finite or |d| left the sanity limit; stopped early.
    Diverged,
    /// Ran to the end without ever being inside the band.
    NotCaptured,
}

impl TrialStatus {
    pub fn as_str(self) -> &'static str {
        match self {
            TrialStatus::Ok => "ok",
            TrialStatus::Diverged => "diverged",
            TrialStatus::NotCaptured => "not_captured",
        }
    }
}

/// The metrics of one trial of one law.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrialMetrics {
    /// max |d| over all samples, including the final state, m.
    pub peak_abs_error_m: f64,
    /// √(∫d² dt / T), m.
    pub rms_error_m: f64,
    /// ∫|d| dt / T, m.
    pub mean_abs_error_m: f64,
    /// Time with |d| > d_b, s.
    pub time_outside_band_s: f64,
    /// Number of transitions from inside the band to outside.
    pub band_exits: u32,
    /// Time of the first exit, s (None if never).
    pub first_exit_s: Option<f64>,
    /// Time after which |d| stays within the band to the end, s (the whole
    /// duration if the trial ends outside).
    pub settle_time_s: f64,
    /// ∫u² dt of the applied (clipped) command, m²/s³.
    pub effort_u2: f64,
    /// ∫|u| dt of the applied command, m/s.
    pub effort_abs_u: f64,
    /// Fraction of steps where the law asked for more than the limit.
    pub saturated_fraction: f64,
    /// |d| at the end, m.
    pub final_abs_error_m: f64,
    /// Simulated time, s (shorter than asked if the trial diverged).
    pub simulated_s: f64,
    pub status: TrialStatus,
}

/// Running sums for [`TrialMetrics`].
#[derive(Debug, Clone, Copy)]
pub struct MetricsAccumulator {
    band_m: f64,
    dt_s: f64,
    steps: u64,
    peak: f64,
    sum_d2: f64,
    sum_abs_d: f64,
    outside_steps: u64,
    exits: u32,
    first_exit_s: Option<f64>,
    was_outside: bool,
    ever_inside: bool,
    settle_time_s: f64,
    sum_u2: f64,
    sum_abs_u: f64,
    saturated_steps: u64,
}

impl MetricsAccumulator {
    pub fn new(band_m: f64, dt_s: f64) -> Self {
        Self {
            band_m,
            dt_s,
            steps: 0,
            peak: 0.0,
            sum_d2: 0.0,
            sum_abs_d: 0.0,
            outside_steps: 0,
            exits: 0,
            first_exit_s: None,
            was_outside: false,
            ever_inside: false,
            settle_time_s: 0.0,
            sum_u2: 0.0,
            sum_abs_u: 0.0,
            saturated_steps: 0,
        }
    }

    /// Records the sample at the start of step `step` (time = step·dt).
    #[inline]
    pub fn observe(&mut self, time_s: f64, d_m: f64, u_applied: f64, saturated: bool) {
        let a = d_m.abs();
        self.peak = self.peak.max(a);
        self.sum_d2 += d_m * d_m;
        self.sum_abs_d += a;
        let outside = a > self.band_m;
        if outside {
            self.outside_steps += 1;
            if !self.was_outside && self.steps > 0 && self.ever_inside {
                self.exits += 1;
                if self.first_exit_s.is_none() {
                    self.first_exit_s = Some(time_s);
                }
            }
            self.settle_time_s = time_s + self.dt_s;
        } else {
            self.ever_inside = true;
        }
        self.was_outside = outside;
        self.sum_u2 += u_applied * u_applied;
        self.sum_abs_u += u_applied.abs();
        self.saturated_steps += saturated as u64;
        self.steps += 1;
    }

    /// Closes the trial with the final error.
    pub fn finish(mut self, final_d_m: f64, diverged: bool) -> TrialMetrics {
        let fa = final_d_m.abs();
        if fa.is_finite() {
            self.peak = self.peak.max(fa);
        } else {
            self.peak = f64::INFINITY;
        }
        let n = self.steps.max(1) as f64;
        let t = self.steps as f64 * self.dt_s;
        if fa > self.band_m {
            self.settle_time_s = t;
        } else {
            self.ever_inside = true;
        }
        let status = if diverged {
            TrialStatus::Diverged
        } else if !self.ever_inside {
            TrialStatus::NotCaptured
        } else {
            TrialStatus::Ok
        };
        TrialMetrics {
            peak_abs_error_m: self.peak,
            rms_error_m: (self.sum_d2 / n).sqrt(),
            mean_abs_error_m: self.sum_abs_d / n,
            time_outside_band_s: self.outside_steps as f64 * self.dt_s,
            band_exits: self.exits,
            first_exit_s: self.first_exit_s,
            settle_time_s: self.settle_time_s,
            effort_u2: self.sum_u2 * self.dt_s,
            effort_abs_u: self.sum_abs_u * self.dt_s,
            saturated_fraction: self.saturated_steps as f64 / n,
            final_abs_error_m: fa,
            simulated_s: t,
            status,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_exits_and_time_outside() {
        let mut m = MetricsAccumulator::new(4.0, 0.5);
        // d: 0, 5, 5, 3, 6, 1 → two exits (at t = 0.5 and 2.0), 3 samples outside.
        for (k, d) in [0.0, 5.0, -5.0, 3.0, 6.0, 1.0].iter().enumerate() {
            m.observe(k as f64 * 0.5, *d, 2.0, k == 1);
        }
        let r = m.finish(0.5, false);
        assert_eq!(r.band_exits, 2);
        assert_eq!(r.first_exit_s, Some(0.5));
        assert!((r.time_outside_band_s - 1.5).abs() < 1e-15);
        assert_eq!(r.peak_abs_error_m, 6.0);
        assert!((r.settle_time_s - 2.5).abs() < 1e-15);
        assert!((r.mean_abs_error_m - 20.0 / 6.0).abs() < 1e-12);
        assert!((r.rms_error_m - (96.0f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((r.effort_u2 - 6.0 * 4.0 * 0.5).abs() < 1e-12);
        assert!((r.effort_abs_u - 6.0 * 2.0 * 0.5).abs() < 1e-12);
        assert!((r.saturated_fraction - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(r.status, TrialStatus::Ok);
    }

    #[test]
    fn starting_outside_is_not_an_exit_and_never_inside_is_not_captured() {
        let mut m = MetricsAccumulator::new(4.0, 1.0);
        for k in 0..5 {
            m.observe(k as f64, 10.0, 0.0, false);
        }
        let r = m.finish(9.0, false);
        assert_eq!(r.band_exits, 0);
        assert_eq!(r.first_exit_s, None);
        assert_eq!(r.status, TrialStatus::NotCaptured);
        assert_eq!(r.settle_time_s, 5.0);
    }
}
