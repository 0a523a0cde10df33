//! Oriented bounding boxes, exact overlap tests by separating axes, and distances.
//!
//! Convention: two shapes overlap when their interiors intersect. Shapes that only
//! touch (an edge on an edge, a corner on an edge, or zero-size shapes at the same
//! point) do not overlap. Every test here follows it: an axis separates when the
//! centre distance along it is at least the sum of the projected radii.

use super::Vec2;

/// An oriented rectangle: centre, unit axis along its length, and half-extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// Centre (m).
    pub centre: Vec2,
    /// Unit vector along the rectangle's length.
    pub axis: Vec2,
    /// Half length along `axis` and half width across it (m), both >= 0.
    pub half: Vec2,
}

impl Obb {
    /// A rectangle centred at `centre`, its length along heading `psi` (rad).
    #[must_use]
    pub fn new(centre: Vec2, psi: f64, half_length: f64, half_width: f64) -> Self {
        let (s, c) = psi.sin_cos();
        Self { centre, axis: Vec2::new(c, s), half: Vec2::new(half_length, half_width) }
    }

    /// The unit vector across the rectangle (its axis turned left).
    #[must_use]
    pub fn normal(&self) -> Vec2 {
        Vec2::new(-self.axis.y, self.axis.x)
    }

    /// Half the length of the projection of the rectangle on a unit direction.
    #[must_use]
    pub fn radius_along(&self, dir: &Vec2) -> f64 {
        self.half.x * self.axis.dot(dir).abs() + self.half.y * self.normal().dot(dir).abs()
    }

    /// The four corners, counter-clockwise from rear right.
    #[must_use]
    pub fn corners(&self) -> [Vec2; 4] {
        let u = self.axis * self.half.x;
        let n = self.normal() * self.half.y;
        [self.centre - u - n, self.centre + u - n, self.centre + u + n, self.centre - u + n]
    }

    /// The axis-aligned box around the rectangle.
    #[must_use]
    pub fn aabb(&self) -> Aabb {
        let ex = self.radius_along(&Vec2::x());
        let ey = self.radius_along(&Vec2::y());
        Aabb { centre: self.centre, half: Vec2::new(ex, ey) }
    }
}

/// An axis-aligned box, as centre and half-extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Centre (m).
    pub centre: Vec2,
    /// Half-extents along x and y (m).
    pub half: Vec2,
}

impl Aabb {
    /// True when the interiors intersect.
    #[must_use]
    pub fn intersects(&self, other: &Aabb) -> bool {
        (self.centre.x - other.centre.x).abs() < self.half.x + other.half.x
            && (self.centre.y - other.centre.y).abs() < self.half.y + other.half.y
    }

    /// This box grown by `margin` on every side.
    #[must_use]
    pub fn grown(&self, margin: Vec2) -> Aabb {
        Aabb { centre: self.centre, half: self.half + margin }
    }
}

/// True when the two rectangles overlap (interiors intersect).
///
/// ```
/// use lanegame::geometry::{intersects_obb_obb, Obb, Vec2};
/// let a = Obb::new(Vec2::new(0.0, 0.0), 0.0, 2.5, 1.0);
/// let b = Obb::new(Vec2::new(4.0, 1.5), 0.3, 2.5, 1.0);
/// assert!(intersects_obb_obb(&a, &b));
/// // Touching edges do not overlap.
/// assert!(!intersects_obb_obb(&a, &Obb::new(Vec2::new(5.0, 0.0), 0.0, 2.5, 1.0)));
/// ```
#[must_use]
pub fn intersects_obb_obb(a: &Obb, b: &Obb) -> bool {
    intersects_obb_grown(a, b, &Vec2::zeros())
}

/// True when rectangle `a` overlaps the Minkowski sum of rectangle `b` with the
/// axis-aligned box of half-extents `grow`: that is, when some displacement of `b`
/// within the box makes the two overlap.
///
/// The sum is a convex polygon whose edge normals are `b`'s axes and the box axes,
/// so the separating-axis test over `a`'s, `b`'s and the box's axes is exact; the
/// box adds `grow.x |n.x| + grow.y |n.y|` to `b`'s projected radius on axis `n`.
#[must_use]
pub fn intersects_obb_grown(a: &Obb, b: &Obb, grow: &Vec2) -> bool {
    let d = b.centre - a.centre;
    let (an, bn) = (a.normal(), b.normal());
    let axes = [a.axis, an, b.axis, bn, Vec2::x(), Vec2::y()];
    let count = if grow.x == 0.0 && grow.y == 0.0 { 4 } else { 6 };
    axes[..count].iter().all(|n| {
        let ra = a.half.x * a.axis.dot(n).abs() + a.half.y * an.dot(n).abs();
        let rb = b.half.x * b.axis.dot(n).abs() + b.half.y * bn.dot(n).abs() + grow.x * n.x.abs() + grow.y * n.y.abs();
        d.dot(n).abs() < ra + rb
    })
}

/// Euclidean distance between two rectangles (0 when they overlap or touch).
#[must_use]
pub fn distance_obb_obb(a: &Obb, b: &Obb) -> f64 {
    if intersects_obb_obb(a, b) {
        return 0.0;
    }
    let (ca, cb) = (a.corners(), b.corners());
    let mut best = f64::INFINITY;
    for i in 0..4 {
        for j in 0..4 {
            best = best.min(segment_distance(ca[i], ca[(i + 1) % 4], cb[j], cb[(j + 1) % 4]));
        }
    }
    best
}

/// Distance between segments `p0 p1` and `q0 q1`, which do not cross (the
/// rectangles they bound are apart): the nearest pair involves an endpoint.
fn segment_distance(p0: Vec2, p1: Vec2, q0: Vec2, q1: Vec2) -> f64 {
    point_segment_distance(p0, q0, q1)
        .min(point_segment_distance(p1, q0, q1))
        .min(point_segment_distance(q0, p0, p1))
        .min(point_segment_distance(q1, p0, p1))
}

fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 { ((p - a).dot(&ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t - p).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn distance_between_rectangles() {
        let a = obb(0.0, 0.0, 0.0, 2.5, 1.0);
        assert_eq!(distance_obb_obb(&a, &obb(1.0, 0.5, 0.3, 2.5, 1.0)), 0.0);
        // 10 m centre to centre along the road: a 5 m gap bumper to bumper.
        assert!((distance_obb_obb(&a, &obb(10.0, 0.0, 0.0, 2.5, 1.0)) - 5.0).abs() < 1e-12);
        // Diagonal: corner to corner.
        assert!((distance_obb_obb(&a, &obb(8.0, 6.0, 0.0, 2.5, 1.0)) - (3.0f64.powi(2) + 4.0f64.powi(2)).sqrt()).abs() < 1e-12);
    }

    fn obb(x: f64, y: f64, psi: f64, hl: f64, hw: f64) -> Obb {
        Obb::new(Vec2::new(x, y), psi, hl, hw)
    }

    #[test]
    fn degenerate_and_touching_cases() {
        let a = obb(0.0, 0.0, 0.0, 2.5, 1.0);
        // Identical centres overlap when either has area; two points do not (they touch).
        assert!(intersects_obb_obb(&a, &a));
        let p = obb(0.0, 0.0, 0.7, 0.0, 0.0);
        assert!(intersects_obb_obb(&a, &p));
        assert!(!intersects_obb_obb(&p, &p));
        // A point on the boundary touches; just inside overlaps.
        assert!(!intersects_obb_obb(&a, &obb(2.5, 0.0, 0.0, 0.0, 0.0)));
        assert!(intersects_obb_obb(&a, &obb(2.499, 0.0, 0.0, 0.0, 0.0)));
        // Side by side in adjacent 4 m lanes with 2 m wide boxes: touching exactly.
        assert!(!intersects_obb_obb(&obb(0.0, 2.0, 0.0, 2.5, 1.0), &obb(1.0, 4.0, 0.0, 2.5, 1.0)));
        // Corner on corner, rotated 45 degrees: the diamond touches the square's corner.
        let r = std::f64::consts::FRAC_PI_4;
        let diamond = obb(1.0 + 2f64.sqrt(), 1.0, r, 1.0, 1.0);
        assert!(!intersects_obb_obb(&obb(0.0, 0.0, 0.0, 1.0, 1.0), &diamond));
        // A segment (zero width) crossing a box.
        assert!(intersects_obb_obb(&a, &obb(0.0, 0.0, 1.2, 5.0, 0.0)));
    }

    #[test]
    fn grown_box_reaches_exactly_the_box_extent() {
        let a = obb(0.0, 0.0, 0.0, 2.5, 1.0);
        let b = obb(0.0, 4.0, 0.0, 2.5, 1.0); // 2 m gap laterally
        assert!(!intersects_obb_grown(&a, &b, &Vec2::new(10.0, 2.0)));
        assert!(intersects_obb_grown(&a, &b, &Vec2::new(0.0, 2.001)));
        // Two diamonds 5 m apart along x, the right one grown by an axis-aligned box.
        // Grown by (2.1, 3) only the box's x axis separates them (the diamonds' own
        // axes do not); grown by (2.2, 3) they overlap through a displacement in the
        // middle of the box's left edge, which sampling only the corners would miss.
        let r = std::f64::consts::FRAC_PI_4;
        let (p, q) = (obb(0.0, 0.0, r, 1.0, 1.0), obb(5.0, 0.0, r, 1.0, 1.0));
        assert!(!intersects_obb_grown(&p, &q, &Vec2::new(2.1, 3.0)));
        assert!(intersects_obb_grown(&p, &q, &Vec2::new(2.2, 3.0)));
        let corners_hit = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
            .iter()
            .any(|&(sx, sy)| intersects_obb_obb(&p, &Obb { centre: q.centre + Vec2::new(2.2 * sx, 3.0 * sy), ..q }));
        assert!(!corners_hit);
        assert!(intersects_obb_obb(&p, &Obb { centre: q.centre - Vec2::new(2.2, 0.0), ..q }));
    }

    /// Brute force: does `a` overlap `b` moved by some point of a dense grid over the box?
    fn sampled(a: &Obb, b: &Obb, grow: &Vec2, n: usize) -> bool {
        (0..=n).any(|i| {
            (0..=n).any(|j| {
                let dx = grow.x * (2.0 * i as f64 / n as f64 - 1.0);
                let dy = grow.y * (2.0 * j as f64 / n as f64 - 1.0);
                let moved = Obb { centre: b.centre + Vec2::new(dx, dy), ..*b };
                intersects_obb_obb(a, &moved)
            })
        })
    }

    /// Whether a sampled displacement overlaps once `b` is inflated by `tol`: a true
    /// overlap at displacement `w` is within `tol` of a grid point when `tol` is at
    /// least the grid spacing, so this holds whenever the exact test is right.
    fn overlaps_when_box_slightly_bigger(a: &Obb, b: &Obb, grow: &Vec2, tol: f64) -> bool {
        let inflated = Obb { half: b.half + Vec2::new(tol, tol), ..*b };
        sampled(a, &inflated, grow, 40)
    }

    prop_compose! {
        fn any_obb()(x in -10.0..10.0f64, y in -10.0..10.0f64, psi in -3.2..3.2f64,
                     hl in 0.0..4.0f64, hw in 0.0..2.0f64) -> Obb {
            obb(x, y, psi, hl, hw)
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn overlap_is_symmetric(a in any_obb(), b in any_obb()) {
            prop_assert_eq!(intersects_obb_obb(&a, &b), intersects_obb_obb(&b, &a));
        }

        #[test]
        fn overlap_is_invariant_under_common_rigid_motion(a in any_obb(), b in any_obb(),
                tx in -50.0..50.0f64, ty in -50.0..50.0f64, rot in -3.2..3.2f64) {
            // Skip near-touching pairs, where rounding of the moved copies may flip the answer.
            let margin = separation_margin(&a, &b);
            prop_assume!(margin.abs() > 1e-9);
            let (s, c) = rot.sin_cos();
            let m = |o: &Obb| {
                let p = o.centre;
                Obb { centre: Vec2::new(c * p.x - s * p.y + tx, s * p.x + c * p.y + ty),
                      axis: Vec2::new(c * o.axis.x - s * o.axis.y, s * o.axis.x + c * o.axis.y), half: o.half }
            };
            prop_assert_eq!(intersects_obb_obb(&a, &b), intersects_obb_obb(&m(&a), &m(&b)));
        }

        #[test]
        fn grown_test_agrees_with_dense_sampling(a in any_obb(), b in any_obb(),
                gx in 0.0..3.0f64, gy in 0.0..3.0f64) {
            let grow = Vec2::new(gx, gy);
            let exact = intersects_obb_grown(&a, &b, &grow);
            if sampled(&a, &b, &grow, 40) {
                // Every overlap that sampling finds, the exact test flags.
                prop_assert!(exact);
            } else if exact {
                // Where sampling finds none, the exact overlap must lie within the grid
                // resolution: inflating `b` by one grid spacing makes sampling find it.
                let resolution = 2.0 * gx.max(gy) / 40.0 + 1e-9;
                prop_assert!(overlaps_when_box_slightly_bigger(&a, &b, &grow, resolution));
            }
        }

        #[test]
        fn grown_by_zero_is_the_plain_test(a in any_obb(), b in any_obb()) {
            prop_assert_eq!(intersects_obb_grown(&a, &b, &Vec2::zeros()), intersects_obb_obb(&a, &b));
        }

        #[test]
        fn aabb_contains_the_rectangle(a in any_obb()) {
            let bb = a.aabb();
            for c in a.corners() {
                prop_assert!((c.x - bb.centre.x).abs() <= bb.half.x + 1e-9);
                prop_assert!((c.y - bb.centre.y).abs() <= bb.half.y + 1e-9);
            }
        }
    }

    /// Smallest gap (positive: separated) or penetration (negative) over the four axes.
    fn separation_margin(a: &Obb, b: &Obb) -> f64 {
        let d = b.centre - a.centre;
        [a.axis, a.normal(), b.axis, b.normal()]
            .iter()
            .map(|n| d.dot(n).abs() - a.radius_along(n) - b.radius_along(n))
            .fold(f64::NEG_INFINITY, f64::max)
    }
}
