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
use crate::geometry::Road;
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
