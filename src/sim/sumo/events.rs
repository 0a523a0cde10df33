//! What happened in the last step: vehicles departed and arrived, and SUMO's collision list.

use pyo3::prelude::*;

use super::session::Sumo;
use super::types::Collision;
use crate::error::Result;

impl Sumo {
    /// The vehicles inserted in the last step.
    pub fn departed_ids(&self) -> Result<Vec<String>> {
        self.get(&self.api.departed, (), "")
    }

    /// The vehicles that reached the end of their route (or were removed) in the last step.
    pub fn arrived_ids(&self) -> Result<Vec<String>> {
        self.get(&self.api.arrived, (), "")
    }

    /// SUMO's collisions of the last step. With `--collision.action warn` the vehicles stay,
    /// and a pair still overlapping is reported again at every step.
    pub fn collisions(&self) -> Result<Vec<Collision>> {
        let func = &self.api.collisions;
        self.ensure_open(func, "")?;
        Python::attach(|py| {
            let list = func.call(py, (), "")?;
            let records = list.try_iter().map_err(|_| func.unexpected(&list, ""))?;
            records
                .map(|record| {
                    let record = record.map_err(|_| func.unexpected(&list, ""))?;
                    collision(&record).map_err(|_| func.unexpected(&record, ""))
                })
                .collect()
        })
    }
}

/// A `TraCICollision` as a [`Collision`].
fn collision(record: &Bound<'_, PyAny>) -> PyResult<Collision> {
    Ok(Collision {
        collider: record.getattr("collider")?.extract()?,
        victim: record.getattr("victim")?.extract()?,
        collider_type: record.getattr("colliderType")?.extract()?,
        victim_type: record.getattr("victimType")?.extract()?,
        collider_speed_mps: record.getattr("colliderSpeed")?.extract()?,
        victim_speed_mps: record.getattr("victimSpeed")?.extract()?,
        kind: record.getattr("type")?.extract()?,
        lane_id: record.getattr("lane")?.extract()?,
        pos_m: record.getattr("pos")?.extract()?,
    })
}
