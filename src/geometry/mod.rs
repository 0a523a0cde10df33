//! Geometry of the decision core: oriented rectangles, separating-axis overlap tests
//! (plain and grown by an axis-aligned disturbance box), and the straight multi-lane road.

mod obb;
mod road;

pub use obb::{distance_obb_obb, intersects_obb_grown, intersects_obb_obb, Aabb, Obb};
pub use road::Road;

/// A 2-D vector (m).
pub type Vec2 = nalgebra::Vector2<f64>;
