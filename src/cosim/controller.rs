//! The ego's decision-maker from one decision to the next, without a simulator: the belief
//! over each neighbour in sight (updated from the action inferred from its motion since the
//! previous decision, against what was predicted for it then), the neighbours as the
//! planner sees them, and the decision. The control loop drives it every decision period;
//! the Python package's `Planner` drives it from a user's own SUMO loop.

use std::collections::BTreeMap;

use super::NeighbourSpeedRef;
use crate::Result;
use crate::game::belief::{Belief, BeliefUpdate, PredictedFirst};
use crate::game::{Agent, BeliefTracker, Objective, Plan, ZoneShape};
use crate::geometry::Road;
use crate::model::{Action, VehicleDims, VehicleState, infer_action};
use crate::planner::{Decision, Neighbour, Planner, Strategy};
use crate::sim::Observed;

/// Beliefs and last observations, kept between decisions.
#[derive(Debug, Clone)]
pub struct Controller {
    tracker: BeliefTracker,
    seen_at_last_decision: BTreeMap<String, VehicleState>,
    observed_actions: BTreeMap<String, Action>,
}

impl Controller {
    /// A controller that has seen nothing yet (newcomers start at the configured prior).
    #[must_use]
    pub fn new(planner: &Planner) -> Self {
        Self {
            tracker: BeliefTracker::with_prior(Belief { p0: planner.config.belief.prior_p0 }),
            seen_at_last_decision: BTreeMap::new(),
            observed_actions: BTreeMap::new(),
        }
    }

    /// At a decision: forget the neighbours out of sight, and update the belief over each
    /// one seen at the previous decision from the action inferred from its motion since.
    /// Returns, per neighbour in order, that action and the update (`None` when first seen).
    pub fn observe(&mut self, planner: &Planner, neighbours: &[Observed]) -> Vec<Option<(Action, BeliefUpdate)>> {
        let period = planner.config.timing.decision_period_s;
        self.tracker.retain_present(neighbours.iter().map(|n| n.id.as_str()));
        self.observed_actions.clear();
        let mut seen = BTreeMap::new();
        let updates = neighbours
            .iter()
            .map(|n| {
                let update = self.seen_at_last_decision.get(&n.id).map(|before| {
                    let observed = infer_action(before, &n.state, &n.dims, period);
                    self.observed_actions.insert(n.id.clone(), observed);
                    (observed, self.tracker.observe(&n.id, &observed, &planner.config.belief, &planner.model.actions))
                });
                seen.insert(n.id.clone(), n.state);
                update
            })
            .collect();
        self.seen_at_last_decision = seen;
        updates
    }

    /// The sensed vehicles as the planner sees them: each with its objective and the belief
    /// over it.
    #[must_use]
    pub fn neighbours(&self, planner: &Planner, road: &Road, speed_ref: NeighbourSpeedRef, observed: &[Observed]) -> Vec<Neighbour> {
        let r = &planner.config.reward;
        observed
            .iter()
            .map(|n| {
                let v_ref = match speed_ref {
                    NeighbourSpeedRef::Legislated => r.v_ref_kmh / 3.6,
                    NeighbourSpeedRef::Observed => n.state.v,
                };
                let objective = Objective { target_lane: road.lane_of(n.state.y), x_ref: n.state.x + r.lookahead_m, v_ref };
                let agent = Agent { state: n.state, dims: n.dims, zones: ZoneShape::new(&n.dims, r), objective };
                Neighbour { id: n.id.clone(), agent, belief: self.tracker.belief(&n.id), signalling: n.signalling }
            })
            .collect()
    }

    /// The ego as the planner sees it, heading for `target_lane`.
    #[must_use]
    pub fn ego_agent(planner: &Planner, state: VehicleState, dims: VehicleDims, target_lane: u32) -> Agent {
        let r = &planner.config.reward;
        Agent {
            state,
            dims,
            zones: ZoneShape::new(&dims, r),
            objective: Objective { target_lane, x_ref: state.x + r.lookahead_m, v_ref: r.v_ref_kmh / 3.6 },
        }
    }

    /// Decide, and remember the first actions predicted for each neighbour, against which
    /// the next [`Controller::observe`] compares what it does.
    pub fn decide(
        &mut self,
        planner: &Planner,
        strategy: Strategy,
        road: &Road,
        ego: &Agent,
        neighbours: &[Neighbour],
    ) -> Result<Decision> {
        let d = planner.decide(strategy, road, ego, neighbours)?;
        let actions = planner.model.on_road(road).actions;
        let period = planner.model.dt;
        for (f, n) in d.forecasts.iter().zip(neighbours) {
            let first = |p: &Plan| actions.at(p.sequence.first(), &n.agent.state, &n.agent.dims, period);
            self.tracker.predict(&f.id, PredictedFirst { level0: first(&f.level0), level1: first(&f.level1) });
        }
        Ok(d)
    }

    /// The beliefs over the neighbours in sight.
    #[must_use]
    pub fn tracker(&self) -> &BeliefTracker {
        &self.tracker
    }

    /// The action inferred for each neighbour at the last decision.
    #[must_use]
    pub fn observed_actions(&self) -> &BTreeMap<String, Action> {
        &self.observed_actions
    }
}
