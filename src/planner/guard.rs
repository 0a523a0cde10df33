//! The first-action guards (beyond the paper, DESIGN section 10): checks on the vehicles
//! as they are now, with no prediction, that rule first actions out before the ranking
//! picks among the rest.

use super::{Agent, Forecast, Neighbour, Planner};
use crate::geometry::{Aabb, Road, Vec2};
use crate::model::{ActionKind, step};

impl Planner {
    /// Which first actions the ranking may choose from, in [`ActionKind::ALL`] order: with
    /// `must_brake` only the braking ones, with `safety.leader_guard` only those that
    /// [`Planner::guard_allows`], and of these, with `safety.follower_guard_s`, only those
    /// that [`Planner::follower_guard_allows`] for the forecasts' disturbance boxes scaled by
    /// the given share (unless that leaves none); when nothing is left, the hardest braking
    /// alone.
    pub(super) fn allowed_first_actions(
        &self,
        road: &Road,
        ego: &Agent,
        neighbours: &[Neighbour],
        (forecasts, box_scale): (&[Forecast], f64),
        must_brake: bool,
    ) -> [bool; 9] {
        let guard = self.config.safety.leader_guard;
        let ahead = ActionKind::ALL.map(|k| (!must_brake || k.brakes()) && (!guard || self.guard_allows(ego, neighbours, k)));
        if self.config.safety.follower_guard_s > 0.0 {
            let boxes: Vec<Vec2> = forecasts.iter().map(|f| f.box_per_step * box_scale).collect();
            let both = ActionKind::ALL.map(|k| ahead[k.index()] && self.follower_guard_allows(road, ego, neighbours, &boxes, k));
            if both.contains(&true) {
                return both;
            }
        }
        if ahead.contains(&true) {
            return ahead;
        }
        ActionKind::ALL.map(|k| k == ActionKind::MaxDecelerate)
    }

    /// The leader guard (beyond the paper, `safety.leader_guard`): whether the ego, after
    /// holding `kind` for one decision period, could still stop behind every vehicle now
    /// ahead of it in its path (collision zones overlapping across the road within
    /// `safety.lateral_margin_m`) if that vehicle braked from now as hard as the ego can,
    /// the ego braking at its hardest from the end of the period: RSS's longitudinal rule
    /// with the period as the response time and the action's own acceleration in it, and
    /// the leader's braking that of Krauss's model (no harder than the follower's). It
    /// looks at the vehicles as they are, with no prediction, so that the tree's
    /// predictions (a level-0 leader taken to accelerate away) cannot talk the ego into
    /// one; `min_gap_m` is kept on top.
    #[must_use]
    pub fn guard_allows(&self, ego: &Agent, neighbours: &[Neighbour], kind: ActionKind) -> bool {
        let model = &self.model;
        let brake = model.actions.max_decel();
        if brake <= 0.0 {
            return true;
        }
        let period = self.config.timing.decision_period_s;
        let accel = model.actions.at(kind, &ego.state, &ego.dims, period).accel;
        let (travelled, v_end) = travel(ego.state.v, accel, period, model.limits.v_max);
        let cos = ego.state.psi.cos();
        let ego_stops_m = cos * (travelled + v_end * v_end / (2.0 * brake));
        let e = ego.zones.c_at(&ego.state).aabb();
        let margin = self.config.safety.lateral_margin_m;
        neighbours.iter().all(|n| {
            let o = n.agent.zones.c_at(&n.agent.state).aabb();
            let in_path = o.half.y + e.half.y + margin > (o.centre.y - e.centre.y).abs();
            let gap = (o.centre.x - o.half.x) - (e.centre.x + e.half.x);
            if !in_path || o.centre.x <= e.centre.x {
                return true;
            }
            let v_x = (n.agent.state.v * n.agent.state.psi.cos()).max(0.0);
            gap + v_x * v_x / (2.0 * brake) - ego_stops_m >= self.config.safety.min_gap_m
        })
    }

    /// The follower guard (beyond the paper, `safety.follower_guard_s`): whether the ego,
    /// holding `kind` for one decision period and then keeping its speed and heading,
    /// enters the path of every vehicle behind it in a lane beside its own (collision zones
    /// overlapping across the road within `safety.lateral_margin_m`) far enough ahead of
    /// it: at the moment the ego enters (now, if it is in the path already), the vehicle,
    /// having kept its speed until then, must have the room the cut-in rule asks for (the
    /// hard rule where `safety.cut_in_hard_brake_mps2` sets it, else the comfortable one),
    /// with `min_gap_m` on top. Its position along the road is uncertain by its disturbance
    /// box `boxes[i]` per step, accumulated up to that moment, so the strategies differ here
    /// as in the tree. The guard looks `follower_guard_s` ahead, beyond the tree's horizon:
    /// in the time the ego needs to move across into a lane, a faster follower there closes
    /// in, and the tree sees the danger only once every plan is in its path. An action that
    /// does not take the ego nearer a vehicle's path is never ruled out for that vehicle.
    #[must_use]
    pub fn follower_guard_allows(&self, road: &Road, ego: &Agent, neighbours: &[Neighbour], boxes: &[Vec2], kind: ActionKind) -> bool {
        let safety = &self.config.safety;
        let rules = safety.both_rules(self.model.actions.max_decel());
        let Some(rule) = rules.cut_in_hard.or(rules.cut_in) else { return true };
        let model = self.model.on_road(road);
        let period = self.config.timing.decision_period_s;
        let s = &ego.state;
        let action = model.actions.at(kind, s, &ego.dims, period);
        let after = step(s, action, &ego.dims, &model.limits, period);
        let (e0, e1) = (ego.zones.c_at(s).aabb(), ego.zones.c_at(&after).aabb());
        // The ego's rear and speed `t` seconds from now, holding the action for the period.
        let ego_at = |t: f64| {
            let (first, v) = travel(s.v, action.accel, t.min(period), model.limits.v_max);
            (e0.centre.x - e0.half.x + s.psi.cos() * (first + v * (t - period).max(0.0)), v * s.psi.cos())
        };
        let ego_lane = road.lane_at(s.x, s.y);
        neighbours.iter().zip(boxes).all(|(n, b)| {
            let o = n.agent.zones.c_at(&n.agent.state).aabb();
            if o.centre.x >= e0.centre.x || (road.lane_across(n.agent.state.y) - ego_lane).abs() != 1 {
                return true;
            }
            let apart = |e: &Aabb| (o.centre.y - e.centre.y).abs() - (o.half.y + e.half.y + safety.lateral_margin_m);
            let (d0, d1) = (apart(&e0), apart(&e1));
            if d1 >= d0 {
                return true;
            }
            let enters_s = if d0 <= 0.0 {
                0.0
            } else if d1 <= 0.0 {
                period * d0 / (d0 - d1)
            } else {
                let closing = after.v * after.psi.sin() * (o.centre.y - e0.centre.y).signum();
                if closing <= 0.0 {
                    return true;
                }
                period + d1 / closing
            };
            if enters_s > safety.follower_guard_s {
                return true;
            }
            let (rear, v_ego) = ego_at(enters_s);
            let v_x = (n.agent.state.v * n.agent.state.psi.cos()).max(0.0);
            let front = o.centre.x + o.half.x + v_x * enters_s + b.x * enters_s / period;
            rear - front >= rule.required(v_x, v_ego) + safety.min_gap_m
        })
    }
}

/// Distance covered and speed reached in `period` seconds from speed `v` at constant
/// acceleration `accel`, the speed held within `[0, v_max]` (a speed already above `v_max`
/// is not raised).
pub(super) fn travel(v: f64, accel: f64, period: f64, v_max: f64) -> (f64, f64) {
    let v_end = v + accel * period;
    if accel < 0.0 && v_end < 0.0 {
        (v * v / (-2.0 * accel), 0.0)
    } else if accel > 0.0 && v_end > v_max {
        let t = ((v_max - v) / accel).max(0.0);
        let top = v_max.max(v);
        (v * t + 0.5 * accel * t * t + top * (period - t), top)
    } else {
        (v * period + 0.5 * accel * period * period, v_end)
    }
}
