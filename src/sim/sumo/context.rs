//! Context subscriptions: everything around a vehicle, read in one libsumo call per step.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::reading::{Source, Var};
use super::session::Sumo;
use super::types::Context;
use crate::error::{Error, Result};

/// `traci.constants.CMD_GET_VEHICLE_VARIABLE`: the context holds vehicles.
const VEHICLE_DOMAIN: i32 = 0xa4;

impl Sumo {
    /// Subscribe to the vehicles within `radius_m` of vehicle `ego` (distance between front
    /// bumper centres), with every variable of a [`VehicleReading`](super::VehicleReading).
    /// Results are refreshed at every [`Sumo::step`] and read with [`Sumo::context`].
    pub fn subscribe_context(&mut self, ego: &str, radius_m: f64) -> Result<()> {
        if !(radius_m.is_finite() && radius_m > 0.0) {
            return Err(Error::invalid(format!("context radius around {ego:?}"), format!("{radius_m} m; expected a finite distance > 0")));
        }
        let vars: Vec<i32> = Var::ALL.iter().map(|var| var.code()).collect();
        let what = format!("{ego:?}, vehicles, {radius_m} m");
        self.run(&self.api.subscribe_context, (ego, VEHICLE_DOMAIN, radius_m, vars), what)
    }

    /// The vehicles around `ego` as of the last step (or the subscription, before any step), in
    /// one libsumo call. Empty when `ego` has left the simulation or has no subscription.
    pub fn context(&self, ego: &str) -> Result<Context> {
        let func = &self.api.context_results;
        self.ensure_open(func, format_args!("{ego:?}"))?;
        Python::attach(|py| {
            let results = func.call(py, (ego,), format_args!("{ego:?}"))?;
            let results = results.cast::<PyDict>().map_err(|_| func.unexpected(&results, format_args!("{ego:?}")))?;
            let mut context = Context { ego: None, neighbours: Vec::with_capacity(results.len().saturating_sub(1)) };
            for (id, variables) in results.iter() {
                let id: String = id.extract().map_err(|_| func.unexpected(&id, format_args!("{ego:?}")))?;
                let variables = variables.cast::<PyDict>().map_err(|_| func.unexpected(&variables, format_args!("{ego:?}")))?;
                let source = Source {
                    fetch: |var: Var| match variables.get_item(var.code()) {
                        Ok(Some(value)) => Ok(value),
                        _ => Err(Error::Sumo {
                            call: func.label(format_args!("{ego:?}")),
                            message: format!("no variable 0x{:02x} for vehicle {id:?}", var.code()),
                        }),
                    },
                    unexpected: |_: Var, value: &Bound<'_, PyAny>| func.unexpected(value, format_args!("{ego:?}")),
                };
                let reading = source.reading(id.clone())?;
                if id == ego {
                    context.ego = Some(reading);
                } else {
                    context.neighbours.push(reading);
                }
            }
            context.neighbours.sort_by(|a, b| a.id.cmp(&b.id));
            Ok(context)
        })
    }
}
