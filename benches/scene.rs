//! The scenes the benchmarks and the instruction-count driver share: the paper's
//! configuration and agents, and one whole control step of its four-vehicle scenario.
//! Included by `benches/core.rs` and `examples/control_step.rs`.

use std::hint::black_box;

use lanegame::config::CoreConfig;
use lanegame::game::policy::Agent;
use lanegame::game::{Belief, Level, Objective, ZoneShape};
use lanegame::geometry::Road;
use lanegame::model::{Action, VehicleState};
use lanegame::planner::{Neighbour, Planner, Strategy};
use lanegame::sim::levelk::{EgoAsSeen, LevelKDriver, LevelKDrivers};

/// The paper's configuration with horizon `horizon`.
pub fn config(horizon: usize) -> CoreConfig {
    let mut c = CoreConfig::default();
    c.timing.horizon = horizon;
    c
}

/// An agent in lane `lane` at `x`, heading for `target`.
pub fn agent(cfg: &CoreConfig, road: &Road, x: f64, lane: u32, v: f64, target: u32) -> Agent {
    let dims = cfg.dims();
    Agent {
        state: VehicleState::new(x, road.lane_centre(lane), 0.0, v),
        dims,
        zones: ZoneShape::new(&dims, &cfg.reward),
        objective: Objective { target_lane: target, x_ref: x + cfg.reward.lookahead_m, v_ref: cfg.reward.v_ref_kmh / 3.6 },
    }
}

/// Every vehicle of the paper scenario deciding once: the three level-1 humans by their own
/// policies, the ego by the adaptive planner (`control_step/paper_N2`).
pub struct PaperStep {
    planner: Planner,
    road: Road,
    ego: Agent,
    neighbours: Vec<Neighbour>,
    drivers: LevelKDrivers,
    seen: EgoAsSeen,
}

impl PaperStep {
    /// The paper's start, N = 2.
    pub fn paper() -> Self {
        let cfg = config(2);
        let road = Road::paper();
        let planner = Planner::new(cfg.clone());
        let v = 70.0 / 3.6;
        let ego = agent(&cfg, &road, 5.0, 1, v, 2);
        let humans: Vec<LevelKDriver> = [("1", 25.0, 0), ("3", 30.0, 1), ("4", 5.0, 2)]
            .iter()
            .map(|&(id, x, lane)| LevelKDriver {
                id: id.into(),
                level: Level::Level1,
                state: agent(&cfg, &road, x, lane, v, lane).state,
                dims: cfg.dims(),
                target_lane: lane,
                held: Action::new(0.0, 0.0),
            })
            .collect();
        let neighbours: Vec<Neighbour> = humans
            .iter()
            .map(|h| Neighbour {
                id: h.id.clone(),
                agent: agent(&cfg, &road, h.state.x, h.target_lane, v, h.target_lane),
                belief: Belief::default(),
                signalling: None,
            })
            .collect();
        let drivers = LevelKDrivers::new(humans, &cfg, road.clone(), 0.5, 0.0, 0).unwrap();
        let seen = EgoAsSeen { state: ego.state, dims: ego.dims, target_lane: 2 };
        Self { planner, road, ego, neighbours, drivers, seen }
    }

    /// One control step.
    pub fn run(&mut self) {
        self.drivers.decide(black_box(&self.seen));
        black_box(self.planner.decide(Strategy::Adaptive, &self.road, black_box(&self.ego), black_box(&self.neighbours)).unwrap());
    }
}
