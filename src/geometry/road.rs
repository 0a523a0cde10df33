//! The multi-lane road of the road frame: lanes, lane centres, road edges, and the
//! stretches where the drivable lanes differ from the through lanes (an acceleration lane
//! beside them, an on-ramp before them, a lane that has dropped).

use serde::{Deserialize, Serialize};

use super::Obb;

/// A straight road of equal-width lanes; lane 0 is the rightmost through lane, its right
/// edge at `y = 0`. Everywhere but in its [`LaneSpan`]s the drivable lanes are the through
/// lanes `0..lanes`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Road {
    /// Number of through lanes (>= 1).
    pub lanes: u32,
    /// Width of every lane (m).
    pub lane_width: f64,
    /// Stretches with other drivable lanes, in order along the road and not overlapping
    /// (none on a road of one lane count).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spans: Vec<LaneSpan>,
}

/// Where a stretch is unbounded: `from_x = -UNBOUNDED_M` reaches back past the road's
/// start, `to_x = UNBOUNDED_M` on past its end (finite, so that records stay valid JSON).
pub const UNBOUNDED_M: f64 = f64::MAX;

/// A stretch `[from_x, to_x)` of the road where the drivable lanes are `lowest..=highest`
/// (negative lanes lie right of lane 0: an acceleration lane is lane -1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaneSpan {
    /// Where the stretch begins (m).
    pub from_x: f64,
    /// Where it ends (m).
    pub to_x: f64,
    /// Rightmost drivable lane.
    pub lowest: i32,
    /// Leftmost drivable lane.
    pub highest: i32,
}

impl Road {
    /// The paper's road: three lanes of 4 m.
    #[must_use]
    pub const fn paper() -> Self {
        Self::uniform(3, 4.0)
    }

    /// A road of `lanes` through lanes of `lane_width` and nothing else.
    #[must_use]
    pub const fn uniform(lanes: u32, lane_width: f64) -> Self {
        Self { lanes, lane_width, spans: Vec::new() }
    }

    /// Lateral position of the left edge of the through lanes (m).
    #[must_use]
    pub fn width(&self) -> f64 {
        f64::from(self.lanes) * self.lane_width
    }

    /// Lateral position of the centre of through lane `lane` (m).
    #[must_use]
    pub fn lane_centre(&self, lane: u32) -> f64 {
        self.centre_of(i64::from(lane))
    }

    /// Lateral position of the centre of lane `lane`, negative lanes right of lane 0 (m).
    #[must_use]
    pub fn centre_of(&self, lane: i64) -> f64 {
        (lane as f64 + 0.5) * self.lane_width
    }

    /// The through lane a lateral position is in; positions off them count as the nearest.
    #[must_use]
    pub fn lane_of(&self, y: f64) -> u32 {
        let k = (y / self.lane_width).floor();
        k.clamp(0.0, f64::from(self.lanes - 1)) as u32
    }

    /// The drivable lanes at `x` (rightmost, leftmost).
    #[inline]
    #[must_use]
    pub fn lanes_at(&self, x: f64) -> (i64, i64) {
        self.spans
            .iter()
            .find(|s| s.from_x <= x && x < s.to_x)
            .map_or((0, i64::from(self.lanes) - 1), |s| (i64::from(s.lowest), i64::from(s.highest)))
    }

    /// The drivable lane at `x` that a lateral position is in; positions off them count as
    /// the nearest.
    #[inline]
    #[must_use]
    pub fn lane_at(&self, x: f64, y: f64) -> i64 {
        let (lo, hi) = self.lanes_at(x);
        ((y / self.lane_width).floor() as i64).clamp(lo, hi)
    }

    /// The lane of any stretch of the road that a lateral position is in; positions off
    /// every lane count as the nearest. Unlike [`Road::lane_at`] it does not hold the lane to
    /// those drivable where the vehicle is: a car seen on a lane before that lane begins (one
    /// joining from a lane that leads into the route) is in the lane it drives along.
    #[must_use]
    pub fn lane_across(&self, y: f64) -> i64 {
        let (lowest, highest) = self.lane_range();
        ((y / self.lane_width).floor() as i64).clamp(lowest, highest)
    }

    /// The rightmost and leftmost lanes of any stretch of the road, the through lanes
    /// among them.
    #[must_use]
    pub fn lane_range(&self) -> (i64, i64) {
        let lowest = self.spans.iter().map(|s| i64::from(s.lowest)).min().unwrap_or(0).min(0);
        let highest = self.spans.iter().map(|s| i64::from(s.highest)).max().unwrap_or(0).max(i64::from(self.lanes) - 1);
        (lowest, highest)
    }

    /// Where lane `lane`, drivable at `x`, ends ahead of `x`; `None` when it goes on to the
    /// end of the road or is not drivable at `x`.
    #[must_use]
    pub fn lane_end(&self, x: f64, lane: i64) -> Option<f64> {
        let has = |at: f64| {
            let (lo, hi) = self.lanes_at(at);
            (lo..=hi).contains(&lane)
        };
        if !has(x) {
            return None;
        }
        let mut bounds: Vec<f64> = self.spans.iter().flat_map(|s| [s.from_x, s.to_x]).filter(|b| *b > x && b.abs() < UNBOUNDED_M).collect();
        bounds.sort_by(f64::total_cmp);
        bounds.into_iter().find(|b| !has(*b))
    }

    /// True when any part of the rectangle is off the drivable lanes of the stretch that
    /// part is on (touching an edge is on it).
    #[inline]
    #[must_use]
    pub fn is_off_road(&self, zone: &Obb) -> bool {
        let ry = zone.radius_along(&super::Vec2::y());
        let (lo, hi) = (zone.centre.y - ry, zone.centre.y + ry);
        if self.spans.is_empty() {
            return lo < 0.0 || hi > self.width();
        }
        self.off_stretches(zone, lo, hi)
    }

    /// [`Road::is_off_road`] with stretches. A rectangle within one stretch is judged by its
    /// extent across the road (`lo..hi`); one across stretch boundaries is cut at them and
    /// each piece judged by its own extent against the lanes of its stretch, so that a
    /// yawed car's rear corner over a lane does not count as over it past that lane's end.
    fn off_stretches(&self, zone: &Obb, lo: f64, hi: f64) -> bool {
        let rx = zone.radius_along(&super::Vec2::x());
        let (x0, x1) = (zone.centre.x - rx, zone.centre.x + rx);
        let w = self.lane_width;
        let off = |(a, b): (i64, i64), (lo, hi): (f64, f64)| lo < a as f64 * w || hi > (b + 1) as f64 * w;
        let mut cuts: Vec<f64> = self.spans.iter().flat_map(|s| [s.from_x, s.to_x]).filter(|b| x0 < *b && *b < x1).collect();
        if cuts.is_empty() {
            return off(self.lanes_at(x0), (lo, hi)) || off(self.lanes_at(x1), (lo, hi));
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let corners = zone.corners();
        std::iter::once(x0)
            .chain(cuts.iter().copied())
            .zip(cuts.iter().copied().chain(std::iter::once(x1)))
            .any(|(a, b)| off(self.lanes_at(0.5 * (a + b)), extent_within(&corners, a, b)))
    }
}

/// The extent across the road (lowest, highest y) of the convex polygon `corners` where
/// `a <= x <= b`, for `a` and `b` within its extent along the road.
fn extent_within(corners: &[super::Vec2; 4], a: f64, b: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut take = |y: f64| {
        lo = lo.min(y);
        hi = hi.max(y);
    };
    for (i, p) in corners.iter().enumerate() {
        let q = corners[(i + 1) % corners.len()];
        if a <= p.x && p.x <= b {
            take(p.y);
        }
        for x in [a, b] {
            if (p.x - x) * (q.x - x) < 0.0 {
                take(p.y + (x - p.x) / (q.x - p.x) * (q.y - p.y));
            }
        }
    }
    (lo, hi)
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

    /// ramp3 in the frame of a route from its on-ramp: the ramp (lane -1 only) up to 500 m,
    /// the acceleration lane beside the three through lanes up to 800 m, then those alone.
    fn from_the_ramp() -> Road {
        let span = |from_x, to_x, lowest, highest| LaneSpan { from_x, to_x, lowest, highest };
        Road { spans: vec![span(-UNBOUNDED_M, 500.0, -1, -1), span(500.0, 800.0, -1, 2)], ..Road::uniform(3, 3.5) }
    }

    #[test]
    fn spans_set_the_drivable_lanes_by_stretch() {
        let r = from_the_ramp();
        assert_eq!([r.lanes_at(0.0), r.lanes_at(500.0), r.lanes_at(799.0), r.lanes_at(800.0)], [(-1, -1), (-1, 2), (-1, 2), (0, 2)]);
        // The lane a position is in, clamped to the lanes there.
        assert_eq!(
            [r.lane_at(100.0, -1.75), r.lane_at(100.0, 5.0), r.lane_at(600.0, -1.75), r.lane_at(600.0, 5.0), r.lane_at(900.0, -1.75)],
            [-1, -1, -1, 1, 0]
        );
        assert_eq!(r.centre_of(-1), -1.75);
        // Across the road, whatever is drivable where: lane 0 also before it begins at 500 m
        // (a car joining from the main road), the acceleration lane after it ends, and the
        // nearest lane of any stretch off the road.
        assert_eq!(
            [r.lane_across(1.75), r.lane_across(-1.75), r.lane_across(5.0), r.lane_across(-9.0), r.lane_across(20.0)],
            [0, -1, 1, -1, 2]
        );
        assert_eq!([Road::uniform(3, 3.5).lane_across(-1.0), Road::uniform(3, 3.5).lane_across(9.0)], [0, 2]);
        // A 4 m x 2 m zone in the acceleration lane is on the road on the ramp and beside
        // the through lanes, off it once any part passes the lane's end at 800 m.
        let zone = |x: f64, y: f64| Obb::new(Vec2::new(x, y), 0.0, 2.0, 1.0);
        assert!(!r.is_off_road(&zone(100.0, -1.75)));
        assert!(!r.is_off_road(&zone(700.0, -1.75)));
        assert!(!r.is_off_road(&zone(797.99, -1.75)));
        assert!(r.is_off_road(&zone(798.01, -1.75)));
        // In lane 0 it is off the ramp, also when only its front has left the ramp.
        assert!(r.is_off_road(&zone(100.0, 1.75)));
        assert!(r.is_off_road(&zone(499.0, 1.75)));
        assert!(!r.is_off_road(&zone(502.0, 1.75)));
        // A 4 m x 2 m zone in lane 0 yawed left (sin psi = 0.1), centre at y = 1 m: its right
        // side crosses y = 0 at 0.0501 m ahead of its centre (rear-right corner at
        // (-1.890, -0.195) from the centre's x, front-right at (2.090, 0.205)), so only the
        // part behind that is over the acceleration lane. It is on the road until that part
        // passes the lane's end (centre at 799.9499 m), not from when its front does (797.91 m).
        let yawed = |x: f64| Obb::new(Vec2::new(x, 1.0), 0.1f64.asin(), 2.0, 1.0);
        assert!(!r.is_off_road(&yawed(798.0)));
        assert!(!r.is_off_road(&yawed(799.94)));
        assert!(r.is_off_road(&yawed(799.96)));
        // Beside the lane it is on the road; wholly past the end, its corner is off it.
        assert!(!r.is_off_road(&yawed(700.0)) && r.is_off_road(&yawed(803.0)));
        // A zone longer than a stretch is judged at the boundaries inside it too.
        let long = Road { spans: vec![LaneSpan { from_x: 0.0, to_x: 10.0, lowest: 0, highest: 1 }], ..Road::uniform(3, 3.5) };
        assert!(long.is_off_road(&Obb::new(Vec2::new(5.0, 8.75), 0.0, 20.0, 1.0)));
        assert!(!long.is_off_road(&Obb::new(Vec2::new(30.0, 8.75), 0.0, 2.0, 1.0)));
        // Where a lane ends ahead: the acceleration lane at 800 m (also seen from the
        // ramp), the through lanes never; nothing for a lane not drivable where one is.
        assert_eq!(
            [r.lane_end(100.0, -1), r.lane_end(600.0, -1), r.lane_end(600.0, 2), r.lane_end(100.0, 0)],
            [Some(800.0), Some(800.0), None, None]
        );
        // A road with an unbounded stretch goes into a record and back (JSON has no infinity).
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(serde_json::from_str::<Road>(&json).unwrap(), r, "{json}");
        assert!(!serde_json::to_string(&Road::uniform(3, 3.5)).unwrap().contains("spans"));
        // Without spans the through lanes are the road, as before.
        assert_eq!(Road::uniform(3, 3.5).lanes_at(1e6), (0, 2));
    }
}
