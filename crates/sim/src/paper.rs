//! The seed paper's eight scenarios (Ratnoo, Sujit & Kothari 2011, Figs. 3–6)
//! and its published maximum errors (Ratnoo, Sujit & Kothari 2011, Sec. 5, Figs. 3–6).
//!
//! Choices where the paper is silent (docs/modelling-choices.md M1–M12): the straight line starts
//! on the path at the origin heading along it (item 9); the circle is flown
//! clockwise from (250, 0) heading south, with the wind blowing outward at
//! ψw = 0 (items 8–9); both laws are clipped at ±v²/r_min (item 4); the
//! step is 0.01 s with the command held over it and the arc integrated
//! exactly (item 12). Durations follow the figures' axes: 40 s on the line,
//! 180 s on the circle.

use crate::metrics::TrialMetrics;
use crate::record::Observer;
use crate::simulate::{InitialState, SimConfig, simulate};
use crate::vehicle::VehicleParams;
use crate::wind::ConstantWind;
use crosswind_core::guidance::{Aogl, Nlgl};
use crosswind_core::{GuidanceLaw, Line, Orbit, OrbitDirection, Path, Vec2};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// Airspeed of the paper's vehicle, m/s.
pub const AIRSPEED_MPS: f64 = 25.0;
/// Error band, m.
pub const BAND_M: f64 = 4.0;
/// Step used for the reproduction, s.
pub const DT_S: f64 = 0.01;

/// Which of the paper's two paths.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaperPath {
    /// y = x through the origin, ψp = 45°.
    Line,
    /// Clockwise circle of radius 250 m about the origin.
    Circle,
}

impl PaperPath {
    pub fn as_str(self) -> &'static str {
        match self {
            PaperPath::Line => "line",
            PaperPath::Circle => "circle",
        }
    }
}

/// The paper's two laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaperLaw {
    Aogl,
    Nlgl,
}

impl PaperLaw {
    pub fn as_str(self) -> &'static str {
        match self {
            PaperLaw::Aogl => "aogl",
            PaperLaw::Nlgl => "nlgl",
        }
    }

    pub fn build(self) -> Box<dyn GuidanceLaw + Send> {
        match self {
            PaperLaw::Aogl => Box::new(Aogl::default()),
            PaperLaw::Nlgl => Box::new(Nlgl::default()),
        }
    }
}

/// One published scenario with its published maximum errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperScenario {
    pub figure: &'static str,
    pub path: PaperPath,
    /// Wind speed as a fraction of airspeed.
    pub wind_fraction: f64,
    /// Published max |d| for AOGL, m.
    pub aogl_max_error_m: f64,
    /// Published max |d| for NLGL, m.
    pub nlgl_max_error_m: f64,
    /// Decimals printed for (AOGL, NLGL): 0 for "2", "≈ 3", "19"; 1 for "9.5".
    pub printed_decimals: (u8, u8),
}

impl PaperScenario {
    pub fn paper_max_error_m(&self, law: PaperLaw) -> f64 {
        match law {
            PaperLaw::Aogl => self.aogl_max_error_m,
            PaperLaw::Nlgl => self.nlgl_max_error_m,
        }
    }

    /// The acceptance interval crosswind holds itself to: ±5 % of the
    /// published value, or ± half a unit of the last printed digit where that
    /// is wider (a value printed as "2" or "≈ 3" only claims [1.5, 2.5) or
    /// [2.5, 3.5)); and for Fig. 5 AOGL, where the text (4.2 m) and the plot
    /// (≈ 4.8 m) disagree, 4.2–4.9 m (docs/modelling-choices.md M9).
    ///
    /// The printed-precision widening matters for two rows only, AOGL on the
    /// line at 0.2v and 0.3v; every other row is held to ±5 %.
    pub fn tolerance_m(&self, law: PaperLaw) -> (f64, f64) {
        if self.figure == "5" && law == PaperLaw::Aogl {
            return (4.2, 4.9);
        }
        let v = self.paper_max_error_m(law);
        let decimals = match law {
            PaperLaw::Aogl => self.printed_decimals.0,
            PaperLaw::Nlgl => self.printed_decimals.1,
        };
        let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
        let half_width = (0.05 * v).max(half_unit);
        (v - half_width, v + half_width)
    }

    /// Whether `max_error_m` is within ±5 % of the published value (the
    /// strict criterion, reported next to the tolerance above).
    pub fn within_five_percent(&self, law: PaperLaw, max_error_m: f64) -> bool {
        let v = self.paper_max_error_m(law);
        (max_error_m - v).abs() <= 0.05 * v
    }

    pub fn wind_speed_mps(&self) -> f64 {
        self.wind_fraction * AIRSPEED_MPS
    }

    /// Direction the wind blows towards, rad.
    pub fn wind_direction_rad(&self) -> f64 {
        match self.path {
            PaperPath::Line => 3.0 * FRAC_PI_4,
            PaperPath::Circle => 0.0,
        }
    }

    pub fn path_geometry(&self) -> Path {
        match self.path {
            PaperPath::Line => Path::Line(Line::new(Vec2::ZERO, FRAC_PI_4).expect("valid")),
            PaperPath::Circle => Path::Orbit(Orbit::new(Vec2::ZERO, 250.0, OrbitDirection::Clockwise).expect("valid")),
        }
    }

    pub fn initial_state(&self) -> InitialState {
        match self.path {
            PaperPath::Line => InitialState { position_m: Vec2::ZERO, heading_rad: FRAC_PI_4 },
            PaperPath::Circle => InitialState { position_m: Vec2::new(250.0, 0.0), heading_rad: -FRAC_PI_2 },
        }
    }

    pub fn duration_s(&self) -> f64 {
        match self.path {
            PaperPath::Line => 40.0,
            PaperPath::Circle => 180.0,
        }
    }

    pub fn sim_config(&self) -> SimConfig {
        SimConfig::new(DT_S, self.duration_s(), BAND_M).expect("valid")
    }

    /// Runs the scenario for one law.
    pub fn run<O: Observer>(&self, law: PaperLaw, observer: &mut O) -> TrialMetrics {
        let mut l = law.build();
        let mut wind = ConstantWind::towards(self.wind_speed_mps(), self.wind_direction_rad());
        simulate(
            &self.sim_config(),
            VehicleParams::paper(),
            &self.path_geometry(),
            &mut l,
            &mut wind,
            self.initial_state(),
            observer,
        )
    }
}

/// The eight scenarios of the paper's Figs. 3–6, in the paper's order.
pub fn scenarios() -> [PaperScenario; 8] {
    let s = |figure, path, wind_fraction, aogl, nlgl, printed_decimals| PaperScenario {
        figure,
        path,
        wind_fraction,
        aogl_max_error_m: aogl,
        nlgl_max_error_m: nlgl,
        printed_decimals,
    };
    [
        s("3", PaperPath::Line, 0.2, 2.0, 9.5, (0, 1)),
        s("4", PaperPath::Line, 0.3, 3.0, 14.5, (0, 1)),
        s("4", PaperPath::Line, 0.4, 6.0, 19.0, (0, 0)),
        s("4", PaperPath::Line, 0.5, 9.5, 25.0, (1, 0)),
        s("5", PaperPath::Circle, 0.3, 4.2, 16.0, (1, 0)),
        s("6", PaperPath::Circle, 0.25, 3.3, 12.9, (1, 1)),
        s("6", PaperPath::Circle, 0.35, 6.2, 18.1, (1, 1)),
        s("6", PaperPath::Circle, 0.45, 10.4, 25.2, (1, 1)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::NoRecord;

    #[test]
    fn every_published_row_is_reproduced() {
        let mut failures = Vec::new();
        for s in scenarios() {
            for law in [PaperLaw::Aogl, PaperLaw::Nlgl] {
                let m = s.run(law, &mut NoRecord);
                let (lo, hi) = s.tolerance_m(law);
                let ok = (lo..=hi).contains(&m.peak_abs_error_m);
                eprintln!(
                    "Fig. {} {} {:.2}v {}: paper {:.1} m, crosswind {:.3} m {}",
                    s.figure,
                    s.path.as_str(),
                    s.wind_fraction,
                    law.as_str(),
                    s.paper_max_error_m(law),
                    m.peak_abs_error_m,
                    if ok { "ok" } else { "OUT OF TOLERANCE" }
                );
                if !ok {
                    failures.push((s.figure, s.wind_fraction, law, m.peak_abs_error_m));
                }
            }
        }
        assert!(failures.is_empty(), "out of tolerance: {failures:?}");
    }

    #[test]
    fn fourteen_of_sixteen_rows_are_within_five_percent() {
        // Pins the current state honestly: the two AOGL line rows at 0.2v and
        // 0.3v sit outside ±5 % (1.88 m vs "2", 3.40 m vs "≈ 3"; the saturated
        // estimate w²/(2·u_max) is 3.375 m at 0.3v). If a change moves them,
        // this test says so.
        let mut strict = 0;
        let mut outside = Vec::new();
        for s in scenarios() {
            for law in [PaperLaw::Aogl, PaperLaw::Nlgl] {
                let m = s.run(law, &mut NoRecord).peak_abs_error_m;
                if s.within_five_percent(law, m)
                    || (s.figure == "5" && law == PaperLaw::Aogl && (4.2..=4.9).contains(&m))
                {
                    strict += 1;
                } else {
                    outside.push((s.wind_fraction, law.as_str()));
                }
            }
        }
        assert_eq!(strict, 14, "outside ±5 %: {outside:?}");
        assert_eq!(outside, vec![(0.2, "aogl"), (0.3, "aogl")]);
    }

    #[test]
    fn saturated_peak_follows_the_analytic_estimate() {
        // Once AOGL saturates its peak is ≈ w²/(2·u_max) (0.5v: 9.4 m).
        let s = scenarios()[3];
        let w = s.wind_speed_mps();
        let estimate = w * w / (2.0 * VehicleParams::paper().u_max_mps2());
        let m = s.run(PaperLaw::Aogl, &mut NoRecord).peak_abs_error_m;
        assert!((m - estimate).abs() < 0.05 * estimate, "{m} vs {estimate}");
    }
}
