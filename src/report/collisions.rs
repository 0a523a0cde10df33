//! The collision taxonomy of a group of runs: the ego's collisions by the simulator's
//! judge counted per kind and per phase, with the median closing speed of each kind.
//!
//! Counted are collisions, not runs: every ego collision of a completed run by the judge
//! of its backend (SUMO's list in `sumo`, the rectangle overlap in `kinematic`), first
//! occurrence per pair, so a run that touched two vehicles counts twice. The geometric
//! check beside SUMO's list is left out, not to count one contact twice.

use serde::Serialize;

use super::stats::Spread;
use crate::cosim::{CollisionKind, CollisionPhase, EgoCollision};
use crate::experiment::{RunRecord, RunStatus};
use crate::sim::CollisionSource;

/// The ego collisions of a completed run by its backend's judge, in the order recorded
/// (none for the other runs).
pub(crate) fn judged(r: &RunRecord) -> impl Iterator<Item = &EgoCollision> {
    let judge = if r.backend == "sumo" { CollisionSource::Sumo } else { CollisionSource::Geometry };
    let completed = r.status == RunStatus::Completed;
    r.outcome.iter().filter(move |_| completed).flat_map(|o| &o.ego_collisions).filter(move |e| e.source == judge)
}

/// The run's first ego collision by its judge.
pub(crate) fn first(r: &RunRecord) -> Option<&EgoCollision> {
    judged(r).min_by(|a, b| a.time_s.total_cmp(&b.time_s))
}

/// The collisions of one kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KindCount {
    /// The kind.
    pub kind: CollisionKind,
    /// Collisions of this kind.
    pub count: usize,
    /// Of them, before, during and after the lane change.
    pub before: usize,
    /// During.
    pub during: usize,
    /// After.
    pub after: usize,
    /// Median closing speed along the road at the last step before contact (m/s).
    pub median_closing_speed_mps: Option<f64>,
    /// Median closing speed across the road then (m/s).
    pub median_lateral_closing_speed_mps: Option<f64>,
}

/// The collisions of one phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PhaseCount {
    /// The phase.
    pub phase: CollisionPhase,
    /// Collisions in it.
    pub count: usize,
}

/// The ego collisions of a group by kind and phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollisionCounts {
    /// Ego collisions by the judge, over the group's completed runs.
    pub collisions: usize,
    /// Every kind, in [`CollisionKind::ALL`] order (zeros included).
    pub by_kind: Vec<KindCount>,
    /// Every phase, in [`CollisionPhase::ALL`] order.
    pub by_phase: Vec<PhaseCount>,
}

impl CollisionCounts {
    /// The counts of some runs.
    #[must_use]
    pub fn of<'a>(runs: impl IntoIterator<Item = &'a RunRecord>) -> Self {
        let all: Vec<&EgoCollision> = runs.into_iter().flat_map(judged).collect();
        let in_phase = |of: &[&EgoCollision], p: CollisionPhase| of.iter().filter(|e| e.phase == p).count();
        let median = |of: &[&EgoCollision], speed: fn(&EgoCollision) -> Option<f64>| {
            Spread::of(of.iter().filter_map(|e| speed(e))).map(|s| s.median)
        };
        let by_kind = CollisionKind::ALL
            .iter()
            .map(|&kind| {
                let of: Vec<&EgoCollision> = all.iter().copied().filter(|e| e.kind == kind).collect();
                KindCount {
                    kind,
                    count: of.len(),
                    before: in_phase(&of, CollisionPhase::Before),
                    during: in_phase(&of, CollisionPhase::During),
                    after: in_phase(&of, CollisionPhase::After),
                    median_closing_speed_mps: median(&of, |e| e.closing_speed_mps),
                    median_lateral_closing_speed_mps: median(&of, |e| e.lateral_closing_speed_mps),
                }
            })
            .collect();
        let by_phase = CollisionPhase::ALL.iter().map(|&phase| PhaseCount { phase, count: in_phase(&all, phase) }).collect();
        Self { collisions: all.len(), by_kind, by_phase }
    }

    /// The count of one kind.
    #[must_use]
    pub fn kind(&self, kind: CollisionKind) -> &KindCount {
        self.by_kind.iter().find(|k| k.kind == kind).expect("every kind is counted")
    }

    /// The count of one phase.
    #[must_use]
    pub fn phase(&self, phase: CollisionPhase) -> usize {
        self.by_phase.iter().find(|p| p.phase == phase).map_or(0, |p| p.count)
    }

    /// The median closing speed that tells the kind apart: across the road for a side
    /// contact, along it for the others (m/s).
    #[must_use]
    pub fn telling_median(&self, kind: CollisionKind) -> Option<f64> {
        let k = self.kind(kind);
        match kind {
            CollisionKind::SideContact => k.median_lateral_closing_speed_mps,
            _ => k.median_closing_speed_mps,
        }
    }
}
