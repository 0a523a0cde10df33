//! The nine-action set of the paper (section IV) with configurable magnitudes.

use serde::{Deserialize, Serialize};

/// An input pair: longitudinal acceleration (m/s^2) and front steering angle (rad, left positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Action {
    /// Acceleration (m/s^2); negative brakes.
    pub accel: f64,
    /// Front steering angle (rad); positive steers left.
    pub steer: f64,
}

impl Action {
    /// An action from its acceleration and steering angle.
    #[must_use]
    pub const fn new(accel: f64, steer: f64) -> Self {
        Self { accel, steer }
    }
}

/// The nine actions, in the paper's order (which is also the tie-breaking order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    /// Keep speed and heading.
    Maintain,
    /// Steer slightly left.
    SlightLeft,
    /// Steer slightly right.
    SlightRight,
    /// Accelerate at the nominal rate.
    Accelerate,
    /// Brake at the nominal rate.
    Decelerate,
    /// Accelerate at the maximum rate.
    MaxAccelerate,
    /// Brake at the maximum rate.
    MaxDecelerate,
    /// Turn left and accelerate.
    LeftAccelerate,
    /// Turn right and accelerate.
    RightAccelerate,
}

impl ActionKind {
    /// All nine, in the paper's order.
    pub const ALL: [ActionKind; 9] = [
        ActionKind::Maintain,
        ActionKind::SlightLeft,
        ActionKind::SlightRight,
        ActionKind::Accelerate,
        ActionKind::Decelerate,
        ActionKind::MaxAccelerate,
        ActionKind::MaxDecelerate,
        ActionKind::LeftAccelerate,
        ActionKind::RightAccelerate,
    ];

    /// Position in [`ActionKind::ALL`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Magnitudes of the action set (DESIGN section 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActionSetConfig {
    /// Nominal acceleration (m/s^2).
    pub accel_nom: f64,
    /// Maximum acceleration (m/s^2).
    pub accel_max: f64,
    /// Nominal deceleration, as a positive number (m/s^2).
    pub decel_nom: f64,
    /// Maximum deceleration, as a positive number (m/s^2).
    pub decel_max: f64,
    /// Slight steering angle (rad).
    pub steer_nom: f64,
    /// Full steering angle (rad).
    pub steer_max: f64,
}

impl Default for ActionSetConfig {
    fn default() -> Self {
        Self {
            accel_nom: 2.0,
            accel_max: 4.0,
            decel_nom: 2.5,
            decel_max: 5.0,
            steer_nom: std::f64::consts::PI / 250.0,
            steer_max: std::f64::consts::PI / 180.0,
        }
    }
}

/// The nine concrete actions, indexed by [`ActionKind`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionSet {
    actions: [Action; 9],
}

impl ActionSet {
    /// The action set for the given magnitudes.
    #[must_use]
    pub fn new(c: &ActionSetConfig) -> Self {
        Self {
            actions: [
                Action::new(0.0, 0.0),
                Action::new(0.0, c.steer_nom),
                Action::new(0.0, -c.steer_nom),
                Action::new(c.accel_nom, 0.0),
                Action::new(-c.decel_nom, 0.0),
                Action::new(c.accel_max, 0.0),
                Action::new(-c.decel_max, 0.0),
                Action::new(c.accel_nom, c.steer_max),
                Action::new(c.accel_nom, -c.steer_max),
            ],
        }
    }

    /// The action of a kind.
    #[must_use]
    pub fn get(&self, kind: ActionKind) -> Action {
        self.actions[kind.index()]
    }

    /// Every action with its kind, in order.
    pub fn iter(&self) -> impl Iterator<Item = (ActionKind, Action)> + '_ {
        ActionKind::ALL.iter().map(|&k| (k, self.actions[k.index()]))
    }

    /// Largest acceleration magnitude over the set (m/s^2).
    #[must_use]
    pub fn max_accel(&self) -> f64 {
        self.actions.iter().map(|a| a.accel).fold(0.0, f64::max)
    }

    /// Largest deceleration magnitude over the set (m/s^2).
    #[must_use]
    pub fn max_decel(&self) -> f64 {
        self.actions.iter().map(|a| -a.accel).fold(0.0, f64::max)
    }

    /// Largest steering magnitude over the set (rad).
    #[must_use]
    pub fn max_steer(&self) -> f64 {
        self.actions.iter().map(|a| a.steer.abs()).fold(0.0, f64::max)
    }
}
