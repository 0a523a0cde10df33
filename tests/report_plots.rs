//! The report's plots: which are drawn from which records and traces, and that each is
//! a valid PNG of the expected size.

mod report_common;

use std::path::Path;

use lanegame::report::{self, Options, VersionPolicy};
use report_common::{ego_collision, paper_run, png_size, report, stderr, write_record, write_trace};

/// Runs of the paper scenario at mismatch 1 and 3 for seeds 0 to 2 and every planner
/// strategy; traces only of seed 1 (nominal, robust) and seed 2 (all three) at mismatch
/// 3. Neighbour 1 is labelled aggressive and the others cautious, each with an update,
/// so that the classifier has both classes. Nominal seed 0 ran into its leader, robust
/// seed 1 had a side contact (by the kinematic judge).
fn folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for mismatch in [1.0, 3.0] {
        for seed in 0..3u64 {
            for strategy in ["nominal", "adaptive", "robust"] {
                let traced = mismatch == 3.0 && (seed == 2 || seed == 1 && strategy != "adaptive");
                let mut out = paper_run(strategy, seed, mismatch, traced);
                for (id, b) in &mut out.record.beliefs {
                    b.kind = if id == "1" { "aggressive".into() } else { "cautious".into() };
                    b.updates = b.updates.max(1);
                }
                use lanegame::cosim::{CollisionKind, CollisionPhase};
                let collision = match (strategy, seed) {
                    ("nominal", 0) => Some(CollisionKind::EgoIntoLeader),
                    ("robust", 1) => Some(CollisionKind::SideContact),
                    _ => None,
                };
                out.record.outcome.as_mut().unwrap().ego_collisions = collision
                    .map(|k| ego_collision(5.0, k, CollisionPhase::During, 3.0, 1.0, lanegame::sim::CollisionSource::Geometry))
                    .into_iter()
                    .collect();
                let name = format!("paper-m{mismatch}-{strategy}-seed{seed}");
                write_record(dir.path(), &name, &out.record);
                if traced {
                    write_trace(dir.path(), &name, &out.trace);
                }
            }
        }
    }
    dir
}

fn write(records: &Path, out: &Path, options: &Options) -> report::Written {
    let loaded = report::load(&[records.to_path_buf()], VersionPolicy::Refuse).unwrap();
    report::write(&report::summarise(&loaded), &loaded, out, options).unwrap()
}

#[test]
fn every_plot_is_a_png_of_its_size() {
    let dir = folder();
    let out = tempfile::tempdir().unwrap();
    let written = write(dir.path(), out.path(), &Options::default());
    assert!(written.warnings.is_empty(), "{:?}", written.warnings);
    let expect = [
        ("rates_vs_mismatch_scale.png", (1400, 960)),
        // Two parameter sets side by side.
        ("lane_change_distance.png", (2 * 640, 500 + 66)),
        // The same panels and a legend as wide as `ego into leader` needs.
        ("collision_kinds.png", (2 * 640 + 56 + 9 * 15, 500 + 66)),
        // Its legend as wide as `during the lane change` needs.
        ("collision_phases.png", (2 * 640 + 56 + 9 * 22, 500 + 66)),
        ("belief_paper-m1-adaptive-seed0.png", (1400, 640)),
        // Seed 1 is the smallest with two traced strategies: two columns, five instants.
        ("snapshots.png", (2 * 600, 5 * 210 + 66)),
        // Below the curves, a legend of four lines: chance and the three strategies.
        ("roc.png", (900, 900 + 24 + 4 * 26)),
    ];
    for (name, size) in expect {
        let path = out.path().join(name);
        assert!(written.files.contains(&path), "{name} not written: {:?}", written.files);
        assert_eq!(png_size(&path), size, "{name}");
    }
    assert!(written.notes.is_empty(), "{:?}", written.notes);
}

#[test]
fn the_snapshot_seed_and_belief_run_can_be_chosen() {
    let dir = folder();
    let out = tempfile::tempdir().unwrap();
    let run = dir.path().join("paper-m3-robust-seed2.json");
    let o = report(&[
        dir.path().to_str().unwrap(),
        "--out",
        out.path().to_str().unwrap(),
        "--snapshot-seed",
        "2",
        "--belief-run",
        run.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // Seed 2 has all three strategies traced.
    assert_eq!(png_size(&out.path().join("snapshots.png")), (3 * 600, 5 * 210 + 66));
    assert_eq!(png_size(&out.path().join("belief_paper-m3-robust-seed2.png")), (1400, 640));
    assert!(!out.path().join("belief_paper-m1-adaptive-seed0.png").exists());

    let o = report(&[dir.path().to_str().unwrap(), "--out", out.path().to_str().unwrap(), "--snapshot-seed", "0"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        stderr(&o)
            .contains("warning: seed 0 has no traces (*.trace.jsonl) of at least two of nominal, adaptive and robust: no snapshots.png"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn snapshots_come_from_traces_and_bad_traces_are_passed_over_with_a_warning() {
    let dir = folder();
    for entry in std::fs::read_dir(dir.path()).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".trace.jsonl") && name.contains("seed1") {
            std::fs::remove_file(&path).unwrap();
        }
    }
    // Seed 2 is left, with one of its three traces unreadable: two columns still.
    std::fs::write(dir.path().join("paper-m3-nominal-seed2.trace.jsonl"), "{\"time_s\": 0.0}\n").unwrap();
    let out = tempfile::tempdir().unwrap();
    let written = write(dir.path(), out.path(), &Options::default());
    assert_eq!(written.warnings.len(), 1, "{:?}", written.warnings);
    assert!(
        written.warnings[0].starts_with("snapshots: trace not used: ")
            && written.warnings[0].contains("paper-m3-nominal-seed2.trace.jsonl line 1"),
        "{:?}",
        written.warnings
    );
    assert_eq!(png_size(&out.path().join("snapshots.png")), (2 * 600, 5 * 210 + 66));

    for entry in std::fs::read_dir(dir.path()).unwrap() {
        let path = entry.unwrap().path();
        if path.to_string_lossy().ends_with(".trace.jsonl") {
            std::fs::remove_file(&path).unwrap();
        }
    }
    let out = tempfile::tempdir().unwrap();
    let written = write(dir.path(), out.path(), &Options::default());
    assert!(!out.path().join("snapshots.png").exists());
    assert!(written.notes.iter().any(|n| n.contains("no snapshots.png")), "{:?}", written.notes);
}
