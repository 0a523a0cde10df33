//! `lanegame doctor` and `lanegame simulate` as a user runs them: the built binary, from a
//! directory outside the repository, with no Python variables set.

mod sumo_common;

use std::path::Path;
use std::process::{Command, Output};

use sumo_common::net_file;

/// Run the binary with `args` in a fresh temporary directory, without the variables that could
/// make Python or the loader work by accident.
fn lanegame(args: &[&str], env: &[(&str, &str)]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    let mut command = Command::new(env!("CARGO_BIN_EXE_lanegame"));
    command.args(args).current_dir(dir.path());
    for var in ["PYTHONPATH", "PYTHONHOME", "LD_LIBRARY_PATH", "VIRTUAL_ENV", "LANEGAME_VENV", "SUMO_HOME"] {
        command.env_remove(var);
    }
    command.envs(env.iter().copied());
    command.output().expect("run lanegame")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The run failed with exit code 1 and exactly one line on stderr, `error: ...`, containing
/// every one of `parts`.
#[track_caller]
fn assert_one_line_error(output: &Output, parts: &[&str]) {
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr:?}");
    assert!(stderr.starts_with("error: "), "{stderr:?}");
    for part in parts {
        assert!(stderr.contains(part), "{stderr:?} lacks {part:?}");
    }
}

/// The number after `label` in `simulate`'s report.
fn count(stdout: &str, label: &str) -> usize {
    let line = stdout.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no {label:?} in {stdout}"));
    line[label.len()..].trim().parse().unwrap_or_else(|_| panic!("{line:?}"))
}

#[test]
fn doctor_finds_python_and_libsumo_from_anywhere() {
    let output = lanegame(&["doctor"], &[]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", text(&output.stderr));
    let venv_site = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/lib");
    for expected in [
        "sys.prefix:",
        "libpython:     /",
        "SUMO 1.28.0",
        "SUMO_HOME:",
        "build environment",
        &venv_site.display().to_string(),
        "everything lanegame needs is in place",
    ] {
        assert!(stdout.contains(expected), "doctor output lacks {expected:?}:\n{stdout}");
    }
}

#[test]
fn doctor_explains_a_wrong_lanegame_venv_and_fails() {
    let output = lanegame(&["doctor"], &[("LANEGAME_VENV", "/nonexistent/venv")]);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("problem: $LANEGAME_VENV /nonexistent/venv: no such directory"), "{stdout}");
    assert!(stdout.contains("scripts/setup.sh"), "{stdout}");
}

/// A virtual environment for the same Python as the project's, with an empty site-packages;
/// returns the directory and its site-packages.
fn fake_venv() -> (tempfile::TempDir, std::path::PathBuf) {
    let project_lib = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/lib");
    let python_dir = std::fs::read_dir(&project_lib)
        .unwrap()
        .map(|entry| entry.unwrap().file_name())
        .find(|name| name.to_string_lossy().starts_with("python"))
        .expect("the project environment has lib/pythonX.Y");
    let venv = tempfile::tempdir().unwrap();
    let site_packages = venv.path().join("lib").join(python_dir).join("site-packages");
    std::fs::create_dir_all(&site_packages).unwrap();
    (venv, site_packages)
}

#[test]
fn a_libsumo_that_cannot_be_imported_is_explained() {
    let (venv, site_packages) = fake_venv();
    std::fs::create_dir(site_packages.join("libsumo")).unwrap();
    std::fs::write(site_packages.join("libsumo/__init__.py"), "raise ImportError('broken on purpose')\n").unwrap();
    let env = [("VIRTUAL_ENV", venv.path().to_str().unwrap())];
    let output = lanegame(&["doctor"], &env);
    let stdout = text(&output.stdout);
    assert_eq!(output.status.code(), Some(1), "{stdout}");
    for expected in ["cannot import libsumo (broken on purpose)", "$VIRTUAL_ENV", "used", "scripts/setup.sh"] {
        assert!(stdout.contains(expected), "doctor output lacks {expected:?}:\n{stdout}");
    }
    let config = net_file("highway3", "bare.sumocfg");
    let output = lanegame(&["simulate", "--config", config.to_str().unwrap()], &env);
    assert_one_line_error(&output, &["cannot import libsumo", "scripts/setup.sh"]);
}

#[test]
fn a_virtual_env_without_libsumo_is_passed_over() {
    // A virtual environment for the same Python as the project's, but without libsumo.
    let (empty, _) = fake_venv();
    let output = lanegame(&["doctor"], &[("VIRTUAL_ENV", empty.path().to_str().unwrap())]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{stdout}");
    assert!(stdout.contains("site-packages has no libsumo"), "{stdout}");
    assert!(stdout.contains("build environment"), "{stdout}");
}

#[test]
fn simulate_reports_what_happened() {
    let config = net_file("highway3", "flow_1200.sumocfg");
    let output = lanegame(&["simulate", "--config", config.to_str().unwrap(), "--time", "60", "--seed", "4"], &[]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", text(&output.stderr));
    assert!(stdout.starts_with("simulated 60.0 s of"), "{stdout}");
    // 3 lanes x 1200 per hour for a minute is 60 on average; the first arrive after 140 s.
    let inserted = count(&stdout, "vehicles inserted:");
    assert!((35..=90).contains(&inserted), "{stdout}");
    assert_eq!(count(&stdout, "vehicles arrived:"), 0, "{stdout}");
    assert_eq!(count(&stdout, "vehicles still running:"), inserted, "{stdout}");
    assert_eq!(count(&stdout, "collisions:"), 0, "{stdout}");
    assert!(stdout.contains("wall time:"), "{stdout}");
}

#[test]
fn simulate_lists_collisions_with_who_and_when() {
    // `ahead` is inserted 2 m in front of `behind`, overlapping it by 3 m: its insertion
    // checks are off, so SUMO lets it in, and `behind` touches it until `ahead` drives away.
    let dir = tempfile::tempdir().unwrap();
    let routes = dir.path().join("crash.rou.xml");
    std::fs::write(
        &routes,
        r#"<routes>
    <vehicle id="behind" route="main" type="normal" depart="1" departLane="1" departPos="100" departSpeed="0"/>
    <vehicle id="ahead" route="main" type="cautious" depart="1" departLane="1" departPos="102" departSpeed="0"
             insertionChecks="none"/>
</routes>"#,
    )
    .unwrap();
    let config = net_file("highway3", "bare.sumocfg");
    let routes_arg = format!("--sumo-arg={}", routes.display());
    let args = ["simulate", "--config", config.to_str().unwrap(), "--time", "3", "--sumo-arg=--route-files", &routes_arg];
    let output = lanegame(&args, &[]);
    let stdout = text(&output.stdout);
    assert!(output.status.success(), "{stdout}{}", text(&output.stderr));
    assert_eq!(count(&stdout, "vehicles inserted:"), 2, "{stdout}");
    assert_eq!(count(&stdout, "collisions:"), 1, "{stdout}");
    let event = stdout.lines().find(|l| l.trim_start().starts_with("t = ")).unwrap_or_else(|| panic!("{stdout}"));
    let start_s: f64 = event.trim_start()[4..].split(' ').next().unwrap().parse().unwrap();
    assert!((1.0..=1.5).contains(&start_s), "{event}");
    assert!(event.contains("behind (normal") && event.contains("hit ahead (cautious"), "{event}");
    assert!(event.contains("on lane e0_1 at 100.0 m"), "{event}");
}

#[test]
fn simulate_refuses_bad_input_in_one_line() {
    let missing = "/nonexistent/x.sumocfg";
    assert_one_line_error(&lanegame(&["simulate", "--config", missing], &[]), &[missing, "Could not access"]);

    let dir = tempfile::tempdir().unwrap();
    let broken = dir.path().join("broken.sumocfg");
    std::fs::write(&broken, "<configuration><input>\n<net-file value=").unwrap();
    let broken = broken.to_str().unwrap();
    assert_one_line_error(&lanegame(&["simulate", "--config", broken], &[]), &[broken, "line/column"]);

    let config = net_file("highway3", "bare.sumocfg");
    let config = config.to_str().unwrap();
    for time in ["-1", "NaN", "inf", "1e308"] {
        let output = lanegame(&["simulate", "--config", config, "--time", time], &[]);
        assert_one_line_error(&output, &["--time", "expected seconds in [0, 604800]"]);
    }
    let output = lanegame(&["simulate", "--config", config, "--sumo-arg=--no-such-option"], &[]);
    assert_one_line_error(&output, &["no-such-option"]);
}
