//! `lanegame run --gui`: the same loop through TraCI in a real `sumo-gui`, under a virtual
//! display (Debian's `xvfb`, which `scripts/setup.sh` installs where it can): the view shows
//! the neighbours coloured by the ego's P0 of them and the ego's plan, and the run is the
//! one libsumo gives.

use std::path::Path;
use std::process::{Command, Output};

use lanegame::model::ActionKind;
use lanegame::sim::view::{Colour, PLAN_COLOUR, action_colour, p0_colour};

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name).display().to_string()
}

fn lanegame(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lanegame"));
    c.args(args);
    c
}

fn under_xvfb(args: &[&str]) -> Output {
    let found = Command::new("xvfb-run").arg("--help").output().is_ok();
    assert!(found, "xvfb-run is missing: install Debian's xvfb (scripts/setup.sh does, as root)");
    Command::new("xvfb-run").arg("-a").arg(env!("CARGO_BIN_EXE_lanegame")).args(args).output().expect("xvfb-run runs")
}

/// How many pixels of the image are near `colour` (each channel within 40).
fn pixels_near(png_file: &Path, colour: Colour) -> usize {
    let colour = [colour.0, colour.1, colour.2];
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png_file).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "{:?}", info.color_type);
    buf[..info.buffer_size()].chunks(channels).filter(|p| p[..3].iter().zip(colour).all(|(a, b)| a.abs_diff(b) <= 40)).count()
}

/// An image's width and height.
fn png_size(png_file: &Path) -> (u32, u32) {
    let reader = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png_file).unwrap())).read_info().unwrap();
    (reader.info().width, reader.info().height)
}

#[test]
fn the_live_view_shows_the_beliefs_and_the_plan_and_runs_as_libsumo_does() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("view.png");
    let (gui_record, plain_record) = (dir.path().join("gui.json"), dir.path().join("plain.json"));
    let flow = scenario("flow.toml");
    let common = ["run", "--scenario", &flow, "--set", "duration_s=10", "--quiet", "--record"];
    let gui = under_xvfb(&[&common[..], &[gui_record.to_str().unwrap(), "--gui", "--gui-screenshot", shot.to_str().unwrap()]].concat());
    assert!(gui.status.success(), "{}", String::from_utf8_lossy(&gui.stderr));
    let plain = lanegame(&[&common[..], &[plain_record.to_str().unwrap()]].concat()).output().unwrap();
    assert!(plain.status.success(), "{}", String::from_utf8_lossy(&plain.stderr));
    // A neighbour the ego is still unsure of (P0 = 0.5, purple: no SUMO type has that
    // colour), the ego in one of its action colours, and the plan line.
    let ego: usize =
        [ActionKind::Maintain, ActionKind::Accelerate, ActionKind::Decelerate].iter().map(|&a| pixels_near(&shot, action_colour(a))).sum();
    for (name, n) in [("P0 = 0.5", pixels_near(&shot, p0_colour(0.5))), ("ego", ego), ("plan", pixels_near(&shot, PLAN_COLOUR))] {
        assert!(n >= 10, "{n} {name} pixels in {}", shot.display());
    }
    // The view has the default window's size (1280 x 720, less sumo-gui's bars), whatever the
    // virtual screen, and is zoomed on the ego: 200 m across, the ego some 30 pixels long
    // (at sumo-gui's own zoom, a 590 x 156 view, it was about 10).
    let (width, height) = png_size(&shot);
    assert!(width >= 1200 && height >= 450, "a {width} x {height} view");
    assert!(ego >= 80, "{ego} ego pixels in {}", shot.display());
    // TraCI and libsumo run the same simulation: the records agree but for the clock.
    let read = |p: &Path| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    let (g, p) = (read(&gui_record), read(&plain_record));
    for field in ["outcome", "measures", "actions", "beliefs"] {
        assert_eq!(g[field], p[field], "{field}");
    }
}

#[test]
fn without_a_display_or_without_sumo_the_gui_is_refused_in_one_line() {
    let flow = scenario("flow.toml");
    let no_display = lanegame(&["run", "--scenario", &flow, "--gui"]).env_remove("DISPLAY").output().unwrap();
    let err = String::from_utf8_lossy(&no_display.stderr);
    assert!(!no_display.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with("error: sumo-gui needs a display and DISPLAY is not set") && err.contains("xvfb-run"), "{err}");
    // A display nothing serves is named at once (sumo-gui would wait, TraCI retry for a minute).
    assert!(!Path::new("/tmp/.X11-unix/X71").exists(), "a test display :71 is served here");
    let started = std::time::Instant::now();
    let unserved = lanegame(&["run", "--scenario", &flow, "--gui"]).env("DISPLAY", ":71").output().unwrap();
    let err = String::from_utf8_lossy(&unserved.stderr);
    assert!(!unserved.status.success());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("DISPLAY=:71 is not served (/tmp/.X11-unix/X71: ") && err.contains("xvfb-run -a"), "{err}");
    assert!(started.elapsed().as_secs() < 20, "took {:?}", started.elapsed());
    let kinematic = lanegame(&["run", "--backend", "kinematic", "--gui"]).output().unwrap();
    let err = String::from_utf8_lossy(&kinematic.stderr);
    assert!(!kinematic.status.success());
    assert_eq!(err.trim(), "error: --gui needs the SUMO backend (`--backend sumo`), not kinematic");
}
