//! Hostile input through the binary, one case per kind of input the hardening issue found
//! mishandled: values that never end, values that make no sense, lanes and positions off
//! the road, names that would write outside `--out`, seed counts that overflow, a hostile
//! `PYTHONHOME`, messages naming Rust types, repeated sweep entries, runs that do not end.
//! Every refusal is one line naming the field (and where it came from) and the allowed
//! range, with a non-zero exit and no panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lanegame_in(dir: Option<&Path>, env: &[(&str, &str)], args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lanegame"));
    cmd.args(args).envs(env.iter().copied());
    if let Some(d) = dir {
        cmd.current_dir(d);
    }
    cmd.output().expect("the binary runs")
}

fn lanegame(args: &[&str]) -> Output {
    lanegame_in(None, &[], args)
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name).display().to_string()
}

/// Exactly one line on stderr, `error: ...`, holding every fragment and none of `absent`; a
/// non-zero exit and no panic.
fn refused(out: &Output, fragments: &[&str], absent: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "succeeded: {err}");
    // 1 for a refused value, 2 for a command line clap refuses.
    assert!(matches!(out.status.code(), Some(1 | 2)), "{err}");
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    // clap adds a hint line ("For more information, try '--help'.") to its own refusals.
    assert!(lines.len() == 1 || lines.len() == 2 && lines[1].contains("--help"), "not one line: {err}");
    assert!(lines[0].starts_with("error:"), "{err}");
    for f in fragments {
        assert!(lines[0].contains(f), "`{f}` not in: {err}");
    }
    for f in absent {
        assert!(!lines[0].contains(f), "`{f}` in: {err}");
    }
}

/// `run` on the kinematic backend of the paper scenario with `--set` overrides.
fn run_set(sets: &[&str]) -> Output {
    let mut args = vec!["run", "--backend", "kinematic"];
    for s in sets {
        args.extend(["--set", s]);
    }
    lanegame(&args)
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Every file under `dir`, relative to it.
fn files_under(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else {
                out.push(e.path().strip_prefix(dir).unwrap().display().to_string());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn values_that_would_never_end_are_refused_with_their_range() {
    refused(
        &run_set(&["ego.speed_kmh=1e12"]),
        &["command line --set ego.speed_kmh=1e12", "field `ego.speed_kmh`", "1e12 is out of range", "[0, 300] km/h"],
        &["paper.toml"],
    );
    refused(
        &run_set(&["core.vehicle.v_max_kmh=1e308"]),
        &["field `core.vehicle.v_max_kmh`", "1e308", "(vehicle.v_min_kmh = 50, 300] km/h"],
        &[],
    );
    // The same on the SUMO backend: refused at load, before SUMO starts.
    refused(
        &lanegame(&["run", "--set", "core.vehicle.v_max_kmh=1e308"]),
        &["command line --set core.vehicle.v_max_kmh=1e308", "300] km/h"],
        &[],
    );
    refused(&run_set(&["core.timing.decision_period_s=1e-9"]), &["field `core.timing.decision_period_s`", "1e-9", "[0.05, 5] s"], &[]);
    let flow = scenario("flow.toml");
    refused(
        &lanegame(&["run", "--scenario", &flow, "--set", "flow.density_veh_h_lane=1e-20"]),
        &["field `flow.density_veh_h_lane`", "1e-20", "[1, 3600] vehicles per hour per lane"],
        &[],
    );
    refused(
        &lanegame(&["simulate", "--config", "x.sumocfg", "--time", "1e308"]),
        &["--time 1e308", "expected seconds in [0, 604800]"],
        &[],
    );
    refused(&run_set(&["duration_s=1e9"]), &["field `duration_s`", "[0.5, 3600] s"], &[]);
    refused(&run_set(&["core.actions.decel_max=0"]), &["field `core.actions.decel_max`", "[0.1, 20] m/s^2"], &[]);
    refused(
        &lanegame(&["run", "--scenario", &flow, "--set", "flow.warmup_s=1e300"]),
        &["field `flow.warmup_s`", "1e300", "[0, 3600] s"],
        &[],
    );
}

#[test]
fn values_that_make_no_sense_are_refused() {
    refused(&run_set(&["core.timing.decision_period_s=1e308"]), &["core.timing.decision_period_s", "[0.05, 5] s"], &[]);
    refused(&run_set(&["mismatch_scale=1e308"]), &["field `mismatch_scale`", "[0, 100]"], &[]);
    // The forward sensor reaches at least as far as the all-round one.
    for v in ["50", "nan", "2000"] {
        refused(
            &run_set(&[&format!("sensor_ahead_m={v}")]),
            &["field `sensor_ahead_m`", "expected 0 (off) or a number in [100, 1000] m"],
            &[],
        );
    }
    refused(
        &run_set(&["core.actions.steer_nom=0.02"]),
        &["field `core.actions.steer_nom`", "0.02 is out of range", "(at most actions.steer_max)"],
        &[],
    );
    // Here the file's steer_nom is fine, but the command line lowered steer_max below it.
    refused(
        &run_set(&["core.actions.steer_max=0.001"]),
        &["command line --set core.actions.steer_max=0.001", "field `core.actions.steer_nom`"],
        &[],
    );
    refused(
        &run_set(&["duration_s=1", "core.timing.decision_period_s=2"]),
        &["field `duration_s`", "at least core.timing.decision_period_s"],
        &[],
    );
    refused(&run_set(&["sumo.origin_m=1e308"]), &["field `sumo.origin_m`", "[0, 100000] m"], &[]);
    refused(
        &run_set(&["humans=[{ id = \"1\", x_m = 1e308, lane = 0, speed_kmh = 70.0 }]"]),
        &["field `humans[0].x_m`", "[-100000, 100000] m"],
        &[],
    );
    refused(
        &run_set(&["kinematic_step_s=0.3"]),
        &["field `kinematic_step_s`", "does not divide core.timing.decision_period_s = 0.5 s"],
        &[],
    );
    refused(&run_set(&["core.reward.w_collision=1e300"]), &["field `core.reward.w_collision`", "[0, 1000000000]"], &[]);
    refused(&run_set(&["sensor_radius_m=0"]), &["field `sensor_radius_m`", "[1, 1000] m"], &[]);
    refused(
        &run_set(&["core.actions.lateral_accel_steering=ramps"]),
        &[
            "field `core.actions.lateral_accel_steering`",
            "\"ramps\"",
            "expected false, true, \"off\", \"everywhere\", \"added_lanes\" or \"added_lanes_and_back\"",
        ],
        &[],
    );
    let crowd: Vec<String> = (0..33).map(|i| format!("{{ id = \"h{i}\", x_m = {}.0, lane = 0, speed_kmh = 70.0 }}", 10 * i)).collect();
    refused(
        &run_set(&[&format!("humans=[{}]", crowd.join(", "))]),
        &["field `humans`", "33 humans is out of range, expected at most 32"],
        &[],
    );
    refused(
        &run_set(&["road.lanes=0", "road.lane_width=4.0"]),
        &["command line --set road.lanes=0", "field `road.lanes`", "1 to 8 lanes"],
        &[],
    );
}

#[test]
fn lanes_and_positions_are_checked_against_the_road_in_use() {
    // SUMO backend: the network's road.
    refused(
        &lanegame(&["run", "--set", "ego.lane=5"]),
        &["command line --set ego.lane=5", "field `ego.lane`", "lane 5 does not exist on route `main` (3 lanes", "expected 0 to 2"],
        &[],
    );
    let sumo_human = "humans=[{ id = \"1\", x_m = 25.0, lane = 5, speed_kmh = 70.0 }]";
    refused(
        &lanegame(&["run", "--scenario", &scenario("paper-sumo.toml"), "--set", sumo_human]),
        &["command line --set humans=", "field `humans[0].lane`", "lane 5 does not exist"],
        &[],
    );
    refused(
        &lanegame(&["run", "--set", "sumo.origin_m=90000"]),
        &["command line --set sumo.origin_m=90000", "field `ego.x_m`", "is off route `main`", "expected x in"],
        &["ego not inserted"],
    );
    // The kinematic backend of a scenario that also has a [sumo] section: the scenario's road.
    refused(
        &lanegame(&["run", "--set", "core.timing.decision_period_s=0.05"]),
        &["command line --set core.timing.decision_period_s=0.05", "0.05 s is not a whole number of SUMO steps of 0.1 s"],
        &[],
    );
    refused(
        &run_set(&["ego.lane=5"]),
        &[
            "command line --set ego.lane=5",
            "field `ego.lane`",
            "lane 5 does not exist on the kinematic backend's road of 3 lanes, expected 0 to 2",
        ],
        &[],
    );
    refused(&run_set(&["target_lane=4"]), &["field `target_lane`", "lane 4 does not exist"], &[]);
    // A scenario with no [sumo] section is checked at load.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(scenario("paper.toml")).unwrap();
    let plain = text[..text.find("[sumo]").unwrap()].replace("lane = 0\n", "lane = 3\n");
    let file = write(dir.path(), "nosumo.toml", &plain);
    refused(
        &lanegame(&["run", "--scenario", file.to_str().unwrap(), "--backend", "kinematic"]),
        &["nosumo.toml", "field `humans[0].lane`", "on a road of 3 lanes"],
        &[],
    );
}

#[test]
fn run_writes_only_inside_out_whatever_the_scenario_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a/b");
    for (name, expected) in [("../x", "_._x"), ("/tmp/lanegame-abs", "_tmp_lanegame_abs"), ("..", "_.")] {
        let o = lanegame(&[
            "run",
            "--backend",
            "kinematic",
            "--set",
            &format!("name=\"{name}\""),
            "--set",
            "duration_s=1",
            "--trace",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let file = format!("{expected}-kinematic-adaptive-seed0");
        assert!(
            out.join(format!("{file}.json")).is_file() && out.join(format!("{file}.trace.jsonl")).is_file(),
            "{:?}",
            files_under(dir.path())
        );
    }
    assert!(!Path::new("/tmp/lanegame-abs-kinematic-adaptive-seed0.json").exists());
    // Everything is inside a/b: three records, three traces.
    let all = files_under(dir.path());
    assert_eq!(all.len(), 6, "{all:?}");
    assert!(all.iter().all(|f| f.starts_with("a/b/")), "{all:?}");
    refused(&run_set(&["name=\"a\\nb\""]), &["field `name`", "\"a\\nb\" is not a name", "without control characters"], &[]);
    refused(&run_set(&["name=\"\""]), &["field `name`", "1 to 100 characters"], &[]);
}

#[test]
fn sweep_and_compare_folders_stay_inside_too() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = lanegame(&[
        "sweep",
        "--scenario",
        &scenario("paper.toml"),
        "--backend",
        "kinematic",
        "--strategies",
        "nominal",
        "--seeds",
        "1",
        "--grid",
        "name=\"../../y\"",
        "--grid",
        "duration_s=1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let named = write(dir.path(), "z.toml", &format!("base = {:?}\nname = \"../z\"\n", scenario("paper.toml")));
    let c = lanegame_in(
        Some(dir.path()),
        &[],
        &[
            "compare",
            "--scenario",
            named.to_str().unwrap(),
            "--backend",
            "kinematic",
            "--strategies",
            "nominal",
            "--seeds",
            "1",
            "--set",
            "duration_s=1",
        ],
    );
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let all = files_under(dir.path());
    assert!(all.iter().any(|f| f.starts_with("s/runs/paper-nominal-name=_._.._y-duration_s=1-seed0.json")), "{all:?}");
    assert!(all.iter().any(|f| f.starts_with("out/compare/_._z-kinematic/runs/")), "{all:?}");
    assert!(all.iter().all(|f| f == "z.toml" || f.starts_with("s/") || f.starts_with("out/compare/_._z-kinematic/")), "{all:?}");
}

#[test]
fn seed_counts_that_overflow_are_refused_before_allocating() {
    let paper = scenario("paper.toml");
    refused(
        &lanegame(&["sweep", "--scenario", &paper, "--seeds", "18446744073709551615", "--dry-run"]),
        &["field `seeds`", "18446744073709551615 runs is out of range, expected at most 100000"],
        &[],
    );
    refused(&lanegame(&["sweep", "--scenario", &paper, "--seeds", "1000000000", "--dry-run"]), &["4000000000 runs is out of range"], &[]);
    refused(&lanegame(&["compare", "--backend", "kinematic", "--seeds", "18446744073709551615"]), &["expected at most 100000"], &[]);
    let dir = tempfile::tempdir().unwrap();
    let sweep = |seeds: &str| {
        let f = write(
            dir.path(),
            "s.toml",
            &format!("scenario = {paper:?}\nbackend = \"kinematic\"\nstrategies = [\"nominal\"]\nseeds = {seeds}\n"),
        );
        lanegame(&["sweep", f.to_str().unwrap(), "--dry-run"])
    };
    refused(&sweep("-1"), &["s.toml", "line 4", "expected a number of seeds (1 to 100000), a list of seeds"], &["untagged", "enum"]);
    refused(&sweep("\"ten\""), &["invalid type: string \"ten\", expected a number of seeds"], &["untagged"]);
    refused(&sweep("[1, -2]"), &["expected a whole number >= 0"], &["u64"]);
}

#[test]
fn a_hostile_python_environment_is_ignored_and_reported() {
    for var in ["PYTHONHOME", "PYTHONPATH"] {
        let o = lanegame_in(None, &[(var, "/nonexistent")], &["doctor"]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{stdout}{}", String::from_utf8_lossy(&o.stderr));
        assert!(stdout.contains(&format!("{var}:")) && stdout.contains("\"/nonexistent\" ignored"), "{stdout}");
        assert!(!String::from_utf8_lossy(&o.stderr).contains("Fatal Python error"));
    }
    // Values the interpreter refuses at start (each alone kills an interpreter that reads them).
    for (var, value) in [("PYTHONMALLOC", "nonsense"), ("PYTHONIOENCODING", "no-such-codec"), ("PYTHONHASHSEED", "-1")] {
        let o = lanegame_in(None, &[(var, value)], &["doctor"]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{var}={value}: {stdout}{stderr}");
        assert!(stdout.contains(&format!("{var}: {value:?} ignored")), "{stdout}");
        assert!(!stderr.contains("Fatal Python error"), "{stderr}");
    }
    let dir = tempfile::tempdir().unwrap();
    let record = dir.path().join("r.json");
    let o = lanegame_in(
        None,
        &[("PYTHONHOME", "/nonexistent"), ("PYTHONPATH", "/nonexistent"), ("PYTHONMALLOC", "nonsense"), ("PYTHONIOENCODING", "x")],
        &["run", "--set", "duration_s=1", "--record", record.to_str().unwrap(), "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    assert_eq!(r["status"], "completed");
}

#[test]
fn messages_name_the_field_not_a_rust_type() {
    refused(
        &run_set(&["core.timing.horizon=nan"]),
        &["command line --set core.timing.horizon=nan", "field `core.timing.horizon`", "expected a whole number >= 0"],
        &["usize", "paper.toml"],
    );
    refused(&run_set(&["target_lane=-1"]), &["field `target_lane`", "expected a whole number >= 0"], &["u32"]);
    refused(&run_set(&["ego=5"]), &["field `ego`", "expected a table"], &["struct", "Start"]);
    refused(&run_set(&["kind=5"]), &["field `kind`", "expected one of its names as a string"], &["unit variant"]);
    refused(&run_set(&["core.timing.horizon=9"]), &["command line --set core.timing.horizon=9", "expected 1 to 4"], &[]);
    let dir = tempfile::tempdir().unwrap();
    let f = write(dir.path(), "h.toml", "version = 1\nname = \"h\"\nkind = \"paper\"\n[core.timing]\nhorizon = 2.5\n");
    refused(&lanegame(&["run", "--scenario", f.to_str().unwrap()]), &["h.toml", "line 5", "expected a whole number >= 0"], &["usize"]);
}

#[test]
fn repeated_sweep_entries_are_refused_naming_them() {
    let paper = scenario("paper.toml");
    let dir = tempfile::tempdir().unwrap();
    let o = dir.path().join("never");
    let o = o.to_str().unwrap();
    let file = |body: &str| write(dir.path(), "d.toml", &format!("scenario = {paper:?}\nbackend = \"kinematic\"\n{body}"));
    let f = file("strategies = [\"nominal\"]\nseeds = [1, 1, 2]\n");
    refused(&lanegame(&["sweep", f.to_str().unwrap(), "--out", o]), &["field `seeds`", "seed 1 is listed twice"], &[]);
    let f = file("strategies = [\"nominal\", \"robust\", \"nominal\"]\nseeds = 2\n");
    refused(
        &lanegame(&["sweep", f.to_str().unwrap(), "--out", o]),
        &["field `strategies`", "`nominal` is listed twice (entries 1 and 3)"],
        &[],
    );
    let f = file("strategies = [\"nominal\"]\nseeds = 2\n[grid]\nduration_s = [5, 5.0]\n");
    refused(
        &lanegame(&["sweep", f.to_str().unwrap(), "--out", o]),
        &["d.toml [grid]", "`duration_s=5` and `duration_s=5.0` give the same scenario"],
        &[],
    );
    refused(
        &lanegame(&["sweep", "--scenario", &paper, "--backend", "kinematic", "--strategies", "robust,robust", "--out", o]),
        &["`robust` is listed twice"],
        &[],
    );
    refused(
        &lanegame(&[
            "sweep",
            "--scenario",
            &paper,
            "--backend",
            "kinematic",
            "--strategies",
            "nominal",
            "--grid",
            "mismatch_scale=0,0.0",
            "--out",
            o,
        ]),
        &["command line --grid", "`mismatch_scale=0` and `mismatch_scale=0.0` give the same scenario"],
        &[],
    );
    refused(
        &lanegame(&["compare", "--backend", "kinematic", "--strategies", "nominal,nominal", "--out", o]),
        &["`nominal` is listed twice"],
        &[],
    );
    refused(
        &lanegame(&["sweep", "--scenario", &paper, "--grid", "core.timing.decision_period_s=0.5,1e-9", "--out", o]),
        &["command line --grid core.timing.decision_period_s=1e-9", "[0.05, 5] s"],
        &[],
    );
    assert!(!Path::new(o).exists(), "nothing is written for a refused sweep");
}

#[test]
fn a_run_over_its_wall_time_limit_is_stopped_and_recorded_as_failed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("slow");
    // An hour of simulated time in 0.01 s steps takes seconds; the limit is 0.3 s.
    let o = lanegame(&[
        "sweep",
        "--scenario",
        &scenario("paper.toml"),
        "--backend",
        "kinematic",
        "--strategies",
        "nominal",
        "--seeds",
        "2",
        "--jobs",
        "2",
        "--grid",
        "duration_s=3600",
        "--grid",
        "kinematic_step_s=0.01",
        "--grid",
        "name=fast,slow",
        "--run-timeout",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("0 runs done, 4 failed"), "the sweep finished every point: {stderr}");
    let runs = files_under(&out.join("runs"));
    assert_eq!(runs.len(), 4, "{runs:?}");
    for f in runs {
        let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("runs").join(&f)).unwrap()).unwrap();
        assert_eq!(r["status"], "failed");
        assert!(r["error"].as_str().unwrap().contains("exceeded the per-run wall-time limit of 0.3 s"), "{r}");
    }
    for bad in ["0", "nan", "1e9", "abc"] {
        refused(&lanegame(&["sweep", "--run-timeout", bad, "--dry-run"]), &["--run-timeout", "expected seconds in (0, 604800]"], &[]);
        refused(&lanegame(&["compare", "--run-timeout", bad]), &["--run-timeout"], &[]);
    }
}

/// A closed stdout (`lanegame run --json | head -c 100`, `report ... | head -n 1`) ends the
/// program quietly, as it ends any Unix tool (by SIGPIPE): no panic, no message, and not
/// the panic's exit 101. Here the reading end is closed before the first line is written.
#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    use std::io::Read as _;
    use std::os::unix::process::ExitStatusExt as _;
    use std::process::Stdio;
    let out = tempfile::tempdir().unwrap();
    for args in [vec!["run", "--backend", "kinematic", "--json"], vec!["doctor"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lanegame"))
            .args(&args)
            .args(if args[0] == "run" { vec!["--out", out.path().to_str().unwrap()] } else { vec![] })
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let mut stderr = String::new();
        child.stderr.take().unwrap().read_to_string(&mut stderr).unwrap();
        let status = child.wait().unwrap();
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
        assert!(status.success() || status.signal() == Some(libc::SIGPIPE), "{args:?}: {status:?}");
    }
}

/// Writers write only regular files: a FIFO (or a device node, a socket, a folder) given as
/// the record is refused in one line naming it, and left as it was, not replaced by a file.
#[test]
fn a_record_path_that_is_not_a_regular_file_is_refused_and_left_alone() {
    use std::os::unix::fs::FileTypeExt as _;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("record.json");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
    let out = lanegame(&["run", "--backend", "kinematic", "--record", fifo.to_str().unwrap()]);
    refused(&out, &[fifo.to_str().unwrap(), "is not a regular file"], &[]);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
    let folder = dir.path().join("a-folder");
    std::fs::create_dir(&folder).unwrap();
    refused(&lanegame(&["run", "--backend", "kinematic", "--record", folder.to_str().unwrap()]), &["is not a regular file"], &[]);
}

#[test]
fn networks_with_nan_or_huge_numbers_and_entity_declarations_are_refused_before_sumo_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let net = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/motorway3/motorway3.net.xml")).unwrap();
    let speed = net.find("speed=\"").expect("the bundled net has speeds");
    let end = speed + 7 + net[speed + 7..].find('"').unwrap();
    for value in ["nan", "1e300", "-inf"] {
        let bad = write(dir.path(), "bad.net.xml", &format!("{}speed=\"{value}\"{}", &net[..speed], &net[end + 1..]));
        let cfg = write(dir.path(), "bad.sumocfg", "<configuration><input><net-file value=\"bad.net.xml\"/></input></configuration>");
        for args in [vec!["inspect", bad.to_str().unwrap()], vec!["simulate", "--config", cfg.to_str().unwrap(), "--time", "1"]] {
            // Before: a segmentation fault in libsumo (nan), a 300-digit number (1e300).
            let o = lanegame(&args);
            refused(&o, &["bad.net.xml", "attribute `speed`", value, "expected a finite number of at most 1e8"], &[]);
        }
    }
    // Entity expansion ("billion laughs") in a config: refused at once, not expanded for minutes.
    let mut entities = String::from("<?xml version=\"1.0\"?>\n<!DOCTYPE configuration [\n <!ENTITY l0 \"ha\">\n");
    for k in 1..10 {
        entities.push_str(&format!(" <!ENTITY l{k} \"{}\">\n", format!("&l{};", k - 1).repeat(10)));
    }
    entities.push_str(
        "]>\n<configuration><input><net-file value=\"x.net.xml\"/></input><report><log value=\"&l9;\"/></report></configuration>\n",
    );
    let cfg = write(dir.path(), "laughs.sumocfg", &entities);
    refused(&lanegame(&["inspect", cfg.to_str().unwrap()]), &["laughs.sumocfg", "line 2", "declares XML entities"], &[]);
}

#[test]
fn trace_seeds_that_no_run_has_are_refused() {
    let paper = scenario("paper.toml");
    refused(
        &lanegame(&["sweep", "--scenario", &paper, "--backend", "kinematic", "--seeds", "5", "--trace-seeds", "3,7,9", "--dry-run"]),
        &["--trace-seeds 7,9: not a seed of this sweep (seeds 0 to 4)"],
        &[],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    refused(
        &lanegame(&["compare", "--backend", "kinematic", "--seeds", "2", "--trace-seeds", "2", "--out", out.to_str().unwrap()]),
        &["--trace-seeds 2: not a seed of this sweep (seeds 0 to 1)"],
        &[],
    );
    assert!(!out.exists(), "nothing is run or written");
}

#[test]
fn an_output_folder_that_is_a_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = write(dir.path(), "taken", "not a folder\n");
    let inside = file.join("runs");
    for args in [
        vec!["run", "--backend", "kinematic", "--out", file.to_str().unwrap()],
        vec!["compare", "--backend", "kinematic", "--seeds", "1", "--out", inside.to_str().unwrap()],
    ] {
        refused(&lanegame(&args), &["is a file, not a folder", "taken"], &["File exists", "os error"]);
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder\n", "the file is left alone");
}

#[test]
fn a_sweep_on_the_kinematic_backend_leaves_sumo_out_unless_asked_for() {
    let paper = scenario("paper.toml");
    let out = lanegame(&["sweep", "--scenario", &paper, "--backend", "kinematic", "--seeds", "1", "--dry-run"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let listed = String::from_utf8_lossy(&out.stdout);
    assert_eq!(listed.lines().count(), 3, "{listed}");
    assert!(!listed.contains("sumo"), "{listed}");
    refused(
        &lanegame(&["sweep", "--scenario", &paper, "--backend", "kinematic", "--strategies", "sumo", "--seeds", "1", "--dry-run"]),
        &["`sumo` hands the ego to SUMO's lane-change model and needs the SUMO backend"],
        &[],
    );
}

#[test]
fn sumo_options_that_write_hang_or_change_the_run_are_refused_in_extra_args() {
    for option in ["--output-prefix", "--fcd-output=/tmp/fcd.xml", "--remote-port", "--help", "--version", "--seed", "-c", "--verbose"] {
        let set = format!("sumo.extra_args=[\"{option}\", \"x\"]");
        let out = lanegame(&["run", "--scenario", &scenario("flow.toml"), "--set", &set, "--print-scenario"]);
        let name = option.split('=').next().unwrap();
        refused(&out, &["field `sumo.extra_args`", &format!("`{name}` is not allowed")], &[]);
    }
    // What the bundled studies pass is allowed (values such as -1 are values).
    let ok = "sumo.extra_args=[\"--step-length\", \"0.1\", \"--lateral-resolution\", \"0.8\", \"--time-to-teleport\", \"-1\", \"--collision.action=warn\"]";
    let out = lanegame(&["run", "--scenario", &scenario("flow.toml"), "--set", ok, "--print-scenario"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn a_run_over_its_own_wall_time_limit_is_stopped_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let out = lanegame(&["run", "--scenario", &scenario("flow.toml"), "--timeout", "0.3", "--out", dir.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(124), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim(), "error: the run exceeded its wall-time limit of 0.3 s (--timeout) and was stopped");
    assert!(started.elapsed().as_secs() < 30);
    assert_eq!(files_under(dir.path()).len(), 0, "no record of a stopped run");
}
