//! The straight multi-lane road of the road frame: lanes, lane centres, road edges.

use serde::{Deserialize, Serialize};

use super::Obb;

/// A straight road of equal-width lanes; lane 0 is the rightmost, its right edge at `y = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// Number of lanes (>= 1).
    pub lanes: u32,
    /// Width of every lane (m).
    pub lane_width: f64,
}

impl Road {
    /// The paper's road: three lanes of 4 m.
    #[must_use]
    pub const fn paper() -> Self {
        Self { lanes: 3, lane_width: 4.0 }
    }

    /// Lateral position of the left road edge (m).
    #[must_use]
    pub fn width(&self) -> f64 {
        f64::from(self.lanes) * self.lane_width
    }

    /// Lateral position of the centre of lane `lane` (m).
    #[must_use]
    pub fn lane_centre(&self, lane: u32) -> f64 {
        (f64::from(lane) + 0.5) * self.lane_width
    }

    /// The lane a lateral position is in; positions off the road count as the nearest lane.
    #[must_use]
    pub fn lane_of(&self, y: f64) -> u32 {
        let k = (y / self.lane_width).floor();
        k.clamp(0.0, f64::from(self.lanes - 1)) as u32
    }

    /// True when any part of the rectangle is off the paved road (touching an edge is on it).
    #[must_use]
    pub fn is_off_road(&self, zone: &Obb) -> bool {
        let ry = zone.radius_along(&super::Vec2::y());
        zone.centre.y - ry < 0.0 || zone.centre.y + ry > self.width()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    #[test]
    fn lanes_and_edges() {
        let r = Road::paper();
        assert_eq!(r.width(), 12.0);
        assert_eq!([r.lane_centre(0), r.lane_centre(1), r.lane_centre(2)], [2.0, 6.0, 10.0]);
        assert_eq!([r.lane_of(-1.0), r.lane_of(3.99), r.lane_of(4.0), r.lane_of(11.9), r.lane_of(13.0)], [0, 0, 1, 2, 2]);
        // A 2.5 m wide zone at the left lane centre is on the road; 0.75 m further it touches.
        assert!(!r.is_off_road(&Obb::new(Vec2::new(0.0, 10.0), 0.0, 2.75, 1.25)));
        assert!(!r.is_off_road(&Obb::new(Vec2::new(0.0, 10.75), 0.0, 2.75, 1.25)));
        assert!(r.is_off_road(&Obb::new(Vec2::new(0.0, 10.76), 0.0, 2.75, 1.25)));
        // Heading matters: a yawed box sticks out with its corner.
        assert!(r.is_off_road(&Obb::new(Vec2::new(0.0, 10.5), 0.2, 2.75, 1.25)));
    }
}
