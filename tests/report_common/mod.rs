//! Fixtures of the report tests: real run records from the kinematic backend on the
//! paper scenario, edited into known outcomes and written as files.

// Each test crate uses its own subset of these helpers.
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use lanegame::cosim::{LaneChange, TraceRow};
use lanegame::experiment::run::{Backend, RunOutput, RunRequest, run, scenario_digest};
use lanegame::experiment::{LoadedScenario, RunRecord, RunStatus};

/// A real run of the paper scenario with `mismatch_scale = mismatch`.
pub fn paper_run(strategy: &str, seed: u64, mismatch: f64, trace: bool) -> RunOutput {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    let base = LoadedScenario::load(&path).unwrap();
    let scenario = LoadedScenario::load_with(&path, &[("mismatch_scale".into(), mismatch.to_string())]).unwrap();
    let req = RunRequest {
        base_digest: scenario_digest(&base),
        scenario,
        parameters: BTreeMap::from([("mismatch_scale".to_string(), serde_json::json!(mismatch))]),
        strategy: strategy.parse().unwrap(),
        seed,
        backend: Backend::Kinematic,
        trace,
        sumo_outputs: None,
        gui: None,
    };
    run(&req).unwrap()
}

/// `base` as a completed run of `seed` with the given outcome: a collision by the
/// judge and by geometry, and a lane change `(distance m, time s)`.
pub fn completed(base: &RunRecord, seed: u64, collided: bool, collided_geometry: bool, lane_change: Option<(f64, f64)>) -> RunRecord {
    let mut r = base.clone();
    r.seed = seed;
    r.status = RunStatus::Completed;
    let o = r.outcome.as_mut().expect("a completed base record");
    o.collided = collided;
    o.collided_geometry = collided_geometry;
    o.off_road_at_s = None;
    o.lane_change = lane_change.map(|(distance_m, time_s)| LaneChange { time_s, x_m: 5.0 + distance_m, distance_m });
    r
}

/// `base` as a run of `seed` that did not complete, with `status`.
pub fn not_completed(base: &RunRecord, seed: u64, status: RunStatus) -> RunRecord {
    let mut r = base.clone();
    r.seed = seed;
    r.status = status;
    r.outcome = None;
    r.measures = None;
    r.actions.clear();
    r.beliefs.clear();
    r
}

/// Write `r` as `<dir>/<name>.json`.
pub fn write_record(dir: &Path, name: &str, r: &RunRecord) -> PathBuf {
    let path = dir.join(format!("{name}.json"));
    r.write_atomic(&path).unwrap();
    path
}

/// Write a trace as `<dir>/<name>.trace.jsonl`.
pub fn write_trace(dir: &Path, name: &str, trace: &[TraceRow]) {
    lanegame::cli::run::write_trace(&dir.join(format!("{name}.trace.jsonl")), trace).unwrap();
}

/// Run `lanegame report` with `args`.
pub fn report(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_lanegame")).arg("report").args(args).output().unwrap()
}

/// Standard error of a run, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Width and height of a PNG file, after checking its signature and first chunk.
pub fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG signature", path.display());
    assert_eq!(&bytes[12..16], b"IHDR", "{}: first chunk is not IHDR", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// An ego collision of `kind` in `phase` at `time_s`, closing at `along` and `across` m/s.
pub fn ego_collision(
    time_s: f64,
    kind: lanegame::cosim::CollisionKind,
    phase: lanegame::cosim::CollisionPhase,
    along: f64,
    across: f64,
    source: lanegame::sim::CollisionSource,
) -> lanegame::cosim::EgoCollision {
    lanegame::cosim::EgoCollision {
        time_s,
        other: format!("v{time_s}"),
        source,
        sumo_collider: None,
        kind,
        phase,
        state_time_s: Some(time_s - 0.1),
        closing_speed_mps: Some(along),
        lateral_closing_speed_mps: Some(across),
        ego_lateral_speed_mps: Some(0.0),
        gap_m: Some(0.1),
        lateral_overlap_m: Some(1.0),
        ttc_s: None,
        history: vec![],
    }
}
