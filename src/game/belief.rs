//! Driver-level estimation (paper eq. 10, DESIGN section 6): per neighbour, the
//! probability `P0` that it drives like a level-0 (aggressive) driver, updated by the
//! paper's rule or by one of the options of [`UpdateRule`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::config::{ActionDistance, BeliefConfig, UpdateRule};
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

    /// The belief after Bayes' rule with the likelihoods of the distances `d0`, `d1` to the
    /// two predictions: half-normal of width `cfg.noise`, mixed with a uniform density 1 of
    /// weight `cfg.outlier` (0: the Gaussian alone); `P0` kept in `[p_min, 1 - p_min]`.
    #[must_use]
    pub fn bayes(&self, d0: f64, d1: f64, cfg: &BeliefConfig) -> Self {
        let (noise, outlier, p_min) = (cfg.noise, cfg.outlier, cfg.p_min);
        let p = self.p0.clamp(p_min, 1.0 - p_min);
        let log_ratio = if outlier == 0.0 {
            (d1 * d1 - d0 * d0) / (2.0 * noise * noise)
        } else {
            let peak = (1.0 - outlier) * 2.0 / (noise * (2.0 * std::f64::consts::PI).sqrt());
            let likelihood = |d: f64| peak * (-d * d / (2.0 * noise * noise)).exp() + outlier;
            (likelihood(d0) / likelihood(d1)).ln()
        };
        let logit = (p / (1.0 - p)).ln() + log_ratio;
        Self { p0: (1.0 / (1.0 + (-logit).exp())).clamp(p_min, 1.0 - p_min) }
    }
}

/// Distance between two actions under the chosen measure.
#[must_use]
pub fn action_distance(a: &Action, b: &Action, measure: ActionDistance, set: &ActionSet) -> f64 {
    let (da, ds) = ((a.accel - b.accel).abs(), (a.steer - b.steer).abs());
    match measure {
        ActionDistance::Raw => da + ds,
        ActionDistance::Normalised | ActionDistance::Longitudinal => {
            let accel_range = set.max_accel() + set.max_decel();
            let steer_range = 2.0 * set.max_steer();
            let lateral = if measure == ActionDistance::Longitudinal { 0.0 } else { ds / steer_range.max(f64::MIN_POSITIVE) };
            da / accel_range.max(f64::MIN_POSITIVE) + lateral
        }
    }
}

/// One comparison of an observed action with the two predictions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Distance from the observed action to the level-0 prediction.
    pub d0: f64,
    /// Distance to the level-1 prediction.
    pub d1: f64,
    /// The level it counts for; `None` when it counts for neither (equal or equally near
    /// predictions, or predictions within the dead band).
    pub winner: Option<Level>,
}

/// Compare an observed action with the two predictions under `cfg`.
#[must_use]
pub fn compare(observed: &Action, predicted: &PredictedFirst, cfg: &BeliefConfig, set: &ActionSet) -> Comparison {
    let d0 = action_distance(observed, &predicted.level0, cfg.distance, set);
    let d1 = action_distance(observed, &predicted.level1, cfg.distance, set);
    let apart = action_distance(&predicted.level0, &predicted.level1, cfg.distance, set);
    let banned = apart == 0.0 || (cfg.dead_band && apart < cfg.noise);
    let winner = if banned { None } else { nearer_level(observed, &predicted.level0, &predicted.level1, cfg, set) };
    Comparison { d0, d1, winner }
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
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PredictedFirst {
    /// Level-0 first action.
    pub level0: Action,
    /// Level-1 first action.
    pub level1: Action,
}

/// One neighbour's entry in the tracker.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Entry {
    belief: Belief,
    predicted: Option<PredictedFirst>,
    updates: u32,
    level0_wins: u32,
}

impl Entry {
    /// The belief after a comparison that `winner` won.
    fn updated(&self, winner: Level, c: &Comparison, cfg: &BeliefConfig) -> Belief {
        match cfg.update {
            UpdateRule::Paper => self.belief.reinforced(winner, cfg.delta_p),
            UpdateRule::Likelihood => self.belief.bayes(c.d0, c.d1, cfg),
            UpdateRule::Share => {
                let wins = self.level0_wins + u32::from(winner == Level::Level0);
                Belief { p0: f64::from(1 + wins) / f64::from(2 + self.updates) }
            }
        }
    }
}

/// Beliefs over every neighbour in sensor range, keyed by vehicle id.
#[derive(Debug, Clone, Default)]
pub struct BeliefTracker {
    entries: BTreeMap<String, Entry>,
    prior: Belief,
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
    /// The predictions compared against and what the comparison found (`None`: no
    /// prediction yet).
    pub compared: Option<(PredictedFirst, Comparison)>,
}

impl BeliefTracker {
    /// An empty tracker whose newcomers start at the paper's `P0 = 1`.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty tracker whose newcomers start at `prior`.
    #[must_use]
    pub fn with_prior(prior: Belief) -> Self {
        Self { entries: BTreeMap::new(), prior }
    }

    /// The belief over a neighbour (a newcomer's is the prior).
    #[must_use]
    pub fn belief(&self, id: &str) -> Belief {
        self.entries.get(id).map_or(self.prior, |e| e.belief)
    }

    fn newcomer(prior: Belief) -> Entry {
        Entry { belief: prior, ..Entry::default() }
    }

    /// How many times a neighbour's belief changed.
    #[must_use]
    pub fn updates(&self, id: &str) -> u32 {
        self.entries.get(id).map_or(0, |e| e.updates)
    }

    /// Keep only the neighbours in `present` (the others left sensor range and are
    /// forgotten) and start newcomers at the prior.
    pub fn retain_present<'a>(&mut self, present: impl IntoIterator<Item = &'a str>) {
        let mut kept = BTreeMap::new();
        for id in present {
            let entry = self.entries.remove(id).unwrap_or_else(|| Self::newcomer(self.prior));
            kept.insert(id.to_string(), entry);
        }
        self.entries = kept;
    }

    /// Update a neighbour's belief from the action it was observed to take, against
    /// the first actions predicted for it at the previous decision.
    pub fn observe(&mut self, id: &str, observed: &Action, cfg: &BeliefConfig, set: &ActionSet) -> BeliefUpdate {
        let prior = self.prior;
        let entry = self.entries.entry(id.to_string()).or_insert_with(|| Self::newcomer(prior));
        let compared = entry.predicted.map(|p| (p, compare(observed, &p, cfg, set)));
        let winner = compared.and_then(|(_, c)| c.winner);
        if let (Some(level), Some((_, c))) = (winner, compared) {
            entry.belief = entry.updated(level, &c, cfg);
            entry.updates += 1;
            entry.level0_wins += u32::from(level == Level::Level0);
        }
        BeliefUpdate { id: id.to_string(), winner, p0: entry.belief.p0, compared }
    }

    /// Record the first actions predicted for a neighbour now, for the next update.
    pub fn predict(&mut self, id: &str, predicted: PredictedFirst) {
        let prior = self.prior;
        self.entries.entry(id.to_string()).or_insert_with(|| Self::newcomer(prior)).predicted = Some(predicted);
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

    /// The likelihood rule with this observation model.
    fn lik(noise: f64, outlier: f64, p_min: f64) -> BeliefConfig {
        BeliefConfig { update: UpdateRule::Likelihood, noise, outlier, p_min, ..BeliefConfig::default() }
    }

    /// `delta_p = 0` (the frozen-belief ablation): P0 stays at 0.5 whichever level wins,
    /// however often.
    #[test]
    fn a_zero_delta_p_keeps_the_belief_at_the_prior() {
        let mut b = Belief { p0: 0.5 };
        for winner in [Level::Level0, Level::Level0, Level::Level1, Level::Level0] {
            b = b.reinforced(winner, 0.0);
            assert_eq!(b.p0, 0.5);
        }
        // The paper's 0.5 for comparison: (0.5 + 0.5) / (0.5 + 0.5 + 0.5).
        assert!((Belief { p0: 0.5 }.reinforced(Level::Level0, 0.5).p0 - 2.0 / 3.0).abs() < 1e-12);
    }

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

    /// A newcomer starts at the configured prior, and the likelihood rule moves it by the
    /// log-likelihood ratio: level-0 predicted to keep its speed, level-1 to brake at 2.5
    /// m/s^2, observed -0.5 m/s^2; with accelerations over the 9 m/s^2 range (+4 to -5),
    /// d0 = 0.5 / 9 and d1 = 2 / 9, so with noise 0.2 the logit rises from 0 by
    /// (4 - 0.25) / 81 / (2 * 0.04) = 0.57870 and P0 = 1 / (1 + e^-0.57870) = 0.64077.
    #[test]
    fn a_prior_below_one_and_the_likelihood_rule_by_hand() {
        let set = ActionSet::new(&ActionSetConfig::default());
        assert_eq!((set.max_accel(), set.max_decel()), (4.0, 5.0));
        let cfg = BeliefConfig {
            update: UpdateRule::Likelihood,
            distance: ActionDistance::Longitudinal,
            noise: 0.2,
            p_min: 1e-6,
            prior_p0: 0.5,
            ..BeliefConfig::default()
        };
        let mut t = BeliefTracker::with_prior(Belief { p0: cfg.prior_p0 });
        assert_eq!(t.belief("new").p0, 0.5);
        t.retain_present(["4"]);
        assert_eq!(t.belief("4").p0, 0.5);
        let (keep, brake) = (Action::new(0.0, 0.0), Action::new(-2.5, 0.0));
        t.predict("4", PredictedFirst { level0: keep, level1: brake });
        let u = t.observe("4", &Action::new(-0.5, 0.0), &cfg, &set);
        assert_eq!(u.winner, Some(Level::Level0));
        assert!((u.p0 - 0.640_77).abs() < 1e-5, "{}", u.p0);
        // The same observation once more adds the same logit: 1 / (1 + e^-1.15741).
        t.predict("4", PredictedFirst { level0: keep, level1: brake });
        let u = t.observe("4", &Action::new(-0.5, 0.0), &cfg, &set);
        assert!((u.p0 - 0.760_86).abs() < 1e-5, "{}", u.p0);
        // The paper's rule from the same prior: one level-1 win gives 0.5 / 1.5.
        let paper = BeliefConfig { prior_p0: 0.5, ..BeliefConfig::default() };
        let mut t = BeliefTracker::with_prior(Belief { p0: paper.prior_p0 });
        t.predict("4", PredictedFirst { level0: keep, level1: brake });
        assert!((t.observe("4", &brake, &paper, &set).p0 - 1.0 / 3.0).abs() < 1e-15);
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

    fn predicted(l0: Action, l1: Action) -> PredictedFirst {
        PredictedFirst { level0: l0, level1: l1 }
    }

    #[test]
    fn longitudinal_distance_ignores_steering() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let lon = BeliefConfig { distance: ActionDistance::Longitudinal, ..BeliefConfig::default() };
        // Accel range 4 + 5 = 9: |1.0 - (-0.8)| / 9 = 0.2, whatever the steering.
        let d = action_distance(&Action::new(1.0, 0.05), &Action::new(-0.8, 0.0), lon.distance, &set);
        assert!((d - 0.2).abs() < 1e-15);
        // Predictions that differ only in steering count for neither level.
        let p = predicted(Action::new(0.0, 0.01), Action::new(0.0, 0.0));
        assert_eq!(compare(&Action::new(0.0, 0.0), &p, &lon, &set).winner, None);
        // The normalised measure picks level-1 there.
        assert_eq!(compare(&Action::new(0.0, 0.0), &p, &BeliefConfig::default(), &set).winner, Some(Level::Level1));
    }

    #[test]
    fn the_dead_band_skips_predictions_nearer_than_the_noise() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let cfg = BeliefConfig { dead_band: true, noise: 0.3, ..BeliefConfig::default() };
        // Maintain against decelerate (2.5 / 9 = 0.278 apart): inside a band of 0.3...
        let p = predicted(Action::new(0.0, 0.0), Action::new(-2.5, 0.0));
        let c = compare(&Action::new(-2.5, 0.0), &p, &cfg, &set);
        assert_eq!(c.winner, None);
        assert!((c.d0 - 2.5 / 9.0).abs() < 1e-15 && c.d1 == 0.0);
        // ...outside one of 0.25, and without the band.
        assert_eq!(compare(&Action::new(-2.5, 0.0), &p, &BeliefConfig { noise: 0.25, ..cfg.clone() }, &set).winner, Some(Level::Level1));
        assert_eq!(compare(&Action::new(-2.5, 0.0), &p, &BeliefConfig::default(), &set).winner, Some(Level::Level1));
    }

    #[test]
    fn bayes_by_hand() {
        // P0 = 0.5, d0 = 0.1, d1 = 0.3, noise 0.2: log-odds (0.09 - 0.01) / 0.08 = 1.
        let b = Belief { p0: 0.5 }.bayes(0.1, 0.3, &lik(0.2, 0.0, 0.01));
        assert!((b.p0 - 1.0 / (1.0 + (-1.0f64).exp())).abs() < 1e-12, "{b:?}");
        // A newcomer's P0 = 1 is first clamped to 0.99: log-odds ln 99 - 1.
        let b = Belief::default().bayes(0.3, 0.1, &lik(0.2, 0.0, 0.01));
        let want = 1.0 / (1.0 + (-(99f64.ln() - 1.0)).exp());
        assert!((b.p0 - want).abs() < 1e-12, "{b:?}");
        // Overwhelming evidence stops at p_min.
        assert_eq!(Belief { p0: 0.5 }.bayes(5.0, 0.0, &lik(0.1, 0.0, 0.01)).p0, 0.01);
    }

    /// With an outlier share, one comparison cannot decide a driver. Noise 0.13, outlier
    /// 0.03: the half-normal's peak is 0.97 * 2 / (0.13 sqrt(2 pi)) = 5.95345. Level-0
    /// predicted to keep its speed, level-1 to brake at 5 m/s^2, observed braking at 5: d0 =
    /// 5 / 9, d1 = 0; the Gaussian alone moves the log-odds by -(5/9)^2 / (2 * 0.13^2) =
    /// -9.131, the mixture by ln((5.95345 e^-9.131 + 0.03) / (5.95345 + 0.03)) = -5.2743,
    /// near its bound -ln(1 + 5.95345 / 0.03) = -5.2956. Weak evidence is hardly touched:
    /// observed -0.5 against keep / brake at 2.5 gives +1.3537 (Gaussian +1.3697).
    #[test]
    fn the_outlier_share_caps_what_one_comparison_can_do() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let cfg = BeliefConfig {
            update: UpdateRule::Likelihood,
            distance: ActionDistance::Longitudinal,
            noise: 0.13,
            outlier: 0.03,
            p_min: 1e-6,
            prior_p0: 0.5,
            ..BeliefConfig::default()
        };
        let logit = |p: f64| (p / (1.0 - p)).ln();
        let mut t = BeliefTracker::with_prior(Belief { p0: cfg.prior_p0 });
        t.predict("4", PredictedFirst { level0: Action::new(0.0, 0.0), level1: Action::new(-5.0, 0.0) });
        let u = t.observe("4", &Action::new(-5.0, 0.0), &cfg, &set);
        assert_eq!(u.winner, Some(Level::Level1));
        assert!((logit(u.p0) + 5.274_31).abs() < 1e-4, "{}", logit(u.p0));
        let gaussian = Belief { p0: 0.5 }.bayes(5.0 / 9.0, 0.0, &lik(0.13, 0.0, 1e-6));
        assert!((logit(gaussian.p0) + 9.131).abs() < 1e-3, "{gaussian:?}");
        let mut t = BeliefTracker::with_prior(Belief { p0: cfg.prior_p0 });
        t.predict("4", PredictedFirst { level0: Action::new(0.0, 0.0), level1: Action::new(-2.5, 0.0) });
        let u = t.observe("4", &Action::new(-0.5, 0.0), &cfg, &set);
        assert!((logit(u.p0) - 1.353_73).abs() < 1e-4, "{}", logit(u.p0));
    }

    #[test]
    fn the_likelihood_rule_moves_little_on_weak_evidence() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let cfg = BeliefConfig { update: UpdateRule::Likelihood, noise: 0.2, ..BeliefConfig::default() };
        let mut t = BeliefTracker::new();
        t.retain_present(["a"]);
        // Maintain against slight braking (0.5 / 9 apart), observed braking slightly: d0 = 0.0556,
        // d1 = 0, log-odds ln 99 - 0.0031 / 0.08: P0 from 0.99 to 0.9896 only.
        t.predict("a", predicted(Action::new(0.0, 0.0), Action::new(-0.5, 0.0)));
        let u = t.observe("a", &Action::new(-0.5, 0.0), &cfg, &set);
        assert_eq!(u.winner, Some(Level::Level1));
        let d0 = 0.5 / 9.0;
        let want = 1.0 / (1.0 + (-(99f64.ln() - d0 * d0 / 0.08)).exp());
        assert!((u.p0 - want).abs() < 1e-12 && u.p0 > 0.989, "{u:?}");
        // Evidence for level-0 leaves it at the upper bound.
        assert_eq!(t.observe("a", &Action::new(0.0, 0.0), &cfg, &set).p0, 0.99);
        assert_eq!(t.updates("a"), 2);
    }

    #[test]
    fn the_share_rule_counts_the_newcomer_as_one_level0_win() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let cfg = BeliefConfig { update: UpdateRule::Share, ..BeliefConfig::default() };
        let mut t = BeliefTracker::new();
        t.retain_present(["a"]);
        let (keep, brake) = (Action::new(0.0, 0.0), Action::new(-2.5, 0.0));
        t.predict("a", predicted(keep, brake));
        // Wins: level-1, level-1, level-0, level-1: P0 = 1/2, 1/3, 2/4, 2/5.
        let mut seen = vec![];
        for obs in [brake, brake, keep, brake] {
            seen.push(t.observe("a", &obs, &cfg, &set).p0);
        }
        assert_eq!(seen, vec![0.5, 1.0 / 3.0, 0.5, 0.4]);
        // Ten more of each do not move it towards either end by their number.
        for _ in 0..10 {
            t.observe("a", &keep, &cfg, &set);
            t.observe("a", &brake, &cfg, &set);
        }
        assert!((t.belief("a").p0 - 12.0 / 25.0).abs() < 1e-15);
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

        /// No comparison moves the log-odds by more than ln(1 + peak / outlier).
        #[test]
        fn an_outlier_share_bounds_each_step(steps in prop::collection::vec((0.0..1.0f64, 0.0..1.0f64), 1..50), noise in 0.05..0.5f64, outlier in 0.01..0.5f64) {
            let bound = (1.0 + (1.0 - outlier) * 2.0 / (noise * (2.0 * std::f64::consts::PI).sqrt()) / outlier).ln();
            let logit = |p: f64| (p / (1.0 - p)).ln();
            let mut b = Belief { p0: 0.5 };
            for (d0, d1) in steps {
                let next = b.bayes(d0, d1, &lik(noise, outlier, 1e-9));
                let moved = logit(next.p0) - logit(b.p0);
                prop_assert!(moved.abs() <= bound + 1e-6, "{:?} -> {:?}, bound {}", b, next, bound);
                // Towards the nearer level (or, both far in the tails, hardly at all). Near the
                // clamp P0 resolves the log-odds only to about EPSILON / min(P0, P1): a stored
                // P0 of 1 - 1e-9 carries 1e-7 of rounding in its log-odds.
                let resolution = 4.0 * f64::EPSILON / b.p0.min(1.0 - b.p0);
                prop_assert!(moved.abs() < 1e-9 + resolution || (moved > 0.0) == (d0 < d1), "{d0} {d1}: {moved}");
                b = next;
            }
        }

        #[test]
        fn bayes_stays_within_its_bounds(ds in prop::collection::vec((0.0..3.0f64, 0.0..3.0f64), 0..100), noise in 0.01..1.0f64) {
            let mut b = Belief::default();
            for (d0, d1) in ds {
                b = b.bayes(d0, d1, &lik(noise, 0.0, 0.01));
                prop_assert!((0.01..=0.99).contains(&b.p0), "{:?}", b);
            }
        }
    }
}
