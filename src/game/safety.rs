//! Safe longitudinal distances for the ego's planner, in the style of
//! Responsibility-Sensitive Safety (Shalev-Shwartz, Shammah, Shashua 2017): beyond the
//! paper, for motorway traffic (DESIGN section 10).
//!
//! Two rules, each a switch under `[core.safety]`:
//!
//! - **ahead**: at every prediction step the ego keeps, to every vehicle ahead that its
//!   collision zone overlaps laterally, the distance it needs to stop behind that vehicle
//!   if the vehicle brakes hard now and the ego brakes only after its reaction time;
//! - **cut-in**: the ego does not move in front of a vehicle of another lane (or while it
//!   is itself between lanes) closer than that vehicle needs, with its reaction time and a
//!   comfortable braking, to settle behind the ego braking comfortably too.
//!
//! A shortfall is not a collision: it costs `w_shortfall` per metre, so that of two
//! plans that both fall short the one that brakes more or cuts in less ranks higher, and
//! the max-min over the disturbance takes the worst case of the gap like every other term.

use crate::geometry::Aabb;

/// The RSS distance rule between a rear and a front vehicle on one lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapRule {
    /// Time before the rear vehicle starts to brake (s, >= 0).
    pub reaction_s: f64,
    /// Deceleration of the rear vehicle once it brakes (m/s^2, > 0).
    pub rear_brake: f64,
    /// Deceleration of the front vehicle, from now (m/s^2, > 0).
    pub front_brake: f64,
}

impl GapRule {
    /// The gap the rear vehicle at `v_rear` needs behind the front one at `v_front` (m):
    /// `v_r rho + v_r^2 / (2 b_r) - v_f^2 / (2 b_f)`, at least 0 (the rear vehicle keeps its
    /// speed through the reaction time; negative speeds count as 0).
    #[must_use]
    pub fn required(&self, v_rear: f64, v_front: f64) -> f64 {
        let (vr, vf) = (v_rear.max(0.0), v_front.max(0.0));
        (vr * self.reaction_s + vr * vr / (2.0 * self.rear_brake) - vf * vf / (2.0 * self.front_brake)).max(0.0)
    }
}

/// The safe-distance conditions of one ego plan, as the reward evaluates them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeGaps {
    /// The rule towards vehicles ahead (the ego is the rear vehicle), if on.
    pub ahead: Option<GapRule>,
    /// The rule towards vehicles the ego cuts in front of (the ego is the front vehicle), if on.
    pub cut_in: Option<GapRule>,
    /// Gap kept on top of the rule's distance, also at standstill (m).
    pub min_gap_m: f64,
    /// Lateral margin on each side of the ego's collision zone within which a vehicle
    /// counts as in its path (m).
    pub lateral_margin_m: f64,
    /// Penalty per metre of shortfall (> 0).
    pub w_shortfall: f64,
    /// Lateral depth at which a cut-in shortfall counts in full in the nominal value (m;
    /// see [`SafeGaps::nominal_shortfall`]; 0: any overlap counts in full, as in the worst case).
    pub cut_in_grading_m: f64,
    /// Weight of a cut-in shortfall relative to one ahead (in (0, 1]; 1: the same).
    pub cut_in_weight: f64,
    /// The cut-in rule with the follower braking hard instead of comfortably, if on: the
    /// part of a cut-in shortfall that this rule also finds, room the follower would lack
    /// even braking hard, weighs in full whatever `cut_in_weight` is (its braking at least
    /// the comfortable rule's, so that it never asks for more).
    pub cut_in_hard: Option<GapRule>,
}

/// One obstacle as the safe-distance rules see it at one prediction step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GapObstacle {
    /// Axis-aligned box around its collision zone (not grown).
    pub c_box: Aabb,
    /// Its speed along the road (m/s).
    pub v_x: f64,
    /// Whether the cut-in rule protects it (it is not behind the ego in the ego's lane).
    pub cut_in_guarded: bool,
    /// Centre across the road of the lane it keeps to (m): the graded nominal cut-in cost
    /// measures how far the ego reaches into that lane, not how far the other drifts
    /// towards the ego (its box centre, unless the planner knows its lane).
    pub lane_y: f64,
}

impl SafeGaps {
    /// The shortfall in metres of the ego (collision zone box `ego`, speed `v_ego` along
    /// the road) against one obstacle whose position is uncertain by `grow` (half-extents):
    /// the largest over the box, i.e. the gap measured from the obstacle moved towards the
    /// ego; a cut-in shortfall weighs `cut_in_weight`, except the part of it that the hard
    /// cut-in rule finds too, which weighs in full. Zero when the two do not overlap
    /// laterally or the relevant rule is off.
    #[must_use]
    pub fn shortfall(&self, ego: &Aabb, v_ego: f64, o: &GapObstacle, grow_x: f64, grow_y: f64) -> f64 {
        if self.lateral_overlap(ego, o, o.c_box.centre.y, grow_y) <= 0.0 {
            return 0.0;
        }
        let short = |need: f64, gap: f64| (need + self.min_gap_m - gap.max(0.0)).max(0.0);
        if o.c_box.centre.x > ego.centre.x {
            let Some(rule) = self.ahead else { return 0.0 };
            let gap = (o.c_box.centre.x - o.c_box.half.x - grow_x) - (ego.centre.x + ego.half.x);
            short(rule.required(v_ego, o.v_x), gap)
        } else {
            let Some(rule) = self.cut_in.filter(|_| o.cut_in_guarded) else { return 0.0 };
            let gap = (ego.centre.x - ego.half.x) - (o.c_box.centre.x + o.c_box.half.x + grow_x);
            let comfortable = short(rule.required(o.v_x, v_ego), gap);
            let hard = self.cut_in_hard.map_or(0.0, |h| short(h.required(o.v_x, v_ego), gap).min(comfortable));
            hard + self.cut_in_weight * (comfortable - hard)
        }
    }

    /// The shortfall against the obstacle where it is predicted (no disturbance), with a
    /// cut-in shortfall scaled by how deep the ego's zone (with its margin) reaches into
    /// the other's lane, a zone of the other's width at `lane_y`, up to
    /// `cut_in_grading_m`: the value the nominal ranking weighs, which thereby rewards
    /// moving back out of the other's lane also while every plan still overlaps it, and
    /// does not push the ego aside for a car that drifts towards it.
    #[must_use]
    pub fn nominal_shortfall(&self, ego: &Aabb, v_ego: f64, o: &GapObstacle) -> f64 {
        let short = self.shortfall(ego, v_ego, o, 0.0, 0.0);
        if short == 0.0 || self.cut_in_grading_m <= 0.0 || o.c_box.centre.x > ego.centre.x {
            return short;
        }
        short * (self.lateral_overlap(ego, o, o.lane_y, 0.0) / self.cut_in_grading_m).clamp(0.0, 1.0)
    }

    /// How far across the road the ego's zone, widened by the margin, overlaps a zone of
    /// the obstacle's width centred at `y` and widened by `grow_y` (m; <= 0: apart).
    fn lateral_overlap(&self, ego: &Aabb, o: &GapObstacle, y: f64, grow_y: f64) -> f64 {
        o.c_box.half.y + ego.half.y + self.lateral_margin_m + grow_y - (y - ego.centre.y).abs()
    }

    /// How far ahead of and behind the ego an obstacle can matter (m): the most the rules
    /// can ask for when the ego is at most `v_ego_max` and at least `v_ego_min` fast and
    /// the obstacles are at most `v_other_max` fast, so that culling obstacles beyond it
    /// changes no value.
    #[must_use]
    pub fn reach(&self, v_ego_min: f64, v_ego_max: f64, v_other_max: f64) -> (f64, f64) {
        let ahead = self.ahead.map_or(0.0, |r| r.required(v_ego_max, 0.0) + self.min_gap_m);
        // The hard tier counts at most the comfortable rule's shortfall: it adds no reach.
        let behind = self.cut_in.map_or(0.0, |r| r.required(v_other_max, v_ego_min) + self.min_gap_m);
        (ahead, behind)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    fn rules() -> SafeGaps {
        SafeGaps {
            ahead: Some(GapRule { reaction_s: 0.5, rear_brake: 5.0, front_brake: 6.0 }),
            cut_in: Some(GapRule { reaction_s: 1.0, rear_brake: 3.0, front_brake: 3.0 }),
            min_gap_m: 2.0,
            lateral_margin_m: 0.5,
            w_shortfall: 1e4,
            cut_in_grading_m: 0.0,
            cut_in_weight: 1.0,
            cut_in_hard: None,
        }
    }

    fn zone(x: f64, y: f64) -> Aabb {
        // A 5.5 m x 2.5 m collision zone (5 m x 2 m car scaled by 1.1 and 1.25).
        Aabb { centre: Vec2::new(x, y), half: Vec2::new(2.75, 1.25) }
    }

    #[test]
    fn the_rss_distance_by_hand() {
        let ahead = rules().ahead.unwrap();
        // Both at 30 m/s: 30 * 0.5 + 900 / 10 - 900 / 12 = 15 + 90 - 75 = 30 m.
        assert!((ahead.required(30.0, 30.0) - 30.0).abs() < 1e-12);
        // A leader at 20 m/s: 15 + 90 - 400 / 12 = 71.667 m.
        assert!((ahead.required(30.0, 20.0) - (105.0 - 400.0 / 12.0)).abs() < 1e-12);
        // A much faster leader needs nothing (not a negative distance).
        assert_eq!(ahead.required(10.0, 40.0), 0.0);
        // Cut-in with equal comfortable braking: the reaction time's worth of distance,
        // plus the difference of the braking distances: a follower at 36 m/s behind an
        // ego at 30 m/s needs 36 + (1296 - 900) / 6 = 102 m.
        let cut = rules().cut_in.unwrap();
        assert!((cut.required(30.0, 30.0) - 30.0).abs() < 1e-12);
        assert!((cut.required(36.0, 30.0) - 102.0).abs() < 1e-12);
    }

    #[test]
    fn shortfall_ahead_counts_lateral_overlap_and_the_worst_case_gap() {
        let g = rules();
        let ego = zone(0.0, 5.25);
        // A leader in the same lane at 30 m/s, both collision zones 20 m apart (centres
        // 25.5 m): needs 30 + 2 m, short by 12 m.
        let leader = GapObstacle { c_box: zone(25.5, 5.25), v_x: 30.0, cut_in_guarded: false, lane_y: 5.25 };
        assert!((g.shortfall(&ego, 30.0, &leader, 0.0, 0.0) - 12.0).abs() < 1e-12);
        // Its position uncertain by 3 m along the road: the worst case is 3 m closer.
        assert!((g.shortfall(&ego, 30.0, &leader, 3.0, 0.0) - 15.0).abs() < 1e-12);
        // The same car centred in the next lane (3.5 m over) is not in the ego's path
        // (1.25 + 1.25 + 0.5 < 3.5)...
        let beside = GapObstacle { c_box: zone(25.5, 8.75), ..leader };
        assert_eq!(g.shortfall(&ego, 30.0, &beside, 0.0, 0.0), 0.0);
        // ...unless the disturbance box can move it 0.5 m or more across.
        assert_eq!(g.shortfall(&ego, 30.0, &beside, 0.0, 0.49), 0.0);
        assert!((g.shortfall(&ego, 30.0, &beside, 0.0, 0.51) - 12.0).abs() < 1e-12);
        // Far enough: 32 m between the zones is exactly enough.
        let far = GapObstacle { c_box: zone(37.5, 5.25), ..leader };
        assert_eq!(g.shortfall(&ego, 30.0, &far, 0.0, 0.0), 0.0);
        // Overlapping zones count the full distance (a negative gap counts as 0).
        let on_top = GapObstacle { c_box: zone(1.0, 5.25), ..leader };
        assert!((g.shortfall(&ego, 30.0, &on_top, 0.0, 0.0) - 32.0).abs() < 1e-12);
    }

    #[test]
    fn shortfall_behind_only_for_guarded_followers() {
        let g = rules();
        let ego = zone(0.0, 5.25);
        // A follower at 36 m/s whose zone ends 50 m behind the ego's: needs 102 + 2 m.
        let follower = GapObstacle { c_box: zone(-55.5, 5.25), v_x: 36.0, cut_in_guarded: true, lane_y: 5.25 };
        assert!((g.shortfall(&ego, 30.0, &follower, 0.0, 0.0) - 54.0).abs() < 1e-12);
        // The follower that was already behind the ego in its lane is its own concern.
        let own = GapObstacle { cut_in_guarded: false, ..follower };
        assert_eq!(g.shortfall(&ego, 30.0, &own, 0.0, 0.0), 0.0);
        // Each rule is its own switch.
        let no_cut_in = SafeGaps { cut_in: None, ..g };
        assert_eq!(no_cut_in.shortfall(&ego, 30.0, &follower, 0.0, 0.0), 0.0);
        let leader = GapObstacle { c_box: zone(25.5, 5.25), v_x: 30.0, cut_in_guarded: true, lane_y: 5.25 };
        let no_ahead = SafeGaps { ahead: None, ..g };
        assert_eq!(no_ahead.shortfall(&ego, 30.0, &leader, 0.0, 0.0), 0.0);
    }

    #[test]
    fn the_nominal_cut_in_shortfall_grows_with_the_lateral_depth() {
        let graded = SafeGaps { cut_in_grading_m: 2.0, ..rules() };
        // A follower in the next lane (8.75 m) at 36 m/s, 50 m between the zones: 54 m short
        // once in its path (rules: 102 + 2 - 50).
        let follower = GapObstacle { c_box: zone(-55.5, 8.75), v_x: 36.0, cut_in_guarded: true, lane_y: 8.75 };
        // The ego 1.5 m across from its lane centre (y = 6.75): the zones with the 0.5 m
        // margin overlap by 1.25 + 1.25 + 0.5 - 2.0 = 1.0 m, half of the 2 m grading.
        let ego = zone(0.0, 6.75);
        assert!((graded.shortfall(&ego, 30.0, &follower, 0.0, 0.0) - 54.0).abs() < 1e-12);
        assert!((graded.nominal_shortfall(&ego, 30.0, &follower) - 27.0).abs() < 1e-12);
        // 0.5 m further across: 1.5 m deep, three quarters; 2 m or more: in full.
        assert!((graded.nominal_shortfall(&zone(0.0, 7.25), 30.0, &follower) - 40.5).abs() < 1e-12);
        assert!((graded.nominal_shortfall(&zone(0.0, 8.75), 30.0, &follower) - 54.0).abs() < 1e-12);
        // Not in its path: nothing; no grading (0 m): the shortfall in full, as the worst case.
        assert_eq!(graded.nominal_shortfall(&zone(0.0, 5.25), 30.0, &follower), 0.0);
        assert!((rules().nominal_shortfall(&ego, 30.0, &follower) - 54.0).abs() < 1e-12);
        // The rule ahead is never graded: a leader 0.5 m deep in the ego's path counts in full.
        let leader = GapObstacle { c_box: zone(25.5, 8.75), v_x: 30.0, cut_in_guarded: false, lane_y: 8.75 };
        assert!((graded.nominal_shortfall(&zone(0.0, 6.25), 30.0, &leader) - 12.0).abs() < 1e-12);
        // A follower of the next lane drifting towards the ego (its zone at 7.25 m, in the
        // path of an ego at its lane centre) counts by the ego's reach into its lane: none
        // from the lane centre, in full from 2 m across.
        let drifting = GapObstacle { c_box: zone(-55.5, 7.25), ..follower };
        assert!((graded.shortfall(&ego, 30.0, &drifting, 0.0, 0.0) - 54.0).abs() < 1e-12);
        assert_eq!(graded.nominal_shortfall(&zone(0.0, 5.25), 30.0, &drifting), 0.0);
        assert!((graded.nominal_shortfall(&zone(0.0, 7.75), 30.0, &drifting) - 54.0).abs() < 1e-12);
    }

    #[test]
    fn the_cut_in_weight_scales_only_the_cut_in_rule() {
        let g = SafeGaps { cut_in_weight: 0.2, ..rules() };
        let ego = zone(0.0, 5.25);
        // The follower of the rule's test (54 m short) counts a fifth: 10.8 m, nominally too.
        let follower = GapObstacle { c_box: zone(-55.5, 5.25), v_x: 36.0, cut_in_guarded: true, lane_y: 5.25 };
        assert!((g.shortfall(&ego, 30.0, &follower, 0.0, 0.0) - 10.8).abs() < 1e-12);
        assert!((g.nominal_shortfall(&ego, 30.0, &follower) - 10.8).abs() < 1e-12);
        // The rule ahead keeps its full weight: the leader 12 m short stays 12 m.
        let leader = GapObstacle { c_box: zone(25.5, 5.25), v_x: 30.0, cut_in_guarded: false, lane_y: 5.25 };
        assert!((g.shortfall(&ego, 30.0, &leader, 0.0, 0.0) - 12.0).abs() < 1e-12);
    }

    #[test]
    fn room_lacking_even_with_hard_braking_weighs_in_full() {
        let hard = GapRule { reaction_s: 1.0, rear_brake: 6.0, front_brake: 3.0 };
        let g = SafeGaps { cut_in_weight: 0.2, cut_in_hard: Some(hard), ..rules() };
        let ego = zone(0.0, 5.25);
        // The rule's follower, 36 m/s behind the ego at 30, 50 m between the zones: the
        // comfortable rule asks 36 + 216 - 150 = 102 m (+2), 54 m short; braking hard it
        // needs 36 + 108 - 150 < 0, i.e. 2 m: none short, so a fifth counts, 10.8 m.
        let follower = GapObstacle { c_box: zone(-55.5, 5.25), v_x: 36.0, cut_in_guarded: true, lane_y: 5.25 };
        assert!((g.shortfall(&ego, 30.0, &follower, 0.0, 0.0) - 10.8).abs() < 1e-12);
        // At 50 m/s, 20 m/s faster: comfortable 50 + 2500/6 - 150 = 316.67 m (+2), 268.67 m
        // short; hard 50 + 2500/12 - 150 = 108.33 m (+2), 60.33 m short, which counts in
        // full: 60.33 + 0.2 * (268.67 - 60.33) = 102 m.
        let fast = GapObstacle { v_x: 50.0, ..follower };
        let (comfortable, lacking) = (50.0 + 2500.0 / 6.0 - 150.0 + 2.0 - 50.0, 50.0 + 2500.0 / 12.0 - 150.0 + 2.0 - 50.0);
        assert!((g.shortfall(&ego, 30.0, &fast, 0.0, 0.0) - (lacking + 0.2 * (comfortable - lacking))).abs() < 1e-9);
        assert!((g.shortfall(&ego, 30.0, &fast, 0.0, 0.0) - 102.0).abs() < 1e-9);
        // Without the hard rule a fifth of it all; the rule ahead is untouched.
        let soft = SafeGaps { cut_in_hard: None, ..g };
        assert!((soft.shortfall(&ego, 30.0, &fast, 0.0, 0.0) - 0.2 * comfortable).abs() < 1e-9);
        let leader = GapObstacle { c_box: zone(25.5, 5.25), v_x: 30.0, cut_in_guarded: false, lane_y: 5.25 };
        assert!((g.shortfall(&ego, 30.0, &leader, 0.0, 0.0) - 12.0).abs() < 1e-12);
    }

    #[test]
    fn reach_bounds_what_the_rules_can_ask() {
        let g = rules();
        let (ahead, behind) = g.reach(20.0, 35.0, 40.0);
        // Ahead: 35 * 0.5 + 35^2 / 10 + 2 against a standing leader.
        assert!((ahead - (17.5 + 122.5 + 2.0)).abs() < 1e-12);
        // Behind: a follower at 40 m/s behind the slowest ego: 40 + (1600 - 400) / 6 + 2.
        assert!((behind - 242.0).abs() < 1e-12);
    }
}
