//! The libsumo functions the bridge calls, looked up once at start, and the one helper that
//! calls them and turns a Python exception into [`Error::Sumo`] naming the call.

use std::fmt::Display;

use pyo3::call::PyCallArgs;
use pyo3::prelude::*;

use super::python::exception_message;
use crate::error::{Error, Result};

/// A cached libsumo function and its name for error messages, e.g. `vehicle.moveToXY`.
pub(super) struct Func {
    name: &'static str,
    function: Py<PyAny>,
}

impl Func {
    fn load(libsumo: &Bound<'_, PyModule>, domain: &str, function: &str, name: &'static str) -> Result<Self> {
        // A function its domain lacks is looked up at the top level: TraCI has `start`,
        // `close` and `isLoaded` only there.
        let function = libsumo
            .getattr(domain)
            .and_then(|d| d.getattr(function))
            .or_else(|_| libsumo.getattr(function))
            .map_err(|err| Error::Python(format!("libsumo has no {name}: {}", exception_message(libsumo.py(), &err))))?;
        Ok(Func { name, function: function.unbind() })
    }

    /// The call as named in errors: `name(what)`, e.g. `vehicle.moveToXY("ego")`.
    pub(super) fn label(&self, what: impl Display) -> String {
        format!("{}({what})", self.name)
    }

    /// Call it; `what` describes the arguments for the error message.
    pub(super) fn call<'py, A>(&self, py: Python<'py>, args: A, what: impl Display) -> Result<Bound<'py, PyAny>>
    where
        A: PyCallArgs<'py>,
    {
        self.function.bind(py).call1(args).map_err(|err| Error::Sumo { call: self.label(what), message: exception_message(py, &err) })
    }

    /// Call it and convert the result.
    pub(super) fn get<'py, A, T>(&self, py: Python<'py>, args: A, what: impl Display) -> Result<T>
    where
        A: PyCallArgs<'py>,
        T: for<'a> FromPyObject<'a, 'py>,
    {
        let value = self.call(py, args, &what)?;
        value.extract::<T>().map_err(|_| self.unexpected(&value, what))
    }

    /// The error for a result of an unexpected shape.
    pub(super) fn unexpected(&self, value: &Bound<'_, PyAny>, what: impl Display) -> Error {
        let repr = value.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".to_string());
        Error::Sumo { call: self.label(what), message: format!("unexpected result {repr}") }
    }
}

/// Declares [`Api`]: one cached [`Func`] per libsumo function the bridge uses.
macro_rules! libsumo_api {
    ($($field:ident: $domain:ident . $function:ident),* $(,)?) => {
        /// The libsumo functions the bridge uses, looked up once.
        pub(super) struct Api {
            $(pub(super) $field: Func,)*
        }

        impl Api {
            /// Look every function up in the imported libsumo module.
            pub(super) fn load(libsumo: &Bound<'_, PyModule>) -> Result<Self> {
                Ok(Api {
                    $($field: Func::load(
                        libsumo,
                        stringify!($domain),
                        stringify!($function),
                        concat!(stringify!($domain), ".", stringify!($function)),
                    )?,)*
                })
            }
        }
    };
}

libsumo_api! {
    start: simulation.start,
    close: simulation.close,
    is_loaded: simulation.isLoaded,
    step: simulation.step,
    time: simulation.getTime,
    delta_t: simulation.getDeltaT,
    departed: simulation.getDepartedIDList,
    arrived: simulation.getArrivedIDList,
    collisions: simulation.getCollisions,
    route_add: route.add,
    route_edges: route.getEdges,
    route_ids: route.getIDList,
    vehicle_add: vehicle.add,
    vehicle_remove: vehicle.remove,
    vehicle_ids: vehicle.getIDList,
    move_to_xy: vehicle.moveToXY,
    set_speed: vehicle.setSpeed,
    set_speed_mode: vehicle.setSpeedMode,
    set_lane_change_mode: vehicle.setLaneChangeMode,
    change_lane: vehicle.changeLane,
    subscribe_context: vehicle.subscribeContext,
    context_results: vehicle.getContextSubscriptionResults,
    position: vehicle.getPosition,
    speed: vehicle.getSpeed,
    acceleration: vehicle.getAcceleration,
    angle: vehicle.getAngle,
    length: vehicle.getLength,
    width: vehicle.getWidth,
    type_id: vehicle.getTypeID,
    road_id: vehicle.getRoadID,
    lane_id: vehicle.getLaneID,
    lane_index: vehicle.getLaneIndex,
    lane_position: vehicle.getLanePosition,
    lateral_lane_position: vehicle.getLateralLanePosition,
    signals: vehicle.getSignals,
    type_ids: vehicletype.getIDList,
    type_length: vehicletype.getLength,
    type_width: vehicletype.getWidth,
    edge_ids: edge.getIDList,
    edge_lane_count: edge.getLaneNumber,
    lane_ids: lane.getIDList,
    lane_shape: lane.getShape,
    lane_width: lane.getWidth,
    lane_length: lane.getLength,
    lane_max_speed: lane.getMaxSpeed,
    lane_links: lane.getLinks,
    lane_edge: lane.getEdgeID,
    set_color: vehicle.setColor,
    polygon_add: polygon.add,
    polygon_set_shape: polygon.setShape,
    gui_track: gui.trackVehicle,
    gui_boundary: gui.setBoundary,
    gui_screenshot: gui.screenshot,
}
