//! One run: build the simulator a scenario asks for, drive it with the control loop,
//! and turn what happened into a run record.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::record::{digest, RunRecord, RunStatus, ScenarioInfo, Timing, RECORD_FORMAT};
use super::scenario::{LoadedScenario, ScenarioKind};
use super::EGO_ID;
use crate::cosim::{run_episode, EgoStrategy, Episode, EpisodeSetup, Latency, TraceRow};
use crate::planner::Planner;
use crate::sim::kinematic::KinematicWorld;
use crate::sim::levelk::{EgoAsSeen, LevelKDriver, LevelKDrivers};
use crate::model::{Action, VehicleState};
use crate::{Error, Result};

/// Which simulator runs the scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The paper's numerical simulation, no SUMO.
    Kinematic,
    /// SUMO through libsumo.
    Sumo,
}

impl Backend {
    /// The backend's name in records.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Backend::Kinematic => "kinematic",
            Backend::Sumo => "sumo",
        }
    }
}

/// What to run.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The scenario (with any overrides applied).
    pub scenario: LoadedScenario,
    /// The scenario's digest before overrides.
    pub base_digest: String,
    /// Overridden fields, for the record.
    pub parameters: BTreeMap<String, serde_json::Value>,
    /// How the ego is driven.
    pub strategy: EgoStrategy,
    /// The seed (mismatch draws, SUMO's `--seed`).
    pub seed: u64,
    /// Which simulator.
    pub backend: Backend,
    /// Keep a per-step trace.
    pub trace: bool,
    /// Folder for SUMO's FCD and collision outputs (SUMO backend), for replay in sumo-gui.
    pub sumo_outputs: Option<PathBuf>,
}

/// A run's record and, when asked for, its trace.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The record.
    pub record: RunRecord,
    /// The per-step trace (empty unless asked for).
    pub trace: Vec<TraceRow>,
}

/// Run one scenario with one strategy and seed.
pub fn run(req: &RunRequest) -> Result<RunOutput> {
    let started = Instant::now();
    let s = &req.scenario.scenario;
    let planner = Planner::new(s.core.clone());
    let setup = EpisodeSetup {
        ego_id: EGO_ID.into(),
        strategy: req.strategy.clone(),
        target_lane: s.target_lane,
        duration_s: s.duration_s,
        end_x_m: None,
        stop_on_collision: s.stop_on_collision,
        neighbour_speed_ref: s.neighbour_speed_ref,
        trace: req.trace,
    };
    let (status, episode) = match req.backend {
        Backend::Kinematic => {
            let mut world = kinematic_world(&req.scenario, req.seed)?;
            (RunStatus::Completed, Some(run_episode(&mut world, &planner, &setup)?))
        }
        Backend::Sumo => return Err(Error::invalid("backend", "the SUMO backend is not available in this build")),
    };
    Ok(output(req, status, episode, started.elapsed().as_secs_f64()))
}

/// The record of a run.
fn output(req: &RunRequest, status: RunStatus, episode: Option<Episode>, wall_s: f64) -> RunOutput {
    let s = &req.scenario.scenario;
    let scenario = ScenarioInfo {
        name: s.name.clone(),
        kind: s.kind,
        version: s.version,
        file: req.scenario.path.display().to_string(),
        digest: req.base_digest.clone(),
    };
    let (outcome, measures, actions, beliefs, latency, trace) = match episode {
        Some(e) => (Some(e.outcome), Some(e.measures), e.actions, e.beliefs, Latency::of(&e.latency_ms), e.trace),
        None => (None, None, vec![], BTreeMap::new(), Latency::default(), vec![]),
    };
    let record = RunRecord {
        record_format: RECORD_FORMAT,
        scenario,
        backend: req.backend.name().into(),
        strategy: req.strategy.to_string(),
        seed: req.seed,
        parameters: req.parameters.clone(),
        status,
        outcome,
        measures,
        actions,
        beliefs,
        config: s.core.clone(),
        timing: Timing { wall_s, latency },
    };
    RunOutput { record, trace }
}

/// The digest identifying a scenario's content.
#[must_use]
pub fn scenario_digest(loaded: &LoadedScenario) -> String {
    digest(serde_json::to_string(&loaded.scenario).expect("scenarios serialise").as_bytes())
}

/// The kinematic world of a `paper` scenario.
fn kinematic_world(loaded: &LoadedScenario, seed: u64) -> Result<KinematicWorld> {
    let s = &loaded.scenario;
    if s.kind != ScenarioKind::Paper {
        return Err(Error::invalid("backend", format!("the kinematic backend runs `paper` scenarios only; `{}` needs SUMO", s.name)));
    }
    let road = s.road;
    let dims = s.core.dims();
    let start = |x: f64, lane: u32, kmh: f64| VehicleState::new(x, road.lane_centre(lane), 0.0, kmh / 3.6);
    let ego_start = s.ego.expect("validated: paper scenarios have an ego");
    let ego = EgoAsSeen { state: start(ego_start.x_m, ego_start.lane, ego_start.speed_kmh), dims, target_lane: s.target_lane };
    let humans = s
        .humans
        .iter()
        .map(|h| LevelKDriver { id: h.id.clone(), level: h.level, state: start(h.x_m, h.lane, h.speed_kmh), dims, target_lane: h.lane, held: Action::new(0.0, 0.0) })
        .collect();
    let step = s.kinematic_step_s.unwrap_or(s.core.timing.decision_period_s);
    let drivers = LevelKDrivers::new(humans, &s.core, road, step, s.mismatch_scale, seed)?;
    KinematicWorld::new(road, step, EGO_ID, ego, drivers, s.sensor_radius_m)
}
