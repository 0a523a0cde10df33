//! The control loop between a simulator and the planner: observe, estimate, plan,
//! command, record. Written once against [`Simulator`], it runs on the kinematic
//! backend and on SUMO alike.
//!
//! Every simulation step the ego's bicycle model is integrated under the held action
//! and the ego is placed at the result; every decision period the loop infers each
//! neighbour's last action, updates the beliefs, predicts, and decides.

pub mod belief_log;
mod controller;
pub mod metrics;
pub mod taxonomy;
mod trace;

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use serde::{Deserialize, Serialize};

pub use belief_log::UpdateRecord;
pub use controller::Controller;
pub use metrics::{LaneChange, Latency, Measures};
pub use taxonomy::{CollisionKind, CollisionPhase, EgoCollision, GapSample};
pub use trace::{TraceDecision, TraceForecast, TraceNeighbour, TraceRow};

use crate::game::Agent;
use crate::game::belief::BeliefUpdate;
use crate::geometry::{Road, intersects_obb_obb};
use crate::model::{Action, ActionKind, VehicleDims, VehicleState, step};
use crate::planner::{Decision, Neighbour, Planner, Strategy};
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
    /// By the caller, an action per decision ([`Session::decision_step`]); the beliefs are
    /// updated as adaptive's are, and with `advice` every decision also asks what nominal,
    /// adaptive and robust would choose ([`Session::advice`]).
    External {
        /// Also decide as nominal and robust would (adaptive's decision is always made).
        advice: bool,
    },
}

impl fmt::Display for EgoStrategy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EgoStrategy::Planner(s) => f.write_str(s.name()),
            EgoStrategy::Sumo => f.write_str("sumo"),
            EgoStrategy::Fixed(_) => f.write_str("fixed"),
            EgoStrategy::External { .. } => f.write_str("external"),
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

/// How a [`Session`] stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Standing {
    /// Either judge has seen the ego collide.
    pub collided: bool,
    /// The ego's body has left the road.
    pub off_road: bool,
    /// The lane change is done.
    pub lane_changed: bool,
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
    Session::start(Box::new(sim), planner.clone(), setup.clone())?.run()
}

/// One run of the loop, driven a simulation step at a time: [`run_episode`] runs it to the
/// end; with [`EgoStrategy::External`] the caller chooses the ego's action at every decision
/// ([`Session::decision_step`]), as the Python package's Gymnasium environment does.
pub struct Session<'a> {
    sim: Box<dyn Simulator + 'a>,
    planner: Planner,
    setup: EpisodeSetup,
    t0: f64,
    k: u64,
    max_steps: u64,
    sensing: Sensing,
    external: ActionKind,
    advice: Vec<(Strategy, ActionKind)>,
    prepared: Option<(u64, TraceDecision)>,
    ended: Option<EndReason>,
    road: Road,
    dt: f64,
    steps_per_decision: u64,
    dims: VehicleDims,
    ego: VehicleState,
    held: Action,
    held_kind: Option<ActionKind>,
    controller: Controller,
    watch: LaneChangeWatch,
    measures: MeasureAccumulator,
    collisions: Vec<Collision>,
    taxonomy: Taxonomy,
    judge_saw_ego_collide: bool,
    off_road_at_s: Option<f64>,
    episode: Episode,
}

impl<'a> Session<'a> {
    /// Take over the ego in `sim` (hand it to SUMO for the `sumo` strategy).
    pub fn start(mut sim: Box<dyn Simulator + 'a>, planner: Planner, setup: EpisodeSetup) -> Result<Self> {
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
        let t0 = sim.time();
        if setup.strategy == EgoStrategy::Sumo {
            sim.hand_over_ego(setup.target_lane)?;
        }
        let sensing = sim.sense()?;
        let max_steps = (setup.duration_s / dt).ceil() as u64 + 1;
        let mut session = Self {
            t0,
            k: 0,
            max_steps,
            sensing,
            external: ActionKind::Maintain,
            advice: vec![],
            prepared: None,
            ended: None,
            road: road.clone(),
            dt,
            steps_per_decision,
            dims: planner.config.dims(),
            ego: start,
            held: Action::new(0.0, 0.0),
            held_kind: None,
            controller: Controller::new(&planner),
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
        };
        session.watch.observe(t0, &session.ego);
        session.taxonomy.observe(t0, &session.ego, &session.sensing.neighbours);
        Ok(session)
    }

    /// Run to the end.
    pub fn run(mut self) -> Result<Episode> {
        loop {
            if let Some(end) = self.step()? {
                return self.finish(end);
            }
        }
    }

    /// With [`EgoStrategy::External`]: hold `action` from the decision now due until the
    /// next one (or the end, returned).
    pub fn decision_step(&mut self, action: ActionKind) -> Result<Option<EndReason>> {
        if !matches!(self.setup.strategy, EgoStrategy::External { .. }) {
            return Err(Error::invalid("decision step", format!("the ego is driven by {}, not from outside", self.setup.strategy)));
        }
        self.external = action;
        loop {
            if let Some(end) = self.step()? {
                return Ok(Some(end));
            }
            if self.k % self.steps_per_decision == 0 {
                return Ok(None);
            }
        }
    }

    /// Simulation time now (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// Time since the loop took over the ego (s).
    #[must_use]
    pub fn elapsed_s(&self) -> f64 {
        self.sim.time() - self.t0
    }

    /// Simulation steps per decision period.
    #[must_use]
    pub fn steps_per_decision(&self) -> u64 {
        self.steps_per_decision
    }

    /// The ego's state now (road frame).
    #[must_use]
    pub fn ego(&self) -> VehicleState {
        self.ego
    }

    /// The vehicles the ego senses now.
    #[must_use]
    pub fn sensed(&self) -> &[Observed] {
        &self.sensing.neighbours
    }

    /// The road (road frame).
    #[must_use]
    pub fn road(&self) -> &Road {
        &self.road
    }

    /// The planner.
    #[must_use]
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// What the loop was asked.
    #[must_use]
    pub fn setup(&self) -> &EpisodeSetup {
        &self.setup
    }

    /// The beliefs over the vehicles in sight.
    #[must_use]
    pub fn beliefs(&self) -> &crate::game::BeliefTracker {
        self.controller.tracker()
    }

    /// With [`EgoStrategy::External`], what the strategies would have chosen at the last
    /// decision (adaptive always; nominal and robust with `advice`).
    #[must_use]
    pub fn advice(&self) -> &[(Strategy, ActionKind)] {
        &self.advice
    }

    /// How the run stands: whether either judge has seen the ego collide, the ego left the
    /// road, and the lane change is done.
    #[must_use]
    pub fn standing(&self) -> Standing {
        let ego = &self.setup.ego_id;
        Standing {
            collided: self.judge_saw_ego_collide || self.collisions.iter().any(|c| c.involves(ego)),
            off_road: self.off_road_at_s.is_some(),
            lane_changed: self.watch.completed().is_some(),
        }
    }

    /// One simulation step (a decision first, when one is due); the end, when the run ends
    /// (and again, without stepping, on every call after it).
    pub fn step(&mut self) -> Result<Option<EndReason>> {
        if let Some(end) = self.ended {
            return Ok(Some(end));
        }
        let end = self.advance_one()?;
        self.ended = end;
        Ok(end)
    }

    fn advance_one(&mut self) -> Result<Option<EndReason>> {
        // Bounded by construction, not only by the clock: a step more than the duration holds.
        if self.k > self.max_steps {
            return Ok(Some(EndReason::TimeLimit));
        }
        let t = self.sim.time();
        let k = self.k;
        let sensing = std::mem::take(&mut self.sensing);
        let decision = if k % self.steps_per_decision == 0 { self.decide(t, &sensing, k / self.steps_per_decision) } else { Ok(None) };
        // What was sensed stays the session's until the next sensing (an end before it keeps it).
        self.sensing = sensing;
        let decision = decision?;
        if self.setup.trace {
            self.episode.trace.push(trace::row(
                t,
                &self.ego,
                self.held_kind,
                &self.sensing,
                self.controller.tracker(),
                decision,
                self.controller.observed_actions(),
            ));
        }
        if self.setup.strategy != EgoStrategy::Sumo {
            self.ego = step(&self.ego, self.held, &self.dims, &self.planner.model.limits, self.dt);
            self.sim.place_ego(&self.ego)?;
        }
        let report = self.sim.advance()?;
        self.k += 1;
        let now = self.sim.time();
        for c in report.collisions {
            self.judge_saw_ego_collide |= c.involves(&self.setup.ego_id);
            self.record_collision(c);
        }
        match report.ego {
            EgoPresence::Present => {}
            EgoPresence::Arrived => return Ok(Some(EndReason::EgoArrived)),
            EgoPresence::Removed | EgoPresence::Pending => return Ok(Some(EndReason::EgoRemoved)),
        }
        self.sensing = self.sim.sense()?;
        let Some(ego_obs) = self.sensing.ego.clone() else { return Ok(Some(EndReason::EgoRemoved)) };
        if self.setup.strategy == EgoStrategy::Sumo {
            self.ego = ego_obs.state;
        }
        let neighbours = std::mem::take(&mut self.sensing.neighbours);
        self.observe_step(now, &ego_obs, &neighbours);
        self.sensing.neighbours = neighbours;
        if self.setup.stop_on_collision && self.judge_saw_ego_collide {
            return Ok(Some(EndReason::Collision));
        }
        if self.setup.end_x_m.is_some_and(|x| self.ego.x >= x) {
            return Ok(Some(EndReason::SectionEnd));
        }
        if now - self.t0 >= self.setup.duration_s - 1e-9 {
            return Ok(Some(EndReason::TimeLimit));
        }
        Ok(None)
    }

    /// One decision at time `t`; returns what the trace shows of it.
    fn decide(&mut self, t: f64, sensing: &Sensing, index: u64) -> Result<Option<TraceDecision>> {
        match &self.setup.strategy {
            EgoStrategy::Sumo => Ok(None),
            EgoStrategy::Fixed(seq) => {
                let kind = seq.get(index as usize).or(seq.last()).copied().unwrap_or(ActionKind::Maintain);
                self.hold(t, kind);
                Ok(None)
            }
            &EgoStrategy::Planner(strategy) => {
                let (d, neighbours, latency_ms) = self.plan(t, sensing, strategy)?;
                self.hold(t, d.action);
                let p0: Vec<(String, f64)> = neighbours.iter().map(|n| (n.id.clone(), n.belief.p0)).collect();
                let plan: Vec<VehicleState> = std::iter::once(self.ego).chain(d.trajectory.iter().copied()).collect();
                self.sim.show(&SceneView { p0: &p0, action: d.action, plan: &plan })?;
                Ok(Some(TraceDecision::of(&d, latency_ms)))
            }
            EgoStrategy::External { .. } => {
                let decision = match self.prepared.take() {
                    Some((k, decision)) if k == self.k => decision,
                    _ => self.think(t, sensing)?,
                };
                self.hold(t, self.external);
                Ok(Some(decision))
            }
        }
    }

    /// With [`EgoStrategy::External`]: the beliefs updated and the strategies' decisions
    /// made for the decision now due, so that [`Session::advice`] and [`Session::beliefs`]
    /// are those of the scene the caller chooses in; the decision step then only applies the
    /// caller's action. Does nothing between decisions or when already done.
    pub fn prepare_decision(&mut self) -> Result<()> {
        let due = matches!(self.setup.strategy, EgoStrategy::External { .. }) && self.k % self.steps_per_decision == 0;
        if !due || self.prepared.as_ref().is_some_and(|(k, _)| *k == self.k) {
            return Ok(());
        }
        let sensing = std::mem::take(&mut self.sensing);
        let decision = self.think(self.sim.time(), &sensing);
        self.sensing = sensing;
        self.prepared = Some((self.k, decision?));
        Ok(())
    }

    /// An external decision's thinking: adaptive's decision (which the beliefs' next update
    /// is compared against) and, with `advice`, nominal's and robust's.
    fn think(&mut self, t: f64, sensing: &Sensing) -> Result<TraceDecision> {
        let (d, neighbours, latency_ms) = self.plan(t, sensing, Strategy::Adaptive)?;
        self.advice = vec![(Strategy::Adaptive, d.action)];
        if matches!(self.setup.strategy, EgoStrategy::External { advice: true }) {
            let ego = self.ego_agent();
            for strategy in [Strategy::Nominal, Strategy::Robust] {
                self.advice.push((strategy, self.planner.decide(strategy, &self.road, &ego, &neighbours)?.action));
            }
        }
        Ok(TraceDecision::of(&d, latency_ms))
    }

    /// Update the beliefs from what was sensed and decide as `strategy`: the decision, the
    /// neighbours it was made among, and its wall time (ms).
    fn plan(&mut self, t: f64, sensing: &Sensing, strategy: Strategy) -> Result<(Decision, Vec<Neighbour>, f64)> {
        let observations = self.controller.observe(&self.planner, &sensing.neighbours);
        self.record_beliefs(t, sensing, &observations);
        let neighbours = self.controller.neighbours(&self.planner, &self.road, self.setup.neighbour_speed_ref, &sensing.neighbours);
        let ego = self.ego_agent();
        let started = Instant::now();
        let d = self.controller.decide(&self.planner, strategy, &self.road, &ego, &neighbours)?;
        let latency_ms = started.elapsed().as_secs_f64() * 1e3;
        self.episode.latency_ms.push(latency_ms);
        Ok((d, neighbours, latency_ms))
    }

    /// Hold `kind` from decision time `t` to the next decision.
    fn hold(&mut self, t: f64, kind: ActionKind) {
        let actions = self.planner.model.on_road(&self.road).actions;
        self.held = actions.at(kind, &self.ego, &self.dims, self.planner.model.dt);
        self.held_kind = Some(kind);
        self.episode.actions.push((t, kind));
    }

    /// Keep each sensed neighbour's belief history (and, with a trace, every comparison).
    fn record_beliefs(&mut self, t: f64, sensing: &Sensing, observations: &[Option<(Action, BeliefUpdate)>]) {
        let scene = belief_log::Scene {
            time_s: t,
            neighbours: &sensing.neighbours,
            ego: self.ego,
            ego_length_m: self.dims.length,
            road: &self.road,
        };
        for (n, observation) in sensing.neighbours.iter().zip(observations) {
            let p0 = self.controller.tracker().belief(&n.id).p0;
            let history = self.episode.beliefs.entry(n.id.clone()).or_insert_with(|| BeliefHistory {
                kind: n.kind.clone(),
                first_seen_s: t,
                last_seen_s: t,
                p0: vec![(t, p0)],
                updates: 0,
                final_p0: p0,
                log: vec![],
            });
            if let Some((observed, update)) = observation {
                if self.setup.trace {
                    history.log.extend(UpdateRecord::of(update, *observed, n, &scene));
                }
                if update.winner.is_some() {
                    history.updates += 1;
                }
            }
            if history.final_p0 != p0 {
                history.p0.push((t, p0));
            }
            history.last_seen_s = t;
            history.final_p0 = p0;
        }
    }

    fn ego_agent(&self) -> Agent {
        Controller::ego_agent(&self.planner, self.ego, self.dims, self.setup.target_lane)
    }

    fn observe_step(&mut self, now: f64, ego_obs: &Observed, neighbours: &[Observed]) {
        let ego_obs = Observed { state: self.ego, ..ego_obs.clone() };
        self.measures.observe(&self.road, &ego_obs, neighbours, self.dt);
        self.watch.observe(now, &self.ego);
        if self.off_road_at_s.is_none() && self.road.is_off_road(&self.ego.body(&self.dims)) {
            self.off_road_at_s = Some(now);
        }
        // The geometric judge: each car's body as its own model keeps it (`Observed::body`).
        let body = ego_obs.body();
        for n in neighbours {
            if intersects_obb_obb(&body, &n.body()) {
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

    /// End the run for `end` and return what it produced.
    pub fn finish(mut self, end: EndReason) -> Result<Episode> {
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
