//! The SUMO bridge's error paths against real libsumo: each is a typed error naming the file
//! or the call, and the process can start SUMO again afterwards.

mod sumo_common;

use std::path::Path;

use lanegame::Error;
use lanegame::sim::sumo::{Pose, StartOptions, Sumo};
use sumo_common::{add_remote, at, net_file, start_bare, sumo_lock};

/// The call and message of an [`Error::Sumo`]; panics on any other error.
fn sumo_error(err: Error) -> (String, String) {
    match err {
        Error::Sumo { call, message } => (call, message),
        other => panic!("expected Error::Sumo, got {other:?}"),
    }
}

/// Starting `options` fails with an error whose call and message name `file`, and SUMO can be
/// started again afterwards.
#[track_caller]
fn assert_start_fails(options: StartOptions, file: &Path, message_part: &str) -> String {
    let (call, message) = sumo_error(Sumo::start(&options).unwrap_err());
    let name = file.display().to_string();
    assert!(call.starts_with("simulation.start(") && call.contains(&name), "call {call:?}");
    assert!(message.contains(message_part), "message {message:?} lacks {message_part:?}");
    assert!(!message.contains('\n'), "one line: {message:?}");
    start_bare("highway3").close().expect("SUMO starts again after a failed start");
    message
}

#[test]
fn missing_config_and_net_files_are_named() {
    let _guard = sumo_lock();
    let config = Path::new("/nonexistent/lanegame.sumocfg");
    assert_start_fails(StartOptions::config(config), config, "Could not access configuration");
    let net = Path::new("/nonexistent/lanegame.net.xml");
    assert_start_fails(StartOptions::net(net), net, "is not accessible");
}

#[test]
fn malformed_config_and_net_files_are_named_with_the_place_of_the_fault() {
    let _guard = sumo_lock();
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("broken.sumocfg");
    std::fs::write(&config, "<configuration>\n  <input>\n    <net-file value=\"x.net.xml\"/>\n  <broken").unwrap();
    let message = assert_start_fails(StartOptions::config(&config), &config, "Could not load configuration");
    assert!(message.contains("line/column"), "{message}");

    // A net cut off in the middle of an element.
    let text = std::fs::read_to_string(net_file("highway3", "highway3.net.xml")).unwrap();
    let net = dir.path().join("cut.net.xml");
    std::fs::write(&net, &text[..text.find("<lane id=\"e1_1\"").unwrap() + 30]).unwrap();
    let message = assert_start_fails(StartOptions::net(&net), &net, &net.display().to_string());
    assert!(message.contains("line/column"), "{message}");
}

#[test]
fn a_route_file_failing_after_the_net_loaded_leaves_libsumo_closed() {
    let _guard = sumo_lock();
    let dir = tempfile::tempdir().unwrap();
    let routes = dir.path().join("unknown_route.rou.xml");
    std::fs::write(&routes, r#"<routes><flow id="f" route="nowhere" begin="0" end="10" period="1"/></routes>"#).unwrap();
    let config = net_file("highway3", "bare.sumocfg");
    let options = StartOptions::config(&config).with_routes(&routes);
    assert_start_fails(options, &config, "The route 'nowhere' for flow 'f' is not known.");
}

#[test]
fn unknown_ids_name_the_call_and_the_simulation_goes_on() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    let (call, message) = sumo_error(sumo.vehicle("nobody").unwrap_err());
    assert_eq!(call, r#"vehicle.getPosition("nobody")"#);
    assert_eq!(message, "Vehicle 'nobody' is not known.");
    let (call, _) = sumo_error(sumo.move_to_xy("nobody", Pose { x_m: 1.0, y_m: 0.0, angle_deg: 90.0 }).unwrap_err());
    assert_eq!(call, r#"vehicle.moveToXY("nobody")"#);
    let (call, _) = sumo_error(sumo.set_speed("nobody", 3.0).unwrap_err());
    assert_eq!(call, r#"vehicle.setSpeed("nobody", 3)"#);
    let (call, message) = sumo_error(sumo.add_vehicle("v", "nowhere", "normal", at(0, 0.0, 0.0)).unwrap_err());
    assert!(call.starts_with(r#"vehicle.add("v", route "nowhere""#), "{call}");
    assert!(message.contains("nowhere"), "{message}");
    let (call, _) = sumo_error(sumo.add_vehicle("v", "main", "no_such_type", at(0, 0.0, 0.0)).unwrap_err());
    assert!(call.starts_with("vehicle.add("), "{call}");
    let (call, _) = sumo_error(sumo.lane_shape("e9_0").unwrap_err());
    assert_eq!(call, r#"lane.getShape("e9_0")"#);
    let (call, _) = sumo_error(sumo.subscribe_context("nobody", 50.0).unwrap_err());
    assert!(call.starts_with(r#"vehicle.subscribeContext("nobody""#), "{call}");
    // The simulation is still usable.
    add_remote(&mut sumo, "v", at(0, 10.0, 5.0));
    sumo.step().unwrap();
    assert_eq!(sumo.vehicle_ids().unwrap(), ["v"]);
    sumo.remove_vehicle("v").unwrap();
    assert!(sumo.vehicle_ids().unwrap().is_empty(), "removed at once");
    let (call, message) = sumo_error(sumo.remove_vehicle("v").unwrap_err());
    assert_eq!((call.as_str(), message.as_str()), (r#"vehicle.remove("v")"#, "Vehicle 'v' is not known."));
}

#[test]
fn bad_numbers_are_refused_before_reaching_sumo() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    add_remote(&mut sumo, "v", at(1, 10.0, 5.0));
    let refusals = [
        sumo.set_speed("v", f64::NAN).unwrap_err(),
        sumo.set_speed("v", -1.0).unwrap_err(),
        sumo.move_to_xy("v", Pose { x_m: f64::NAN, y_m: 0.0, angle_deg: 90.0 }).unwrap_err(),
        sumo.move_to_xy("v", Pose { x_m: 20.0, y_m: 0.0, angle_deg: f64::INFINITY }).unwrap_err(),
        sumo.add_vehicle("w", "main", "normal", at(0, -3.0, 0.0)).unwrap_err(),
        sumo.add_vehicle("w", "main", "normal", at(0, 3.0, f64::NAN)).unwrap_err(),
        sumo.change_lane("v", 2, -1.0).unwrap_err(),
        sumo.add_route("empty", &[]).unwrap_err(),
    ];
    for err in refusals {
        assert!(matches!(err, Error::Invalid { .. }), "{err:?}");
    }
    sumo.step().unwrap();
    let v = sumo.vehicle("v").unwrap();
    assert_eq!(v.speed_mps, 5.0, "the refused speeds did not reach SUMO");
    assert!(!sumo.vehicle_ids().unwrap().contains(&"w".to_string()));
}

#[test]
fn only_one_simulation_at_a_time_and_nothing_after_close() {
    let _guard = sumo_lock();
    let mut first = start_bare("highway3");
    let (call, message) = sumo_error(Sumo::start(&StartOptions::config(net_file("motorway3", "bare.sumocfg"))).unwrap_err());
    assert!(call.starts_with("simulation.start("), "{call}");
    assert!(message.contains("another SUMO simulation is open"), "{message}");
    first.step().expect("the open simulation is unaffected");
    assert!((first.time_s().unwrap() - 0.1).abs() < 1e-9);

    first.close().unwrap();
    assert!(!first.is_open());
    first.close().expect("closing twice is harmless");
    let (call, message) = sumo_error(first.step().unwrap_err());
    assert_eq!((call.as_str(), message.as_str()), ("simulation.step()", "the simulation is closed"));
    let (call, _) = sumo_error(first.vehicle("v").unwrap_err());
    assert_eq!(call, r#"vehicle.getPosition("v")"#);
    let (call, _) = sumo_error(first.collisions().unwrap_err());
    assert_eq!(call, "simulation.getCollisions()");
    let (call, _) = sumo_error(first.context("v").unwrap_err());
    assert_eq!(call, r#"vehicle.getContextSubscriptionResults("v")"#);

    let mut second = start_bare("motorway3");
    second.step().unwrap();
    assert!((second.time_s().unwrap() - 0.1).abs() < 1e-9, "a fresh simulation");
    drop(second);
    start_bare("curved3").step().expect("dropping closed the previous one");
}
