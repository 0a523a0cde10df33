//! Warm-ups shared between the runs of one traffic (`flow.warmup_cache`): which runs share
//! one, runs from a shared warm-up equal runs from their own (real SUMO), also after a kill
//! and a resume, and a run of a shared warm-up that fails gets its failed record.

use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use lanegame::experiment::LoadedScenario;
use lanegame::experiment::run::{Backend, warmup_key};

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name)
}

fn key(name: &str, overrides: &[(&str, &str)], seed: u64, backend: Backend) -> Option<String> {
    let overrides: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    warmup_key(&LoadedScenario::load_with(&scenario(name), &overrides).unwrap(), seed, backend)
}

#[test]
fn runs_share_a_warmup_exactly_when_their_traffic_is_the_same() {
    let plain = key("flow.toml", &[], 3, Backend::Sumo);
    assert!(plain.is_some(), "a flow run has a warm-up to share");
    // What only the ego sees or does leaves the traffic alone.
    for ego_only in [("core.belief.delta_p", "0.1"), ("core.vehicle.v_max_kmh", "100.0"), ("flow.insert_x_m", "700.0")] {
        assert_eq!(key("flow.toml", &[ego_only], 3, Backend::Sumo), plain, "{ego_only:?}");
    }
    // The seed, the flows and the warm-up's length are the traffic's.
    assert_ne!(key("flow.toml", &[], 4, Backend::Sumo), plain);
    for traffic in
        [("flow.density_veh_h_lane", "800.0"), ("flow.aggressive_share", "0.2"), ("flow.warmup_s", "60.0"), ("duration_s", "30.0")]
    {
        let other = key("flow.toml", &[traffic], 3, Backend::Sumo);
        assert!(other.is_some() && other != plain, "{traffic:?}");
    }
    assert_eq!(key("flow.toml", &[("flow.warmup_cache", "false")], 3, Backend::Sumo), None, "switched off");
    assert_eq!(key("paper.toml", &[], 3, Backend::Sumo), None, "no flow, no warm-up");
    assert_eq!(key("paper.toml", &[], 3, Backend::Kinematic), None);
}

/// `compare` of a short flow run with `extra` arguments into `out`.
fn compare(out: &Path, extra: &[&str]) -> std::process::Output {
    compare_for(out, 8.0, extra)
}

/// The same with runs of `duration_s` after the warm-up.
fn compare_for(out: &Path, duration_s: f64, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lanegame"))
        .args(["compare", "--scenario", scenario("flow.toml").to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2"])
        .args(["--set", "flow.warmup_s=40", "--set", &format!("duration_s={duration_s}")])
        .args(extra)
        .output()
        .unwrap()
}

/// The records of a folder by (strategy, seed).
fn records(runs: &Path) -> std::collections::BTreeMap<(String, u64), serde_json::Value> {
    std::fs::read_dir(runs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .map(|p| {
            let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
            ((r["strategy"].as_str().unwrap().to_string(), r["seed"].as_u64().unwrap()), r)
        })
        .collect()
}

const STRATEGIES: [&str; 4] = ["--strategies", "nominal,adaptive,sumo", "--seeds", "2"];

/// Start the compare in its own process group and kill the whole group once `n` records
/// are in `out`.
fn killed_after(out: &Path, n: usize) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lanegame"))
        .args(["compare", "--scenario", scenario("flow.toml").to_str().unwrap(), "--out", out.to_str().unwrap(), "--jobs", "2"])
        .args(["--set", "flow.warmup_s=40", "--set", "duration_s=8"])
        .args(STRATEGIES)
        .process_group(0)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let runs = out.join("runs");
    let started = std::time::Instant::now();
    while runs.read_dir().map_or(0, |d| d.filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "json")).count()) < n {
        assert!(started.elapsed() < std::time::Duration::from_secs(120), "no records appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(Command::new("kill").args(["-s", "KILL", "--", &format!("-{}", child.id())]).status().unwrap().success());
    let _ = child.wait();
}

#[test]
fn runs_from_a_shared_warmup_equal_runs_from_their_own_also_when_killed_and_resumed() {
    let dir = tempfile::tempdir().unwrap();
    let (shared, own, resumed) = (dir.path().join("shared"), dir.path().join("own"), dir.path().join("resumed"));
    for (out, extra) in [(&shared, vec![]), (&own, vec!["--set", "flow.warmup_cache=false"])] {
        let mut args = STRATEGIES.to_vec();
        args.extend(extra);
        let o = compare(out, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    killed_after(&resumed, 1);
    let partial = records(&resumed.join("runs")).len();
    assert!(partial < 6, "killed too late to test a resume ({partial} records)");
    let o = compare(&resumed, &STRATEGIES);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let resumed = records(&resumed.join("runs"));
    let (shared, own) = (records(&shared.join("runs")), records(&own.join("runs")));
    assert_eq!(shared.len(), 6);
    assert_eq!(resumed.keys().collect::<Vec<_>>(), shared.keys().collect::<Vec<_>>());
    for (run, r) in &resumed {
        for field in ["status", "outcome", "measures", "actions", "beliefs"] {
            assert_eq!(r[field], shared[run][field], "resumed {run:?}: {field}");
        }
    }
    assert_eq!(shared.keys().collect::<Vec<_>>(), own.keys().collect::<Vec<_>>());
    for (run, r) in &shared {
        assert_eq!(r["timing"]["warmup_shared"], true, "{run:?} started from the shared warm-up");
        assert_eq!(own[run]["timing"]["warmup_shared"], false, "{run:?} warmed up on its own");
        assert!(r["outcome"].is_object(), "{run:?} completed");
        for field in ["status", "outcome", "measures", "actions", "beliefs"] {
            assert_eq!(r[field], own[run][field], "{run:?}: {field}");
        }
    }
}

#[test]
fn a_run_of_a_shared_warmup_that_fails_gets_its_failed_record() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("failing");
    // Each run stops itself at the limit, after the group's warm-up: 60 s of driving take well
    // over 0.2 s of wall time (8 s of it did not always).
    let o = compare_for(&out, 60.0, &["--strategies", "nominal,adaptive", "--seeds", "1", "--run-timeout", "0.2"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    let runs = records(&out.join("runs"));
    assert_eq!(runs.len(), 2, "{stderr}");
    for (run, r) in &runs {
        assert_eq!(r["status"], "failed", "{run:?}");
        let error = r["error"].as_str().unwrap();
        assert!(error.contains("wall-time limit of 0.2 s") && error.contains("(exit 124)"), "{run:?}: {error}");
    }
}
