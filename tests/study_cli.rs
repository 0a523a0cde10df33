//! A study file end to end (kinematic backend, instant runs): its named sweeps run into
//! folders of their own with the same records as the command line's sweep, its reports are
//! written fresh once every run is done (keeping a folder's README.md), and not for a shard.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

fn lanegame(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lanegame")).args(args).output().unwrap()
}

/// Records in a folder, by file name, without the wall-clock timing and the scenario's path
/// (a study names the scenario relative to itself).
fn records(runs: &Path) -> BTreeMap<String, serde_json::Value> {
    std::fs::read_dir(runs)
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            name.ends_with(".json").then(|| {
                let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(runs.join(&name)).unwrap()).unwrap();
                v.as_object_mut().unwrap().remove("timing");
                v["scenario"].as_object_mut().unwrap().remove("file");
                (name, v)
            })
        })
        .collect()
}

fn write_study(dir: &Path) -> std::path::PathBuf {
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    let study = dir.join("study.toml");
    let text = format!(
        "scenario = {scenario:?}\nbackend = \"kinematic\"\nstrategies = [\"nominal\", \"adaptive\"]\nseeds = 2\n\
         [grid]\nduration_s = 3.0\n\n\
         [[sweep]]\nname = \"a\"\ngrid = {{ mismatch_scale = 1.0 }}\n\n\
         [[sweep]]\nname = \"b\"\nstrategies = [\"robust\"]\nseeds = [5]\ngrid = {{ mismatch_scale = 3.0 }}\n\n\
         [[report]]\nout = \"reports/both\"\n\n\
         [[report]]\nout = \"reports/b\"\nsweeps = [\"b\"]\n\n\
         [summary]\nnote = \"for the scripts\"\n"
    );
    std::fs::write(&study, text).unwrap();
    study
}

#[test]
fn a_study_runs_its_sweeps_into_folders_and_writes_its_reports() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path());
    let both = dir.path().join("reports/both");
    std::fs::create_dir_all(&both).unwrap();
    std::fs::write(both.join("README.md"), "# the study's discussion\n").unwrap();
    std::fs::write(both.join("stale.png"), "from an earlier report").unwrap();
    let out = dir.path().join("out");

    let done = lanegame(&["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert!(done.status.success(), "{stderr}");
    let a = records(&out.join("a/runs"));
    let b = records(&out.join("b/runs"));
    assert_eq!(a.len(), 4);
    assert_eq!(b.keys().collect::<Vec<_>>(), ["paper-robust-duration_s=3.0-mismatch_scale=3.0-seed5.json"]);

    // The same runs as the command line's sweep of the same grid.
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    let cli = dir.path().join("cli");
    let args = ["sweep", "--scenario", scenario.to_str().unwrap(), "--backend", "kinematic"];
    let grid = ["--grid", "duration_s=3.0", "--grid", "mismatch_scale=1.0", "--out", cli.to_str().unwrap()];
    let plain = lanegame(&[&args[..], &["--strategies", "nominal,adaptive", "--seeds", "2"], &grid[..]].concat());
    assert!(plain.status.success(), "{}", String::from_utf8_lossy(&plain.stderr));
    assert_eq!(records(&cli.join("runs")), a);

    // Reports: fresh (no stale file), the README kept, each over the sweeps it names.
    assert_eq!(std::fs::read_to_string(both.join("README.md")).unwrap(), "# the study's discussion\n");
    assert!(!both.join("stale.png").exists(), "an earlier report's file stayed");
    let tables = std::fs::read_to_string(both.join("tables.md")).unwrap();
    assert!(tables.contains("| nominal |") && tables.contains("| robust |"), "{tables}");
    let only_b = std::fs::read_to_string(dir.path().join("reports/b/tables.md")).unwrap();
    assert!(only_b.contains("| robust |") && !only_b.contains("| nominal |"), "{only_b}");
    let leftovers: Vec<_> = std::fs::read_dir(dir.path().join("reports"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "temporary folders left behind: {leftovers:?}");
}

#[test]
fn a_shard_of_a_study_writes_no_report_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path());
    let out = dir.path().join("out");
    let shard = lanegame(&["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap(), "--shard", "1/2"]);
    let stderr = String::from_utf8_lossy(&shard.stderr);
    assert!(shard.status.success(), "{stderr}");
    assert!(stderr.contains("2 report(s) not written: this is one shard of the runs"), "{stderr}");
    assert!(!dir.path().join("reports").exists());
    assert_eq!(records(&out.join("a/runs")).len(), 2, "shard 1 of 2 runs every other point of each sweep");
}

#[test]
fn a_bad_study_is_refused_in_one_line_before_any_run() {
    let dir = tempfile::tempdir().unwrap();
    let study = write_study(dir.path());
    let text = std::fs::read_to_string(&study).unwrap().replace("sweeps = [\"b\"]", "sweeps = [\"c\"]");
    std::fs::write(&study, text).unwrap();
    let out = dir.path().join("out");
    let refused = lanegame(&["sweep", study.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("field `report[1].sweeps`: `c` is not the name of a [[sweep]] of this file"), "{stderr}");
    assert!(!out.exists(), "a refused study ran");
}
