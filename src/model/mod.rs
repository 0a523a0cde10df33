//! Vehicle state, dimensions and the discrete kinematic bicycle model (paper eq. 1 and 3).
//!
//! Everything here lives in the road frame: `x` along the road, `y` lateral with
//! left positive, `psi` the heading relative to the road direction, `v` the speed.

mod action;

pub use action::{Action, ActionKind, ActionSet, ActionSetConfig, SteeringGrowth};

use serde::{Deserialize, Serialize};

/// A vehicle's state in the road frame: position of its centre, heading and speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleState {
    /// Distance along the road of the vehicle's centre (m).
    pub x: f64,
    /// Lateral position of the centre, left positive (m); 0 is the road's right edge.
    pub y: f64,
    /// Heading relative to the road direction, counter-clockwise positive (rad).
    pub psi: f64,
    /// Speed (m/s).
    pub v: f64,
}

impl VehicleState {
    /// A state from its four components.
    #[must_use]
    pub const fn new(x: f64, y: f64, psi: f64, v: f64) -> Self {
        Self { x, y, psi, v }
    }

    /// The vehicle body as a rectangle.
    #[must_use]
    pub fn body(&self, dims: &VehicleDims) -> crate::geometry::Obb {
        crate::geometry::Obb::new(crate::geometry::Vec2::new(self.x, self.y), self.psi, dims.length / 2.0, dims.width / 2.0)
    }

    /// An error unless every component is finite and the speed is not negative.
    pub fn validate(&self, what: &str) -> crate::Result<()> {
        let ok = self.x.is_finite() && self.y.is_finite() && self.psi.is_finite() && self.v.is_finite();
        if !ok {
            return Err(crate::Error::invalid(what, format!("non-finite component in {self:?}")));
        }
        if self.v < 0.0 {
            return Err(crate::Error::invalid(what, format!("negative speed {} m/s", self.v)));
        }
        Ok(())
    }
}

/// A vehicle's size and axle positions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VehicleDims {
    /// Body length (m).
    pub length: f64,
    /// Body width (m).
    pub width: f64,
    /// Distance from the centre of mass to the rear axle (m).
    pub l_r: f64,
    /// Distance from the centre of mass to the front axle (m).
    pub l_f: f64,
}

impl VehicleDims {
    /// Dimensions of a vehicle of the given size with the centre of mass midway and
    /// the axles at the ends, as the paper's 5 m car with `l_r = l_f = 2.5 m`.
    #[must_use]
    pub fn with_size(length: f64, width: f64) -> Self {
        Self { length, width, l_r: length / 2.0, l_f: length / 2.0 }
    }

    /// The paper's car: 5 m x 2 m, `l_r = l_f = 2.5 m`.
    #[must_use]
    pub fn paper() -> Self {
        Self::with_size(5.0, 2.0)
    }

    /// An error unless every dimension is finite and positive.
    pub fn validate(&self, what: &str) -> crate::Result<()> {
        for (name, value) in [("length", self.length), ("width", self.width), ("l_r", self.l_r), ("l_f", self.l_f)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(crate::Error::invalid(what, format!("{name} = {value}, expected a finite positive length")));
            }
        }
        Ok(())
    }
}

/// Speed limits of the model (m/s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedLimits {
    /// Lowest speed the model reaches by braking.
    pub v_min: f64,
    /// Highest speed the model reaches by accelerating.
    pub v_max: f64,
}

impl SpeedLimits {
    /// Clamp a new speed into the limits, without snapping a current speed that is
    /// already outside them: such a speed may move back towards the limits but not
    /// farther out (a SUMO driver observed at 8 m/s with `v_min` = 13.9 m/s is not
    /// predicted to jump to 13.9 m/s).
    #[must_use]
    pub fn clamp(&self, current: f64, proposed: f64) -> f64 {
        let lo = self.v_min.min(current);
        let hi = self.v_max.max(current);
        proposed.clamp(lo, hi)
    }
}

/// The slip angle `beta = atan(l_r / (l_r + l_f) * tan(delta_f))`.
#[must_use]
pub fn slip_angle(dims: &VehicleDims, steer: f64) -> f64 {
    (dims.l_r / (dims.l_r + dims.l_f) * steer.tan()).atan()
}

/// One step of the discrete kinematic bicycle model (eq. 3) over `dt` seconds.
///
/// ```
/// use lanegame::model::{step, Action, SpeedLimits, VehicleDims, VehicleState};
/// let limits = SpeedLimits { v_min: 13.89, v_max: 25.0 };
/// let s = step(&VehicleState::new(0.0, 6.0, 0.0, 20.0), Action::new(2.0, 0.0), &VehicleDims::paper(), &limits, 0.5);
/// assert_eq!((s.x, s.y, s.psi, s.v), (10.0, 6.0, 0.0, 21.0));
/// ```
#[must_use]
pub fn step(state: &VehicleState, action: Action, dims: &VehicleDims, limits: &SpeedLimits, dt: f64) -> VehicleState {
    let beta = slip_angle(dims, action.steer);
    let course = state.psi + beta;
    VehicleState {
        x: state.x + state.v * course.cos() * dt,
        y: state.y + state.v * course.sin() * dt,
        psi: state.psi + state.v / dims.l_r * beta.sin() * dt,
        v: limits.clamp(state.v, state.v + action.accel * dt),
    }
}

/// The action that explains an observed change of state over `dt` (DESIGN section 6):
/// acceleration from the speed change, steering by inverting the yaw update.
///
/// A vehicle standing still (or a yaw change the model cannot produce) gives the
/// nearest steering the model allows: `sin(beta)` is clamped to [-1, 1].
#[must_use]
pub fn infer_action(before: &VehicleState, after: &VehicleState, dims: &VehicleDims, dt: f64) -> Action {
    let accel = (after.v - before.v) / dt;
    let dpsi = wrap_angle(after.psi - before.psi);
    let steer = if before.v > 1e-6 {
        let sin_beta = (dpsi * dims.l_r / (before.v * dt)).clamp(-1.0, 1.0);
        let beta = sin_beta.asin();
        (beta.tan() * (dims.l_r + dims.l_f) / dims.l_r).atan()
    } else {
        0.0
    };
    Action::new(accel, steer)
}

/// An angle wrapped into (-pi, pi].
#[must_use]
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut w = a.rem_euclid(two_pi);
    if w > std::f64::consts::PI {
        w -= two_pi;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: SpeedLimits = SpeedLimits { v_min: 50.0 / 3.6, v_max: 90.0 / 3.6 };

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    /// One step of every action from (0, 6, 0, 20 m/s), against hand-worked values:
    /// with `l_r = l_f`, `beta = atan(tan(delta) / 2)`; `x' = x + v cos(beta) dt`,
    /// `y' = y + v sin(beta) dt`, `psi' = v / l_r sin(beta) dt`, `v' = v + a dt`.
    #[test]
    fn one_step_of_each_action_matches_hand_computation() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let start = VehicleState::new(0.0, 6.0, 0.0, 20.0);
        let dims = VehicleDims::paper();
        let dt = 0.5;
        for (kind, action) in set.iter() {
            let s = step(&start, action, &dims, &LIMITS, dt);
            let beta = (action.steer.tan() / 2.0).atan();
            assert!(close(s.x, 10.0 * beta.cos()), "{kind:?} x {}", s.x);
            assert!(close(s.y, 6.0 + 10.0 * beta.sin()), "{kind:?} y {}", s.y);
            assert!(close(s.psi, 20.0 / 2.5 * beta.sin() * 0.5), "{kind:?} psi {}", s.psi);
            let v = (20.0 + action.accel * 0.5).clamp(LIMITS.v_min, LIMITS.v_max);
            assert!(close(s.v, v), "{kind:?} v {}", s.v);
        }
        // Two numbers written out: turn left and accelerate, delta = pi/180.
        let s = step(&start, set.get(ActionKind::LeftAccelerate), &dims, &LIMITS, dt);
        assert!((s.y - 6.087_272).abs() < 1e-6, "y {}", s.y);
        assert!((s.psi - 0.034_909).abs() < 1e-6, "psi {}", s.psi);
        assert!(close(s.v, 21.0));
        // Maximum deceleration: 20 - 5 * 0.5 = 17.5.
        assert!(close(step(&start, set.get(ActionKind::MaxDecelerate), &dims, &LIMITS, dt).v, 17.5));
    }

    #[test]
    fn speed_limits_clamp_without_snapping_outside_speeds() {
        assert_eq!(LIMITS.clamp(24.5, 26.5), 25.0);
        assert_eq!(LIMITS.clamp(14.0, 11.5), LIMITS.v_min);
        // Observed below v_min: braking cannot push it lower, accelerating moves it up.
        assert_eq!(LIMITS.clamp(8.0, 5.5), 8.0);
        assert_eq!(LIMITS.clamp(8.0, 9.0), 9.0);
    }

    #[test]
    fn inference_inverts_the_model_for_every_action() {
        let set = ActionSet::new(&ActionSetConfig::default());
        let dims = VehicleDims::paper();
        let start = VehicleState::new(3.0, 6.0, 0.01, 19.0);
        for (kind, action) in set.iter() {
            let next = step(&start, action, &dims, &LIMITS, 0.5);
            let got = infer_action(&start, &next, &dims, 0.5);
            assert!((got.accel - action.accel).abs() < 1e-9, "{kind:?}");
            assert!((got.steer - action.steer).abs() < 1e-9, "{kind:?}");
        }
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        assert!(close(wrap_angle(3.0 * std::f64::consts::PI), std::f64::consts::PI));
        assert!(close(wrap_angle(-0.25), -0.25));
        assert!(close(wrap_angle(std::f64::consts::TAU + 0.5), 0.5));
    }
}
