//! A small real sweep (SUMO, short runs): killed part-way and resumed it ends with one
//! record per grid point, the same records as an uninterrupted sweep; two shards cover
//! the grid exactly once.

use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const SEEDS: &str = "4";

fn sweep_args(out: &Path) -> Vec<String> {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    [
        "sweep",
        "--scenario",
        scenario.to_str().unwrap(),
        "--strategies",
        "nominal,adaptive",
        "--seeds",
        SEEDS,
        "--grid",
        "mismatch_scale=1.0,3.0",
        "--grid",
        "duration_s=3.0",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn sweep(out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lanegame")).args(sweep_args(out)).args(extra).output().unwrap()
}

/// Records in a folder, by file name, with the wall-clock timing taken out.
fn records(runs: &Path) -> BTreeMap<String, serde_json::Value> {
    std::fs::read_dir(runs)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.ends_with(".json").then(|| {
                let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(runs.join(&name)).unwrap()).unwrap();
                v.as_object_mut().unwrap().remove("timing");
                (name, v)
            })
        })
        .collect()
}

const GRID: usize = 2 * 2 * 4;

#[test]
fn killed_and_resumed_sweep_equals_an_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, broken) = (dir.path().join("whole"), dir.path().join("broken"));
    let done = sweep(&whole, &[]);
    assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    let reference = records(&whole.join("runs"));
    assert_eq!(reference.len(), GRID);
    assert!(reference.values().all(|r| r["status"] == "completed"));

    // Start the same sweep in its own process group and kill the whole group once a
    // few records are there.
    let mut child =
        Command::new(env!("CARGO_BIN_EXE_lanegame")).args(sweep_args(&broken)).process_group(0).stderr(Stdio::null()).spawn().unwrap();
    let runs = broken.join("runs");
    let started = Instant::now();
    while runs.read_dir().map_or(0, |d| d.filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".json")).count()) < 3 {
        assert!(started.elapsed() < Duration::from_secs(120), "no records appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
    let killed = Command::new("kill").args(["-s", "KILL", "--", &format!("-{}", child.id())]).status().unwrap();
    assert!(killed.success());
    let _ = child.wait();
    let partial = records(&runs).len();
    assert!(partial < GRID, "killed too late to test a resume ({partial} records)");

    let resumed = sweep(&broken, &[]);
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    let stderr = String::from_utf8_lossy(&resumed.stderr);
    assert!(stderr.contains(&format!("{partial} already done")), "{stderr}");
    assert_eq!(records(&runs), reference);
}

#[test]
fn two_shards_cover_the_grid_exactly_once() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sharded");
    for shard in ["1/2", "2/2"] {
        let o = sweep(&out, &["--shard", shard]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(records(&out.join("runs")).len(), GRID);
    // Nothing left to do for either shard.
    let again = sweep(&out, &["--shard", "1/2", "--dry-run"]);
    assert!(String::from_utf8_lossy(&again.stderr).contains("0 to run"));
}

#[test]
fn a_failing_run_is_recorded_and_the_sweep_goes_on_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("failing");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    // `nope` passes the scenario checks (any name could be a route) but not SUMO.
    let o = Command::new(env!("CARGO_BIN_EXE_lanegame"))
        .args(["sweep", "--scenario", scenario.to_str().unwrap(), "--strategies", "nominal", "--seeds", "2", "--jobs", "2"])
        .args(["--grid", "sumo.route=main,nope", "--grid", "duration_s=2.0", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("2 runs done, 2 failed"), "{stderr}");
    let runs = records(&out.join("runs"));
    assert_eq!(runs.len(), 4);
    let failed: Vec<_> = runs.values().filter(|r| r["status"] == "failed").collect();
    assert_eq!(failed.len(), 2);
    for r in failed {
        assert_eq!(r["parameters"]["sumo.route"], "nope");
        assert!(r["error"].as_str().unwrap().contains("`nope` is not a route"), "{r}");
        assert!(r["seed"].is_u64());
    }
}
