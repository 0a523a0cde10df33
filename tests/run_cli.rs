//! `lanegame run` and `lanegame sweep` from the command line: bad input gives one line
//! naming the file, field or value and a non-zero exit, never a panic; unusual run
//! outcomes are recorded.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lanegame(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lanegame")).args(args).output().expect("the binary runs")
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name).display().to_string()
}

/// Exactly one line on stderr, starting with `error:`, containing every fragment; a non-zero exit.
fn fails_with(out: &Output, fragments: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "succeeded: {err}");
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert!(lines[0].starts_with("error:"), "{err}");
    for f in fragments {
        assert!(lines[0].contains(f), "`{f}` not in: {err}");
    }
}

fn temp_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_scenarios_are_refused_with_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let unknown = temp_file(dir.path(), "u.toml", "version = 1\nname = \"x\"\nkind = \"paper\"\nspeed = 3\n");
    fails_with(&lanegame(&["run", "--scenario", unknown.to_str().unwrap()]), &["u.toml", "line 4", "unknown field `speed`"]);
    fails_with(&lanegame(&["run", "--scenario", "/nonexistent/s.toml"]), &["/nonexistent/s.toml", "No such file"]);
    let paper = scenario("paper.toml");
    fails_with(
        &lanegame(&["run", "--scenario", &paper, "--set", "sumo.config=\"../none/x.sumocfg\""]),
        &["none/x.sumocfg", "does not exist"],
    );
    fails_with(&lanegame(&["run", "--scenario", &paper, "--set", "sumo.route=nope"]), &["sumo.route", "`nope` is not a route"]);
    fails_with(&lanegame(&["run", "--scenario", &paper, "--set", "target_lane=3"]), &["target_lane", "lane 3 does not exist"]);
    fails_with(
        &lanegame(&["run", "--scenario", &paper, "--backend", "kinematic", "--set", "core.timing.discount=1.5"]),
        &["core.timing.discount", "[0, 1]"],
    );
    let flow = scenario("flow.toml");
    for d in ["-5", "99999", "nan"] {
        fails_with(
            &lanegame(&["run", "--scenario", &flow, "--set", &format!("flow.density_veh_h_lane={d}")]),
            &["flow.density_veh_h_lane"],
        );
    }
    fails_with(&lanegame(&["run", "--seed", "abc"]), &["'abc'", "--seed"]);
    fails_with(&lanegame(&["run", "--strategy", "fast"]), &["unknown strategy `fast`"]);
    fails_with(&lanegame(&["run", "--scenario", &flow, "--backend", "kinematic"]), &["kinematic backend runs `paper` scenarios only"]);
    fails_with(&lanegame(&["run", "--backend", "kinematic", "--strategy", "sumo"]), &["needs the SUMO backend"]);
}

#[test]
fn an_ego_without_room_is_a_recorded_outcome() {
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("r.json");
    let out = lanegame(&[
        "run",
        "--scenario",
        &scenario("flow.toml"),
        "--record",
        record.to_str().unwrap(),
        "--set",
        "flow.density_veh_h_lane=3600",
        "--set",
        "flow.insert_x_m=400",
        "--set",
        "flow.warmup_s=60",
        "--set",
        "flow.insert_timeout_s=0.3",
        // 50 m of room each side: none in traffic this dense. (At `insert_x_m = 3` the gap
        // search used to pick a spot before the route's start, where SUMO never has the ego;
        // it now keeps to the route and finds room ahead.)
        "--set",
        "core.safety.min_gap_m=50",
        "--set",
        "duration_s=1",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    assert_eq!(r["status"], "ego_not_inserted");
    assert!(r["outcome"].is_null());
}

#[test]
fn an_ego_reaching_the_end_of_its_route_has_arrived() {
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("r.json");
    let out = lanegame(&["run", "--record", record.to_str().unwrap(), "--set", "sumo.origin_m=3350"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    assert_eq!(r["outcome"]["end"], "ego_arrived");
}

#[test]
fn bad_sweeps_are_refused_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("s");
    let o = out_dir.to_str().unwrap();
    let paper = scenario("paper.toml");
    fails_with(&lanegame(&["sweep", "--scenario", &paper, "--jobs", "0", "--out", o]), &["--jobs"]);
    fails_with(&lanegame(&["sweep", "--scenario", &paper, "--shard", "3/2", "--out", o]), &["3/2", "1 <= K <= N"]);
    fails_with(&lanegame(&["sweep", "--scenario", &paper, "--seeds", "0", "--out", o]), &["no seeds"]);
    fails_with(&lanegame(&["sweep", "--scenario", &paper, "--grid", "nonsense=1,2", "--out", o]), &["unknown field `nonsense`"]);
    fails_with(&lanegame(&["sweep", "--scenario", &paper, "--grid", "duration_s=5,-1", "--out", o]), &["duration_s"]);
    fails_with(&lanegame(&["sweep", "--scenario", &paper, "--strategies", "", "--out", o]), &["strategies"]);
    assert!(!out_dir.exists(), "nothing is written for a refused sweep");
    // A folder holding another sweep's records.
    let ok = lanegame(&["sweep", "--scenario", &paper, "--backend", "kinematic", "--strategies", "robust", "--seeds", "1", "--out", o]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let other = lanegame(&[
        "sweep",
        "--scenario",
        &paper,
        "--backend",
        "kinematic",
        "--strategies",
        "robust",
        "--seeds",
        "1",
        "--grid",
        "mismatch_scale=1",
        "--out",
        o,
    ]);
    fails_with(&other, &["holds records of another sweep"]);
}

/// A run's summary names each ego collision's kind and phase from the taxonomy: the
/// paper's Monte Carlo stepped at 0.1 s, nominal, seed 10, where vehicle 4 and the ego
/// touch side by side while the ego changes lanes.
#[test]
fn the_summary_names_each_collision_kind_and_phase() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().display().to_string();
    let args = [
        "run",
        "--scenario",
        &scenario("paper-mc.toml"),
        "--backend",
        "kinematic",
        "--set",
        "kinematic_step_s=0.1",
        "--strategy",
        "nominal",
        "--seed",
        "10",
        "--out",
        &out_dir,
    ];
    let out = lanegame(&args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.trim_start().starts_with("t = ")).unwrap_or_else(|| panic!("no collision line in:\n{text}"));
    assert!(
        line.contains(", 4 (geometry): side contact, during the lane change, closing at ") && line.ends_with(" m/s across the road"),
        "{line}"
    );
}

#[test]
fn the_printed_scenario_says_when_sumo_ignores_its_road() {
    let flow = scenario("flow.toml");
    let printed = |backend: &str| {
        let out = lanegame(&["run", "--scenario", &flow, "--backend", backend, "--print-scenario"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let sumo = printed("sumo");
    let note = sumo.lines().position(|l| l.starts_with("# [road]") && l.contains("from the net")).expect("a note on [road]");
    assert_eq!(sumo.lines().nth(note + 1), Some("[road]"));
    assert!(!printed("kinematic").contains("# [road]"));
    // The note is a comment: the printed scenario (its net made absolute) still loads.
    let dir = tempfile::tempdir().unwrap();
    let net = Path::new(&flow).parent().unwrap().join("../motorway3/bare.sumocfg");
    let copy =
        temp_file(dir.path(), "printed.toml", &sumo.replace("\"../motorway3/bare.sumocfg\"", &format!("{:?}", net.display().to_string())));
    let reread = lanegame(&["run", "--scenario", copy.to_str().unwrap(), "--print-scenario"]);
    assert!(reread.status.success(), "{}", String::from_utf8_lossy(&reread.stderr));
}

#[test]
fn a_flow_needs_a_density_unless_it_runs_the_configs_own_demand_and_starts_off_its_target_lane() {
    let dir = tempfile::tempdir().unwrap();
    let flow = scenario("flow.toml");
    let net = Path::new(&flow).parent().unwrap().join("../motorway3/bare.sumocfg");
    let head = format!("version = 1\nname = \"x\"\nkind = \"flow\"\n[sumo]\nconfig = {:?}\n", net.display().to_string());
    let no_density = temp_file(dir.path(), "d.toml", &format!("{head}[flow]\ninsert_x_m = 500\nsection_m = 500\n"));
    fails_with(
        &lanegame(&["run", "--scenario", no_density.to_str().unwrap(), "--print-scenario"]),
        &["d.toml", "flow.density_veh_h_lane", "missing", "flow.demand = \"config\""],
    );
    let own = temp_file(dir.path(), "o.toml", &format!("{head}[flow]\ndemand = \"config\"\ninsert_x_m = 500\nsection_m = 500\n"));
    let out = lanegame(&["run", "--scenario", own.to_str().unwrap(), "--print-scenario"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("demand = \"config\""));
    fails_with(
        &lanegame(&["run", "--scenario", &flow, "--set", "flow.insert_lane=2", "--print-scenario"]),
        &["flow.insert_lane", "2 is the target lane"],
    );
}
