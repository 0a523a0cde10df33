//! The paper's four-vehicle scenario in the kinematic backend (no SUMO): what the
//! paper reports qualitatively must hold for the default configuration.

use std::collections::BTreeMap;
use std::path::Path;

use lanegame::cosim::{EgoStrategy, Outcome};
use lanegame::experiment::LoadedScenario;
use lanegame::experiment::run::{Backend, RunOutput, RunRequest, run, scenario_digest};
use lanegame::planner::Strategy;

fn paper(overrides: &[(&str, &str)]) -> LoadedScenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    let o: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    LoadedScenario::load_with(&path, &o).unwrap()
}

fn run_kinematic(scenario: LoadedScenario, strategy: Strategy, seed: u64) -> RunOutput {
    let req = RunRequest {
        base_digest: scenario_digest(&scenario),
        scenario,
        parameters: BTreeMap::new(),
        strategy: EgoStrategy::Planner(strategy),
        seed,
        backend: Backend::Kinematic,
        trace: false,
        sumo_outputs: None,
        gui: None,
    };
    run(&req).unwrap()
}

fn outcome(o: &RunOutput) -> &Outcome {
    o.record.outcome.as_ref().unwrap()
}

#[test]
fn every_strategy_changes_lane_without_collision_and_robust_is_latest() {
    let mut distance = BTreeMap::new();
    for s in Strategy::ALL {
        let out = run_kinematic(paper(&[]), s, 0);
        let o = outcome(&out);
        assert!(!o.collided && o.collisions.is_empty(), "{s:?}: {:?}", o.collisions);
        assert_eq!(o.off_road_at_s, None, "{s:?} left the road");
        let lc = o.lane_change.unwrap_or_else(|| panic!("{s:?} did not change lane"));
        distance.insert(s, lc.distance_m);
    }
    // Robust completes measurably later (farther along the road) than adaptive.
    assert!(distance[&Strategy::Robust] > distance[&Strategy::Adaptive] + 5.0, "{distance:?}");
}

#[test]
fn belief_in_vehicle_4_being_level0_falls_over_the_first_seconds() {
    let out = run_kinematic(paper(&[]), Strategy::Adaptive, 0);
    let h = &out.record.beliefs["4"];
    assert_eq!(h.kind, "level1");
    let p0_at = |t: f64| h.p0.iter().rev().find(|(ts, _)| *ts <= t + 1e-9).map(|&(_, p)| p).unwrap();
    assert_eq!(p0_at(0.0), 1.0);
    assert!(p0_at(2.0) < 0.5, "{:?}", h.p0);
    assert!(p0_at(4.0) <= p0_at(2.0));
    // Vehicles 1 and 3: their two levels predict the same, so no update (the paper's
    // "size of the set remains constant" for them).
    assert_eq!(out.record.beliefs["1"].updates, 0);
    assert_eq!(out.record.beliefs["1"].final_p0, 1.0);
}

#[test]
fn level0_humans_keep_the_belief_at_one() {
    let mut s = paper(&[]);
    for h in &mut s.scenario.humans {
        h.level = lanegame::game::Level::Level0;
    }
    let out = run_kinematic(s, Strategy::Adaptive, 0);
    for (id, h) in &out.record.beliefs {
        assert_eq!(h.kind, "level0");
        assert_eq!(h.final_p0, 1.0, "vehicle {id}: {:?}", h.p0);
    }
}

#[test]
fn runs_are_deterministic_for_a_seed_and_mismatch_depends_on_it() {
    let mm = [("mismatch_scale", "3.0")];
    let a = run_kinematic(paper(&mm), Strategy::Adaptive, 7);
    let b = run_kinematic(paper(&mm), Strategy::Adaptive, 7);
    let strip = |o: &RunOutput| {
        let mut r = o.record.clone();
        r.timing = Default::default();
        r.to_json()
    };
    assert_eq!(strip(&a), strip(&b));
    let c = run_kinematic(paper(&mm), Strategy::Adaptive, 8);
    assert_ne!(strip(&a), strip(&c), "a different seed draws a different mismatch");
}

#[test]
fn an_ego_driven_from_outside_with_adaptives_choices_drives_as_adaptive() {
    use lanegame::cosim::{EpisodeSetup, Session};
    let scenario = paper(&[]);
    let adaptive = run_kinematic(scenario.clone(), Strategy::Adaptive, 3);
    let s = &scenario.scenario;
    let setup = EpisodeSetup {
        ego_id: lanegame::experiment::EGO_ID.into(),
        strategy: EgoStrategy::External { advice: true },
        target_lane: s.target_lane,
        duration_s: s.duration_s,
        end_x_m: None,
        stop_on_collision: s.stop_on_collision,
        neighbour_speed_ref: s.neighbour_speed_ref,
        trace: false,
    };
    let mut world = lanegame::experiment::run::kinematic_world(&scenario, 3).unwrap();
    let mut session = Session::start(Box::new(&mut world), lanegame::planner::Planner::new(s.core.clone()), setup).unwrap();
    let mut advised = vec![];
    let end = loop {
        session.prepare_decision().unwrap();
        let advice = session.advice().to_vec();
        assert_eq!(advice.iter().map(|(s, _)| *s).collect::<Vec<_>>(), [Strategy::Adaptive, Strategy::Nominal, Strategy::Robust]);
        advised.push(advice[0].1);
        if let Some(end) = session.decision_step(advice[0].1).unwrap() {
            break end;
        }
    };
    let episode = session.finish(end).unwrap();
    // The caller's actions are the ego's, and they are what adaptive chose in the same run.
    assert_eq!(episode.actions.iter().map(|(_, a)| *a).collect::<Vec<_>>(), advised);
    assert_eq!(episode.actions, adaptive.record.actions);
    assert_eq!(episode.outcome.lane_change, outcome(&adaptive).lane_change);
}
