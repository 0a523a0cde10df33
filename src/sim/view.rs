//! What a live display shows of the ego's decisions ([`super::Simulator::show`]): each
//! neighbour coloured by the ego's P0 of it, the ego coloured by its action, its planned
//! path as a line.

use crate::model::{ActionKind, VehicleState};

/// The ego's view of the scene at one decision.
#[derive(Debug, Clone, Copy)]
pub struct SceneView<'a> {
    /// The ego's P0 (probability of level-0) of each neighbour it holds a belief of.
    pub p0: &'a [(String, f64)],
    /// The action it chose.
    pub action: ActionKind,
    /// Its planned path in the road frame: where it is, then one state per prediction step.
    pub plan: &'a [VehicleState],
}

/// A colour: red, green, blue, alpha, each 0 to 255.
pub type Colour = (u8, u8, u8, u8);

/// The plan line's colour (yellow).
pub const PLAN_COLOUR: Colour = (255, 220, 0, 255);

/// A neighbour's colour for the ego's P0 of it: from blue (level-1, read as cautious) at
/// 0 to red (level-0, read as aggressive) at 1, the colours of the bundled `cautious` and
/// `aggressive` types.
#[must_use]
pub fn p0_colour(p0: f64) -> Colour {
    let p = p0.clamp(0.0, 1.0);
    ((255.0 * p).round() as u8, 0, (255.0 * (1.0 - p)).round() as u8, 255)
}

/// The ego's colour for its action's speed change: green accelerating, cyan keeping its
/// speed, orange braking (steering shows in the plan line).
#[must_use]
pub fn action_colour(action: ActionKind) -> Colour {
    match action {
        ActionKind::Accelerate | ActionKind::MaxAccelerate | ActionKind::LeftAccelerate | ActionKind::RightAccelerate => (0, 200, 0, 255),
        ActionKind::Maintain | ActionKind::SlightLeft | ActionKind::SlightRight => (0, 200, 255, 255),
        ActionKind::Decelerate | ActionKind::MaxDecelerate => (255, 140, 0, 255),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p0_runs_from_blue_to_red_and_is_clamped() {
        assert_eq!(p0_colour(0.0), (0, 0, 255, 255));
        assert_eq!(p0_colour(1.0), (255, 0, 0, 255));
        assert_eq!(p0_colour(0.5), (128, 0, 128, 255));
        assert_eq!(p0_colour(-1.0), p0_colour(0.0));
        assert_eq!(p0_colour(2.0), p0_colour(1.0));
    }

    #[test]
    fn the_ego_colour_says_how_its_speed_changes() {
        assert_eq!(action_colour(ActionKind::LeftAccelerate), action_colour(ActionKind::MaxAccelerate));
        assert_eq!(action_colour(ActionKind::SlightLeft), action_colour(ActionKind::Maintain));
        assert_ne!(action_colour(ActionKind::Decelerate), action_colour(ActionKind::Maintain));
        assert_ne!(action_colour(ActionKind::Decelerate), action_colour(ActionKind::Accelerate));
    }
}
