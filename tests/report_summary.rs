//! `report` as a library on folders of known run records: rates and intervals
//! computed by hand, group order, the classifier's AUC, the CSV and the tables.

mod report_common;

use lanegame::cosim::BeliefHistory;
use lanegame::experiment::RunStatus;
use lanegame::report::{self, Group, Options, Summary, VersionPolicy};
use report_common::{completed, ego_collision, not_completed, paper_run, write_record};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-4
}

fn group<'a>(s: &'a Summary, strategy: &str) -> &'a Group {
    s.groups.iter().find(|g| g.key.strategy == strategy).unwrap_or_else(|| panic!("no {strategy} group"))
}

/// Robust: 12 runs, 10 completed (2 collisions, one also by geometry; 7 lane changes
/// at 100, 110, ... 160 m and 4.0, 4.5, ... 7.0 s), one ego not inserted, one failed.
/// Nominal: 20 completed, no collision, 20 lane changes.
fn known_folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let robust = paper_run("robust", 0, 0.0, false).record;
    for seed in 0..10u64 {
        let k = seed as f64;
        let lc = (seed < 7).then_some((100.0 + 10.0 * k, 4.0 + 0.5 * k));
        // Names that sort before the nominal ones: the report orders by strategy, not file.
        write_record(dir.path(), &format!("a-robust-{seed}"), &completed(&robust, seed, seed < 2, seed == 0, lc));
    }
    write_record(dir.path(), "a-robust-10", &not_completed(&robust, 10, RunStatus::EgoNotInserted { waited_s: 30.0 }));
    write_record(dir.path(), "a-robust-11", &not_completed(&robust, 11, RunStatus::Failed { error: "boom".into() }));
    let nominal = paper_run("nominal", 0, 0.0, false).record;
    for seed in 0..20u64 {
        write_record(dir.path(), &format!("b-nominal-{seed}"), &completed(&nominal, seed, false, false, Some((120.0, 5.0))));
    }
    dir
}

#[test]
fn rates_and_intervals_match_the_hand_computed_ones() {
    let dir = known_folder();
    let loaded = report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap();
    assert!(loaded.warnings.is_empty() && loaded.skipped.is_empty(), "{:?}", loaded.warnings);
    let s = report::summarise(&loaded);
    assert_eq!(s.groups.iter().map(|g| g.key.strategy.as_str()).collect::<Vec<_>>(), ["nominal", "robust"]);

    let r = group(&s, "robust");
    assert_eq!((r.runs, r.completed, r.ego_not_inserted, r.failed), (12, 10, 1, 1));
    assert_eq!(r.first_error.as_deref(), Some("boom"));
    // Wilson 95 % by the formula: 2/10 -> [0.0567, 0.5098], 1/10 -> [0.0179, 0.4042],
    // 7/10 -> [0.3968, 0.8922].
    let ci = |rate: &lanegame::report::stats::Rate| rate.ci95.unwrap();
    assert_eq!((r.collision.count, r.collision.trials), (2, 10));
    assert!(close(ci(&r.collision).low, 0.0567) && close(ci(&r.collision).high, 0.5098), "{:?}", r.collision);
    assert!(close(ci(&r.collision_geometry).low, 0.0179) && close(ci(&r.collision_geometry).high, 0.4042));
    assert_eq!(r.lane_change.count, 7);
    assert!(close(ci(&r.lane_change).low, 0.3968) && close(ci(&r.lane_change).high, 0.8922));
    assert_eq!(r.off_road.count, 0);
    // Distances 100..=160 step 10: median 130, quartiles at positions 1.5 and 4.5.
    let d = r.lane_change_distance_m.unwrap();
    assert_eq!((d.n, d.q1, d.median, d.q3), (7, 115.0, 130.0, 145.0));
    // Times from the first decision (t = 0): 4.0..=7.0 step 0.5.
    let t = r.lane_change_time_s.unwrap();
    assert_eq!((t.q1, t.median, t.q3), (4.75, 5.5, 6.25));
    assert_eq!(r.mean_speed_mps.unwrap().n, 10);

    let n = group(&s, "nominal");
    // 0/20 -> [0, 0.1611]; 20/20 -> [0.8389, 1].
    assert!(close(ci(&n.collision).low, 0.0) && close(ci(&n.collision).high, 0.1611));
    assert!(close(ci(&n.lane_change).low, 0.8389) && close(ci(&n.lane_change).high, 1.0));

    let md = s.table_markdown();
    assert!(md.contains("| robust | 12 (10 completed) | 20.0 % [5.7, 51.0] | 10.0 % | 70.0 % [39.7, 89.2] |"), "{md}");
    assert!(md.contains("| 130.0 [115.0, 145.0] | 5.50 [4.75, 6.25] |"), "{md}");
    assert!(md.contains("robust: 10 of 12 runs completed; ego not inserted in 1; 1 failed (first error: boom)"), "{md}");
    assert!(s.table_text().contains("20.0 % [5.7, 51.0]"));
}

#[test]
fn the_written_summary_and_csv_hold_every_run() {
    let dir = known_folder();
    let out = tempfile::tempdir().unwrap();
    let loaded = report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap();
    let s = report::summarise(&loaded);
    let written = report::write(&s, &loaded, out.path(), &Options::default()).unwrap();
    for f in ["summary.json", "runs.csv", "tables.md", "lane_change_distance.png"] {
        assert!(written.files.contains(&out.path().join(f)), "{f} not written: {written:?}");
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    let robust = json["groups"].as_array().unwrap().iter().find(|g| g["key"]["strategy"] == "robust").unwrap();
    assert_eq!(robust["collision"]["count"], 2);
    assert!(close(robust["collision"]["ci95"]["high"].as_f64().unwrap(), 0.5098));
    assert_eq!(json["records"], 32);

    let mut csv = csv::Reader::from_path(out.path().join("runs.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 32);
    let row = rows.iter().find(|r| r[col("strategy")] == *"robust" && r[col("seed")] == *"3").unwrap();
    assert_eq!(&row[col("mismatch_scale")], "0.0");
    assert_eq!(&row[col("status")], "completed");
    assert_eq!(&row[col("collided")], "false");
    assert_eq!(&row[col("lane_change_distance_m")], "130");
    assert_eq!(&row[col("lane_change_time_s")], "5.5");
    let failed = rows.iter().find(|r| r[col("seed")] == *"11").unwrap();
    assert_eq!((&failed[col("status")], &failed[col("collided")]), ("failed", ""));
    // Nothing but the outputs: no temporary files left behind.
    assert!(std::fs::read_dir(out.path()).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().starts_with('.')));
}

#[test]
fn groups_follow_scenario_parameters_then_strategy_order() {
    let dir = tempfile::tempdir().unwrap();
    for (m, strategy) in [(10.0, "robust"), (2.0, "robust"), (10.0, "nominal"), (2.0, "adaptive"), (2.0, "nominal")] {
        let r = paper_run(strategy, 0, m, false).record;
        write_record(dir.path(), &format!("{strategy}-{m}"), &r);
    }
    let s = report::summarise(&report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap());
    let order: Vec<(String, &str)> = s.groups.iter().map(|g| (g.key.parameters_label(), g.key.strategy.as_str())).collect();
    let expect = [
        ("mismatch_scale = 2.0", "nominal"),
        ("mismatch_scale = 2.0", "adaptive"),
        ("mismatch_scale = 2.0", "robust"),
        ("mismatch_scale = 10.0", "nominal"),
        ("mismatch_scale = 10.0", "robust"),
    ];
    assert_eq!(order, expect.map(|(p, s)| (p.to_string(), s)));
    assert_eq!(s.table_markdown().matches("## paper v1, kinematic, mismatch_scale").count(), 2);
}

#[test]
fn the_classifier_scores_final_p0_of_updated_neighbours_against_their_type() {
    let dir = tempfile::tempdir().unwrap();
    let base = paper_run("adaptive", 0, 0.0, false).record;
    let belief = |kind: &str, p0: f64, updates: u32| BeliefHistory {
        kind: kind.into(),
        first_seen_s: 0.0,
        last_seen_s: 5.0,
        p0: vec![(0.0, 1.0), (1.0, p0)],
        updates,
        final_p0: p0,
        log: vec![],
    };
    // Positives 0.9, 0.6, 0.4; negatives 0.6, 0.2: AUC 4.5 / 6 = 0.75 (the tie counts
    // half), 3 of 5 right at 0.5. Not scored: no update, or an unknown type.
    let runs = [
        vec![("a", belief("aggressive", 0.9, 2)), ("b", belief("cautious", 0.6, 1)), ("c", belief("aggressive", 0.1, 0))],
        vec![("a", belief("level0", 0.6, 3)), ("b", belief("level1", 0.2, 4)), ("c", belief("normal", 0.9, 5))],
        vec![("a", belief("aggressive", 0.4, 1))],
    ];
    for (seed, beliefs) in runs.into_iter().enumerate() {
        let mut r = base.clone();
        r.seed = seed as u64;
        r.beliefs = beliefs.into_iter().map(|(id, b)| (id.to_string(), b)).collect();
        write_record(dir.path(), &format!("adaptive-{seed}"), &r);
    }
    let s = report::summarise(&report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap());
    let c = group(&s, "adaptive").classifier.unwrap();
    assert_eq!((c.positives, c.negatives), (3, 2));
    assert!(close(c.auc.unwrap(), 0.75) && close(c.accuracy_at_half, 0.6), "{c:?}");
    assert_eq!(s.classifiers.len(), 1);
    assert_eq!(s.classifiers[0].roc.len(), 5);
    assert!(s.table_markdown().contains("| paper v1, kinematic | adaptive | 3 / 2 | 0.750 | 0.600 |"));
}

#[test]
fn bad_files_are_skipped_with_warnings_and_others_ignored_silently() {
    let dir = tempfile::tempdir().unwrap();
    let r = paper_run("nominal", 0, 0.0, false).record;
    write_record(dir.path(), "good", &r);
    let sub = dir.path().join("shard2");
    std::fs::create_dir(&sub).unwrap();
    write_record(&sub, "good-again", &r);
    std::fs::write(dir.path().join("broken.json"), &r.to_json()[..200]).unwrap();
    let mut future = serde_json::to_value(&r).unwrap();
    future["record_format"] = serde_json::json!(99);
    std::fs::write(dir.path().join("future.json"), future.to_string()).unwrap();
    std::fs::write(dir.path().join("sweep.json"), r#"{"grid": {"seed": [0, 1]}}"#).unwrap();
    std::fs::write(dir.path().join(".tmpA1b2C3"), "{half a rec").unwrap();
    std::fs::write(dir.path().join(".tmpX.json"), "{half a rec").unwrap();
    std::fs::write(dir.path().join("good.trace.jsonl"), "not json\n").unwrap();
    let loaded = report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap();
    assert_eq!(loaded.runs.len(), 1);
    let names: Vec<String> = loaded.skipped.iter().map(|(p, _)| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["broken.json", "future.json", "good-again.json"]);
    let w = loaded.warnings.join("\n");
    assert!(w.contains("broken.json: not valid JSON: EOF while parsing"), "{w}");
    assert!(
        w.contains(&format!(
            "future.json: record format 99, but this lanegame reads format {}",
            lanegame::experiment::record::RECORD_FORMAT
        )),
        "{w}"
    );
    assert!(w.contains("good-again.json: the same run (strategy nominal, seed 0) as"), "{w}");
    assert_eq!(loaded.warnings.len(), 3, "{w}");
}

#[test]
fn lane_change_times_count_from_the_start_of_the_loop() {
    // A flow run: the loop took the ego over at 120 s, the lane change was done at 126 s.
    let dir = tempfile::tempdir().unwrap();
    let mut r = completed(&paper_run("nominal", 0, 0.0, false).record, 0, false, false, Some((180.0, 126.0)));
    r.strategy = "sumo".into();
    r.actions.clear();
    r.outcome.as_mut().unwrap().start_time_s = 120.0;
    write_record(dir.path(), "sumo-0", &r);
    let s = report::summarise(&report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap());
    let g = group(&s, "sumo");
    assert_eq!(g.lane_change_time_s.unwrap().median, 6.0);
}

/// Nominal: three runs with, by the kinematic judge (geometry), a side contact during
/// the lane change (1 m/s across) then a rear-end before it (4 m/s along); a rear-end
/// during (6 m/s); none. A SUMO-judged entry in a kinematic record is not the judge's
/// and is left out. Robust: a follower into the ego after the lane change (2 m/s) and
/// a contact at insertion (0.5 m/s).
#[test]
fn ego_collisions_are_counted_per_kind_and_phase_with_median_speeds() {
    use lanegame::cosim::CollisionKind::{AtInsertion, EgoIntoLeader, FollowerIntoEgo, SideContact};
    use lanegame::cosim::CollisionPhase::{After, Before, During};
    use lanegame::sim::CollisionSource::{Geometry, Sumo};
    let dir = tempfile::tempdir().unwrap();
    let runs = [
        (
            "nominal",
            vec![
                ego_collision(5.0, EgoIntoLeader, Before, 4.0, 0.0, Geometry),
                ego_collision(3.0, SideContact, During, -1.0, 1.0, Geometry),
                ego_collision(3.1, SideContact, During, 0.0, 9.0, Sumo),
            ],
        ),
        ("nominal", vec![ego_collision(6.0, EgoIntoLeader, During, 6.0, 0.0, Geometry)]),
        ("nominal", vec![]),
        ("robust", vec![ego_collision(9.0, FollowerIntoEgo, After, 2.0, 0.0, Geometry)]),
        ("robust", vec![ego_collision(0.5, AtInsertion, Before, 0.5, 0.0, Geometry)]),
    ];
    let base = |strategy: &str| paper_run(strategy, 0, 0.0, false).record;
    let (nominal, robust) = (base("nominal"), base("robust"));
    for (seed, (strategy, collisions)) in runs.into_iter().enumerate() {
        let template = if strategy == "nominal" { &nominal } else { &robust };
        let mut r = completed(template, seed as u64, !collisions.is_empty(), !collisions.is_empty(), None);
        r.outcome.as_mut().unwrap().ego_collisions = collisions;
        write_record(dir.path(), &format!("{strategy}-{seed}"), &r);
    }
    let loaded = report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap();
    let s = report::summarise(&loaded);
    let n = &group(&s, "nominal").ego_collisions;
    assert_eq!(n.collisions, 3);
    let k = n.kind(EgoIntoLeader);
    assert_eq!((k.count, k.before, k.during, k.after), (2, 1, 1, 0));
    assert_eq!(k.median_closing_speed_mps, Some(5.0));
    assert_eq!(n.kind(SideContact).count, 1);
    assert_eq!(n.telling_median(SideContact), Some(1.0));
    assert_eq!([n.phase(Before), n.phase(During), n.phase(After)], [1, 2, 0]);
    let r = &group(&s, "robust").ego_collisions;
    assert_eq!((r.collisions, r.kind(FollowerIntoEgo).count, r.kind(AtInsertion).count), (2, 1, 1));
    assert_eq!([r.phase(Before), r.phase(During), r.phase(After)], [1, 0, 1]);

    let md = s.table_markdown();
    assert!(md.contains("| scenario | strategy | ego collisions | ego into leader | follower into ego | side contact | at insertion | before LC | during LC | after LC |"), "{md}");
    assert!(md.contains("| paper v1, kinematic, mismatch_scale = 0.0 | nominal | 3 | 2 (5.0) | 0 | 1 (1.0) | 0 | 1 | 2 | 0 |"), "{md}");
    assert!(md.contains("| paper v1, kinematic, mismatch_scale = 0.0 | robust | 2 | 0 | 1 (2.0) | 0 | 1 (0.5) | 1 | 0 | 1 |"), "{md}");

    let out = tempfile::tempdir().unwrap();
    let written = report::write(&s, &loaded, out.path(), &Options::default()).unwrap();
    for f in ["collision_kinds.png", "collision_phases.png"] {
        assert!(written.files.contains(&out.path().join(f)), "{f}: {written:?}");
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    let nominal_json = json["groups"].as_array().unwrap().iter().find(|g| g["key"]["strategy"] == "nominal").unwrap();
    let c = &nominal_json["ego_collisions"];
    assert_eq!(c["collisions"], 3);
    assert_eq!(c["by_kind"][0]["kind"], "ego_into_leader");
    assert_eq!(c["by_kind"][0]["count"], 2);
    assert_eq!(c["by_phase"][1], serde_json::json!({"phase": "during", "count": 2}));

    let mut csv = csv::Reader::from_path(out.path().join("runs.csv")).unwrap();
    let header = csv.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    let seed = |k: &str| rows.iter().find(|r| r[col("seed")] == *k).unwrap();
    // The first by time, not by order of recording.
    assert_eq!((&seed("0")[col("first_collision_kind")], &seed("0")[col("first_collision_phase")]), ("side_contact", "during"));
    assert_eq!(&seed("0")[col("first_collision_lateral_closing_speed_mps")], "1");
    assert_eq!(&seed("2")[col("first_collision_kind")], "");
    assert_eq!(&seed("3")[col("first_collision_kind")], "follower_into_ego");
}

/// A record of format 2 (before the collision taxonomy) is refused with a hint, not
/// read with its ego collisions missing.
#[test]
fn records_of_an_older_format_are_skipped_saying_why() {
    let dir = tempfile::tempdir().unwrap();
    let r = paper_run("nominal", 0, 0.0, false).record;
    write_record(dir.path(), "new", &r);
    let mut old = serde_json::to_value(&r).unwrap();
    old["record_format"] = serde_json::json!(2);
    old["outcome"].as_object_mut().unwrap().remove("ego_collisions");
    std::fs::write(dir.path().join("old.json"), old.to_string()).unwrap();
    let loaded = report::load(&[dir.path().to_path_buf()], VersionPolicy::Refuse).unwrap();
    assert_eq!(loaded.runs.len(), 1);
    let w = loaded.warnings.join("\n");
    assert!(w.contains("old.json: record format 2, but this lanegame reads format 3 (older records lack the collision taxonomy, `outcome.ego_collisions`: run them again)"), "{w}");
    // Nor does the record type read it, whatever its status, so a resumed sweep runs it
    // again.
    let read = |name: &str| lanegame::experiment::RunRecord::read(&dir.path().join(name));
    assert!(read("old.json").unwrap_err().to_string().contains("record format 2, but this lanegame reads format 3"));
    let mut waited = serde_json::to_value(not_completed(&r, 1, RunStatus::EgoNotInserted { waited_s: 30.0 })).unwrap();
    waited["record_format"] = serde_json::json!(2);
    std::fs::write(dir.path().join("old-waited.json"), waited.to_string()).unwrap();
    assert!(read("old-waited.json").is_err());
    assert!(read("new.json").is_ok());
}
