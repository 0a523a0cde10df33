//! Gap seeking, beyond the paper (DESIGN section 10): where the ego's target lane has no
//! room for it at its own position, the place along the road it should make for.
//!
//! With a one-second horizon the planner cannot see that dropping back a few seconds
//! would open a way into the target lane: a car beside it there blocks every plan alike,
//! and the ego keeps pace with it. So, with `core.safety.gap_seeking`, its objective point
//! follows the nearest gap of the target lane that the safe-distance rules admit it to,
//! as SUMO's own lane-change model slows down or speeds up for a blocked change.

use super::safety::SafeGaps;

/// A vehicle of the target lane as gap seeking sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneCar {
    /// Centre along the road (m).
    pub x: f64,
    /// Half the length of its collision zone (m).
    pub half_length: f64,
    /// Speed along the road (m/s).
    pub v_x: f64,
}

/// Where the ego should be to change lanes, and how fast that place moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slot {
    /// The nearest centre position the gap admits the ego at (m).
    pub x: f64,
    /// Speed of the gap: its leader's, or its follower's when it has no leader (m/s).
    pub v_x: f64,
    /// Whether the gap has a leader (whose speed `v_x` is).
    pub led: bool,
}

/// The nearest place in the target lane (vehicles `cars`, any order) where the ego, with
/// its collision zone's half length `ego_half` and driving at the gap's speed, keeps both
/// rules' distances (each rule's parameters are used whether it is switched on or not):
/// the ego's own position `ego_x` when that is such a place; `None` when no gap admits it
/// or the lane is empty.
#[must_use]
pub fn nearest_slot(ego_x: f64, ego_half: f64, cars: &[LaneCar], rules: &SafeGaps) -> Option<Slot> {
    let (Some(ahead), Some(cut_in)) = (rules.ahead, rules.cut_in) else { return None };
    let mut sorted = cars.to_vec();
    sorted.sort_by(|a, b| a.x.total_cmp(&b.x));
    let mut best: Option<Slot> = None;
    for i in 0..=sorted.len() {
        let follower = i.checked_sub(1).map(|k| sorted[k]);
        let leader = sorted.get(i).copied();
        let v = leader.or(follower).map(|c| c.v_x)?;
        let lo = follower.map_or(f64::NEG_INFINITY, |f| f.x + f.half_length + cut_in.required(f.v_x, v) + rules.min_gap_m + ego_half);
        let hi = leader.map_or(f64::INFINITY, |l| l.x - l.half_length - ahead.required(v, l.v_x) - rules.min_gap_m - ego_half);
        if lo > hi {
            continue;
        }
        let x = ego_x.clamp(lo, hi);
        if x == ego_x {
            return Some(Slot { x, v_x: v, led: leader.is_some() });
        }
        if best.is_none_or(|b| (x - ego_x).abs() < (b.x - ego_x).abs()) {
            best = Some(Slot { x, v_x: v, led: leader.is_some() });
        }
    }
    best
}

impl Slot {
    /// The ego's objective point for a horizon of `horizon_s`: where it would be at the
    /// horizon's end if it closed the distance to the slot in `approach_s` while moving
    /// with the gap.
    #[must_use]
    pub fn objective_x(&self, ego_x: f64, approach_s: f64, horizon_s: f64) -> f64 {
        ego_x + (self.v_x + (self.x - ego_x) / approach_s) * horizon_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::safety::GapRule;

    /// Reaction 0.5 s, braking 5 m/s^2 both ways, a 2 m minimum gap: at equal speeds each
    /// rule asks for `0.5 v + 2` m.
    fn rules() -> SafeGaps {
        let rule = GapRule { reaction_s: 0.5, rear_brake: 5.0, front_brake: 5.0 };
        SafeGaps {
            ahead: Some(rule),
            cut_in: Some(rule),
            min_gap_m: 2.0,
            lateral_margin_m: 0.5,
            w_shortfall: 1e4,
            cut_in_grading_m: 0.0,
            cut_in_weight: 1.0,
            cut_in_hard: None,
        }
    }

    fn car(x: f64) -> LaneCar {
        LaneCar { x, half_length: 2.5, v_x: 20.0 }
    }

    #[test]
    fn an_empty_lane_has_no_gap_and_a_position_inside_one_is_its_own_slot() {
        assert_eq!(nearest_slot(0.0, 2.5, &[], &rules()), None);
        // At 20 m/s each rule asks for 12 m: the gap between cars at -30 and 30 admits
        // the ego's centre in [-30 + 2.5 + 12 + 2.5, 30 - 2.5 - 12 - 2.5] = [-13, 13].
        assert_eq!(nearest_slot(10.0, 2.5, &[car(30.0), car(-30.0)], &rules()), Some(Slot { x: 10.0, v_x: 20.0, led: true }));
        assert_eq!(nearest_slot(13.0, 2.5, &[car(30.0), car(-30.0)], &rules()), Some(Slot { x: 13.0, v_x: 20.0, led: true }));
        // Ahead of the front car the lane is open: the gap has no leader and moves at that
        // car's speed.
        assert_eq!(nearest_slot(60.0, 2.5, &[LaneCar { v_x: 12.0, ..car(30.0) }], &rules()), Some(Slot { x: 60.0, v_x: 12.0, led: false }));
    }

    #[test]
    fn a_car_beside_the_ego_sends_it_to_the_nearer_end_of_the_nearer_gap() {
        // Cars at -40, 1 and 40: the gap behind the one beside admits [-23, -16], the
        // one ahead [18, 23]; the ego at 0 is 16 m from the first.
        let cars = [car(40.0), car(1.0), car(-40.0)];
        assert_eq!(nearest_slot(0.0, 2.5, &cars, &rules()), Some(Slot { x: -16.0, v_x: 20.0, led: true }));
        // At 3 it is 15 m from the gap ahead.
        assert_eq!(nearest_slot(3.0, 2.5, &cars, &rules()), Some(Slot { x: 18.0, v_x: 20.0, led: true }));
        // Behind the rearmost car the lane is open: its ahead rule puts the ego at most at
        // -40 - 2.5 - 12 - 2.5 = -57, nearer than -23 for an ego at -45.
        assert_eq!(nearest_slot(-45.0, 2.5, &cars, &rules()), Some(Slot { x: -57.0, v_x: 20.0, led: true }));
    }

    #[test]
    fn a_gap_too_short_for_the_rules_is_skipped() {
        // Cars 30 m apart admit nothing ([-1 + 17, 29 - 17] is empty): the ego at 13 is
        // sent behind the rear one (to -18, not ahead of the front one to 46).
        let cars = [car(29.0), car(-1.0)];
        assert_eq!(nearest_slot(13.0, 2.5, &cars, &rules()), Some(Slot { x: -18.0, v_x: 20.0, led: true }));
    }

    #[test]
    fn the_gap_speed_decides_the_distances() {
        // A slow leader (10 m/s) ahead of a fast follower (30 m/s): at the gap's speed of
        // 10 m/s the ego needs 7 m ahead, and the follower 0.5 * 30 + (900 - 100) / 10 + 2 = 97 m.
        let cars = [LaneCar { x: 150.0, half_length: 2.5, v_x: 10.0 }, LaneCar { x: 0.0, half_length: 2.5, v_x: 30.0 }];
        assert_eq!(nearest_slot(50.0, 2.5, &cars, &rules()), Some(Slot { x: 102.0, v_x: 10.0, led: true }));
    }

    #[test]
    fn either_rule_missing_turns_seeking_off() {
        let cars = [car(1.0)];
        assert_eq!(nearest_slot(0.0, 2.5, &cars, &SafeGaps { ahead: None, ..rules() }), None);
        assert_eq!(nearest_slot(40.0, 2.5, &cars, &SafeGaps { ahead: None, ..rules() }), None);
        assert_eq!(nearest_slot(0.0, 2.5, &cars, &SafeGaps { cut_in: None, ..rules() }), None);
    }

    #[test]
    fn the_objective_point_travels_with_the_gap_and_closes_on_it() {
        let slot = Slot { x: -16.0, v_x: 20.0, led: true };
        // 16 m behind, closed in 4 s: 4 m/s slower than the gap over a 1 s horizon.
        assert_eq!(slot.objective_x(0.0, 4.0, 1.0), 16.0);
    }
}
