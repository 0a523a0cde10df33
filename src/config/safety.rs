//! The ego planner's safe-distance rules (RSS-style, beyond the paper) and how they are
//! checked at load.

use serde::{Deserialize, Serialize};

use super::{Checker, MAX_FALLBACK_HALVINGS, MAX_WEIGHT, is_true, is_zero, show};
use crate::Result;
use crate::game::safety::{GapRule, SafeGaps};

/// The ego planner's safe-distance rules in the style of RSS (DESIGN section 10; see
/// [`crate::game::safety`]). Off by default, the paper's form; `flow` scenarios turn
/// them on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyConfig {
    /// Keep, at every prediction step, the distance needed to stop behind a vehicle ahead
    /// that brakes at `leader_brake_mps2`, braking at the action set's largest
    /// deceleration after `reaction_s`.
    pub safe_distance_ahead: bool,
    /// Do not move in front of a vehicle of another lane closer than it needs with
    /// `follower_reaction_s` and `follower_brake_mps2`.
    pub cut_in: bool,
    /// The ego's planner takes its settling position (docs/choices.md, "Lateral settling")
    /// as if it kept its heading for `reaction_s` before straightening out, as RSS's
    /// lateral rule does: it sees earlier that a lateral move cannot be undone in time.
    pub lateral_reaction: bool,
    /// The ego's reaction time in the rule ahead and in `lateral_reaction` (s).
    pub reaction_s: f64,
    /// Hardest braking assumed of a vehicle ahead (m/s^2).
    pub leader_brake_mps2: f64,
    /// Reaction time assumed of a follower the ego cuts in front of (s).
    pub follower_reaction_s: f64,
    /// Comfortable braking of that follower, and of the ego in front of it (m/s^2).
    pub follower_brake_mps2: f64,
    /// Gap kept on top of either rule's distance (m).
    pub min_gap_m: f64,
    /// Margin beside the ego's collision zone within which a vehicle is in its path (m).
    pub lateral_margin_m: f64,
    /// Penalty per metre short of a safe distance.
    pub w_shortfall: f64,
    /// Lateral overlap at which a cut-in shortfall counts in full in the nominal value;
    /// shallower overlaps count in proportion (m; 0: any overlap in full). The worst case
    /// counts any overlap in full whatever this is.
    pub cut_in_grading_m: f64,
    /// Weight of a cut-in shortfall relative to one ahead.
    pub cut_in_weight: f64,
    /// Hard braking of a follower the ego cuts in front of (m/s^2; 0: off): the part of
    /// a cut-in shortfall that remains with the follower braking this hard weighs in full,
    /// not `cut_in_weight`. At least `follower_brake_mps2`.
    pub cut_in_hard_brake_mps2: f64,
    /// While the ego is out of its target lane and no gap there admits it where it is, its
    /// objective point follows the nearest gap that does (see [`crate::game::gap`]);
    /// `false` gives the paper's objective point.
    pub gap_seeking: bool,
    /// Time in which gap seeking aims to close the distance to the gap (s).
    pub gap_approach_s: f64,
    /// While the ego is out of its target lane beside a gap there that admits it and has a
    /// leader, its objective point moves with that gap, at the leader's speed (see
    /// [`crate::game::gap`]), as a merging driver keeps the pace of the lane it merges into;
    /// `false`: the paper's objective point, the look-ahead ahead of the ego, which keeps
    /// it at its top speed beside a slower lane. Only the ego's own tree sees it.
    #[serde(skip_serializing_if = "is_zero")]
    pub gap_speed: bool,
    /// Where a lane the ego's collision zone is in ends ahead (an acceleration lane, a lane
    /// before a drop: the road's [`crate::geometry::LaneSpan`]s), the ego's own tree sees a
    /// standing vehicle at the end, so that the collision zone, terminal braking and the rule ahead stop it
    /// there when it cannot leave the lane, as SUMO's drivers stop; `false`: the end is
    /// only the off-road term, seen one horizon ahead. No effect on a road of one lane
    /// count (the paper's).
    #[serde(skip_serializing_if = "is_true")]
    pub lane_ends: bool,
    /// When every plan collides or leaves the road in the worst case, rank by the nominal
    /// value instead (docs/choices.md, "Ranking"); `false`: the worst case ranks there too.
    #[serde(skip_serializing_if = "is_true")]
    pub nominal_fallback: bool,
    /// When every plan collides or leaves the road in the worst case, first retry the
    /// max-min with every disturbance box halved, up to this many times (1/2, 1/4, ...),
    /// and rank by the first that leaves a plan safe in its worst case; only if none does,
    /// the nominal fallback (docs/choices.md, "Ranking"). 0: straight to the fallback.
    #[serde(skip_serializing_if = "is_zero")]
    pub fallback_halvings: u32,
    /// RSS's proper response (beyond the paper): while the ego, as it is now, falls short of
    /// the rule ahead to a vehicle in its path at that vehicle's current speed, its first
    /// action brakes (`decelerate` or `max_decelerate`, the better by the ranking), whatever
    /// the tree's other terms say (docs/motorway-mode.md). Needs `safe_distance_ahead`.
    #[serde(skip_serializing_if = "is_zero")]
    pub proper_response: bool,
    /// The leader guard (beyond the paper): the ego's first action must leave it able to
    /// stop behind every vehicle now ahead in its path, were that vehicle to brake from now
    /// as hard as the ego can (Krauss's assumption), with no prediction; the best-ranked
    /// first action that does is taken, else the hardest braking
    /// ([`crate::planner::Planner::guard_allows`], docs/motorway-mode.md).
    #[serde(skip_serializing_if = "is_zero")]
    pub leader_guard: bool,
    /// The follower guard (beyond the paper; 0: off): the ego's first action must not take
    /// it towards the path of a vehicle behind it in a lane beside its own if it would enter
    /// that path, within this many seconds, closer than the vehicle needs by the cut-in rule
    /// (the hard one where `cut_in_hard_brake_mps2` sets it); the tree's horizon is shorter
    /// than a lane change ([`crate::planner::Planner::follower_guard_allows`],
    /// docs/motorway-mode.md).
    #[serde(skip_serializing_if = "is_zero")]
    pub follower_guard_s: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        Self {
            safe_distance_ahead: false,
            cut_in: false,
            lateral_reaction: false,
            reaction_s: 0.5,
            leader_brake_mps2: 5.5,
            follower_reaction_s: 0.5,
            follower_brake_mps2: 3.0,
            min_gap_m: 2.0,
            lateral_margin_m: 0.5,
            w_shortfall: 1e4,
            cut_in_grading_m: 0.0,
            cut_in_weight: 1.0,
            cut_in_hard_brake_mps2: 0.0,
            gap_seeking: false,
            gap_approach_s: 4.0,
            gap_speed: false,
            lane_ends: true,
            nominal_fallback: true,
            fallback_halvings: 0,
            proper_response: false,
            leader_guard: false,
            follower_guard_s: 0.0,
        }
    }
}

impl SafetyConfig {
    pub(super) fn validate(&self, c: &Checker) -> Result<()> {
        c.within("safety.reaction_s", self.reaction_s, 0.0, 5.0, "s")?;
        c.within("safety.follower_reaction_s", self.follower_reaction_s, 0.0, 5.0, "s")?;
        c.within("safety.leader_brake_mps2", self.leader_brake_mps2, 0.5, 15.0, "m/s^2")?;
        c.within("safety.follower_brake_mps2", self.follower_brake_mps2, 0.5, 15.0, "m/s^2")?;
        c.within("safety.min_gap_m", self.min_gap_m, 0.0, 50.0, "m")?;
        c.within("safety.lateral_margin_m", self.lateral_margin_m, 0.0, 2.0, "m")?;
        c.within("safety.w_shortfall", self.w_shortfall, 0.0, MAX_WEIGHT, "")?;
        c.within("safety.cut_in_grading_m", self.cut_in_grading_m, 0.0, 10.0, "m")?;
        c.positive_up_to("safety.cut_in_weight", self.cut_in_weight, 1.0, "")?;
        if self.cut_in_hard_brake_mps2 != 0.0 {
            let expected = format!("0 (off) or a number in [{}, 15] m/s^2 (follower_brake_mps2 up)", show(self.follower_brake_mps2));
            c.check(
                "safety.cut_in_hard_brake_mps2",
                self.cut_in_hard_brake_mps2,
                (self.follower_brake_mps2..=15.0).contains(&self.cut_in_hard_brake_mps2),
                &expected,
            )?;
        }
        c.check(
            "safety.fallback_halvings",
            f64::from(self.fallback_halvings),
            self.fallback_halvings <= MAX_FALLBACK_HALVINGS,
            &format!("an integer in [0, {MAX_FALLBACK_HALVINGS}]"),
        )?;
        c.within("safety.gap_approach_s", self.gap_approach_s, 0.5, 60.0, "s")?;
        c.check(
            "safety.follower_guard_s",
            self.follower_guard_s,
            (0.0..=10.0).contains(&self.follower_guard_s),
            "0 (off) or a number in (0, 10] s",
        )
    }

    /// Both rules with this configuration's parameters, whether switched on or not, for an
    /// ego whose largest deceleration is `ego_brake` (m/s^2, > 0).
    #[must_use]
    pub fn both_rules(&self, ego_brake: f64) -> SafeGaps {
        SafeGaps {
            ahead: Some(GapRule { reaction_s: self.reaction_s, rear_brake: ego_brake, front_brake: self.leader_brake_mps2 }),
            cut_in: Some(GapRule {
                reaction_s: self.follower_reaction_s,
                rear_brake: self.follower_brake_mps2,
                front_brake: self.follower_brake_mps2,
            }),
            min_gap_m: self.min_gap_m,
            lateral_margin_m: self.lateral_margin_m,
            w_shortfall: self.w_shortfall,
            cut_in_grading_m: self.cut_in_grading_m,
            cut_in_weight: self.cut_in_weight,
            cut_in_hard: (self.cut_in_hard_brake_mps2 > 0.0).then_some(GapRule {
                reaction_s: self.follower_reaction_s,
                rear_brake: self.cut_in_hard_brake_mps2,
                front_brake: self.follower_brake_mps2,
            }),
        }
    }

    /// The rules that are on, as the reward evaluates them, for an ego whose largest
    /// deceleration is `ego_brake` (m/s^2); `None` when both are off or the ego cannot brake.
    #[must_use]
    pub fn gaps(&self, ego_brake: f64) -> Option<SafeGaps> {
        let both = self.both_rules(ego_brake);
        let ahead = both.ahead.filter(|_| self.safe_distance_ahead && ego_brake > 0.0);
        let cut_in = both.cut_in.filter(|_| self.cut_in);
        (ahead.is_some() || cut_in.is_some()).then_some(SafeGaps { ahead, cut_in, ..both })
    }
}
