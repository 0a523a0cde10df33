//! The road frame of a curved road: world coordinates mapped to (distance along the
//! road, lateral offset) and back, exactly, along a reference polyline.
//!
//! The reference is the centre line of the rightmost lane. At each vertex the normal
//! is the miter of the two adjacent segments (bisector scaled by `1 / cos(half angle)`),
//! and between vertices both the reference point and the normal are interpolated
//! linearly, so that a line of constant offset is exactly the polyline offset by that
//! much with mitred corners: the way SUMO builds the other lanes' shapes from the edge
//! shape. The map is then continuous and invertible near the road (no gaps on the
//! outside of a bend, no double cover on the inside), and a round trip is exact to
//! rounding.

use super::Vec2;
use crate::{Error, Result};

/// A pose in world coordinates: a point, a heading (rad, counter-clockwise from +x) and a speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldPose {
    /// Position (m).
    pub position: Vec2,
    /// Heading (rad, mathematical convention).
    pub heading: f64,
    /// Speed (m/s).
    pub speed: f64,
}

/// A point in the road frame, with what the frame looks like there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePoint {
    /// Distance along the reference (m).
    pub s: f64,
    /// Signed offset from the reference, left positive (m).
    pub d: f64,
    /// Direction of the lines of constant offset there (rad).
    pub direction: f64,
    /// World metres per metre of `s` along a line of constant offset.
    pub stretch: f64,
}

/// The frame along one reference polyline.
#[derive(Debug, Clone)]
pub struct RoadFrame {
    points: Vec<Vec2>,
    normals: Vec<Vec2>,
    arc: Vec<f64>,
    reach: f64,
}

/// The points of a reference line, consecutive duplicates dropped; an error unless they are
/// finite and at least two.
fn distinct(points: &[Vec2]) -> Result<Vec<Vec2>> {
    let mut pts: Vec<Vec2> = Vec::with_capacity(points.len());
    for p in points {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Err(Error::invalid("road reference line", format!("non-finite point {p:?}")));
        }
        if pts.last().is_none_or(|q: &Vec2| (p - q).norm() > 1e-3) {
            pts.push(*p);
        }
    }
    if pts.len() < 2 {
        return Err(Error::invalid("road reference line", "fewer than two distinct points"));
    }
    Ok(pts)
}

fn directions(pts: &[Vec2]) -> Vec<Vec2> {
    pts.windows(2).map(|w| (w[1] - w[0]).normalize()).collect()
}

fn left(u: &Vec2) -> Vec2 {
    Vec2::new(-u.y, u.x)
}

/// The first corner of the line through `points` sharper than about 157 degrees (there the
/// frame's normals would cross): the corner, and how far along the line it is (m).
#[must_use]
pub fn sharp_corner(points: &[Vec2]) -> Option<(Vec2, f64)> {
    let pts = distinct(points).ok()?;
    let dirs = directions(&pts);
    let mut along = 0.0;
    for (k, w) in dirs.windows(2).enumerate() {
        along += (pts[k + 1] - pts[k]).norm();
        let (a, b) = (left(&w[0]), left(&w[1]));
        if (a + b).normalize().dot(&b) < 0.2 {
            return Some((pts[k + 1], along));
        }
    }
    None
}

/// The point `offset` metres along the polyline `points` from its first point, on the line
/// of its first segment before it (a negative `offset`) and of its last one past its end;
/// `None` with fewer than two distinct points.
#[must_use]
pub fn point_along(points: &[Vec2], offset: f64) -> Option<Vec2> {
    let mut segments = points.windows(2).map(|w| (w[0], w[1])).filter(|(a, b)| (b - a).norm() > 1e-9);
    let first = segments.next()?;
    if offset <= 0.0 {
        return Some(first.0 + (first.1 - first.0).normalize() * offset);
    }
    let (mut left, mut last) = (offset, first);
    for (a, b) in std::iter::once(first).chain(segments) {
        let length = (b - a).norm();
        if left <= length {
            return Some(a + (b - a) * (left / length));
        }
        left -= length;
        last = (a, b);
    }
    Some(last.1 + (last.1 - last.0).normalize() * left)
}

impl RoadFrame {
    /// A frame along `points` (at least two, consecutive duplicates dropped); points
    /// farther than `reach` metres from the reference are outside it.
    pub fn new(points: &[Vec2], reach: f64) -> Result<Self> {
        let pts = distinct(points)?;
        if let Some((p, along)) = sharp_corner(&pts) {
            return Err(Error::invalid(
                "road reference line",
                format!("a corner sharper than about 157 degrees at ({:.1}, {:.1}), {along:.1} m along it", p.x, p.y),
            ));
        }
        let mut normals = Vec::with_capacity(pts.len());
        let dirs = directions(&pts);
        normals.push(left(&dirs[0]));
        for w in dirs.windows(2) {
            let (a, b) = (left(&w[0]), left(&w[1]));
            let bis = (a + b).normalize();
            normals.push(bis / bis.dot(&b));
        }
        normals.push(left(dirs.last().expect("two points make one segment")));
        let mut arc = vec![0.0];
        for w in pts.windows(2) {
            arc.push(arc.last().expect("starts at zero") + (w[1] - w[0]).norm());
        }
        Ok(Self { points: pts, normals, arc, reach })
    }

    /// Length of the reference (m).
    #[must_use]
    pub fn length(&self) -> f64 {
        *self.arc.last().expect("at least two points")
    }

    /// The world point at `(s, d)`, with the frame's direction and stretch there.
    #[must_use]
    pub fn to_world(&self, s: f64, d: f64) -> (Vec2, FramePoint) {
        let i = match self.arc.binary_search_by(|a| a.total_cmp(&s)) {
            Ok(i) => i.min(self.points.len() - 2),
            Err(i) => i.saturating_sub(1).min(self.points.len() - 2),
        };
        let len = self.arc[i + 1] - self.arc[i];
        let t = (s - self.arc[i]) / len;
        let (a, b, na, nb) = (self.points[i], self.points[i + 1], self.normals[i], self.normals[i + 1]);
        let p = a + (b - a) * t + (na + (nb - na) * t) * d;
        (p, self.frame_at(i, s, d))
    }

    /// The frame on segment `i` at offset `d`: lines of constant offset are straight
    /// within a segment, so direction and stretch do not depend on the position along it.
    fn frame_at(&self, i: usize, s: f64, d: f64) -> FramePoint {
        let (a, b, na, nb) = (self.points[i], self.points[i + 1], self.normals[i], self.normals[i + 1]);
        let len = self.arc[i + 1] - self.arc[i];
        let tangent = (b - a) + (nb - na) * d;
        FramePoint { s, d, direction: tangent.y.atan2(tangent.x), stretch: tangent.norm() / len }
    }

    /// The frame coordinates of a world point: the nearest-to-reference solution over
    /// all segments; `None` when the point is farther than `reach` from the reference
    /// or beyond its ends.
    #[must_use]
    pub fn to_frame(&self, p: Vec2) -> Option<FramePoint> {
        let mut best: Option<(usize, f64, f64)> = None;
        for i in 0..self.points.len() - 1 {
            let (a, b) = (self.points[i], self.points[i + 1]);
            // Broad phase: the segment's box grown by the reach.
            if p.x < a.x.min(b.x) - self.reach
                || p.x > a.x.max(b.x) + self.reach
                || p.y < a.y.min(b.y) - self.reach
                || p.y > a.y.max(b.y) + self.reach
            {
                continue;
            }
            if let Some((t, d)) = self.solve_segment(i, p) {
                if d.abs() <= self.reach && best.is_none_or(|(_, _, bd)| d.abs() < bd.abs()) {
                    best = Some((i, t, d));
                }
            }
        }
        let (i, t, d) = best?;
        let s = self.arc[i] + t * (self.arc[i + 1] - self.arc[i]);
        Some(self.frame_at(i, s, d))
    }

    /// Solve `p = a + t (b - a) + d (na + t (nb - na))` for `t` in [0, 1] and `d`.
    fn solve_segment(&self, i: usize, p: Vec2) -> Option<(f64, f64)> {
        let cross = |u: Vec2, v: Vec2| u.x * v.y - u.y * v.x;
        let (a, b, na, nb) = (self.points[i], self.points[i + 1], self.normals[i], self.normals[i + 1]);
        let (q, dv, dn) = (p - a, b - a, nb - na);
        // cross(q - t dv, na + t dn) = 0, a quadratic in t.
        let c0 = cross(q, na);
        let c1 = cross(q, dn) - cross(dv, na);
        let c2 = -cross(dv, dn);
        let eps = 1e-9;
        let roots: Vec<f64> = if c2.abs() < 1e-12 * dv.norm_squared() {
            if c1.abs() < 1e-15 {
                return None;
            }
            vec![-c0 / c1]
        } else {
            let disc = c1 * c1 - 4.0 * c2 * c0;
            if disc < 0.0 {
                return None;
            }
            let sq = disc.sqrt();
            // Numerically stable pair of roots.
            let qq = -0.5 * (c1 + c1.signum() * sq);
            let mut r = vec![qq / c2];
            if qq != 0.0 {
                r.push(c0 / qq);
            }
            r
        };
        roots
            .into_iter()
            .filter(|t| (-eps..=1.0 + eps).contains(t))
            .map(|t| {
                let t = t.clamp(0.0, 1.0);
                let m = na + dn * t;
                let d = (q - dv * t).dot(&m) / m.norm_squared();
                (t, d)
            })
            .min_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
    }

    /// Where the polyline `line` crosses the reference line: the frame distance `s` of each
    /// crossing, in the order of `line`'s segments (a line that only touches or runs along
    /// the reference does not cross it).
    #[must_use]
    pub fn crossings(&self, line: &[Vec2]) -> Vec<f64> {
        let cross = |u: Vec2, v: Vec2| u.x * v.y - u.y * v.x;
        let mut found = Vec::new();
        for w in line.windows(2) {
            let (p, r) = (w[0], w[1] - w[0]);
            let (lo, hi) = (p.inf(&w[1]), p.sup(&w[1]));
            for i in 0..self.points.len() - 1 {
                let (a, b) = (self.points[i], self.points[i + 1]);
                if a.x.max(b.x) < lo.x || a.x.min(b.x) > hi.x || a.y.max(b.y) < lo.y || a.y.min(b.y) > hi.y {
                    continue;
                }
                let q = b - a;
                let denom = cross(r, q);
                if denom.abs() < 1e-12 {
                    continue; // parallel
                }
                let (t, u) = (cross(a - p, q) / denom, cross(a - p, r) / denom);
                if (0.0..1.0).contains(&t) && (0.0..1.0).contains(&u) {
                    found.push(self.arc[i] + u * q.norm());
                }
            }
        }
        found
    }

    /// A world pose in frame terms: `(s, d, heading relative to the road, speed along it)`.
    #[must_use]
    pub fn pose_to_frame(&self, pose: &WorldPose) -> Option<(FramePoint, f64, f64)> {
        let f = self.to_frame(pose.position)?;
        let psi = crate::model::wrap_angle(pose.heading - f.direction);
        Some((f, psi, pose.speed / f.stretch))
    }

    /// A frame pose `(s, d, psi, v)` in world terms.
    #[must_use]
    pub fn pose_to_world(&self, s: f64, d: f64, psi: f64, v: f64) -> WorldPose {
        let (p, f) = self.to_world(s, d);
        WorldPose { position: p, heading: crate::model::wrap_angle(psi + f.direction), speed: v * f.stretch }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lane of a straight and a 45-degree bend: points along it, before its start and past
    /// its end on its end segments' lines; a point alone has none.
    #[test]
    fn a_point_along_a_lane_is_on_it_or_on_its_end_segments_lines() {
        let lane = [Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0), Vec2::new(100.0, 0.0), Vec2::new(200.0, 100.0)];
        let diagonal = 100.0 * std::f64::consts::SQRT_2;
        let near = |a: Option<Vec2>, x: f64, y: f64| (a.unwrap() - Vec2::new(x, y)).norm() < 1e-9;
        assert!(near(point_along(&lane, 40.0), 40.0, 0.0));
        assert!(near(point_along(&lane, -5.0), -5.0, 0.0));
        assert!(near(point_along(&lane, 100.0 + 0.5 * diagonal), 150.0, 50.0));
        assert!(near(point_along(&lane, 100.0 + 2.0 * diagonal), 300.0, 200.0));
        assert_eq!(point_along(&[Vec2::new(1.0, 1.0), Vec2::new(1.0, 1.0)], 0.0), None);
    }

    /// A bridge across a straight and a bend is found where it crosses; a road alongside, one
    /// that ends short of the reference and one that only touches it are not crossings.
    #[test]
    fn a_line_across_the_reference_is_found_where_it_crosses() {
        let frame = RoadFrame::new(&[Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0), Vec2::new(200.0, 100.0)], 20.0).unwrap();
        let bridge = [Vec2::new(40.0, -30.0), Vec2::new(40.0, 30.0)];
        assert_eq!(frame.crossings(&bridge), vec![40.0]);
        // Across the second segment, 50 m along it (at (150, 50)), on a line of three points.
        let bend = [Vec2::new(160.0, 20.0), Vec2::new(150.0, 50.0), Vec2::new(140.0, 80.0)];
        let s = frame.crossings(&bend);
        assert_eq!(s.len(), 1);
        assert!((s[0] - (100.0 + 50.0 * 2f64.sqrt())).abs() < 1e-9, "{s:?}");
        let alongside = [Vec2::new(0.0, 7.0), Vec2::new(100.0, 7.0)];
        let short = [Vec2::new(40.0, -30.0), Vec2::new(40.0, -1.0)];
        let touching = [Vec2::new(40.0, -30.0), Vec2::new(40.0, 0.0)];
        assert!(frame.crossings(&alongside).is_empty() && frame.crossings(&short).is_empty());
        assert_eq!(frame.crossings(&touching), Vec::<f64>::new());
    }

    #[test]
    fn a_hairpin_is_refused_naming_where_it_is() {
        // 100 m east, then back west 10 m below: a turn of about 174 degrees at (100, 0).
        let pts = [Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0), Vec2::new(0.0, -10.0)];
        assert_eq!(sharp_corner(&pts), Some((Vec2::new(100.0, 0.0), 100.0)));
        let e = RoadFrame::new(&pts, 20.0).unwrap_err().to_string();
        assert!(e.contains("a corner sharper than about 157 degrees at (100.0, 0.0), 100.0 m along it"), "{e}");
        // A right angle is followed.
        assert_eq!(sharp_corner(&[Vec2::new(0.0, 0.0), Vec2::new(100.0, 0.0), Vec2::new(100.0, 100.0)]), None);
    }
    use proptest::prelude::*;

    /// An S-bend: straight, a left arc of radius 400 m, a right arc, straight, sampled every 2 degrees.
    fn s_bend() -> Vec<Vec2> {
        let mut pts = vec![Vec2::new(-200.0, 0.0), Vec2::new(0.0, 0.0)];
        let r = 400.0;
        let n = 20;
        for k in 1..=n {
            let a = (k as f64 * 2.0).to_radians();
            pts.push(Vec2::new(r * a.sin(), r - r * a.cos()));
        }
        let end = *pts.last().unwrap();
        let a0 = (2.0 * n as f64).to_radians();
        // Right arc of the same radius, continuing tangentially.
        let centre = end + Vec2::new(a0.sin(), -a0.cos()) * r;
        for k in 1..=n {
            let a = a0 - (k as f64 * 2.0).to_radians();
            pts.push(centre + Vec2::new(-a.sin(), a.cos()) * r);
        }
        let last = *pts.last().unwrap();
        pts.push(last + Vec2::new(200.0, 0.0));
        pts
    }

    #[test]
    fn straight_road_is_the_identity_up_to_origin() {
        let f = RoadFrame::new(&[Vec2::new(10.0, -4.0), Vec2::new(1010.0, -4.0)], 20.0).unwrap();
        let p = f.to_frame(Vec2::new(110.0, 0.5)).unwrap();
        assert!((p.s - 100.0).abs() < 1e-12 && (p.d - 4.5).abs() < 1e-12 && p.direction.abs() < 1e-15 && (p.stretch - 1.0).abs() < 1e-15);
        let (w, _) = f.to_world(100.0, 4.5);
        assert!((w - Vec2::new(110.0, 0.5)).norm() < 1e-12);
        assert!(f.to_frame(Vec2::new(110.0, 30.0)).is_none());
        assert!(f.to_frame(Vec2::new(-5.0, 0.0)).is_none());
    }

    /// Intersection of the lines `p + t u` and `q + r v`.
    fn intersect(p: Vec2, u: Vec2, q: Vec2, v: Vec2) -> Vec2 {
        let cross = |a: Vec2, b: Vec2| a.x * b.y - a.y * b.x;
        p + u * (cross(q - p, v) / cross(u, v))
    }

    #[test]
    fn constant_offset_lines_are_mitred_offsets_of_the_reference() {
        let pts = s_bend();
        let f = RoadFrame::new(&pts, 30.0).unwrap();
        for i in 1..pts.len() - 1 {
            // The corner of the 8 m offset polyline, built independently: where the two
            // offset segments' lines meet.
            let (u, v) = ((pts[i] - pts[i - 1]).normalize(), (pts[i + 1] - pts[i]).normalize());
            let (nu, nv) = (Vec2::new(-u.y, u.x), Vec2::new(-v.y, v.x));
            let straight_through = (u.x * v.y - u.y * v.x).abs() < 1e-9;
            let corner = if straight_through { pts[i] + nv * 8.0 } else { intersect(pts[i - 1] + nu * 8.0, u, pts[i] + nv * 8.0, v) };
            let back = f.to_frame(corner).unwrap();
            assert!((back.d - 8.0).abs() < 1e-9 && (back.s - f.arc[i]).abs() < 1e-9, "vertex {i}: {back:?}");
            // And half-way along an offset segment the frame says d = 8 too.
            let mid = (pts[i] + pts[i + 1]) * 0.5 + nv * 8.0;
            assert!((f.to_frame(mid).unwrap().d - 8.0).abs() < 1e-9);
        }
    }

    proptest! {
        #[test]
        fn round_trip_is_exact_on_a_curved_road(s in 0.0..1000.0f64, d in -14.0..14.0f64, psi in -0.3..0.3f64, v in 0.0..40.0f64) {
            let f = RoadFrame::new(&s_bend(), 30.0).unwrap();
            let s = s.min(f.length());
            let w = f.pose_to_world(s, d, psi, v);
            let (back, psi2, v2) = f.pose_to_frame(&w).unwrap();
            prop_assert!((back.s - s).abs() < 1e-6, "s {} -> {}", s, back.s);
            prop_assert!((back.d - d).abs() < 1e-6, "d {} -> {}", d, back.d);
            prop_assert!((psi2 - psi).abs() < 1e-9);
            prop_assert!((v2 - v).abs() < 1e-9);
        }

        #[test]
        fn frame_is_continuous_across_vertices(s in 195.0..230.0f64, d in -12.0..12.0f64) {
            let f = RoadFrame::new(&s_bend(), 30.0).unwrap();
            let (p0, _) = f.to_world(s, d);
            let (p1, _) = f.to_world(s + 1e-4, d);
            prop_assert!((p1 - p0).norm() < 2e-4);
        }
    }
}
