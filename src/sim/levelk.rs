//! Remote-controlled level-k human drivers (the paper's scenario): each decides by its
//! own level-0 or level-1 policy every decision period from the true states of all
//! vehicles, holds the action in between, and may be pushed off its model by a random
//! mismatch drawn from `W_m`. Shared by the kinematic backend and the SUMO `paper` scenario.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::config::CoreConfig;
use crate::game::policy::{Agent, level0_all, level1_of};
use crate::game::{Level, Model, Objective, Reward, ZoneShape};
use crate::geometry::{Road, Vec2};
use crate::model::{Action, VehicleDims, VehicleState, step};
use crate::{Error, Result};

/// One remote-controlled human.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelKDriver {
    /// Vehicle id.
    pub id: String,
    /// Its true level.
    pub level: Level,
    /// True state in the road frame.
    pub state: VehicleState,
    /// Size.
    pub dims: VehicleDims,
    /// The lane it keeps.
    pub target_lane: u32,
    /// The action it holds until its next decision.
    pub held: Action,
}

/// The remote-controlled humans of a scenario, before the road is known.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelKSpec {
    /// Each human's id, level and start.
    pub humans: Vec<(String, Level, super::LaneStart)>,
    /// The decision-core parameters they decide with.
    pub config: CoreConfig,
    /// Model mismatch as a multiple of `W_m` (0: none).
    pub mismatch_scale: f64,
    /// Seed of the mismatch draws.
    pub seed: u64,
}

impl LevelKSpec {
    /// The drivers on `road`, stepped every `step_length` seconds.
    pub fn build(&self, road: Road, step_length: f64) -> Result<LevelKDrivers> {
        let dims = self.config.dims();
        let drivers = self
            .humans
            .iter()
            .map(|(id, level, start)| LevelKDriver {
                id: id.clone(),
                level: *level,
                state: start.state(&road),
                dims,
                target_lane: start.lane,
                held: Action::new(0.0, 0.0),
            })
            .collect();
        LevelKDrivers::new(drivers, &self.config, road, step_length, self.mismatch_scale, self.seed)
    }
}

/// The ego as the humans see it: they know where it is and which lane it wants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EgoAsSeen {
    /// Its true state.
    pub state: VehicleState,
    /// Its size.
    pub dims: VehicleDims,
    /// The lane it is heading for.
    pub target_lane: u32,
}

/// Random model mismatch: per human and decision period one draw, uniform in the box
/// `W_m` scaled by `scale`, spread evenly over the period's simulation steps (so that
/// backends with different step lengths see the same realisation for the same seed).
#[derive(Debug, Clone)]
struct Mismatch {
    half: Vec2,
    rng: ChaCha8Rng,
    current: Vec<Vec2>,
}

/// Every remote-controlled human of a scenario.
#[derive(Debug, Clone)]
pub struct LevelKDrivers {
    /// The humans, in a fixed order.
    pub drivers: Vec<LevelKDriver>,
    config: CoreConfig,
    model: Model,
    road: Road,
    mismatch: Option<Mismatch>,
    steps_per_decision: u32,
    step_in_period: u32,
}

impl LevelKDrivers {
    /// The drivers of a scenario. `step_length` must divide the decision period;
    /// `mismatch_scale` (0 for none) scales `W_m`; `seed` seeds the mismatch draws.
    pub fn new(
        drivers: Vec<LevelKDriver>,
        config: &CoreConfig,
        road: Road,
        step_length: f64,
        mismatch_scale: f64,
        seed: u64,
    ) -> Result<Self> {
        let steps_per_decision = steps_per_decision(config.timing.decision_period_s, step_length)?;
        for d in &drivers {
            d.state.validate(&format!("state of vehicle {}", d.id))?;
        }
        let mismatch = (mismatch_scale > 0.0).then(|| Mismatch {
            half: config.disturbance.model() * mismatch_scale,
            rng: ChaCha8Rng::seed_from_u64(seed),
            current: vec![Vec2::zeros(); drivers.len()],
        });
        Ok(Self {
            drivers,
            model: Model::new(config).on_road(&road),
            config: config.clone(),
            road,
            mismatch,
            steps_per_decision,
            step_in_period: 0,
        })
    }

    /// True when the next [`advance`](Self::advance) starts a decision period.
    #[must_use]
    fn deciding_now(&self) -> bool {
        self.step_in_period == 0
    }

    /// Every human chooses its action by its own level from the current true states.
    pub fn decide(&mut self, ego: &EgoAsSeen) {
        let rcfg = &self.config.reward;
        let v_ref = rcfg.v_ref_kmh / 3.6;
        let agent = |state: VehicleState, dims: VehicleDims, lane: u32| Agent {
            state,
            dims,
            zones: ZoneShape::new(&dims, rcfg),
            objective: Objective { target_lane: lane, x_ref: state.x + rcfg.lookahead_m, v_ref },
        };
        let agents: Vec<Agent> = std::iter::once(agent(ego.state, ego.dims, ego.target_lane))
            .chain(self.drivers.iter().map(|d| agent(d.state, d.dims, d.target_lane)))
            .collect();
        let reward = Reward::new(rcfg, &self.road, &self.model.actions).for_body(&self.config.dims());
        let level0 = level0_all(&self.model, &reward, &agents);
        let level1_ids: Vec<usize> = (1..agents.len()).filter(|&i| self.drivers[i - 1].level == Level::Level1).collect();
        let level1 = level1_of(&self.model, &reward, &agents, &level0, &level1_ids);
        let mut plans: Vec<&crate::game::Plan> = level0[1..].iter().collect();
        for (&i, plan) in level1_ids.iter().zip(&level1) {
            plans[i - 1] = plan;
        }
        for (d, plan) in self.drivers.iter_mut().zip(plans) {
            d.held = self.model.actions.at(plan.sequence.first(), &d.state, &d.dims, self.model.dt);
        }
        if let Some(m) = &mut self.mismatch {
            for w in &mut m.current {
                *w = Vec2::new(m.rng.random_range(-m.half.x..=m.half.x), m.rng.random_range(-m.half.y..=m.half.y));
            }
        }
    }

    /// Advance every human by one simulation step of `dt` under its held action,
    /// deciding first when a decision period starts.
    pub fn advance(&mut self, ego: &EgoAsSeen, dt: f64) {
        if self.deciding_now() {
            self.decide(ego);
        }
        let share = 1.0 / f64::from(self.steps_per_decision);
        for (i, d) in self.drivers.iter_mut().enumerate() {
            d.state = step(&d.state, d.held, &d.dims, &self.model.limits, dt);
            if let Some(m) = &self.mismatch {
                d.state.x += m.current[i].x * share;
                d.state.y += m.current[i].y * share;
            }
        }
        self.step_in_period = (self.step_in_period + 1) % self.steps_per_decision;
    }
}

/// Number of simulation steps in a decision period; an error unless it is a whole number.
pub fn steps_per_decision(decision_period: f64, step_length: f64) -> Result<u32> {
    let ratio = decision_period / step_length;
    let n = ratio.round();
    if step_length.is_nan() || step_length <= 0.0 || n < 1.0 || (ratio - n).abs() > 1e-6 {
        return Err(Error::invalid(
            "simulation step length",
            format!("{step_length} s does not divide the decision period {decision_period} s into whole steps"),
        ));
    }
    Ok(n as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_length_must_divide_the_decision_period() {
        assert_eq!(steps_per_decision(0.5, 0.1).unwrap(), 5);
        assert_eq!(steps_per_decision(0.5, 0.5).unwrap(), 1);
        assert!(steps_per_decision(0.5, 0.3).unwrap_err().to_string().contains("0.3 s does not divide"));
        assert!(steps_per_decision(0.5, 0.0).is_err());
        assert!(steps_per_decision(0.5, 1.0).is_err());
    }
}
