//! Simulators the controller runs against, behind one [`Simulator`] trait: the
//! kinematic backend (the paper's own numerical simulation) and SUMO through libsumo.
//!
//! Everything crossing the trait is in the road frame (`x` along the road, `y`
//! lateral from the right road edge, left positive); a backend maps its own
//! coordinates to and from it.

pub mod kinematic;
pub mod levelk;
pub mod sumo;
pub mod sumo_net;
pub mod sumo_world;
pub mod view;

use serde::{Deserialize, Serialize};

use crate::Result;
use crate::geometry::{Obb, Road};
use crate::model::{VehicleDims, VehicleState};

/// Where a vehicle starts: distance along the road, lane, speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneStart {
    /// Distance along the road of the centre (m).
    pub x_m: f64,
    /// Lane (0 is the rightmost).
    pub lane: u32,
    /// Speed (m/s).
    pub speed_mps: f64,
}

impl LaneStart {
    /// The state at the start: on the lane's centre line, along the road.
    #[must_use]
    pub fn state(&self, road: &Road) -> VehicleState {
        VehicleState::new(self.x_m, road.lane_centre(self.lane), 0.0, self.speed_mps)
    }
}

/// A vehicle as a sensor sees it, in the road frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Observed {
    /// Vehicle id.
    pub id: String,
    /// Centre, heading relative to the road, speed.
    pub state: VehicleState,
    /// Size (axles at the ends).
    pub dims: VehicleDims,
    /// Ground-truth driver type: a SUMO vehicle type, or `level0` / `level1` for a
    /// remote-controlled level-k driver.
    pub kind: String,
    /// Whether its turn signal is on: a SUMO driver's blinker; `None` where the simulator
    /// does not say (the kinematic backend, remote-controlled drivers, the ego).
    pub signalling: Option<bool>,
    /// The body its simulator's own model keeps, where that is not the one its state gives:
    /// a SUMO driver's runs from its front bumper back along its lane, while its heading is
    /// that of its motion (the angle SUMO draws). `None`: [`VehicleState::body`].
    pub model_body: Option<Obb>,
}

impl Observed {
    /// The body the geometric collision judge checks: the model's ([`Observed::model_body`])
    /// or else the state's.
    #[must_use]
    pub fn body(&self) -> Obb {
        self.model_body.unwrap_or_else(|| self.state.body(&self.dims))
    }
}

/// The ego's sensors: all round to `radius_m`, and (beyond the paper) a forward long-range
/// sensor that sees, in each lane, the first vehicle ahead of the ego up to `ahead_m` along
/// the road, as a long-range radar does (`ahead_m` no more than `radius_m`: the circle
/// alone, the paper's sensor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Range all round the ego (m).
    pub radius_m: f64,
    /// Range of the forward sensor (m; 0: none).
    pub ahead_m: f64,
}

impl Sensors {
    /// How far from the ego any sensor reaches (m): what a simulator must report.
    #[must_use]
    pub fn reach_m(&self) -> f64 {
        self.radius_m.max(self.ahead_m)
    }

    /// Of the vehicles within [`Sensors::reach_m`] of the ego, those the sensors see: every
    /// one within `radius_m`, and per lane of `road` the first one ahead of the ego's centre
    /// within `ahead_m` along the road, if it is farther; in the order given.
    #[must_use]
    pub fn select(&self, ego: &VehicleState, road: &Road, all: Vec<Observed>) -> Vec<Observed> {
        let near = |o: &Observed| (o.state.x - ego.x).hypot(o.state.y - ego.y) <= self.radius_m;
        if self.ahead_m <= self.radius_m {
            return all.into_iter().filter(near).collect();
        }
        let mut first: std::collections::BTreeMap<i64, (f64, usize)> = std::collections::BTreeMap::new();
        for (i, o) in all.iter().enumerate() {
            let dx = o.state.x - ego.x;
            if dx > 0.0 && dx <= self.ahead_m {
                let lane = road.lane_at(o.state.x, o.state.y);
                if first.get(&lane).is_none_or(|(d, _)| dx < *d) {
                    first.insert(lane, (dx, i));
                }
            }
        }
        let firsts: Vec<usize> = first.values().map(|(_, i)| *i).collect();
        all.into_iter().enumerate().filter(|(i, o)| near(o) || firsts.contains(i)).map(|(_, o)| o).collect()
    }
}

/// What the ego's sensors return at one instant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sensing {
    /// The ego itself as the simulator has it (`None` when it is not in the simulation).
    pub ego: Option<Observed>,
    /// Every other vehicle within sensor range, ordered by id.
    pub neighbours: Vec<Observed>,
}

/// Who judged a collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CollisionSource {
    /// SUMO's collision list (`simulation.getCollisions`).
    Sumo,
    /// Overlap of the true vehicle rectangles.
    Geometry,
}

/// A collision between two vehicles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Collision {
    /// Simulation time (s).
    pub time_s: f64,
    /// One vehicle (SUMO's collider).
    pub a: String,
    /// The other (SUMO's victim).
    pub b: String,
    /// Position along the road of the first vehicle (m), when known.
    pub x_m: Option<f64>,
    /// Who judged it.
    pub source: CollisionSource,
}

impl Collision {
    /// True when `id` is one of the two vehicles.
    #[must_use]
    pub fn involves(&self, id: &str) -> bool {
        self.a == id || self.b == id
    }
}

/// Where the ego is, as far as the simulator is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EgoPresence {
    /// Driving.
    Present,
    /// Not yet in the simulation (insertion pending or blocked).
    Pending,
    /// Reached the end of its route.
    Arrived,
    /// Taken out by the simulator (teleport, collision removal, ...).
    Removed,
}

/// What happened in one step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// Collisions the simulator's judge reported in this step.
    pub collisions: Vec<Collision>,
    /// The ego's presence after the step.
    pub ego: EgoPresence,
}

/// A simulation the control loop can drive. Written once against this trait, the
/// loop runs on every backend.
pub trait Simulator {
    /// Length of one simulation step (s).
    fn step_length(&self) -> f64;
    /// Current simulation time (s).
    fn time(&self) -> f64;
    /// The road, in the road frame.
    fn road(&self) -> Road;
    /// Command the ego's pose and speed at the end of the step about to run. Anyone
    /// deciding during that step still sees the ego where it was at its start.
    fn place_ego(&mut self, state: &VehicleState) -> Result<()>;
    /// Let the simulator's own driver model drive the ego from now on, asked to
    /// change to `target_lane` (the `sumo` strategy). Backends without one refuse.
    fn hand_over_ego(&mut self, target_lane: u32) -> Result<()>;
    /// Advance one step.
    fn advance(&mut self) -> Result<StepReport>;
    /// What the ego senses now.
    fn sense(&mut self) -> Result<Sensing>;
    /// Show the ego's view of the scene at a decision, where the backend has a live
    /// display (`sumo-gui`); visual only. Others ignore it.
    fn show(&mut self, _view: &view::SceneView) -> Result<()> {
        Ok(())
    }
}

/// A simulator lent to the loop drives as the simulator itself.
impl<S: Simulator + ?Sized> Simulator for &mut S {
    fn step_length(&self) -> f64 {
        (**self).step_length()
    }
    fn time(&self) -> f64 {
        (**self).time()
    }
    fn road(&self) -> Road {
        (**self).road()
    }
    fn place_ego(&mut self, state: &VehicleState) -> Result<()> {
        (**self).place_ego(state)
    }
    fn hand_over_ego(&mut self, target_lane: u32) -> Result<()> {
        (**self).hand_over_ego(target_lane)
    }
    fn advance(&mut self) -> Result<StepReport> {
        (**self).advance()
    }
    fn sense(&mut self) -> Result<Sensing> {
        (**self).sense()
    }
    fn show(&mut self, view: &view::SceneView) -> Result<()> {
        (**self).show(view)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn car(id: &str, x: f64, y: f64) -> Observed {
        Observed {
            id: id.into(),
            state: VehicleState::new(x, y, 0.0, 30.0),
            dims: VehicleDims { length: 5.0, width: 2.0, l_r: 2.5, l_f: 2.5 },
            kind: "x".into(),
            signalling: None,
            model_body: None,
        }
    }

    /// A SUMO driver moving left at 20 degrees, drawn turned about its front bumper, swings its
    /// rear into the lane it leaves, over a car standing there; the body its model keeps, from
    /// the same front bumper back along the lane, stays in its own lane. The judge checks that.
    #[test]
    fn the_judged_body_is_the_model_body_where_there_is_one() {
        let dims = VehicleDims::with_size(5.0, 2.0);
        let h = 20f64.to_radians();
        let centre = crate::geometry::Vec2::new(10.0 - 2.5 * h.cos(), 5.0 - 2.5 * h.sin());
        let drawn = Observed { state: VehicleState::new(centre.x, centre.y, h, 2.0), dims, ..car("b", 0.0, 0.0) };
        let aligned = Obb::new(crate::geometry::Vec2::new(7.5, 5.0), 0.0, 2.5, 1.0);
        let modelled = Observed { model_body: Some(aligned), ..drawn.clone() };
        let standing = VehicleState::new(3.5, 1.75, 0.0, 0.0).body(&dims);
        assert_eq!(drawn.body(), drawn.state.body(&dims));
        assert!(crate::geometry::intersects_obb_obb(&standing, &drawn.body()));
        assert_eq!(modelled.body(), aligned);
        assert!(!crate::geometry::intersects_obb_obb(&standing, &modelled.body()));
    }

    #[test]
    fn the_forward_sensor_adds_the_first_car_ahead_of_each_lane() {
        let road = Road::uniform(3, 3.5);
        let ego = VehicleState::new(0.0, 5.25, 0.0, 30.0);
        let all = vec![
            car("near", 60.0, 5.25),
            car("behind-it", 150.0, 5.25),
            car("lane0-far", 180.0, 1.75),
            car("lane0-farther", 190.0, 1.75),
            car("lane2-beyond", 250.0, 8.75),
            car("far-behind", -150.0, 8.75),
        ];
        let ids = |s: Sensors| s.select(&ego, &road, all.clone()).into_iter().map(|o| o.id).collect::<Vec<_>>();
        // The circle alone (the paper's sensor), also with a forward range no longer than it.
        assert_eq!(ids(Sensors { radius_m: 100.0, ahead_m: 0.0 }), ["near"]);
        assert_eq!(ids(Sensors { radius_m: 100.0, ahead_m: 100.0 }), ["near"]);
        // The first car ahead of each lane within 200 m: lane 1's is already in the circle
        // (the one behind it is hidden), lane 0's at 180 m, lane 2's beyond reach.
        assert_eq!(ids(Sensors { radius_m: 100.0, ahead_m: 200.0 }), ["near", "lane0-far"]);
        assert_eq!(ids(Sensors { radius_m: 100.0, ahead_m: 260.0 }), ["near", "lane0-far", "lane2-beyond"]);
        assert_eq!(Sensors { radius_m: 100.0, ahead_m: 260.0 }.reach_m(), 260.0);
    }
}
