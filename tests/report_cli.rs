//! `lanegame report` from the command line on bad input: exit codes and messages.

mod report_common;

use report_common::{paper_run, report, stderr, write_record};

#[test]
fn an_empty_folder_is_a_one_line_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sweep.json"), "{}").unwrap();
    let out = tempfile::tempdir().unwrap();
    let o = report(&[dir.path().to_str().unwrap(), "--out", out.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert_eq!(err, format!("error: invalid report input: no run records under {}\n", dir.path().display()));
    assert_eq!(std::fs::read_dir(out.path()).unwrap().count(), 0, "nothing written");
}

#[test]
fn a_missing_input_is_an_error_naming_it() {
    let o = report(&["/nonexistent/records"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with("error: /nonexistent/records: "), "{}", stderr(&o));
}

#[test]
fn a_corrupt_record_is_skipped_with_a_warning_and_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let r = paper_run("adaptive", 0, 0.0, false).record;
    write_record(dir.path(), "good", &r);
    let bad = dir.path().join("bad.json");
    let format = lanegame::experiment::record::RECORD_FORMAT;
    std::fs::write(&bad, format!(r#"{{"record_format": {format}, "seed": "x"}}"#)).unwrap();
    let out = tempfile::tempdir().unwrap();
    let o = report(&[dir.path().to_str().unwrap(), "--out", out.path().to_str().unwrap()]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("warning: skipped {}: not a valid run record: ", bad.display())), "{err}");
    assert!(err.contains("warning: 1 file(s) skipped; the report covers the other 1 records"), "{err}");
    assert!(out.path().join("tables.md").is_file());
    let md = std::fs::read_to_string(out.path().join("tables.md")).unwrap();
    assert!(md.contains("1 file(s) skipped") && md.contains("bad.json"), "{md}");
}

#[test]
fn mixed_scenario_versions_are_refused_unless_allowed() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let r = paper_run("robust", 0, 0.0, false).record;
    write_record(a.path(), "v1", &r);
    let mut v2 = r.clone();
    v2.scenario.version = 2;
    v2.scenario.digest = "00000000deadbeef".into();
    write_record(b.path(), "v2", &v2);
    let out = tempfile::tempdir().unwrap();
    let (pa, pb, po) = (a.path().to_str().unwrap(), b.path().to_str().unwrap(), out.path().to_str().unwrap());
    let o = report(&[pa, pb, "--out", po]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for part in [
        "scenario `paper`",
        &format!("version 1 (digest {}) under {pa}", r.scenario.digest),
        &format!("version 2 (digest 00000000deadbeef) under {pb}"),
        "--allow-mixed-versions",
    ] {
        assert!(err.contains(part), "`{part}` not in {err}");
    }

    let o = report(&[pa, pb, "--out", po, "--allow-mixed-versions"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.path().join("tables.md")).unwrap();
    assert!(md.contains(&format!("## paper v1 [{}], kinematic", &r.scenario.digest[..8])), "{md}");
    assert!(md.contains("## paper v2 [00000000], kinematic"), "{md}");
}

#[test]
fn an_unknown_record_format_is_skipped_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let r = paper_run("nominal", 0, 0.0, false).record;
    write_record(dir.path(), "good", &r);
    let mut v = serde_json::to_value(&r).unwrap();
    v["record_format"] = serde_json::json!(7);
    std::fs::write(dir.path().join("newer.json"), v.to_string()).unwrap();
    let out = tempfile::tempdir().unwrap();
    let o = report(&[dir.path().to_str().unwrap(), "--out", out.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!(
            "newer.json: record format 7, but this lanegame reads format {}",
            lanegame::experiment::record::RECORD_FORMAT
        )),
        "{}",
        stderr(&o)
    );
}

#[test]
fn manifests_traces_and_temporary_files_are_ignored_silently() {
    let dir = tempfile::tempdir().unwrap();
    let out = paper_run("adaptive", 0, 0.0, true);
    write_record(dir.path(), "run", &out.record);
    report_common::write_trace(dir.path(), "run", &out.trace);
    std::fs::write(dir.path().join("sweep.json"), r#"{"strategies": ["nominal"]}"#).unwrap();
    std::fs::write(dir.path().join(".tmpQwErTy"), "{\"record_format\": 1, ").unwrap();
    let dest = dir.path().join("report");
    let o = report(&[dir.path().to_str().unwrap(), "--out", dest.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("paper v1, kinematic, mismatch_scale = 0.0"), "{stdout}");
    assert!(stdout.contains(&format!("  {}", dest.join("summary.json").display())), "{stdout}");
    // A report written into the records' folder is read as no record the next time.
    let again = report(&[dir.path().to_str().unwrap(), "--out", dest.to_str().unwrap()]);
    assert_eq!((again.status.code(), stderr(&again)), (Some(0), String::new()));
}

#[test]
fn a_record_after_a_byte_order_mark_counts_and_other_json_is_counted_in_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let out = paper_run("adaptive", 0, 0.0, false);
    let path = write_record(dir.path(), "bom", &out.record);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, format!("\u{feff}{text}")).unwrap();
    std::fs::write(dir.path().join("notes.json"), r#"{"hello": 1}"#).unwrap();
    std::fs::write(dir.path().join("more.json"), "[1, 2]").unwrap();
    let dest = dir.path().join("report");
    let o = report(&[dir.path().to_str().unwrap(), "--out", dest.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("adaptive     1 "), "{}", String::from_utf8_lossy(&o.stdout));
    assert_eq!(
        stderr(&o).trim(),
        format!(
            "warning: 2 JSON file(s) are not run records (no `record_format`) and were ignored, e.g. {}",
            dir.path().join("more.json").display()
        )
    );
}

#[test]
fn a_belief_run_that_is_not_a_record_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    write_record(dir.path(), "run", &paper_run("adaptive", 0, 0.0, false).record);
    let out = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.json");
    let o = report(&[dir.path().to_str().unwrap(), "--out", out.path().to_str().unwrap(), "--belief-run", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).starts_with(&format!("error: {}: ", missing.display())), "{}", stderr(&o));
}
