//! An infinite straight line through a point at a given angle.

use super::{PathFrame, PathGeometry};
use crate::error::InvalidParameter;
use crate::vec2::Vec2;
use serde::{Deserialize, Serialize};

/// Straight line through `origin_m`, travelled in the direction `angle_rad`
/// (paper §4.1, eqs. 30–31: d = R sin(θ − ψ_p)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LineSpec", into = "LineSpec")]
pub struct Line {
    origin_m: Vec2,
    angle_rad: f64,
    tangent: Vec2,
}

#[derive(Serialize, Deserialize)]
struct LineSpec {
    origin_m: Vec2,
    angle_rad: f64,
}

impl TryFrom<LineSpec> for Line {
    type Error = InvalidParameter;
    fn try_from(s: LineSpec) -> Result<Self, Self::Error> {
        Line::new(s.origin_m, s.angle_rad)
    }
}
impl From<Line> for LineSpec {
    fn from(l: Line) -> Self {
        LineSpec { origin_m: l.origin_m, angle_rad: l.angle_rad }
    }
}

impl Line {
    pub fn new(origin_m: Vec2, angle_rad: f64) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_finite("origin_m.x", origin_m.x)?;
        InvalidParameter::require_finite("origin_m.y", origin_m.y)?;
        InvalidParameter::require_finite("angle_rad", angle_rad)?;
        Ok(Self { origin_m, angle_rad, tangent: Vec2::from_angle(angle_rad) })
    }

    pub fn origin_m(&self) -> Vec2 {
        self.origin_m
    }

    pub fn angle_rad(&self) -> f64 {
        self.angle_rad
    }

    pub fn tangent(&self) -> Vec2 {
        self.tangent
    }
}

impl PathGeometry for Line {
    #[inline]
    fn locate(&self, position_m: Vec2) -> PathFrame {
        let r = position_m - self.origin_m;
        let along = self.tangent.dot(r);
        PathFrame {
            closest_m: self.origin_m + self.tangent * along,
            tangent: self.tangent,
            curvature_per_m: 0.0,
            cross_track_m: self.tangent.cross(r),
            along_track_m: along,
        }
    }

    #[inline]
    fn forward_intersection(&self, position_m: Vec2, radius_m: f64) -> Option<Vec2> {
        let r = position_m - self.origin_m;
        let d = self.tangent.cross(r);
        let gap = radius_m * radius_m - d * d;
        if gap < 0.0 || !gap.is_finite() {
            return None;
        }
        let along = self.tangent.dot(r) + gap.sqrt();
        Some(self.origin_m + self.tangent * along)
    }

    #[inline]
    fn forward_intersection_from(&self, frame: &PathFrame, _position_m: Vec2, radius_m: f64) -> Option<Vec2> {
        let d = frame.cross_track_m;
        let gap = radius_m * radius_m - d * d;
        // `contains` is false for NaN too.
        if (0.0..f64::INFINITY).contains(&gap) { Some(frame.closest_m + self.tangent * gap.sqrt()) } else { None }
    }

    #[inline]
    fn point_at(&self, along_track_m: f64) -> Vec2 {
        self.origin_m + self.tangent * along_track_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_4;

    fn paper_line() -> Line {
        Line::new(Vec2::ZERO, FRAC_PI_4).unwrap()
    }

    #[test]
    fn cross_track_is_positive_left_of_travel() {
        // Travel along y = x towards the north-east: (0, 10) is to the left.
        let f = paper_line().locate(Vec2::new(0.0, 10.0));
        assert!((f.cross_track_m - 10.0 / 2f64.sqrt()).abs() < 1e-12);
        let f = paper_line().locate(Vec2::new(10.0, 0.0));
        assert!((f.cross_track_m + 10.0 / 2f64.sqrt()).abs() < 1e-12);
        assert!((f.along_track_m - 10.0 / 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(f.curvature_per_m, 0.0);
    }

    #[test]
    fn cross_track_rate_matches_paper_eq_36() {
        // ḋ = v sin(ψ − ψp) + v_w sin(ψw − ψp) for v = 25, ψ = 60°, wind 5 m/s at 135°.
        let line = paper_line();
        let (v, psi, vw, psiw) = (25.0, 60f64.to_radians(), 5.0, 135f64.to_radians());
        let vg = Vec2::from_polar(v, psi) + Vec2::from_polar(vw, psiw);
        let f = line.locate(Vec2::new(3.0, 1.0));
        let expected = v * (psi - FRAC_PI_4).sin() + vw * (psiw - FRAC_PI_4).sin();
        assert!((f.cross_track_rate(vg) - expected).abs() < 1e-12);
        assert!((f.tangent_angle_rad() - FRAC_PI_4).abs() < 1e-15);
    }

    #[test]
    fn matches_paper_eq_30() {
        // d = R sin(θ − ψp) with R, θ the range and bearing from W1.
        let p = Vec2::new(-7.0, 31.0);
        let d = paper_line().locate(p).cross_track_m;
        assert!((d - p.norm() * (p.angle() - FRAC_PI_4).sin()).abs() < 1e-12);
    }

    #[test]
    fn forward_intersection_lies_ahead_at_the_radius() {
        let line = paper_line();
        let p = Vec2::new(0.0, 20.0);
        let q = line.forward_intersection(p, 150.0).unwrap();
        assert!(((q - p).norm() - 150.0).abs() < 1e-9);
        assert!(line.locate(q).cross_track_m.abs() < 1e-9);
        assert!(line.locate(q).along_track_m > line.locate(p).along_track_m);
        assert!(line.forward_intersection(Vec2::new(0.0, 300.0), 150.0).is_none());
        // The frame-based form agrees.
        let q2 = line.forward_intersection_from(&line.locate(p), p, 150.0).unwrap();
        assert!((q - q2).norm() < 1e-12);
        let far = Vec2::new(0.0, 300.0);
        assert!(line.forward_intersection_from(&line.locate(far), far, 150.0).is_none());
    }

    #[test]
    fn rejects_non_finite_parameters() {
        assert!(Line::new(Vec2::new(f64::NAN, 0.0), 0.0).is_err());
        assert!(Line::new(Vec2::ZERO, f64::INFINITY).is_err());
    }
}
