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
//!
//! The module's parts: [`setup`] (what a run needs), [`route`] (the road frame of a SUMO
//! route), [`checks`] (a setup checked against its network without running it) and
//! [`flows`] (the generated flow traffic).

mod checks;
mod flows;
mod route;
mod setup;
pub mod warmup;

pub use checks::check_setup;
use checks::{check_starts, check_types};
pub use flows::{flow_route_file, flow_routes, speed_limit_mps};
pub use route::{LaneShapes, RoadEdges, RouteGeometry, crossing_edges, road_edges, route_geometry, route_profile};
pub use setup::{FlowTraffic, GuiSetup, SafeInsertion, SumoDriverStart, SumoSetup, no_speed_limit};

use super::levelk::{EgoAsSeen, LevelKDrivers};
use super::sumo::{Collision as SumoCollision, Context, Departure, Pose, StartOptions, Sumo, VehicleReading};
use super::view::{PLAN_COLOUR, SceneView, action_colour, p0_colour};
use super::{Collision, CollisionSource, EgoPresence, Observed, Sensing, Sensors, Simulator, StepReport};
use crate::game::Level;
use crate::geometry::{Obb, Road, RoadFrame, Vec2, WorldPose};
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

/// How much of the road the live view shows across (m): a 5 m car is about 30 pixels long
/// in the default 1280-pixel window.
const GUI_ACROSS_M: f64 = 200.0;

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
        /// Whether it waited in a shared warm-up's traffic ([`SumoWorld::warmup_shared`]).
        warmup_shared: bool,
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
    sensors: Sensors,
    road_edges: RoadEdges,
    lane_shapes: LaneShapes,
    speed_limit_mps: Option<f64>,
    arrived: bool,
    time_s: f64,
    collisions: Vec<SumoCollision>,
    warnings: Vec<String>,
    gui: Option<GuiState>,
    warmup_shared: bool,
}

impl SumoWorld {
    /// Start SUMO and set the scenario up, up to the moment the ego is in.
    pub fn start(setup: SumoSetup) -> Result<Started> {
        if !setup.config.is_file() {
            return Err(Error::invalid("SUMO config", format!("{} does not exist", setup.config.display())));
        }
        let shared = warmup::take(warmup::WarmupKey::of(&setup).as_ref())?;
        let warmup_shared = shared.is_some();
        let sumo = match shared {
            Some(sumo) => sumo,
            None => Sumo::start(&start_options(&setup)?)?,
        };
        let setup = SumoSetup { ego_dims: check_types(&sumo, &setup)?, ..setup };
        let geometry = route_geometry(&sumo, &setup.route)?;
        let route_edges: Vec<String> = geometry.edges.iter().map(|(e, _)| e.clone()).collect();
        let road_edges = road_edges(&sumo, &route_edges, setup.sensors.reach_m())?;
        let lane_shapes = LaneShapes::read(&sumo, &road_edges, &route_edges)?;
        let profile = route_profile(&sumo, &setup.route)?;
        let speed_limit_mps = setup.speed_limit_between.map(|span| setup.limit_between(&profile, span)).transpose()?;
        let setup = match speed_limit_mps {
            Some(limit) => setup.with_top_speed(limit),
            None => setup,
        };
        let warnings = check_starts(&setup, &geometry, &profile)?;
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
            sensors: setup.sensors,
            road_edges,
            lane_shapes,
            speed_limit_mps,
            arrived: false,
            time_s: sumo.time_s()?,
            collisions: vec![],
            warnings,
            gui: setup.gui.clone().map(|setup| GuiState { setup, started: false }),
            warmup_shared,
            sumo,
        };
        let ego_start = match (&setup.flow, setup.ego_start) {
            (Some(flow), _) => match world.insert_into_flow(flow)? {
                Some(state) => state,
                None => return Ok(Started::EgoNotInserted { waited_s: flow.insert_timeout_s, warmup_shared }),
            },
            (None, Some(start)) => start.state(&world.road),
            (None, None) => return Err(Error::invalid("scenario", "no ego start and no flow to insert the ego into")),
        };
        if !world.place_scenario(&setup, ego_start)? {
            return Ok(Started::EgoNotInserted { waited_s: setup.flow.as_ref().map_or(0.0, |f| f.insert_timeout_s), warmup_shared });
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
            let departure = Departure {
                lane: self.sumo_index(k, i64::from(d.start.lane)),
                pos_m: (front - self.edges[k].1).max(0.0),
                speed_mps: state.v,
            };
            self.sumo.add_vehicle(&d.id, &own_route, &d.type_id, departure)?;
        }
        if self.announce_target.is_some() {
            self.sumo.set_lane_change_mode(&self.ego_id.clone(), ANNOUNCE_LANE_CHANGE_MODE)?;
        }
        self.sumo.subscribe_context(&self.ego_id, setup.sensors.reach_m())?;
        self.sumo.step()?;
        self.after_step()?;
        for d in &setup.sumo_drivers {
            if !self.context.neighbours.iter().any(|n| n.id == d.id) {
                return Err(Error::invalid(
                    format!("SUMO driver {}", d.id),
                    "SUMO did not insert it at its start (place blocked or off the route)",
                ));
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

    /// The speed limit (m/s) the ego's top speed was taken from, when the setup asked for it
    /// ([`SumoSetup::speed_limit_between`]).
    #[must_use]
    pub const fn speed_limit_mps(&self) -> Option<f64> {
        self.speed_limit_mps
    }

    /// Whether this run started from a warm-up shared with other runs of its traffic
    /// ([`warmup`]), not its own.
    #[must_use]
    pub const fn warmup_shared(&self) -> bool {
        self.warmup_shared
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
        self.time_s = run_warm_up(&mut self.sumo, flow.warmup_s)?;
        let step = self.sumo.step_length_s();
        let steps = |s: f64| (s / step).ceil().max(0.0) as u64 + 1;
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
            if let Some(o) = self.observe(&r, String::new(), false).filter(|_| self.on_road(&r)) {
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
                    let need = |rule: Option<crate::game::safety::GapRule>, rear: f64, front: f64| {
                        rule.map_or(0.0, |g| g.required(rear, front)) + r.min_gap_m
                    };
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
                if let Some(o) = self.observe(&ego, "ego".into(), true) {
                    self.ego_now = o.state;
                }
            }
        }
        Ok(())
    }

    /// A SUMO reading in the road frame; `None` off the frame. A car SUMO drives
    /// (`sumo_driven`) keeps its model's body too ([`Observed::model_body`]).
    /// A car SUMO drives on a lane that leads into the route (a feeder: the road before a
    /// merge, an on-ramp) is seen where it will join ([`Self::joining_state`]).
    fn observe(&self, r: &VehicleReading, kind: String, sumo_driven: bool) -> Option<Observed> {
        let state = sumo_driven.then(|| self.joining_state(r)).flatten().or_else(|| self.frame_state(r))?;
        let dims = VehicleDims::with_size(r.length_m, r.width_m);
        let model_body = if sumo_driven { self.lane_aligned_body(r, &dims) } else { None };
        Some(Observed { id: r.id.clone(), state, dims, kind, signalling: None, model_body })
    }

    /// A SUMO reading's pose projected on the road frame; `None` off the frame.
    fn frame_state(&self, r: &VehicleReading) -> Option<VehicleState> {
        let heading = (90.0 - r.angle_deg).to_radians();
        let dir = Vec2::new(heading.cos(), heading.sin());
        let centre = Vec2::new(r.x_m, r.y_m) - dir * (0.5 * r.length_m);
        let (f, psi, v) = self.frame.pose_to_frame(&WorldPose { position: centre, heading, speed: r.speed_mps })?;
        Some(VehicleState::new(f.s - self.origin_m, f.d + 0.5 * self.road.lane_width, psi, v))
    }

    /// A car on a feeder lane before it joins the route, in the road frame as it will be on
    /// the route's lane its lane leads into ([`LaneShapes::joining`]): its front as far behind
    /// that lane's start as it is along its lanes, its offset from its lane's centre and its
    /// heading off its lane's (the angle of its sideways motion) kept. Projected on the frame
    /// instead, it would cross the road at the angle between the two roads, and the
    /// predictions would take it on across, into the lane beside it (issue 21). `None` for
    /// a car not on a feeder lane.
    fn joining_state(&self, r: &VehicleReading) -> Option<VehicleState> {
        let lane = r.lane.as_ref()?;
        let (start, start_heading, ahead) = self.lane_shapes.joining(&lane.lane_id, lane.pos_m)?;
        let drawn = (90.0 - r.angle_deg).to_radians();
        let along = self.lane_shapes.body_heading(&lane.lane_id, lane.pos_m, r.length_m, drawn)?;
        let (f, lane_psi, _) = self.frame.pose_to_frame(&WorldPose { position: start, heading: start_heading, speed: 0.0 })?;
        let psi = crate::model::wrap_angle(lane_psi + drawn - along);
        let (front_s, front_d) = (f.s - ahead, f.d + lane.lateral_m);
        let half = 0.5 * r.length_m;
        let (x, y) = (front_s - half * psi.cos(), front_d - half * psi.sin());
        Some(VehicleState::new(x - self.origin_m, y + 0.5 * self.road.lane_width, psi, r.speed_mps / f.stretch))
    }

    /// The body SUMO's model keeps for a car it drives, in the road frame: behind its front
    /// bumper along the chord from its back position on its lanes to its front, as SUMO angles
    /// a car ([`LaneShapes::body_heading`]; SUMO moves a car sideways without turning its body,
    /// the angle it reports adds that of the motion). `None` off the frame or off the road.
    fn lane_aligned_body(&self, r: &VehicleReading, dims: &VehicleDims) -> Option<Obb> {
        let lane = r.lane.as_ref()?;
        let drawn = (90.0 - r.angle_deg).to_radians();
        let heading = self.lane_shapes.body_heading(&lane.lane_id, lane.pos_m, dims.length, drawn)?;
        let (f, psi, _) = self.frame.pose_to_frame(&WorldPose { position: Vec2::new(r.x_m, r.y_m), heading, speed: 0.0 })?;
        let half = 0.5 * dims.length;
        let centre = Vec2::new(f.s - self.origin_m - half * psi.cos(), f.d + 0.5 * self.road.lane_width - half * psi.sin());
        Some(Obb::new(centre, psi, half, 0.5 * dims.width))
    }

    /// Whether a vehicle is on the ego's road ([`RoadEdges`]); one moved off the network
    /// (`keepRoute = 2`, a remote-controlled driver) counts as on it.
    fn on_road(&self, r: &VehicleReading) -> bool {
        r.lane.as_ref().is_none_or(|l| self.road_edges.contains(&l.road_id))
    }

    /// A neighbour as the ego's sensors see it, with its ground-truth kind (its level when
    /// remote-controlled, else its SUMO type) and its turn signal, unless it is a
    /// remote-controlled driver (which SUMO does not signal for); `None` off the frame, or
    /// on an edge that is not the ego's road ([`RoadEdges`]: a bridge, the opposite
    /// carriageway).
    fn observe_neighbour(&self, r: &VehicleReading) -> Option<Observed> {
        if !self.on_road(r) {
            return None;
        }
        let level = self.level_k.as_ref().and_then(|k| k.drivers.iter().find(|d| d.id == r.id)).map(|d| d.level);
        let kind = match level {
            Some(Level::Level0) => "level0".into(),
            Some(Level::Level1) => "level1".into(),
            None => r.type_id.clone(),
        };
        let signalling = level.is_none().then(|| r.turn_signal_on());
        self.observe(r, kind, level.is_none()).map(|o| Observed { signalling, ..o })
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

/// The options SUMO starts with for `setup`: its config and seed, the generated flows
/// (their route file written into the setup's work folder), the outputs and window asked for.
fn start_options(setup: &SumoSetup) -> Result<StartOptions> {
    let mut options =
        StartOptions::config(&setup.config).with_seed(setup.seed).with_args(setup.extra_args.iter().cloned()).with_gui(setup.gui.is_some());
    if let Some(gui) = &setup.gui {
        let (w, h) = gui.window_px;
        options = options.with_args([format!("--window-size={w},{h}"), "--window-pos=0,0".to_string()]);
    }
    if let Some(flow) = setup.flow.as_ref().filter(|f| f.density_veh_h_lane.is_some()) {
        let routes = setup.work_dir.join("flow.rou.xml");
        crate::experiment::record::write_atomic(&routes, flow_route_file(&options, &setup.route, flow)?.as_bytes())?;
        options = options.with_routes(routes);
    }
    if let Some(dir) = &setup.outputs {
        crate::experiment::record::create_folder(dir)?;
        let path = |name: &str| dir.join(name).display().to_string();
        options = options.with_args(["--fcd-output".into(), path("fcd.xml"), "--collision-output".into(), path("collisions.xml")]);
    }
    Ok(options)
}

/// Step `sumo` until the warm-up's end (`warmup_s`, s), as every run does; counted in SUMO
/// steps (one more than the time needs), so that it ends by construction whatever the clock
/// does. Returns the time then.
fn run_warm_up(sumo: &mut Sumo, warmup_s: f64) -> Result<f64> {
    let mut time_s = sumo.time_s()?;
    let steps = (((warmup_s - time_s) / sumo.step_length_s()).ceil().max(0.0) as u64) + 1;
    for _ in 0..steps {
        if time_s >= warmup_s - 1e-9 {
            break;
        }
        sumo.step()?;
        time_s = sumo.time_s()?;
    }
    Ok(time_s)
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
        if let Some(&at) = line.first() {
            self.sumo.follow(&self.ego_id, at, GUI_ACROSS_M)?;
        }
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
        let ego = self.context.ego.as_ref().and_then(|r| self.observe(r, "ego".into(), !self.ego_remote));
        let neighbours = self.context.neighbours.iter().filter_map(|r| self.observe_neighbour(r)).collect();
        let neighbours = match &ego {
            Some(e) => self.sensors.select(&e.state, &self.road, neighbours),
            None => neighbours,
        };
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
        let (lo, hi) =
            self.edges.get(k).map_or((0, i64::from(self.road.lanes) - 1), |(_, start)| self.road.lanes_at(start - self.origin_m));
        (lo..=hi).contains(&i64::from(lane)).then(|| self.sumo_index(k, i64::from(lane)))
    }

    fn collision(&self, c: &SumoCollision) -> Collision {
        let x_m = [&c.collider, &c.victim].iter().find_map(|id| if **id == self.ego_id { Some(self.ego_now.x) } else { None });
        Collision { time_s: self.time_s, a: c.collider.clone(), b: c.victim.clone(), x_m, source: CollisionSource::Sumo }
    }
}

/// Navigational degrees (0 = north, clockwise) of a mathematical heading (rad).
#[must_use]
pub fn nav_degrees(heading: f64) -> f64 {
    (90.0 - heading.to_degrees()).rem_euclid(360.0)
}
