//! The nine-action set of the paper (section IV) with configurable magnitudes.

use serde::{Deserialize, Serialize};

use super::{VehicleDims, VehicleState};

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

    /// Whether it brakes (`decelerate`, `max_decelerate`).
    #[must_use]
    pub fn brakes(self) -> bool {
        matches!(self, ActionKind::Decelerate | ActionKind::MaxDecelerate)
    }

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
    /// The two braking actions also steer, by at most `steer_max`, so as to bring the
    /// heading back along the road within one step (beyond the paper, whose braking
    /// actions keep the steering at 0, so that a vehicle braking on a heading drifts on
    /// across the road; docs/motorway-mode.md). Off by default; flow scenarios turn it on.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub braking_straightens: bool,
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
            braking_straightens: false,
        }
    }
}

/// The nine concrete actions, indexed by [`ActionKind`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionSet {
    actions: [Action; 9],
    braking_straightens: bool,
    lane_width: Option<f64>,
}

/// The time in which straightening braking aims to close the offset from the lane's centre (s).
pub const STRAIGHTEN_S: f64 = 2.0;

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
            braking_straightens: c.braking_straightens,
            lane_width: None,
        }
    }

    /// The action of a kind.
    #[must_use]
    pub fn get(&self, kind: ActionKind) -> Action {
        self.actions[kind.index()]
    }

    /// The same actions on a road of lanes `lane_width` wide, where straightening braking
    /// aims for the centre of the lane the vehicle's centre is in (see [`ActionSet::at`]).
    #[must_use]
    pub fn on_lanes(self, lane_width: f64) -> Self {
        Self { lane_width: Some(lane_width).filter(|w| *w > 0.0), ..self }
    }

    /// The action of a kind applied at `state` for `dt` seconds: [`ActionSet::get`]'s, except
    /// that with `braking_straightens` a braking action steers, within the set's largest
    /// steering angle, for the heading that one step of the bicycle model
    /// ([`crate::model::step`]) should reach: along the road, or, on lanes of a known width
    /// ([`ActionSet::on_lanes`]), towards the centre of the lane the vehicle's centre is in,
    /// closing the offset in [`STRAIGHTEN_S`].
    #[must_use]
    #[inline]
    pub fn at(&self, kind: ActionKind, state: &VehicleState, dims: &VehicleDims, dt: f64) -> Action {
        if !self.braking_straightens || !kind.brakes() || state.v <= 1e-6 {
            return self.get(kind);
        }
        self.straightening(kind, state, dims, dt)
    }

    /// A braking action of [`Self::at`] that straightens (apart, so that the plain case
    /// inlines into the search).
    #[inline(never)]
    fn straightening(&self, kind: ActionKind, state: &VehicleState, dims: &VehicleDims, dt: f64) -> Action {
        let a = self.get(kind);
        let target = self.lane_width.map_or(0.0, |w| {
            let centre = ((state.y / w).floor() + 0.5) * w;
            ((centre - state.y) / (STRAIGHTEN_S * state.v)).clamp(-0.1, 0.1).asin()
        });
        // Invert the yaw update psi' = psi + v / l_r sin(beta) dt for psi' = target.
        let sin_beta = ((target - state.psi) * dims.l_r / (state.v * dt)).clamp(-1.0, 1.0);
        let steer = (sin_beta.asin().tan() * (dims.l_r + dims.l_f) / dims.l_r).atan();
        let limit = self.max_steer();
        Action::new(a.accel, steer.clamp(-limit, limit))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{SpeedLimits, step};

    fn sets() -> (ActionSet, ActionSet) {
        let paper = ActionSetConfig::default();
        (ActionSet::new(&paper), ActionSet::new(&ActionSetConfig { braking_straightens: true, ..paper }))
    }

    /// Braking on a heading of 0.01 rad at 20 m/s: the paper's braking keeps the steering at
    /// 0 (the heading stays); straightening steers right by the angle whose one step of
    /// 0.5 s turns the heading back to 0, here within the 1-degree limit.
    #[test]
    fn straightening_brakes_bring_the_heading_back_along_the_road_in_one_step() {
        let (paper, straight) = sets();
        let (dims, limits, dt) = (VehicleDims::paper(), SpeedLimits { v_min: 0.0, v_max: 40.0 }, 0.5);
        let s = VehicleState::new(0.0, 5.0, 0.01, 20.0);
        for kind in [ActionKind::Decelerate, ActionKind::MaxDecelerate] {
            assert_eq!(paper.at(kind, &s, &dims, dt), paper.get(kind));
            assert_eq!(step(&s, paper.at(kind, &s, &dims, dt), &dims, &limits, dt).psi, 0.01);
            let a = straight.at(kind, &s, &dims, dt);
            assert_eq!(a.accel, paper.get(kind).accel);
            assert!(a.steer < 0.0 && a.steer.abs() < straight.max_steer(), "{a:?}");
            assert!(step(&s, a, &dims, &limits, dt).psi.abs() < 1e-12);
        }
        // A heading too large to undo in one step: the full steering angle, towards 0.
        let steep = VehicleState { psi: -0.2, ..s };
        let a = straight.at(ActionKind::MaxDecelerate, &steep, &dims, dt);
        assert_eq!(a.steer, straight.max_steer());
        let after = step(&steep, a, &dims, &limits, dt).psi;
        assert!(after > -0.2 && after < 0.0, "{after}");
        // The other actions, and a standing vehicle, are untouched.
        for kind in ActionKind::ALL.into_iter().filter(|k| !k.brakes()) {
            assert_eq!(straight.at(kind, &s, &dims, dt), straight.get(kind));
        }
        // On 3.5 m lanes, 0.5 m left of lane 1's centre with no heading: it turns right.
        let lanes = straight.on_lanes(3.5);
        let off_centre = VehicleState { y: 5.75, psi: 0.0, ..s };
        let a = lanes.at(ActionKind::Decelerate, &off_centre, &dims, dt);
        let psi = step(&off_centre, a, &dims, &limits, dt).psi;
        assert!((psi - (-0.5f64 / (STRAIGHTEN_S * 20.0)).asin()).abs() < 1e-12, "{psi}");
        assert_eq!(lanes.at(ActionKind::Decelerate, &VehicleState { y: 5.25, ..off_centre }, &dims, dt).steer, 0.0);
        let standing = VehicleState { v: 0.0, ..s };
        assert_eq!(straight.at(ActionKind::Decelerate, &standing, &dims, dt), straight.get(ActionKind::Decelerate));
    }
}
