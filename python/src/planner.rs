//! `lanegame.Planner`: the decision of the co-simulation loop, called from a user's own loop.

use std::path::PathBuf;

use lanegame::cosim::{Controller, EgoStrategy, TraceDecision};
use lanegame::experiment::LoadedScenario;
use lanegame::geometry::Road;
use lanegame::model::{VehicleDims, VehicleState};
use lanegame::planner::Strategy;
use lanegame::sim::{Observed, Sensors};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyAny, PyDict};

use crate::{guarded, to_py};

/// The keys a vehicle dict may have.
const KEYS: [&str; 9] = ["id", "x", "y", "heading", "speed", "length", "width", "lane", "signalling"];

/// The planner of one ego, with its beliefs over the vehicles around it.
#[pyclass(unsendable, module = "lanegame._lanegame")]
pub struct Planner {
    scenario: LoadedScenario,
    planner: lanegame::planner::Planner,
    controller: Controller,
    strategy: Strategy,
    road: Road,
    sensors: Sensors,
    last_time_s: Option<f64>,
}

#[pymethods]
impl Planner {
    #[new]
    #[pyo3(signature = (scenario, strategy = "adaptive", overrides = Vec::new(), road_json = None))]
    fn new(scenario: PathBuf, strategy: &str, overrides: Vec<(String, String)>, road_json: Option<String>) -> PyResult<Self> {
        guarded(|| {
            let strategy = match strategy.parse::<EgoStrategy>() {
                Ok(EgoStrategy::Planner(s)) => s,
                _ => return Err(PyValueError::new_err(format!("unknown strategy `{strategy}`, expected nominal, adaptive or robust"))),
            };
            let scenario = LoadedScenario::load_with(&scenario, &overrides).map_err(|e| to_py(&e.into()))?;
            let road = match road_json {
                Some(text) => {
                    let road = serde_json::from_str::<Road>(&text).map_err(|e| PyValueError::new_err(format!("road: {e}")))?;
                    if !((1..=16).contains(&road.lanes) && road.lane_width.is_finite() && road.lane_width > 0.0) {
                        return Err(PyValueError::new_err(format!(
                            "road: {} lanes of {} m, expected 1 to 16 lanes of a positive width",
                            road.lanes, road.lane_width
                        )));
                    }
                    road
                }
                None => scenario.scenario.road.clone(),
            };
            let target = scenario.scenario.target_lane;
            if target >= road.lanes {
                return Err(PyValueError::new_err(format!(
                    "{}: field `target_lane`: lane {target} does not exist on the planner's road of {} lanes, expected 0 to {} (0 is the rightmost)",
                    scenario.path.display(),
                    road.lanes,
                    road.lanes - 1
                )));
            }
            let s = &scenario.scenario;
            let sensors = Sensors { radius_m: s.sensor_radius_m, ahead_m: s.sensor_ahead_m };
            let planner = lanegame::planner::Planner::new(s.core.clone());
            let controller = Controller::new(&planner);
            Ok(Self { planner, controller, strategy, road, sensors, last_time_s: None, scenario })
        })
    }

    /// Decide at `time_s` for `ego` among `neighbours`: JSON text of the decision.
    fn decide_json(&mut self, time_s: f64, ego: &Bound<'_, PyDict>, neighbours: Vec<Bound<'_, PyDict>>) -> PyResult<String> {
        let (ego_state, ego_dims, _) = vehicle(ego, "ego")?;
        let mut observed: Vec<Observed> = neighbours
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let (state, dims, signalling) = vehicle(n, &format!("neighbours[{i}]"))?;
                let id: String = n
                    .get_item("id")?
                    .ok_or_else(|| PyValueError::new_err(format!("neighbours[{i}]: key `id` is missing")))?
                    .str()?
                    .to_string();
                Ok(Observed { id, state, dims, kind: String::new(), signalling, model_body: None })
            })
            .collect::<PyResult<_>>()?;
        // In id order, as the loop senses them (the decision sums over them in this order).
        observed.sort_by(|a, b| a.id.cmp(&b.id));
        if let Some(pair) = observed.windows(2).find(|w| w[0].id == w[1].id) {
            return Err(PyValueError::new_err(format!("neighbours: id `{}` is given twice", pair[0].id)));
        }
        guarded(|| {
            if !time_s.is_finite() {
                return Err(PyValueError::new_err(format!("time_s: {time_s} is not a finite number")));
            }
            let period = self.planner.config.timing.decision_period_s;
            if let Some(last) = self.last_time_s {
                if ((time_s - last) - period).abs() > 1e-6 {
                    return Err(PyValueError::new_err(format!(
                        "time_s: {time_s} s is not one decision period ({period} s) after the last decision at {last} s; call reset() to start over"
                    )));
                }
            }
            let mut core = self.planner.config.clone();
            if core.vehicle.length_m != ego_dims.length || core.vehicle.width_m != ego_dims.width {
                core.vehicle.length_m = ego_dims.length;
                core.vehicle.width_m = ego_dims.width;
                core.validate("ego").map_err(|e| to_py(&e.into()))?;
                self.planner = lanegame::planner::Planner::new(core);
            }
            let observed = self.sensors.select(&ego_state, &self.road, observed);
            // A decision that fails leaves the beliefs as they were, so that a retry is the same call.
            let before = self.controller.clone();
            self.controller.observe(&self.planner, &observed);
            let neighbours = self.controller.neighbours(&self.planner, &self.road, self.scenario.scenario.neighbour_speed_ref, &observed);
            let agent = Controller::ego_agent(&self.planner, ego_state, self.planner.config.dims(), self.scenario.scenario.target_lane);
            let started = std::time::Instant::now();
            let d = match self.controller.decide(&self.planner, self.strategy, &self.road, &agent, &neighbours) {
                Ok(d) => d,
                Err(e) => {
                    self.controller = before;
                    return Err(to_py(&e.into()));
                }
            };
            let latency_ms = started.elapsed().as_secs_f64() * 1e3;
            self.last_time_s = Some(time_s);
            let action = self.planner.model.on_road(&self.road).actions.at(d.action, &ego_state, &agent.dims, self.planner.model.dt);
            let out = serde_json::json!({
                "action": d.action,
                "acceleration": action.accel,
                "steering": action.steer,
                "guarded": d.guarded,
                "neighbours": neighbours.iter().map(|n| n.id.clone()).collect::<Vec<_>>(),
                "plan": TraceDecision::of(&d, latency_ms),
            });
            Ok(out.to_string())
        })
    }

    /// The belief over each vehicle in sight: id -> P0.
    #[getter]
    fn belief(&self) -> std::collections::BTreeMap<String, f64> {
        let tracker = self.controller.tracker();
        tracker.ids().map(|id| (id.to_string(), tracker.belief(id).p0)).collect()
    }

    /// The decision period (s): `decide` is called this often.
    #[getter]
    fn decision_period_s(&self) -> f64 {
        self.planner.config.timing.decision_period_s
    }

    /// The road the planner plans on, as JSON text (a record's `outcome.road`).
    #[getter]
    fn road_json(&self) -> String {
        serde_json::to_string(&self.road).unwrap_or_default()
    }

    /// Forget every belief and observation (a new ego, or a gap in the calls).
    fn reset(&mut self) {
        self.controller = Controller::new(&self.planner);
        self.last_time_s = None;
    }
}

/// A vehicle dict's state (road frame), size and turn signal.
fn vehicle(d: &Bound<'_, PyDict>, what: &str) -> PyResult<(VehicleState, VehicleDims, Option<bool>)> {
    for key in d.keys() {
        let key: String = key.str()?.to_string();
        if !KEYS.contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!("{what}: unknown key `{key}`, expected some of {}", KEYS.join(", "))));
        }
    }
    let number = |key: &str| -> PyResult<f64> {
        let value: Bound<'_, PyAny> = d.get_item(key)?.ok_or_else(|| PyValueError::new_err(format!("{what}: key `{key}` is missing")))?;
        let x: f64 = value.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "{what}: `{key}` must be a number, not {}",
                value.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        })?;
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!("{what}: `{key}` is {x}, expected a finite number")));
        }
        Ok(x)
    };
    let state = VehicleState::new(number("x")?, number("y")?, number("heading")?, number("speed")?);
    let (length, width) = (number("length")?, number("width")?);
    if length <= 0.0 || width <= 0.0 {
        return Err(PyValueError::new_err(format!("{what}: length {length} m and width {width} m must be positive")));
    }
    let signalling = match d.get_item("signalling")? {
        Some(v) if !v.is_none() => {
            Some(v.extract::<bool>().map_err(|_| PyValueError::new_err(format!("{what}: `signalling` must be True, False or None")))?)
        }
        _ => None,
    };
    Ok((state, VehicleDims::with_size(length, width), signalling))
}
