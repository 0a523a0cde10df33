//! The SUMO backend of the [`Simulator`] trait: a scenario placed on a SUMO network,
//! driven through the libsumo bridge ([`super::sumo`]), seen in the road frame of the
//! ego's route.
//!
//! The road frame runs along the centre line of the route's rightmost through lane (lanes
//! counted by where they lead where the lane count changes, see [`route_geometry`]); `x` is
//! the distance along it minus the scenario's origin and `y` the lateral offset from
//! the road's right edge. Remote-controlled vehicles (the ego, and the level-k humans
//! of the `paper` scenario) are placed every step with `moveToXY` and their speed set,
//! with speed and lane-change modes 0; everyone else is a SUMO driver. Per step the
//! backend makes one context-subscription read, one collision-list read, and the
//! placement calls: no per-vehicle reads in the hot loop.

use std::path::PathBuf;

use super::levelk::{EgoAsSeen, LevelKDrivers, LevelKSpec};
use super::sumo::{Collision as SumoCollision, Context, Departure, Pose, StartOptions, Sumo, VehicleReading};
use super::view::{action_colour, p0_colour, SceneView, PLAN_COLOUR};
use super::{Collision, CollisionSource, EgoPresence, LaneStart, Observed, Sensing, Simulator, StepReport};
use crate::game::safety::SafeGaps;
use crate::game::Level;
use crate::geometry::{LaneSpan, Road, RoadFrame, Vec2, WorldPose, UNBOUNDED_M};
use crate::model::{VehicleDims, VehicleState};
use crate::{Error, Result};

/// SUMO's default lane-change mode (1621) without its keep-right changes, so that the
/// baseline ego does not drift back once it is in the target lane: strategic,
/// cooperative and speed-gain changes when they do not conflict with the request,
/// respecting others' speed and gaps, sublane moves.
const BASELINE_LANE_CHANGE_MODE: u32 = 0b0110_0001_0101;
/// How long each lane-change request lasts (s): SUMO centres the vehicle in the new
/// lane only once the request is over, so it is renewed while the ego is not there yet.
const LANE_CHANGE_REQUEST_S: f64 = 3.0;
/// The lane-change mode of an ego that announces its lane change: SUMO's lane-change
/// model follows requests (respecting others' gaps) and its strategic and cooperative
/// wishes where they do not conflict, in sublanes; speed and position stay the planner's.
const ANNOUNCE_LANE_CHANGE_MODE: u32 = 0b0110_0000_0101;
/// How often an announced lane change is asked for again (s).
const ANNOUNCE_PERIOD_S: f64 = 1.0;
/// SUMO's default speed mode (every safety check on).
const DEFAULT_SPEED_MODE: u32 = 31;

/// The id of the ego's plan line in `sumo-gui`.
const PLAN_LINE: &str = "lanegame.plan";

/// The live view's zoom (per cent): about 250 m across a 1000-pixel window.
const GUI_ZOOM: f64 = 1500.0;

/// A SUMO driver placed at the start of a scenario (the humans of `paper_sumo`).
#[derive(Debug, Clone, PartialEq)]
pub struct SumoDriverStart {
    /// Vehicle id.
    pub id: String,
    /// SUMO vehicle type.
    pub type_id: String,
    /// Its start.
    pub start: LaneStart,
}

/// Random traffic from flows on every lane, and when to insert the ego into it.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowTraffic {
    /// Vehicles per hour per lane of the generated flows; `None`: none generated, the
    /// config's own traffic runs as it is.
    pub density_veh_h_lane: Option<f64>,
    /// Share of `aggressive` drivers; the rest are `cautious`.
    pub aggressive_share: f64,
    /// Simulated time before the ego is inserted (s).
    pub warmup_s: f64,
    /// Where the ego is inserted (road-frame x, m).
    pub insert_x_m: f64,
    /// Length of the section after the insertion point within which the lane change counts (m).
    pub section_m: f64,
    /// Lane the ego is inserted in (frame lane: -1 an on-ramp's or acceleration lane).
    pub insert_lane: i32,
    /// The route of the generated flows (`None`: the ego's).
    pub traffic_route: Option<String>,
    /// Longest wait for a free spot (s).
    pub insert_timeout_s: f64,
    /// Until when the flows insert vehicles (s).
    pub end_s: f64,
    /// With `Some`, the ego is inserted only where both safe-distance rules hold at the
    /// speed of the vehicle ahead (at most `v_max`), counting every vehicle whose body
    /// reaches into the lane, where it will be when the ego is placed a step later; with
    /// `None`, where a 1 s headway (at least 10 m) is free on each side of the lane's
    /// centre-line vehicles, at their mean speed.
    pub safe_insertion: Option<SafeInsertion>,
}

/// The safe-distance rules a flow insertion respects (see [`FlowTraffic::safe_insertion`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeInsertion {
    /// The rules (both on).
    pub rules: SafeGaps,
    /// The ego's top speed (m/s).
    pub v_max: f64,
}

/// Everything the SUMO backend needs to set a scenario up.
#[derive(Debug, Clone)]
pub struct SumoSetup {
    /// The `.sumocfg` to start.
    pub config: PathBuf,
    /// The route of every scenario vehicle; the road frame runs along it.
    pub route: String,
    /// Route distance of the scenario's `x = 0` (m).
    pub origin_m: f64,
    /// Extra SUMO options.
    pub extra_args: Vec<String>,
    /// SUMO's `--seed`.
    pub seed: u64,
    /// Folder for SUMO's FCD and collision outputs, if wanted.
    pub outputs: Option<PathBuf>,
    /// Folder for generated files (flow routes).
    pub work_dir: PathBuf,
    /// The ego's id.
    pub ego_id: String,
    /// The ego's SUMO vehicle type.
    pub ego_type: String,
    /// The modelled car's size (with `ego_size_from_type`, only its axle distances count).
    pub ego_dims: VehicleDims,
    /// Take the ego's length and width from its SUMO type; otherwise the type must have
    /// `ego_dims`'s size.
    pub ego_size_from_type: bool,
    /// Vehicle types the scenario gives a ground truth for (`sumo.driver_levels`); each
    /// must be a type of the loaded files.
    pub truth_types: Vec<String>,
    /// Ask SUMO's lane-change model of the remote-controlled ego for the change to the
    /// target lane while it is out of it (`sumo.announce_lane_change`).
    pub announce_lane_change: bool,
    /// The ego's start (`paper` kinds); `None` for `flow`.
    pub ego_start: Option<LaneStart>,
    /// The lane the ego is heading for (what level-k humans assume of it).
    pub ego_target_lane: u32,
    /// Remote-controlled level-k humans (`paper`).
    pub level_k: Option<LevelKSpec>,
    /// SUMO drivers placed at the start (`paper_sumo`).
    pub sumo_drivers: Vec<SumoDriverStart>,
    /// Random flow traffic (`flow`).
    pub flow: Option<FlowTraffic>,
    /// Sensor range around the ego (m).
    pub sensor_radius_m: f64,
    /// The scenario file, named in errors about its starts.
    pub scenario_file: String,
    /// The decision period (s): a whole number of SUMO steps.
    pub decision_period_s: f64,
    /// The ego's top speed (m/s), compared with the lane speed limits.
    pub ego_v_max_mps: f64,
    /// How long the run lasts after the ego starts (s).
    pub duration_s: f64,
    /// Run in `sumo-gui` with the ego's view drawn ([`Simulator::show`]), if set.
    pub gui: Option<GuiSetup>,
}

/// The live view in `sumo-gui`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GuiSetup {
    /// A screenshot of the view at the end of the run (PNG), if wanted.
    pub screenshot: Option<PathBuf>,
}

/// What the live view has drawn so far.
#[derive(Debug)]
struct GuiState {
    setup: GuiSetup,
    /// The view follows the ego and the plan line exists.
    started: bool,
}

/// A SUMO backend ready to run, or the reason the ego never got in.
#[derive(Debug)]
pub enum Started {
    /// The ego is in the simulation.
    Ready(Box<SumoWorld>),
    /// No free spot for the ego within the timeout.
    EgoNotInserted {
        /// How long it waited (s).
        waited_s: f64,
    },
}

/// A scenario running in SUMO.
#[derive(Debug)]
pub struct SumoWorld {
    sumo: Sumo,
    frame: RoadFrame,
    road: Road,
    edges: Vec<(String, f64)>,
    lane_offsets: Vec<i32>,
    origin_m: f64,
    ego_id: String,
    ego_dims: VehicleDims,
    ego_target_lane: u32,
    ego_remote: bool,
    handover_target: Option<u32>,
    announce_target: Option<u32>,
    ego_now: VehicleState,
    ego_next: Option<VehicleState>,
    level_k: Option<LevelKDrivers>,
    context: Context,
    arrived: bool,
    time_s: f64,
    collisions: Vec<SumoCollision>,
    warnings: Vec<String>,
    gui: Option<GuiState>,
}

impl SumoWorld {
    /// Start SUMO and set the scenario up, up to the moment the ego is in.
    pub fn start(setup: SumoSetup) -> Result<Started> {
        if !setup.config.is_file() {
            return Err(Error::invalid("SUMO config", format!("{} does not exist", setup.config.display())));
        }
        let mut options = StartOptions::config(&setup.config).with_seed(setup.seed).with_args(setup.extra_args.iter().cloned()).with_gui(setup.gui.is_some());
        if let Some(flow) = setup.flow.as_ref().filter(|f| f.density_veh_h_lane.is_some()) {
            let routes = setup.work_dir.join("flow.rou.xml");
            crate::experiment::record::write_atomic(&routes, flow_route_file(&options, &setup.route, flow)?.as_bytes())?;
            options = options.with_routes(routes);
        }
        if let Some(dir) = &setup.outputs {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
            let path = |name: &str| dir.join(name).display().to_string();
            options = options.with_args(["--fcd-output".into(), path("fcd.xml"), "--collision-output".into(), path("collisions.xml")]);
        }
        let sumo = Sumo::start(&options)?;
        let setup = SumoSetup { ego_dims: check_types(&sumo, &setup)?, ..setup };
        let geometry = route_geometry(&sumo, &setup.route)?;
        let warnings = check_starts(&setup, &geometry, &route_profile(&sumo, &setup.route)?)?;
        let step = sumo.step_length_s();
        if super::levelk::steps_per_decision(setup.decision_period_s, step).is_err() {
            let reason = format!("{} s is not a whole number of SUMO steps of {step} s", setup.decision_period_s);
            return Err(Error::config(&setup.scenario_file, "core.timing.decision_period_s", reason));
        }
        let level_k = setup.level_k.as_ref().map(|k| k.build(geometry.road.clone(), sumo.step_length_s())).transpose()?;
        // The road in scenario coordinates: its stretches from the scenario's origin.
        let mut road = geometry.road;
        for span in &mut road.spans {
            span.from_x -= setup.origin_m;
            span.to_x -= setup.origin_m;
        }
        let mut world = SumoWorld {
            frame: geometry.frame,
            road,
            edges: geometry.edges,
            lane_offsets: geometry.lane_offsets,
            origin_m: setup.origin_m,
            ego_id: setup.ego_id.clone(),
            ego_dims: setup.ego_dims,
            ego_target_lane: setup.ego_target_lane,
            ego_remote: true,
            handover_target: None,
            announce_target: setup.announce_lane_change.then_some(setup.ego_target_lane),
            ego_now: VehicleState::new(0.0, 0.0, 0.0, 0.0),
            ego_next: None,
            level_k,
            context: Context::default(),
            arrived: false,
            time_s: sumo.time_s()?,
            collisions: vec![],
            warnings,
            gui: setup.gui.clone().map(|setup| GuiState { setup, started: false }),
            sumo,
        };
        let ego_start = match (&setup.flow, setup.ego_start) {
            (Some(flow), _) => match world.insert_into_flow(flow)? {
                Some(state) => state,
                None => return Ok(Started::EgoNotInserted { waited_s: flow.insert_timeout_s }),
            },
            (None, Some(start)) => start.state(&world.road),
            (None, None) => return Err(Error::invalid("scenario", "no ego start and no flow to insert the ego into")),
        };
        if !world.place_scenario(&setup, ego_start)? {
            return Ok(Started::EgoNotInserted { waited_s: setup.flow.as_ref().map_or(0.0, |f| f.insert_timeout_s) });
        }
        Ok(Started::Ready(Box::new(world)))
    }

    /// Add the scenario's vehicles, place the remote-controlled ones and step once so that
    /// everyone is in; subscribe to the ego's surroundings. `false` when SUMO did not
    /// take the ego.
    fn place_scenario(&mut self, setup: &SumoSetup, ego_start: VehicleState) -> Result<bool> {
        let route = setup.route.clone();
        self.add_remote(&self.ego_id.clone(), &setup.ego_type, &route, &ego_start)?;
        self.ego_now = ego_start;
        if let Some(drivers) = self.level_k.take() {
            for d in &drivers.drivers {
                self.add_remote(&d.id, &setup.ego_type, &route, &d.state)?;
            }
            self.level_k = Some(drivers);
        }
        for d in &setup.sumo_drivers {
            // A route from the edge it starts on, and its front bumper's place on that edge.
            let state = d.start.state(&self.road);
            let front = state.x + self.origin_m + 0.5 * self.ego_dims.length;
            let k = self.edges.iter().rposition(|(_, start)| *start <= front).unwrap_or(0);
            let own_route = format!("{}_route", d.id);
            let tail: Vec<&str> = self.edges[k..].iter().map(|(e, _)| e.as_str()).collect();
            self.sumo.add_route(&own_route, &tail)?;
            let departure = Departure { lane: self.sumo_index(k, i64::from(d.start.lane)), pos_m: (front - self.edges[k].1).max(0.0), speed_mps: state.v };
            self.sumo.add_vehicle(&d.id, &own_route, &d.type_id, departure)?;
        }
        if self.announce_target.is_some() {
            self.sumo.set_lane_change_mode(&self.ego_id.clone(), ANNOUNCE_LANE_CHANGE_MODE)?;
        }
        self.sumo.subscribe_context(&self.ego_id, setup.sensor_radius_m)?;
        self.sumo.step()?;
        self.after_step()?;
        for d in &setup.sumo_drivers {
            if !self.context.neighbours.iter().any(|n| n.id == d.id) {
                return Err(Error::invalid(format!("SUMO driver {}", d.id), "SUMO did not insert it at its start (place blocked or off the route)"));
            }
        }
        Ok(self.context.ego.is_some())
    }

    /// What the checks of the scenario against the network found worth saying: an ego far
    /// slower than the lane speed limits, a run that may reach the end of the route.
    #[must_use]
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The ego's size in this run (its SUMO type's unless the scenario says otherwise).
    #[must_use]
    pub fn ego_dims(&self) -> VehicleDims {
        self.ego_dims
    }

    /// Add a remote-controlled vehicle and place it at `state`.
    fn add_remote(&mut self, id: &str, type_id: &str, route: &str, state: &VehicleState) -> Result<()> {
        let lane = self.sumo_index(0, self.road.lane_at(state.x, state.y));
        self.sumo.add_vehicle(id, route, type_id, Departure { lane, pos_m: 0.0, speed_mps: state.v })?;
        self.sumo.set_speed_mode(id, 0)?;
        self.sumo.set_lane_change_mode(id, 0)?;
        self.command(id, state)
    }

    /// Place a remote-controlled vehicle at a road-frame state for the next step.
    fn command(&mut self, id: &str, state: &VehicleState) -> Result<()> {
        let w = self.to_world(state);
        let front = w.position + Vec2::new(w.heading.cos(), w.heading.sin()) * (0.5 * self.ego_dims.length);
        self.sumo.move_to_xy(id, Pose { x_m: front.x, y_m: front.y, angle_deg: nav_degrees(w.heading) })?;
        self.sumo.set_speed(id, w.speed)
    }

    /// Warm the flow up, then wait for a gap in the insertion lane near the insertion
    /// point; `None` if none opens within the timeout.
    fn insert_into_flow(&mut self, flow: &FlowTraffic) -> Result<Option<VehicleState>> {
        // Both waits are counted in SUMO steps (one more than the time needs), so that they
        // end by construction whatever the clock does.
        let step = self.sumo.step_length_s();
        let steps = |s: f64| (s / step).ceil().max(0.0) as u64 + 1;
        for _ in 0..steps(flow.warmup_s - self.time_s) {
            if self.time_s >= flow.warmup_s - 1e-9 {
                break;
            }
            self.sumo.step()?;
            self.time_s = self.sumo.time_s()?;
        }
        let deadline = self.time_s + flow.insert_timeout_s;
        for _ in 0..steps(flow.insert_timeout_s) {
            if let Some(state) = self.find_gap(flow)? {
                return Ok(Some(state));
            }
            if self.time_s >= deadline - 1e-9 {
                break;
            }
            self.sumo.step()?;
            self.time_s = self.sumo.time_s()?;
        }
        Ok(None)
    }

    /// The point nearest the insertion point in a gap of the insertion lane that is long
    /// enough for the ego (see [`FlowTraffic::safe_insertion`]), within 150 m of it.
    fn find_gap(&self, flow: &FlowTraffic) -> Result<Option<VehicleState>> {
        let lane = i64::from(flow.insert_lane);
        let centre = self.road.centre_of(lane);
        let step = self.sumo.step_length_s();
        let mut in_lane: Vec<(f64, f64, f64)> = Vec::new();
        for id in self.sumo.vehicle_ids()? {
            let r = self.sumo.vehicle(&id)?;
            if let Some(o) = self.observe(&r, String::new()) {
                let inside = match &flow.safe_insertion {
                    Some(safe) => (o.state.y - centre).abs() < 0.5 * (o.dims.width + self.ego_dims.width) + safe.rules.lateral_margin_m,
                    None => self.road.lane_at(o.state.x, o.state.y) == lane,
                };
                if inside && (o.state.x - flow.insert_x_m).abs() < 300.0 {
                    // The ego is placed at the end of the coming step: where will they be?
                    let ahead_by = if flow.safe_insertion.is_some() { o.state.v * step } else { 0.0 };
                    in_lane.push((o.state.x + ahead_by, o.state.v, o.dims.length));
                }
            }
        }
        in_lane.sort_by(|a, b| a.0.total_cmp(&b.0));
        let lo = (f64::NEG_INFINITY, f64::NAN, 0.0);
        let hi = (f64::INFINITY, f64::NAN, 0.0);
        let bounded: Vec<_> = std::iter::once(lo).chain(in_lane).chain(std::iter::once(hi)).collect();
        let mut best: Option<(f64, VehicleState)> = None;
        for w in bounded.windows(2) {
            let (behind, ahead) = (w[0], w[1]);
            let (v, room_behind, room_ahead) = match &flow.safe_insertion {
                Some(safe) => {
                    let v = [ahead.1, behind.1].into_iter().find(|v| v.is_finite()).unwrap_or(safe.v_max).min(safe.v_max);
                    let r = &safe.rules;
                    let need = |rule: Option<crate::game::safety::GapRule>, rear: f64, front: f64| rule.map_or(0.0, |g| g.required(rear, front)) + r.min_gap_m;
                    let behind_need = if behind.1.is_finite() { need(r.cut_in, behind.1, v) } else { 0.0 };
                    let ahead_need = if ahead.1.is_finite() { need(r.ahead, v, ahead.1) } else { 0.0 };
                    (v, behind_need, ahead_need)
                }
                None => {
                    let speeds: Vec<f64> = [behind.1, ahead.1].into_iter().filter(|v| v.is_finite()).collect();
                    let v = if speeds.is_empty() { 25.0 } else { speeds.iter().sum::<f64>() / speeds.len() as f64 };
                    let clearance = (v * 1.0).max(10.0);
                    (v, clearance, clearance)
                }
            };
            // Within the route too: a pose off it would leave the ego out of the network.
            let half = 0.5 * self.ego_dims.length;
            let lo_x = (behind.0 + 0.5 * behind.2 + room_behind + half).max(half - self.origin_m);
            let hi_x = (ahead.0 - 0.5 * ahead.2 - room_ahead - half).min(self.frame.length() - half - self.origin_m);
            if lo_x > hi_x {
                continue;
            }
            let x = flow.insert_x_m.clamp(lo_x, hi_x);
            let off = (x - flow.insert_x_m).abs();
            let (lowest, highest) = self.road.lanes_at(x);
            if off < 150.0 && (lowest..=highest).contains(&lane) && best.is_none_or(|(b, _)| off < b) {
                best = Some((off, VehicleState::new(x, centre, 0.0, v)));
            }
        }
        Ok(best.map(|(_, s)| s))
    }

    /// Read what the last step left: time, collisions, arrivals, the context.
    fn after_step(&mut self) -> Result<()> {
        self.time_s = self.sumo.time_s()?;
        self.collisions = self.sumo.collisions()?;
        self.arrived |= self.sumo.arrived_ids()?.contains(&self.ego_id);
        self.context = self.sumo.context(&self.ego_id)?;
        if !self.ego_remote {
            if let Some(ego) = self.context.ego.clone() {
                if let Some(o) = self.observe(&ego, "ego".into()) {
                    self.ego_now = o.state;
                }
            }
        }
        Ok(())
    }

    /// A SUMO reading in the road frame; `None` off the frame.
    fn observe(&self, r: &VehicleReading, kind: String) -> Option<Observed> {
        let heading = (90.0 - r.angle_deg).to_radians();
        let dir = Vec2::new(heading.cos(), heading.sin());
        let centre = Vec2::new(r.x_m, r.y_m) - dir * (0.5 * r.length_m);
        let (f, psi, v) = self.frame.pose_to_frame(&WorldPose { position: centre, heading, speed: r.speed_mps })?;
        let state = VehicleState::new(f.s - self.origin_m, f.d + 0.5 * self.road.lane_width, psi, v);
        Some(Observed { id: r.id.clone(), state, dims: VehicleDims::with_size(r.length_m, r.width_m), kind, signalling: None })
    }

    /// A neighbour as the ego's sensors see it, with its ground-truth kind (its level when
    /// remote-controlled, else its SUMO type) and its turn signal, unless it is a
    /// remote-controlled driver (which SUMO does not signal for).
    fn observe_neighbour(&self, r: &VehicleReading) -> Option<Observed> {
        let level = self.level_k.as_ref().and_then(|k| k.drivers.iter().find(|d| d.id == r.id)).map(|d| d.level);
        let kind = match level {
            Some(Level::Level0) => "level0".into(),
            Some(Level::Level1) => "level1".into(),
            None => r.type_id.clone(),
        };
        let signalling = level.is_none().then(|| r.turn_signal_on());
        self.observe(r, kind).map(|o| Observed { signalling, ..o })
    }

    /// Close SUMO now (also done on drop).
    pub fn close(mut self) -> Result<()> {
        if let Some(path) = self.gui.as_ref().and_then(|g| g.setup.screenshot.clone()) {
            self.sumo.screenshot(&path)?;
            self.sumo.step()?;
        }
        self.sumo.close()
    }

    /// A road-frame state in network coordinates (the frame runs along the rightmost
    /// through lane's centre line, from the scenario's origin).
    fn to_world(&self, state: &VehicleState) -> WorldPose {
        self.frame.pose_to_world(state.x + self.origin_m, state.y - 0.5 * self.road.lane_width, state.psi, state.v)
    }
}

impl Simulator for SumoWorld {
    fn step_length(&self) -> f64 {
        self.sumo.step_length_s()
    }

    fn show(&mut self, view: &SceneView) -> Result<()> {
        let Some(started) = self.gui.as_ref().map(|g| g.started) else { return Ok(()) };
        for (id, p0) in view.p0 {
            self.sumo.set_color(id, p0_colour(*p0))?;
        }
        self.sumo.set_color(&self.ego_id, action_colour(view.action))?;
        let line: Vec<(f64, f64)> = view.plan.iter().map(|s| self.to_world(s).position).map(|p| (p.x, p.y)).collect();
        if started {
            return self.sumo.move_line(PLAN_LINE, &line);
        }
        self.sumo.follow(&self.ego_id, GUI_ZOOM)?;
        self.sumo.add_line(PLAN_LINE, &line, PLAN_COLOUR, 0.4)?;
        if let Some(g) = &mut self.gui {
            g.started = true;
        }
        Ok(())
    }

    fn time(&self) -> f64 {
        self.time_s
    }

    fn road(&self) -> Road {
        self.road.clone()
    }

    fn place_ego(&mut self, state: &VehicleState) -> Result<()> {
        state.validate("ego state")?;
        self.ego_next = Some(*state);
        Ok(())
    }

    fn hand_over_ego(&mut self, target_lane: u32) -> Result<()> {
        self.ego_remote = false;
        self.announce_target = None;
        let id = self.ego_id.clone();
        self.handover_target = Some(target_lane);
        self.sumo.set_speed_mode(&id, DEFAULT_SPEED_MODE)?;
        self.sumo.set_lane_change_mode(&id, BASELINE_LANE_CHANGE_MODE)?;
        self.sumo.release_speed(&id)?;
        match self.sumo_lane(target_lane) {
            Some(lane) => self.sumo.change_lane(&id, lane, LANE_CHANGE_REQUEST_S),
            // Not on this edge (an on-ramp): asked for once the ego is where it is.
            None => Ok(()),
        }
    }

    fn advance(&mut self) -> Result<StepReport> {
        let dt = self.sumo.step_length_s();
        let seen = EgoAsSeen { state: self.ego_now, dims: self.ego_dims, target_lane: self.ego_target_lane };
        if let Some(mut drivers) = self.level_k.take() {
            drivers.advance(&seen, dt);
            for d in &drivers.drivers {
                self.command(&d.id, &d.state)?;
            }
            self.level_k = Some(drivers);
        }
        if self.ego_remote {
            if let Some(next) = self.ego_next.take() {
                let id = self.ego_id.clone();
                if next.x + self.origin_m > self.frame.length() - 0.5 * self.ego_dims.length {
                    // Past the end of the route: it has arrived (SUMO would leave a
                    // vehicle moved there off the network without arriving); the run
                    // ends after this step.
                    self.arrived = true;
                } else {
                    self.command(&id, &next)?;
                }
                self.ego_now = next;
            }
        }
        self.sumo.step()?;
        self.after_step()?;
        self.renew_lane_change_request()?;
        self.announce_lane_change()?;
        let collisions = self.collisions.iter().map(|c| self.collision(c)).collect();
        let ego = if self.arrived {
            EgoPresence::Arrived
        } else if self.context.ego.is_none() {
            EgoPresence::Removed
        } else {
            EgoPresence::Present
        };
        Ok(StepReport { collisions, ego })
    }

    fn sense(&mut self) -> Result<Sensing> {
        let ego = self.context.ego.as_ref().and_then(|r| self.observe(r, "ego".into()));
        let neighbours = self.context.neighbours.iter().filter_map(|r| self.observe_neighbour(r)).collect();
        Ok(Sensing { ego, neighbours })
    }
}

impl SumoWorld {
    /// While SUMO drives the ego and it is not yet in the target lane, keep the request alive.
    fn renew_lane_change_request(&mut self) -> Result<()> {
        let Some(target) = self.handover_target else { return Ok(()) };
        let Some(sumo_target) = self.sumo_lane(target) else { return Ok(()) };
        if self.ego_lane_index().is_some_and(|l| l != sumo_target) {
            let id = self.ego_id.clone();
            self.sumo.change_lane(&id, sumo_target, LANE_CHANGE_REQUEST_S)?;
        }
        Ok(())
    }

    /// While the remote-controlled ego announces its lane change and is not yet in the
    /// target lane, ask its SUMO lane-change model for the change, once per request
    /// [`ANNOUNCE_PERIOD_S`]: SUMO then asks the blocking followers to cooperate.
    fn announce_lane_change(&mut self) -> Result<()> {
        let Some(target) = self.announce_target else { return Ok(()) };
        let period = (ANNOUNCE_PERIOD_S / self.sumo.step_length_s()).round().max(1.0) as u64;
        if (self.time_s / self.sumo.step_length_s()).round() as u64 % period != 0 {
            return Ok(());
        }
        let Some(sumo_target) = self.sumo_lane(target) else { return Ok(()) };
        if self.ego_lane_index().is_some_and(|l| l != sumo_target) {
            let id = self.ego_id.clone();
            self.sumo.change_lane(&id, sumo_target, LANE_CHANGE_REQUEST_S)?;
        }
        Ok(())
    }

    /// SUMO's index of the lane the ego is on, `None` on a junction or before it is in.
    fn ego_lane_index(&self) -> Option<usize> {
        self.context.ego.as_ref().and_then(|e| e.lane.as_ref()).filter(|l| !l.lane_id.starts_with(':')).map(|l| l.index)
    }

    /// The SUMO index of frame lane `lane` on the route's edge `k` (0 for a frame lane right
    /// of the edge's lanes).
    fn sumo_index(&self, k: usize, lane: i64) -> usize {
        let off = i64::from(self.lane_offsets.get(k).copied().unwrap_or(0));
        usize::try_from(lane + off).unwrap_or(0)
    }

    /// The SUMO index of frame lane `lane` on the edge the ego is on (the route's first
    /// edge before it is anywhere, the last edge it was on while on a junction); `None`
    /// when that edge has no such lane (the target lane seen from an on-ramp).
    fn sumo_lane(&self, lane: u32) -> Option<usize> {
        let edge = self.context.ego.as_ref().and_then(|e| e.lane.as_ref()).and_then(|l| l.lane_id.rsplit_once('_')).map(|(edge, _)| edge);
        let k = edge.and_then(|e| self.edges.iter().position(|(id, _)| id == e)).unwrap_or_else(|| {
            // On a junction or unknown: the edge whose stretch holds the ego's frame position.
            let s = self.ego_now.x + self.origin_m;
            self.edges.iter().rposition(|(_, start)| *start <= s).unwrap_or(0)
        });
        let (lo, hi) = self.edges.get(k).map_or((0, i64::from(self.road.lanes) - 1), |(_, start)| self.road.lanes_at(start - self.origin_m));
        (lo..=hi).contains(&i64::from(lane)).then(|| self.sumo_index(k, i64::from(lane)))
    }

    fn collision(&self, c: &SumoCollision) -> Collision {
        let x_m = [&c.collider, &c.victim]
            .iter()
            .find_map(|id| if **id == self.ego_id { Some(self.ego_now.x) } else { None });
        Collision { time_s: self.time_s, a: c.collider.clone(), b: c.victim.clone(), x_m, source: CollisionSource::Sumo }
    }
}

/// Navigational degrees (0 = north, clockwise) of a mathematical heading (rad).
#[must_use]
pub fn nav_degrees(heading: f64) -> f64 {
    (90.0 - heading.to_degrees()).rem_euclid(360.0)
}

/// A route's geometry: the road frame along it, the road, and where each edge starts.
#[derive(Debug, Clone)]
pub struct RouteGeometry {
    /// The frame along the centre line of the rightmost through lane (frame lane 0).
    pub frame: RoadFrame,
    /// Lane count and width.
    pub road: Road,
    /// Each edge with the frame distance where its lane 0 starts.
    pub edges: Vec<(String, f64)>,
    /// Per edge, the SUMO index of frame lane 0: frame lane `k` is SUMO lane `k + offset`
    /// (1 on an acceleration lane's edge, 1 on an on-ramp, whose one lane is frame lane -1).
    pub lane_offsets: Vec<i32>,
}

/// Check every start against the route: its lane exists, and the vehicle lies on the route
/// (rear bumper at or after its start, front bumper at or before its end); the same for the
/// target lane, a flow's insertion lane and point and its section. Errors name the scenario
/// field; the warnings returned say what may spoil the run without making it wrong: an ego
/// far slower than the lane speed limits, a paper start that reaches the route's end.
fn check_starts(setup: &SumoSetup, geometry: &RouteGeometry, profile: &super::sumo_net::RouteProfile) -> Result<Vec<String>> {
    let (lanes, length) = (geometry.road.lanes, geometry.frame.length());
    let on_route = format!("route `{}` ({lanes} lanes, {length:.1} m long from its start, scenario x = 0 at sumo.origin_m = {} m)", setup.route, setup.origin_m);
    let bad = |name: &str, reason: String| Error::config(&setup.scenario_file, name, reason);
    let lane_error = |name: &str, lane: u32| bad(name, format!("lane {lane} does not exist on {on_route}, expected 0 to {}", lanes - 1));
    if setup.ego_target_lane >= lanes {
        return Err(lane_error("target_lane", setup.ego_target_lane));
    }
    let half = 0.5 * setup.ego_dims.length;
    let (lo, hi) = (half - setup.origin_m, length - half - setup.origin_m);
    let check = |name: &str, start: &LaneStart| {
        if start.lane >= lanes {
            return Err(lane_error(&format!("{name}.lane"), start.lane));
        }
        if !(lo..=hi).contains(&start.x_m) {
            return Err(bad(&format!("{name}.x_m"), format!("{} m is off {on_route}, expected x in [{lo:.1}, {hi:.1}] m", start.x_m)));
        }
        Ok(())
    };
    if let Some(ego) = &setup.ego_start {
        check("ego", ego)?;
    }
    let humans = setup.level_k.iter().flat_map(|k| k.humans.iter().map(|(_, _, start)| start)).chain(setup.sumo_drivers.iter().map(|d| &d.start));
    for (i, start) in humans.enumerate() {
        check(&format!("humans[{i}]"), start)?;
    }
    let mut warnings = Vec::new();
    // The stretch of road the run is about, in frame distance from the route start.
    let span = match (&setup.flow, &setup.ego_start) {
        (Some(flow), _) => {
            let (lowest, highest) = geometry.road.lanes_at(flow.insert_x_m + setup.origin_m);
            if !(lowest..=highest).contains(&i64::from(flow.insert_lane)) {
                return Err(bad("flow.insert_lane", format!("lane {} does not exist at flow.insert_x_m = {} m of {on_route}, expected {lowest} to {highest} there", flow.insert_lane, flow.insert_x_m)));
            }
            if !(lo..=hi).contains(&flow.insert_x_m) {
                return Err(bad("flow.insert_x_m", format!("{} m is off {on_route}, expected x in [{lo:.1}, {hi:.1}] m", flow.insert_x_m)));
            }
            let end = flow.insert_x_m + flow.section_m;
            if end > hi {
                return Err(bad(
                    "flow.section_m",
                    format!("{} m from flow.insert_x_m = {} m ends at x = {end} m, past the end of {on_route}; expected at most {:.1} m", flow.section_m, flow.insert_x_m, hi - flow.insert_x_m),
                ));
            }
            (flow.insert_x_m + setup.origin_m, end + setup.origin_m)
        }
        (None, Some(ego)) => {
            let reach = ego.x_m + ego.speed_mps * setup.duration_s;
            if reach > hi {
                warnings.push(format!(
                    "ego.x_m: at its start speed of {:.0} km/h the ego reaches the end of {on_route} before duration_s = {} s is over (x = {reach:.0} m > {hi:.1} m); the run may end with EgoArrived",
                    ego.speed_mps * 3.6,
                    setup.duration_s
                ));
            }
            (ego.x_m + setup.origin_m, reach.min(hi) + setup.origin_m)
        }
        (None, None) => (0.0, length),
    };
    if let Some(limit) = profile.max_speed_between_mps(span.0, span.1) {
        if setup.ego_v_max_mps < 0.8 * limit {
            warnings.push(format!(
                "core.vehicle.v_max_kmh: the ego's top speed of {:.0} km/h is far below the lane speed limit of {:.0} km/h on route `{}` there; it will drive slower than the traffic (set core.vehicle.v_max_kmh and core.reward.v_ref_kmh near the limit)",
                setup.ego_v_max_mps * 3.6,
                limit * 3.6,
                setup.route
            ));
        }
    }
    Ok(warnings)
}

/// Check a scenario's setup against its network without running it: SUMO is started on
/// the config alone (no flow traffic), the route read and every start, lane and section
/// checked as [`SumoWorld::start`] does, and the ego's type and the decision period too.
/// Returns the warnings a run would give.
pub fn check_setup(setup: &SumoSetup) -> Result<Vec<String>> {
    if !setup.config.is_file() {
        return Err(Error::invalid("SUMO config", format!("{} does not exist", setup.config.display())));
    }
    let mut sumo = Sumo::start(&StartOptions::config(&setup.config).with_args(setup.extra_args.iter().cloned()))?;
    let setup = &SumoSetup { ego_dims: check_types(&sumo, setup)?, ..setup.clone() };
    let geometry = route_geometry(&sumo, &setup.route)?;
    let warnings = check_starts(setup, &geometry, &route_profile(&sumo, &setup.route)?)?;
    let step = sumo.step_length_s();
    if super::levelk::steps_per_decision(setup.decision_period_s, step).is_err() {
        let reason = format!("{} s is not a whole number of SUMO steps of {step} s", setup.decision_period_s);
        return Err(Error::config(&setup.scenario_file, "core.timing.decision_period_s", reason));
    }
    sumo.close()?;
    Ok(warnings)
}

/// The profile of a route of the loaded files (lanes, widths, speed limits per edge).
pub fn route_profile(sumo: &Sumo, route: &str) -> Result<super::sumo_net::RouteProfile> {
    let edges = sumo.route_edges(route)?;
    let net = super::sumo_net::NetSummary { edges: super::sumo_net::read_edges(sumo, &edges)?, routes: vec![] };
    let gaps = super::sumo_net::junction_gaps(sumo, &edges)?;
    super::sumo_net::profile(route, &net, &edges, &gaps).ok_or_else(|| Error::invalid(format!("route {route}"), "names an edge the network does not have"))
}

/// The geometry of a route: the road frame along the centre line of the route's rightmost
/// through lane, the road (through-lane count and width, and the stretches where other lanes
/// are drivable), and where each edge starts.
///
/// Lanes are aligned by the network's links (issue 10): the through lanes are the lanes of
/// the route's last edge, frame lane `k` being its SUMO lane `k`; going back along the route,
/// each edge's lanes get the frame numbers of the lanes they lead to (the offset most of its
/// links agree on). On an on-ramp's acceleration lane, or a lane before a drop, the extra
/// lane is then frame lane -1 (`y < 0`), and an on-ramp itself holds lane -1 only: its
/// vehicles are seen and predicted like any other, and the road's [`LaneSpan`]s let the ego
/// drive there, so a route may start on the ramp; an exit lane, which leads off the route,
/// is no part of the road. A frame lane on two consecutive edges
/// must go on from one to the other. Where an edge has no frame lane 0 (an on-ramp), the
/// reference line is its nearest lane's centre line offset to where lane 0 would be. On a
/// route of one lane count every offset is 0 and there are no spans.
pub fn route_geometry(sumo: &Sumo, route: &str) -> Result<RouteGeometry> {
    let edges = sumo.route_edges(route).map_err(|e| match e {
        Error::Sumo { message, .. } => Error::invalid("sumo.route", format!("`{route}` is not a route of the loaded SUMO files ({message})")),
        other => other,
    })?;
    let bad_route = |reason: String| Error::invalid(format!("route {route}"), reason);
    let last = edges.last().ok_or_else(|| bad_route("has no edges".into()))?;
    let counts: Vec<i32> = edges.iter().map(|e| sumo.lane_count(e).map(|n| i32::try_from(n).unwrap_or(i32::MAX))).collect::<Result<_>>()?;
    if counts.contains(&0) {
        return Err(bad_route("has an edge without lanes".into()));
    }
    let width = sumo.lane_width_m(&format!("{last}_0"))?;
    for (e, &n) in edges.iter().zip(&counts) {
        for k in 0..n {
            let w = sumo.lane_width_m(&format!("{e}_{k}"))?;
            if (w - width).abs() > 0.01 {
                return Err(bad_route(format!("lane {e}_{k} is {w} m wide, {last}_0 is {width} m: the road frame needs one lane width")));
            }
        }
    }
    // Every lane's successor lanes, read once.
    let links: Vec<Vec<Vec<String>>> = edges.iter().zip(&counts).map(|(e, &n)| (0..n).map(|j| sumo.lane_successor_lanes(&format!("{e}_{j}"))).collect::<Result<_>>()).collect::<Result<_>>()?;
    let offsets = lane_offsets(&edges, &counts, &links).map_err(bad_route)?;
    let lanes = counts[counts.len() - 1];
    let (points, starts) = reference_line(sumo, &edges, &counts, &offsets, width)?;
    let spans = drivable_spans(&edges, &counts, &offsets, &links, &starts);
    let lanes_u = u32::try_from(lanes).map_err(|_| bad_route("too many lanes".into()))?;
    let road = Road { spans, ..Road::uniform(lanes_u, width) };
    let right = offsets.iter().copied().max().unwrap_or(0).max(0);
    let left = counts.iter().zip(&offsets).map(|(n, off)| n - off).max().unwrap_or(lanes).max(lanes);
    let frame = RoadFrame::new(&points, f64::from(left + right) * width + 20.0)?;
    Ok(RouteGeometry { frame, road, edges: starts, lane_offsets: offsets })
}

/// Each edge's offset (the SUMO index of frame lane 0), from the last edge (0) back: the
/// offset most of its links to the next edge agree on, a tie to the larger one (the extra
/// lanes on the right); an error when a frame lane on both edges does not go on into
/// itself. `links[i][j]` are the successor lanes of SUMO lane `j` of edge `i`.
fn lane_offsets(edges: &[String], counts: &[i32], links: &[Vec<Vec<String>>]) -> std::result::Result<Vec<i32>, String> {
    let mut offsets = vec![0i32; edges.len()];
    for i in (0..edges.len().saturating_sub(1)).rev() {
        let next = format!("{}_", edges[i + 1]);
        let mut votes: std::collections::BTreeMap<i32, usize> = std::collections::BTreeMap::new();
        for (j, succ) in (0..counts[i]).zip(&links[i]) {
            for k in succ.iter().filter_map(|to| to.strip_prefix(&next).and_then(|k| k.parse::<i32>().ok())) {
                *votes.entry(j - k + offsets[i + 1]).or_default() += 1;
            }
        }
        offsets[i] = votes.iter().max_by_key(|(off, n)| (**n, **off)).map(|(off, _)| *off).ok_or_else(|| format!("no lane of {} leads to {}", edges[i], edges[i + 1]))?;
        let both = (-offsets[i]).max(-offsets[i + 1])..=(counts[i] - 1 - offsets[i]).min(counts[i + 1] - 1 - offsets[i + 1]);
        for f in both {
            let (from, to) = (format!("{}_{}", edges[i], f + offsets[i]), format!("{}_{}", edges[i + 1], f + offsets[i + 1]));
            if !links[i][(f + offsets[i]) as usize].contains(&to) {
                return Err(format!("lane {from} does not lead to {to}: lanes are counted by where they lead, and a lane that is on both edges must go on from one to the other"));
            }
        }
    }
    Ok(offsets)
}

/// Each edge of a route with the frame distance where it starts (m).
type EdgeStarts = Vec<(String, f64)>;

/// The road frame's reference line, frame lane 0's centre line edge by edge, and the frame
/// distance where each edge starts. Where an edge has no frame lane 0 (an on-ramp), its
/// nearest lane's centre line is moved to where lane 0 would be; consecutive edges moved
/// by the same number of lanes are moved as one line, so that the corners at their
/// junctions are mitred as SUMO's lanes are.
fn reference_line(sumo: &Sumo, edges: &[String], counts: &[i32], offsets: &[i32], width: f64) -> Result<(Vec<Vec2>, EdgeStarts)> {
    // Each edge's lane nearest frame lane 0, and how far lane 0 lies left of it.
    let mut shapes: Vec<(Vec<Vec2>, i32)> = Vec::with_capacity(edges.len());
    for (i, e) in edges.iter().enumerate() {
        let nearest = offsets[i].clamp(0, counts[i] - 1);
        let centre = sumo.lane_shape(&format!("{e}_{nearest}"))?.into_iter().map(|(x, y)| Vec2::new(x, y)).collect();
        shapes.push((centre, offsets[i] - nearest));
    }
    let mut k = 0;
    while k < shapes.len() {
        let shift = shapes[k].1;
        let run = shapes[k..].iter().take_while(|(_, s)| *s == shift).count();
        if shift != 0 {
            let joined: Vec<Vec2> = shapes[k..k + run].iter().flat_map(|(p, _)| p.iter().copied()).collect();
            let mut moved = offset_line(&joined, f64::from(shift) * width)?.into_iter();
            for (p, _) in &mut shapes[k..k + run] {
                *p = moved.by_ref().take(p.len()).collect();
            }
        }
        k += run;
    }
    let mut points: Vec<Vec2> = Vec::new();
    let mut starts = Vec::with_capacity(edges.len());
    let mut length = 0.0;
    let mut last_shift = None;
    for (e, (shape, shift)) in edges.iter().zip(shapes) {
        if let (Some(&a), Some(&b)) = (points.last(), shape.first()) {
            let mut gap = vec![a];
            if last_shift != Some(shift) && points.len() >= 2 && shape.len() >= 2 {
                // Where a moved line meets a lane of its own (an on-ramp joining), the
                // junction may turn sharply: each side goes on straight for a third of the
                // gap first, so that both edges' ends keep their own normals in the frame.
                let third = (b - a).norm() / 3.0;
                gap.push(a + (a - points[points.len() - 2]).normalize() * third);
                gap.push(b - (shape[1] - b).normalize() * third);
            }
            gap.push(b);
            length += gap.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
            points.extend(&gap[1..gap.len() - 1]);
        }
        last_shift = Some(shift);
        starts.push((e.clone(), length));
        length += shape.windows(2).map(|w| (w[1] - w[0]).norm()).sum::<f64>();
        points.extend(shape);
    }
    Ok((points, starts))
}

/// The stretches where the drivable lanes differ from the through lanes. Drivable are, on
/// the last edge, all its lanes; before it, those that lead into a drivable lane of the
/// next edge or end (an acceleration lane); an exit lane, which leads off the route, is
/// not: the ego in it would leave its route. Each edge's lanes hold from its start until
/// the next edge starts.
fn drivable_spans(edges: &[String], counts: &[i32], offsets: &[i32], links: &[Vec<Vec<String>>], starts: &[(String, f64)]) -> Vec<LaneSpan> {
    let n = edges.len();
    let lanes = counts[n - 1];
    let mut drivable: Vec<(i32, i32)> = vec![(0, lanes - 1); n];
    let mut next: Vec<String> = (0..lanes).map(|k| format!("{}_{k}", edges[n - 1])).collect();
    for i in (0..n.saturating_sub(1)).rev() {
        let keep: Vec<i32> = (0..counts[i]).zip(&links[i]).filter(|(_, succ)| succ.is_empty() || succ.iter().any(|l| next.contains(l))).map(|(j, _)| j).collect();
        let (lo, hi) = match (keep.first(), keep.last()) {
            (Some(&lo), Some(&hi)) => (lo, hi),
            _ => (0, counts[i] - 1),
        };
        drivable[i] = (lo - offsets[i], hi - offsets[i]);
        next = (lo..=hi).map(|j| format!("{}_{j}", edges[i])).collect();
    }
    let mut spans: Vec<LaneSpan> = Vec::new();
    for (i, &(lowest, highest)) in drivable.iter().enumerate() {
        let from_x = if i == 0 { -UNBOUNDED_M } else { starts[i].1 };
        let to_x = starts.get(i + 1).map_or(UNBOUNDED_M, |(_, x)| *x);
        match spans.last_mut() {
            _ if (lowest, highest) == (0, lanes - 1) => {}
            Some(s) if s.to_x == from_x && (s.lowest, s.highest) == (lowest, highest) => s.to_x = to_x,
            _ => spans.push(LaneSpan { from_x, to_x, lowest, highest }),
        }
    }
    spans
}

/// A lane's centre line moved `left_m` to its left (negative: to its right) with mitred
/// corners, as SUMO builds an edge's lanes side by side.
fn offset_line(centre: &[Vec2], left_m: f64) -> Result<Vec<Vec2>> {
    let frame = RoadFrame::new(centre, left_m.abs() + 1.0)?;
    let mut s = 0.0;
    let mut out = Vec::with_capacity(centre.len());
    for (k, p) in centre.iter().enumerate() {
        if k > 0 {
            s += (p - centre[k - 1]).norm();
        }
        out.push(frame.to_world(s.min(frame.length()), left_m).0);
    }
    Ok(out)
}

/// The ego's size in the run: its SUMO type's (with the modelled axle distances) when
/// the setup says so, else the modelled car's, which the type must then have; an error
/// when the ego's type or a type with a ground truth is not a type of the loaded files.
fn check_types(sumo: &Sumo, setup: &SumoSetup) -> Result<VehicleDims> {
    let (type_id, dims) = (&setup.ego_type, setup.ego_dims);
    let known = sumo.vehicle_type_ids()?;
    let unknown = |field: &str, t: &str| Error::invalid(field, format!("`{t}` is not a vehicle type of the loaded files (known: {})", known.join(", ")));
    if let Some(t) = setup.truth_types.iter().find(|t| !known.contains(t)) {
        return Err(unknown(&format!("sumo.driver_levels.{t}"), t));
    }
    if !known.contains(type_id) {
        return Err(unknown("sumo.ego_type", type_id));
    }
    let (l, w) = (sumo.vehicle_type_length_m(type_id)?, sumo.vehicle_type_width_m(type_id)?);
    if setup.ego_size_from_type {
        use crate::config::{VEHICLE_LENGTH_M as LEN, VEHICLE_WIDTH_M as WID};
        if !LEN.contains(&l) || !WID.contains(&w) {
            let (lo_l, hi_l, lo_w, hi_w) = (LEN.start(), LEN.end(), WID.start(), WID.end());
            let reason = format!("`{type_id}` is {l} m x {w} m, expected a length in [{lo_l}, {hi_l}] m and a width in [{lo_w}, {hi_w}] m for the modelled car");
            return Err(Error::invalid("sumo.ego_type", reason));
        }
        return Ok(VehicleDims { length: l, width: w, ..dims });
    }
    if (l - dims.length).abs() > 0.01 || (w - dims.width).abs() > 0.01 {
        return Err(Error::invalid(
            "sumo.ego_type",
            format!("`{type_id}` is {l} m x {w} m but the modelled car is {} m x {} m (core.vehicle, with sumo.ego_size = \"core\")", dims.length, dims.width),
        ));
    }
    Ok(dims)
}

/// The highest lane speed limit (m/s) along `route` between `from_m` and `to_m` (along
/// the route from its start), on the network `options` loads; `None` if no edge is there.
pub fn speed_limit_mps(options: &StartOptions, route: &str, from_m: f64, to_m: f64) -> Result<Option<f64>> {
    let mut probe = Sumo::start(options)?;
    let limit = route_profile(&probe, route)?.max_speed_between_mps(from_m, to_m);
    probe.close()?;
    Ok(limit)
}

/// The route file of a flow on the network `options` loads: the flows need the lane
/// count, which only the network knows, so SUMO is started once to read it.
pub fn flow_route_file(options: &StartOptions, route: &str, flow: &FlowTraffic) -> Result<String> {
    let Some(density) = flow.density_veh_h_lane else {
        return Err(Error::invalid("flow.demand", "`config` runs the config's own traffic: there are no generated flows"));
    };
    let route = flow.traffic_route.as_deref().unwrap_or(route);
    let mut probe = Sumo::start(options)?;
    if flow.traffic_route.is_some() && probe.route_edges(route).is_err() {
        return Err(Error::invalid("flow.traffic_route", format!("`{route}` is not a route of the loaded SUMO files")));
    }
    let geometry = route_geometry(&probe, route)?;
    probe.close()?;
    // The through lanes on the route's first edge, as SUMO numbers them there.
    let offset = geometry.lane_offsets.first().copied().unwrap_or(0);
    let (lowest, highest) = geometry.road.lanes_at(0.0);
    let lanes: Vec<i32> = (lowest.max(0)..=highest.min(i64::from(geometry.road.lanes) - 1)).filter_map(|f| i32::try_from(f).ok()).map(|f| f + offset).collect();
    if lanes.is_empty() {
        let reason = format!("route `{route}` starts with no through lane (an on-ramp?): set flow.traffic_route to the motorway's route for the generated flows");
        return Err(Error::invalid("flow.traffic_route", reason));
    }
    Ok(flow_routes(flow, density, route, &lanes))
}

/// The route file of a flow: one flow per through lane (`sumo_lanes`, SUMO's indices of
/// them on the route's first edge) with exponential headways, drivers drawn from
/// `aggressive` and `cautious` in the given shares (types from `vtypes.add.xml`).
#[must_use]
pub fn flow_routes(flow: &FlowTraffic, density_veh_h_lane: f64, route: &str, sumo_lanes: &[i32]) -> String {
    let rate = density_veh_h_lane / 3600.0;
    let p = flow.aggressive_share;
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- Generated by lanegame for one flow run. -->\n<routes>\n");
    s.push_str(&format!("    <vTypeDistribution id=\"flow_mix\" vTypes=\"aggressive cautious\" probabilities=\"{p} {}\"/>\n", 1.0 - p));
    for lane in sumo_lanes {
        s.push_str(&format!(
            "    <flow id=\"lane{lane}\" route=\"{route}\" type=\"flow_mix\" begin=\"0\" end=\"{}\" period=\"exp({rate})\" departLane=\"{lane}\" departPos=\"base\" departPosLat=\"center\" departSpeed=\"max\"/>\n",
            flow.end_s
        ));
    }
    s.push_str("</routes>\n");
    s
}
