//! The nine-action set of the paper (section IV) with configurable magnitudes.

use serde::{Deserialize, Serialize};

use super::{VehicleDims, VehicleState};
use crate::geometry::Road;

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
    /// Where, below the reward's reference speed, each steering angle grows so as to keep
    /// the lateral acceleration it gives at that speed (`v^2 tan(steer) / wheelbase`), up to
    /// a lock of [`STEER_LOCK`] (beyond the paper, whose angles are the same at every speed,
    /// so that a car moves sideways over the same tens of metres of road at walking pace as
    /// at speed; docs/motorway-mode.md). Off by default.
    #[serde(skip_serializing_if = "SteeringGrowth::is_off")]
    pub lateral_accel_steering: SteeringGrowth,
}

/// Where the steering angles of [`ActionSetConfig::lateral_accel_steering`] grow. In a
/// configuration `false` and `true` stand for `"off"` and `"everywhere"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SteeringGrowth {
    /// Nowhere: the paper's angles at every speed.
    #[default]
    Off,
    /// On every lane.
    Everywhere,
    /// On the lanes beside the through lanes (an acceleration lane, an on-ramp: lanes a car
    /// must leave before they end); on the through lanes the paper's angles.
    AddedLanes,
    /// As [`SteeringGrowth::AddedLanes`], and on the through lanes an angle that turns the car
    /// back towards the road's heading grows too, at most to the one that brings the heading
    /// along the road in one step (so that a heading taken on the added lanes can be undone
    /// at walking pace; never less than the paper's angle).
    AddedLanesAndBack,
}

impl SteeringGrowth {
    /// The names a configuration may give, for error messages.
    const EXPECTED: &'static str = "false, true, \"off\", \"everywhere\", \"added_lanes\" or \"added_lanes_and_back\"";

    /// Whether it is [`SteeringGrowth::Off`].
    #[must_use]
    pub fn is_off(&self) -> bool {
        *self == Self::Off
    }
}

impl<'de> Deserialize<'de> for SteeringGrowth {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Names;
        impl serde::de::Visitor<'_> for Names {
            type Value = SteeringGrowth;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(SteeringGrowth::EXPECTED)
            }
            fn visit_bool<E: serde::de::Error>(self, on: bool) -> Result<SteeringGrowth, E> {
                Ok(if on { SteeringGrowth::Everywhere } else { SteeringGrowth::Off })
            }
            fn visit_str<E: serde::de::Error>(self, name: &str) -> Result<SteeringGrowth, E> {
                match name {
                    "off" => Ok(SteeringGrowth::Off),
                    "everywhere" => Ok(SteeringGrowth::Everywhere),
                    "added_lanes" => Ok(SteeringGrowth::AddedLanes),
                    "added_lanes_and_back" => Ok(SteeringGrowth::AddedLanesAndBack),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(name), &SteeringGrowth::EXPECTED)),
                }
            }
        }
        d.deserialize_any(Names)
    }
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
            lateral_accel_steering: SteeringGrowth::Off,
        }
    }
}

/// The nine concrete actions, indexed by [`ActionKind`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionSet {
    actions: [Action; 9],
    braking_straightens: bool,
    lane_width: Option<f64>,
    /// The lateral bands of the lanes beside the through lanes, right and left (empty where
    /// there are none, or the road is not known: [`ActionSet::on_road`]).
    added: [(f64, f64); 2],
    /// With `lateral_accel_steering`, the speed at which the angles are as configured (m/s).
    steer_reference: Option<f64>,
    /// With `lateral_accel_steering`, where the angles grow.
    growth: SteeringGrowth,
}

/// The time in which straightening braking aims to close the offset from the lane's centre (s).
pub const STRAIGHTEN_S: f64 = 2.0;

/// The largest steering angle of `lateral_accel_steering` (rad; 34 degrees, a car's lock).
pub const STEER_LOCK: f64 = 0.6;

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
            added: [(0.0, 0.0); 2],
            steer_reference: None,
            growth: SteeringGrowth::Off,
        }
    }

    /// The same actions with `lateral_accel_steering` as `c` has it, the angles holding at
    /// `v_ref` (m/s; the reward's reference speed) and growing below it ([`ActionSet::at`]).
    #[must_use]
    pub fn steering_for(self, c: &ActionSetConfig, v_ref: f64) -> Self {
        let growth = if v_ref > 0.0 { c.lateral_accel_steering } else { SteeringGrowth::Off };
        Self { steer_reference: (!growth.is_off()).then_some(v_ref), growth, ..self }
    }

    /// The action of a kind.
    #[must_use]
    pub fn get(&self, kind: ActionKind) -> Action {
        self.actions[kind.index()]
    }

    /// The same actions on `road`, where straightening braking aims for the centre of the
    /// lane the vehicle's centre is in and growing steering knows the lanes beside the
    /// through lanes (see [`ActionSet::at`]).
    #[must_use]
    pub fn on_road(self, road: &Road) -> Self {
        let w = road.lane_width;
        let (lowest, highest) = road.lane_range();
        let added = [(lowest as f64 * w, 0.0), (road.width(), (highest + 1) as f64 * w)];
        Self { lane_width: Some(w).filter(|w| *w > 0.0), added, ..self }
    }

    /// The action of a kind applied at `state` for `dt` seconds: [`ActionSet::get`]'s, except
    /// that with `lateral_accel_steering` ([`ActionSet::steering_for`]) a steering angle grows
    /// below the reference speed `v0` to `atan(tan(steer) (v0 / v)^2)`, at most [`STEER_LOCK`]
    /// (with [`SteeringGrowth::AddedLanes`] only where the vehicle's centre is on a lane beside
    /// the through lanes of the road, [`ActionSet::on_road`]; with
    /// [`SteeringGrowth::AddedLanesAndBack`] also elsewhere where the angle turns the heading
    /// back towards the road's, by at most what one step needs to reach it), and that with
    /// `braking_straightens` a braking action steers, within the set's largest steering angle
    /// (so grown), for the heading that one step of the bicycle model ([`crate::model::step`])
    /// should reach: along the road, or, on a known road, towards the centre of the lane the
    /// vehicle's centre is in, closing the offset in [`STRAIGHTEN_S`].
    #[must_use]
    #[inline]
    pub fn at(&self, kind: ActionKind, state: &VehicleState, dims: &VehicleDims, dt: f64) -> Action {
        let straightens = self.braking_straightens && kind.brakes() && state.v > 1e-6;
        let grows = self.steer_reference.is_some_and(|v0| state.v < v0);
        if !straightens && !grows {
            return self.get(kind);
        }
        self.adjusted(kind, state, dims, dt, straightens)
    }

    /// An action of [`Self::at`] that straightens or whose steering may grow (apart, so that
    /// the plain case inlines into the search).
    #[inline(never)]
    fn adjusted(&self, kind: ActionKind, state: &VehicleState, dims: &VehicleDims, dt: f64, straightens: bool) -> Action {
        let a = self.get(kind);
        let on_added = || self.added.iter().any(|&(lo, hi)| lo <= state.y && state.y < hi);
        let v0 = self.steer_reference.filter(|_| match self.growth {
            SteeringGrowth::Off => false,
            SteeringGrowth::Everywhere => true,
            SteeringGrowth::AddedLanes | SteeringGrowth::AddedLanesAndBack => on_added(),
        });
        // Growth back towards the road's heading where the angles do not grow otherwise.
        let back = match (self.growth, v0) {
            (SteeringGrowth::AddedLanesAndBack, None) => self.steer_reference,
            _ => None,
        };
        // The angle, of the paper's `paper`, that an action steering the way `steer` does takes.
        let angle = |steer: f64, paper: f64| match back {
            Some(v_ref) if steer * state.psi < 0.0 => {
                let to_road = heading_steer(0.0, state, dims, dt).abs();
                steer.signum() * grown(Some(v_ref), paper, state.v).abs().min(to_road).max(paper.abs())
            }
            _ => grown(v0, paper, state.v),
        };
        if !straightens {
            return Action::new(a.accel, angle(a.steer, a.steer));
        }
        let target = self.lane_width.map_or(0.0, |w| {
            let centre = ((state.y / w).floor() + 0.5) * w;
            ((centre - state.y) / (STRAIGHTEN_S * state.v)).clamp(-0.1, 0.1).asin()
        });
        let steer = heading_steer(target, state, dims, dt);
        let limit = angle(steer, self.max_steer()).abs();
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

/// The steering angle whose one step of the bicycle model ([`crate::model::step`]) turns the
/// heading of `state` to `target` (inverting `psi' = psi + v / l_r sin(beta) dt`), up to a
/// right angle.
fn heading_steer(target: f64, state: &VehicleState, dims: &VehicleDims, dt: f64) -> f64 {
    let sin_beta = ((target - state.psi) * dims.l_r / (state.v * dt)).clamp(-1.0, 1.0);
    (sin_beta.asin().tan() * (dims.l_r + dims.l_f) / dims.l_r).atan()
}

/// Steering angle `steer` at speed `v`, grown for the reference speed `v0` where there is one
/// (`lateral_accel_steering`; unchanged without).
fn grown(v0: Option<f64>, steer: f64, v: f64) -> f64 {
    match v0 {
        Some(v0) if v < v0 && steer != 0.0 => {
            let gain = if v > 1e-6 { (v0 / v).powi(2) } else { f64::INFINITY };
            steer.signum() * (steer.abs().tan() * gain).atan().min(STEER_LOCK)
        }
        _ => steer,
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
        let lanes = straight.on_road(&Road::uniform(3, 3.5));
        let off_centre = VehicleState { y: 5.75, psi: 0.0, ..s };
        let a = lanes.at(ActionKind::Decelerate, &off_centre, &dims, dt);
        let psi = step(&off_centre, a, &dims, &limits, dt).psi;
        assert!((psi - (-0.5f64 / (STRAIGHTEN_S * 20.0)).asin()).abs() < 1e-12, "{psi}");
        assert_eq!(lanes.at(ActionKind::Decelerate, &VehicleState { y: 5.25, ..off_centre }, &dims, dt).steer, 0.0);
        let standing = VehicleState { v: 0.0, ..s };
        assert_eq!(straight.at(ActionKind::Decelerate, &standing, &dims, dt), straight.get(ActionKind::Decelerate));
    }

    /// Growing steering with the angles set for 30 m/s: at 15 m/s an angle gives the lateral
    /// acceleration it gives at 30 when its tangent is four times as large; at 1 m/s the
    /// 900-fold tangent passes the lock; from 30 m/s up, and for the actions that do not
    /// steer, nothing changes; without the switch nothing changes anywhere.
    #[test]
    fn growing_steering_keeps_the_lateral_acceleration_of_the_reference_speed() {
        let (dims, dt) = (VehicleDims::paper(), 0.5);
        let c = ActionSetConfig { lateral_accel_steering: SteeringGrowth::Everywhere, ..ActionSetConfig::default() };
        let set = ActionSet::new(&c).steering_for(&c, 30.0);
        let at = |kind: ActionKind, v: f64| set.at(kind, &VehicleState::new(0.0, 0.0, 0.0, v), &dims, dt);
        let nom = c.steer_nom;
        assert!((at(ActionKind::SlightLeft, 15.0).steer - (4.0 * nom.tan()).atan()).abs() < 1e-12);
        assert!((at(ActionKind::SlightRight, 15.0).steer + (4.0 * nom.tan()).atan()).abs() < 1e-12);
        let lateral = |steer: f64, v: f64| v * v * steer.tan() / (dims.l_r + dims.l_f);
        assert!((lateral(at(ActionKind::LeftAccelerate, 15.0).steer, 15.0) - lateral(c.steer_max, 30.0)).abs() < 1e-9);
        assert_eq!(at(ActionKind::LeftAccelerate, 1.0).steer, STEER_LOCK);
        assert_eq!(at(ActionKind::RightAccelerate, 0.0).steer, -STEER_LOCK);
        for v in [30.0, 35.0] {
            assert_eq!(at(ActionKind::SlightLeft, v), set.get(ActionKind::SlightLeft));
        }
        for kind in [ActionKind::Maintain, ActionKind::Accelerate, ActionKind::Decelerate, ActionKind::MaxAccelerate] {
            assert_eq!(at(kind, 10.0), set.get(kind));
        }
        let off = ActionSet::new(&ActionSetConfig::default()).steering_for(&ActionSetConfig::default(), 30.0);
        assert_eq!(off.at(ActionKind::SlightLeft, &VehicleState::new(0.0, 0.0, 0.0, 5.0), &dims, dt), off.get(ActionKind::SlightLeft));
        // Straightening brakes steer within the grown limit: at 5 m/s a heading of 0.2 rad
        // is undone by more than the fixed 1-degree angle would allow.
        let both = ActionSetConfig { braking_straightens: true, ..c.clone() };
        let straight = ActionSet::new(&both).steering_for(&both, 30.0);
        let steep = VehicleState::new(0.0, 0.0, -0.2, 5.0);
        let a = straight.at(ActionKind::Decelerate, &steep, &dims, dt);
        assert!(a.steer > c.steer_max && a.steer <= STEER_LOCK, "{a:?}");
    }

    /// Growing steering on the added lanes only, on three through lanes of 3.5 m (from y = 0
    /// to 10.5) with an acceleration lane (lane -1) for 300 m: at 15 m/s the angle grows
    /// four-fold in tangent on the acceleration lane (y = -1.75, also where it has ended),
    /// keeps the paper's value on lanes 0 and 2 (y = 1.75, 10.4), off the road (y = -4, 11)
    /// and, with no road known, everywhere; a straightening brake on lane 0 keeps the paper's
    /// 1-degree limit.
    #[test]
    fn steering_grows_on_the_added_lanes_only_where_asked() {
        let (dims, dt) = (VehicleDims::paper(), 0.5);
        let c =
            ActionSetConfig { lateral_accel_steering: SteeringGrowth::AddedLanes, braking_straightens: true, ..ActionSetConfig::default() };
        let bare = ActionSet::new(&c).steering_for(&c, 30.0);
        let span = crate::geometry::LaneSpan { from_x: 0.0, to_x: 300.0, lowest: -1, highest: 2 };
        let set = bare.on_road(&Road { spans: vec![span], ..Road::uniform(3, 3.5) });
        let at = |set: &ActionSet, kind: ActionKind, y: f64, psi: f64| set.at(kind, &VehicleState::new(0.0, y, psi, 15.0), &dims, dt);
        let four_fold = (4.0 * c.steer_nom.tan()).atan();
        assert!((at(&set, ActionKind::SlightLeft, -1.75, 0.0).steer - four_fold).abs() < 1e-12);
        let past_the_end = VehicleState::new(400.0, -1.75, 0.0, 15.0);
        assert!((set.at(ActionKind::SlightLeft, &past_the_end, &dims, dt).steer - four_fold).abs() < 1e-12);
        for y in [1.75, 10.4, -4.0, 11.0] {
            assert_eq!(at(&set, ActionKind::SlightLeft, y, 0.0), set.get(ActionKind::SlightLeft), "{y}");
        }
        assert_eq!(at(&bare, ActionKind::SlightLeft, -1.75, 0.0), bare.get(ActionKind::SlightLeft));
        assert_eq!(at(&set, ActionKind::Decelerate, 1.75, -0.2).steer, c.steer_max);
        assert!(at(&set, ActionKind::Decelerate, -1.75, -0.2).steer > c.steer_max);
    }

    /// Growing steering on the added lanes and back towards the road's heading, on the road of
    /// the test above at 3 m/s: in lane 0 (y = 1.75) with a heading of 0.05 rad to the left, the
    /// right-steering actions grow past the paper's angles just enough that one step brings the
    /// heading along the road; at 0.5 rad they stop at the lock; steering further left, or
    /// with no heading, keeps the paper's angles; a straightening brake at lane 0's centre
    /// undoes the heading in one step; on the acceleration lane it is `"added_lanes"`.
    #[test]
    fn steering_grows_back_towards_the_road_on_the_through_lanes() {
        let (dims, limits, dt) = (VehicleDims::paper(), SpeedLimits { v_min: 0.0, v_max: 40.0 }, 0.5);
        let config = |growth| ActionSetConfig { lateral_accel_steering: growth, braking_straightens: true, ..ActionSetConfig::default() };
        let span = crate::geometry::LaneSpan { from_x: 0.0, to_x: 300.0, lowest: -1, highest: 2 };
        let road = Road { spans: vec![span], ..Road::uniform(3, 3.5) };
        let set = |growth| ActionSet::new(&config(growth)).steering_for(&config(growth), 30.0).on_road(&road);
        let (back, added) = (set(SteeringGrowth::AddedLanesAndBack), set(SteeringGrowth::AddedLanes));
        let left = VehicleState::new(0.0, 1.75, 0.05, 3.0);
        for kind in [ActionKind::SlightRight, ActionKind::RightAccelerate, ActionKind::Decelerate, ActionKind::MaxDecelerate] {
            let a = back.at(kind, &left, &dims, dt);
            assert!(a.steer < -back.max_steer(), "{kind:?} {a:?}");
            assert!(step(&left, a, &dims, &limits, dt).psi.abs() < 1e-12, "{kind:?}");
            assert!(added.at(kind, &left, &dims, dt).steer >= -added.max_steer(), "{kind:?}");
        }
        let steep = VehicleState { psi: 0.5, ..left };
        assert_eq!(back.at(ActionKind::SlightRight, &steep, &dims, dt).steer, -STEER_LOCK);
        for kind in [ActionKind::SlightLeft, ActionKind::LeftAccelerate] {
            assert_eq!(back.at(kind, &left, &dims, dt), back.get(kind), "{kind:?}");
        }
        let along = VehicleState { psi: 0.0, ..left };
        assert_eq!(back.at(ActionKind::SlightRight, &along, &dims, dt), back.get(ActionKind::SlightRight));
        for y in [-1.75, -3.0] {
            for kind in ActionKind::ALL {
                let s = VehicleState { y, ..left };
                assert_eq!(back.at(kind, &s, &dims, dt), added.at(kind, &s, &dims, dt), "{kind:?} {y}");
            }
        }
    }

    /// A configuration names where the angles grow, `false` and `true` for off and everywhere;
    /// anything else is refused with the names expected.
    #[test]
    fn steering_growth_reads_its_names_and_the_booleans() {
        let read = |v: &str| toml::from_str::<ActionSetConfig>(&format!("lateral_accel_steering = {v}")).map(|c| c.lateral_accel_steering);
        assert_eq!(read("false").unwrap(), SteeringGrowth::Off);
        assert_eq!(read("true").unwrap(), SteeringGrowth::Everywhere);
        assert_eq!(read("\"off\"").unwrap(), SteeringGrowth::Off);
        assert_eq!(read("\"everywhere\"").unwrap(), SteeringGrowth::Everywhere);
        assert_eq!(read("\"added_lanes\"").unwrap(), SteeringGrowth::AddedLanes);
        assert_eq!(read("\"added_lanes_and_back\"").unwrap(), SteeringGrowth::AddedLanesAndBack);
        let e = read("\"ramps\"").unwrap_err().to_string();
        assert!(e.contains("\"ramps\"") && e.contains("\"added_lanes\""), "{e}");
        assert!(read("1").is_err());
    }
}
