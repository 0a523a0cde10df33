//! The control loop in real SUMO: the ego is placed where its bicycle model says on
//! every network, the paper scenario matches the kinematic backend, staged collisions
//! are seen by SUMO and by geometry, the belief trends are those of the paper, and
//! runs are deterministic. libsumo runs one simulation per process: tests take a lock.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use lanegame::cosim::EgoStrategy;
use lanegame::experiment::run::{Backend, RunOutput, RunRequest, run, scenario_digest};
use lanegame::experiment::{LoadedScenario, RunRecord, RunStatus};
use lanegame::game::Level;
use lanegame::geometry::intersects_obb_obb;
use lanegame::model::ActionKind;
use lanegame::model::VehicleDims;
use lanegame::planner::Strategy;
use lanegame::sim::CollisionSource;

static SUMO: Mutex<()> = Mutex::new(());

fn lock() -> MutexGuard<'static, ()> {
    SUMO.lock().unwrap_or_else(|p| p.into_inner())
}

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name)
}

fn load(name: &str, overrides: &[(&str, &str)]) -> LoadedScenario {
    let o: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    LoadedScenario::load_with(&scenario_path(name), &o).unwrap()
}

fn go(scenario: LoadedScenario, strategy: EgoStrategy, seed: u64, backend: Backend, trace: bool) -> RunOutput {
    let req = RunRequest {
        base_digest: scenario_digest(&scenario),
        scenario,
        parameters: BTreeMap::new(),
        strategy,
        seed,
        backend,
        trace,
        sumo_outputs: None,
        gui: None,
    };
    run(&req).unwrap()
}

/// The records of adaptive SUMO runs of a scenario file, with overrides, on seeds `0..seeds`.
fn adaptive_records(scenario: &Path, overrides: &[(&str, &str)], seeds: u64) -> Vec<RunRecord> {
    let o: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    (0..seeds)
        .map(|seed| {
            let loaded = LoadedScenario::load_with(scenario, &o).unwrap();
            go(loaded, EgoStrategy::Planner(Strategy::Adaptive), seed, Backend::Sumo, false).record
        })
        .collect()
}

/// On the straight, the realistic and the curved network the adaptive ego changes lane
/// in light traffic without collision, and SUMO has it exactly where its bicycle model
/// put it, every step. Light traffic: the paper's three level-1 humans on the 4 m
/// networks; 400 vehicles per hour per lane of SUMO drivers on the 3.5 m motorway (where
/// a car alongside in the next lane overlaps the ego's zone under the worst case).
#[test]
fn adaptive_ego_changes_lane_on_every_network_placed_exactly() {
    let _g = lock();
    let cases = [
        ("highway3", load("paper.toml", &[])),
        ("curved3", load("paper.toml", &[("sumo.config", "\"../curved3/bare.sumocfg\""), ("sumo.origin_m", "950")])),
        ("motorway3", load("flow.toml", &[("flow.density_veh_h_lane", "400")])),
    ];
    for (net, scenario) in cases {
        let out = go(scenario, EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, true);
        assert_eq!(out.record.status, RunStatus::Completed, "{net}");
        let o = out.record.outcome.as_ref().unwrap();
        assert!(o.lane_change.is_some(), "{net}: no lane change");
        assert!(!o.collided && !o.collided_geometry && o.off_road_at_s.is_none(), "{net}: {o:?}");
        assert!(out.trace.len() > 100, "{net}");
        for row in &out.trace {
            let sensed = row.ego_sensed.expect("the ego is in SUMO");
            let (m, s) = (&row.ego, &sensed);
            let pos = (m.x - s.x).hypot(m.y - s.y);
            assert!(pos < 0.02, "{net} t={}: model ({:.3}, {:.3}) SUMO ({:.3}, {:.3})", row.time_s, m.x, m.y, s.x, s.y);
            assert!((m.psi - s.psi).abs() < 1e-3, "{net} t={}: heading {} vs {}", row.time_s, m.psi, s.psi);
            assert!((m.v - s.v).abs() < 0.01, "{net} t={}: speed {} vs {}", row.time_s, m.v, s.v);
        }
    }
}

/// From ramp3's on-ramp (lane -1 of route `ramp`) the ego merges into lane 0, the
/// rightmost through lane, before the acceleration lane drops: placed by its bicycle model
/// exactly where SUMO has it along the ramp, the junction and the acceleration lane, on
/// the road throughout; SUMO's own model, handed the same start, merges too.
#[test]
fn the_ego_merges_from_the_on_ramp_placed_exactly() {
    let _g = lock();
    let light = [("flow.density_veh_h_lane", "400")];
    let out = go(load("flow-onramp.toml", &light), EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, true);
    assert_eq!(out.record.status, RunStatus::Completed);
    let o = out.record.outcome.as_ref().unwrap();
    let first = &out.trace[0].ego;
    assert!((first.y + 1.75).abs() < 0.01 && (first.x - 250.0).abs() < 150.0, "the start on the ramp: {first:?}");
    let lc = o.lane_change.expect("merged");
    // The acceleration lane ends where edge e1 starts, about 806 m along the route.
    assert!(lc.x_m > 500.0 && lc.x_m < 800.0, "{lc:?}");
    assert!(!o.collided && !o.collided_geometry && o.off_road_at_s.is_none(), "{o:?}");
    for row in &out.trace {
        let sensed = row.ego_sensed.expect("the ego is in SUMO");
        let pos = (row.ego.x - sensed.x).hypot(row.ego.y - sensed.y);
        assert!(pos < 0.02, "t={}: model ({:.3}, {:.3}) SUMO ({:.3}, {:.3})", row.time_s, row.ego.x, row.ego.y, sensed.x, sensed.y);
    }
    let baseline = go(load("flow-onramp.toml", &light), EgoStrategy::Sumo, 0, Backend::Sumo, false);
    let o = baseline.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some() && !o.collided, "{o:?}");
}

/// With its lane change announced to SUMO's own lane-change model (`changeLane` every
/// second while out of the target lane), the ego is still exactly where its bicycle model
/// puts it, every step, and still changes lane.
#[test]
fn an_announced_lane_change_keeps_the_ego_where_its_model_puts_it() {
    let _g = lock();
    let s = load("flow.toml", &[("flow.density_veh_h_lane", "400"), ("sumo.announce_lane_change", "true")]);
    assert!(s.scenario.sumo.as_ref().unwrap().announce_lane_change);
    let out = go(s, EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, true);
    let o = out.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some() && !o.collided, "{o:?}");
    for row in &out.trace {
        let sensed = row.ego_sensed.expect("the ego is in SUMO");
        assert!((row.ego.x - sensed.x).hypot(row.ego.y - sensed.y) < 0.02, "t={}: model {:?} SUMO {:?}", row.time_s, row.ego, sensed);
    }
}

/// In SUMO traffic, a level-1 plan that keeps the safe distance ahead
/// (`core.prediction.safe_distance_ahead = "level1"`) brakes for a SUMO driver's close
/// leader where the level-0 plan does not, so the two predictions differ with the level-1
/// one braking harder far more often than without the rule (181 against 8 comparisons on
/// this run); and every neighbour starts at the configured prior. The rule and the prior
/// 0.5 are the flow defaults; the test switches them off for the comparison.
#[test]
fn a_level1_plan_keeping_the_safe_distance_tells_the_levels_apart_in_sumo_traffic() {
    let _g = lock();
    let base = [("flow.density_veh_h_lane", "1200")];
    let harder_braking_at_level1 = |extra: &[(&str, &str)]| {
        let overrides: Vec<(&str, &str)> = base.iter().chain(extra).copied().collect();
        let out = go(load("flow.toml", &overrides), EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, true);
        let beliefs = &out.record.beliefs;
        assert!(!beliefs.is_empty());
        let count = beliefs.values().flat_map(|h| &h.log).filter(|r| r.predicted.level1.accel < r.predicted.level0.accel).count();
        (count, beliefs.values().map(|h| h.p0[0].1).collect::<Vec<f64>>())
    };
    let (without, priors) =
        harder_braking_at_level1(&[("core.prediction.safe_distance_ahead", "\"none\""), ("core.belief.prior_p0", "1.0")]);
    assert!(priors.iter().all(|&p| p == 1.0), "{priors:?}");
    let (with, priors) = harder_braking_at_level1(&[]);
    assert!(priors.iter().all(|&p| p == 0.5), "{priors:?}");
    assert!(with >= 10 && with > 3 * without, "comparisons with level-1 braking harder: {with} with the rule, {without} without");
}

/// With no override, a flow scenario's belief tells SUMO's aggressive drivers from its
/// cautious ones (the classifying flow defaults: DESIGN section 11, docs/classifier.md): over
/// the drivers of four runs at 1200 veh/h/lane the AUC of the final `P0` is well above chance,
/// and the paper's belief (`experiments/scenarios/paper-belief.toml`) on the same runs is not.
#[test]
fn the_flow_defaults_classify_sumo_drivers_and_the_paper_belief_does_not() {
    let _g = lock();
    let auc = |scenario: &Path| {
        let scored: Vec<_> = adaptive_records(scenario, &[("flow.density_veh_h_lane", "1200")], 4)
            .iter()
            .flat_map(lanegame::report::neighbour_scores)
            .collect();
        lanegame::report::stats::auc(&scored).expect("both kinds of driver were scored")
    };
    let pinned = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/scenarios/paper-belief-flow.toml");
    let (defaults, paper) = (auc(&scenario_path("flow.toml")), auc(&pinned));
    eprintln!("AUC of the final P0 over seeds 0-3: {defaults:.3} with the flow defaults, {paper:.3} with the paper belief");
    assert!(
        defaults >= 0.7 && paper < 0.6,
        "AUC of the final P0: {defaults:.3} with the flow defaults, {paper:.3} with the paper's belief"
    );
}

/// With `core.disturbance.driver_lateral = "signalled"` a robust ego's box reaches across
/// the road by `W_d` only for the SUMO drivers whose blinker is on or who move sideways
/// (faster than 0.2 m/s), and by `W_m` alone for the others; with the default every box
/// has `W_d`.
#[test]
fn the_driver_box_reaches_across_the_road_only_for_sumo_drivers_that_signal_or_move_sideways() {
    let _g = lock();
    let (model, driver) = (0.05, 2.0 / 3.0);
    let lateral_boxes = |lateral: &str| {
        let out = go(
            load("flow.toml", &[("flow.density_veh_h_lane", "1200"), ("core.disturbance.driver_lateral", lateral)]),
            EgoStrategy::Planner(Strategy::Robust),
            0,
            Backend::Sumo,
            true,
        );
        let (mut on, mut off) = (vec![], vec![]);
        for row in out.trace.iter().filter(|r| r.decision.is_some()) {
            for f in &row.decision.as_ref().unwrap().forecasts {
                let n = row.neighbours.iter().find(|n| n.id == f.id).expect("a forecast is of a sensed neighbour");
                if n.signalling || (n.state.v * n.state.psi.sin()).abs() > 0.2 { on.push(f.box_m.1) } else { off.push(f.box_m.1) }
            }
        }
        (on, off)
    };
    let (on, off) = lateral_boxes("signalled");
    // Most forecasts are of drivers keeping to their lane (49 against 423 on this run).
    assert!(
        !on.is_empty() && off.len() > 4 * on.len(),
        "{} boxes of drivers signalling or moving sideways, {} of others",
        on.len(),
        off.len()
    );
    assert!(on.iter().all(|y| (y - model - driver).abs() < 1e-12), "{on:?}");
    assert!(off.iter().all(|y| (y - model).abs() < 1e-12), "{off:?}");
    let (on, off) = lateral_boxes("always");
    assert!(on.iter().chain(&off).all(|y| (y - model - driver).abs() < 1e-12));
}

/// `core.disturbance.driver_p0_min` / `driver_p0_max` bound the `P0` that scales adaptive's
/// boxes in a real run: capped at 0.5, a driver held for aggressive gets the prior's box
/// (0.1 + 0.5 * 5 / 1.5 m along the road) and one held for cautious a smaller one, its
/// belief's; held at 0.5 from both sides, every driver gets the prior's box.
#[test]
fn adaptive_boxes_follow_the_belief_only_within_the_driver_p0_bounds_in_sumo() {
    let _g = lock();
    let prior_box = 0.1 + 0.5 * 5.0 / 1.5;
    // (P0, box along the road) of every forecast of an adaptive run of flow.toml at 1200.
    let boxes = |bounds: &[(&str, &str)]| {
        let mut overrides = vec![("flow.density_veh_h_lane", "1200")];
        overrides.extend_from_slice(bounds);
        let out = go(load("flow.toml", &overrides), EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, true);
        let mut seen = vec![];
        for row in out.trace.iter().filter(|r| r.decision.is_some()) {
            for f in &row.decision.as_ref().unwrap().forecasts {
                let n = row.neighbours.iter().find(|n| n.id == f.id).expect("a forecast is of a sensed neighbour");
                seen.push((n.p0, f.box_m.0));
            }
        }
        seen
    };
    let capped = boxes(&[("core.disturbance.driver_p0_max", "0.5")]);
    let (above, below): (Vec<_>, Vec<_>) = capped.iter().partition(|(p0, _)| *p0 >= 0.5);
    assert!(above.len() > 10 && below.len() > 10, "{} forecasts at P0 >= 0.5, {} below", above.len(), below.len());
    assert!(above.iter().all(|(_, x)| (x - prior_box).abs() < 1e-9), "{above:?}");
    assert!(below.iter().all(|(p0, x)| (x - (0.1 + p0 * 5.0 / 1.5)).abs() < 1e-9 && *x < prior_box), "{below:?}");
    let held = boxes(&[("core.disturbance.driver_p0_min", "0.5"), ("core.disturbance.driver_p0_max", "0.5")]);
    assert!(held.iter().any(|(p0, _)| *p0 < 0.4) && held.iter().any(|(p0, _)| *p0 > 0.6), "the belief still moves");
    assert!(held.iter().all(|(_, x)| (x - prior_box).abs() < 1e-9), "{held:?}");
}

/// The road frame of each bundled network, built from SUMO's lane shapes, puts every
/// lane's centre line at its lane centre and maps poses there and back to within
/// centimetres; on ramp3 also along the route from the on-ramp, whose one lane is frame
/// lane -1 and the reference line there the ramp's centre line moved one lane left.
#[test]
fn road_frame_of_every_network_matches_sumo_lanes() {
    use lanegame::sim::sumo::{StartOptions, Sumo};
    use lanegame::sim::sumo_world::route_geometry;
    let _g = lock();
    let routes =
        [("highway3", "main"), ("motorway3", "main"), ("motorway160", "main"), ("curved3", "main"), ("ramp3", "main"), ("ramp3", "ramp")];
    for (net, route) in routes {
        let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("sumo_nets/{net}/bare.sumocfg"));
        let mut sumo = Sumo::start(&StartOptions::config(&cfg)).unwrap();
        let g = route_geometry(&sumo, route).unwrap();
        let w = g.road.lane_width;
        assert_eq!(g.road.lanes, 3, "{net}");
        // Every lane of every edge, the extra ones of ramp3's acceleration edge and the
        // ramp included: SUMO lane k of an edge is frame lane k - offset, and the road's
        // drivable lanes there are the edge's.
        let mut lanes_by_edge = Vec::new();
        for ((edge, start), &offset) in g.edges.iter().zip(&g.lane_offsets) {
            let n = sumo.lane_count(edge).unwrap() as i32;
            assert_eq!(g.road.lanes_at(*start + 1.0), (i64::from(-offset), i64::from(n - 1 - offset)), "{net} {route} {edge}");
            lanes_by_edge.push((edge.clone(), -offset, n - 1 - offset));
            for k in 0..n {
                for (x, y) in sumo.lane_shape(&format!("{edge}_{k}")).unwrap() {
                    let p = g.frame.to_frame(lanegame::geometry::Vec2::new(x, y)).unwrap();
                    let want = f64::from(k - offset) * w;
                    assert!((p.d - want).abs() < 0.05, "{net} {route} {edge}_{k} at ({x:.1}, {y:.1}): offset {:.3}, expected {want}", p.d);
                }
            }
        }
        let e = |id: &str, lo: i32, hi: i32| (id.to_string(), lo, hi);
        match (net, route) {
            ("ramp3", "main") => assert_eq!(lanes_by_edge, vec![e("e0", 0, 2), e("acc", -1, 2), e("e1", 0, 2)]),
            ("ramp3", "ramp") => assert_eq!(lanes_by_edge, vec![e("ramp", -1, -1), e("acc", -1, 2), e("e1", 0, 2)]),
            _ => assert!(g.road.spans.is_empty(), "{net}"),
        }
        if net == "ramp3" {
            // The acceleration lane ends where SUMO's lane acc_0 ends, not at the next edge
            // (a junction later): the ego must be off it by then or SUMO removes it.
            let (acc_start, e1_start) = (g.edges[1].1, g.edges[2].1);
            let acc_end = acc_start + sumo.lane_length_m("acc_0").unwrap();
            assert!(e1_start > acc_end + 1.0, "ramp3 has a junction after acc: {acc_end} .. {e1_start}");
            let last_span = g.road.spans.last().unwrap();
            assert!((last_span.to_x - acc_end).abs() < 0.1, "{route}: lane -1 ends at {}, SUMO's acc_0 at {acc_end}", last_span.to_x);
            assert_eq!(g.road.lanes_at(acc_end - 0.5), (-1, 2), "{route}");
            assert_eq!(g.road.lanes_at(acc_end + 0.5), (0, 2), "{route}");
        }
        let mut s = 10.0;
        while s < g.frame.length() - 10.0 {
            for d in [-1.0, 0.0, 3.3, 7.9, 9.0] {
                let pose = g.frame.pose_to_world(s, d, 0.05, 20.0);
                let (back, psi, v) = g.frame.pose_to_frame(&pose).unwrap();
                assert!((back.s - s).abs() < 0.01 && (back.d - d).abs() < 0.01, "{net} ({s}, {d}) -> ({}, {})", back.s, back.d);
                assert!((psi - 0.05).abs() < 1e-6 && (v - 20.0).abs() < 1e-6);
            }
            s += 7.3;
        }
        sumo.close().unwrap();
    }
}

/// The paper scenario in SUMO (remote-controlled level-1 humans) against the kinematic
/// backend at SUMO's 0.1 s step: the same decisions and lane change; and against the
/// paper's own 0.5 s simulation: the same lane change within one step of travel.
#[test]
fn paper_scenario_in_sumo_reproduces_the_kinematic_backend() {
    let _g = lock();
    let strategy = EgoStrategy::Planner(Strategy::Adaptive);
    let in_sumo = go(load("paper.toml", &[]), strategy.clone(), 3, Backend::Sumo, false);
    let fine = go(load("paper.toml", &[("kinematic_step_s", "0.1")]), strategy.clone(), 3, Backend::Kinematic, false);
    let coarse = go(load("paper.toml", &[]), strategy, 3, Backend::Kinematic, false);
    let first = |o: &RunOutput| o.record.actions.iter().take(8).map(|&(_, a)| a).collect::<Vec<ActionKind>>();
    assert_eq!(first(&in_sumo), first(&fine));
    let d = |o: &RunOutput| o.record.outcome.as_ref().unwrap().lane_change.expect("lane change").distance_m;
    assert!((d(&in_sumo) - d(&fine)).abs() < 1.0, "{} vs {}", d(&in_sumo), d(&fine));
    // The paper's simulation moves in 0.5 s steps and sees the lane change complete only
    // at one of them: its distance is known to within one step of travel (12.5 m at the
    // 90 km/h the ego reaches), and the integration differs slightly within the step.
    assert!((d(&in_sumo) - d(&coarse)).abs() < 12.5, "{} vs {}", d(&in_sumo), d(&coarse));
}

/// An ego driven into vehicle 4 by a fixed steer-left sequence is a collision for
/// SUMO and for geometry.
#[test]
fn a_forced_collision_is_seen_by_sumo_and_by_geometry() {
    let _g = lock();
    let mut s = load("paper.toml", &[]);
    for h in &mut s.scenario.humans {
        h.level = Level::Level0;
    }
    let out = go(s, EgoStrategy::Fixed(vec![ActionKind::LeftAccelerate]), 0, Backend::Sumo, false);
    let o = out.record.outcome.as_ref().unwrap();
    assert!(o.collided, "{:?}", o.collisions);
    assert!(o.collided_geometry);
    for source in [CollisionSource::Sumo, CollisionSource::Geometry] {
        assert!(o.collisions.iter().any(|c| c.source == source && c.involves("ego") && c.involves("4")), "{source:?}: {:?}", o.collisions);
    }
}

/// Level-1 humans: `P0` of vehicle 4 falls once its two predictions differ; level-0
/// humans: it stays at 1.
#[test]
fn belief_trends_of_level1_and_level0_humans() {
    let _g = lock();
    let out = go(load("paper.toml", &[]), EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, false);
    let h = &out.record.beliefs["4"];
    assert!(h.updates > 0 && h.final_p0 < 0.5, "{h:?}");
    let mut s = load("paper.toml", &[]);
    for human in &mut s.scenario.humans {
        human.level = Level::Level0;
    }
    let out = go(s, EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, false);
    for (id, h) in &out.record.beliefs {
        assert_eq!(h.final_p0, 1.0, "{id}: {h:?}");
    }
}

/// Same scenario, strategy and seed twice: the same record byte for byte, timing apart.
#[test]
fn runs_are_deterministic() {
    let _g = lock();
    let json = |o: RunOutput| {
        let mut r = o.record;
        r.timing = Default::default();
        r.to_json()
    };
    let s = || load("paper-sumo.toml", &[]);
    let a = json(go(s(), EgoStrategy::Planner(Strategy::Robust), 5, Backend::Sumo, false));
    let b = json(go(s(), EgoStrategy::Planner(Strategy::Robust), 5, Backend::Sumo, false));
    assert_eq!(a, b);
}

/// SUMO's own lane-change model, asked through the API, makes the same lane change.
#[test]
fn sumo_strategy_hands_the_lane_change_to_sumo() {
    let _g = lock();
    let out = go(load("paper-sumo.toml", &[("duration_s", "20")]), EgoStrategy::Sumo, 0, Backend::Sumo, false);
    assert_eq!(out.record.status, RunStatus::Completed);
    let o = out.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some(), "{o:?}");
    assert!(out.record.actions.is_empty());
}

/// On ramp3 (an on-ramp whose acceleration lane joins as a fourth lane and drops again)
/// the adaptive ego crosses the merge and changes lane; SUMO has it where its model put it
/// on every edge, the 4-lane one included (there frame lane k is SUMO lane k + 1); the
/// on-ramp's drivers are seen on the acceleration lane (right of the road, y < 0) with
/// their actions inferred, as every neighbour's are for the prediction.
#[test]
fn ramp_drivers_are_seen_right_of_the_road_and_the_ego_crosses_the_merge() {
    let _g = lock();
    let out = go(load("flow-ramp.toml", &[]), EgoStrategy::Planner(Strategy::Adaptive), 0, Backend::Sumo, true);
    assert_eq!(out.record.status, RunStatus::Completed);
    let o = out.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some() && !o.collided && o.off_road_at_s.is_none(), "{o:?}");
    let mut ramp_seen = 0;
    let mut ramp_inferred = 0;
    for row in &out.trace {
        let s = row.ego_sensed.expect("the ego is in SUMO");
        assert!(
            (row.ego.x - s.x).hypot(row.ego.y - s.y) < 0.02,
            "t={}: model ({:.3}, {:.3}) SUMO ({:.3}, {:.3})",
            row.time_s,
            row.ego.x,
            row.ego.y,
            s.x,
            s.y
        );
        for n in row.neighbours.iter().filter(|n| n.id.starts_with("ramp.")) {
            if n.state.y < 0.0 {
                ramp_seen += 1;
                ramp_inferred += usize::from(n.observed.is_some());
            }
        }
    }
    assert!(ramp_seen > 0 && ramp_inferred > 0, "ramp drivers seen {ramp_seen} times, inferred {ramp_inferred}");
    // The ego passed the acceleration edge (from 1437.7 m to 1797.5 m along the route).
    assert!(out.trace.iter().any(|r| (1440.0..1790.0).contains(&r.ego.x)));
    // SUMO's own lane change, asked for frame lane 2: on the acceleration edge that is SUMO
    // lane 3, and it is there (without the ramp's traffic) that SUMO completes it.
    let out = go(load("flow-ramp.toml", &[("sumo.config", "\"../ramp3/bare.sumocfg\"")]), EgoStrategy::Sumo, 0, Backend::Sumo, false);
    let lc = out.record.outcome.as_ref().unwrap().lane_change.expect("SUMO changes lane");
    assert!((1437.7..1797.5).contains(&lc.x_m), "lane change at {}", lc.x_m);
}

/// Straightening brakes in SUMO (`core.actions.braking_straightens`, on in the merge): over
/// every decision period that brakes, the ego's heading moves towards the heading that takes
/// it to the centre of the lane its centre is in within 2 s; with the paper's braking the
/// heading stays as it was. The merge, seed 0, the ego placed where its model says (the test
/// above checks that placement).
#[test]
fn braking_straightens_the_merging_ego_and_the_paper_braking_holds_its_heading() {
    let _g = lock();
    for straighten in [true, false] {
        let flag = if straighten { "true" } else { "false" };
        let out = go(
            load("flow-onramp.toml", &[("core.actions.braking_straightens", flag)]),
            EgoStrategy::Planner(Strategy::Adaptive),
            0,
            Backend::Sumo,
            true,
        );
        let width = out.record.outcome.as_ref().unwrap().road.lane_width;
        let rows = &out.trace;
        let mut checked = 0;
        for (i, row) in rows.iter().enumerate() {
            let (Some(d), Some(after)) = (&row.decision, rows.get(i + 5)) else { continue };
            if !d.sequence[0].brakes() || row.ego.v < 1.0 {
                continue;
            }
            let (before, after) = (row.ego, after.ego);
            let centre = ((before.y / width).floor() + 0.5) * width;
            let target = ((centre - before.y) / (2.0 * before.v)).clamp(-0.1, 0.1).asin();
            if straighten {
                if (before.psi - target).abs() > 1e-4 {
                    checked += 1;
                    assert!(
                        (after.psi - target).abs() < (before.psi - target).abs(),
                        "t={}: {before:?} -> {after:?}, target {target}",
                        row.time_s
                    );
                }
            } else {
                checked += 1;
                assert!((after.psi - before.psi).abs() < 1e-9, "t={}: {before:?} -> {after:?}", row.time_s);
            }
        }
        assert!(checked >= 3, "straighten = {straighten}: only {checked} braking periods to check");
    }
}

/// Growing steering on the merge (`core.actions.lateral_accel_steering`, on the added lanes
/// by default there): seed 10005, where the ego meets lane 0's stop-and-go queue at the
/// acceleration lane's end. With the paper's steering it brakes to a stand there and waits to
/// the time limit (a car standing moves sideways not at all, and at walking pace only over
/// some 50 m of road); as bundled, the angles growing below the limit on the acceleration
/// lane, it merges, on the road and without a contact, and there it steers by more than the
/// paper's largest angle.
#[test]
fn growing_steering_lets_the_ego_merge_where_the_paper_steering_waits_at_the_lane_end() {
    let _g = lock();
    let paper = go(
        load("flow-onramp.toml", &[("core.actions.lateral_accel_steering", "\"off\"")]),
        EgoStrategy::Planner(Strategy::Adaptive),
        10005,
        Backend::Sumo,
        true,
    );
    let o = paper.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_none(), "{o:?}");
    let last = paper.trace.last().unwrap().ego;
    assert!(last.v < 0.5 && last.y < 0.0 && last.x > 750.0, "not waiting at the lane end: {last:?}");
    let grown = go(load("flow-onramp.toml", &[]), EgoStrategy::Planner(Strategy::Adaptive), 10005, Backend::Sumo, true);
    let o = grown.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some_and(|lc| lc.x_m < 801.0), "{o:?}");
    assert!(!o.collided && !o.collided_geometry && o.off_road_at_s.is_none(), "{o:?}");
    let cfg = &grown.record.config;
    let steers = grown
        .trace
        .windows(2)
        .filter(|w| w[0].ego.y < 0.0 && w[0].ego.v > 1.0)
        .map(|w| lanegame::model::infer_action(&w[0].ego, &w[1].ego, &cfg.dims(), w[1].time_s - w[0].time_s).steer.abs());
    let widest = steers.fold(0.0, f64::max);
    assert!(
        widest > cfg.actions.steer_max,
        "on the acceleration lane it steered at most {widest} rad (paper's largest {})",
        cfg.actions.steer_max
    );
}

/// Adaptive on the merge with its steering growing as `growth` says (a TOML value of
/// `core.actions.lateral_accel_steering`), traced.
fn merge_with_growth(growth: &str, seed: u64) -> RunOutput {
    let scenario = load("flow-onramp.toml", &[("core.actions.lateral_accel_steering", growth)]);
    go(scenario, EgoStrategy::Planner(Strategy::Adaptive), seed, Backend::Sumo, true)
}

/// Growing steering on the added lanes only (`core.actions.lateral_accel_steering =
/// "added_lanes"`, the merge's default): seed 10198, where with the angles growing everywhere
/// the ego, slowed to walking pace at the acceleration lane's end, runs past the end, off the
/// road. Grown only on the acceleration lane, it merges
/// before the lane's end and stays on the road to the section's end without a contact, and
/// once its centre is in lane 0 its steering is never larger than the paper's largest angle.
/// (Over 200 seeds, 15 runs left the road with the growth everywhere against 1 with it on the
/// added lanes only, results/merge-steering; on one seed the two runs differ in more than the
/// steering, so this is the behaviour on that seed, not the cause.)
#[test]
fn steering_grown_only_on_the_added_lanes_keeps_the_merged_ego_on_the_road() {
    let _g = lock();
    let with = |growth: &str| merge_with_growth(growth, 10198);
    let everywhere = with("\"everywhere\"");
    let o = everywhere.record.outcome.as_ref().unwrap();
    assert!(o.off_road_at_s.is_some(), "{o:?}");
    let added = with("\"added_lanes\"");
    let o = added.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some_and(|lc| lc.x_m < 801.0), "{o:?}");
    assert!(!o.collided && !o.collided_geometry && o.off_road_at_s.is_none() && o.end == lanegame::cosim::EndReason::SectionEnd, "{o:?}");
    let cfg = &added.record.config;
    let in_lane_0 = added.trace.windows(2).filter(|w| w[0].decision.is_some() && w[0].ego.y > 0.0 && w[0].ego.v > 0.5);
    let steers: Vec<f64> = in_lane_0
        .map(|w| lanegame::model::infer_action(&w[0].ego, &w[1].ego, &cfg.dims(), w[1].time_s - w[0].time_s).steer.abs())
        .collect();
    assert!(steers.len() > 20, "only {} decisions in lane 0", steers.len());
    let widest = steers.iter().copied().fold(0.0, f64::max);
    assert!(widest <= cfg.actions.steer_max + 1e-6, "in lane 0 it steered by {widest} rad (paper's largest {})", cfg.actions.steer_max);
}

/// Growing steering back towards the road on the through lanes (`"added_lanes_and_back"`, a
/// switch): seed 12064, where the ego reaches lane 0 slowly, with a heading of more than 0.05
/// rad to the left taken with the angles grown on the acceleration lane. As bundled it then
/// turns right with the paper's angles, which at walking pace hardly turn a car: 5 s later the
/// heading is still above 0.04 rad. Turning back, the heading is under 0.02 rad within 1 s.
/// (First traced on seed 12166, where the heading kept as bundled let the ego's side creep
/// into lane 1 and a passing car touch it; since the neighbours' lanes are taken across the
/// road, that run no longer reaches lane 0 so.)
#[test]
fn steering_grown_back_towards_the_road_undoes_the_merged_egos_heading_at_walking_pace() {
    let _g = lock();
    let with = |growth: &str| merge_with_growth(growth, 12064);
    // The headings over `seconds` from the first step in lane 0 at walking pace with the
    // merge's heading.
    let headings = |run: &RunOutput, seconds: f64| -> Vec<f64> {
        let rows = &run.trace;
        let first =
            rows.iter().position(|r| r.ego.y > 0.05 && r.ego.v < 6.0 && r.ego.psi > 0.05).expect("never in lane 0 slowly with a heading");
        let t0 = rows[first].time_s;
        rows[first..].iter().take_while(|r| r.time_s <= t0 + seconds + 1e-9).map(|r| r.ego.psi).collect()
    };
    let added = with("\"added_lanes\"");
    let kept = headings(&added, 5.0);
    assert!(kept.len() > 40 && kept.iter().all(|&psi| psi > 0.04), "{kept:?}");
    let back = with("\"added_lanes_and_back\"");
    let undone = headings(&back, 1.0);
    assert!(undone.iter().any(|&psi| psi.abs() < 0.02), "{undone:?}");
    let o = back.record.outcome.as_ref().unwrap();
    assert!(!o.collided && !o.collided_geometry, "{o:?}");
}

/// The follower guard (`core.safety.follower_guard_s`, 4 s on the merge): seed 12149, where
/// the ego reaches lane 0 at walking pace with a heading of some 0.05 rad to the left, which
/// the paper's angles hardly undo at that speed. Without the guard it drifts on towards lane 1
/// while a car there comes up at 16-27 m/s, which touches the ego's side at 152.3 s (SUMO's
/// judge). With the guard the first actions that would take the ego into that car's path too
/// close are ruled out (the decisions say `guarded`), the ego waits in lane 0 until the car has
/// passed, and nothing touches it.
#[test]
fn the_follower_guard_keeps_the_merged_ego_out_of_the_path_of_a_closing_car_beside() {
    let _g = lock();
    let run = |guard: &str| {
        let scenario = load("flow-onramp.toml", &[("core.safety.follower_guard_s", guard)]);
        go(scenario, EgoStrategy::Planner(Strategy::Adaptive), 12149, Backend::Sumo, true)
    };
    let off = run("0.0");
    let o = off.record.outcome.as_ref().unwrap();
    assert!(o.collided && o.ego_collisions.iter().any(|c| c.other == "lane1.27"), "{o:?}");
    let on = run("4.0");
    let o = on.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some() && !o.collided && !o.collided_geometry && o.off_road_at_s.is_none(), "{o:?}");
    let guarded = on.trace.iter().filter(|r| r.decision.as_ref().is_some_and(|d| d.guarded)).count();
    let guarded_off = off.trace.iter().filter(|r| r.decision.as_ref().is_some_and(|d| d.guarded)).count();
    assert!(guarded > guarded_off + 10, "{guarded} guarded decisions with the follower guard, {guarded_off} without");
}

/// The acceleration lane's end judged by the car's exact shape (seed 12016): the ego reaches
/// the end at walking pace across the line, its centre in lane 0 with a heading of some
/// 0.06 rad to the left, the rear corner of its collision zone still over the acceleration
/// lane. Judged by the zone's extent across the road over its whole length, any move on put
/// that corner past the end, and the ego stood there to the time limit without merging; cut
/// at the end, only the part behind it is over the lane, and the ego moves on past the end
/// with that corner still over the lane and completes the merge on the road.
#[test]
fn an_ego_across_the_line_at_the_lane_end_moves_on_while_its_rear_corner_is_over_the_lane() {
    let _g = lock();
    let scenario = load("flow-onramp.toml", &[]);
    let core = &scenario.scenario.core;
    let zones = lanegame::game::ZoneShape::new(&core.dims(), &core.reward);
    let out = go(scenario.clone(), EgoStrategy::Planner(Strategy::Adaptive), 12016, Backend::Sumo, true);
    let o = out.record.outcome.as_ref().unwrap();
    let end = o.road.spans.iter().map(|s| s.to_x).filter(|x| x.abs() < 1e300).fold(f64::MIN, f64::max);
    assert!((end - 801.8).abs() < 0.1, "the acceleration lane ends at {end} m");
    let across_the_end = out.trace.iter().filter(|r| {
        let b = zones.c_at(&r.ego).aabb();
        r.ego.y > 0.0 && b.centre.x + b.half.x > end && b.centre.y - b.half.y < 0.0
    });
    assert!(across_the_end.count() >= 3, "the ego never moved on past the end with its zone's corner over the lane");
    assert!(o.lane_change.is_some() && o.off_road_at_s.is_none() && !o.collided && !o.collided_geometry, "{o:?}");
}

/// A car on the main road before the merge is seen where it will join the route (issue 21):
/// on the merge (the ego's route the on-ramp, seed 12096) the main road converges on the ramp
/// at 9 degrees, and projected on the ramp's frame its cars came in across the road, up to
/// 22 m left, heading 0.16 rad right, and the predictions took them on across into the
/// acceleration lane; under the nominal fallback the ego then moved left in front of one 14 m
/// behind and 8 m/s faster, which ran into its side at 129.5 s. Seen along their lanes, as on
/// lane 0 they lead into, every one of them is on the through lanes heading along the road
/// (within the angle of a lane change; 0.02 rad on average), and the ego merges without a
/// contact.
#[test]
fn cars_before_the_merge_are_seen_on_the_lanes_they_lead_into() {
    let _g = lock();
    let out = go(load("flow-onramp.toml", &[]), EgoStrategy::Planner(Strategy::Adaptive), 12096, Backend::Sumo, true);
    let before_the_merge: Vec<_> = out
        .trace
        .iter()
        .filter(|row| row.ego.x < 420.0)
        .flat_map(|row| row.neighbours.iter().filter(|n| n.state.x < 420.0 && n.state.y > 0.0).map(move |n| (row.time_s, n)))
        .collect();
    assert!(before_the_merge.len() > 50, "only {} sightings of the main road before the merge", before_the_merge.len());
    for (t, n) in &before_the_merge {
        assert!(n.state.y < 10.5 && n.state.psi.abs() < 0.1, "t={t}: {} at {:?}", n.id, n.state);
    }
    let mean_heading = before_the_merge.iter().map(|(_, n)| n.state.psi.abs()).sum::<f64>() / before_the_merge.len() as f64;
    assert!(mean_heading < 0.02, "mean heading off the road's {mean_heading} rad");
    let o = out.record.outcome.as_ref().unwrap();
    assert!(o.lane_change.is_some() && !o.collided && !o.collided_geometry && o.off_road_at_s.is_none(), "{o:?}");
}

/// Only the road's traffic is traffic (issue 24): on `crossing3` the opposite carriageway
/// runs 14 m to the left of the motorway and a bridge crosses it at x = 2000 m without a
/// junction. Their cars come within the sensor's 100 m of the ego (SUMO's FCD output shows
/// it), but none is ever a neighbour of the ego, and none is a collision by the geometric
/// judge, though the bridge's cars pass right over the ego's lane.
#[test]
fn cars_on_a_bridge_and_the_opposite_carriageway_are_not_neighbours() {
    let _g = lock();
    let dir = tempfile::tempdir().unwrap();
    let overrides = [("sumo.config", "\"../crossing3/cross.sumocfg\""), ("flow.density_veh_h_lane", "800"), ("flow.section_m", "1500")];
    let scenario = load("flow.toml", &overrides);
    let req = RunRequest {
        base_digest: scenario_digest(&scenario),
        scenario,
        parameters: BTreeMap::new(),
        strategy: EgoStrategy::Planner(Strategy::Adaptive),
        seed: 0,
        backend: Backend::Sumo,
        trace: true,
        sumo_outputs: Some(dir.path().to_path_buf()),
        gui: None,
    };
    let out = run(&req).unwrap();
    let o = out.record.outcome.as_ref().unwrap();
    let off_road = |id: &str| id.starts_with("opposite.") || id.starts_with("bridge.");
    assert!(out.trace.iter().any(|r| r.ego.x > 2050.0), "the ego passes under the bridge");
    assert!(out.trace.iter().all(|r| r.neighbours.iter().all(|n| !off_road(&n.id))), "a car off the road was a neighbour");
    assert!(out.trace.iter().any(|r| !r.neighbours.is_empty()), "the motorway's own cars are neighbours");
    assert!(o.collisions.iter().all(|c| !off_road(&c.b) && !off_road(&c.a)), "{:?}", o.collisions);
    // SUMO's own record: the off-road cars were within 100 m of the ego's front bumper.
    let fcd = std::fs::read_to_string(dir.path().join("fcd.xml")).unwrap();
    let (mut near, mut ego) = (0, None::<(f64, f64)>);
    let mut others: Vec<(f64, f64)> = vec![];
    let attr = |line: &str, key: &str| -> Option<String> {
        let start = line.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(line[start..start + line[start..].find('"')?].to_string())
    };
    for line in fcd.lines() {
        if line.trim_start().starts_with("<timestep") {
            if let Some((ex, ey)) = ego {
                near += others.iter().filter(|(x, y)| (x - ex).hypot(y - ey) < 100.0).count();
            }
            (ego, others) = (None, vec![]);
        } else if let (Some(id), Some(x), Some(y)) = (attr(line, "id"), attr(line, "x"), attr(line, "y")) {
            let (x, y) = (x.parse::<f64>().unwrap(), y.parse::<f64>().unwrap());
            if id == "ego" {
                ego = Some((x, y));
            } else if off_road(&id) {
                others.push((x, y));
            }
        }
    }
    assert!(near > 100, "off-road cars within 100 m of the ego in {near} vehicle-steps only");
}

/// `flow-dense.toml` (hard traffic, issue 21): the motorway near capacity with four in five
/// drivers aggressive. The drivers the ego meets in three runs are mostly aggressive
/// ones, where `flow.toml`'s half-and-half traffic gives about half.
#[test]
fn the_dense_motorway_fills_with_aggressive_drivers() {
    let _g = lock();
    let share = |name: &str| {
        let records = adaptive_records(&scenario_path(name), &[], 3);
        let kinds: Vec<bool> = records.iter().flat_map(|r| r.beliefs.values().filter_map(|b| r.level0_truth(&b.kind))).collect();
        assert!(kinds.len() >= 20, "{name}: only {} drivers seen", kinds.len());
        kinds.iter().filter(|&&aggressive| aggressive).count() as f64 / kinds.len() as f64
    };
    let (dense, plain) = (share("flow-dense.toml"), share("flow.toml"));
    eprintln!("aggressive share of the drivers seen: {dense:.2} in flow-dense, {plain:.2} in flow");
    assert!(dense >= 0.65 && plain <= 0.65 && dense > plain, "aggressive share: flow-dense {dense:.2}, flow {plain:.2}");
}

/// The geometric judge checks the bodies the cars' own models keep (issue 21, item 5). On
/// the merge with SUMO's model driving the ego (seed 6001), SUMO drivers creeping sideways
/// into the next lane are drawn turned by 20-25 degrees, and their rectangles turned so
/// (about the centre the drawn angle gives) overlap the ego's; SUMO keeps their bodies along
/// their lanes from their front bumpers, and so does the judge: neither judge counts a contact.
#[test]
fn a_sumo_driver_turned_by_its_drawn_angle_is_no_geometric_contact() {
    let _g = lock();
    let scenario = load("flow-onramp.toml", &[]);
    let ego_dims = scenario.scenario.core.dims();
    let out = go(scenario, EgoStrategy::Sumo, 6001, Backend::Sumo, true);
    let drawn_overlaps: Vec<(f64, &str)> = out
        .trace
        .iter()
        .flat_map(|row| {
            let ego = row.ego.body(&ego_dims);
            row.neighbours
                .iter()
                .filter(move |n| intersects_obb_obb(&ego, &n.state.body(&VehicleDims::with_size(n.length_m, n.width_m))))
                .map(move |n| (row.time_s, n.id.as_str()))
        })
        .collect();
    assert!(!drawn_overlaps.is_empty(), "no drawn rectangles overlapped: the case is gone");
    let o = out.record.outcome.as_ref().unwrap();
    assert!(!o.collided && !o.collided_geometry, "contacts counted: {:?} (drawn overlaps {drawn_overlaps:?})", o.collisions);
}
