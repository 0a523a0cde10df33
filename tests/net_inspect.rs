//! `lanegame inspect` on real SUMO networks (the bundled ones and a ramp fixture built with
//! netconvert), and a scenario checked against its network before a run: one-line errors
//! naming the field, warnings for an ego far slower than the lane speed limits.

mod sumo_common;

use std::path::PathBuf;
use std::process::{Command, Output};

use sumo_common::net_file;

fn lanegame(args: &[&str]) -> Output {
    let dir = tempfile::tempdir().unwrap();
    Command::new(env!("CARGO_BIN_EXE_lanegame")).args(args).current_dir(dir.path()).output().expect("run lanegame")
}

fn scenario(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios").join(name).display().to_string()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 1, exactly one line on stderr, `error: ...`, with every one of `parts`.
#[track_caller]
fn assert_one_line_error(o: &Output, parts: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err:?}");
    assert!(err.starts_with("error: "), "{err:?}");
    for p in parts {
        assert!(err.contains(p), "{err:?} lacks {p:?}");
    }
}

#[test]
fn inspect_a_bare_net_lists_its_through_route_with_lanes_widths_lengths_and_limits() {
    let net = net_file("motorway3", "motorway3.net.xml");
    let o = lanegame(&["inspect", net.to_str().unwrap()]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.contains("2 edges (6 lanes), 0 route(s) loaded"), "{out}");
    assert!(out.contains("through route 1: 2 edges, 4000.0 m, 3 lanes, speed limit 120 km/h"), "{out}");
    let row = |edge: &str| {
        out.lines()
            .find(|l| l.trim_start().starts_with(&format!("{edge} ")))
            .unwrap_or_else(|| panic!("no row {edge}: {out}"))
            .split_whitespace()
            .skip(1)
            .collect::<Vec<_>>()
            .join(" ")
    };
    assert_eq!(row("e0"), "0.0 1500.0 3 3.50 120");
    assert_eq!(row("e1"), "1500.0 2500.0 3 3.50 120");
    assert!(out.contains(r#"<route id="main" edges="e0 e1"/>"#), "{out}");
    assert!(out.contains("lanes 0 to 2 (0 the rightmost through lane)"), "{out}");
    assert!(out.contains("a 5 m car's centre in [2.5, 3997.5] m of route distance"), "{out}");
    assert!(out.contains("v_max_kmh = 120"), "{out}");
}

#[test]
fn inspect_a_config_profiles_its_loaded_route_along_the_curve() {
    let cfg = net_file("motorway160", "bare.sumocfg");
    let out = stdout(&lanegame(&["inspect", cfg.to_str().unwrap()]));
    assert!(out.contains("1 route(s) loaded"), "{out}");
    assert!(out.contains("route `main`: 2 edges, 4000.0 m, 3 lanes, speed limit 160 km/h"), "{out}");
    assert!(out.contains(r#"[sumo] config = this .sumocfg, route = "main""#), "{out}");
    // curved3: lane 0's geometric length on the arcs, junctions counted as the frame does.
    let cfg = net_file("curved3", "bare.sumocfg");
    let out = stdout(&lanegame(&["inspect", cfg.to_str().unwrap()]));
    assert!(out.contains("route `main`: 4 edges, 3237.7 m, 3 lanes, speed limit 90 km/h"), "{out}");
}

#[test]
fn inspect_counts_lanes_by_where_they_lead_along_both_ramp_routes() {
    let net = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/ramp/ramp.net.xml");
    let out = stdout(&lanegame(&["inspect", net.to_str().unwrap()]));
    assert!(out.contains("through route 1: 3 edges, 2000.3 m, 3-4 lanes"), "{out}");
    // The road frame's length, which a scenario is checked against, and what the edges add up to.
    assert!(
        out.contains("through route 2: 3 edges, 1404.7 m along the road frame (the edges' lengths add up to 1404.1 m), 1-4 lanes, speed limit 80-120 km/h"),
        "{out}"
    );
    // Counted by where they lead, both routes have the three lanes of their last edge; B's
    // extra (acceleration) lane is lane -1, and the ramp, which leads into it, lane -1 too.
    assert!(out.contains("the road is the 3 lanes of the last edge; elsewhere B lanes -1 to 2 (lane -1"), "{out}");
    assert!(out.contains("the road is the 3 lanes of the last edge; elsewhere ramp lane -1, B lanes -1 to 2 (lane -1"), "{out}");
    assert!(!out.contains("not runnable"), "{out}");
}

#[test]
fn inspect_refuses_what_is_not_a_net_or_config_in_one_line() {
    assert_one_line_error(&lanegame(&["inspect", "README.md"]), &["README.md", "expected a file named *.net.xml or *.sumocfg"]);
    assert_one_line_error(&lanegame(&["inspect", "missing.net.xml"]), &["missing.net.xml: no such file"]);
}

#[test]
fn a_scenario_is_checked_against_its_net_with_the_field_named() {
    let flow = scenario("flow.toml");
    let ok = lanegame(&["inspect", "--scenario", &flow]);
    assert_eq!(ok.status.code(), Some(0), "{}", stderr(&ok));
    assert!(stdout(&ok).contains("fits route `main`") && stderr(&ok).is_empty(), "{}{}", stdout(&ok), stderr(&ok));
    // The section runs past the end of the 4000 m route.
    let o = lanegame(&["inspect", "--scenario", &flow, "--set", "flow.insert_x_m=3500"]);
    assert_one_line_error(&o, &["field `flow.section_m`", "ends at x = 4500 m, past the end of route `main`", "expected at most 497.5 m"]);
    // The insertion point before the route's start.
    let o = lanegame(&["inspect", "--scenario", &flow, "--set", "flow.insert_x_m=1"]);
    assert_one_line_error(&o, &["field `flow.insert_x_m`", "1 m is off route `main`", "expected x in [2.5, 3997.5] m"]);
    // Lanes that do not exist.
    let paper = scenario("paper-sumo.toml");
    assert_one_line_error(
        &lanegame(&["inspect", "--scenario", &paper, "--set", "ego.lane=3"]),
        &["field `ego.lane`", "lane 3 does not exist on route `main` (3 lanes", "expected 0 to 2"],
    );
    assert_one_line_error(
        &lanegame(&["inspect", "--scenario", &paper, "--set", "target_lane=4"]),
        &["field `target_lane`", "lane 4 does not exist"],
    );
    // From the on-ramp: the ramp has lane -1 only, and the flows need a route that exists.
    let onramp = scenario("flow-onramp.toml");
    let ok = lanegame(&["inspect", "--scenario", &onramp]);
    assert!(stdout(&ok).contains("fits route `ramp`") && stderr(&ok).is_empty(), "{}{}", stdout(&ok), stderr(&ok));
    let o = lanegame(&["inspect", "--scenario", &onramp, "--set", "flow.insert_lane=1"]);
    assert_one_line_error(
        &o,
        &["field `flow.insert_lane`", "lane 1 does not exist at flow.insert_x_m = 250 m of route `ramp`", "expected -1 to -1 there"],
    );
    let dir = tempfile::tempdir().unwrap();
    let o = lanegame(&["run", "--scenario", &onramp, "--set", "flow.traffic_route=nope", "--out", dir.path().to_str().unwrap()]);
    assert_one_line_error(&o, &["flow.traffic_route", "`nope` is not a route of the loaded SUMO files"]);
}

#[test]
fn the_check_warns_of_an_ego_far_below_the_speed_limit_and_of_a_run_past_the_route_end() {
    let flow = scenario("flow.toml");
    let o = lanegame(&["inspect", "--scenario", &flow, "--set", "core.vehicle.v_max_kmh=90"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(
            "warning: core.vehicle.v_max_kmh: the ego's top speed of 90 km/h is far below the lane speed limit of 120 km/h on route `main`"
        ),
        "{err}"
    );
    // 100 km/h is within 80 % of 120 km/h: no warning.
    assert!(stderr(&lanegame(&["inspect", "--scenario", &flow, "--set", "core.vehicle.v_max_kmh=100"])).is_empty());
    // paper-sumo at 70 km/h for 300 s on a 3500 m route.
    let paper = scenario("paper-sumo.toml");
    let err = stderr(&lanegame(&["inspect", "--scenario", &paper, "--set", "duration_s=300"]));
    assert!(
        err.contains("warning: ego.x_m: at its start speed of 70 km/h the ego reaches the end of route `main`")
            && err.contains("the run may end with EgoArrived"),
        "{err}"
    );
}

#[test]
fn a_run_stops_before_the_warm_up_on_a_section_past_the_route_end_and_warns_on_a_slow_ego() {
    let flow = scenario("flow.toml");
    let out = tempfile::tempdir().unwrap();
    let started = std::time::Instant::now();
    let o = lanegame(&["run", "--scenario", &flow, "--set", "flow.insert_x_m=3500", "--out", out.path().to_str().unwrap()]);
    assert_one_line_error(&o, &["field `flow.section_m`", "past the end of route `main`"]);
    // Refused before the 120 s warm-up (which takes several seconds of wall time).
    assert!(started.elapsed().as_secs_f64() < 5.0, "{:?}", started.elapsed());
    let o = lanegame(&[
        "run",
        "--scenario",
        &flow,
        "--set",
        "core.vehicle.v_max_kmh=90",
        "--set",
        "flow.warmup_s=5",
        "--set",
        "duration_s=2",
        "--out",
        out.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).starts_with("warning: core.vehicle.v_max_kmh: the ego's top speed of 90 km/h"), "{}", stderr(&o));
}

/// A network the project did not make: SUMO's `netgenerate` grid (2 lanes of 3.2 m, 50 km/h,
/// turns at every junction). `inspect` lists its through routes and says of each whether a
/// run could use it: a turn whose lanes do not go on lane for lane is refused with the lanes.
#[test]
fn inspect_describes_a_netgenerate_grid() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("grid.net.xml");
    let netgenerate = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/netgenerate");
    let made = Command::new(netgenerate)
        .args([
            "--grid",
            "--grid.number",
            "3",
            "--grid.length",
            "200",
            "--default.lanenumber",
            "2",
            "--default.lanewidth",
            "3.2",
            "--no-turnarounds",
            "true",
            "-o",
        ])
        .arg(&net)
        .output()
        .expect("run netgenerate");
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    let o = lanegame(&["inspect", net.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("24 edges (48 lanes), 0 route(s) loaded"), "{out}");
    let routes = out.lines().filter(|l| l.starts_with("through route ")).count();
    assert!((1..=12).contains(&routes), "{routes} routes: {out}");
    assert!(out.contains("2 lanes, speed limit 50 km/h"), "{out}");
    assert!(out.lines().any(|l| l.split_whitespace().nth(4) == Some("3.20")), "{out}");
    assert!(out.contains("not runnable: invalid route through route") && out.contains("does not lead to"), "{out}");
    // Every route is counted, the longest first; --all shows them all, filters narrow them.
    let total: usize = out
        .lines()
        .find_map(|l| l.strip_prefix("showing 12 of ").and_then(|r| r.split_whitespace().next()).and_then(|n| n.parse().ok()))
        .unwrap_or_else(|| panic!("no `showing 12 of N`: {out}"));
    assert!(total > 12, "{out}");
    let lengths: Vec<f64> = out
        .lines()
        .filter(|l| l.starts_with("through route "))
        .filter_map(|l| l.split(", ").nth(1).and_then(|m| m.trim_end_matches(" m").parse().ok()))
        .collect();
    assert!(lengths.windows(2).all(|w| w[0] >= w[1]), "not longest first: {lengths:?}");
    let all = stdout(&lanegame(&["inspect", net.to_str().unwrap(), "--all"]));
    assert_eq!(all.lines().filter(|l| l.starts_with("through route ")).count(), total, "{all}");
    let longest = format!("{}", lengths[0]);
    let long = stdout(&lanegame(&["inspect", net.to_str().unwrap(), "--all", "--min-length-m", &longest]));
    let kept = long.lines().filter(|l| l.starts_with("through route ")).count();
    assert!(long.contains(&format!("showing {kept} of {total} routes, {kept} pass the filters")), "{long}");
    assert!((1..total).contains(&kept), "{long}");
    let none = stdout(&lanegame(&["inspect", net.to_str().unwrap(), "--min-lanes", "3"]));
    assert!(none.contains(&format!("showing 0 of {total} routes, 0 pass the filters")), "{none}");
}

#[test]
fn inspecting_a_config_writes_nothing_and_prints_only_the_description() {
    let dir = tempfile::tempdir().unwrap();
    let net = net_file("motorway3", "motorway3.net.xml");
    let routes = net_file("motorway3", "route.add.xml");
    let flows = net_file("motorway3", "flow_800.rou.xml");
    let vtypes = net_file("", "vtypes.add.xml");
    let cfg = dir.path().join("busy.sumocfg");
    std::fs::write(
        &cfg,
        format!(
            "<configuration>\n<input>\n<net-file value=\"{}\"/>\n<additional-files value=\"{},{}\"/>\n<route-files value=\"{}\"/>\n</input>\n\
             <output>\n<netstate-dump value=\"netstate.xml\"/>\n<tripinfo-output value=\"trips.xml\"/>\n</output>\n\
             <report>\n<verbose value=\"true\"/>\n<log value=\"sumo.log\"/>\n</report>\n</configuration>\n",
            net.display(),
            vtypes.display(),
            routes.display(),
            flows.display()
        ),
    )
    .unwrap();
    let o = lanegame(&["inspect", cfg.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.starts_with(&format!("{}: 2 edges (6 lanes), 1 route(s) loaded", cfg.display())), "{out}");
    assert!(out.contains("route `main`: 2 edges, 4000.0 m, 3 lanes"), "{out}");
    assert!(!out.contains("Loading") && stderr(&o).is_empty(), "SUMO's log leaked: {out} {}", stderr(&o));
    let written: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(written, [std::ffi::OsString::from("busy.sumocfg")], "inspect wrote beside the config");
}

/// `inspect` names the edges that cross a route without a junction: on `crossing3` the bridge
/// `b` over the motorway, and from the bridge both carriageways under it; the opposite
/// carriageway, alongside but never across, is not named.
#[test]
fn inspect_names_the_edges_that_cross_a_route_without_a_junction() {
    let cfg = net_file("crossing3", "bare.sumocfg");
    let out = stdout(&lanegame(&["inspect", cfg.to_str().unwrap()]));
    let crossing = |route: &str| {
        let block = &out[out.find(&format!("route `{route}`:")).unwrap_or_else(|| panic!("{out}"))..];
        let block = &block[..block[1..].find("\nroute `").map_or(block.len(), |i| i + 1)];
        block.lines().find(|l| l.contains("crossed without a junction")).map(str::trim).map(str::to_string)
    };
    let main = crossing("main").unwrap_or_else(|| panic!("{out}"));
    assert!(main.ends_with("by 1 edge(s), whose vehicles are not neighbours: b at 1998 m"), "{main}");
    let bridge = crossing("bridge").unwrap_or_else(|| panic!("{out}"));
    assert!(bridge.contains("by 2 edge(s)") && bridge.contains("e1 at ") && bridge.contains("w1 at "), "{bridge}");
    assert!(!main.contains("w0") && !main.contains("w1"), "{main}");
}
