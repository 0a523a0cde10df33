//! Geometry of the decision core: oriented rectangles, separating-axis overlap tests
//! (plain and grown by an axis-aligned disturbance box), the straight multi-lane road,
//! and the road frame that maps a curved road onto it.

mod frame;
mod obb;
mod road;

pub use frame::{FramePoint, RoadFrame, WorldPose, point_along, sharp_corner};
pub use obb::{Aabb, Obb, distance_obb_obb, intersects_obb_grown, intersects_obb_obb};
pub use road::{LaneSpan, Road, UNBOUNDED_M};

/// A 2-D vector (m).
pub type Vec2 = nalgebra::Vector2<f64>;
