//! Steady, uniform wind: the seed paper's wind model (§4.3, eqs. 34–35).

use super::WindModel;
use crosswind_core::Vec2;

/// The same wind everywhere, at all times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantWind {
    pub wind_mps: Vec2,
}

impl ConstantWind {
    /// Wind of `speed_mps` blowing *towards* `direction_rad` (CCW from +x),
    /// the paper's ψw convention.
    pub fn towards(speed_mps: f64, direction_rad: f64) -> Self {
        Self { wind_mps: Vec2::from_polar(speed_mps, direction_rad) }
    }

    pub fn calm() -> Self {
        Self { wind_mps: Vec2::ZERO }
    }
}

impl WindModel for ConstantWind {
    #[inline]
    fn wind_mps(&mut self, _time_s: f64, _position_m: Vec2) -> Vec2 {
        self.wind_mps
    }
}
