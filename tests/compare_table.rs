//! `compare`'s table in the terminal fits 100 columns with the key columns; the full
//! tables stay in `tables.md` (and in `report`'s terminal output).

use std::path::PathBuf;
use std::process::Command;

fn lanegame(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lanegame")).args(args).output().expect("run lanegame")
}

#[test]
fn compare_prints_the_key_columns_within_100_columns_and_keeps_the_rest_in_tables_md() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let scenario = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper-mc.toml");
    let o = lanegame(&[
        "compare",
        "--scenario",
        scenario.to_str().unwrap(),
        "--backend",
        "kinematic",
        "--seeds",
        "3",
        "--jobs",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let table: Vec<&str> = stdout.lines().take_while(|l| !l.starts_with("wrote:")).collect();
    for line in &table {
        assert!(line.chars().count() <= 100, "{} columns: {line:?}", line.chars().count());
    }
    let header = table.iter().find(|l| l.trim_start().starts_with("strategy")).unwrap_or_else(|| panic!("no header in {stdout}"));
    for column in ["runs", "collision % [95% CI]", "lane change % [95% CI]", "LC m", "LC s", "gap m", "km/h"] {
        assert!(header.contains(column), "{header:?} lacks {column:?}");
    }
    for strategy in ["nominal", "adaptive", "robust"] {
        let row = table.iter().find(|l| l.trim_start().starts_with(strategy)).unwrap_or_else(|| panic!("no {strategy} row in {stdout}"));
        // Three runs, and rates with their intervals.
        assert!(row.split_whitespace().nth(1) == Some("3") && row.contains('[') && row.contains(']'), "{row:?}");
    }
    assert!(stdout.contains("all columns: ") && stdout.contains("tables.md"), "{stdout}");
    // The compact columns say which statistic they are (tables.md's mean speed is a mean).
    assert!(stdout.contains("km/h: medians over runs") && stdout.contains("tables.md: their mean"), "{stdout}");
    // The full tables: in tables.md, and in `report`'s terminal output, wider than 100.
    let md = std::fs::read_to_string(out.join("report/tables.md")).unwrap();
    assert!(md.contains("LC distance m: median [q1, q3]") && md.contains("latency ms: median / max p99"), "{md}");
    let full = lanegame(&["report", out.join("runs").to_str().unwrap(), "--out", dir.path().join("r").to_str().unwrap()]);
    let full = String::from_utf8_lossy(&full.stdout).into_owned();
    assert!(full.lines().any(|l| l.chars().count() > 100 && l.contains("latency ms")), "{full}");
}
