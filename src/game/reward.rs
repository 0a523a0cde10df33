//! The stage reward `R = alpha . phi` (paper eq. 4-7, DESIGN section 4).
//!
//! Features are split by what they depend on: the agent's own terms (off-road,
//! objective, lane centre, speed) and the interaction terms (collision and safe
//! zone overlaps), summed over obstacles with one indicator per pair and weighted by
//! the obstacle's probability, so that the expectation over each neighbour's level is exact.

use super::safety::{GapObstacle, SafeGaps};
use crate::config::RewardConfig;
use crate::geometry::{Aabb, Obb, Road, Vec2, intersects_obb_grown};
use crate::model::{ActionSet, VehicleDims, VehicleState, slip_angle};

/// The collision zone `c` and safe zone `s` of a vehicle, as half-extents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneShape {
    /// Half-extents of the collision zone (m).
    pub c_half: Vec2,
    /// Half-extents of the safe zone (m); contains the collision zone.
    pub s_half: Vec2,
}

impl ZoneShape {
    /// The zones of a vehicle with the configured scales and margins.
    #[must_use]
    pub fn new(dims: &VehicleDims, cfg: &RewardConfig) -> Self {
        let c_half = Vec2::new(0.5 * dims.length * cfg.collision_scale_length, 0.5 * dims.width * cfg.collision_scale_width);
        let s_half = c_half + Vec2::new(cfg.safe_margin_long_m, cfg.safe_margin_side_m);
        Self { c_half, s_half }
    }

    /// The collision zone at a state.
    #[must_use]
    pub fn c_at(&self, s: &VehicleState) -> Obb {
        Obb::new(Vec2::new(s.x, s.y), s.psi, self.c_half.x, self.c_half.y)
    }

    /// The safe zone at a state, sharing the collision zone's centre and axis.
    #[must_use]
    pub fn s_of(&self, c: &Obb) -> Obb {
        Obb { half: self.s_half, ..*c }
    }

    /// Radius of a disc around the centre containing the safe zone (m).
    #[must_use]
    pub fn s_radius(&self) -> f64 {
        self.s_half.norm()
    }
}

/// What a vehicle aims for over one decision: the objective point and reference speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// The lane it wants to be in (the target lane for the ego, its own lane for a human).
    pub target_lane: u32,
    /// Objective point along the road: position at decision time plus the look-ahead (m).
    pub x_ref: f64,
    /// Reference speed (m/s).
    pub v_ref: f64,
}

/// Another vehicle's zones at one prediction step, as an agent sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleZone {
    /// Collision zone.
    pub c: Obb,
    /// Safe zone.
    pub s: Obb,
    /// Half-extents of the accumulated disturbance box at this step (zero: none).
    pub grow: Vec2,
    /// Axis-aligned box around the safe zone grown by the disturbance (broad phase).
    pub reach: Aabb,
    /// Weight of the pair's indicators: the probability of the level this zone predicts.
    pub weight: f64,
    /// What the terminal braking check and the safe-distance rules need of it.
    pub gap: GapObstacle,
}

impl ObstacleZone {
    /// The zones of a vehicle of shape `shape` at `state`, grown by `grow`, weighted by
    /// `weight`; not guarded by the cut-in rule.
    #[must_use]
    pub fn new(shape: &ZoneShape, state: &VehicleState, grow: Vec2, weight: f64) -> Self {
        let c = shape.c_at(state);
        let s = shape.s_of(&c);
        let gap = GapObstacle { c_box: c.aabb(), v_x: state.v * state.psi.cos(), cut_in_guarded: false, lane_y: state.y };
        Self { c, s, grow, reach: s.aabb().grown(grow), weight, gap }
    }
}

/// The terminal braking check of the last prediction step: would braking at `brake`
/// from speed `v_x` still run the collision zone into an obstacle ahead that holds its
/// speed? The relative distance closed while braking down to its speed is counted in
/// the prediction model's own steps of `dt` (each step moves at the speed it starts
/// with), so that a plan which brakes only at its last step is judged as its replanned
/// successor will judge it; the check tests the collision zone moved forward by it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TerminalBraking {
    /// The agent's speed along the road (m/s).
    pub v_x: f64,
    /// Its largest deceleration (m/s^2, > 0).
    pub brake: f64,
    /// The prediction step (s, > 0).
    pub dt: f64,
}

impl TerminalBraking {
    /// How far the collision zone closes on an obstacle ahead at speed `v_o` (m): the
    /// speed difference `dv` falls by `brake dt` a step, and each of the `n = ceil(dv /
    /// (brake dt))` steps with a positive difference closes `dv_k dt` (closed form, so
    /// that no speed makes it loop).
    #[must_use]
    pub fn closing_m(&self, v_o: f64) -> f64 {
        let dv = self.v_x - v_o;
        let per_step = self.brake * self.dt;
        if dv.is_nan() || per_step.is_nan() || dv <= 0.0 || per_step <= 0.0 {
            return 0.0;
        }
        let n = (dv / per_step).ceil();
        self.dt * n * (dv - per_step * (n - 1.0) / 2.0)
    }
}

/// The checks only the ego's planner makes at a predicted state (none for predictions
/// of other drivers, which keep the paper's form).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EgoChecks {
    /// The terminal braking check, at the last prediction step.
    pub terminal: Option<TerminalBraking>,
    /// The safe-distance rules, at every prediction step.
    pub gaps: Option<SafeGaps>,
    /// The ego's speed along the road at the state (m/s).
    pub v_x: f64,
    /// How far across the road the ego would still drift if it straightened out now
    /// ([`Reward::settled_y`] minus `y`, m): the safe-distance rules look at every vehicle
    /// the ego's collision zone overlaps laterally anywhere on the way there.
    pub settle_dy: f64,
}

/// The interaction terms at one step: worst case over the disturbance, and nominal.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Interaction {
    /// Weighted sum with every obstacle grown by its disturbance box (<= 0).
    pub worst: f64,
    /// The collision-zone part of `worst` (<= 0).
    pub worst_collision: f64,
    /// Weighted sum with no disturbance (<= 0, >= `worst`).
    pub nominal: f64,
}

/// The agent's own terms at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OwnTerms {
    /// The off-road penalty (`alpha2 phi2`, <= 0): a safety term.
    pub off_road: f64,
    /// Objective, lane-centre and speed terms (<= 0).
    pub soft: f64,
}

/// The reward of one configuration on one road.
#[derive(Debug, Clone, Copy)]
pub struct Reward<'a> {
    /// Weights and zone parameters.
    pub cfg: &'a RewardConfig,
    /// The road.
    pub road: &'a Road,
    /// Largest steering angle of the action set (rad), for the settling position.
    pub max_steer: f64,
    /// Time the vehicle keeps its heading before it starts to straighten out, in the
    /// settling position (s; 0 in the paper's form and for predictions of others).
    pub settle_reaction_s: f64,
    /// The settling slip `sin(beta_max)` of one body, `(l_r, l_f, sin)`, computed once
    /// ([`Self::for_body`]): every vehicle of that size reuses it instead of three libm
    /// calls per state.
    settle_body: Option<(f64, f64, f64)>,
}

impl<'a> Reward<'a> {
    /// The reward of a configuration on a road, for an action set.
    #[must_use]
    pub fn new(cfg: &'a RewardConfig, road: &'a Road, actions: &ActionSet) -> Self {
        Self { cfg, road, max_steer: actions.max_steer(), settle_reaction_s: 0.0, settle_body: None }
    }

    /// The reward with the settling slip of `dims` computed once (the same values, sooner
    /// for vehicles of that size).
    #[must_use]
    pub fn for_body(self, dims: &VehicleDims) -> Self {
        Self { settle_body: Some((dims.l_r, dims.l_f, slip_angle(dims, self.max_steer).sin())), ..self }
    }

    /// Where the vehicle's centre would settle laterally if it steered back to the road
    /// direction at full lock after `settle_reaction_s`: heading falls at most at
    /// `v sin(beta_max) / l_r`, so it drifts on by `v sin(psi) rho + psi |psi| l_r / (2
    /// sin(beta_max))` (small angles; the second term whatever its speed).
    #[must_use]
    pub fn settled_y(&self, state: &VehicleState, dims: &VehicleDims) -> f64 {
        if !self.cfg.lateral_settling {
            return state.y;
        }
        let sin_beta = match self.settle_body {
            Some((l_r, l_f, sin_beta)) if l_r == dims.l_r && l_f == dims.l_f => sin_beta,
            _ => slip_angle(dims, self.max_steer).sin(),
        };
        if sin_beta <= 0.0 {
            return state.y;
        }
        // The reaction term only where there is a reaction time (the paper's form and the
        // predictions of others have none): its sine is a tenth of a decision's cost.
        let reacting = if self.settle_reaction_s > 0.0 { state.v * state.psi.sin() * self.settle_reaction_s } else { 0.0 };
        state.y + reacting + state.psi * state.psi.abs() * dims.l_r / (2.0 * sin_beta)
    }

    /// The agent's own weighted features at `state` (phi2, phi4, phi5, phi6).
    ///
    /// With `lateral_settling` (the default), the lateral features are measured at the
    /// settling position and a state whose settling position puts the collision zone off
    /// the road counts as off-road: with a one-second horizon and a yaw that takes longer
    /// than that to undo, the paper's pointwise features let the planner steer into an
    /// overshoot it only sees once it cannot avoid leaving the road.
    #[must_use]
    pub fn own_terms(&self, state: &VehicleState, c: &Obb, objective: &Objective, dims: &VehicleDims) -> OwnTerms {
        let cfg = self.cfg;
        let y_view = self.settled_y(state, dims);
        let settled_c = Obb::new(Vec2::new(state.x, y_view), 0.0, c.half.x, c.half.y);
        let off = self.road.is_off_road(c) || self.road.is_off_road(&settled_c);
        let off_road = if off { -cfg.w_off_road } else { 0.0 };
        // The lane it is in among those drivable here (an acceleration lane is lane -1).
        let lane = self.road.lane_at(state.x, state.y);
        let y_ref = self.road.lane_centre(objective.target_lane);
        let speed_weight = if lane == i64::from(objective.target_lane) { cfg.w_speed } else { cfg.w_speed * cfg.speed_factor_off_target };
        let soft = -cfg.w_progress * (state.x - objective.x_ref).abs()
            - cfg.w_target_lateral * (y_view - y_ref).abs()
            - cfg.w_lane_centre * (y_view - self.road.centre_of(lane)).abs()
            - speed_weight * (state.v - objective.v_ref).abs();
        OwnTerms { off_road, soft }
    }

    /// The weighted collision and safe-zone indicators of the agent's zones `c`, `s`
    /// (with `s_box` around `s`) against every obstacle, worst case and nominal.
    ///
    /// Each pair's indicator takes its own worst case (the Minkowski-sum test); as the
    /// safe zone contains the collision zone, a pair whose safe zones miss is skipped.
    /// With `checks.terminal`, a pair also counts as colliding when braking could not keep
    /// the collision zone off an obstacle ahead ([`TerminalBraking`]); with `checks.gaps`,
    /// each metre short of a safe distance costs its weight ([`SafeGaps`]).
    #[must_use]
    pub fn interaction(&self, c: &Obb, s: &Obb, s_box: &Aabb, obstacles: &[ObstacleZone], checks: &EgoChecks) -> Interaction {
        let (wc, ws) = (self.cfg.w_collision, self.cfg.w_safe_zone);
        let mut out = Interaction::default();
        let c_box = checks.gaps.map(|_| {
            let b = c.aabb();
            let dy = 0.5 * checks.settle_dy;
            Aabb { centre: b.centre + Vec2::new(0.0, dy), half: b.half + Vec2::new(0.0, dy.abs()) }
        });
        for o in obstacles {
            if let (Some(g), Some(e)) = (checks.gaps, c_box.as_ref()) {
                let worst = g.shortfall(e, checks.v_x, &o.gap, o.grow.x, o.grow.y);
                if worst > 0.0 {
                    let nominal = g.nominal_shortfall(e, checks.v_x, &o.gap);
                    out.worst -= o.weight * g.w_shortfall * worst;
                    out.nominal -= o.weight * g.w_shortfall * nominal;
                }
            }
            let braking = checks.terminal.filter(|_| o.c.centre.x > c.centre.x).map(|t| t.closing_m(o.gap.v_x)).filter(|&d| d > 0.0);
            let hits = |grow: &Vec2| {
                intersects_obb_grown(c, &o.c, grow)
                    || braking.is_some_and(|d| intersects_obb_grown(&Obb { centre: c.centre + Vec2::new(d, 0.0), ..*c }, &o.c, grow))
            };
            let s_worst = s_box.intersects(&o.reach) && intersects_obb_grown(s, &o.s, &o.grow);
            if !s_worst && braking.is_none() {
                continue;
            }
            let grown = o.grow.x != 0.0 || o.grow.y != 0.0;
            let c_worst = hits(&o.grow);
            let worst = f64::from(u8::from(s_worst)) * ws + if c_worst { wc } else { 0.0 };
            out.worst -= o.weight * worst;
            if c_worst {
                out.worst_collision -= o.weight * wc;
            }
            if !grown {
                out.nominal -= o.weight * worst;
            } else {
                let s_nom = s_worst && intersects_obb_grown(s, &o.s, &Vec2::zeros());
                let c_nom = c_worst && hits(&Vec2::zeros());
                out.nominal -= o.weight * (f64::from(u8::from(s_nom)) * ws + if c_nom { wc } else { 0.0 });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (RewardConfig, Road, ZoneShape) {
        let cfg = RewardConfig::default();
        let shape = ZoneShape::new(&VehicleDims::paper(), &cfg);
        (cfg, Road::paper(), shape)
    }

    #[test]
    fn zones_follow_the_configured_scales_and_margins() {
        let (_, _, z) = setup();
        assert_eq!((z.c_half.x, z.c_half.y), (2.75, 1.25));
        assert_eq!((z.s_half.x, z.s_half.y), (4.75, 1.75));
    }

    #[test]
    fn own_terms_weigh_each_feature() {
        let (cfg, road, z) = setup();
        let dims = VehicleDims::paper();
        let r = Reward::new(&cfg, &road, &crate::config::CoreConfig::default().action_set());
        let obj = Objective { target_lane: 2, x_ref: 205.0, v_ref: 70.0 / 3.6 };
        // Ego in lane II centre, 200 m short of the objective, at the reference speed:
        // progress 100*200, lateral 3000*4, lane centre 0, speed 0.
        let s = VehicleState::new(5.0, 6.0, 0.0, 70.0 / 3.6);
        let t = r.own_terms(&s, &z.c_at(&s), &obj, &dims);
        assert_eq!(t.off_road, 0.0);
        assert!((t.soft + 20_000.0 + 12_000.0).abs() < 1e-9, "{t:?}");
        // 1 m/s too fast outside the target lane weighs 0.01 * 100; inside, 100.
        let fast = VehicleState { v: s.v + 1.0, ..s };
        assert!((r.own_terms(&fast, &z.c_at(&fast), &obj, &dims).soft - t.soft + 1.0).abs() < 1e-9);
        let in_target = VehicleState { y: 10.0, v: s.v + 1.0, ..s };
        assert!((r.own_terms(&in_target, &z.c_at(&in_target), &obj, &dims).soft + 20_000.0 + 100.0).abs() < 1e-9);
        // Off the left edge.
        let off = VehicleState { y: 11.0, ..s };
        assert_eq!(r.own_terms(&off, &z.c_at(&off), &obj, &dims).off_road, -1e6);
        // On the road but heading out too steeply to straighten in time: 7.5 degrees
        // drifts on by 0.131^2 * 2.5 / (2 sin 0.5 deg) = 2.45 m, past the edge.
        let steep = VehicleState { y: 9.5, psi: 7.5f64.to_radians(), ..s };
        assert!((r.settled_y(&steep, &dims) - 9.5 - 2.4538).abs() < 1e-3, "{}", r.settled_y(&steep, &dims));
        assert!(!road.is_off_road(&z.c_at(&steep)));
        assert_eq!(r.own_terms(&steep, &z.c_at(&steep), &obj, &dims).off_road, -1e6);
        // The paper's pointwise form is one switch away.
        let paper_cfg = RewardConfig { lateral_settling: false, ..cfg.clone() };
        let paper = Reward::new(&paper_cfg, &road, &crate::config::CoreConfig::default().action_set());
        assert_eq!(paper.own_terms(&steep, &z.c_at(&steep), &obj, &dims).off_road, 0.0);
    }

    #[test]
    fn interaction_sums_pairs_and_grows_worst_case_only() {
        let (cfg, road, z) = setup();
        let r = Reward::new(&cfg, &road, &crate::config::CoreConfig::default().action_set());
        let ego = VehicleState::new(0.0, 6.0, 0.0, 20.0);
        let c = z.c_at(&ego);
        let s = z.s_of(&c);
        let sb = s.aabb();
        // A car beside in the next lane: zones clear by 0.5 m (safe) nominally.
        let beside = VehicleState::new(0.0, 10.0, 0.0, 20.0);
        let clear = ObstacleZone::new(&z, &beside, Vec2::zeros(), 1.0);
        assert_eq!(r.interaction(&c, &s, &sb, &[clear], &EgoChecks::default()), Interaction::default());
        // Grown by 0.6 m laterally: safe zones overlap in the worst case only.
        let grown = ObstacleZone::new(&z, &beside, Vec2::new(0.0, 0.6), 0.25);
        assert_eq!(
            r.interaction(&c, &s, &sb, &[grown], &EgoChecks::default()),
            Interaction { worst: -0.25 * 1e4, worst_collision: 0.0, nominal: 0.0 }
        );
        // Right on top, two pairs: each pair counts once, both zones overlap.
        let on_top = ObstacleZone::new(&z, &ego, Vec2::zeros(), 1.0);
        let i = r.interaction(&c, &s, &sb, &[on_top, on_top], &EgoChecks::default());
        assert_eq!(i, Interaction { worst: -2.0 * (1e6 + 1e4), worst_collision: -2e6, nominal: -2.0 * (1e6 + 1e4) });
    }

    #[test]
    fn terminal_braking_flags_a_leader_that_braking_cannot_keep_clear() {
        let (cfg, road, z) = setup();
        let r = Reward::new(&cfg, &road, &crate::config::CoreConfig::default().action_set());
        let ego = VehicleState::new(0.0, 6.0, 0.0, 33.0);
        let c = z.c_at(&ego);
        let s = z.s_of(&c);
        let sb = s.aabb();
        // A leader 14 m ahead at 27 m/s: the zones are clear now (9.5 m of safe zones,
        // 5.5 m of collision zones), and braking at 5 m/s^2 in 0.5 s steps from 33 m/s
        // closes (6 + 3.5 + 1) * 0.5 = 5.25 m: 14 - 5.25 = 8.75 m, still clear...
        let leader = ObstacleZone::new(&z, &VehicleState::new(14.0, 6.0, 0.0, 27.0), Vec2::zeros(), 1.0);
        let brake = TerminalBraking { v_x: 33.0, brake: 5.0, dt: 0.5 };
        assert!((brake.closing_m(27.0) - 5.25).abs() < 1e-12);
        assert_eq!(
            r.interaction(&c, &s, &sb, &[leader], &EgoChecks { terminal: Some(brake), ..EgoChecks::default() }),
            Interaction::default()
        );
        // ...but 8 m ahead not: 8 - 5.25 < 5.5, a collision (and the safe zones meet).
        let close = ObstacleZone::new(&z, &VehicleState::new(8.0, 6.0, 0.0, 27.0), Vec2::zeros(), 1.0);
        assert_eq!(r.interaction(&c, &s, &sb, &[close], &EgoChecks::default()).worst, -1e4);
        assert_eq!(r.interaction(&c, &s, &sb, &[close], &EgoChecks { terminal: Some(brake), ..EgoChecks::default() }).worst, -1e4 - 1e6);
        // A faster leader, or one behind, is no concern of the check.
        let fast = ObstacleZone::new(&z, &VehicleState::new(8.0, 6.0, 0.0, 34.0), Vec2::zeros(), 1.0);
        assert_eq!(r.interaction(&c, &s, &sb, &[fast], &EgoChecks { terminal: Some(brake), ..EgoChecks::default() }).worst, -1e4);
        let behind = ObstacleZone::new(&z, &VehicleState::new(-8.0, 6.0, 0.0, 20.0), Vec2::zeros(), 1.0);
        assert_eq!(r.interaction(&c, &s, &sb, &[behind], &EgoChecks { terminal: Some(brake), ..EgoChecks::default() }).worst, -1e4);
    }

    #[test]
    fn closing_distance_is_the_stepwise_sum_in_closed_form_and_bounded() {
        let stepwise = |t: &TerminalBraking, v_o: f64| {
            let (mut dv, mut d) = (t.v_x - v_o, 0.0);
            while dv > 0.0 {
                d += dv * t.dt;
                dv -= t.brake * t.dt;
            }
            d
        };
        for (v, v_o, b, dt) in
            [(33.0, 27.0, 5.0, 0.5), (30.0, 0.0, 5.0, 0.5), (20.0, 15.0, 2.5, 0.5), (25.0, 24.99, 5.0, 0.1), (10.0, 20.0, 5.0, 0.5)]
        {
            let t = TerminalBraking { v_x: v, brake: b, dt };
            assert!((t.closing_m(v_o) - stepwise(&t, v_o)).abs() < 1e-9, "{v} {v_o} {b} {dt}");
        }
        // Speeds no configuration reaches end at once, with no NaN.
        let huge = TerminalBraking { v_x: 1e300, brake: 5.0, dt: 0.5 };
        assert!(huge.closing_m(0.0) > 1e300);
        assert_eq!(TerminalBraking { v_x: f64::NAN, brake: 5.0, dt: 0.5 }.closing_m(0.0), 0.0);
    }

    #[test]
    fn safe_gaps_cost_their_shortfall_worst_case_and_nominal() {
        use crate::game::safety::{GapRule, SafeGaps};
        let (cfg, _, z) = setup();
        let road = Road::uniform(3, 3.5);
        let r = Reward::new(&cfg, &road, &crate::config::CoreConfig::default().action_set());
        let gaps = SafeGaps {
            ahead: Some(GapRule { reaction_s: 0.5, rear_brake: 5.0, front_brake: 6.0 }),
            cut_in: None,
            min_gap_m: 2.0,
            lateral_margin_m: 0.5,
            w_shortfall: 1e4,
            cut_in_grading_m: 0.0,
            cut_in_weight: 1.0,
            cut_in_hard: None,
        };
        let ego = VehicleState::new(0.0, 5.25, 0.0, 30.0);
        let c = z.c_at(&ego);
        let s = z.s_of(&c);
        let checks = EgoChecks { gaps: Some(gaps), v_x: 30.0, ..EgoChecks::default() };
        // A leader at 30 m/s whose zone starts 20 m ahead of the ego's: it needs 30 + 2 m
        // (see safety.rs), 12 m short: -1.2e5, weighted by the level's probability 0.5.
        // Grown by 1 m along the road, the worst case is 13 m short.
        let leader = ObstacleZone::new(&z, &VehicleState::new(25.5, 5.25, 0.0, 30.0), Vec2::new(1.0, 0.0), 0.5);
        let i = r.interaction(&c, &s, &s.aabb(), &[leader], &checks);
        assert!((i.nominal + 0.5 * 1.2e5).abs() < 1e-6, "{i:?}");
        assert!((i.worst + 0.5 * 1.3e5).abs() < 1e-6, "{i:?}");
        assert_eq!(i.worst_collision, 0.0);
        // A car centred in the next lane is not a leader (its zone is 1 m beside the ego's,
        // more than the 0.5 m margin), unless the ego would drift towards it: 1.1 m of
        // settling drift brings it within the margin, 0.4 m does not.
        let beside = ObstacleZone::new(&z, &VehicleState::new(25.5, 8.75, 0.0, 30.0), Vec2::zeros(), 1.0);
        assert_eq!(r.interaction(&c, &s, &s.aabb(), &[beside], &checks), Interaction::default());
        let drifting = EgoChecks { settle_dy: 1.1, ..checks };
        assert_eq!(r.interaction(&c, &s, &s.aabb(), &[beside], &EgoChecks { settle_dy: 0.4, ..checks }), Interaction::default());
        assert!((r.interaction(&c, &s, &s.aabb(), &[beside], &drifting).nominal + 1.2e5).abs() < 1e-6);
        // Drifting away from it changes nothing.
        let away = EgoChecks { settle_dy: -1.1, ..checks };
        assert_eq!(r.interaction(&c, &s, &s.aabb(), &[beside], &away), Interaction::default());
    }

    #[test]
    fn settling_with_a_reaction_time_drifts_on_at_the_current_heading_first() {
        let (cfg, road, _) = setup();
        let dims = VehicleDims::paper();
        let mut r = Reward::new(&cfg, &road, &crate::config::CoreConfig::default().action_set());
        let s = VehicleState::new(0.0, 6.0, 0.02, 30.0);
        let plain = r.settled_y(&s, &dims);
        r.settle_reaction_s = 0.5;
        // 0.5 s more at 30 m/s and 0.02 rad: 30 sin(0.02) 0.5 = 0.29999 m further.
        assert!((r.settled_y(&s, &dims) - plain - 30.0 * 0.02f64.sin() * 0.5).abs() < 1e-12);
        // Heading right, the drift is to the right; straight, there is none.
        let right = VehicleState { psi: -0.02, ..s };
        assert!(r.settled_y(&right, &dims) < 6.0);
        assert_eq!(r.settled_y(&VehicleState { psi: 0.0, ..s }, &dims), 6.0);
    }

    #[test]
    fn a_body_computed_once_settles_exactly_as_computed_each_time() {
        let (cfg, road, _) = setup();
        let paper = VehicleDims::paper();
        let truck = VehicleDims { length: 12.0, width: 2.5, l_r: 6.0, l_f: 6.0 };
        let each = Reward::new(&cfg, &road, &crate::config::CoreConfig::default().action_set());
        let once = each.for_body(&paper);
        for psi in [-0.1, -0.02, 0.0, 0.013, 0.1] {
            let s = VehicleState::new(0.0, 6.0, psi, 30.0);
            // Bit for bit, for the body it was made for and for another (computed as before).
            assert_eq!(once.settled_y(&s, &paper).to_bits(), each.settled_y(&s, &paper).to_bits(), "{psi}");
            assert_eq!(once.settled_y(&s, &truck).to_bits(), each.settled_y(&s, &truck).to_bits(), "{psi}");
        }
        // The truck's longer l_r drifts further: the other body is not the cached one.
        let s = VehicleState::new(0.0, 6.0, 0.05, 30.0);
        assert!(once.settled_y(&s, &truck) > once.settled_y(&s, &paper));
    }
}
