//! The decision tree: every action sequence of the horizon, visited depth first.
//!
//! A node's state and stage reward depend only on its prefix, so each is computed
//! once per node (`9 + 81 + ...` evaluations instead of `N 9^N`). Sequences are
//! visited in lexicographic action order, which makes "first sequence wins ties"
//! the natural tie-break.

use super::safety::SafeGaps;
use crate::config::{CoreConfig, MAX_HORIZON, NeighbourGaps};
use crate::geometry::{Aabb, Vec2};
use crate::model::{ActionKind, ActionSet, SpeedLimits, VehicleDims, VehicleState, step};

/// An action sequence over the horizon, as indices into [`ActionKind::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sequence {
    actions: [u8; MAX_HORIZON],
    len: u8,
}

impl Sequence {
    /// The sequence of the given kinds (at most [`MAX_HORIZON`]).
    #[must_use]
    pub fn from_kinds(kinds: &[ActionKind]) -> Self {
        assert!(kinds.len() <= MAX_HORIZON, "sequence longer than MAX_HORIZON");
        let mut actions = [0; MAX_HORIZON];
        for (slot, k) in actions.iter_mut().zip(kinds) {
            *slot = k.index() as u8;
        }
        Self { actions, len: kinds.len() as u8 }
    }

    /// Number of actions.
    #[must_use]
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// True for the empty sequence.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The action at a step.
    #[must_use]
    pub fn kind(&self, step: usize) -> ActionKind {
        ActionKind::ALL[usize::from(self.actions[step])]
    }

    /// The first action.
    #[must_use]
    pub fn first(&self) -> ActionKind {
        self.kind(0)
    }

    /// The actions as kinds.
    #[must_use]
    pub fn kinds(&self) -> Vec<ActionKind> {
        (0..self.len()).map(|j| self.kind(j)).collect()
    }
}

/// The rules ahead of `core.safety` that the neighbours' level-0 and level-1 plans keep
/// (`prediction.safe_distance_ahead`; never a cut-in rule, none when they cannot brake).
fn neighbour_rules(cfg: &CoreConfig) -> (Option<SafeGaps>, Option<SafeGaps>) {
    let brake = cfg.action_set().max_decel();
    let rule = (brake > 0.0).then(|| SafeGaps { cut_in: None, cut_in_hard: None, ..cfg.safety.both_rules(brake) });
    match cfg.prediction.safe_distance_ahead {
        NeighbourGaps::None => (None, None),
        NeighbourGaps::Level1 => (None, rule),
        NeighbourGaps::Both => (rule, rule),
    }
}

/// Predicted states after each step of a sequence (`states[j]` at `t + j + 1`).
pub type Trajectory = Vec<VehicleState>;

/// The prediction model: action set, speed limits, step, horizon and discount.
#[derive(Debug, Clone, Copy)]
pub struct Model {
    /// The nine actions.
    pub actions: ActionSet,
    /// Speed limits.
    pub limits: SpeedLimits,
    /// Prediction step (s), the decision period.
    pub dt: f64,
    /// Number of steps `N`.
    pub horizon: usize,
    /// Discount `lambda`.
    pub discount: f64,
    /// What a level-0 driver takes the others to do.
    pub level0_others: crate::config::Level0Others,
    /// The safe-distance rule a neighbour's level-0 plan keeps, if any.
    pub level0_gaps: Option<SafeGaps>,
    /// The safe-distance rule a neighbour's level-1 plan keeps, if any.
    pub level1_gaps: Option<SafeGaps>,
}

impl Model {
    /// The model of a validated configuration.
    #[must_use]
    pub fn new(cfg: &CoreConfig) -> Self {
        let (level0_gaps, level1_gaps) = neighbour_rules(cfg);
        Self {
            actions: cfg.action_set(),
            limits: cfg.limits(),
            dt: cfg.timing.decision_period_s,
            horizon: cfg.timing.horizon,
            discount: cfg.timing.discount,
            level0_others: cfg.prediction.level0_others,
            level0_gaps,
            level1_gaps,
        }
    }

    /// The model on `road`: straightening braking aims for its lanes' centres and growing
    /// steering knows its through lanes ([`ActionSet::on_road`]).
    #[must_use]
    pub fn on_road(&self, road: &crate::geometry::Road) -> Self {
        Self { actions: self.actions.on_road(road), ..*self }
    }

    /// The fastest the vehicle can be over the horizon, starting at `v` (m/s).
    #[must_use]
    pub fn top_speed(&self, v: f64) -> f64 {
        self.limits.v_max.max(v) + self.actions.max_accel() * self.dt * self.horizon as f64
    }

    /// Number of sequences, `9^N`.
    #[must_use]
    pub fn sequence_count(&self) -> usize {
        9usize.pow(self.horizon as u32)
    }

    /// The states a sequence leads to.
    #[must_use]
    pub fn rollout(&self, start: &VehicleState, dims: &VehicleDims, seq: &Sequence) -> Trajectory {
        let mut s = *start;
        (0..seq.len())
            .map(|j| {
                s = step(&s, self.actions.at(seq.kind(j), &s, dims, self.dt), dims, &self.limits, self.dt);
                s
            })
            .collect()
    }

    /// Axis-aligned boxes containing the vehicle's centre at each step under every
    /// sequence (interval bounds on speed, heading and displacement), for culling
    /// obstacles that no sequence can reach.
    #[must_use]
    pub fn reach(&self, start: &VehicleState, dims: &VehicleDims) -> Vec<Aabb> {
        let beta_max = crate::model::slip_angle(dims, self.actions.max_steer()).abs();
        let (up, down) = (self.actions.max_accel() * self.dt, self.actions.max_decel() * self.dt);
        let (mut v_lo, mut v_hi) = (start.v, start.v);
        let (mut psi_lo, mut psi_hi) = (start.psi, start.psi);
        let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (start.x, start.x, start.y, start.y);
        let mut out = Vec::with_capacity(self.horizon);
        for _ in 0..self.horizon {
            let (cos_lo, cos_hi) = cos_range(psi_lo - beta_max, psi_hi + beta_max);
            let (sin_lo, sin_hi) =
                cos_range(psi_lo - beta_max - std::f64::consts::FRAC_PI_2, psi_hi + beta_max - std::f64::consts::FRAC_PI_2);
            let dx = product_range((v_lo, v_hi), (cos_lo, cos_hi));
            let dy = product_range((v_lo, v_hi), (sin_lo, sin_hi));
            x_lo += dx.0 * self.dt;
            x_hi += dx.1 * self.dt;
            y_lo += dy.0 * self.dt;
            y_hi += dy.1 * self.dt;
            let turn = v_hi / dims.l_r * beta_max.sin() * self.dt;
            psi_lo -= turn;
            psi_hi += turn;
            v_lo = self.limits.clamp(v_lo, v_lo - down);
            v_hi = self.limits.clamp(v_hi, v_hi + up);
            // Pad by a millimetre for rounding in the model's own arithmetic.
            let pad = 1e-3;
            out.push(Aabb {
                centre: Vec2::new(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi)),
                half: Vec2::new(0.5 * (x_hi - x_lo) + pad, 0.5 * (y_hi - y_lo) + pad),
            });
        }
        out
    }
}

/// Range of `cos` over the interval `[lo, hi]`.
fn cos_range(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo >= std::f64::consts::TAU {
        return (-1.0, 1.0);
    }
    let (a, b) = (lo.cos(), hi.cos());
    let (mut min, mut max) = (a.min(b), a.max(b));
    // Extremes at multiples of pi inside the interval.
    let pi = std::f64::consts::PI;
    let mut k = (lo / pi).ceil();
    while k * pi <= hi {
        if (k as i64).rem_euclid(2) == 0 {
            max = 1.0;
        } else {
            min = -1.0;
        }
        k += 1.0;
    }
    (min, max)
}

/// Range of `a * b` for `a`, `b` in the two intervals.
fn product_range(a: (f64, f64), b: (f64, f64)) -> (f64, f64) {
    let p = [a.0 * b.0, a.0 * b.1, a.1 * b.0, a.1 * b.1];
    (p.iter().copied().fold(f64::INFINITY, f64::min), p.iter().copied().fold(f64::NEG_INFINITY, f64::max))
}

/// A value summed along a sequence with discount.
pub trait Accumulate: Copy {
    /// The value of an empty prefix.
    fn zero() -> Self;
    /// `self + k * stage`.
    #[must_use]
    fn add_scaled(self, stage: Self, k: f64) -> Self;
}

impl Accumulate for f64 {
    fn zero() -> Self {
        0.0
    }
    fn add_scaled(self, stage: Self, k: f64) -> Self {
        self + k * stage
    }
}

/// Visit every sequence depth first in action order: `stage(j, state)` gives the
/// stage value of the state reached after step `j`, and `leaf(seq, total)` receives
/// every complete sequence with its discounted sum.
pub fn visit<V: Accumulate>(
    model: &Model,
    dims: &VehicleDims,
    root: &VehicleState,
    stage: &mut impl FnMut(usize, &VehicleState) -> V,
    leaf: &mut impl FnMut(&Sequence, V),
) {
    let mut seq = Sequence { actions: [0; MAX_HORIZON], len: model.horizon as u8 };
    descend(model, dims, root, 0, V::zero(), 1.0, &mut seq, stage, leaf);
}

#[allow(clippy::too_many_arguments)]
fn descend<V: Accumulate>(
    model: &Model,
    dims: &VehicleDims,
    state: &VehicleState,
    depth: usize,
    acc: V,
    weight: f64,
    seq: &mut Sequence,
    stage: &mut impl FnMut(usize, &VehicleState) -> V,
    leaf: &mut impl FnMut(&Sequence, V),
) {
    for (index, kind) in ActionKind::ALL.into_iter().enumerate() {
        let next = step(state, model.actions.at(kind, state, dims, model.dt), dims, &model.limits, model.dt);
        let total = acc.add_scaled(stage(depth, &next), weight);
        seq.actions[depth] = index as u8;
        if depth + 1 == model.horizon {
            leaf(seq, total);
        } else {
            descend(model, dims, &next, depth + 1, total, weight * model.discount, seq, stage, leaf);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn model(horizon: usize) -> Model {
        let mut cfg = CoreConfig::default();
        cfg.timing.horizon = horizon;
        Model::new(&cfg)
    }

    #[test]
    fn visits_every_sequence_once_in_order_with_discount() {
        let m = model(2);
        let dims = VehicleDims::paper();
        let start = VehicleState::new(0.0, 6.0, 0.0, 20.0);
        let mut seen = Vec::new();
        // Stage value = the step index + 1: total = 1 + 0.8 * 2.
        visit(&m, &dims, &start, &mut |j, _| (j + 1) as f64, &mut |seq, v| seen.push((seq.kinds(), v)));
        assert_eq!(seen.len(), 81);
        assert_eq!(seen[0].0, vec![ActionKind::Maintain, ActionKind::Maintain]);
        assert_eq!(seen[1].0, vec![ActionKind::Maintain, ActionKind::SlightLeft]);
        assert_eq!(seen[80].0, vec![ActionKind::RightAccelerate, ActionKind::RightAccelerate]);
        assert!(seen.iter().all(|(_, v)| (v - 2.6).abs() < 1e-12));
    }

    #[test]
    fn cos_range_covers_extremes() {
        assert_eq!(cos_range(-0.1, 0.1).1, 1.0);
        let (lo, hi) = cos_range(3.0, 3.3);
        assert_eq!(lo, -1.0);
        assert!((hi - 3.3f64.cos()).abs() < 1e-15);
    }

    proptest! {
        /// Every rollout of every sequence stays inside the reach boxes.
        #[test]
        fn reach_contains_every_rollout(v in 0.0..40.0f64, psi in -0.6..0.6f64, seed in 0usize..6561) {
            let m = model(4);
            let dims = VehicleDims::paper();
            let start = VehicleState::new(10.0, 5.0, psi, v);
            let boxes = m.reach(&start, &dims);
            let kinds: Vec<ActionKind> = (0..4).map(|j| ActionKind::ALL[(seed / 9usize.pow(j)) % 9]).collect();
            let traj = m.rollout(&start, &dims, &Sequence::from_kinds(&kinds));
            for (s, b) in traj.iter().zip(&boxes) {
                prop_assert!((s.x - b.centre.x).abs() <= b.half.x && (s.y - b.centre.y).abs() <= b.half.y,
                    "state {:?} outside {:?}", s, b);
            }
        }
    }
}
