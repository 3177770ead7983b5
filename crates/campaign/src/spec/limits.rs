//! The range every number of a campaign file may take, and how numbers are
//! printed in messages.
//!
//! Policy (README "Input ranges"): every input has a physical range below,
//! and a file is refused at load time (exit status 2, naming the key) unless
//! *every value its distribution can draw* lies inside it — for a bounded
//! distribution its support, for an unbounded one the largest draw the
//! sampler can return in f64 (see [`super::distribution::Z_MAX`]). No draw is
//! therefore ever checked during a run, and no trial can meet an infinite
//! or out-of-range input. The ranges are wide enough that no campaign of a
//! fixed-wing UAV meets them in good faith; they exist to keep every
//! derived quantity (u_max = v²/r, Dryden scale lengths, step counts)
//! finite.

use std::fmt;

/// A closed (or, at the bottom, half-open) interval an input must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    pub lo: f64,
    pub hi: f64,
    /// `lo` itself is excluded (the input must be > lo).
    pub lo_open: bool,
    pub unit: &'static str,
}

impl Limit {
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self { lo, hi, lo_open: false, unit }
    }
    pub const fn positive(hi: f64, unit: &'static str) -> Self {
        Self { lo: 0.0, hi, lo_open: true, unit }
    }

    pub fn contains(&self, v: f64) -> bool {
        v.is_finite() && v <= self.hi && if self.lo_open { v > self.lo } else { v >= self.lo }
    }

    /// Checks one given value: `Err` holds the message (without the key).
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) { Ok(v) } else { Err(format!("must be {self}, got {}", num(v))) }
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { "(" } else { "[" };
        write!(f, "in {open}{}, {}]", num(self.lo), num(self.hi))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// Speeds: airspeed, wind, gusts, Dryden σ and W20, m/s.
pub const SPEED_MPS: Limit = Limit::closed(0.0, 1e3, "m/s");
/// The airspeed, m/s.
pub const AIRSPEED_MPS: Limit = Limit::positive(1e3, "m/s");
/// Angles: directions, heading offsets, direction biases, degrees. Any
/// finite angle means something, but beyond 1e5° an f64 keeps under 1e-11°
/// of resolution and nobody writes it on purpose.
pub const ANGLE_DEG: Limit = Limit::closed(-1e5, 1e5, "degrees");
/// Positions and offsets, m.
pub const POSITION_M: Limit = Limit::closed(-1e7, 1e7, "m");
/// Lengths that must be positive (radii, bands, scale lengths), m.
pub const LENGTH_M: Limit = Limit::positive(1e7, "m");
/// Times within a trial (gust onsets, ramp starts), s.
pub const TIME_S: Limit = Limit::closed(-1e9, 1e9, "s");
/// Durations and time constants that may be zero, s.
pub const DURATION_S: Limit = Limit::closed(0.0, 1e9, "s");
/// Durations that must be positive, s.
pub const POSITIVE_DURATION_S: Limit = Limit::positive(1e9, "s");
/// Lateral-acceleration limit, m/s² (1e5 is ten thousand g).
pub const ACCELERATION_MPS2: Limit = Limit::positive(1e5, "m/s²");
/// Dimensionless factors (the wind-estimate scale, wind as a fraction of airspeed).
pub const FACTOR: Limit = Limit::closed(0.0, 1e3, "");
/// Height above ground of the Dryden model, m (MIL-F-8785C's low-altitude
/// forms are written for h < 1000 ft; beyond 20 km they mean nothing).
pub const ALTITUDE_M: Limit = Limit::positive(2e4, "m");
/// Navigation position error σ, m.
pub const POSITION_SIGMA_M: Limit = Limit::closed(0.0, 1e6, "m");

/// Most trials in one campaign (`trials` and `--trials`): 10¹² trials is
/// weeks of a large cluster; beyond it the trial index and every count
/// derived from it stop being something a run can finish.
pub const MAX_TRIALS: u64 = 1_000_000_000_000;
/// Most steps per trial (duration_s / dt_s): 10⁸ steps take about a second
/// per law; a `dt_s` that asks for more is a typo.
pub const MAX_STEPS: f64 = 1e8;
/// Longest campaign name, characters (it becomes a folder name, with
/// `.NAME.partial` and lock files beside it).
pub const MAX_NAME_CHARS: usize = 100;

/// A number as a message shows it: plain for ordinary magnitudes, in
/// exponent form for huge or tiny ones (f64's `Display` prints 1e308 as
/// 309 digits).
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-4..1e5).contains(&a) { format!("{v}") } else { format!("{v:e}") }
}

/// Rewrites every run of more than 15 digits in a message (serde prints
/// floats through `Display`) in exponent form.
pub fn shorten_numbers(msg: &str) -> String {
    let bytes = msg.as_bytes();
    let mut out = String::with_capacity(msg.len());
    let mut i = 0;
    while i < bytes.len() {
        let start = i;
        if bytes[i].is_ascii_digit() && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_')) {
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            let token = &msg[start..i];
            let digits = token.bytes().filter(u8::is_ascii_digit).count();
            match token.trim_end_matches('.').parse::<f64>() {
                Ok(v) if digits > 15 => out.push_str(&format!("{v:e}")),
                _ => out.push_str(token),
            }
            continue;
        }
        let ch = msg[i..].chars().next().unwrap_or(' ');
        out.push(ch);
        i += ch.len_utf8();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_numbers_are_printed_in_exponent_form() {
        assert_eq!(num(1e308), "1e308");
        assert_eq!(num(-2.5e-300), "-2.5e-300");
        assert_eq!(num(12.5), "12.5");
        assert_eq!(num(0.0), "0");
        let long = format!("invalid value: floating point `{}`, expected u64", 1e308);
        assert!(long.len() > 300);
        assert_eq!(shorten_numbers(&long), "invalid value: floating point `1e308`, expected u64");
        assert_eq!(shorten_numbers("law[2] at line 12: 3.5"), "law[2] at line 12: 3.5");
    }

    #[test]
    fn limits_say_their_interval() {
        assert_eq!(SPEED_MPS.check(1e300).unwrap_err(), "must be in [0, 1000] m/s, got 1e300");
        assert!(AIRSPEED_MPS.check(0.0).is_err() && AIRSPEED_MPS.check(25.0).is_ok());
        assert!(!SPEED_MPS.contains(f64::NAN) && !SPEED_MPS.contains(f64::INFINITY));
    }
}
