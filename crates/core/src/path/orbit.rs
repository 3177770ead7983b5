//! A circular orbit (loiter) about a centre, clockwise or counter-clockwise.

use super::{PathFrame, PathGeometry};
use crate::error::InvalidParameter;
use crate::vec2::Vec2;
use serde::{Deserialize, Serialize};

/// Sense of circulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitDirection {
    /// Counter-clockwise (left turns), s = +1.
    CounterClockwise,
    /// Clockwise (right turns), s = −1: the paper's circle (docs/modelling-choices.md M7).
    Clockwise,
}

impl OrbitDirection {
    /// s = +1 for counter-clockwise, −1 for clockwise.
    #[inline]
    pub fn sign(self) -> f64 {
        match self {
            OrbitDirection::CounterClockwise => 1.0,
            OrbitDirection::Clockwise => -1.0,
        }
    }
}

/// Circle of `radius_m` about `centre_m`.
///
/// Cross-track error d = −s·(|p − c| − R): for a clockwise orbit the left of
/// the track is outside, which makes this the paper's eq. (32) d = R′ − Rc;
/// tangent t̂ = s·(−û_y, û_x) with û = (p − c)/|p − c| (docs/modelling-choices.md M7). At the centre itself û is undefined; crosswind takes
/// û = +x there so that every position has a finite answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "OrbitSpec", into = "OrbitSpec")]
pub struct Orbit {
    centre_m: Vec2,
    radius_m: f64,
    direction: OrbitDirection,
}

#[derive(Serialize, Deserialize)]
struct OrbitSpec {
    centre_m: Vec2,
    radius_m: f64,
    direction: OrbitDirection,
}

impl TryFrom<OrbitSpec> for Orbit {
    type Error = InvalidParameter;
    fn try_from(s: OrbitSpec) -> Result<Self, Self::Error> {
        Orbit::new(s.centre_m, s.radius_m, s.direction)
    }
}
impl From<Orbit> for OrbitSpec {
    fn from(o: Orbit) -> Self {
        OrbitSpec { centre_m: o.centre_m, radius_m: o.radius_m, direction: o.direction }
    }
}

impl Orbit {
    pub fn new(centre_m: Vec2, radius_m: f64, direction: OrbitDirection) -> Result<Self, InvalidParameter> {
        InvalidParameter::require_finite("centre_m.x", centre_m.x)?;
        InvalidParameter::require_finite("centre_m.y", centre_m.y)?;
        InvalidParameter::require_positive("radius_m", radius_m)?;
        Ok(Self { centre_m, radius_m, direction })
    }

    pub fn centre_m(&self) -> Vec2 {
        self.centre_m
    }

    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }

    pub fn direction(&self) -> OrbitDirection {
        self.direction
    }

    /// Signed curvature κ = s/R.
    pub fn curvature_per_m(&self) -> f64 {
        self.direction.sign() / self.radius_m
    }

    #[inline]
    fn radial_unit(&self, position_m: Vec2) -> (Vec2, f64) {
        let r = position_m - self.centre_m;
        let dist = r.norm();
        // At the centre itself û is undefined (see above); a NaN position
        // must stay NaN, so that the loop sees the trial diverge, rather than
        // be taken for the centre.
        if dist > 0.0 || dist.is_nan() { (r * (1.0 / dist), dist) } else { (Vec2::new(1.0, 0.0), 0.0) }
    }
}

impl PathGeometry for Orbit {
    #[inline]
    fn locate(&self, position_m: Vec2) -> PathFrame {
        let s = self.direction.sign();
        let (u, dist) = self.radial_unit(position_m);
        PathFrame {
            closest_m: self.centre_m + u * self.radius_m,
            tangent: u.perp() * s,
            curvature_per_m: s / self.radius_m,
            cross_track_m: -s * (dist - self.radius_m),
            along_track_m: s * self.radius_m * u.angle(),
        }
    }

    /// Two-circle intersection; the forward point is the one rotated from
    /// the radial direction in the sense of circulation.
    #[inline]
    fn forward_intersection(&self, position_m: Vec2, radius_m: f64) -> Option<Vec2> {
        let (u, dist) = self.radial_unit(position_m);
        let rc = self.radius_m;
        if dist <= 0.0 || dist > rc + radius_m || dist < (rc - radius_m).abs() {
            return None;
        }
        // Distance from the centre, along û, to the chord joining the intersections.
        let a = (dist * dist + rc * rc - radius_m * radius_m) / (2.0 * dist);
        let h2 = rc * rc - a * a;
        if !h2.is_finite() {
            return None;
        }
        let h = h2.max(0.0).sqrt();
        Some(self.centre_m + u * a + u.perp() * (self.direction.sign() * h))
    }

    #[inline]
    fn point_at(&self, along_track_m: f64) -> Vec2 {
        let theta = self.direction.sign() * along_track_m / self.radius_m;
        self.centre_m + Vec2::from_angle(theta) * self.radius_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn orbit(direction: OrbitDirection) -> Orbit {
        Orbit::new(Vec2::ZERO, 250.0, direction).unwrap()
    }

    #[test]
    fn a_nan_position_gives_a_nan_error_not_the_centre() {
        // A diverged state must not look like a vehicle at the centre
        // (|d| = radius, finite), or the loop would never flag it.
        for p in [Vec2::new(f64::NAN, 0.0), Vec2::new(0.0, f64::NAN)] {
            let f = orbit(OrbitDirection::Clockwise).locate(p);
            assert!(f.cross_track_m.is_nan(), "{f:?}");
        }
        // The centre itself keeps its convention: d = ±radius.
        assert_eq!(orbit(OrbitDirection::Clockwise).locate(Vec2::ZERO).cross_track_m.abs(), 250.0);
    }

    #[test]
    fn clockwise_orbit_is_the_papers_eq_32() {
        // Paper: d = R' − Rc on its clockwise circle; outside is LEFT of travel.
        let f = orbit(OrbitDirection::Clockwise).locate(Vec2::new(260.0, 0.0));
        assert!((f.cross_track_m - 10.0).abs() < 1e-12);
        // Travelling clockwise at (R, 0) means heading south (ψp = −90°).
        assert!((f.tangent.x).abs() < 1e-15 && (f.tangent.y + 1.0).abs() < 1e-15);
        assert!((f.curvature_per_m + 1.0 / 250.0).abs() < 1e-15);
    }

    #[test]
    fn counter_clockwise_orbit_has_inside_on_the_left() {
        let f = orbit(OrbitDirection::CounterClockwise).locate(Vec2::new(240.0, 0.0));
        assert!((f.cross_track_m - 10.0).abs() < 1e-12);
        assert!((f.tangent.y - 1.0).abs() < 1e-15);
        assert!((f.curvature_per_m - 1.0 / 250.0).abs() < 1e-15);
    }

    #[test]
    fn cross_track_rate_is_positive_when_drifting_left() {
        // CW orbit at (250, 0), drifting outward (+x) = drifting left.
        let f = orbit(OrbitDirection::Clockwise).locate(Vec2::new(250.0, 0.0));
        assert!((f.cross_track_rate(Vec2::new(3.0, -25.0)) - 3.0).abs() < 1e-12);
        // CCW orbit: outward is right, so ḋ < 0.
        let f = orbit(OrbitDirection::CounterClockwise).locate(Vec2::new(250.0, 0.0));
        assert!((f.cross_track_rate(Vec2::new(3.0, 25.0)) + 3.0).abs() < 1e-12);
    }

    #[test]
    fn forward_intersection_is_ahead_in_the_sense_of_travel() {
        for dir in [OrbitDirection::Clockwise, OrbitDirection::CounterClockwise] {
            let o = orbit(dir);
            let p = Vec2::new(250.0, 0.0);
            let q = o.forward_intersection(p, 150.0).unwrap();
            assert!(((q - p).norm() - 150.0).abs() < 1e-9);
            assert!((q.norm() - 250.0).abs() < 1e-9);
            // Forward: the tangent at p points towards q.
            assert!(o.locate(p).tangent.dot(q - p) > 0.0);
        }
        let o = orbit(OrbitDirection::Clockwise);
        assert!(o.forward_intersection(Vec2::new(600.0, 0.0), 150.0).is_none());
        assert!(o.forward_intersection(Vec2::new(10.0, 0.0), 150.0).is_none());
        assert!(o.forward_intersection(Vec2::ZERO, 150.0).is_none());
    }

    #[test]
    fn centre_has_a_finite_frame() {
        let f = orbit(OrbitDirection::Clockwise).locate(Vec2::ZERO);
        assert!((f.cross_track_m + 250.0).abs() < 1e-12, "inside a CW orbit is right of travel");
        assert!(f.tangent.is_finite());
    }

    #[test]
    fn point_at_inverts_along_track() {
        for dir in [OrbitDirection::Clockwise, OrbitDirection::CounterClockwise] {
            let o = orbit(dir);
            let p = Vec2::new(100.0, -180.0);
            let f = o.locate(p);
            assert!((o.point_at(f.along_track_m) - f.closest_m).norm() < 1e-9);
        }
    }

    #[test]
    fn rejects_bad_radius() {
        assert!(Orbit::new(Vec2::ZERO, 0.0, OrbitDirection::Clockwise).is_err());
        assert!(Orbit::new(Vec2::ZERO, -5.0, OrbitDirection::Clockwise).is_err());
    }
}
