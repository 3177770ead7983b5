//! Steady wind plus discrete gusts: the campaign's per-trial wind field.

use super::WindModel;
use super::gust::OneMinusCosineGust;
use crosswind_core::Vec2;

/// A steady mean wind with any number of discrete gusts superposed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SteadyWithGusts {
    pub mean_mps: Vec2,
    pub gusts: Vec<OneMinusCosineGust>,
}

impl WindModel for SteadyWithGusts {
    #[inline]
    fn wind_mps(&mut self, time_s: f64, _position_m: Vec2) -> Vec2 {
        let mut w = self.mean_mps;
        for g in &self.gusts {
            w += g.velocity_mps(time_s);
        }
        w
    }

    #[inline]
    fn gust_speed_mps(&self, time_s: f64) -> f64 {
        super::gust_speed_of(&self.gusts, time_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wind::gust::GustShape;

    #[test]
    fn gusts_add_to_the_mean() {
        let g = OneMinusCosineGust {
            onset_s: 1.0,
            duration_s: 2.0,
            amplitude_mps: 4.0,
            direction: Vec2::new(1.0, 0.0),
            shape: GustShape::Pulse,
        };
        let mut w = SteadyWithGusts { mean_mps: Vec2::new(0.0, 5.0), gusts: vec![g, g] };
        assert_eq!(w.wind_mps(0.0, Vec2::ZERO), Vec2::new(0.0, 5.0));
        let peak = w.wind_mps(2.0, Vec2::ZERO);
        assert!((peak.x - 8.0).abs() < 1e-12 && (peak.y - 5.0).abs() < 1e-12);
    }
}
