//! The collision taxonomy: for every collision involving the ego, what kind of contact
//! it was, in which phase of the lane change it happened, how fast the two were closing
//! and how the gap and time to collision developed over the seconds before.
//!
//! The loop keeps a short history of the road-frame states it saw (a ring of the last
//! [`HISTORY_S`] of simulation steps, fixed capacity) and classifies each ego collision
//! from the states of the last step before contact: the collision's time is the step in
//! which the judge (SUMO's list, or the overlap of the true rectangles) first saw it, so
//! the states at the step before are the last ones without contact.
//!
//! Definitions (constants named below):
//! - **kind**: [`CollisionKind::AtInsertion`] when the contact comes less than
//!   [`AT_INSERTION_S`] after the start of the loop (the ego's insertion in `flow`);
//!   otherwise, when the two bodies' extents across the road overlapped by at least
//!   [`LATERAL_OVERLAP_MIN_M`] (one was behind the other), the one whose centre is ahead
//!   decides: [`CollisionKind::EgoIntoLeader`] or [`CollisionKind::FollowerIntoEgo`];
//!   otherwise (side by side or diagonal, the contact came from a lateral move of either)
//!   [`CollisionKind::SideContact`]. A vehicle first seen in the contact's own step (one
//!   just inserted) is classified from that step; [`CollisionKind::Unknown`] when it was
//!   not seen even then (the ego left the simulation in that step).
//! - **phase**: [`CollisionPhase::After`] at or after the time the completed lane change
//!   settled (`LaneChange::time_s`: the start of its 1 s hold); otherwise
//!   [`CollisionPhase::During`] once the ego's centre has been more than
//!   [`LANE_DEPARTURE_M`] off its start lane's centre line at a step before the contact
//!   (an attempt given up stays `during`); otherwise [`CollisionPhase::Before`].
//! - **closing speeds**: the components of the two speeds along their headings, along the
//!   road (`closing_speed_mps`: the rear one's minus the front one's) and across it
//!   (`lateral_closing_speed_mps`: towards each other), positive when closing.
//! - **gap**: bumper to bumper along the road, between the bodies' extents along the
//!   road (negative when they are alongside); **TTC** the gap over the closing speed,
//!   when both are positive.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use super::metrics::LaneChange;
use crate::geometry::Road;
use crate::model::{VehicleDims, VehicleState};
use crate::sim::{Collision, CollisionSource, Observed};

/// A contact within this time after the start of the loop is [`CollisionKind::AtInsertion`] (s):
/// it comes from where the run put the vehicles, not from what they did since. Shorter
/// than any lateral move: the ego of the paper scenario steered hard left at once into
/// the car alongside touches it only at 1.7 s.
pub const AT_INSERTION_S: f64 = 1.0;
/// Extents across the road overlapping by at least this much make a contact
/// longitudinal (one behind the other) rather than a side contact (m).
pub const LATERAL_OVERLAP_MIN_M: f64 = 0.3;
/// The ego's lateral move has begun once its centre is more than this off its start
/// lane's centre line (m).
pub const LANE_DEPARTURE_M: f64 = 0.5;
/// How far back the loop keeps states (s).
pub const HISTORY_S: f64 = 3.0;
/// The period of the gap and TTC samples before a contact (s).
pub const SAMPLE_PERIOD_S: f64 = 0.5;

/// What kind of contact an ego collision was.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionKind {
    /// The ego ran into a vehicle ahead of it.
    EgoIntoLeader,
    /// A vehicle behind ran into the ego.
    FollowerIntoEgo,
    /// Side by side (or diagonally), the contact came from a lateral move.
    SideContact,
    /// Within [`AT_INSERTION_S`] of the start of the loop.
    AtInsertion,
    /// The other vehicle was not seen at or before the contact.
    Unknown,
}

impl CollisionKind {
    /// Every kind, in report order.
    pub const ALL: [Self; 5] = [Self::EgoIntoLeader, Self::FollowerIntoEgo, Self::SideContact, Self::AtInsertion, Self::Unknown];

    /// The name in records (`ego_into_leader`, ...).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::EgoIntoLeader => "ego_into_leader",
            Self::FollowerIntoEgo => "follower_into_ego",
            Self::SideContact => "side_contact",
            Self::AtInsertion => "at_insertion",
            Self::Unknown => "unknown",
        }
    }

    /// The name in tables and plots (`ego into leader`, ...).
    #[must_use]
    pub fn label(self) -> String {
        self.name().replace('_', " ")
    }
}

/// When an ego collision happened relative to the ego's lane change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionPhase {
    /// The ego had not yet left its start lane's centre line.
    Before,
    /// The lateral move had begun; the lane change was not completed.
    During,
    /// At or after the completed lane change settled.
    After,
}

impl CollisionPhase {
    /// Every phase, in report order.
    pub const ALL: [Self; 3] = [Self::Before, Self::During, Self::After];

    /// The name in records and tables.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Before => "before",
            Self::During => "during",
            Self::After => "after",
        }
    }
}

/// The gap and TTC to the other vehicle at one time before a contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GapSample {
    /// Time relative to the collision (s, negative).
    pub dt_s: f64,
    /// Bumper-to-bumper gap along the road (m; negative alongside).
    pub gap_m: f64,
    /// Time to collision, when the gap is positive and closing (s).
    pub ttc_s: Option<f64>,
}

/// One collision of the ego, classified.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EgoCollision {
    /// When the judge first saw it (s): [`Collision::time_s`].
    pub time_s: f64,
    /// The other vehicle.
    pub other: String,
    /// Who judged it.
    pub source: CollisionSource,
    /// The vehicle SUMO named the collider (SUMO's judge only).
    pub sumo_collider: Option<String>,
    /// Its kind.
    pub kind: CollisionKind,
    /// Its phase.
    pub phase: CollisionPhase,
    /// Time of the states it was classified from: the last step before contact (s).
    pub state_time_s: Option<f64>,
    /// Closing speed along the road then (m/s, positive closing).
    pub closing_speed_mps: Option<f64>,
    /// Closing speed across the road then (m/s, positive closing).
    pub lateral_closing_speed_mps: Option<f64>,
    /// The ego's own speed across the road then (m/s, left positive): with the closing
    /// speed across, whose lateral move it was.
    pub ego_lateral_speed_mps: Option<f64>,
    /// Bumper-to-bumper gap along the road then (m; negative alongside).
    pub gap_m: Option<f64>,
    /// Overlap of the two bodies' extents across the road then (m; negative: clearance).
    pub lateral_overlap_m: Option<f64>,
    /// Time to collision then, when closing (s).
    pub ttc_s: Option<f64>,
    /// Gap and TTC every [`SAMPLE_PERIOD_S`] over the [`HISTORY_S`] before the collision,
    /// oldest first (times the other vehicle was not seen are left out).
    pub history: Vec<GapSample>,
}

/// The geometry and speeds of the ego and one other vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Relation {
    /// The other's centre is ahead of the ego's.
    pub other_ahead: bool,
    /// Bumper-to-bumper gap along the road (m; negative alongside).
    pub gap_m: f64,
    /// Overlap of the extents across the road (m; negative: clearance).
    pub lateral_overlap_m: f64,
    /// Closing speed along the road (m/s, positive closing).
    pub closing_speed_mps: f64,
    /// Closing speed across the road (m/s, positive closing).
    pub lateral_closing_speed_mps: f64,
    /// The ego's speed across the road (m/s, left positive).
    pub ego_lateral_speed_mps: f64,
    /// Gap over closing speed when both are positive (s).
    pub ttc_s: Option<f64>,
}

impl Relation {
    /// The relation of `other` to `ego`, both in the road frame.
    #[must_use]
    pub fn of(ego: &VehicleState, ego_dims: &VehicleDims, other: &VehicleState, other_dims: &VehicleDims) -> Self {
        let (a, b) = (ego.body(ego_dims).aabb(), other.body(other_dims).aabb());
        let other_ahead = other.x > ego.x;
        let gap_m = (other.x - ego.x).abs() - (a.half.x + b.half.x);
        let lateral_overlap_m = a.half.y + b.half.y - (other.y - ego.y).abs();
        let velocity = |s: &VehicleState| (s.v * s.psi.cos(), s.v * s.psi.sin());
        let ((ex, ey), (ox, oy)) = (velocity(ego), velocity(other));
        let closing_speed_mps = if other_ahead { ex - ox } else { ox - ex };
        let lateral_closing_speed_mps = if other.y > ego.y { ey - oy } else { oy - ey };
        let ttc_s = (gap_m > 0.0 && closing_speed_mps > 0.0).then(|| gap_m / closing_speed_mps);
        Self { other_ahead, gap_m, lateral_overlap_m, closing_speed_mps, lateral_closing_speed_mps, ego_lateral_speed_mps: ey, ttc_s }
    }

    /// The kind of a contact `since_start_s` after the start of the loop, from the
    /// relation at the last step before it (`None`: the other was never seen).
    #[must_use]
    pub fn kind(since_start_s: f64, before: Option<&Self>) -> CollisionKind {
        if since_start_s < AT_INSERTION_S {
            return CollisionKind::AtInsertion;
        }
        match before {
            None => CollisionKind::Unknown,
            Some(r) if r.lateral_overlap_m >= LATERAL_OVERLAP_MIN_M => {
                if r.other_ahead {
                    CollisionKind::EgoIntoLeader
                } else {
                    CollisionKind::FollowerIntoEgo
                }
            }
            Some(_) => CollisionKind::SideContact,
        }
    }
}

/// The phase of a contact at `time_s`, given when the ego first left its start lane's
/// centre line (if it did) and when the completed lane change settled (if it did).
#[must_use]
pub fn phase(time_s: f64, departed_at_s: Option<f64>, lane_change_at_s: Option<f64>) -> CollisionPhase {
    if lane_change_at_s.is_some_and(|t| time_s >= t - 1e-9) {
        CollisionPhase::After
    } else if departed_at_s.is_some_and(|t| t < time_s - 1e-9) {
        CollisionPhase::During
    } else {
        CollisionPhase::Before
    }
}

/// The states of one simulation step.
#[derive(Debug, Clone)]
struct Snapshot {
    time_s: f64,
    ego: VehicleState,
    neighbours: Vec<Observed>,
}

impl Snapshot {
    fn empty() -> Self {
        Self { time_s: 0.0, ego: VehicleState::new(0.0, 0.0, 0.0, 0.0), neighbours: vec![] }
    }

    fn relation(&self, ego_dims: &VehicleDims, other: &str) -> Option<Relation> {
        let n = self.neighbours.iter().find(|n| n.id == other)?;
        Some(Relation::of(&self.ego, ego_dims, &n.state, &n.dims))
    }
}

/// Copy `src` into `dst`, reusing its elements' allocations.
fn copy_into(dst: &mut Vec<Observed>, src: &[Observed]) {
    dst.truncate(src.len());
    for (d, s) in dst.iter_mut().zip(src) {
        d.id.clone_from(&s.id);
        d.kind.clone_from(&s.kind);
        d.state = s.state;
        d.dims = s.dims;
    }
    let kept = dst.len();
    dst.extend_from_slice(&src[kept..]);
}

/// Classifies the ego's collisions as the loop runs: keeps the last [`HISTORY_S`] of
/// states in a ring of fixed capacity (its slots reused step after step) and when the
/// ego left its start lane.
#[derive(Debug, Clone)]
pub struct Taxonomy {
    ego_id: String,
    ego_dims: VehicleDims,
    start_s: f64,
    step_s: f64,
    start_lane_centre: f64,
    departed_at_s: Option<f64>,
    ring: VecDeque<Snapshot>,
    capacity: usize,
    pending: Vec<Collision>,
    classified: Vec<EgoCollision>,
}

impl Taxonomy {
    /// A taxonomy for the ego `ego_id` of size `ego_dims`, starting at `start` at time
    /// `start_s` on `road`, with simulation steps of `step_s`.
    #[must_use]
    pub fn new(ego_id: &str, ego_dims: VehicleDims, road: &Road, start: &VehicleState, start_s: f64, step_s: f64) -> Self {
        let capacity = (HISTORY_S / step_s).round() as usize + 1;
        Self {
            ego_id: ego_id.to_string(),
            ego_dims,
            start_s,
            step_s,
            start_lane_centre: road.centre_of(road.lane_at(start.x, start.y)),
            departed_at_s: None,
            ring: VecDeque::with_capacity(capacity),
            capacity,
            pending: vec![],
            classified: vec![],
        }
    }

    /// Feed the states of the step at `time_s`, then classify the collisions seen up to it.
    pub fn observe(&mut self, time_s: f64, ego: &VehicleState, neighbours: &[Observed]) {
        if self.departed_at_s.is_none() && (ego.y - self.start_lane_centre).abs() > LANE_DEPARTURE_M {
            self.departed_at_s = Some(time_s);
        }
        let mut slot =
            if self.ring.len() == self.capacity { self.ring.pop_front().unwrap_or_else(Snapshot::empty) } else { Snapshot::empty() };
        slot.time_s = time_s;
        slot.ego = *ego;
        copy_into(&mut slot.neighbours, neighbours);
        self.ring.push_back(slot);
        for c in std::mem::take(&mut self.pending) {
            let e = self.classify(&c);
            self.classified.push(e);
        }
    }

    /// A collision first recorded (per pair and judge); ignored unless it involves the ego.
    pub fn collided(&mut self, c: &Collision) {
        if c.involves(&self.ego_id) {
            self.pending.push(c.clone());
        }
    }

    /// The classified collisions, in the order recorded, their phases set from the
    /// completed lane change.
    #[must_use]
    pub fn finish(mut self, lane_change: Option<&LaneChange>) -> Vec<EgoCollision> {
        for c in std::mem::take(&mut self.pending) {
            let e = self.classify(&c);
            self.classified.push(e);
        }
        let lane_change_at = lane_change.map(|l| l.time_s);
        for e in &mut self.classified {
            e.phase = phase(e.time_s, self.departed_at_s, lane_change_at);
        }
        self.classified
    }

    /// Classify `c` from the latest step before it that saw the other vehicle (else the
    /// step of the contact itself); the phase is set at [`Self::finish`].
    fn classify(&self, c: &Collision) -> EgoCollision {
        let other = if c.a == self.ego_id { &c.b } else { &c.a };
        let seen = |s: &&Snapshot| s.neighbours.iter().any(|n| &n.id == other);
        let before = self.ring.iter().rev().filter(|s| s.time_s < c.time_s - 1e-9).find(seen);
        let at = self.ring.iter().rev().filter(|s| s.time_s <= c.time_s + 1e-9).find(seen);
        let state = before.or(at);
        let rel = state.and_then(|s| s.relation(&self.ego_dims, other));
        let samples = (1..=(HISTORY_S / SAMPLE_PERIOD_S).round() as usize).rev().map(|k| -(k as f64) * SAMPLE_PERIOD_S);
        let history = samples
            .filter_map(|dt_s| {
                let s = self.ring.iter().find(|s| (s.time_s - (c.time_s + dt_s)).abs() < 0.5 * self.step_s)?;
                let r = s.relation(&self.ego_dims, other)?;
                Some(GapSample { dt_s, gap_m: r.gap_m, ttc_s: r.ttc_s })
            })
            .collect();
        EgoCollision {
            time_s: c.time_s,
            other: other.clone(),
            source: c.source,
            sumo_collider: (c.source == CollisionSource::Sumo).then(|| c.a.clone()),
            kind: Relation::kind(c.time_s - self.start_s, rel.as_ref()),
            phase: CollisionPhase::Before,
            state_time_s: state.map(|s| s.time_s),
            closing_speed_mps: rel.map(|r| r.closing_speed_mps),
            lateral_closing_speed_mps: rel.map(|r| r.lateral_closing_speed_mps),
            ego_lateral_speed_mps: rel.map(|r| r.ego_lateral_speed_mps),
            gap_m: rel.map(|r| r.gap_m),
            lateral_overlap_m: rel.map(|r| r.lateral_overlap_m),
            ttc_s: rel.and_then(|r| r.ttc_s),
            history,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DIMS: VehicleDims = VehicleDims { length: 5.0, width: 2.0, l_r: 2.5, l_f: 2.5 };

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    fn obs(id: &str, x: f64, y: f64, psi: f64, v: f64) -> Observed {
        Observed { id: id.into(), state: VehicleState::new(x, y, psi, v), dims: DIMS, kind: "t".into(), signalling: None, model_body: None }
    }

    fn rel(ego: (f64, f64, f64, f64), other: (f64, f64, f64, f64)) -> Relation {
        let s = |(x, y, psi, v)| VehicleState::new(x, y, psi, v);
        Relation::of(&s(ego), &DIMS, &s(other), &DIMS)
    }

    fn kind_at(since_start_s: f64, r: &Relation) -> CollisionKind {
        Relation::kind(since_start_s, Some(r))
    }

    #[test]
    fn a_leader_ahead_in_lane_is_ego_into_leader_with_hand_computed_speeds() {
        // Centres 12 m apart, 5 m cars: 7 m bumper to bumper; 0.5 m lateral offset, 2 m
        // wide: 1.5 m overlap across; 25 against 20 m/s: closing at 5, TTC 1.4 s.
        let r = rel((0.0, 6.0, 0.0, 25.0), (12.0, 6.5, 0.0, 20.0));
        assert!(r.other_ahead);
        assert!(close(r.gap_m, 7.0) && close(r.lateral_overlap_m, 1.5));
        assert!(close(r.closing_speed_mps, 5.0) && close(r.lateral_closing_speed_mps, 0.0));
        assert!(close(r.ttc_s.unwrap(), 1.4));
        assert_eq!(kind_at(5.0, &r), CollisionKind::EgoIntoLeader);
        // A slower ego: opening, no TTC.
        let r = rel((0.0, 6.0, 0.0, 18.0), (12.0, 6.5, 0.0, 20.0));
        assert!(close(r.closing_speed_mps, -2.0) && r.ttc_s.is_none());
    }

    #[test]
    fn a_faster_car_behind_is_follower_into_ego() {
        // 8 m behind: 3 m gap; 30 against 25 m/s: TTC 0.6 s.
        let r = rel((0.0, 6.0, 0.0, 25.0), (-8.0, 6.0, 0.0, 30.0));
        assert!(!r.other_ahead);
        assert!(close(r.gap_m, 3.0) && close(r.closing_speed_mps, 5.0) && close(r.ttc_s.unwrap(), 0.6));
        assert_eq!(kind_at(5.0, &r), CollisionKind::FollowerIntoEgo);
    }

    #[test]
    fn a_car_alongside_met_by_a_lateral_move_is_side_contact() {
        // The ego at heading 0.1 rad, 20 m/s: extents along the road 2.5 cos 0.1 + sin 0.1
        // and across 2.5 sin 0.1 + cos 0.1; the other 2.1 m to its left, 1 m ahead.
        let r = rel((0.0, 6.0, 0.1, 20.0), (1.0, 8.1, 0.0, 25.0));
        let (half_x, half_y) = (2.5 * 0.1f64.cos() + 0.1f64.sin(), 2.5 * 0.1f64.sin() + 0.1f64.cos());
        assert!(close(r.lateral_overlap_m, half_y + 1.0 - 2.1), "{r:?}");
        assert!(r.lateral_overlap_m < LATERAL_OVERLAP_MIN_M && r.lateral_overlap_m > 0.0);
        assert!(close(r.gap_m, 1.0 - half_x - 2.5) && r.ttc_s.is_none());
        assert!(close(r.lateral_closing_speed_mps, 20.0 * 0.1f64.sin()));
        // The other is ahead and faster: opening along the road.
        assert!(close(r.closing_speed_mps, 20.0 * 0.1f64.cos() - 25.0));
        assert_eq!(kind_at(5.0, &r), CollisionKind::SideContact);
        assert!(close(r.ego_lateral_speed_mps, 20.0 * 0.1f64.sin()));
        // The other moving right into an ego on its right: closing across too, the ego
        // not moving across.
        let r = rel((0.0, 6.0, 0.0, 20.0), (0.0, 8.5, -0.1, 20.0));
        assert!(close(r.lateral_closing_speed_mps, 20.0 * 0.1f64.sin()) && r.ego_lateral_speed_mps == 0.0);
    }

    #[test]
    fn kind_thresholds_at_their_edges() {
        let r = rel((0.0, 6.0, 0.0, 25.0), (12.0, 6.0, 0.0, 20.0));
        let with_overlap = |m: f64| Relation { lateral_overlap_m: m, ..r };
        assert_eq!(kind_at(5.0, &with_overlap(LATERAL_OVERLAP_MIN_M)), CollisionKind::EgoIntoLeader);
        assert_eq!(kind_at(5.0, &with_overlap(LATERAL_OVERLAP_MIN_M - 1e-9)), CollisionKind::SideContact);
        assert_eq!(kind_at(AT_INSERTION_S - 1e-9, &r), CollisionKind::AtInsertion);
        assert_eq!(kind_at(AT_INSERTION_S, &r), CollisionKind::EgoIntoLeader);
        assert_eq!(Relation::kind(0.5, None), CollisionKind::AtInsertion);
        assert_eq!(Relation::kind(AT_INSERTION_S, None), CollisionKind::Unknown);
    }

    #[test]
    fn phases_by_departure_and_completed_lane_change() {
        use CollisionPhase::{After, Before, During};
        assert_eq!(phase(5.0, None, None), Before);
        // Departure seen at the contact's own step: the step before had not left yet.
        assert_eq!(phase(3.0, Some(3.0), None), Before);
        assert_eq!(phase(3.1, Some(3.0), None), During);
        assert_eq!(phase(5.9, Some(3.0), Some(6.0)), During);
        assert_eq!(phase(6.0, Some(3.0), Some(6.0)), After);
        assert_eq!(phase(2.0, None, Some(6.0)), Before);
    }

    /// The ego at 25 m/s in lane II, a leader 25.25 m ahead (centres) at 20 m/s: the
    /// bumper gap is 20.25 - 5 t, negative from t = 4.1, the step the judge sees it.
    #[test]
    fn the_loop_history_gives_kind_speeds_and_gap_samples() {
        let road = Road::paper();
        let start = VehicleState::new(0.0, 6.0, 0.0, 25.0);
        let mut tax = Taxonomy::new("ego", DIMS, &road, &start, 0.0, 0.1);
        let collision = Collision { time_s: 4.1, a: "ego".into(), b: "L".into(), x_m: None, source: CollisionSource::Sumo };
        for k in 0..=50 {
            let t = f64::from(k) * 0.1;
            if k == 41 {
                tax.collided(&collision);
                tax.collided(&Collision { a: "F".into(), b: "G".into(), ..collision.clone() });
            }
            tax.observe(
                t,
                &VehicleState::new(25.0 * t, 6.0, 0.0, 25.0),
                &[obs("F", 25.0 * t - 40.0, 6.0, 0.0, 25.0), obs("L", 25.25 + 20.0 * t, 6.0, 0.0, 20.0)],
            );
            assert!(tax.ring.len() <= 31 && tax.ring.capacity() < 64);
        }
        assert_eq!(tax.ring.len(), 31);
        let all = tax.finish(None);
        assert_eq!(all.len(), 1, "only the ego's collisions: {all:?}");
        let e = &all[0];
        assert_eq!(
            (e.kind, e.phase, e.other.as_str(), e.sumo_collider.as_deref()),
            (CollisionKind::EgoIntoLeader, CollisionPhase::Before, "L", Some("ego"))
        );
        let near = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-6);
        assert!(near(e.state_time_s, 4.0) && near(e.closing_speed_mps, 5.0) && near(e.gap_m, 0.25) && near(e.ttc_s, 0.05), "{e:?}");
        assert!(near(e.lateral_overlap_m, 2.0) && near(e.lateral_closing_speed_mps, 0.0));
        // Samples at 4.1 - 3.0, ..., 4.1 - 0.5: gaps 14.75, 12.25, ..., 2.25, TTC gap / 5.
        let dts: Vec<f64> = e.history.iter().map(|s| s.dt_s).collect();
        assert_eq!(dts, [-3.0, -2.5, -2.0, -1.5, -1.0, -0.5]);
        for (s, gap) in e.history.iter().zip([14.75, 12.25, 9.75, 7.25, 4.75, 2.25]) {
            assert!(near(Some(s.gap_m), gap) && near(s.ttc_s, gap / 5.0), "{s:?}");
        }
    }

    /// The ego drifting left at 0.1 m per step from t = 1 s into a car alongside in lane
    /// III: it leaves its lane centre by more than 0.5 m at t = 1.6 s, and its extent
    /// across (2.5 sin 0.05 + cos 0.05 = 1.124 m) meets the other's at y > 7.876 m.
    #[test]
    fn a_drift_into_a_car_alongside_is_a_side_contact_during_then_after() {
        let road = Road::paper();
        let start = VehicleState::new(0.0, 6.0, 0.0, 20.0);
        let mut tax = Taxonomy::new("ego", DIMS, &road, &start, 0.0, 0.1);
        for k in 0..=30 {
            let t = f64::from(k) * 0.1;
            let y = 6.0 + 0.1 * f64::from((k - 10).max(0));
            if k == 29 {
                tax.collided(&Collision { time_s: t, a: "S".into(), b: "ego".into(), x_m: None, source: CollisionSource::Geometry });
            }
            tax.observe(t, &VehicleState::new(20.0 * t, y, if k >= 10 { 0.05 } else { 0.0 }, 20.0), &[obs("S", 20.0 * t, 10.0, 0.0, 20.0)]);
        }
        assert!(tax.departed_at_s.is_some_and(|t| close(t, 1.6)), "{:?}", tax.departed_at_s);
        let lc = |time_s: f64| LaneChange { time_s, x_m: 0.0, distance_m: 0.0 };
        let e = &tax.clone().finish(None)[0];
        assert_eq!(
            (e.kind, e.phase, e.other.as_str(), e.sumo_collider.as_deref()),
            (CollisionKind::SideContact, CollisionPhase::During, "S", None)
        );
        assert!(e.lateral_overlap_m.is_some_and(|m| m < 0.0 && m > -0.1), "{e:?}");
        assert!(e.lateral_closing_speed_mps.is_some_and(|v| close(v, 20.0 * 0.05f64.sin())));
        assert_eq!(tax.clone().finish(Some(&lc(2.9)))[0].phase, CollisionPhase::After);
        assert_eq!(tax.finish(Some(&lc(3.0)))[0].phase, CollisionPhase::During);
    }

    #[test]
    fn early_contacts_are_at_insertion_and_unseen_others_unknown() {
        let road = Road::paper();
        let start = VehicleState::new(0.0, 6.0, 0.0, 20.0);
        let mut tax = Taxonomy::new("ego", DIMS, &road, &start, 100.0, 0.5);
        let c =
            |t: f64, other: &str| Collision { time_s: t, a: "ego".into(), b: other.into(), x_m: None, source: CollisionSource::Geometry };
        tax.observe(100.0, &start, &[obs("A", 4.0, 6.0, 0.0, 20.0)]);
        tax.collided(&c(100.5, "A"));
        tax.observe(100.5, &start, &[obs("A", 4.0, 6.0, 0.0, 20.0)]);
        tax.collided(&c(103.0, "B"));
        tax.observe(103.0, &start, &[]);
        // First seen in the contact's own step (just inserted, 3 m ahead): from that step.
        tax.collided(&c(103.5, "C"));
        tax.observe(103.5, &start, &[obs("C", 3.0, 6.0, 0.0, 15.0)]);
        let all = tax.finish(None);
        assert_eq!(
            all.iter().map(|e| e.kind).collect::<Vec<_>>(),
            [CollisionKind::AtInsertion, CollisionKind::Unknown, CollisionKind::EgoIntoLeader]
        );
        assert!(all[1].closing_speed_mps.is_none() && all[1].state_time_s.is_none() && all[1].history.is_empty());
        assert_eq!((all[2].state_time_s, all[2].closing_speed_mps, all[2].gap_m), (Some(103.5), Some(5.0), Some(-2.0)));
    }
}
