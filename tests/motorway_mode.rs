//! The motorway mode beyond the paper (docs/motorway-mode.md): flow scenarios turn
//! the safe-distance rules on unless they say otherwise, paper scenarios keep the
//! paper's form, and in real SUMO flows the ego is inserted only where both rules hold.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

use lanegame::config::SafetyConfig;
use lanegame::cosim::EgoStrategy;
use lanegame::experiment::run::{Backend, RunRequest, run, scenario_digest};
use lanegame::experiment::{LoadedScenario, RunStatus};
use lanegame::planner::Strategy;

/// libsumo runs one simulation per process: the tests that start SUMO take turns.
static SUMO: Mutex<()> = Mutex::new(());

fn lock() -> MutexGuard<'static, ()> {
    SUMO.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name)
}

fn load(name: &str, overrides: &[(&str, &str)]) -> LoadedScenario {
    let o: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    LoadedScenario::load_with(&scenario_path(name), &o).unwrap()
}

#[test]
fn flow_scenarios_default_to_the_motorway_mode_and_paper_scenarios_to_the_paper_form() {
    for name in ["flow.toml", "flow-curved.toml", "flow-dense.toml"] {
        let s = load(name, &[]).scenario;
        assert!(s.core.safety.safe_distance_ahead && s.core.safety.cut_in && s.core.safety.lateral_reaction, "{name}");
        assert_eq!(s.core.safety.cut_in_grading_m, 2.5, "{name}");
        assert_eq!(s.core.safety.cut_in_weight, 0.2, "{name}");
        assert_eq!(s.core.safety.cut_in_hard_brake_mps2, 5.5, "{name}");
        assert!(!s.core.safety.gap_seeking, "{name}");
        assert!(s.flow.as_ref().unwrap().safe_insertion, "{name}");
    }
    for name in ["paper.toml", "paper-mc.toml", "paper-sumo.toml"] {
        assert_eq!(load(name, &[]).scenario.core.safety, SafetyConfig::default(), "{name}");
    }
    let paper = SafetyConfig::default();
    assert!(
        !paper.safe_distance_ahead
            && !paper.cut_in
            && !paper.lateral_reaction
            && paper.cut_in_grading_m == 0.0
            && paper.cut_in_weight == 1.0
            && paper.cut_in_hard_brake_mps2 == 0.0
            && !paper.gap_seeking
    );
    // A flow scenario written from scratch, with no [core] at all, gets the mode too...
    let text = "version = 1\nname = \"mine\"\nkind = \"flow\"\n[flow]\ndensity_veh_h_lane = 800\ninsert_x_m = 500\nsection_m = 500\n[sumo]\nconfig = \"../motorway3/bare.sumocfg\"\n";
    let mine = LoadedScenario::from_toml(text, &scenario_path("mine.toml")).unwrap().scenario;
    assert!(mine.core.safety.safe_distance_ahead && mine.core.safety.cut_in);
    // ...and a switch it sets, in the file or on the command line, is its own.
    let off = LoadedScenario::from_toml(&format!("{text}[core.safety]\ncut_in = false\n"), &scenario_path("mine.toml")).unwrap().scenario;
    assert!(off.core.safety.safe_distance_ahead && !off.core.safety.cut_in);
    let s = load("flow.toml", &[("core.safety.safe_distance_ahead", "false"), ("flow.safe_insertion", "false")]).scenario;
    assert!(!s.core.safety.safe_distance_ahead && s.core.safety.cut_in && !s.flow.unwrap().safe_insertion);
}

/// In dense traffic, the vehicles just ahead of and behind the freshly inserted ego in
/// its lane are at least as far as the rules ask (the follower's need at the ego's
/// speed, the ego's need behind the leader), up to the distance one 0.1 s step moves.
#[test]
fn the_ego_is_inserted_where_both_rules_hold() {
    let _sumo = lock();
    let mut checked = 0;
    for seed in 0..4 {
        let scenario = load("flow.toml", &[("flow.density_veh_h_lane", "1600"), ("duration_s", "0.5")]);
        let rules = scenario.scenario.core.safety.both_rules(scenario.scenario.core.actions.decel_max);
        let req = RunRequest {
            base_digest: scenario_digest(&scenario),
            scenario,
            parameters: BTreeMap::new(),
            strategy: EgoStrategy::Planner(Strategy::Adaptive),
            seed,
            backend: Backend::Sumo,
            trace: true,
            sumo_outputs: None,
            gui: None,
        };
        let out = run(&req).unwrap();
        assert_eq!(out.record.status, RunStatus::Completed, "seed {seed}");
        let first = &out.trace[0];
        let ego = &first.ego;
        // The bundled vehicle types are 5 m x 2 m, the ego's too.
        let in_lane = first.neighbours.iter().filter(|n| (n.state.y - ego.y).abs() < 0.5 * (n.width_m + 2.0) + rules.lateral_margin_m);
        let leader = in_lane.clone().filter(|n| n.state.x > ego.x).min_by(|a, b| a.state.x.total_cmp(&b.state.x));
        let follower = in_lane.filter(|n| n.state.x <= ego.x).max_by(|a, b| a.state.x.total_cmp(&b.state.x));
        for (n, ahead) in [(leader, true), (follower, false)] {
            let Some(n) = n else { continue };
            let s = &n.state;
            let gap = (s.x - ego.x).abs() - 0.5 * (n.length_m + 5.0);
            let need = if ahead { rules.ahead.unwrap().required(ego.v, s.v) } else { rules.cut_in.unwrap().required(s.v, ego.v) }
                + rules.min_gap_m;
            assert!(gap >= need - s.v.max(ego.v) * 0.1, "seed {seed}: {} at gap {gap:.2} m needs {need:.2} m", n.id);
            checked += 1;
        }
    }
    assert!(checked >= 4, "only {checked} vehicles next to the ego in its lane over 4 seeds");
}

#[test]
fn speeds_from_the_lane_limit_match_the_hand_scaled_160_scenario() {
    use lanegame::experiment::run::{check_on_net, with_limit_speeds};
    let _sumo = lock();
    let on_160 = [("sumo.config", "../motorway160/bare.sumocfg")];
    // The 120 km/h flow scenario on the 160 km/h net: the check warns that the ego is slow.
    let own = load("flow.toml", &on_160);
    let warnings = check_on_net(&own).unwrap();
    assert!(warnings.iter().any(|w| w.contains("far below the lane speed limit of 160 km/h")), "{warnings:?}");
    assert!(with_limit_speeds(&own).unwrap().is_none());
    // With the limit's speeds: what flow-160.toml sets by hand, and no warning.
    let limited = load("flow.toml", &[on_160[0], ("flow.speeds", "limit")]);
    let core = with_limit_speeds(&limited).unwrap().unwrap().scenario.core;
    let by_hand = load("flow-160.toml", &[]).scenario.core;
    assert!((core.vehicle.v_max_kmh - 160.0).abs() < 0.1 && (core.reward.v_ref_kmh - 160.0).abs() < 0.1, "{:?}", core.vehicle);
    assert_eq!(core.vehicle.v_min_kmh, 0.0);
    assert!(
        (core.actions.steer_nom - by_hand.actions.steer_nom).abs() < 1e-5
            && (core.actions.steer_max - by_hand.actions.steer_max).abs() < 1e-5,
        "{:?}",
        core.actions
    );
    assert!(check_on_net(&limited).unwrap().iter().all(|w| !w.contains("speed limit")));
    // With the config's own demand the limit is the default; set, the scenario's speeds stay.
    let own_demand = [on_160[0], ("flow.demand", "config")];
    assert!(with_limit_speeds(&load("flow.toml", &own_demand)).unwrap().is_some());
    assert!(with_limit_speeds(&load("flow.toml", &[own_demand[0], own_demand[1], ("flow.speeds", "scenario")])).unwrap().is_none());
}
