//! Driver-level estimation (paper eq. 10, DESIGN section 6): per neighbour, the
//! probability `P0` that it drives like a level-0 (aggressive) driver.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::config::{ActionDistance, BeliefConfig};
use crate::model::{Action, ActionSet};

/// A driver level of the level-k hierarchy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Level {
    /// Treats others as frozen obstacles: aggressive.
    Level0,
    /// Expects others to be level-0: cautious.
    Level1,
}

/// The belief over one neighbour's level: `P0 + P1 = 1`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Belief {
    /// Probability of level-0.
    pub p0: f64,
}

impl Default for Belief {
    /// A newcomer is taken for level-0: the cautious assumption (`P0 = 1`).
    fn default() -> Self {
        Self { p0: 1.0 }
    }
}

impl Belief {
    /// Probability of level-1.
    #[must_use]
    pub fn p1(&self) -> f64 {
        1.0 - self.p0
    }

    /// The belief after adding `delta_p` to `winner` and renormalising.
    #[must_use]
    pub fn reinforced(&self, winner: Level, delta_p: f64) -> Self {
        let (mut p0, mut p1) = (self.p0, self.p1());
        match winner {
            Level::Level0 => p0 += delta_p,
            Level::Level1 => p1 += delta_p,
        }
        Self { p0: p0 / (p0 + p1) }
    }
}

/// Distance between two actions under the chosen measure.
#[must_use]
pub fn action_distance(a: &Action, b: &Action, measure: ActionDistance, set: &ActionSet) -> f64 {
    let (da, ds) = ((a.accel - b.accel).abs(), (a.steer - b.steer).abs());
    match measure {
        ActionDistance::Raw => da + ds,
        ActionDistance::Normalised => {
            let accel_range = set.max_accel() + set.max_decel();
            let steer_range = 2.0 * set.max_steer();
            da / accel_range.max(f64::MIN_POSITIVE) + ds / steer_range.max(f64::MIN_POSITIVE)
        }
    }
}

/// The level whose predicted action is nearer to the observed one; `None` when the
/// two predictions are equal or equally near (nothing to learn).
#[must_use]
pub fn nearer_level(observed: &Action, pred0: &Action, pred1: &Action, cfg: &BeliefConfig, set: &ActionSet) -> Option<Level> {
    if pred0 == pred1 {
        return None;
    }
    let d0 = action_distance(observed, pred0, cfg.distance, set);
    let d1 = action_distance(observed, pred1, cfg.distance, set);
    match d0.partial_cmp(&d1)? {
        std::cmp::Ordering::Less => Some(Level::Level0),
        std::cmp::Ordering::Greater => Some(Level::Level1),
        std::cmp::Ordering::Equal => None,
    }
}

/// The first actions a neighbour was predicted to take at each level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictedFirst {
    /// Level-0 first action.
    pub level0: Action,
    /// Level-1 first action.
    pub level1: Action,
}

/// One neighbour's entry in the tracker.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    belief: Belief,
    predicted: Option<PredictedFirst>,
    updates: u32,
}

/// Beliefs over every neighbour in sensor range, keyed by vehicle id.
#[derive(Debug, Clone, Default)]
pub struct BeliefTracker {
    entries: BTreeMap<String, Entry>,
}

/// What one update did to a neighbour's belief.
#[derive(Debug, Clone, PartialEq)]
pub struct BeliefUpdate {
    /// The neighbour.
    pub id: String,
    /// The level that won, if any.
    pub winner: Option<Level>,
    /// `P0` after the update.
    pub p0: f64,
}

impl BeliefTracker {
    /// An empty tracker.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// The belief over a neighbour (a newcomer's is `P0 = 1`).
    #[must_use]
    pub fn belief(&self, id: &str) -> Belief {
        self.entries.get(id).map(|e| e.belief).unwrap_or_default()
    }

    /// How many times a neighbour's belief changed.
    #[must_use]
    pub fn updates(&self, id: &str) -> u32 {
        self.entries.get(id).map_or(0, |e| e.updates)
    }

    /// Keep only the neighbours in `present` (the others left sensor range and are
    /// forgotten) and start newcomers at `P0 = 1`.
    pub fn retain_present<'a>(&mut self, present: impl IntoIterator<Item = &'a str>) {
        let mut kept = BTreeMap::new();
        for id in present {
            let entry = self.entries.remove(id).unwrap_or(Entry { belief: Belief::default(), predicted: None, updates: 0 });
            kept.insert(id.to_string(), entry);
        }
        self.entries = kept;
    }

    /// Update a neighbour's belief from the action it was observed to take, against
    /// the first actions predicted for it at the previous decision.
    pub fn observe(&mut self, id: &str, observed: &Action, cfg: &BeliefConfig, set: &ActionSet) -> BeliefUpdate {
        let entry = self.entries.entry(id.to_string()).or_insert(Entry { belief: Belief::default(), predicted: None, updates: 0 });
        let winner = entry.predicted.and_then(|p| nearer_level(observed, &p.level0, &p.level1, cfg, set));
        if let Some(level) = winner {
            entry.belief = entry.belief.reinforced(level, cfg.delta_p);
            entry.updates += 1;
        }
        BeliefUpdate { id: id.to_string(), winner, p0: entry.belief.p0 }
    }

    /// Record the first actions predicted for a neighbour now, for the next update.
    pub fn predict(&mut self, id: &str, predicted: PredictedFirst) {
        let entry = self.entries.entry(id.to_string()).or_insert(Entry { belief: Belief::default(), predicted: None, updates: 0 });
        entry.predicted = Some(predicted);
    }

    /// The ids tracked, in order.
    pub fn ids(&self) -> impl Iterator<Item = &str> {
        self.entries.keys().map(String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ActionSetConfig;
    use proptest::prelude::*;

    #[test]
    fn the_worked_example_of_the_design() {
        let mut b = Belief::default();
        let mut seen = Vec::new();
        for _ in 0..3 {
            b = b.reinforced(Level::Level1, 0.5);
            seen.push(b.p0);
        }
        for (got, want) in seen.iter().zip([2.0 / 3.0, 4.0 / 9.0, 8.0 / 27.0]) {
            assert!((got - want).abs() < 1e-15, "{seen:?}");
        }
    }

    #[test]
    fn tracker_updates_only_when_predictions_differ() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let cfg = BeliefConfig::default();
        let mut t = BeliefTracker::new();
        t.retain_present(["4"]);
        let (keep, brake) = (Action::new(0.0, 0.0), Action::new(-2.5, 0.0));
        // No prediction yet: nothing to compare.
        assert_eq!(t.observe("4", &brake, &cfg, &set).winner, None);
        // Same prediction at both levels: no update.
        t.predict("4", PredictedFirst { level0: keep, level1: keep });
        assert_eq!(t.observe("4", &brake, &cfg, &set).winner, None);
        assert_eq!(t.belief("4").p0, 1.0);
        // Level-1 predicted braking, and it braked (nearly).
        t.predict("4", PredictedFirst { level0: keep, level1: brake });
        let u = t.observe("4", &Action::new(-2.3, 0.0), &cfg, &set);
        assert_eq!(u.winner, Some(Level::Level1));
        assert!((u.p0 - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!(t.updates("4"), 1);
        // Leaving sensor range forgets; coming back starts over at P0 = 1.
        t.retain_present(["1"]);
        assert_eq!(t.ids().collect::<Vec<_>>(), vec!["1"]);
        t.retain_present(["1", "4"]);
        assert_eq!(t.belief("4").p0, 1.0);
        assert_eq!(t.updates("4"), 0);
    }

    #[test]
    fn normalised_distance_lets_steering_count() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let cfg = BeliefConfig::default();
        // Observed: slight braking. Level-0 predicted accelerating, level-1 maintaining.
        let obs = Action::new(-0.5, 0.0);
        let l1 = Action::new(0.0, 0.0);
        assert_eq!(nearer_level(&obs, &Action::new(2.0, 0.0), &l1, &cfg, &set), Some(Level::Level1));
        // Observed: a full left turn at slight acceleration. Level-0 predicted turning left
        // and accelerating. Raw distance: 1.7 to level-0 against 0.3 + 0.017 to level-1...
        let obs = Action::new(0.3, set.max_steer());
        let l0 = Action::new(2.0, set.max_steer());
        let raw = BeliefConfig { distance: ActionDistance::Raw, ..cfg.clone() };
        assert_eq!(nearer_level(&obs, &l0, &l1, &raw, &set), Some(Level::Level1));
        // ...normalised: 1.7/9 = 0.19 against 0.3/9 + 0.5 = 0.53: the steering decides.
        assert_eq!(nearer_level(&obs, &l0, &l1, &cfg, &set), Some(Level::Level0));
    }

    proptest! {
        #[test]
        fn belief_stays_a_distribution(wins in prop::collection::vec(any::<bool>(), 0..200), dp in 0.01..5.0f64) {
            let mut b = Belief::default();
            for w in wins {
                b = b.reinforced(if w { Level::Level0 } else { Level::Level1 }, dp);
                prop_assert!(b.p0.is_finite() && (0.0..=1.0).contains(&b.p0));
                prop_assert!((b.p0 + b.p1() - 1.0).abs() < 1e-12);
            }
        }
    }
}
