//! The kinematic backend: the paper's own numerical simulation. Vehicles on a straight
//! multi-lane road move by the bicycle model; humans are remote-controlled level-k
//! drivers; a collision is an overlap of the true vehicle rectangles.

use super::levelk::{EgoAsSeen, LevelKDrivers};
use super::{Collision, CollisionSource, EgoPresence, Observed, Sensing, Sensors, Simulator, StepReport};
use crate::game::Level;
use crate::geometry::{Road, intersects_obb_obb};
use crate::model::{VehicleDims, VehicleState};
use crate::{Error, Result};

/// A straight road with an ego and remote-controlled level-k humans.
#[derive(Debug, Clone)]
pub struct KinematicWorld {
    road: Road,
    step_length: f64,
    steps: u64,
    ego_id: String,
    ego: EgoAsSeen,
    ego_next: Option<VehicleState>,
    drivers: LevelKDrivers,
    sensors: Sensors,
}

impl KinematicWorld {
    /// A world with the ego at `ego` and the given humans.
    pub fn new(road: Road, step_length: f64, ego_id: &str, ego: EgoAsSeen, drivers: LevelKDrivers, sensors: Sensors) -> Result<Self> {
        ego.state.validate("ego start state")?;
        if !(sensors.radius_m.is_finite() && sensors.radius_m > 0.0 && sensors.ahead_m.is_finite()) {
            return Err(Error::invalid("sensor range", format!("{sensors:?}, expected finite numbers, the radius > 0")));
        }
        Ok(Self { road, step_length, steps: 0, ego_id: ego_id.to_string(), ego, ego_next: None, drivers, sensors })
    }

    /// Every vehicle's id, state and size, the ego first.
    fn vehicles(&self) -> impl Iterator<Item = (&str, &VehicleState, &VehicleDims)> {
        std::iter::once((self.ego_id.as_str(), &self.ego.state, &self.ego.dims))
            .chain(self.drivers.drivers.iter().map(|d| (d.id.as_str(), &d.state, &d.dims)))
    }
}

impl Simulator for KinematicWorld {
    fn step_length(&self) -> f64 {
        self.step_length
    }

    fn time(&self) -> f64 {
        self.steps as f64 * self.step_length
    }

    fn road(&self) -> Road {
        self.road.clone()
    }

    fn place_ego(&mut self, state: &VehicleState) -> Result<()> {
        state.validate("ego state")?;
        self.ego_next = Some(*state);
        Ok(())
    }

    fn hand_over_ego(&mut self, _target_lane: u32) -> Result<()> {
        Err(Error::invalid("strategy", "`sumo` hands the ego to SUMO's lane-change model and needs the SUMO backend"))
    }

    fn advance(&mut self) -> Result<StepReport> {
        // The humans decide from the states at the start of the step, then everyone moves.
        self.drivers.advance(&self.ego, self.step_length);
        if let Some(next) = self.ego_next.take() {
            self.ego.state = next;
        }
        self.steps += 1;
        let time_s = self.time();
        let all: Vec<_> = self.vehicles().map(|(id, s, d)| (id, s.body(d), s.x)).collect();
        let mut collisions = Vec::new();
        for (i, (a, body_a, x)) in all.iter().enumerate() {
            for (b, body_b, _) in &all[i + 1..] {
                if intersects_obb_obb(body_a, body_b) {
                    collisions.push(Collision {
                        time_s,
                        a: a.to_string(),
                        b: b.to_string(),
                        x_m: Some(*x),
                        source: CollisionSource::Geometry,
                    });
                }
            }
        }
        Ok(StepReport { collisions, ego: EgoPresence::Present })
    }

    fn sense(&mut self) -> Result<Sensing> {
        let ego = Observed {
            id: self.ego_id.clone(),
            state: self.ego.state,
            dims: self.ego.dims,
            kind: "ego".into(),
            signalling: None,
            model_body: None,
        };
        let mut neighbours: Vec<Observed> = self
            .drivers
            .drivers
            .iter()
            .filter(|d| (d.state.x - ego.state.x).hypot(d.state.y - ego.state.y) <= self.sensors.reach_m())
            .map(|d| Observed {
                id: d.id.clone(),
                state: d.state,
                dims: d.dims,
                kind: match d.level {
                    Level::Level0 => "level0".into(),
                    Level::Level1 => "level1".into(),
                },
                signalling: None,
                model_body: None,
            })
            .collect();
        neighbours.sort_by(|a, b| a.id.cmp(&b.id));
        let neighbours = self.sensors.select(&ego.state, &self.road, neighbours);
        Ok(Sensing { ego: Some(ego), neighbours })
    }
}
