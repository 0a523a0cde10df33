//! The SUMO bridge against real libsumo and the bundled networks: where SUMO drives and what
//! it reads back, where `moveToXY` puts a vehicle (the rest is in `sumo_traffic.rs`).

mod sumo_common;

use std::collections::BTreeSet;

use lanegame::sim::sumo::{Pose, Sumo, VehicleReading};
use sumo_common::{add_remote, assert_close, at, lane_of, start_bare, sumo_lock};

/// Navigational angle (degrees, 0 = north, clockwise) of direction (dx, dy).
fn nav_deg(dx: f64, dy: f64) -> f64 {
    dx.atan2(dy).to_degrees().rem_euclid(360.0)
}

/// Angle difference in degrees, in [0, 180].
fn angle_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

/// Let SUMO drive one vehicle per lane from the start of `main` to its end without lane
/// changes, checking every step with `check(lane, reading)`; returns the edges seen.
fn drive_lanes(sumo: &mut Sumo, speed_mps: f64, mut check: impl FnMut(usize, &VehicleReading)) -> BTreeSet<String> {
    let ids = ["lane0", "lane1", "lane2"];
    for (lane, id) in ids.iter().enumerate() {
        sumo.add_vehicle(id, "main", "normal", at(lane, 10.0, speed_mps)).unwrap();
    }
    sumo.step().unwrap();
    let mut edges = BTreeSet::new();
    let mut arrived = BTreeSet::new();
    for (lane, id) in ids.iter().enumerate() {
        sumo.set_lane_change_mode(id, 0).unwrap();
        let first = sumo.vehicle(id).unwrap();
        assert_close(lane_of(&first).pos_m, 10.0, 1e-9, "departure position");
        assert_close(first.speed_mps, speed_mps, 1e-9, "departure speed");
        assert_eq!(lane_of(&first).lane_id, format!("e0_{lane}"));
    }
    for _ in 0..5000 {
        for (lane, id) in ids.iter().enumerate() {
            if arrived.contains(*id) {
                continue;
            }
            let reading = sumo.vehicle(id).unwrap();
            assert_eq!(lane_of(&reading).index, lane, "{id} changed lane");
            assert_close(lane_of(&reading).lateral_m, 0.0, 1e-9, "lateral offset");
            assert_eq!((reading.length_m, reading.width_m), (5.0, 2.0));
            assert_eq!(reading.type_id, "normal");
            check(lane, &reading);
            edges.insert(lane_of(&reading).road_id.clone());
        }
        sumo.step().unwrap();
        arrived.extend(sumo.arrived_ids().unwrap());
        if arrived.len() == ids.len() {
            return edges;
        }
    }
    panic!("not all vehicles arrived: {arrived:?}");
}

#[test]
fn straight_nets_keep_vehicles_on_the_lane_centres_across_edges() {
    let _guard = sumo_lock();
    for (net, width) in [("highway3", 4.0), ("motorway3", 3.5)] {
        let mut sumo = start_bare(net);
        let edges = sumo.edge_ids(false).unwrap();
        assert_eq!(sumo.route_edges("main").unwrap(), edges, "{net}: route main is every edge in order");
        assert!(edges.len() >= 2, "{net}: edges {edges:?}");
        let mut length = 0.0;
        for edge in &edges {
            assert_eq!(sumo.lane_count(edge).unwrap(), 3);
            for lane in 0..3 {
                assert_eq!(sumo.lane_width_m(&format!("{edge}_{lane}")).unwrap(), width);
            }
            length += sumo.lane_length_m(&format!("{edge}_1")).unwrap();
        }
        assert!(length >= 3000.0, "{net} is {length} m long");
        let seen = drive_lanes(&mut sumo, 20.0, |lane, reading| {
            let centre_y = (lane as f64 - 1.0) * width;
            assert_close(reading.y_m, centre_y, 1e-9, "y on a straight lane");
            assert_close(reading.angle_deg, 90.0, 1e-9, "heading along +x");
        });
        for edge in &edges {
            assert!(seen.contains(edge), "{net}: never seen on {edge}: {seen:?}");
        }
        sumo.close().unwrap();
    }
}

#[test]
fn curved_net_follows_both_arcs_with_navigational_angles() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("curved3");
    let edges = sumo.edge_ids(false).unwrap();
    assert_eq!(sumo.route_edges("main").unwrap(), edges);
    assert_eq!(edges, ["e0", "e1", "e2", "e3"]);
    // The left arc e1 turns about (1000, 400), the right arc e2 about (1692.820, 0); radius 400
    // at the centre line, lane 1; lane 2 (left) is inside on e1 and outside on e2.
    let (left_centre, right_centre) = ((1000.0, 400.0), (1692.820, 0.0));
    let mut on_arc = [0usize; 2];
    let seen = drive_lanes(&mut sumo, 20.0, |lane, reading| {
        let offset = (lane as f64 - 1.0) * 4.0;
        let place = lane_of(reading);
        if place.pos_m < reading.length_m + 0.5 {
            return; // the rear is still on the previous edge
        }
        let (centre, radius, clockwise) = match place.road_id.as_str() {
            "e1" => (left_centre, 400.0 - offset, false),
            "e2" => (right_centre, 400.0 + offset, true),
            "e0" | "e3" => {
                assert_close(reading.angle_deg, 90.0, 1e-6, "heading on the straights");
                return;
            }
            _ => return, // a junction's internal lane
        };
        on_arc[usize::from(clockwise)] += 1;
        let (dx, dy) = (reading.x_m - centre.0, reading.y_m - centre.1);
        assert_close(dx.hypot(dy), radius, 0.05, "distance from the arc centre");
        // SUMO's angle is the direction from the rear bumper to the front bumper: the chord,
        // which lags the tangent at the front by half the length over the radius (0.36 deg
        // here; the lane polylines with 1 degree segments add up to a quarter of a degree).
        let lag = (reading.length_m / 2.0 / radius).to_degrees();
        let chord = if clockwise { nav_deg(dy, -dx) - lag } else { nav_deg(-dy, dx) + lag };
        assert!(
            angle_diff(reading.angle_deg, chord) < 0.3,
            "{}: angle {} vs rear-to-front chord {chord}",
            place.road_id,
            reading.angle_deg
        );
    });
    assert!(on_arc.iter().all(|&n| n > 30), "steps on the arcs: {on_arc:?}");
    assert!(seen.is_superset(&edges.into_iter().collect()));
}

#[test]
fn move_to_xy_takes_effect_at_the_next_step_exactly_where_put() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    add_remote(&mut sumo, "ego", at(1, 100.0, 20.0));
    // Between lanes 1 and 2: the centre is 0.5 m into lane 2 (centre y = 4).
    sumo.move_to_xy("ego", Pose { x_m: 150.0, y_m: 2.5, angle_deg: 90.0 }).unwrap();
    let before = sumo.vehicle("ego").unwrap();
    assert_eq!((before.x_m, before.y_m), (100.0, 0.0), "moveToXY does not act before the step");
    sumo.step().unwrap();
    let after = sumo.vehicle("ego").unwrap();
    assert_eq!((after.x_m, after.y_m), (150.0, 2.5), "the step ends at the pose, not driven on by its speed");
    let lane = lane_of(&after);
    assert_eq!((lane.lane_id.as_str(), lane.index, lane.road_id.as_str()), ("e0_2", 2, "e0"));
    assert_close(lane.lateral_m, -1.5, 1e-9, "lateral offset from lane 2's centre");
    assert_close(lane.pos_m, 150.0, 1e-9, "lane position is the front bumper's");
    assert_eq!(after.speed_mps, 20.0, "the speed set with setSpeed");
    assert_eq!(after.angle_deg, 90.0);

    sumo.move_to_xy("ego", Pose { x_m: 160.0, y_m: 1.0, angle_deg: 85.0 }).unwrap();
    sumo.step().unwrap();
    let tilted = sumo.vehicle("ego").unwrap();
    assert_eq!((tilted.x_m, tilted.y_m, tilted.angle_deg), (160.0, 1.0, 85.0));
    assert_eq!(lane_of(&tilted).index, 1);
    assert_close(lane_of(&tilted).lateral_m, 1.0, 1e-9, "lateral offset in lane 1");

    // Across the boundary between edges e0 and e1 (at x = 1000).
    sumo.move_to_xy("ego", Pose { x_m: 1000.5, y_m: 0.0, angle_deg: 90.0 }).unwrap();
    sumo.step().unwrap();
    let next_edge = sumo.vehicle("ego").unwrap();
    assert_eq!(lane_of(&next_edge).lane_id, "e1_1");
    assert_close(lane_of(&next_edge).pos_m, 0.5, 1e-9, "lane position on the next edge");
    assert_eq!(sumo.route_edges("main").unwrap(), ["e0", "e1", "e2"]);

    // Without a new pose it drives on by itself at its set speed.
    sumo.step().unwrap();
    assert_close(sumo.vehicle("ego").unwrap().x_m, 1000.5 + 20.0 * 0.1, 1e-9, "x one step later");

    // Beside the road it maps to the outermost lane, beyond that lane's half width.
    sumo.move_to_xy("ego", Pose { x_m: 1100.0, y_m: -6.5, angle_deg: 90.0 }).unwrap();
    sumo.step().unwrap();
    let beside = sumo.vehicle("ego").unwrap();
    assert_eq!((lane_of(&beside).lane_id.as_str(), lane_of(&beside).lateral_m), ("e1_0", -2.5));

    // Past the end of the road it is off the network, not arrived.
    sumo.move_to_xy("ego", Pose { x_m: 3510.0, y_m: 0.0, angle_deg: 90.0 }).unwrap();
    sumo.step().unwrap();
    let beyond = sumo.vehicle("ego").unwrap();
    assert_eq!((beyond.x_m, beyond.lane.as_ref()), (3510.0, None));
    assert!(sumo.arrived_ids().unwrap().is_empty());
}

#[test]
fn move_to_xy_between_lanes_on_a_curve_maps_to_the_nearer_lane() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("curved3");
    add_remote(&mut sumo, "ego", at(1, 50.0, 15.0));
    // 30 degrees into the left arc, 2.5 m left of the centre line (towards the arc centre):
    // 1.5 m right of lane 2's centre line, heading 30 degrees left of east.
    let (theta, r) = (30f64.to_radians(), 400.0 - 2.5);
    let pose = Pose { x_m: 1000.0 + r * theta.sin(), y_m: 400.0 - r * theta.cos(), angle_deg: 60.0 };
    sumo.move_to_xy("ego", pose).unwrap();
    sumo.step().unwrap();
    let reading = sumo.vehicle("ego").unwrap();
    assert_eq!((reading.x_m, reading.y_m), (pose.x_m, pose.y_m));
    assert_close(reading.angle_deg, 60.0, 1e-9, "the angle given, not the lane's");
    let lane = lane_of(&reading);
    assert_eq!((lane.road_id.as_str(), lane.index), ("e1", 2));
    assert_close(lane.lateral_m, -1.5, 0.02, "lateral offset from lane 2's centre");
}

#[test]
fn a_waiting_vehicle_moved_by_move_to_xy_is_inserted_without_checks() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    add_remote(&mut sumo, "a", at(1, 500.0, 0.0));
    // Its rear would be 3 m inside `a`: SUMO refuses to insert it.
    sumo.add_vehicle("b", "main", "normal", at(1, 502.0, 0.0)).unwrap();
    sumo.step().unwrap();
    assert!(!sumo.vehicle_ids().unwrap().contains(&"b".to_string()));
    sumo.move_to_xy("b", Pose { x_m: 502.0, y_m: 0.0, angle_deg: 90.0 }).unwrap();
    sumo.step().unwrap();
    assert_eq!(sumo.departed_ids().unwrap(), ["b"]);
    assert_eq!(sumo.vehicle("b").unwrap().x_m, 502.0);
    let collisions = sumo.collisions().unwrap();
    assert_eq!(collisions.len(), 1, "{collisions:?}");
    assert_eq!((collisions[0].collider.as_str(), collisions[0].victim.as_str()), ("a", "b"));
}
