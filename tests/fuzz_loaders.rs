//! Property tests of the loaders (see `lanegame::fuzz`): any scenario the loader accepts runs
//! to its end on the kinematic backend within `ceil(duration / step) + 1` steps without a
//! panic, and every refusal, of a scenario or a sweep, is one line.

use lanegame::fuzz::{Mutator, check_scenario, check_sweep};
use proptest::prelude::*;
use proptest::strategy::ValueTree;

/// A number that is mostly plausible and sometimes anything at all.
fn num(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![40 => lo..hi, 1 => any::<f64>(), 1 => Just(f64::NAN), 1 => Just(1e308)]
}

/// A `paper` scenario's text from generated values.
fn paper_scenario() -> impl Strategy<Value = String> {
    let timing = (
        num(0.03, 1.0),
        prop_oneof![9 => 1usize..4, 1 => 0usize..6],
        num(0.0, 1.05),
        prop::option::of(prop_oneof![Just(0.05), Just(0.1), Just(0.25), num(0.0, 1.0)]),
    );
    let road = (prop_oneof![9 => 2u32..5, 1 => 0u32..10], num(1.5, 7.0), 0u32..4, num(0.0, 20.0), num(0.5, 120.0));
    let car = (num(0.0, 320.0), num(0.0, 0.025), num(0.02, 0.05), num(0.0, 22.0), num(0.0, 5.0));
    let humans = prop::collection::vec((num(-50.0, 80.0), prop_oneof![9 => 0u32..3, 1 => 0u32..9], num(0.0, 320.0), any::<bool>()), 0..5);
    (timing, road, car, humans).prop_map(|((period, horizon, discount, step), (lanes, width, target, duration, radius), (speed, steer_nom, steer_max, decel, mismatch), humans)| {
        let mut s = format!(
            "version = 1\nname = \"prop\"\nkind = \"paper\"\nduration_s = {duration:?}\ntarget_lane = {target}\nsensor_radius_m = {radius:?}\nmismatch_scale = {mismatch:?}\n"
        );
        if let Some(step) = step {
            s.push_str(&format!("kinematic_step_s = {step:?}\n"));
        }
        s.push_str(&format!("[road]\nlanes = {lanes}\nlane_width = {width:?}\n[ego]\nx_m = 5.0\nlane = 1\nspeed_kmh = {speed:?}\n"));
        for (i, (x, lane, v, level0)) in humans.iter().enumerate() {
            let level = if *level0 { "level0" } else { "level1" };
            s.push_str(&format!("[[humans]]\nid = \"h{i}\"\nx_m = {x:?}\nlane = {lane}\nspeed_kmh = {v:?}\nlevel = \"{level}\"\n"));
        }
        s.push_str(&format!(
            "[core.timing]\ndecision_period_s = {period:?}\nhorizon = {horizon}\ndiscount = {discount:?}\n[core.actions]\nsteer_nom = {steer_nom:?}\nsteer_max = {steer_max:?}\ndecel_max = {decel:?}\n"
        ));
        // TOML spells NaN its own way (and `inf` as Rust does).
        s.replace("NaN", "nan")
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn accepted_scenarios_run_to_their_end_within_their_step_bound(text in paper_scenario(), robust in any::<bool>()) {
        let strategy = if robust { "robust" } else { "nominal" };
        check_scenario(&text, &[], strategy, 2000).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
    }

    #[test]
    fn mutated_scenarios_and_sweeps_keep_every_property(seed in any::<u64>()) {
        let mut m = Mutator::new(seed);
        let (text, overrides) = m.scenario(&[]);
        check_scenario(&text, &overrides, "adaptive", 2000).map_err(|e| TestCaseError::fail(format!("{e}\n{overrides:?}\n{text}")))?;
        let dir = tempfile::tempdir().unwrap();
        let sweep = m.sweep();
        check_sweep(&sweep, dir.path()).map_err(|e| TestCaseError::fail(format!("{e}\n{sweep}")))?;
    }
}

/// The generator is not vacuous: a good share of its scenarios is accepted and run.
#[test]
fn the_generator_reaches_accepted_runs() {
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let mut ran = 0;
    for _ in 0..200 {
        let text = paper_scenario().new_tree(&mut runner).unwrap().current();
        if check_scenario(&text, &[], "nominal", 2000).unwrap().steps.is_some() {
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} of 200 generated scenarios ran");
}
