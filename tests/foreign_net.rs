//! A network the project did not make, with its own routes and demand: SUMO's "ramp" game
//! scenario, shipped with the pinned eclipse-sumo (`tools/game/ramp.sumocfg`: a two-lane
//! 120 km/h motorway with 3.2 m lanes, an off-ramp and an on-ramp, flows of its own
//! `passenger` cars and `truck`s). A `flow` scenario with `demand = "config"` runs it as it
//! is, adding only the ego (a car of the config's own `passenger` type).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// SUMO's game ramp config in the project environment.
fn game_ramp() -> PathBuf {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/lib");
    let python = std::fs::read_dir(&lib)
        .unwrap()
        .flatten()
        .find(|e| e.file_name().to_string_lossy().starts_with("python3"))
        .expect("a python3.x folder in .venv/lib");
    let config = python.path().join("site-packages/sumo/tools/game/ramp.sumocfg");
    assert!(config.is_file(), "{} (scripts/setup.sh installs eclipse-sumo)", config.display());
    config
}

fn lanegame(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lanegame")).args(args).output().expect("the binary runs")
}

/// The scenario docs/own-network.md shows for it.
fn scenario_text(config: &Path) -> String {
    let flow = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/flow.toml");
    format!(
        "base = {flow:?}\nversion = 1\nname = \"sumo-game-ramp\"\ntarget_lane = 1\nduration_s = 20.0\n\n[flow]\ndemand = \"config\"\ninsert_x_m = 500.0\ninsert_lane = 0\nsection_m = 1000.0\n\n[sumo]\nconfig = {config:?}\nroute = \"highway\"\nego_type = \"passenger\"\nextra_args = [\"--step-length\", \"0.1\", \"--lateral-resolution\", \"0.8\", \"--collision.action\", \"warn\", \"--collision.mingap-factor\", \"0\"]\n"
    )
}

#[test]
fn inspect_reads_the_foreign_net_with_its_ramps() {
    let out = lanegame(&["inspect", game_ramp().to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("route `highway`: 6 edges") && text.contains("2-3 lanes"), "{text}");
    // Lanes counted by where they lead: the off-ramp's and the on-ramp's routes run too.
    assert!(text.contains("the road is the 2 lanes of the last edge; elsewhere gneE2 lanes -1 to 1"), "{text}");
    assert!(text.contains("elsewhere gneE15 lane -1,"), "{text}");
    assert!(!text.contains("not runnable"), "{text}");
}

/// On every route of the net, its on-ramp's and off-ramp's included, the road frame puts
/// every lane of every edge within 5 cm of its frame lane's centre line.
#[test]
fn the_road_frame_matches_every_lane_of_every_route() {
    use lanegame::sim::sumo::{StartOptions, Sumo};
    use lanegame::sim::sumo_world::route_geometry;
    let mut sumo = Sumo::start(&StartOptions::config(game_ramp())).unwrap();
    for route in ["highway", "offramp", "onramp"] {
        let g = route_geometry(&sumo, route).unwrap();
        let mut points = 0;
        for ((edge, _), &offset) in g.edges.iter().zip(&g.lane_offsets) {
            for k in 0..sumo.lane_count(edge).unwrap() as i32 {
                for (x, y) in sumo.lane_shape(&format!("{edge}_{k}")).unwrap() {
                    let p = g.frame.to_frame(lanegame::geometry::Vec2::new(x, y)).unwrap();
                    let want = f64::from(k - offset) * g.road.lane_width;
                    assert!(
                        (p.d - want).abs() < 0.05,
                        "{route} {edge}_{k} at ({x:.1}, {y:.1}): {:.3} from lane 0's centre, expected {want}",
                        p.d
                    );
                    points += 1;
                }
            }
        }
        assert!(points >= 20, "{route}: {points}");
        if route == "highway" {
            // The exit lane before the off-ramp leads off the route: not part of the road;
            // the acceleration lane after the on-ramp is.
            let at = |edge: &str| g.road.lanes_at(g.edges.iter().find(|(e, _)| e == edge).unwrap().1 + 1.0);
            assert_eq!((at("gneE2"), at("offramp"), at("gneE7"), at("gneE11")), ((0, 1), (0, 1), (-1, 1), (0, 1)));
        }
    }
    sumo.close().unwrap();
}

#[test]
fn every_strategy_runs_on_the_foreign_net_with_its_own_demand() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("game-ramp.toml");
    std::fs::write(&file, scenario_text(&game_ramp())).unwrap();
    for strategy in ["nominal", "adaptive", "robust", "sumo"] {
        let record = dir.path().join(format!("{strategy}.json"));
        let out = lanegame(&[
            "run",
            "--scenario",
            file.to_str().unwrap(),
            "--strategy",
            strategy,
            "--seed",
            "1",
            "--quiet",
            "--record",
            record.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{strategy}: {err}");
        // The density the base scenario sets is not used, and the run says so.
        assert!(err.contains("flow.density_veh_h_lane is not used"), "{strategy}: {err}");
        let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
        assert_eq!(r["status"].as_str(), Some("completed"), "{strategy}: {}", r["status"]);
        // The ego is a `passenger` of the config, 5 m x 1.8 m, and the planner models that car.
        let vehicle = &r["config"]["vehicle"];
        assert_eq!((vehicle["length_m"].as_f64(), vehicle["width_m"].as_f64()), (Some(5.0), Some(1.8)), "{strategy}");
        // `flow.speeds = "limit"`: the run's own SUMO gave the route's limit (119.988 km/h,
        // 33.33 m/s) as the ego's top and reference speed.
        assert_eq!(
            (vehicle["v_max_kmh"].as_f64(), r["config"]["reward"]["v_ref_kmh"].as_f64()),
            (Some(119.988), Some(119.988)),
            "{strategy}"
        );
        if strategy == "sumo" {
            continue; // SUMO's own model drives the ego and keeps no beliefs
        }
        // The neighbours are the config's own drivers, not the generated flows' types.
        let beliefs = r["beliefs"].as_object().unwrap();
        assert!(!beliefs.is_empty(), "{strategy}: no neighbour seen");
        for (id, b) in beliefs {
            let kind = b["kind"].as_str().unwrap();
            assert!(["passenger", "truck"].contains(&kind), "{strategy}: {id} is a {kind}");
        }
    }
}

#[test]
fn the_modelled_size_is_kept_and_checked_when_the_scenario_asks() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("game-ramp-core.toml");
    let text = scenario_text(&game_ramp()).replace("ego_type = \"passenger\"\n", "ego_type = \"passenger\"\nego_size = \"core\"\n");
    std::fs::write(&file, text).unwrap();
    let out = lanegame(&["run", "--scenario", file.to_str().unwrap(), "--strategy", "adaptive", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("sumo.ego_type") && err.contains("`passenger` is 5 m x 1.8 m but the modelled car is 5 m x 2 m"), "{err}");
}

#[test]
fn the_config_types_get_the_ground_truth_the_scenario_maps_them_to() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("game-ramp-truth.toml");
    let mapped = "ego_type = \"passenger\"\ndriver_levels = { passenger = \"level1\", truck = \"level0\" }\n";
    std::fs::write(&file, scenario_text(&game_ramp()).replace("ego_type = \"passenger\"\n", mapped)).unwrap();
    let record = dir.path().join("adaptive.json");
    let out = lanegame(&[
        "run",
        "--scenario",
        file.to_str().unwrap(),
        "--strategy",
        "adaptive",
        "--seed",
        "1",
        "--quiet",
        "--record",
        record.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: lanegame::experiment::RunRecord = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    // Every updated neighbour is scored, trucks as level-0-like and cars as level-1-like.
    let updated: Vec<_> = r.beliefs.values().filter(|b| b.updates >= 1).collect();
    let trucks = updated.iter().filter(|b| b.kind == "truck").count();
    let scores = lanegame::report::neighbour_scores(&r);
    assert!(!updated.is_empty());
    assert_eq!(scores.len(), updated.len());
    assert_eq!(scores.iter().filter(|s| s.1).count(), trucks);
    // Without the mapping the same neighbours are seen but not scored.
    let unmapped = lanegame::experiment::RunRecord { driver_levels: Default::default(), ..r.clone() };
    assert!(lanegame::report::neighbour_scores(&unmapped).is_empty());
    // The report scores by the mapping and says so.
    let report = dir.path().join("report");
    let out = lanegame(&["report", record.to_str().unwrap(), "--out", report.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let tables = std::fs::read_to_string(report.join("tables.md")).unwrap();
    assert!(tables.contains("The scenarios' `sumo.driver_levels` come first: `passenger` negative, `truck` positive."), "{tables}");
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(report.join("summary.json")).unwrap()).unwrap();
    let c = &summary["classifiers"][0]["classifier"];
    assert_eq!((c["positives"].as_u64(), c["negatives"].as_u64()), (Some(trucks as u64), Some((updated.len() - trucks) as u64)));
    // Without the mapping the report says why nothing is scored, naming the types.
    let bare = dir.path().join("unmapped.json");
    std::fs::write(&bare, serde_json::to_string(&unmapped).unwrap()).unwrap();
    let out = lanegame(&["report", bare.to_str().unwrap(), "--out", dir.path().join("report2").to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(
        text.contains("note: no neighbour's type has a ground truth (types seen: passenger") && text.contains("sumo.driver_levels"),
        "{text}"
    );
    // A type the config does not have is refused in one line naming the field.
    std::fs::write(
        &file,
        scenario_text(&game_ramp())
            .replace("ego_type = \"passenger\"\n", "ego_type = \"passenger\"\ndriver_levels = { lorry = \"level0\" }\n"),
    )
    .unwrap();
    let out = lanegame(&["run", "--scenario", file.to_str().unwrap(), "--strategy", "adaptive", "--quiet"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("sumo.driver_levels.lorry") && err.contains("`lorry` is not a vehicle type of the loaded files"), "{err}");
}

/// `demand = "config"` takes the speeds from the route's limit: `--print-scenario` shows them
/// as the run uses them, and says so.
#[test]
fn print_scenario_shows_the_speeds_the_limit_gives() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ramp.toml");
    std::fs::write(&path, scenario_text(&game_ramp())).unwrap();
    let out = lanegame(&["run", "--scenario", path.to_str().unwrap(), "--print-scenario"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.starts_with("# flow.speeds = \"limit\": ") && text.contains("from the route's limit (120 km/h)"), "{text}");
    assert!(text.contains("v_max_kmh = 119.988") && text.contains("v_ref_kmh = 119.988"), "{text}");
    let kinematic = lanegame(&["run", "--scenario", path.to_str().unwrap(), "--print-scenario", "--backend", "kinematic"]);
    assert!(!String::from_utf8_lossy(&kinematic.stdout).contains("flow.speeds = \"limit\": "));
}

/// On SUMO's OpenStreetMap A10 net, whose edges' lengths do not add up to the geometric length
/// of their lanes, `inspect` gives a route the length that a scenario on it is checked against
/// (the road frame's), and says what the edges add up to.
#[test]
fn inspect_gives_a_route_the_length_the_scenario_check_uses() {
    let net = game_ramp().parent().unwrap().join("A10KW/osm.net.xml");
    let out = lanegame(&["inspect", net.to_str().unwrap(), "--limit", "1"]);
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let number_before = |text: &str, marker: &str| -> f64 {
        let head = &text[..text.find(marker).unwrap_or_else(|| panic!("`{marker}` in {text}"))];
        head.rsplit(' ').next().unwrap().parse().unwrap()
    };
    let inspected = number_before(&text, " m along the road frame (the edges' lengths add up to");
    let edges_sum = number_before(&text, " m), ");
    assert!((inspected - edges_sum).abs() >= 0.05, "{text}");
    // A scenario on that route, through a config of the net and the route inspect suggests.
    let route = text.lines().find_map(|l| l.trim().strip_prefix("route file: ")).unwrap();
    let route = &route[..route.find("/>").unwrap() + 2];
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("route.add.xml"), format!("<additional>{route}</additional>\n")).unwrap();
    let config = dir.path().join("a10.sumocfg");
    std::fs::write(
        &config,
        format!(
            "<configuration><input><net-file value={:?}/><additional-files value=\"route.add.xml\"/></input></configuration>\n",
            net.display().to_string()
        ),
    )
    .unwrap();
    let scenario = dir.path().join("a10.toml");
    let flow = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/flow.toml");
    std::fs::write(&scenario, format!("base = {flow:?}\ntarget_lane = 1\n[flow]\ndemand = \"config\"\ninsert_lane = 0\ninsert_x_m = 100.0\n[sumo]\nconfig = {:?}\nroute = \"main\"\nego_type = \"DEFAULT_VEHTYPE\"\n", config.display().to_string())).unwrap();
    let check = lanegame(&["inspect", "--scenario", scenario.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&check.stderr).to_string();
    assert_eq!(check.status.code(), Some(1), "{err}");
    let checked = number_before(&err, " m long from its start");
    assert!((checked - inspected).abs() < 0.05, "inspect: {inspected} m, the check: {checked} m ({err})");
}

/// Seed 8: a 12 m truck of the off-ramp (`offramp.18`) stands with its front 2.8 m onto the
/// ramp's lane, where that lane bends away from the main road, and its back on the lane before,
/// as the ego passes beside it. SUMO angles its body along the chord from back to front
/// (-11.5 degrees) and the two are apart; the ramp's heading at the front bumper (-29
/// degrees) would swing its back onto the ego's lane. The geometric judge takes the chord
/// through the lanes before, and counts no contact (SUMO counts none either).
#[test]
fn a_car_spanning_a_bend_into_the_next_lane_is_judged_along_its_chord() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("game-ramp.toml");
    std::fs::write(&file, scenario_text(&game_ramp()).replace("duration_s = 20.0", "duration_s = 125.0")).unwrap();
    let record = dir.path().join("sumo.json");
    let args = ["run", "--scenario", file.to_str().unwrap(), "--strategy", "sumo", "--seed", "8", "--quiet", "--trace"];
    let out = lanegame(&[&args[..], &["--record", record.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let trace = std::fs::read_to_string(record.with_extension("trace.jsonl")).unwrap();
    let beside = trace.lines().map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()).any(|row| {
        let (ex, ey) = (row["ego"]["x"].as_f64().unwrap(), row["ego"]["y"].as_f64().unwrap());
        row["neighbours"].as_array().unwrap().iter().any(|n| {
            let s = &n["state"];
            n["id"] == "offramp.18"
                && s["v"].as_f64().unwrap() < 0.1
                && s["psi"].as_f64().unwrap() < -0.15
                && (s["x"].as_f64().unwrap() - ex).abs() < 8.0
                && (s["y"].as_f64().unwrap() - ey).abs() < 6.0
        })
    });
    assert!(beside, "the truck no longer stands turned beside the ego: the case is gone");
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    let o = &r["outcome"];
    assert_eq!((o["collided"].as_bool(), o["collided_geometry"].as_bool()), (Some(false), Some(false)), "{}", o["collisions"]);
}
