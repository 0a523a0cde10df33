//! Tests of the ego's max-min decision.

use proptest::prelude::{ProptestConfig, prop, prop_assert, prop_assert_eq, proptest};

use super::guard::travel;
use super::*;
use crate::config::{DriverLateral, SafetyConfig};
use crate::game::{Objective, ZoneShape};
use crate::model::VehicleState;

fn agent(cfg: &CoreConfig, road: &Road, x: f64, y: f64, v: f64, target: u32) -> Agent {
    let dims = cfg.dims();
    let objective = Objective { target_lane: target, x_ref: x + cfg.reward.lookahead_m, v_ref: cfg.reward.v_ref_kmh / 3.6 };
    let _ = road;
    Agent { state: VehicleState::new(x, y, 0.0, v), dims, zones: ZoneShape::new(&dims, &cfg.reward), objective }
}

fn neighbour(cfg: &CoreConfig, road: &Road, id: &str, x: f64, lane: u32, v: f64, p0: f64) -> Neighbour {
    Neighbour { id: id.into(), agent: agent(cfg, road, x, road.lane_centre(lane), v, lane), belief: Belief { p0 }, signalling: None }
}

/// The paper's start: ego in lane II at x = 5, car 3 25 m ahead in lane II, car 1
/// 20 m ahead in lane I, car 4 beside in lane III; all at 70 km/h.
fn paper_scene(cfg: &CoreConfig, road: &Road, p0: f64) -> (Agent, Vec<Neighbour>) {
    let v = 70.0 / 3.6;
    let ego = agent(cfg, road, 5.0, road.lane_centre(1), v, 2);
    let others = vec![
        neighbour(cfg, road, "1", 25.0, 0, v, p0),
        neighbour(cfg, road, "3", 30.0, 1, v, p0),
        neighbour(cfg, road, "4", 5.0, 2, v, p0),
    ];
    (ego, others)
}

#[test]
fn disturbance_boxes_nest_by_strategy() {
    let d = DisturbanceConfig::default();
    for p0 in [0.0, 0.3, 1.0] {
        let b = Belief { p0 };
        let (n, a, r) = (
            Strategy::Nominal.box_per_step(&d, &b, None),
            Strategy::Adaptive.box_per_step(&d, &b, None),
            Strategy::Robust.box_per_step(&d, &b, None),
        );
        assert_eq!(n, Vec2::zeros());
        assert!(a.x >= n.x && a.y >= n.y && r.x >= a.x && r.y >= a.y);
    }
    // Adaptive at P0 = 1 is robust; at P0 = 0 only the model mismatch remains.
    assert_eq!(
        Strategy::Adaptive.box_per_step(&d, &Belief { p0: 1.0 }, None),
        Strategy::Robust.box_per_step(&d, &Belief { p0: 1.0 }, None)
    );
    assert_eq!(Strategy::Adaptive.box_per_step(&d, &Belief { p0: 0.0 }, None), d.model());
}

#[test]
fn adaptive_boxes_follow_the_belief_only_within_the_driver_p0_bounds() {
    let capped = DisturbanceConfig { driver_p0_max: 0.5, ..DisturbanceConfig::default() };
    let box_x = |d: &DisturbanceConfig, s: Strategy, p0: f64| s.box_per_step(d, &Belief { p0 }, None).x;
    // Above the cap adaptive's box is the cap's: 0.1 + 0.5 * 5 / 1.5 = 1.7667 m along the road.
    for p0 in [0.5, 0.9, 1.0] {
        assert!((box_x(&capped, Strategy::Adaptive, p0) - (0.1 + 0.5 * 5.0 / 1.5)).abs() < 1e-12, "P0 = {p0}");
    }
    // Below it the belief's, as without the cap: 0.1 + 0.2 * 5 / 1.5 = 0.7667 m.
    assert!((box_x(&capped, Strategy::Adaptive, 0.2) - (0.1 + 0.2 * 5.0 / 1.5)).abs() < 1e-12);
    assert_eq!(box_x(&capped, Strategy::Adaptive, 0.2), box_x(&DisturbanceConfig::default(), Strategy::Adaptive, 0.2));
    // Across the road likewise: 0.05 + 0.5 * 2 / 3.
    assert!((Strategy::Adaptive.box_per_step(&capped, &Belief { p0: 1.0 }, None).y - (0.05 + 0.5 * 2.0 / 3.0)).abs() < 1e-12);
    // Robust and nominal keep their boxes.
    assert_eq!(box_x(&capped, Strategy::Robust, 0.2), 0.1 + 5.0 / 1.5);
    assert_eq!(box_x(&capped, Strategy::Nominal, 1.0), 0.0);
    // With the floor at the cap too, every belief gets the prior's box.
    let held = DisturbanceConfig { driver_p0_min: 0.5, ..capped };
    for p0 in [0.0, 0.2, 0.5, 1.0] {
        assert_eq!(box_x(&held, Strategy::Adaptive, p0), box_x(&capped, Strategy::Adaptive, 0.5), "P0 = {p0}");
    }
}

#[test]
fn signalled_lateral_disturbance_spares_only_neighbours_with_their_signal_off() {
    let always = DisturbanceConfig::default();
    let signalled = DisturbanceConfig { driver_lateral: DriverLateral::Signalled, ..always.clone() };
    let b = Belief { p0: 0.5 };
    for s in [Strategy::Adaptive, Strategy::Robust] {
        // The paper's boxes whatever the signal.
        for signal in [None, Some(false), Some(true)] {
            assert_eq!(s.box_per_step(&always, &b, signal), s.box_per_step(&always, &b, None));
        }
        // Signalled: the same boxes while the signal is on or not reported.
        assert_eq!(s.box_per_step(&signalled, &b, Some(true)), s.box_per_step(&always, &b, None));
        assert_eq!(s.box_per_step(&signalled, &b, None), s.box_per_step(&always, &b, None));
        // Off: along the road unchanged, across it only the model mismatch (0.05 m).
        let off = s.box_per_step(&signalled, &b, Some(false));
        assert_eq!(off.x, s.box_per_step(&always, &b, None).x);
        assert_eq!(off.y, 0.05);
    }
    // Robust with the signal on: 0.05 + 2/3 across.
    assert!((Strategy::Robust.box_per_step(&signalled, &b, Some(true)).y - (0.05 + 2.0 / 3.0)).abs() < 1e-12);
    assert_eq!(Strategy::Nominal.box_per_step(&signalled, &b, Some(true)), Vec2::zeros());
}

#[test]
fn a_neighbour_may_move_across_when_it_signals_or_moves_sideways() {
    let (cfg, road) = (CoreConfig::default(), Road::paper());
    let mut n = neighbour(&cfg, &road, "a", 10.0, 1, 30.0, 0.5);
    assert_eq!(n.may_move_across(), None, "signals not reported");
    n.signalling = Some(false);
    assert_eq!(n.may_move_across(), Some(false), "in lane, no signal");
    // 30 m/s at a heading of 0.01 rad: 0.3 m/s sideways; at 0.005 rad, 0.15 m/s.
    n.agent.state.psi = -0.01;
    assert_eq!(n.may_move_across(), Some(true));
    n.agent.state.psi = 0.005;
    assert_eq!(n.may_move_across(), Some(false));
    n.signalling = Some(true);
    assert_eq!(n.may_move_across(), Some(true));
}

#[test]
fn nominal_ego_starts_the_lane_change_at_once_in_the_paper_scene() {
    let cfg = CoreConfig::default();
    let road = Road::paper();
    let planner = Planner::new(cfg.clone());
    let (ego, others) = paper_scene(&cfg, &road, 1.0);
    let d = planner.decide(Strategy::Nominal, &road, &ego, &others).unwrap();
    // The paper: "the AV chooses to steer left as soon as the simulation begins".
    assert!(matches!(d.action, ActionKind::SlightLeft | ActionKind::LeftAccelerate), "{:?}", d.sequence.kinds());
    assert_eq!(d.forecasts.len(), 3);
    assert_eq!(d.values.worst, d.values.nominal);
    // The decision's values are those of its first action's best sequence.
    assert_eq!(d.first_actions[d.action.index()], d.values);
}

#[test]
fn a_car_in_the_way_makes_every_sequence_unsafe_and_the_nominal_value_decides() {
    let cfg = CoreConfig::default();
    let road = Road::paper();
    let planner = Planner::new(cfg.clone());
    let v = 20.0;
    let ego = agent(&cfg, &road, 0.0, road.lane_centre(1), v, 1);
    // A slower car 12 m ahead: robust boxes make every sequence collide in the worst
    // case; nominally, braking keeps the ego clear of it.
    let mut slow = neighbour(&cfg, &road, "a", 12.0, 1, 15.0, 1.0);
    slow.agent.objective.v_ref = 15.0;
    let others = vec![slow];
    let d = planner.decide(Strategy::Robust, &road, &ego, &others).unwrap();
    assert_eq!(d.ranking, Ranking::NominalFallback);
    assert!(d.values.hazard_worst < 0.0);
    // The best nominal value: no first action does better.
    for v in &d.first_actions {
        assert!(v.hazard_worst < 0.0);
        assert!(v.nominal <= d.values.nominal);
    }
    // Nominally the chosen sequence stays clear: no collision-zone penalty (the safe
    // zones may touch: at most 1e4 per step), where the worst case is a collision.
    assert!(d.values.nominal > -1e5 && d.values.hazard_worst < 0.0, "{:?} {:?}", d.sequence.kinds(), d.values);
    // Without the fallback (`safety.nominal_fallback = false`) the worst case ranks there
    // too: the best worst value, whatever its nominal value.
    let strict =
        Planner::new(CoreConfig { safety: crate::config::SafetyConfig { nominal_fallback: false, ..cfg.safety.clone() }, ..cfg.clone() });
    let s = strict.decide(Strategy::Robust, &road, &ego, &others).unwrap();
    assert_eq!(s.ranking, Ranking::MaxMin);
    assert!(s.first_actions.iter().all(|v| v.worst <= s.values.worst));
}

#[test]
fn fallback_halvings_rank_by_the_largest_halved_boxes_that_leave_a_safe_plan() {
    let cfg = CoreConfig {
        safety: crate::config::SafetyConfig { fallback_halvings: 3, ..CoreConfig::default().safety },
        ..CoreConfig::default()
    };
    let road = Road::paper();
    let planner = Planner::new(cfg.clone());
    let ego = agent(&cfg, &road, 0.0, road.lane_centre(1), 20.0, 1);
    // The scene of the test above: robust's full boxes leave no plan safe.
    let mut slow = neighbour(&cfg, &road, "a", 12.0, 1, 15.0, 1.0);
    slow.agent.objective.v_ref = 15.0;
    let others = vec![slow];
    let d = planner.decide(Strategy::Robust, &road, &ego, &others).unwrap();
    let safe_at = |scale: f64| has_safe_plan(&planner.evaluate(&road, &ego, &others, &d.forecasts, scale));
    assert!(!safe_at(1.0));
    assert!(d.box_scale < 1.0 && d.box_scale >= 0.125, "{}", d.box_scale);
    // The largest halving that leaves a safe plan, ranked by the max-min at that size.
    assert!(safe_at(d.box_scale) && !safe_at(2.0 * d.box_scale));
    assert_eq!(d.ranking, Ranking::MaxMin);
    assert_eq!(d.values.hazard_worst, 0.0);
    assert!(d.first_actions.iter().all(|v| v.worst <= d.values.worst));
    // Nominal has no boxes to halve: its decision is untouched by the option.
    let n = planner.decide(Strategy::Nominal, &road, &ego, &others).unwrap();
    assert_eq!(n.box_scale, 1.0);
    assert_eq!(n, Planner::new(CoreConfig::default()).decide(Strategy::Nominal, &road, &ego, &others).unwrap());
}

#[test]
fn decisions_are_deterministic() {
    let cfg = CoreConfig::default();
    let road = Road::paper();
    let planner = Planner::new(cfg.clone());
    let (ego, others) = paper_scene(&cfg, &road, 0.6);
    let a = planner.decide(Strategy::Adaptive, &road, &ego, &others).unwrap();
    let b = planner.decide(Strategy::Adaptive, &road, &ego, &others).unwrap();
    assert_eq!(a, b);
}

#[test]
fn impossible_states_are_errors_not_panics() {
    let cfg = CoreConfig::default();
    let road = Road::paper();
    let planner = Planner::new(cfg.clone());
    let (ego, mut others) = paper_scene(&cfg, &road, 0.5);
    others[1].agent.state.x = f64::NAN;
    let e = planner.decide(Strategy::Adaptive, &road, &ego, &others).unwrap_err().to_string();
    assert!(e.contains("neighbour 3") && e.contains("non-finite"), "{e}");
    others[1].agent.state.x = 30.0;
    others[0].belief.p0 = 1.5;
    assert!(planner.decide(Strategy::Adaptive, &road, &ego, &others).unwrap_err().to_string().contains("P0 = 1.5"));
    let mut fast = ego;
    fast.state.v = f64::INFINITY;
    assert!(planner.decide(Strategy::Robust, &road, &fast, &[]).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Growing the disturbance sets (nominal, adaptive, robust) never raises the
    /// worst-case value of any sequence, and the nominal value does not depend on them,
    /// with the safe-distance rules on or off.
    #[test]
    fn robust_is_never_less_conservative_than_adaptive_nor_adaptive_than_nominal(
        cars in prop::collection::vec((-25.0..35.0f64, 0u32..3, 15.0..24.0f64, 0.0..1.0f64), 1..5),
        ego_lane in 0u32..3,
        rules in 0u8..4,
    ) {
        let cfg = with_rules(CoreConfig::default(), rules & 1 != 0, rules & 2 != 0);
        let road = Road::paper();
        let planner = Planner::new(cfg.clone());
        let ego = agent(&cfg, &road, 0.0, road.lane_centre(ego_lane), 19.4, 2);
        let others: Vec<Neighbour> = cars.iter().enumerate()
            .map(|(i, &(x, l, v, p0))| neighbour(&cfg, &road, &i.to_string(), x, l, v, p0)).collect();
        let predictions = planner.predict(&road, &ego, &others);
        let values = |s: Strategy| {
            let forecasts: Vec<Forecast> = others.iter().zip(&predictions).map(|(n, (l0, l1))| Forecast {
                id: n.id.clone(), level0: l0.clone(), level1: l1.clone(), belief: n.belief,
                box_per_step: s.box_per_step(&cfg.disturbance, &n.belief, n.may_move_across()),
            }).collect();
            planner.evaluate(&road, &ego, &others, &forecasts, 1.0)
        };
        let (n, a, r) = (values(Strategy::Nominal), values(Strategy::Adaptive), values(Strategy::Robust));
        for ((vn, va), vr) in n.iter().zip(&a).zip(&r) {
            prop_assert_eq!(vn.0, va.0);
            prop_assert!(vr.1.worst <= va.1.worst && va.1.worst <= vn.1.worst);
            prop_assert!(vr.1.hazard_worst <= va.1.hazard_worst && va.1.hazard_worst <= vn.1.hazard_worst);
            prop_assert_eq!(vn.1.nominal, vr.1.nominal);
            prop_assert_eq!(vn.1.worst, vn.1.nominal);
        }
    }
}

/// The motorway: three 3.5 m lanes; the ego at 30 m/s in the middle lane, to reach the left.
fn motorway() -> (CoreConfig, Road) {
    let mut cfg = CoreConfig::default();
    cfg.vehicle.v_min_kmh = 0.0;
    cfg.vehicle.v_max_kmh = 120.0;
    cfg.reward.v_ref_kmh = 120.0;
    cfg.actions.steer_nom = 0.00427;
    cfg.actions.steer_max = 0.00594;
    (cfg, Road::uniform(3, 3.5))
}

fn with_rules(mut cfg: CoreConfig, ahead: bool, cut_in: bool) -> CoreConfig {
    cfg.safety.safe_distance_ahead = ahead;
    cfg.safety.cut_in = cut_in;
    cfg
}

/// A leader 20 m ahead (bumper to bumper) at 25 m/s, the ego at 30 m/s: far from a
/// collision within the 1 s horizon, so the paper's planner keeps its speed (progress
/// pays); with the rule ahead, which asks for 15 + 90 - 52 + 2 = 55 m, it brakes hard.
#[test]
fn the_rule_ahead_brakes_for_a_slower_leader_the_paper_form_does_not() {
    let (cfg, road) = motorway();
    let ego = agent(&cfg, &road, 0.0, road.lane_centre(1), 30.0, 1);
    let leader = vec![neighbour(&cfg, &road, "l", 25.0, 1, 25.0, 0.0)];
    let brakes = |k: ActionKind| matches!(k, ActionKind::Decelerate | ActionKind::MaxDecelerate);
    let paper = Planner::new(cfg.clone()).decide(Strategy::Nominal, &road, &ego, &leader).unwrap();
    assert!(!brakes(paper.action), "{:?}", paper.sequence.kinds());
    let rss = Planner::new(with_rules(cfg, true, false)).decide(Strategy::Nominal, &road, &ego, &leader).unwrap();
    assert_eq!(rss.action, ActionKind::MaxDecelerate, "{:?}", rss.sequence.kinds());
    assert!(rss.values.nominal < -1e5, "{:?}", rss.values);
}

/// A follower in the target lane 15 m behind the ego (bumper to bumper), 6 m/s faster:
/// the paper's planner steers for the target lane at once, bringing its collision zone
/// within the 0.5 m margin of the follower's path within the horizon; with the cut-in
/// rule (the follower needs 36 + (36^2 - 30^2) / 6 + 2 = 104 m) the ego may edge
/// towards the lane line but keeps out of that path.
#[test]
fn the_cut_in_rule_waits_for_a_fast_follower_in_the_target_lane() {
    let (cfg, road) = motorway();
    let ego = agent(&cfg, &road, 0.0, road.lane_centre(1), 30.0, 2);
    let follower = vec![neighbour(&cfg, &road, "f", -20.0, 2, 36.0, 0.0)];
    // Where the follower's path begins: its collision zone's right edge less the margin.
    let path_edge = road.lane_centre(2) - ego.zones.c_half.y - cfg.safety.lateral_margin_m;
    let reaches_path = |p: &Planner, d: &Decision| {
        d.trajectory.iter().any(|s| p.reward(&road).settled_y(s, &ego.dims).max(s.y) + ego.zones.c_half.y > path_edge)
    };
    let paper = Planner::new(cfg.clone());
    let d = paper.decide(Strategy::Nominal, &road, &ego, &follower).unwrap();
    assert!(reaches_path(&paper, &d), "{:?} {:?}", d.sequence.kinds(), d.trajectory);
    let rss = Planner::new(with_rules(cfg.clone(), false, true));
    let d = rss.decide(Strategy::Nominal, &road, &ego, &follower).unwrap();
    assert!(!reaches_path(&rss, &d), "{:?} {:?}", d.sequence.kinds(), d.trajectory);
    assert_eq!(d.values.nominal, d.values.worst);
    // Without the follower the same planner heads into the lane.
    let d = rss.decide(Strategy::Nominal, &road, &ego, &[]).unwrap();
    assert!(reaches_path(&rss, &d), "{:?} {:?}", d.sequence.kinds(), d.trajectory);
}

/// The cut-in rule leaves alone a follower that is behind the ego in its own lane while
/// the ego is settled there: that one is the follower's to keep its distance.
#[test]
fn the_cut_in_rule_ignores_the_follower_in_the_ego_lane() {
    let (cfg, road) = motorway();
    let ego = agent(&cfg, &road, 0.0, road.lane_centre(1), 30.0, 1);
    let tailgater = vec![neighbour(&cfg, &road, "t", -8.0, 1, 32.0, 0.0)];
    let off = Planner::new(cfg.clone()).decide(Strategy::Nominal, &road, &ego, &tailgater).unwrap();
    let on = Planner::new(with_rules(cfg, false, true)).decide(Strategy::Nominal, &road, &ego, &tailgater).unwrap();
    assert_eq!(on.values, off.values);
    assert_eq!(on.sequence, off.sequence);
}

/// With both rules off (the paper scenarios' default) the decision is the paper's form.
#[test]
fn rules_off_give_the_paper_decision_exactly() {
    let cfg = CoreConfig::default();
    let road = Road::paper();
    let (ego, others) = paper_scene(&cfg, &road, 0.7);
    let paper = Planner::new(cfg.clone()).decide(Strategy::Adaptive, &road, &ego, &others).unwrap();
    let explicit = Planner::new(with_rules(cfg, false, false)).decide(Strategy::Adaptive, &road, &ego, &others).unwrap();
    assert_eq!(paper, explicit);
}

/// The scene of the one follower-into-ego collision at 800 veh/h/lane (seed 165): the ego
/// at 120 km/h, 1.35 m left of its lane's centre and still drifting left, a car of the
/// target lane 10 m behind it (bumper to bumper) at 37.8 m/s. No plan keeps clear of that
/// car's worst-case box within the horizon, so the nominal value ranks. With the cut-in
/// cost in full at any overlap, every plan pays the same and the lateral objective keeps
/// the ego on the lane line; graded by how deep the ego reaches into the other's lane, the
/// ego steers back.
#[test]
fn the_graded_cut_in_cost_steers_the_ego_back_from_a_fast_follower() {
    let (cfg, road) = motorway();
    let mut ego = agent(&cfg, &road, 0.0, road.lane_centre(1) + 1.35, 33.3, 2);
    ego.state.psi = 0.005;
    let follower = vec![neighbour(&cfg, &road, "f", -15.5, 2, 37.8, 1.0)];
    let mut cfg = with_rules(cfg, true, true);
    cfg.safety.lateral_reaction = true;
    let full = Planner::new(cfg.clone()).decide(Strategy::Adaptive, &road, &ego, &follower).unwrap();
    assert_eq!(full.ranking, Ranking::NominalFallback);
    let rightwards = |k: ActionKind| matches!(k, ActionKind::SlightRight | ActionKind::RightAccelerate);
    assert!(!rightwards(full.action), "{:?}", full.sequence.kinds());
    let full_leaves = Planner::new(cfg.clone()).evaluate(&road, &ego, &follower, &full.forecasts, 1.0);
    cfg.safety.cut_in_grading_m = 2.5;
    let planner = Planner::new(cfg);
    let graded = planner.decide(Strategy::Adaptive, &road, &ego, &follower).unwrap();
    assert_eq!(graded.ranking, Ranking::NominalFallback);
    assert!(rightwards(graded.action), "{:?}", graded.sequence.kinds());
    // Every sequence's worst case is the same for both (any overlap counts in full there);
    // only nominal values differ, and none rises.
    for ((s, g), (_, f)) in planner.evaluate(&road, &ego, &follower, &graded.forecasts, 1.0).iter().zip(&full_leaves) {
        assert_eq!(g.worst, f.worst, "{:?}", s.kinds());
        assert!(g.nominal >= f.nominal, "{:?}", s.kinds());
    }
}

/// A car beside the ego in its target lane, one 40 m ahead of it, all at one speed, and
/// room behind the car beside (no room in front of it): no
/// plan of a one-second horizon gets the ego into the lane, so the paper's objective point
/// keeps it beside the car; with gap seeking the objective point falls back to the gap
/// and the ego brakes for it. (Nominal: no disturbance box, so that the worst case of the
/// car beside does not push the ego aside and only the objective decides.)
#[test]
fn gap_seeking_drops_the_ego_back_behind_a_car_beside_it() {
    let (cfg, road) = motorway();
    let mut cfg = with_rules(cfg, true, true);
    let ego = agent(&cfg, &road, 0.0, road.lane_centre(1), 30.0, 2);
    let lane2 = |id: &str, x: f64| neighbour(&cfg, &road, id, x, 2, 30.0, 0.0);
    let others = vec![lane2("beside", 1.0), lane2("behind", -80.0), lane2("ahead", 40.0)];
    let brakes = |k: ActionKind| matches!(k, ActionKind::Decelerate | ActionKind::MaxDecelerate);
    let paper = Planner::new(cfg.clone());
    assert_eq!(paper.seeking_gap(&road, &ego, &others), ego);
    let keeps_pace = paper.decide(Strategy::Nominal, &road, &ego, &others).unwrap();
    assert!(!brakes(keeps_pace.action), "{:?}", keeps_pace.sequence.kinds());
    cfg.safety.gap_seeking = true;
    let seeking = Planner::new(cfg.clone());
    // At 30 m/s the ego needs 15 + 90 - 81.8 + 2 = 25.2 m behind the car beside (ahead
    // rule, braking 5 against 5.5 m/s^2), so its centre goes at most to
    // 1 - 2.75 - 25.2 - 2.75 = -29.7; the objective point closes that in 4 s over the 1 s horizon.
    let sought = seeking.seeking_gap(&road, &ego, &others).objective.x_ref;
    let need = cfg.safety.both_rules(seeking.model.actions.max_decel()).ahead.unwrap().required(30.0, 30.0) + cfg.safety.min_gap_m;
    let slot = 1.0 - 2.0 * ego.zones.c_half.x - need;
    assert!((sought - (30.0 + slot / 4.0)).abs() < 1e-9, "{sought} against slot {slot}");
    let drops_back = seeking.decide(Strategy::Nominal, &road, &ego, &others).unwrap();
    assert!(brakes(drops_back.action), "{:?}", drops_back.sequence.kinds());
    // In its target lane, or with room where it is, the ego keeps the paper's objective.
    let arrived = agent(&cfg, &road, 0.0, road.lane_centre(2), 30.0, 2);
    assert_eq!(seeking.seeking_gap(&road, &arrived, &others), arrived);
    assert_eq!(seeking.seeking_gap(&road, &ego, &others[1..]), ego);
}

/// The motorway with both rules and an acceleration lane (lane -1) from -500 to 300 m.
fn merge() -> (CoreConfig, Road) {
    let (cfg, _) = motorway();
    let span = crate::geometry::LaneSpan { from_x: -500.0, to_x: 300.0, lowest: -1, highest: 2 };
    (with_rules(cfg, true, true), Road { spans: vec![span], ..Road::uniform(3, 3.5) })
}

/// Merging from an acceleration lane (lane -1) into lane 0 with a car beside the ego there:
/// the ego is out of its target lane, so gap seeking moves its objective point back to the
/// gap behind that car, as in lane 1 above (the lane is the road's at the ego, not the
/// through lane nearest to it, which is the target lane itself).
#[test]
fn gap_seeking_counts_an_acceleration_lane_as_out_of_the_target_lane() {
    let (mut cfg, road) = merge();
    cfg.safety.gap_seeking = true;
    let ego = agent(&cfg, &road, 0.0, road.centre_of(-1), 30.0, 0);
    assert_eq!(road.lane_of(ego.state.y), 0, "the through lane nearest to the acceleration lane is the target");
    let lane0 = |id: &str, x: f64| neighbour(&cfg, &road, id, x, 0, 30.0, 0.0);
    let others = vec![lane0("beside", 1.0), lane0("behind", -80.0), lane0("ahead", 40.0)];
    let seeking = Planner::new(cfg.clone());
    let sought = seeking.seeking_gap(&road, &ego, &others).objective.x_ref;
    let need = cfg.safety.both_rules(seeking.model.actions.max_decel()).ahead.unwrap().required(30.0, 30.0) + cfg.safety.min_gap_m;
    let slot = 1.0 - 2.0 * ego.zones.c_half.x - need;
    assert!((sought - (30.0 + slot / 4.0)).abs() < 1e-9, "{sought} against slot {slot}");
    // Once in lane 0 the ego keeps the paper's objective.
    let merged = agent(&cfg, &road, 0.0, road.centre_of(0), 30.0, 0);
    assert_eq!(seeking.seeking_gap(&road, &merged, &others), merged);
}

/// Gap speed on an acceleration lane (lane -1) at 30 m/s beside an open gap of lane 0 whose
/// leader, 120 m ahead, and follower, 60 m behind, drive at 10 m/s (at the gap's speed the
/// rules ask 5 m + 2 m each way, so the ego's place admits it): the objective point moves
/// with the gap, at 10 m/s over the 1 s horizon (x + 10), not the paper's 200 m ahead.
/// Without a leader (the ego ahead of lane 0's cars), in lane 0, or with the switch off, the
/// paper's point stays.
#[test]
fn gap_speed_paces_the_merging_ego_with_the_leader_of_the_gap_beside_it() {
    let (mut cfg, road) = merge();
    let ego = agent(&cfg, &road, 0.0, road.centre_of(-1), 30.0, 0);
    let lane0 = |id: &str, x: f64, v: f64| neighbour(&cfg, &road, id, x, 0, v, 0.0);
    let others = vec![lane0("leader", 120.0, 10.0), lane0("follower", -60.0, 10.0)];
    let ahead_of_all = vec![lane0("behind", -60.0, 10.0)];
    assert_eq!(Planner::new(cfg.clone()).seeking_gap(&road, &ego, &others), ego, "off: the paper's point");
    cfg.safety.gap_speed = true;
    let pacing = Planner::new(cfg.clone());
    let paced = pacing.seeking_gap(&road, &ego, &others).objective;
    assert!((paced.x_ref - 10.0).abs() < 1e-9, "{paced:?}");
    assert_eq!(paced.v_ref, ego.objective.v_ref);
    assert_eq!(pacing.seeking_gap(&road, &ego, &ahead_of_all), ego, "no leader: the paper's point");
    let merged = agent(&cfg, &road, 0.0, road.centre_of(0), 30.0, 0);
    assert_eq!(pacing.seeking_gap(&road, &merged, &others), merged, "in the target lane: the paper's point");
}

/// An acceleration lane (lane -1) that ends 60 m ahead of the ego at 25 m/s, with a car
/// beside it in lane 0 at the same speed: with lane ends on, the end is a standing car and
/// the rule ahead (which asks 12.5 + 25^2 / 12 + 2 = 66.6 m) brakes hard; with them off the
/// end is only the off-road term, beyond the one-second horizon, and the ego keeps on.
#[test]
fn the_end_of_the_ego_lane_stops_it_when_the_lane_beside_is_taken() {
    let (cfg, _) = motorway();
    let span = crate::geometry::LaneSpan { from_x: -500.0, to_x: 60.0 + 2.5, lowest: -1, highest: 2 };
    let road = Road { spans: vec![span], ..Road::uniform(3, 3.5) };
    let ego = agent(&cfg, &road, 0.0, road.centre_of(-1), 25.0, 0);
    let beside = vec![neighbour(&cfg, &road, "b", 0.0, 0, 25.0, 0.0)];
    assert_eq!(road.lane_end(0.0, -1), Some(62.5));
    let brakes = |k: ActionKind| matches!(k, ActionKind::Decelerate | ActionKind::MaxDecelerate);
    let on = Planner::new(with_rules(cfg, true, true));
    let mut rules = on.config.clone();
    rules.safety.lane_ends = false;
    let off = Planner::new(rules);
    let d = on.decide(Strategy::Nominal, &road, &ego, &beside).unwrap();
    assert_eq!(d.action, ActionKind::MaxDecelerate, "{:?}", d.sequence.kinds());
    let d = off.decide(Strategy::Nominal, &road, &ego, &beside).unwrap();
    assert!(!brakes(d.action), "{:?}", d.sequence.kinds());
    // Straddling the lane line, its centre in lane 0 but its zone still in the lane that
    // ends, the ego sees the end too: its values change with the switch.
    let straddling = agent(&on.config, &road, 0.0, 0.3, 25.0, 0);
    let (a, b) =
        (on.decide(Strategy::Nominal, &road, &straddling, &[]).unwrap(), off.decide(Strategy::Nominal, &road, &straddling, &[]).unwrap());
    assert!(a.values.worst < b.values.worst, "{:?} {:?}", a.values, b.values);
    // Out of the lane that ends, nothing is added: in lane 0 both decide alike.
    let in_lane0 = agent(&on.config, &road, 0.0, road.centre_of(0), 25.0, 0);
    let (a, b) =
        (on.decide(Strategy::Nominal, &road, &in_lane0, &[]).unwrap(), off.decide(Strategy::Nominal, &road, &in_lane0, &[]).unwrap());
    assert_eq!((a.sequence, a.values), (b.sequence, b.values));
}

/// RSS's dangerous situation as the ego is now: the ego at 30 m/s, a leader in its lane at
/// 28 m/s. The rule ahead asks for 30 x 0.5 + 30^2 / 10 - 28^2 / 11 + 2 = 35.7 m bumper to
/// bumper: 34.5 m (centres 40 m apart, 5.5 m of collision zones) falls short, 39.5 m (45 m)
/// does not; nor does a car in the lane beside, nor anything with the switch or the rule off.
#[test]
fn the_ego_is_short_ahead_now_only_of_a_close_vehicle_in_its_path() {
    let (cfg, road) = motorway();
    let mut on = with_rules(cfg, true, true);
    on.safety.proper_response = true;
    let ego = agent(&on, &road, 0.0, road.lane_centre(1), 30.0, 2);
    assert_eq!(2.0 * ego.zones.c_half.x, 5.5);
    let leader = |x: f64, lane: u32| vec![neighbour(&on, &road, "l", x, lane, 28.0, 0.5)];
    let planner = Planner::new(on.clone());
    assert!(planner.short_ahead_now(&ego, &leader(40.0, 1)));
    assert!(!planner.short_ahead_now(&ego, &leader(45.0, 1)));
    assert!(!planner.short_ahead_now(&ego, &leader(40.0, 2)));
    assert!(!planner.short_ahead_now(&ego, &leader(-40.0, 1)), "a follower is not ahead");
    let off = CoreConfig { safety: SafetyConfig { proper_response: false, ..on.safety.clone() }, ..on.clone() };
    assert!(!Planner::new(off).short_ahead_now(&ego, &leader(40.0, 1)));
    let no_rule = CoreConfig { safety: SafetyConfig { safe_distance_ahead: false, ..on.safety.clone() }, ..on.clone() };
    assert!(!Planner::new(no_rule).short_ahead_now(&ego, &leader(40.0, 1)));
}

/// The proper response: short of the rule ahead, every strategy's first action brakes, and
/// the decision says why; with the gap kept, the same scene leaves the choice to the tree.
#[test]
fn short_ahead_the_first_action_brakes_whatever_the_strategy() {
    let (cfg, road) = motorway();
    let mut on = with_rules(cfg, true, true);
    on.safety.proper_response = true;
    let planner = Planner::new(on.clone());
    // Off its lane's centre towards the target lane, a fast car of the target lane behind.
    let ego = agent(&on, &road, 0.0, road.lane_centre(1) + 1.0, 30.0, 2);
    for strategy in Strategy::ALL {
        let mut scene = vec![neighbour(&on, &road, "l", 40.0, 1, 28.0, 1.0), neighbour(&on, &road, "f", -12.0, 2, 34.0, 1.0)];
        let d = planner.decide(strategy, &road, &ego, &scene).unwrap();
        assert!(d.must_brake && d.action.brakes(), "{strategy:?}: {:?}", d.sequence.kinds());
        scene[0].agent.state.x = 80.0;
        let d = planner.decide(strategy, &road, &ego, &scene).unwrap();
        assert!(!d.must_brake, "{strategy:?}");
    }
}

/// The leader guard by hand: the ego at 30 m/s, a leader of its lane at 28 m/s, both zones
/// 5.5 m long, braking 5 m/s^2 for both, a 0.5 s period and 2 m on top. The leader stops
/// within 28^2 / 10 = 78.4 m; keeping the speed for the period the ego needs 15 + 90 =
/// 105 m, so 28.6 m of gap (centres 34.1 m apart); at 4 m/s^2 15.5 + 102.4 = 117.9 m, 41.5
/// m of gap; braking at 2.5 m/s^2 14.6875 + 82.65625 = 97.34 m, 20.94 m; at 5 m/s^2 14.375 +
/// 75.625 = 90 m, 13.6 m.
#[test]
fn the_leader_guard_allows_what_leaves_room_to_stop_by_hand() {
    let (cfg, road) = motorway();
    let mut on = with_rules(cfg, true, true);
    on.safety.leader_guard = true;
    let planner = Planner::new(on.clone());
    let ego = agent(&on, &road, 0.0, road.lane_centre(1), 30.0, 2);
    let leader = |x: f64, lane: u32| vec![neighbour(&on, &road, "l", x, lane, 28.0, 0.5)];
    let allows = |x: f64, lane: u32, k: ActionKind| planner.guard_allows(&ego, &leader(x, lane), k);
    use ActionKind::*;
    // Centres 45 m apart (39.5 m of gap): every action but full acceleration.
    assert!(!allows(45.0, 1, MaxAccelerate) && allows(47.1, 1, MaxAccelerate));
    assert!(allows(45.0, 1, Accelerate) && allows(45.0, 1, Maintain) && allows(45.0, 1, SlightLeft));
    // 30 m (24.5 m of gap): braking only; 34.2 m: keeping the speed too, not 34.0 m.
    assert!(!allows(30.0, 1, Maintain) && !allows(30.0, 1, SlightRight) && allows(30.0, 1, Decelerate));
    assert!(allows(34.2, 1, Maintain) && !allows(34.0, 1, Maintain));
    assert!(!allows(26.3, 1, Decelerate) && allows(26.5, 1, Decelerate));
    assert!(!allows(19.0, 1, MaxDecelerate) && allows(19.2, 1, MaxDecelerate));
    // A car in the lane beside, and one behind, do not count.
    assert!(allows(20.0, 2, MaxAccelerate) && allows(-20.0, 1, MaxAccelerate));
    // A standing leader 3 m ahead: nothing is allowed, so the hardest braking is taken.
    let d = planner.decide(Strategy::Nominal, &road, &ego, &leader(8.5, 1)).unwrap();
    assert_eq!(d.action, MaxDecelerate);
    // The paper's planner does not brake 24.5 m behind the leader (no collision within its
    // 1 s horizon); with the guard it brakes and the decision says the guard chose.
    let paper = Planner::new(motorway().0).decide(Strategy::Nominal, &road, &ego, &leader(30.0, 1)).unwrap();
    assert!(!paper.action.brakes() && !paper.guarded, "{:?}", paper.sequence.kinds());
    let mut guarded = motorway().0;
    guarded.safety.leader_guard = true;
    let d = Planner::new(guarded).decide(Strategy::Nominal, &road, &ego, &leader(30.0, 1)).unwrap();
    assert!(d.action.brakes() && d.guarded, "{:?}", d.sequence.kinds());
}

/// Speed and distance over a period at constant acceleration, the speed held in [0, v_max].
#[test]
fn travel_holds_the_speed_within_its_limits() {
    let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12;
    assert!(close(travel(30.0, 2.0, 0.5, 40.0), (15.25, 31.0)));
    // Stops within the period: v^2 / (2 b).
    assert!(close(travel(1.0, -5.0, 0.5, 40.0), (0.1, 0.0)));
    // Reaches v_max after 0.25 s: 30 * 0.25 + 0.5 * 4 * 0.0625 + 31 * 0.25.
    assert!(close(travel(30.0, 4.0, 0.5, 31.0), (7.5 + 0.125 + 7.75, 31.0)));
    // Already above v_max: not raised, not snapped down.
    assert!(close(travel(35.0, 4.0, 0.5, 31.0), (17.5, 35.0)));
}

/// The follower guard by hand: the ego at 20 m/s in the middle lane's centre, heading 0.02
/// rad towards the left lane, a follower of the left lane at 28 m/s; both zones 5.5 m x 2.5
/// m (the ego's box across the road 1.3047 m half-wide at its heading), 0.5 m of lateral
/// margin. Holding `maintain`, the ego's zone is 0.4453 m from the follower's path now and
/// 0.2453 m after the period (0.4 m/s across), so it enters 0.5 + 0.6132 = 1.1132 s from
/// now, its rear then 22.26 - 2.77 = 19.49 m ahead of where its centre is now. The hard
/// cut-in rule (0.5 s, 5.5 m/s^2 for the follower, 3 m/s^2 for the ego) asks 14 + 71.27 -
/// 66.67 = 18.61 m, 20.61 m with the minimum gap; the follower covers 31.17 m by then, so its
/// centre must be at most 19.49 - 20.61 - 2.75 - 31.17 = -35.04 m; with a disturbance box of
/// 1 m per step, 2.23 m further back.
#[test]
fn the_follower_guard_rules_out_entering_a_followers_path_too_close_by_hand() {
    let (cfg, road) = motorway();
    let mut on = with_rules(cfg, true, true);
    on.safety.cut_in_hard_brake_mps2 = 5.5;
    on.safety.follower_guard_s = 4.0;
    let planner = Planner::new(on.clone());
    let mut ego = agent(&on, &road, 0.0, road.lane_centre(1), 20.0, 2);
    ego.state.psi = 0.02;
    let car = |x: f64, lane: u32| vec![neighbour(&on, &road, "f", x, lane, 28.0, 1.0)];
    let allows = |scene: &[Neighbour], box_x: f64, k: ActionKind| {
        planner.follower_guard_allows(&road, &ego, scene, &vec![Vec2::new(box_x, 0.0); scene.len()], k)
    };
    use ActionKind::*;
    assert!(!allows(&car(-34.99, 2), 0.0, Maintain) && allows(&car(-35.09, 2), 0.0, Maintain));
    assert!(!allows(&car(-37.22, 2), 1.0, Maintain) && allows(&car(-37.32, 2), 1.0, Maintain));
    // Slower (braking with the heading held) enters as soon but further back: ruled out too.
    assert!(!allows(&car(-35.09, 2), 0.0, MaxDecelerate));
    // Cars it does not move towards, in its own lane, two lanes over or ahead do not count.
    assert!(allows(&car(-20.0, 0), 0.0, Maintain) && allows(&car(-20.0, 1), 0.0, Maintain));
    let far_ego = Agent { state: VehicleState { y: road.lane_centre(0), ..ego.state }, ..ego };
    assert!(planner.follower_guard_allows(&road, &far_ego, &car(-20.0, 2), &[Vec2::zeros()], Maintain));
    assert!(allows(&car(5.0, 2), 0.0, Maintain));
    // Beyond the guard's look-ahead: a drift of 0.02 m/s across enters in more than 4 s.
    let drifting = Agent { state: VehicleState { psi: 0.001, ..ego.state }, ..ego };
    assert!(planner.follower_guard_allows(&road, &drifting, &car(-20.0, 2), &[Vec2::zeros()], Maintain));
    // Off, the decision is the tree's; on, with the follower 25 m back, no first action
    // that takes the ego on towards it is chosen, and the decision says the guard chose.
    let scene = car(-25.0, 2);
    let mut off = on.clone();
    off.safety.follower_guard_s = 0.0;
    let free = Planner::new(off).decide(Strategy::Nominal, &road, &ego, &scene).unwrap();
    assert!(!allows(&scene, 0.0, free.action) && !free.guarded, "{:?}", free.sequence.kinds());
    let d = planner.decide(Strategy::Nominal, &road, &ego, &scene).unwrap();
    assert!(allows(&scene, 0.0, d.action) && d.guarded, "{:?}", d.sequence.kinds());
}
