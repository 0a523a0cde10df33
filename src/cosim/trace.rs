//! The optional per-step trace: one row per simulation step, written as JSON Lines.

use serde::{Deserialize, Serialize};

use crate::game::BeliefTracker;
use std::collections::BTreeMap;

use crate::model::{Action, ActionKind, VehicleState};
use crate::planner::{Decision, Ranking, Values};
use crate::sim::Sensing;

/// One simulation step as the ego saw it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceRow {
    /// Simulation time (s).
    pub time_s: f64,
    /// The ego's state (road frame): the bicycle model's, or SUMO's when SUMO drives it.
    pub ego: VehicleState,
    /// The ego as the simulator reports it (road frame), to check the placement.
    pub ego_sensed: Option<VehicleState>,
    /// The action the ego holds over this step (`None`: SUMO drives it).
    pub action: Option<ActionKind>,
    /// The decision taken at this step, on decision steps.
    pub decision: Option<TraceDecision>,
    /// Every neighbour in sensor range.
    pub neighbours: Vec<TraceNeighbour>,
}

/// A neighbour in a trace row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceNeighbour {
    /// Vehicle id.
    pub id: String,
    /// Its state (road frame).
    pub state: VehicleState,
    /// Body length (m).
    pub length_m: f64,
    /// Body width (m).
    pub width_m: f64,
    /// The ego's current `P0` of it.
    pub p0: f64,
    /// On decision rows: the action it was observed to take over the last period.
    pub observed: Option<Action>,
    /// Its turn signal is on (written only then).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub signalling: bool,
}

/// What the trace keeps of a decision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceDecision {
    /// The chosen sequence.
    pub sequence: Vec<ActionKind>,
    /// Its values.
    pub values: Values,
    /// How sequences were ranked.
    pub ranking: Ranking,
    /// The share of the disturbance boxes the values are of (1 unless
    /// `safety.fallback_halvings` shrank them).
    #[serde(default = "one", skip_serializing_if = "crate::config::is_one")]
    pub box_scale: f64,
    /// The best values of every first action, in action order.
    pub candidates: Vec<(ActionKind, Values)>,
    /// The ego was short of the rule ahead as it was, so it braked (`safety.proper_response`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub must_brake: bool,
    /// A guard ruled out the first action the tree ranked best (`safety.leader_guard`,
    /// `safety.follower_guard_s`).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub guarded: bool,
    /// Per neighbour: the disturbance box half-extents at the first prediction step
    /// (`W_i`; `(j + 1) W_i` at step `j`), and the predicted first actions.
    pub forecasts: Vec<TraceForecast>,
    /// Wall time of the decision (ms).
    pub latency_ms: f64,
}

/// A neighbour's forecast in a decision.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceForecast {
    /// Vehicle id.
    pub id: String,
    /// Disturbance box half-extents per step `(x, y)` (m).
    pub box_m: (f64, f64),
    /// Its predicted level-0 sequence.
    pub level0: Vec<ActionKind>,
    /// Its predicted level-1 sequence.
    pub level1: Vec<ActionKind>,
}

impl TraceDecision {
    /// The trace's view of a decision.
    #[must_use]
    pub fn of(d: &Decision, latency_ms: f64) -> Self {
        Self {
            sequence: d.sequence.kinds(),
            values: d.values,
            ranking: d.ranking,
            box_scale: d.box_scale,
            must_brake: d.must_brake,
            guarded: d.guarded,
            candidates: ActionKind::ALL.iter().map(|&k| (k, d.first_actions[k.index()])).collect(),
            forecasts: d
                .forecasts
                .iter()
                .map(|f| TraceForecast {
                    id: f.id.clone(),
                    box_m: (f.box_per_step.x, f.box_per_step.y),
                    level0: f.level0.sequence.kinds(),
                    level1: f.level1.sequence.kinds(),
                })
                .collect(),
            latency_ms,
        }
    }
}

/// The trace row of one step.
pub(super) fn row(
    time_s: f64,
    ego: &VehicleState,
    action: Option<ActionKind>,
    sensing: &Sensing,
    beliefs: &BeliefTracker,
    decision: Option<TraceDecision>,
    observed: &BTreeMap<String, Action>,
) -> TraceRow {
    let deciding = decision.is_some();
    let neighbours = sensing
        .neighbours
        .iter()
        .map(|n| TraceNeighbour {
            id: n.id.clone(),
            state: n.state,
            length_m: n.dims.length,
            width_m: n.dims.width,
            p0: beliefs.belief(&n.id).p0,
            observed: if deciding { observed.get(&n.id).copied() } else { None },
            signalling: n.signalling == Some(true),
        })
        .collect();
    TraceRow { time_s, ego: *ego, ego_sensed: sensing.ego.as_ref().map(|e| e.state), action, decision, neighbours }
}

fn one() -> f64 {
    1.0
}
