//! The per-comparison belief log (issue 9's diagnostics): what each comparison of an
//! observed action with the two predictions found, and the situation it was made in.

use serde::{Deserialize, Serialize};

use crate::game::belief::{BeliefUpdate, Level, PredictedFirst};
use crate::geometry::Road;
use crate::model::{Action, VehicleState};
use crate::sim::Observed;

/// One comparison, kept in a neighbour's [`super::BeliefHistory`] when the run keeps a trace.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UpdateRecord {
    /// Decision time (s).
    pub time_s: f64,
    /// The first actions predicted at the previous decision.
    pub predicted: PredictedFirst,
    /// The action inferred from its motion since then.
    pub observed: Action,
    /// Distance from the observed action to the level-0 prediction.
    pub d0: f64,
    /// Distance to the level-1 prediction.
    pub d1: f64,
    /// The level the comparison counted for, if any.
    pub winner: Option<Level>,
    /// `P0` after it.
    pub p0: f64,
    /// Bumper-to-bumper gap to the nearest sensed vehicle ahead in its lane, the ego
    /// included (m); `None` when none is sensed.
    pub leader_gap_m: Option<f64>,
    /// The ego's position relative to it along the road (m, positive: ego ahead).
    pub ego_dx_m: f64,
    /// Across the road (m, positive: ego to its left).
    pub ego_dy_m: f64,
    /// The ego is its nearest sensed leader.
    pub ego_is_leader: bool,
}

/// What the ego sensed at a decision, for the situation of a record.
pub struct Scene<'a> {
    /// Decision time (s).
    pub time_s: f64,
    /// Every sensed neighbour.
    pub neighbours: &'a [Observed],
    /// The ego.
    pub ego: VehicleState,
    /// The ego's body length (m).
    pub ego_length_m: f64,
    /// The road.
    pub road: &'a Road,
}

impl UpdateRecord {
    /// The record of `update` of neighbour `n` in `scene`; `None` when nothing was compared.
    #[must_use]
    pub fn of(update: &BeliefUpdate, observed: Action, n: &Observed, scene: &Scene) -> Option<Self> {
        let (predicted, c) = update.compared?;
        let (road, ego, others) = (scene.road, &scene.ego, scene.neighbours);
        let lane = road.lane_of(n.state.y);
        let ahead = |s: &VehicleState, length: f64| {
            (road.lane_of(s.y) == lane && s.x > n.state.x).then_some(s.x - n.state.x - 0.5 * (length + n.dims.length))
        };
        let ego_gap = ahead(ego, scene.ego_length_m);
        let other_gap = others.iter().filter(|o| o.id != n.id).filter_map(|o| ahead(&o.state, o.dims.length)).reduce(f64::min);
        let leader_gap_m = match (ego_gap, other_gap) {
            (Some(e), Some(o)) => Some(e.min(o)),
            (e, o) => e.or(o),
        };
        let ego_is_leader = ego_gap.is_some_and(|e| other_gap.is_none_or(|o| e <= o));
        Some(Self {
            time_s: scene.time_s,
            predicted,
            observed,
            d0: c.d0,
            d1: c.d1,
            winner: c.winner,
            p0: update.p0,
            leader_gap_m,
            ego_dx_m: ego.x - n.state.x,
            ego_dy_m: ego.y - n.state.y,
            ego_is_leader,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::belief::Comparison;
    use crate::model::VehicleDims;

    const DIMS: VehicleDims = VehicleDims { length: 5.0, width: 2.0, l_r: 2.5, l_f: 2.5 };

    fn obs(id: &str, x: f64, y: f64) -> Observed {
        Observed {
            id: id.into(),
            state: VehicleState::new(x, y, 0.0, 30.0),
            dims: DIMS,
            kind: "cautious".into(),
            signalling: None,
            model_body: None,
        }
    }

    fn update(compared: bool) -> BeliefUpdate {
        let p = PredictedFirst { level0: Action::new(0.0, 0.0), level1: Action::new(-2.5, 0.0) };
        let c = Comparison { d0: 0.1, d1: 0.2, winner: Some(Level::Level0) };
        BeliefUpdate { id: "n".into(), winner: c.winner, p0: 1.0, compared: compared.then_some((p, c)) }
    }

    #[test]
    fn the_record_names_the_nearest_leader_in_its_lane_and_where_the_ego_is() {
        let road = Road::uniform(3, 3.5);
        // n in the middle lane at x = 100; a car 40 m ahead in its lane, one 10 m ahead in
        // the left lane, the ego 20 m ahead in its lane.
        let others = [obs("n", 100.0, 5.25), obs("far", 140.0, 5.25), obs("left", 110.0, 8.75)];
        let mut scene =
            Scene { time_s: 3.0, neighbours: &others, ego: VehicleState::new(120.0, 5.0, 0.0, 30.0), ego_length_m: 5.0, road: &road };
        let r = UpdateRecord::of(&update(true), Action::new(-0.3, 0.0), &others[0], &scene).unwrap();
        assert_eq!(r.leader_gap_m, Some(15.0));
        assert!(r.ego_is_leader);
        assert_eq!((r.ego_dx_m, r.ego_dy_m), (20.0, -0.25));
        assert_eq!((r.d0, r.d1, r.winner, r.time_s), (0.1, 0.2, Some(Level::Level0), 3.0));
        // The ego in the left lane: the car 40 m ahead leads (35 m bumper to bumper).
        scene.ego = VehicleState::new(120.0, 8.75, 0.0, 30.0);
        let r = UpdateRecord::of(&update(true), Action::new(-0.3, 0.0), &others[0], &scene).unwrap();
        assert_eq!(r.leader_gap_m, Some(35.0));
        assert!(!r.ego_is_leader);
        // Nothing compared (no prediction yet): no record.
        assert_eq!(UpdateRecord::of(&update(false), Action::new(0.0, 0.0), &others[0], &scene), None);
    }
}
