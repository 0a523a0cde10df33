//! How the ego models the other drivers: the level-k predictions, the belief update and
//! the disturbance boxes of the robust decision.

use serde::{Deserialize, Serialize};

use super::{is_one, is_zero};
use crate::geometry::Vec2;

/// The level-k predictions (DESIGN sections 5 and 10).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct PredictionConfig {
    /// What a level-0 driver takes the others to do.
    pub level0_others: Level0Others,
    /// Which of a neighbour's predicted plans keep the safe distance ahead of `[core.safety]`.
    #[serde(skip_serializing_if = "NeighbourGaps::is_none")]
    pub safe_distance_ahead: NeighbourGaps,
}

impl PredictionConfig {
    /// Whether these are the paper's predictions.
    #[must_use]
    pub fn is_paper(&self) -> bool {
        *self == Self::default()
    }
}

/// Which of a neighbour's predicted plans keep the safe distance ahead of `[core.safety]`
/// (its rule ahead, the neighbour braking as hard as the action set allows) to the
/// vehicles they follow.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NeighbourGaps {
    /// Neither (the paper): only the zones keep them apart.
    #[default]
    None,
    /// The level-1 plan only: a cautious driver, expecting the others to be level-0, keeps
    /// room for a leader braking hard and makes room for a car it expects to cut in; a
    /// level-0 driver, expecting the others to keep their course, follows as close as its
    /// zones allow.
    Level1,
    /// Both levels' plans.
    Both,
}

impl NeighbourGaps {
    fn is_none(&self) -> bool {
        *self == Self::None
    }
}

/// What a level-0 driver takes the others to do over the horizon.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Level0Others {
    /// They stand where they are (the paper).
    #[default]
    Frozen,
    /// They keep their speed along the road and their place across it: moving traffic is
    /// not taken for standing still, and a level-0 driver still expects no one to move
    /// into its way, nor to react to it.
    ConstantSpeed,
}

/// How the distance between an observed and a predicted action is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ActionDistance {
    /// Each term divided by its range in the action set (the default).
    #[default]
    Normalised,
    /// The paper's `|a - a_k| + |delta - delta_k|`, where acceleration swamps steering.
    Raw,
    /// Acceleration only, divided by its range: steering is not compared (SUMO drivers
    /// centred in their lane never steer between lane changes, so lateral predictions
    /// decide updates without saying anything about the driver).
    Longitudinal,
}

/// How a comparison of the observed action with the two predictions changes `P0`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum UpdateRule {
    /// Eq. 10: `Delta_P` to the nearer level, then renormalise (the default).
    #[default]
    Paper,
    /// Bayes' rule with a Gaussian likelihood of the distance to each prediction
    /// (`noise` its standard deviation, mixed with `outlier`'s uniform share), `P0` kept
    /// within `[p_min, 1 - p_min]`.
    Likelihood,
    /// `P0` = the share of level-0 wins, the newcomer's `P0 = 1` counted as one win: the
    /// number of comparisons does not push `P0` towards either end.
    Share,
}

/// Driver-level estimation (DESIGN section 6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BeliefConfig {
    /// `Delta_P`: added to the winning level before renormalising (the paper's rule); 0
    /// keeps every belief at `prior_p0` (the frozen-belief ablation).
    pub delta_p: f64,
    /// Distance between actions.
    pub distance: ActionDistance,
    /// How a comparison changes `P0`.
    pub update: UpdateRule,
    /// Observation noise of an inferred action, in units of the distance measure: the
    /// likelihood's standard deviation, and the dead band's width.
    pub noise: f64,
    /// No update when the two predictions are nearer to each other than `noise`.
    pub dead_band: bool,
    /// The likelihood rule keeps `P0` within `[p_min, 1 - p_min]` (else one update could
    /// make it certain for good).
    pub p_min: f64,
    /// A newcomer's `P0`: 1, the paper's cautious assumption (level-0 until shown
    /// otherwise; the likelihood rule starts it at `1 - p_min`), or less.
    #[serde(skip_serializing_if = "is_one")]
    pub prior_p0: f64,
    /// The likelihood rule's share `eps` of observations that neither level explains: the
    /// likelihood of a distance `d` is `(1 - eps)` times the half-normal density of width
    /// `noise` plus `eps` times the uniform density over a unit distance, so that no one
    /// comparison moves the log-odds by more than `ln(1 + (1 - eps) 2 / (eps noise sqrt(2 pi)))`.
    /// 0: the Gaussian alone.
    #[serde(skip_serializing_if = "is_zero")]
    pub outlier: f64,
}

impl Default for BeliefConfig {
    fn default() -> Self {
        Self {
            delta_p: 0.5,
            distance: ActionDistance::Normalised,
            update: UpdateRule::Paper,
            noise: 0.1,
            dead_band: false,
            p_min: 0.01,
            prior_p0: 1.0,
            outlier: 0.0,
        }
    }
}

/// Disturbance boxes per prediction step, as half-extents in the road frame (DESIGN section 7).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceConfig {
    /// `W_m`, model mismatch, along the road (m).
    pub model_x_m: f64,
    /// `W_m`, model mismatch, across the road (m).
    pub model_y_m: f64,
    /// `W_d`, unknown driver level, along the road (m).
    pub driver_x_m: f64,
    /// `W_d`, unknown driver level, across the road (m).
    pub driver_y_m: f64,
    /// Which neighbours `driver_y_m` applies to (default: all, the paper's).
    #[serde(skip_serializing_if = "is_zero")]
    pub driver_lateral: DriverLateral,
    /// The smallest `P0` that scales adaptive's driver part, which is
    /// `W_m (+) clamp(P0, driver_p0_min, driver_p0_max) W_d`: 0, the paper's. Both at the
    /// prior's `P0`: the boxes stay the prior's while the belief still weighs the predictions
    /// (docs/choices.md, "Adaptive's boxes held within bounds").
    #[serde(skip_serializing_if = "is_zero")]
    pub driver_p0_min: f64,
    /// The largest `P0` that scales adaptive's driver part: 1, the paper's; at the prior's
    /// `P0` the classification can shrink a box below the prior's but never grow it past.
    #[serde(skip_serializing_if = "is_one")]
    pub driver_p0_max: f64,
}

/// Which neighbours the driver-level part of the disturbance reaches across the road for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DriverLateral {
    /// Every neighbour (the paper's `W_d`).
    #[default]
    Always,
    /// Only a neighbour whose turn signal is on or that moves sideways (see
    /// [`crate::planner::Neighbour::may_move_across`]), or whose signals the simulator does
    /// not report (docs/choices.md, "The driver box across the road"): SUMO's drivers signal
    /// a lane change from its first few centimetres, and one neither signalling nor moving
    /// sideways seldom moves far across in the next second.
    Signalled,
}

impl Default for DisturbanceConfig {
    fn default() -> Self {
        // W_d = (l_car / 1.5, w_car / 3) for the 5 m x 2 m car.
        Self {
            model_x_m: 0.1,
            model_y_m: 0.05,
            driver_x_m: 5.0 / 1.5,
            driver_y_m: 2.0 / 3.0,
            driver_lateral: DriverLateral::Always,
            driver_p0_min: 0.0,
            driver_p0_max: 1.0,
        }
    }
}

impl DisturbanceConfig {
    /// `W_m` half-extents.
    #[must_use]
    pub fn model(&self) -> Vec2 {
        Vec2::new(self.model_x_m, self.model_y_m)
    }

    /// The `P0` that scales adaptive's driver part for a belief of `p0`.
    #[must_use]
    pub fn driver_p0(&self, p0: f64) -> f64 {
        p0.clamp(self.driver_p0_min, self.driver_p0_max)
    }

    /// `W_d` half-extents.
    #[must_use]
    pub fn driver(&self) -> Vec2 {
        Vec2::new(self.driver_x_m, self.driver_y_m)
    }

    /// `W_d` half-extents for a neighbour that `may_move_across` the road (`None`: not
    /// known): across the road nothing under [`DriverLateral::Signalled`] when it may not.
    #[must_use]
    pub fn driver_of(&self, may_move_across: Option<bool>) -> Vec2 {
        match (self.driver_lateral, may_move_across) {
            (DriverLateral::Signalled, Some(false)) => Vec2::new(self.driver_x_m, 0.0),
            _ => self.driver(),
        }
    }
}
