//! The control loop between a simulator and the planner: observe, estimate, plan,
//! command, record. Written once against [`Simulator`], it runs on the kinematic
//! backend and on SUMO alike.
//!
//! Every simulation step the ego's bicycle model is integrated under the held action
//! and the ego is placed at the result; every decision period the loop infers each
//! neighbour's last action, updates the beliefs, predicts, and decides.

pub mod belief_log;
pub mod metrics;
pub mod taxonomy;
mod trace;

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use serde::{Deserialize, Serialize};

pub use belief_log::UpdateRecord;
pub use metrics::{LaneChange, Latency, Measures};
pub use taxonomy::{CollisionKind, CollisionPhase, EgoCollision, GapSample};
pub use trace::{TraceDecision, TraceForecast, TraceNeighbour, TraceRow};

use crate::game::belief::{Belief, PredictedFirst};
use crate::game::{Agent, BeliefTracker, Objective, ZoneShape};
use crate::geometry::{Road, intersects_obb_obb};
use crate::model::{Action, ActionKind, VehicleDims, VehicleState, infer_action, step};
use crate::planner::{Neighbour, Planner, Strategy};
use crate::sim::levelk::steps_per_decision;
use crate::sim::view::SceneView;
use crate::sim::{Collision, CollisionSource, EgoPresence, Observed, Sensing, Simulator};
use crate::{Error, Result};
use metrics::{LaneChangeWatch, MeasureAccumulator};
use taxonomy::Taxonomy;

/// How the ego is driven.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum EgoStrategy {
    /// By the planner, with the strategy's disturbance sets.
    Planner(Strategy),
    /// By SUMO's own lane-change model, asked for the same lane change (the baseline).
    Sumo,
    /// By a fixed action sequence, its last action held to the end (staged tests).
    Fixed(Vec<ActionKind>),
}

impl fmt::Display for EgoStrategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EgoStrategy::Planner(s) => f.write_str(s.name()),
            EgoStrategy::Sumo => f.write_str("sumo"),
            EgoStrategy::Fixed(_) => f.write_str("fixed"),
        }
    }
}

impl FromStr for EgoStrategy {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "nominal" => Ok(EgoStrategy::Planner(Strategy::Nominal)),
            "adaptive" => Ok(EgoStrategy::Planner(Strategy::Adaptive)),
            "robust" => Ok(EgoStrategy::Planner(Strategy::Robust)),
            "sumo" => Ok(EgoStrategy::Sumo),
            other => Err(format!("unknown strategy `{other}`, expected nominal, adaptive, robust or sumo")),
        }
    }
}

/// Which reference speed the ego assumes a neighbour aims for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NeighbourSpeedRef {
    /// The legislated speed of the configuration (the paper's humans).
    #[default]
    Legislated,
    /// The speed it is observed driving (SUMO drivers each have their own desired speed).
    Observed,
}

/// What one run asks of the loop.
#[derive(Debug, Clone)]
pub struct EpisodeSetup {
    /// The ego's vehicle id in the simulator.
    pub ego_id: String,
    /// How the ego is driven.
    pub strategy: EgoStrategy,
    /// The lane the ego must reach.
    pub target_lane: u32,
    /// Run length from the start of the loop (s).
    pub duration_s: f64,
    /// End the run when the ego's centre passes this distance along the road (m).
    pub end_x_m: Option<f64>,
    /// End the run at the first collision involving the ego.
    pub stop_on_collision: bool,
    /// The reference speed assumed for neighbours.
    pub neighbour_speed_ref: NeighbourSpeedRef,
    /// Keep a per-step trace.
    pub trace: bool,
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EndReason {
    /// The time limit.
    TimeLimit,
    /// The ego passed the end of the road section.
    SectionEnd,
    /// A collision involving the ego, with `stop_on_collision`.
    Collision,
    /// The ego reached the end of its route.
    EgoArrived,
    /// The simulator took the ego out.
    EgoRemoved,
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Why it ended.
    pub end: EndReason,
    /// Simulation time when the loop took over the ego (s).
    pub start_time_s: f64,
    /// The road in the road frame (lanes and width, from the simulator).
    pub road: Road,
    /// Simulation time at the end (s).
    pub end_time_s: f64,
    /// The completed lane change, if any.
    pub lane_change: Option<LaneChange>,
    /// The simulator's judge (SUMO's collision list, or geometry in the kinematic
    /// backend) saw the ego collide.
    pub collided: bool,
    /// The true rectangles of the ego and a neighbour overlapped.
    pub collided_geometry: bool,
    /// Every collision, first occurrence per pair and judge.
    pub collisions: Vec<Collision>,
    /// Those of them involving the ego, classified (see [`taxonomy`]), in the same order.
    pub ego_collisions: Vec<EgoCollision>,
    /// When the ego's body first left the paved road, if it did (s).
    pub off_road_at_s: Option<f64>,
}

/// The ego's belief over one neighbour through the run, kept as its change points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeliefHistory {
    /// Ground-truth driver type.
    pub kind: String,
    /// First decision it was in range for (s).
    pub first_seen_s: f64,
    /// Last decision it was in range for (s).
    pub last_seen_s: f64,
    /// `(time, P0)` when first seen and whenever `P0` changed (a neighbour that leaves
    /// range and comes back starts again at the prior).
    pub p0: Vec<(f64, f64)>,
    /// Number of belief updates (decisions where its two predictions differed).
    pub updates: u32,
    /// `P0` at the last decision it was seen at.
    pub final_p0: f64,
    /// Every comparison with its situation, when the run keeps a trace (diagnostics).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub log: Vec<UpdateRecord>,
}

/// Everything a run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// The outcome.
    pub outcome: Outcome,
    /// Safety, speed and comfort measures.
    pub measures: Measures,
    /// The ego's action at each decision, `(time, action)`.
    pub actions: Vec<(f64, ActionKind)>,
    /// Belief history per neighbour id.
    pub beliefs: BTreeMap<String, BeliefHistory>,
    /// Wall time of each decision (ms): timing, not part of the deterministic outcome.
    pub latency_ms: Vec<f64>,
    /// Per-step trace, when asked for.
    pub trace: Vec<TraceRow>,
}

/// Run the loop on `sim` until the run ends.
pub fn run_episode(sim: &mut dyn Simulator, planner: &Planner, setup: &EpisodeSetup) -> Result<Episode> {
    Loop::new(sim, planner, setup)?.run()
}

/// The loop's state between steps.
struct Loop<'a> {
    sim: &'a mut dyn Simulator,
    planner: &'a Planner,
    setup: &'a EpisodeSetup,
    road: Road,
    dt: f64,
    steps_per_decision: u64,
    dims: VehicleDims,
    ego: VehicleState,
    held: Action,
    held_kind: Option<ActionKind>,
    tracker: BeliefTracker,
    seen_at_last_decision: BTreeMap<String, VehicleState>,
    observed_actions: BTreeMap<String, Action>,
    watch: LaneChangeWatch,
    measures: MeasureAccumulator,
    collisions: Vec<Collision>,
    taxonomy: Taxonomy,
    judge_saw_ego_collide: bool,
    off_road_at_s: Option<f64>,
    episode: Episode,
}

impl<'a> Loop<'a> {
    fn new(sim: &'a mut dyn Simulator, planner: &'a Planner, setup: &'a EpisodeSetup) -> Result<Self> {
        let road = sim.road();
        if setup.target_lane >= road.lanes {
            return Err(Error::invalid(
                "scenario field `target_lane`",
                format!("lane {} does not exist on a road of {} lanes (0 is the rightmost)", setup.target_lane, road.lanes),
            ));
        }
        let dt = sim.step_length();
        let steps_per_decision = u64::from(steps_per_decision(planner.config.timing.decision_period_s, dt)?);
        let first = sim.sense()?;
        let ego = first
            .ego
            .as_ref()
            .ok_or_else(|| Error::invalid("ego", format!("`{}` is not in the simulation at the start of the run", setup.ego_id)))?;
        let start = ego.state;
        start.validate("ego start state")?;
        let outcome = Outcome {
            end: EndReason::TimeLimit,
            start_time_s: sim.time(),
            road: road.clone(),
            end_time_s: sim.time(),
            lane_change: None,
            collided: false,
            collided_geometry: false,
            collisions: vec![],
            ego_collisions: vec![],
            off_road_at_s: None,
        };
        let episode = Episode {
            outcome,
            measures: Measures::default(),
            actions: vec![],
            beliefs: BTreeMap::new(),
            latency_ms: vec![],
            trace: vec![],
        };
        Ok(Self {
            road: road.clone(),
            dt,
            steps_per_decision,
            dims: planner.config.dims(),
            ego: start,
            held: Action::new(0.0, 0.0),
            held_kind: None,
            tracker: BeliefTracker::with_prior(Belief { p0: planner.config.belief.prior_p0 }),
            seen_at_last_decision: BTreeMap::new(),
            observed_actions: BTreeMap::new(),
            watch: LaneChangeWatch::new(road.clone(), setup.target_lane, start.x),
            measures: MeasureAccumulator::default(),
            collisions: vec![],
            taxonomy: Taxonomy::new(&setup.ego_id, planner.config.dims(), &road, &start, sim.time(), dt),
            judge_saw_ego_collide: false,
            off_road_at_s: None,
            episode,
            sim,
            planner,
            setup,
        })
    }

    fn run(mut self) -> Result<Episode> {
        let t0 = self.sim.time();
        if self.setup.strategy == EgoStrategy::Sumo {
            self.sim.hand_over_ego(self.setup.target_lane)?;
        }
        let mut sensing = self.sim.sense()?;
        self.watch.observe(t0, &self.ego);
        self.taxonomy.observe(t0, &self.ego, &sensing.neighbours);
        let mut k: u64 = 0;
        // Bounded by construction, not only by the clock: a step more than the duration holds.
        let max_steps = (self.setup.duration_s / self.dt).ceil() as u64 + 1;
        let end = loop {
            if k > max_steps {
                break EndReason::TimeLimit;
            }
            let t = self.sim.time();
            let decision = if k % self.steps_per_decision == 0 { self.decide(t, &sensing, k / self.steps_per_decision)? } else { None };
            if self.setup.trace {
                self.episode.trace.push(trace::row(
                    t,
                    &self.ego,
                    self.held_kind,
                    &sensing,
                    &self.tracker,
                    decision,
                    &self.observed_actions,
                ));
            }
            if self.setup.strategy != EgoStrategy::Sumo {
                self.ego = step(&self.ego, self.held, &self.dims, &self.planner.model.limits, self.dt);
                self.sim.place_ego(&self.ego)?;
            }
            let report = self.sim.advance()?;
            k += 1;
            let now = self.sim.time();
            for c in report.collisions {
                self.judge_saw_ego_collide |= c.involves(&self.setup.ego_id);
                self.record_collision(c);
            }
            match report.ego {
                EgoPresence::Present => {}
                EgoPresence::Arrived => break EndReason::EgoArrived,
                EgoPresence::Removed | EgoPresence::Pending => break EndReason::EgoRemoved,
            }
            sensing = self.sim.sense()?;
            let Some(ego_obs) = sensing.ego.clone() else { break EndReason::EgoRemoved };
            if self.setup.strategy == EgoStrategy::Sumo {
                self.ego = ego_obs.state;
            }
            self.observe_step(now, &ego_obs, &sensing.neighbours);
            if self.setup.stop_on_collision && self.judge_saw_ego_collide {
                break EndReason::Collision;
            }
            if self.setup.end_x_m.is_some_and(|x| self.ego.x >= x) {
                break EndReason::SectionEnd;
            }
            if now - t0 >= self.setup.duration_s - 1e-9 {
                break EndReason::TimeLimit;
            }
        };
        self.finish(end)
    }

    /// One decision at time `t`; returns what the trace shows of it.
    fn decide(&mut self, t: f64, sensing: &Sensing, index: u64) -> Result<Option<TraceDecision>> {
        let actions = self.planner.model.on_road(&self.road).actions;
        match &self.setup.strategy {
            EgoStrategy::Sumo => Ok(None),
            EgoStrategy::Fixed(seq) => {
                let kind = seq.get(index as usize).or(seq.last()).copied().unwrap_or(ActionKind::Maintain);
                self.held = actions.at(kind, &self.ego, &self.dims, self.planner.model.dt);
                self.held_kind = Some(kind);
                self.episode.actions.push((t, kind));
                Ok(None)
            }
            EgoStrategy::Planner(strategy) => {
                self.update_beliefs(t, sensing);
                let neighbours = self.neighbours(sensing);
                let ego = self.ego_agent();
                let started = Instant::now();
                let d = self.planner.decide(*strategy, &self.road, &ego, &neighbours)?;
                let latency_ms = started.elapsed().as_secs_f64() * 1e3;
                self.episode.latency_ms.push(latency_ms);
                let period = self.planner.model.dt;
                for (f, n) in d.forecasts.iter().zip(&neighbours) {
                    let first = |p: &crate::game::Plan| actions.at(p.sequence.first(), &n.agent.state, &n.agent.dims, period);
                    self.tracker.predict(&f.id, PredictedFirst { level0: first(&f.level0), level1: first(&f.level1) });
                }
                self.held = actions.at(d.action, &self.ego, &self.dims, period);
                self.held_kind = Some(d.action);
                self.episode.actions.push((t, d.action));
                let p0: Vec<(String, f64)> = neighbours.iter().map(|n| (n.id.clone(), n.belief.p0)).collect();
                let plan: Vec<VehicleState> = std::iter::once(self.ego).chain(d.trajectory.iter().copied()).collect();
                self.sim.show(&SceneView { p0: &p0, action: d.action, plan: &plan })?;
                Ok(Some(TraceDecision::of(&d, latency_ms)))
            }
        }
    }

    fn update_beliefs(&mut self, t: f64, sensing: &Sensing) {
        let period = self.planner.config.timing.decision_period_s;
        self.tracker.retain_present(sensing.neighbours.iter().map(|n| n.id.as_str()));
        let mut seen = BTreeMap::new();
        self.observed_actions.clear();
        let scene = belief_log::Scene {
            time_s: t,
            neighbours: &sensing.neighbours,
            ego: self.ego,
            ego_length_m: self.dims.length,
            road: &self.road,
        };
        for n in &sensing.neighbours {
            let mut record = None;
            let update = self.seen_at_last_decision.get(&n.id).map(|before| {
                let observed = infer_action(before, &n.state, &n.dims, period);
                self.observed_actions.insert(n.id.clone(), observed);
                let update = self.tracker.observe(&n.id, &observed, &self.planner.config.belief, &self.planner.model.actions);
                if self.setup.trace {
                    record = UpdateRecord::of(&update, observed, n, &scene);
                }
                update
            });
            seen.insert(n.id.clone(), n.state);
            let p0 = self.tracker.belief(&n.id).p0;
            let history = self.episode.beliefs.entry(n.id.clone()).or_insert_with(|| BeliefHistory {
                kind: n.kind.clone(),
                first_seen_s: t,
                last_seen_s: t,
                p0: vec![(t, p0)],
                updates: 0,
                final_p0: p0,
                log: vec![],
            });
            history.log.extend(record);
            if update.is_some_and(|u| u.winner.is_some()) {
                history.updates += 1;
            }
            if history.final_p0 != p0 {
                history.p0.push((t, p0));
            }
            history.last_seen_s = t;
            history.final_p0 = p0;
        }
        self.seen_at_last_decision = seen;
    }

    fn ego_agent(&self) -> Agent {
        let r = &self.planner.config.reward;
        Agent {
            state: self.ego,
            dims: self.dims,
            zones: ZoneShape::new(&self.dims, r),
            objective: Objective { target_lane: self.setup.target_lane, x_ref: self.ego.x + r.lookahead_m, v_ref: r.v_ref_kmh / 3.6 },
        }
    }

    fn neighbours(&self, sensing: &Sensing) -> Vec<Neighbour> {
        let r = &self.planner.config.reward;
        sensing
            .neighbours
            .iter()
            .map(|n| {
                let v_ref = match self.setup.neighbour_speed_ref {
                    NeighbourSpeedRef::Legislated => r.v_ref_kmh / 3.6,
                    NeighbourSpeedRef::Observed => n.state.v,
                };
                let objective = Objective { target_lane: self.road.lane_of(n.state.y), x_ref: n.state.x + r.lookahead_m, v_ref };
                let agent = Agent { state: n.state, dims: n.dims, zones: ZoneShape::new(&n.dims, r), objective };
                Neighbour { id: n.id.clone(), agent, belief: self.tracker.belief(&n.id), signalling: n.signalling }
            })
            .collect()
    }

    fn observe_step(&mut self, now: f64, ego_obs: &Observed, neighbours: &[Observed]) {
        let ego_obs = Observed { state: self.ego, ..ego_obs.clone() };
        self.measures.observe(&self.road, &ego_obs, neighbours, self.dt);
        self.watch.observe(now, &self.ego);
        let body = self.ego.body(&self.dims);
        if self.off_road_at_s.is_none() && self.road.is_off_road(&body) {
            self.off_road_at_s = Some(now);
        }
        for n in neighbours {
            if intersects_obb_obb(&body, &n.state.body(&n.dims)) {
                self.record_collision(Collision {
                    time_s: now,
                    a: self.setup.ego_id.clone(),
                    b: n.id.clone(),
                    x_m: Some(self.ego.x),
                    source: CollisionSource::Geometry,
                });
            }
        }
        self.taxonomy.observe(now, &self.ego, neighbours);
    }

    /// Keep the first occurrence of each pair per judge.
    fn record_collision(&mut self, c: Collision) {
        let same = |o: &Collision| o.source == c.source && ((o.a == c.a && o.b == c.b) || (o.a == c.b && o.b == c.a));
        if !self.collisions.iter().any(same) {
            self.taxonomy.collided(&c);
            self.collisions.push(c);
        }
    }

    fn finish(mut self, end: EndReason) -> Result<Episode> {
        let ego = &self.setup.ego_id;
        let o = &mut self.episode.outcome;
        o.end = end;
        o.end_time_s = self.sim.time();
        o.lane_change = self.watch.completed();
        o.collided_geometry = self.collisions.iter().any(|c| c.source == CollisionSource::Geometry && c.involves(ego));
        o.collided = self.judge_saw_ego_collide;
        o.collisions = self.collisions;
        o.ego_collisions = self.taxonomy.finish(o.lane_change.as_ref());
        o.off_road_at_s = self.off_road_at_s;
        self.episode.measures = self.measures.summary();
        Ok(self.episode)
    }
}
