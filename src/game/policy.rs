//! Level-0 and level-1 policies (paper section IV-B, DESIGN section 5).
//!
//! A level-0 driver optimises its own reward treating every other vehicle as frozen
//! at its current pose; a level-1 driver optimises it assuming every other vehicle
//! follows its own level-0 optimal sequence. Both are the exhaustive argmax over the
//! `9^N` sequences (first sequence in action order on ties). The only pruning is of
//! obstacles that no sequence can reach, which changes no value.

use rayon::prelude::*;

use super::reward::{EgoChecks, Interaction, Objective, ObstacleZone, OwnTerms, Reward, ZoneShape};
use super::safety::SafeGaps;
use super::search::{Model, Sequence, Trajectory, visit};
use crate::config::Level0Others;
use crate::geometry::{Aabb, Vec2};
use crate::model::{VehicleDims, VehicleState};

/// A vehicle taking part in the game: its state, size, zones and objective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Agent {
    /// Current state in the road frame.
    pub state: VehicleState,
    /// Size and axles.
    pub dims: VehicleDims,
    /// Collision and safe zones.
    pub zones: ZoneShape,
    /// What it aims for.
    pub objective: Objective,
}

impl Agent {
    /// The agent's own terms and its interaction with `obstacles` at a predicted state.
    #[must_use]
    pub fn stage(&self, reward: &Reward, state: &VehicleState, obstacles: &[ObstacleZone], checks: &EgoChecks) -> (OwnTerms, Interaction) {
        let c = self.zones.c_at(state);
        let s = self.zones.s_of(&c);
        (reward.own_terms(state, &c, &self.objective, &self.dims), reward.interaction(&c, &s, &s.aabb(), obstacles, checks))
    }
}

/// An optimal sequence with its value and the states it leads to.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The optimal sequence.
    pub sequence: Sequence,
    /// Its discounted cumulative reward.
    pub value: f64,
    /// The states after each step.
    pub trajectory: Trajectory,
}

/// An obstacle over the horizon: its zones at each prediction step.
pub type Track = Vec<ObstacleZone>;

/// The track of a vehicle frozen at its current state.
#[must_use]
pub fn frozen_track(agent: &Agent, horizon: usize) -> Track {
    vec![ObstacleZone::new(&agent.zones, &agent.state, Vec2::zeros(), 1.0); horizon]
}

/// The track of a vehicle that keeps its speed along the road and its place across it,
/// one zone per step of `dt`.
#[must_use]
pub fn cruising_track(agent: &Agent, dt: f64, horizon: usize) -> Track {
    let s = agent.state;
    let states: Trajectory = (1..=horizon).map(|j| VehicleState { x: s.x + s.v * s.psi.cos() * j as f64 * dt, ..s }).collect();
    predicted_track(&agent.zones, &states, Vec2::zeros(), 1.0)
}

/// The track of a vehicle following a predicted trajectory, grown at step `j` by
/// `(j + 1) * box_per_step` (the disturbance accumulates along the horizon) and
/// weighted by `weight`.
#[must_use]
pub fn predicted_track(zones: &ZoneShape, trajectory: &Trajectory, box_per_step: Vec2, weight: f64) -> Track {
    trajectory.iter().enumerate().map(|(j, s)| ObstacleZone::new(zones, s, box_per_step * (j + 1) as f64, weight)).collect()
}

/// How far beyond its own reach an agent's checks look along the road (m, >= 0).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReachPad {
    /// Ahead, at every step (the safe-distance rule ahead).
    pub ahead_m: f64,
    /// Behind, at every step (the cut-in rule).
    pub behind_m: f64,
    /// Ahead, at the last step only (the terminal braking check).
    pub terminal_ahead_m: f64,
}

/// Stretch a box along the road by `behind` backwards and `ahead` forwards.
fn stretch(b: &mut Aabb, behind: f64, ahead: f64) {
    b.centre.x += 0.5 * (ahead - behind);
    b.half.x += 0.5 * (ahead + behind);
}

/// The obstacles an agent can reach: tracks whose grown safe zone meets the agent's
/// reach box (grown by its own safe-zone radius, and stretched along the road by `pad`,
/// the most its checks can add) at some step. Dropping the others changes no sequence's
/// value: their terms are zero for every sequence.
#[must_use]
pub fn reachable_tracks<'t>(model: &Model, agent: &Agent, tracks: impl IntoIterator<Item = &'t Track>, pad: ReachPad) -> Vec<&'t Track> {
    let r = agent.zones.s_radius();
    let mut reach: Vec<Aabb> = model.reach(&agent.state, &agent.dims).iter().map(|b| b.grown(Vec2::new(r, r))).collect();
    for b in &mut reach {
        stretch(b, pad.behind_m, pad.ahead_m);
    }
    if let Some(last) = reach.last_mut() {
        stretch(last, 0.0, pad.terminal_ahead_m);
    }
    tracks.into_iter().filter(|t| t.iter().zip(&reach).any(|(o, b)| b.intersects(&o.reach))).collect()
}

/// Gathers, per step, the zones of the given tracks into one contiguous list.
pub(crate) fn zones_by_step(tracks: &[&Track], horizon: usize) -> Vec<Vec<ObstacleZone>> {
    (0..horizon).map(|j| tracks.iter().map(|t| t[j]).collect()).collect()
}

/// The agent's best sequence against the given obstacle tracks (no disturbance, or
/// the tracks' own; the value is the worst case over them), keeping the safe-distance
/// rule `gaps` when given.
#[must_use]
pub fn best_response(model: &Model, reward: &Reward, agent: &Agent, tracks: &[Track], gaps: Option<SafeGaps>) -> Plan {
    let ahead_m = gaps.map_or(0.0, |g| g.reach(0.0, model.top_speed(agent.state.v), 0.0).0);
    let near = reachable_tracks(model, agent, tracks, ReachPad { ahead_m, ..ReachPad::default() });
    let by_step = zones_by_step(&near, model.horizon);
    let mut best: Option<(Sequence, f64)> = None;
    let none = EgoChecks::default();
    visit(
        model,
        &agent.dims,
        &agent.state,
        &mut |j, s| {
            // Without the rule, the shared empty checks (no copy per node).
            let with_gaps;
            let checks = match gaps {
                None => &none,
                Some(g) => {
                    with_gaps = EgoChecks { gaps: Some(g), v_x: s.v * s.psi.cos(), ..EgoChecks::default() };
                    &with_gaps
                }
            };
            let (own, inter) = agent.stage(reward, s, &by_step[j], checks);
            own.off_road + own.soft + inter.worst
        },
        &mut |seq, v| {
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((*seq, v));
            }
        },
    );
    let (sequence, value) = best.expect("the action set is never empty");
    let trajectory = model.rollout(&agent.state, &agent.dims, &sequence);
    Plan { sequence, value, trajectory }
}

/// Level-0 plan of `agents[i]`: every other agent frozen (the paper), or keeping its speed
/// along the road and its place across it (`prediction.level0_others`).
#[must_use]
pub fn level0(model: &Model, reward: &Reward, agents: &[Agent], i: usize) -> Plan {
    let tracks: Vec<Track> = others(agents, i)
        .map(|(_, a)| match model.level0_others {
            Level0Others::Frozen => frozen_track(a, model.horizon),
            Level0Others::ConstantSpeed => cruising_track(a, model.dt, model.horizon),
        })
        .collect();
    best_response(model, reward, &agents[i], &tracks, model.level0_gaps)
}

/// Level-1 plan of `agents[i]`: every other agent follows its level-0 plan.
#[must_use]
pub fn level1(model: &Model, reward: &Reward, agents: &[Agent], level0: &[Plan], i: usize) -> Plan {
    let tracks: Vec<Track> = others(agents, i).map(|(k, a)| predicted_track(&a.zones, &level0[k].trajectory, Vec2::zeros(), 1.0)).collect();
    best_response(model, reward, &agents[i], &tracks, model.level1_gaps)
}

fn others(agents: &[Agent], i: usize) -> impl Iterator<Item = (usize, &Agent)> {
    agents.iter().enumerate().filter(move |(k, _)| *k != i)
}

/// Both levels' predictions of one agent.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelPredictions {
    /// What it does as a level-0 driver.
    pub level0: Plan,
    /// What it does as a level-1 driver.
    pub level1: Plan,
}

/// Work (node evaluations times obstacles) above which the policies run in parallel.
const PARALLEL_WORK: usize = 40_000;

/// Run `f(i)` for every index, in parallel when the work is large; results in index order.
fn map_indices<T: Send>(n: usize, work: usize, f: impl Fn(usize) -> T + Sync + Send) -> Vec<T> {
    if work >= PARALLEL_WORK && n > 1 { (0..n).into_par_iter().map(f).collect() } else { (0..n).map(f).collect() }
}

/// Work estimate of one policy per agent for `n` agents.
fn work(model: &Model, n: usize) -> usize {
    n * n * model.sequence_count()
}

/// Level-0 plans of every agent (computed once, shared by every level-1 plan).
#[must_use]
pub fn level0_all(model: &Model, reward: &Reward, agents: &[Agent]) -> Vec<Plan> {
    map_indices(agents.len(), work(model, agents.len()), |i| level0(model, reward, agents, i))
}

/// Level-1 plans of the agents at `indices`, given everyone's level-0 plans.
#[must_use]
pub fn level1_of(model: &Model, reward: &Reward, agents: &[Agent], level0: &[Plan], indices: &[usize]) -> Vec<Plan> {
    map_indices(indices.len(), work(model, agents.len()), |k| level1(model, reward, agents, level0, indices[k]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{CoreConfig, NeighbourGaps};
    use crate::geometry::{Road, intersects_obb_obb};
    use crate::model::ActionKind;
    use proptest::prelude::*;

    pub(crate) fn agent(cfg: &CoreConfig, road: &Road, x: f64, lane: u32, v: f64, target: u32) -> Agent {
        let dims = cfg.dims();
        let state = VehicleState::new(x, road.lane_centre(lane), 0.0, v);
        let objective = Objective { target_lane: target, x_ref: x + cfg.reward.lookahead_m, v_ref: cfg.reward.v_ref_kmh / 3.6 };
        Agent { state, dims, zones: ZoneShape::new(&dims, &cfg.reward), objective }
    }

    /// The plain definition: simulate every sequence, evaluate every feature, no pruning.
    fn brute_force(model: &Model, reward: &Reward, a: &Agent, tracks: &[Track]) -> (Vec<ActionKind>, f64) {
        let n = model.sequence_count();
        let mut best: Option<(Vec<ActionKind>, f64)> = None;
        for code in 0..n {
            let kinds: Vec<ActionKind> = (0..model.horizon).rev().map(|j| ActionKind::ALL[(code / 9usize.pow(j as u32)) % 9]).collect();
            let traj = model.rollout(&a.state, &a.dims, &Sequence::from_kinds(&kinds));
            let mut value = 0.0;
            for (j, s) in traj.iter().enumerate() {
                let c = a.zones.c_at(s);
                let sz = a.zones.s_of(&c);
                let own = reward.own_terms(s, &c, &a.objective, &a.dims);
                let mut r = own.off_road + own.soft;
                for t in tracks {
                    let o = &t[j];
                    let c_hit = crate::geometry::intersects_obb_grown(&c, &o.c, &o.grow);
                    let s_hit = crate::geometry::intersects_obb_grown(&sz, &o.s, &o.grow);
                    r -= o.weight
                        * (f64::from(u8::from(c_hit)) * reward.cfg.w_collision + f64::from(u8::from(s_hit)) * reward.cfg.w_safe_zone);
                }
                value += model.discount.powi(j as i32) * r;
            }
            if best.as_ref().is_none_or(|(_, b)| value > *b) {
                best = Some((kinds, value));
            }
        }
        best.unwrap()
    }

    #[test]
    fn a_lone_car_keeps_its_lane() {
        let cfg = CoreConfig::default();
        let road = Road::paper();
        let model = Model::new(&cfg);
        let reward = Reward::new(&cfg.reward, &road, &model.actions);
        let me = agent(&cfg, &road, 0.0, 1, 70.0 / 3.6, 1);
        let plan = level0(&model, &reward, &[me], 0);
        // At the reference speed in the lane centre: keeping speed costs nothing, but
        // progress pays for speeding up a little (100 per metre vs 100 per m/s).
        assert!(
            matches!(plan.sequence.first(), ActionKind::Maintain | ActionKind::Accelerate | ActionKind::MaxAccelerate),
            "{:?}",
            plan.sequence.kinds()
        );
        assert!(plan.trajectory.iter().all(|s| (s.y - 6.0).abs() < 1e-9));
    }

    /// The staged cut-in: vehicle A in lane I is merging into lane II just ahead of
    /// vehicle B. A level-0 B (A frozen in lane I) keeps its speed; a level-1 B
    /// (expecting A's level-0 merge) holds back.
    #[test]
    fn level1_follower_yields_to_a_merging_car_where_level0_does_not() {
        let cfg = CoreConfig::default();
        let road = Road::paper();
        let model = Model::new(&cfg);
        let reward = Reward::new(&cfg.reward, &road, &model.actions);
        let v = 70.0 / 3.6;
        // A: lane I (y = 2) drifting left already, heading into lane II, target lane II.
        let mut merger = agent(&cfg, &road, 14.0, 0, v, 1);
        merger.state.y = 3.6;
        merger.state.psi = 0.06;
        let follower = agent(&cfg, &road, 0.0, 1, v + 2.0, 1);
        let agents = [merger, follower];
        let l0 = level0_all(&model, &reward, &agents);
        // The merger's level-0 plan crosses into lane II.
        assert!(l0[0].trajectory.last().unwrap().y > 4.0, "{:?}", l0[0].trajectory);
        let b0 = &l0[1];
        let b1 = level1(&model, &reward, &agents, &l0, 1);
        let brakes = |p: &Plan| braking(p.sequence.first());
        assert!(!brakes(b0), "level-0 follower: {:?}", b0.sequence.kinds());
        assert!(brakes(&b1), "level-1 follower: {:?}", b1.sequence.kinds());
        assert!(b1.trajectory.last().unwrap().v < b0.trajectory.last().unwrap().v - 2.0);
        // And the level-1 follower's plan stays clear of the merger's level-0 plan.
        for (f, m) in b1.trajectory.iter().zip(&l0[0].trajectory) {
            assert!(!intersects_obb_obb(&follower.zones.c_at(f), &merger.zones.c_at(m)));
        }
    }

    /// A follower 23 m behind its leader (bumper to bumper), both at 70 km/h in lane II:
    /// the paper's level-0 follower takes the leader for a standing car, which its zones
    /// would reach within the horizon, and brakes hard; with the others at
    /// constant speed (along the road, keeping their place across it) it keeps on, as its
    /// level-1 plan does.
    #[test]
    fn level0_with_the_others_at_constant_speed_follows_a_moving_leader() {
        let mut cfg = CoreConfig::default();
        let road = Road::paper();
        let v = 70.0 / 3.6;
        let leader = agent(&cfg, &road, 28.0, 1, v, 1);
        let follower = agent(&cfg, &road, 0.0, 1, v, 1);
        let brakes = |p: &Plan| braking(p.sequence.first());
        let plan = |cfg: &CoreConfig, agents: &[Agent]| {
            let model = Model::new(cfg);
            let reward = Reward::new(&cfg.reward, &road, &model.actions);
            let l0 = level0_all(&model, &reward, agents);
            let l1 = level1(&model, &reward, agents, &l0, 1);
            (l0[1].clone(), l1)
        };
        let (frozen0, frozen1) = plan(&cfg, &[leader, follower]);
        assert!(brakes(&frozen0), "{:?}", frozen0.sequence.kinds());
        assert!(!brakes(&frozen1), "{:?}", frozen1.sequence.kinds());
        cfg.prediction.level0_others = crate::config::Level0Others::ConstantSpeed;
        let (moving0, _) = plan(&cfg, &[leader, follower]);
        assert!(!brakes(&moving0), "{:?}", moving0.sequence.kinds());
        // The constant-speed track: 0.5 s steps along the heading.
        let model = Model::new(&cfg);
        let track = cruising_track(&leader, model.dt, model.horizon);
        assert!((track[0].c.centre.x - (28.0 + 0.5 * v)).abs() < 1e-9 && (track[1].c.centre.x - (28.0 + v)).abs() < 1e-9);
    }

    /// Both levels' first actions of `follower` (index 1) with `cfg`.
    fn first_actions(cfg: &CoreConfig, road: &Road, agents: &[Agent]) -> (ActionKind, ActionKind) {
        let model = Model::new(cfg);
        let reward = Reward::new(&cfg.reward, road, &model.actions);
        let l0 = level0_all(&model, &reward, agents);
        let l1 = level1(&model, &reward, agents, &l0, 1);
        (l0[1].sequence.first(), l1.sequence.first())
    }

    fn braking(k: ActionKind) -> bool {
        matches!(k, ActionKind::Decelerate | ActionKind::MaxDecelerate)
    }

    /// The paper's configuration with level-0 drivers taking the others to keep their
    /// speed, the paper's road and its 70 km/h.
    fn constant_speed_scene() -> (CoreConfig, Road, f64) {
        let mut cfg = CoreConfig::default();
        cfg.prediction.level0_others = crate::config::Level0Others::ConstantSpeed;
        (cfg, Road::paper(), 70.0 / 3.6)
    }

    /// A follower 18 m behind its leader (centres; 12.5 m between the collision zones),
    /// both at 70 km/h, the others at constant speed: the rule ahead asks for 0.5 s *
    /// 19.44 m/s + 19.44^2 / 10 - 19.44^2 / 11 + 2 m = 15.2 m, so a plan that keeps it
    /// brakes; one that does not keeps on.
    #[test]
    fn the_neighbours_safe_distance_ahead_is_kept_by_the_levels_it_is_given_to() {
        let (mut cfg, road, v) = constant_speed_scene();
        let agents = [agent(&cfg, &road, 18.0, 1, v, 1), agent(&cfg, &road, 0.0, 1, v, 1)];
        let rule = cfg.safety.both_rules(Model::new(&cfg).actions.max_decel()).ahead.unwrap();
        assert!((rule.required(v, v) + cfg.safety.min_gap_m - 15.16).abs() < 0.01);
        let cases = [(NeighbourGaps::None, false, false), (NeighbourGaps::Level1, false, true), (NeighbourGaps::Both, true, true)];
        for (gaps, brakes0, brakes1) in cases {
            cfg.prediction.safe_distance_ahead = gaps;
            let (a0, a1) = first_actions(&cfg, &road, &agents);
            assert_eq!((braking(a0), braking(a1)), (brakes0, brakes1), "{gaps:?}: level-0 {a0:?}, level-1 {a1:?}");
        }
    }

    /// A car in lane I 18 m ahead of a follower in lane II and 4 m/s slower, drifting into
    /// lane II: with the rule ahead on the level-1 plan the follower makes room for the
    /// merge it expects (the merger's level-0 plan crosses into its path within the
    /// horizon), which it does not without the rule (the zones alone stay apart); its
    /// level-0 plan, expecting the merger to keep its place across the road, keeps on
    /// either way.
    #[test]
    fn a_level1_follower_keeping_the_safe_distance_makes_room_for_a_merge_it_expects() {
        let (mut cfg, road, v) = constant_speed_scene();
        let mut merger = agent(&cfg, &road, 18.0, 0, v - 4.0, 1);
        merger.state.y = 3.0;
        merger.state.psi = 0.04;
        let agents = [merger, agent(&cfg, &road, 0.0, 1, v, 1)];
        let (a0, a1) = first_actions(&cfg, &road, &agents);
        assert!(!braking(a0) && !braking(a1), "without the rule: {a0:?}, {a1:?}");
        cfg.prediction.safe_distance_ahead = NeighbourGaps::Level1;
        let (a0, a1) = first_actions(&cfg, &road, &agents);
        assert!(!braking(a0), "level-0: {a0:?}");
        assert!(braking(a1), "level-1: {a1:?}");
    }

    prop_compose! {
        fn scene()(n in 1usize..4, xs in prop::collection::vec((-30.0..30.0f64, 0u32..3, 14.0..25.0f64, -0.05..0.05f64), 4),
                   lane in 0u32..3, target in 0u32..3, horizon in 1usize..4) -> (Vec<(f64, u32, f64, f64)>, u32, u32, usize, usize) {
            (xs, lane, target, horizon, n)
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// The pruned tree search equals the plain exhaustive definition, and its
        /// value is never below that of any single sequence.
        #[test]
        fn search_equals_exhaustive_definition((others, lane, target, horizon, n) in scene(), gx in 0.0..2.0f64, gy in 0.0..1.0f64) {
            let mut cfg = CoreConfig::default();
            cfg.timing.horizon = horizon;
            let road = Road::paper();
            let model = Model::new(&cfg);
            let reward = Reward::new(&cfg.reward, &road, &model.actions);
            let me = agent(&cfg, &road, 0.0, lane, 20.0, target);
            let tracks: Vec<Track> = others.iter().take(n).map(|&(x, l, v, psi)| {
                let mut o = agent(&cfg, &road, x, l, v, l);
                o.state.psi = psi;
                let plan = level0(&model, &reward, &[o], 0);
                predicted_track(&o.zones, &plan.trajectory, Vec2::new(gx, gy), 0.7)
            }).collect();
            let plan = best_response(&model, &reward, &me, &tracks, None);
            let (kinds, value) = brute_force(&model, &reward, &me, &tracks);
            prop_assert!((plan.value - value).abs() <= 1e-9 * value.abs().max(1.0), "{} vs {}", plan.value, value);
            prop_assert_eq!(plan.sequence.kinds(), kinds);
        }
    }
}
