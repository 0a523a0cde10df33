//! Vehicles: adding and removing them, reading one, and remote control (pose, speed, modes,
//! lane changes).

use pyo3::prelude::*;

use super::reading::{Source, Var};
use super::session::Sumo;
use super::types::{Departure, Pose, VehicleReading};
use crate::error::{Error, Result};

/// `moveToXY`'s `keepRoute`: map to any lane, even off the network, ignoring the route.
const KEEP_ROUTE_ANYWHERE: i32 = 2;

impl Sumo {
    /// Add vehicle `id` of type `type_id` on route `route`, departing now at `departure`.
    ///
    /// SUMO inserts it at the next [`Sumo::step`] if the place is free and safe for its car
    /// following model; otherwise it waits (and so do vehicles added after it on the same
    /// edge). A vehicle still waiting for insertion is placed by [`Sumo::move_to_xy`] without
    /// those checks.
    pub fn add_vehicle(&mut self, id: &str, route: &str, type_id: &str, departure: Departure) -> Result<()> {
        let what = format!("{id:?}, route {route:?}, type {type_id:?}");
        non_negative(&format!("departure position of {id:?}"), departure.pos_m, "m")?;
        non_negative(&format!("departure speed of {id:?}"), departure.speed_mps, "m/s")?;
        let args = (id, route, type_id, "now", departure.lane.to_string(), departure.pos_m.to_string(), departure.speed_mps.to_string());
        self.run(&self.api.vehicle_add, args, what)
    }

    /// Remove vehicle `id` from the simulation.
    pub fn remove_vehicle(&mut self, id: &str) -> Result<()> {
        self.run(&self.api.vehicle_remove, (id,), format_args!("{id:?}"))
    }

    /// The ids of the vehicles in the simulation (not those waiting for insertion).
    pub fn vehicle_ids(&self) -> Result<Vec<String>> {
        self.get(&self.api.vehicle_ids, (), "")
    }

    /// Read vehicle `id` (one libsumo call per variable; for many vehicles per step use
    /// [`Sumo::context`]).
    pub fn vehicle(&self, id: &str) -> Result<VehicleReading> {
        let api = &self.api;
        self.ensure_open(Var::Position.getter(api), format_args!("{id:?}"))?;
        Python::attach(|py| {
            let source = Source {
                fetch: |var: Var| var.getter(api).call(py, (id,), format_args!("{id:?}")),
                unexpected: |var: Var, value: &Bound<'_, PyAny>| var.getter(api).unexpected(value, format_args!("{id:?}")),
            };
            source.reading(id.to_string())
        })
    }

    /// Place vehicle `id` at `pose` (front bumper centre, navigational angle) with
    /// `vehicle.moveToXY(id, "", -1, x, y, angle, keepRoute=2)`: the edge and lane arguments
    /// are only hints for ambiguous places, and none are given (`""`, `-1`), so SUMO maps the
    /// pose to the nearest lane (a pose beside the road maps to the outer lane with a lateral
    /// offset beyond its half width; one past the end of the road leaves the vehicle off the
    /// network), and the angle is taken as given. Takes effect at the next [`Sumo::step`]; see
    /// the [module docs](super) for the timing.
    pub fn move_to_xy(&mut self, id: &str, pose: Pose) -> Result<()> {
        let what = format!("{id:?}");
        for (name, value) in [("x", pose.x_m), ("y", pose.y_m), ("angle", pose.angle_deg)] {
            finite(&format!("pose {name} of {id:?}"), value)?;
        }
        let args = (id, "", -1, pose.x_m, pose.y_m, pose.angle_deg, KEEP_ROUTE_ANYWHERE);
        self.run(&self.api.move_to_xy, args, what)
    }

    /// Hold vehicle `id` at `speed_mps` (within its speed mode's limits) until
    /// [`Sumo::release_speed`].
    pub fn set_speed(&mut self, id: &str, speed_mps: f64) -> Result<()> {
        non_negative(&format!("speed of {id:?}"), speed_mps, "m/s")?;
        self.run(&self.api.set_speed, (id, speed_mps), format_args!("{id:?}, {speed_mps}"))
    }

    /// Hand vehicle `id`'s speed back to its car-following model (`setSpeed(id, -1)`).
    pub fn release_speed(&mut self, id: &str) -> Result<()> {
        self.run(&self.api.set_speed, (id, -1.0), format_args!("{id:?}, -1"))
    }

    /// Set the speed-mode bit field of vehicle `id` (0: no safety checks at all).
    pub fn set_speed_mode(&mut self, id: &str, mode: u32) -> Result<()> {
        self.run(&self.api.set_speed_mode, (id, mode), format_args!("{id:?}, {mode}"))
    }

    /// Set the lane-change-mode bit field of vehicle `id` (0: no lane changes of its own).
    pub fn set_lane_change_mode(&mut self, id: &str, mode: u32) -> Result<()> {
        self.run(&self.api.set_lane_change_mode, (id, mode), format_args!("{id:?}, {mode}"))
    }

    /// Ask SUMO's lane-change model to take vehicle `id` to lane `lane` and stay there for
    /// `duration_s`.
    pub fn change_lane(&mut self, id: &str, lane: usize, duration_s: f64) -> Result<()> {
        non_negative(&format!("lane-change duration of {id:?}"), duration_s, "s")?;
        let lane_index =
            i32::try_from(lane).map_err(|_| Error::invalid(format!("target lane of {id:?}"), format!("{lane} is not a lane index")))?;
        self.run(&self.api.change_lane, (id, lane_index, duration_s), format_args!("{id:?}, {lane}, {duration_s}"))
    }
}

/// `value` must be a finite number.
pub(super) fn finite(what: &str, value: f64) -> Result<()> {
    if value.is_finite() { Ok(()) } else { Err(Error::invalid(what, format!("{value}; expected a finite number"))) }
}

/// `value` must be a finite number >= 0.
fn non_negative(what: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(what, format!("{value} {unit}; expected a finite number >= 0")))
    }
}
