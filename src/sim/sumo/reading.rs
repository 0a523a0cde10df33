//! The variables of a [`VehicleReading`], and turning libsumo values into one: from the getters
//! of one vehicle, or from a context subscription's result for many.

use pyo3::prelude::*;

use super::api::{Api, Func};
use super::types::{LanePlace, VehicleReading};
use crate::error::{Error, Result};

/// One vehicle variable of a [`VehicleReading`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Var {
    Position,
    Speed,
    Acceleration,
    Angle,
    Length,
    Width,
    TypeId,
    RoadId,
    LaneId,
    LaneIndex,
    LanePosition,
    LateralLanePosition,
    Signals,
}

impl Var {
    /// Every variable, in subscription order.
    pub(super) const ALL: [Var; 13] = [
        Var::Position,
        Var::Speed,
        Var::Acceleration,
        Var::Angle,
        Var::Length,
        Var::Width,
        Var::TypeId,
        Var::RoadId,
        Var::LaneId,
        Var::LaneIndex,
        Var::LanePosition,
        Var::LateralLanePosition,
        Var::Signals,
    ];

    /// The TraCI variable id (`traci.constants.VAR_*`).
    pub(super) const fn code(self) -> i32 {
        match self {
            Var::Position => 0x42,
            Var::Speed => 0x40,
            Var::Acceleration => 0x72,
            Var::Angle => 0x43,
            Var::Length => 0x44,
            Var::Width => 0x4d,
            Var::TypeId => 0x4f,
            Var::RoadId => 0x50,
            Var::LaneId => 0x51,
            Var::LaneIndex => 0x52,
            Var::LanePosition => 0x56,
            Var::LateralLanePosition => 0xb8,
            Var::Signals => 0x5b,
        }
    }

    /// The libsumo getter of this variable.
    pub(super) fn getter(self, api: &Api) -> &Func {
        match self {
            Var::Position => &api.position,
            Var::Speed => &api.speed,
            Var::Acceleration => &api.acceleration,
            Var::Angle => &api.angle,
            Var::Length => &api.length,
            Var::Width => &api.width,
            Var::TypeId => &api.type_id,
            Var::RoadId => &api.road_id,
            Var::LaneId => &api.lane_id,
            Var::LaneIndex => &api.lane_index,
            Var::LanePosition => &api.lane_position,
            Var::LateralLanePosition => &api.lateral_lane_position,
            Var::Signals => &api.signals,
        }
    }
}

/// Where a reading's values come from: `fetch` gives a variable's raw value, `unexpected`
/// the error for a value of the wrong shape.
pub(super) struct Source<F, U> {
    pub(super) fetch: F,
    pub(super) unexpected: U,
}

impl<'py, F, U> Source<F, U>
where
    F: FnMut(Var) -> Result<Bound<'py, PyAny>>,
    U: Fn(Var, &Bound<'py, PyAny>) -> Error,
{
    fn get<T>(&mut self, var: Var) -> Result<T>
    where
        T: for<'a> FromPyObject<'a, 'py>,
    {
        let value = (self.fetch)(var)?;
        value.extract::<T>().map_err(|_| (self.unexpected)(var, &value))
    }

    /// Read vehicle `id`. Off the network SUMO reports an empty lane id (and sentinel values
    /// for the rest of the lane variables): the reading's `lane` is `None` then.
    pub(super) fn reading(mut self, id: String) -> Result<VehicleReading> {
        let (x_m, y_m): (f64, f64) = self.get(Var::Position)?;
        let lane_id: String = self.get(Var::LaneId)?;
        let lane = if lane_id.is_empty() {
            None
        } else {
            let index: i64 = self.get(Var::LaneIndex)?;
            let index = usize::try_from(index)
                .map_err(|_| Error::invalid(format!("lane index of vehicle {id:?}"), format!("SUMO reported {index} on lane {lane_id}")))?;
            Some(LanePlace {
                road_id: self.get(Var::RoadId)?,
                lane_id,
                index,
                pos_m: self.get(Var::LanePosition)?,
                lateral_m: self.get(Var::LateralLanePosition)?,
            })
        };
        Ok(VehicleReading {
            type_id: self.get(Var::TypeId)?,
            x_m,
            y_m,
            speed_mps: self.get(Var::Speed)?,
            accel_mps2: self.get(Var::Acceleration)?,
            angle_deg: self.get(Var::Angle)?,
            length_m: self.get(Var::Length)?,
            width_m: self.get(Var::Width)?,
            signals: self.get(Var::Signals)?,
            lane,
            id,
        })
    }
}
