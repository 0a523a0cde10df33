//! The ego's decision (paper eq. 11-14, DESIGN section 7): expected reward over each
//! neighbour's level-0 and level-1 predictions weighted by the belief, worst case over
//! a disturbance box per neighbour whose size depends on the strategy, max-min over
//! the decision tree, first action applied.

use serde::{Deserialize, Serialize};

use crate::config::{CoreConfig, DisturbanceConfig};
use crate::game::gap::{self, LaneCar};
use crate::game::policy::{Agent, Plan, ReachPad, Track, level0_all, level1_of, predicted_track, reachable_tracks, zones_by_step};
use crate::game::reward::{EgoChecks, Objective, ObstacleZone, TerminalBraking};
use crate::game::safety::GapObstacle;
use crate::game::search::{Accumulate, Model, Sequence, visit};
use crate::game::{Belief, Reward};
use crate::geometry::{Road, Vec2};
use crate::model::{ActionKind, VehicleState};

/// How large the disturbance sets are (DESIGN section 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// No disturbance: `{0}`.
    Nominal,
    /// `W_m (+) P0_i W_d`: the driver-level part shrinks as the belief in level-0 falls
    /// (`P0_i` held within bounds, [`DisturbanceConfig::driver_p0`]).
    Adaptive,
    /// `W_m (+) W_d` for everyone.
    Robust,
}

impl Strategy {
    /// The three, in order of growing disturbance sets.
    pub const ALL: [Strategy; 3] = [Strategy::Nominal, Strategy::Adaptive, Strategy::Robust];

    /// Half-extents of the per-step disturbance box of a neighbour with belief `belief`
    /// that `may_move_across` the road (`None`: not known; see
    /// [`DisturbanceConfig::driver_of`]).
    #[must_use]
    pub fn box_per_step(self, d: &DisturbanceConfig, belief: &Belief, may_move_across: Option<bool>) -> Vec2 {
        match self {
            Strategy::Nominal => Vec2::zeros(),
            Strategy::Adaptive => d.model() + d.driver_of(may_move_across) * d.driver_p0(belief.p0),
            Strategy::Robust => d.model() + d.driver_of(may_move_across),
        }
    }

    /// The strategy's name as used on the command line and in records.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Strategy::Nominal => "nominal",
            Strategy::Adaptive => "adaptive",
            Strategy::Robust => "robust",
        }
    }
}

/// A neighbour as the ego sees it: who, where, and how likely level-0.
#[derive(Debug, Clone, PartialEq)]
pub struct Neighbour {
    /// Vehicle id.
    pub id: String,
    /// Its state, size and modelled objective.
    pub agent: Agent,
    /// The ego's belief over its level.
    pub belief: Belief,
    /// Whether its turn signal is on (`None`: the simulator does not report it).
    pub signalling: Option<bool>,
}

/// Sideways speed above which a neighbour counts as moving across the road (m/s): SUMO's
/// drivers keep to their lane's centre at 0 and leave it at up to 1.5 m/s.
pub const SIDEWAYS_MPS: f64 = 0.2;

impl Neighbour {
    /// Whether it may move across the road within the horizon: its turn signal is on, or it
    /// moves sideways faster than [`SIDEWAYS_MPS`] (`None` where signals are not reported).
    #[must_use]
    pub fn may_move_across(&self) -> Option<bool> {
        let s = &self.agent.state;
        self.signalling.map(|on| on || (s.v * s.psi.sin()).abs() > SIDEWAYS_MPS)
    }
}

/// What the ego predicted for one neighbour and how uncertain it took it to be.
#[derive(Debug, Clone, PartialEq)]
pub struct Forecast {
    /// Vehicle id.
    pub id: String,
    /// Its predicted level-0 plan.
    pub level0: Plan,
    /// Its predicted level-1 plan.
    pub level1: Plan,
    /// Belief used.
    pub belief: Belief,
    /// Half-extents of the disturbance box per step (`(j + 1)` times this at step `j`).
    pub box_per_step: Vec2,
}

/// The values of a sequence, or the best sequence starting with one action.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Values {
    /// Worst case over the disturbance of the belief-weighted expected reward.
    pub worst: f64,
    /// Expected reward with no disturbance.
    pub nominal: f64,
    /// The hazard part of `worst`: collision and off-road terms, without the safe zone (<= 0).
    pub hazard_worst: f64,
}

impl Accumulate for Values {
    fn zero() -> Self {
        Values::default()
    }
    fn add_scaled(self, s: Self, k: f64) -> Self {
        Values {
            worst: self.worst + k * s.worst,
            nominal: self.nominal + k * s.nominal,
            hazard_worst: self.hazard_worst + k * s.hazard_worst,
        }
    }
}

/// How sequences are ranked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Ranking {
    /// Some sequence neither collides nor leaves the road in the worst case: maximise the
    /// worst-case value (ties: the nominal value).
    MaxMin,
    /// Every sequence collides or leaves the road in the worst case, so the max-min barely
    /// ranks them (DESIGN section 7): rank by the nominal expected value (ties: the worst
    /// case), so that the ego still does the best it can. Ranking by the worst case there
    /// makes the ego dodge disturbance boxes at any price: towards the road edge rather than
    /// braking for a leader it would nominally stop behind.
    NominalFallback,
}

impl Ranking {
    fn key(self, v: &Values) -> (f64, f64) {
        match self {
            Ranking::MaxMin => (v.worst, v.nominal),
            Ranking::NominalFallback => (v.nominal, v.worst),
        }
    }

    /// True when `a` ranks strictly above `b`.
    fn better(self, a: &Values, b: &Values) -> bool {
        self.key(a) > self.key(b)
    }
}

/// The ego's decision and what explains it.
#[derive(Debug, Clone, PartialEq)]
pub struct Decision {
    /// The action to apply now.
    pub action: ActionKind,
    /// The chosen sequence.
    pub sequence: Sequence,
    /// Its values.
    pub values: Values,
    /// How sequences were ranked.
    pub ranking: Ranking,
    /// The share of the strategy's disturbance boxes the values are of: 1, or less when
    /// `safety.fallback_halvings` shrank them for want of a plan safe in the worst case.
    pub box_scale: f64,
    /// The best sequence's values for each first action, in [`ActionKind::ALL`] order.
    pub first_actions: [Values; 9],
    /// The ego was short of the rule ahead as it is now, so its first action brakes
    /// (`safety.proper_response`, [`Planner::short_ahead_now`]).
    pub must_brake: bool,
    /// A guard (`safety.leader_guard`, `safety.follower_guard_s`) ruled out the first
    /// action the tree ranked best ([`Planner::guard_allows`],
    /// [`Planner::follower_guard_allows`]).
    pub guarded: bool,
    /// The ego's own predicted trajectory under the chosen sequence.
    pub trajectory: Vec<crate::model::VehicleState>,
    /// What was predicted for every neighbour.
    pub forecasts: Vec<Forecast>,
}

/// The ego's planner: model, reward and disturbance parameters.
#[derive(Debug, Clone)]
pub struct Planner {
    /// The prediction model.
    pub model: Model,
    /// The full configuration.
    pub config: CoreConfig,
}

impl Planner {
    /// A planner for a validated configuration.
    #[must_use]
    pub fn new(config: CoreConfig) -> Self {
        Self { model: Model::new(&config), config }
    }

    /// The reward on a road.
    #[must_use]
    pub fn reward<'a>(&'a self, road: &'a Road) -> Reward<'a> {
        Reward::new(&self.config.reward, road, &self.model.actions).for_body(&self.config.dims())
    }

    /// Both levels' plans for every neighbour: level-0 of everyone (ego included,
    /// since a level-1 neighbour expects the ego's level-0 plan), then level-1 of each
    /// neighbour against those.
    #[must_use]
    pub fn predict(&self, road: &Road, ego: &Agent, neighbours: &[Neighbour]) -> Vec<(Plan, Plan)> {
        let reward = self.reward(road);
        let agents: Vec<Agent> = std::iter::once(*ego).chain(neighbours.iter().map(|n| n.agent)).collect();
        let model = self.model.on_road(road);
        let level0 = level0_all(&model, &reward, &agents);
        let indices: Vec<usize> = (1..agents.len()).collect();
        let level1 = level1_of(&model, &reward, &agents, &level0, &indices);
        level0.into_iter().skip(1).zip(level1).collect()
    }

    /// The ego's decision under `strategy`; an error for a state that cannot occur (a
    /// NaN or infinite component, a negative speed, a belief outside [0, 1]).
    pub fn decide(&self, strategy: Strategy, road: &Road, ego: &Agent, neighbours: &[Neighbour]) -> crate::Result<Decision> {
        ego.state.validate("ego state")?;
        for n in neighbours {
            n.agent.state.validate(&format!("state of neighbour {}", n.id))?;
            n.agent.dims.validate(&format!("size of neighbour {}", n.id))?;
            if !(0.0..=1.0).contains(&n.belief.p0) {
                return Err(crate::Error::invalid(
                    format!("belief of neighbour {}", n.id),
                    format!("P0 = {}, expected a probability", n.belief.p0),
                ));
            }
        }
        let predictions = self.predict(road, ego, neighbours);
        let forecasts: Vec<Forecast> = neighbours
            .iter()
            .zip(predictions)
            .map(|(n, (level0, level1))| Forecast {
                id: n.id.clone(),
                level0,
                level1,
                belief: n.belief,
                box_per_step: strategy.box_per_step(&self.config.disturbance, &n.belief, n.may_move_across()),
            })
            .collect();
        Ok(self.decide_against(road, &self.seeking_gap(road, ego, neighbours), neighbours, forecasts))
    }

    /// The ego as its own tree sees it: while it is out of its target lane, with
    /// `safety.gap_seeking` its objective point on the nearest gap there that admits it
    /// ([`gap::nearest_slot`]), and with `safety.gap_speed`, where the gap it is beside
    /// admits it and has a leader, its objective point moving with that gap (at the
    /// leader's speed) instead of the paper's point ahead. The others' predictions keep the
    /// paper's objective.
    #[must_use]
    pub fn seeking_gap(&self, road: &Road, ego: &Agent, neighbours: &[Neighbour]) -> Agent {
        let safety = &self.config.safety;
        // The ego's lane as the road has it where the ego is (an acceleration lane is -1, not
        // lane 0); the others' by where they are across the road, also before their lane begins.
        let target = i64::from(ego.objective.target_lane);
        if !(safety.gap_seeking || safety.gap_speed) || road.lane_at(ego.state.x, ego.state.y) == target {
            return *ego;
        }
        let cars: Vec<LaneCar> = neighbours
            .iter()
            .filter(|n| road.lane_across(n.agent.state.y) == target)
            .map(|n| LaneCar { x: n.agent.state.x, half_length: n.agent.zones.c_half.x, v_x: n.agent.state.v * n.agent.state.psi.cos() })
            .collect();
        let rules = safety.both_rules(self.model.actions.max_decel());
        let Some(slot) = gap::nearest_slot(ego.state.x, ego.zones.c_half.x, &cars, &rules) else { return *ego };
        let beside = slot.x == ego.state.x;
        if !((safety.gap_seeking && !beside) || (safety.gap_speed && beside && slot.led)) {
            return *ego;
        }
        let horizon_s = self.model.dt * self.model.horizon as f64;
        let x_ref = slot.objective_x(ego.state.x, safety.gap_approach_s, horizon_s);
        Agent { objective: Objective { x_ref, ..ego.objective }, ..*ego }
    }

    /// The ego's max-min decision against given forecasts.
    #[must_use]
    pub fn decide_against(&self, road: &Road, ego: &Agent, neighbours: &[Neighbour], forecasts: Vec<Forecast>) -> Decision {
        let model = &self.model.on_road(road);
        let (leaves, box_scale) = self.leaves_with_a_safe_plan(road, ego, neighbours, &forecasts);
        let fallback = self.config.safety.nominal_fallback && !has_safe_plan(&leaves);
        let ranking = if fallback { Ranking::NominalFallback } else { Ranking::MaxMin };
        let must_brake = self.short_ahead_now(ego, neighbours);
        let allowed = self.allowed_first_actions(road, ego, neighbours, (&forecasts, box_scale), must_brake);
        let mut best_per_first: [Option<(Sequence, Values)>; 9] = [None; 9];
        for (seq, v) in &leaves {
            let slot = &mut best_per_first[seq.first().index()];
            if slot.as_ref().is_none_or(|(_, b)| ranking.better(v, b)) {
                *slot = Some((*seq, *v));
            }
        }
        let mut best: Option<(Sequence, Values)> = None;
        for (seq, v) in best_per_first.iter().flatten().filter(|(seq, _)| allowed[seq.first().index()]) {
            if best.as_ref().is_none_or(|(_, b)| ranking.better(v, b)) {
                best = Some((*seq, *v));
            }
        }
        let (sequence, values) = best.expect("some first action is always allowed");
        let tree_choice = best_per_first.iter().flatten().fold(None::<&(Sequence, Values)>, |b, c| match b {
            Some(b) if !ranking.better(&c.1, &b.1) => Some(b),
            _ => Some(c),
        });
        let guarded = tree_choice.is_some_and(|(seq, _)| seq.first() != sequence.first()) && !must_brake;
        Decision {
            action: sequence.first(),
            sequence,
            values,
            ranking,
            box_scale,
            first_actions: best_per_first.map(|b| b.map(|(_, v)| v).unwrap_or_default()),
            must_brake,
            guarded,
            trajectory: model.rollout(&ego.state, &ego.dims, &sequence),
            forecasts,
        }
    }

    /// Whether the ego, as it is now, falls short of the rule ahead to a neighbour in its path
    /// at the neighbour's current speed (no prediction, no disturbance): with
    /// `safety.proper_response` and the rule ahead on, RSS's dangerous situation, to which
    /// the proper response is to brake; always false otherwise.
    #[must_use]
    pub fn short_ahead_now(&self, ego: &Agent, neighbours: &[Neighbour]) -> bool {
        let safety = &self.config.safety;
        let Some(gaps) = safety.gaps(self.model.actions.max_decel()).filter(|g| safety.proper_response && g.ahead.is_some()) else {
            return false;
        };
        let e = ego.zones.c_at(&ego.state).aabb();
        let v_x = ego.state.v * ego.state.psi.cos();
        neighbours.iter().any(|n| {
            let o = ObstacleZone::new(&n.agent.zones, &n.agent.state, Vec2::zeros(), 1.0).gap;
            o.c_box.centre.x > e.centre.x && gaps.shortfall(&e, v_x, &o, 0.0, 0.0) > 0.0
        })
    }

    /// The values of every sequence with the strategy's boxes, or, when no plan is safe in
    /// their worst case, with the boxes halved up to `safety.fallback_halvings` times until
    /// one is (the last try's values if none is); and the share of the boxes used.
    fn leaves_with_a_safe_plan(
        &self,
        road: &Road,
        ego: &Agent,
        neighbours: &[Neighbour],
        forecasts: &[Forecast],
    ) -> (Vec<(Sequence, Values)>, f64) {
        let boxed = forecasts.iter().any(|f| f.box_per_step != Vec2::zeros());
        let halvings = if boxed { self.config.safety.fallback_halvings } else { 0 };
        let mut scale = 1.0;
        let mut leaves = self.evaluate(road, ego, neighbours, forecasts, scale);
        for _ in 0..halvings {
            if has_safe_plan(&leaves) {
                break;
            }
            scale /= 2.0;
            leaves = self.evaluate(road, ego, neighbours, forecasts, scale);
        }
        (leaves, scale)
    }

    /// The values of every ego sequence against the forecasts, in action order, with every
    /// disturbance box scaled by `box_scale` (1: the strategy's).
    #[must_use]
    pub fn evaluate(
        &self,
        road: &Road,
        ego: &Agent,
        neighbours: &[Neighbour],
        forecasts: &[Forecast],
        box_scale: f64,
    ) -> Vec<(Sequence, Values)> {
        let safety = &self.config.safety;
        let mut reward = self.reward(road);
        reward.settle_reaction_s = if safety.lateral_reaction { safety.reaction_s } else { 0.0 };
        let model = &self.model.on_road(road);
        let ego_lane = road.lane_at(ego.state.x, ego.state.y);
        // The cut-in rule guards every vehicle but one already behind the ego in its lane
        // while the ego is settled there (within 0.5 m of the lane centre).
        let settled = (ego.state.y - road.centre_of(ego_lane)).abs() <= 0.5;
        let mut tracks: Vec<Track> = forecasts
            .iter()
            .zip(neighbours)
            .flat_map(|(f, n)| {
                let lane = road.lane_across(n.agent.state.y);
                let (guarded, lane_y) = (!(settled && lane == ego_lane), road.centre_of(lane));
                [
                    predicted_track(&n.agent.zones, &f.level0.trajectory, f.box_per_step * box_scale, f.belief.p0),
                    predicted_track(&n.agent.zones, &f.level1.trajectory, f.box_per_step * box_scale, f.belief.p1()),
                ]
                .map(|mut t| {
                    t.iter_mut().for_each(|z| z.gap = GapObstacle { cut_in_guarded: guarded, lane_y, ..z.gap });
                    t
                })
            })
            .filter(|t| t[0].weight > 0.0)
            .collect();
        if safety.lane_ends {
            // The end of every lane the ego's collision zone is in (also one it is leaving):
            // a standing car of the ego's size just past it.
            let (lo, hi) =
                (road.lane_at(ego.state.x, ego.state.y - ego.zones.c_half.y), road.lane_at(ego.state.x, ego.state.y + ego.zones.c_half.y));
            for lane in lo..=hi {
                if let Some(end) = road.lane_end(ego.state.x, lane) {
                    let wall = VehicleState::new(end + ego.zones.c_half.x, road.centre_of(lane), 0.0, 0.0);
                    tracks.push(predicted_track(&ego.zones, &vec![wall; model.horizon], Vec2::zeros(), 1.0));
                }
            }
        }
        let braking = self.config.reward.terminal_braking && model.actions.max_decel() > 0.0;
        let gaps = self.config.safety.gaps(model.actions.max_decel());
        // The checks can reach as far as braking from the fastest the ego can be behind
        // a standing obstacle, and the cut-in rule as far back as the fastest follower
        // needs behind the slowest the ego can be.
        let v_top = model.top_speed(ego.state.v);
        let v_low = (ego.state.v - model.actions.max_decel() * model.dt * model.horizon as f64).max(0.0);
        let v_other = tracks.iter().flatten().map(|z| z.gap.v_x).fold(0.0, f64::max);
        let terminal_ahead_m =
            if braking { TerminalBraking { v_x: v_top, brake: model.actions.max_decel(), dt: model.dt }.closing_m(0.0) } else { 0.0 };
        let (ahead_m, behind_m) = gaps.map_or((0.0, 0.0), |g| g.reach(v_low, v_top, v_other));
        let near = reachable_tracks(model, ego, &tracks, ReachPad { ahead_m, behind_m, terminal_ahead_m });
        let by_step = zones_by_step(&near, model.horizon);

        let mut leaves: Vec<(Sequence, Values)> = Vec::with_capacity(model.sequence_count());
        visit(
            model,
            &ego.dims,
            &ego.state,
            &mut |j, s| {
                let v_x = s.v * s.psi.cos();
                let terminal =
                    (braking && j + 1 == model.horizon).then(|| TerminalBraking { v_x, brake: model.actions.max_decel(), dt: model.dt });
                let settle_dy = reward.settled_y(s, &ego.dims) - s.y;
                let (own, inter) = ego.stage(&reward, s, &by_step[j], &EgoChecks { terminal, gaps, v_x, settle_dy });
                Values {
                    worst: own.soft + own.off_road + inter.worst,
                    nominal: own.soft + own.off_road + inter.nominal,
                    hazard_worst: own.off_road + inter.worst_collision,
                }
            },
            &mut |seq, v| leaves.push((*seq, v)),
        );
        leaves
    }
}

/// True when some sequence neither collides nor leaves the road in the worst case.
fn has_safe_plan(leaves: &[(Sequence, Values)]) -> bool {
    leaves.iter().any(|(_, v)| v.hazard_worst == 0.0)
}

mod guard;
#[cfg(test)]
mod tests;
