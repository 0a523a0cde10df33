//! The SUMO bridge against real libsumo and the bundled networks, with traffic: SUMO's
//! collision list, context subscriptions, the bundled flows, network queries, lane-change
//! requests, released speeds and turn signals (driving and placement are in `sumo_bridge.rs`).

mod sumo_common;

use std::collections::BTreeSet;

use lanegame::sim::sumo::{Pose, StartOptions, Sumo, VehicleReading};
use sumo_common::{add_remote, assert_close, at, lane_of, net_file, start_bare, sumo_lock};

#[test]
fn staged_overlaps_are_in_the_collision_list_and_near_misses_are_not() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    add_remote(&mut sumo, "lead", at(1, 300.0, 0.0));
    add_remote(&mut sumo, "follow", at(1, 200.0, 0.0));
    add_remote(&mut sumo, "side", at(2, 300.0, 0.0));
    let place = |sumo: &mut Sumo, id: &str, x_m: f64, y_m: f64| {
        sumo.move_to_xy(id, Pose { x_m, y_m, angle_deg: 90.0 }).unwrap();
        sumo.step().unwrap();
        sumo.collisions().unwrap()
    };
    // `lead`'s rear is at 295: 0.5 m behind it is within minGap but not contact.
    assert_eq!(place(&mut sumo, "follow", 294.5, 0.0), []);
    let contact = place(&mut sumo, "follow", 295.5, 0.0);
    assert_eq!(contact.len(), 1, "{contact:?}");
    let c = &contact[0];
    assert_eq!((c.collider.as_str(), c.victim.as_str()), ("follow", "lead"), "the follower is the collider");
    assert_eq!((c.collider_type.as_str(), c.victim_type.as_str()), ("normal", "normal"));
    assert_eq!((c.kind.as_str(), c.lane_id.as_str()), ("collision", "e0_1"));
    assert_close(c.pos_m, 295.5, 1e-9, "position of the collider");
    assert_eq!((c.collider_speed_mps, c.victim_speed_mps), (0.0, 0.0));
    sumo.step().unwrap();
    assert_eq!(sumo.collisions().unwrap(), contact, "still in contact: listed again");
    // Moved apart: SUMO checks collisions before the new pose is applied too, so the step
    // that ends a contact still lists it (at the old position); the next one does not.
    assert_eq!(place(&mut sumo, "follow", 280.0, 0.0), contact);
    sumo.step().unwrap();
    assert_eq!(sumo.collisions().unwrap(), []);

    // Side by side: 2 m wide cars 2.1 m apart do not touch, 1.9 m apart do.
    assert_eq!(place(&mut sumo, "side", 300.0, 2.1), []);
    let side = place(&mut sumo, "side", 300.0, 1.9);
    assert_eq!(side.len(), 1, "{side:?}");
    let pair: BTreeSet<&str> = [side[0].collider.as_str(), side[0].victim.as_str()].into();
    assert_eq!(pair, ["lead", "side"].into());
}

/// Why SUMO's judge misses contacts the bodies make (results/hard-traffic/judges.md): SUMO holds
/// a car placed by `moveToXY` on the lane its centre is in and checks collisions lane by lane,
/// so two bodies that overlap by 0.3 m across the line between lanes 1 and 2 are a collision
/// when both centres are in lane 1 and none when one centre is in lane 2.
#[test]
fn sumo_counts_an_overlap_across_a_lane_line_only_when_both_centres_share_a_lane() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    add_remote(&mut sumo, "lead", at(1, 300.0, 0.0));
    add_remote(&mut sumo, "side", at(2, 400.0, 0.0));
    let place = |sumo: &mut Sumo, lead_y: f64, side_y: f64| {
        sumo.move_to_xy("lead", Pose { x_m: 300.0, y_m: lead_y, angle_deg: 90.0 }).unwrap();
        sumo.move_to_xy("side", Pose { x_m: 300.0, y_m: side_y, angle_deg: 90.0 }).unwrap();
        sumo.step().unwrap();
        sumo.step().unwrap();
        let lanes = (lane_of(&sumo.vehicle("lead").unwrap()).index, lane_of(&sumo.vehicle("side").unwrap()).index);
        (lanes, sumo.collisions().unwrap().len())
    };
    // Lane 1's centre is at y = 0, the line to lane 2 at y = 2; the cars are 2 m wide.
    // Centres 1.7 m apart either way: 0.3 m of overlap across the road.
    assert_eq!(place(&mut sumo, 0.5, 2.2), ((1, 2), 0), "centres in lanes 1 and 2: not counted");
    assert_eq!(place(&mut sumo, 0.0, 1.7), ((1, 1), 1), "both centres in lane 1: counted");
    assert_eq!(place(&mut sumo, 0.5, 2.7), ((1, 2), 0), "apart");
}

#[test]
fn context_subscription_returns_exactly_the_vehicles_within_the_radius() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    // Distances from the ego's front bumper (500, 0) to each front bumper; lanes are 4 m apart.
    let layout = [
        ("ego", 1, 500.0),
        ("ahead_99_5", 1, 599.5),   // 99.5 m
        ("ahead_101_1", 2, 601.0),  // hypot(101, 4) = 101.08 m (its centre is within 100 m)
        ("behind_99", 1, 401.0),    // 99 m (its rear is 104 m away)
        ("behind_101_1", 0, 399.0), // 101.08 m
        ("behind_97_6", 2, 402.5),  // hypot(97.5, 4) = 97.58 m
    ];
    for (id, lane, pos) in layout {
        sumo.add_vehicle(id, "main", "normal", at(lane, pos, 0.0)).unwrap();
    }
    sumo.step().unwrap();
    for (id, _, _) in layout {
        sumo.set_speed_mode(id, 0).unwrap();
        sumo.set_speed(id, 0.0).unwrap();
    }
    sumo.subscribe_context("ego", 100.0).unwrap();
    let at_subscription = sumo.context("ego").unwrap();
    sumo.step().unwrap();
    let context = sumo.context("ego").unwrap();
    let ids: Vec<&str> = context.neighbours.iter().map(|n| n.id.as_str()).collect();
    assert_eq!(ids, ["ahead_99_5", "behind_97_6", "behind_99"]);
    assert_eq!(context.ego, Some(sumo.vehicle("ego").unwrap()), "the ego, kept apart");
    for neighbour in &context.neighbours {
        assert_eq!(neighbour, &sumo.vehicle(&neighbour.id).unwrap(), "same as reading it alone");
    }
    // Filled at subscription time; only the brake lights (bit 3) of the standing cars come on
    // in the step between.
    let lights_off = |c: &lanegame::sim::sumo::Context| {
        let off = |r: &VehicleReading| VehicleReading { signals: r.signals & !0b1000, ..r.clone() };
        (c.ego.as_ref().map(off), c.neighbours.iter().map(off).collect::<Vec<_>>())
    };
    assert_eq!(lights_off(&at_subscription), lights_off(&context), "filled at subscription time");

    sumo.move_to_xy("ahead_101_1", Pose { x_m: 590.0, y_m: 4.0, angle_deg: 90.0 }).unwrap();
    sumo.step().unwrap();
    let ids: Vec<String> = sumo.context("ego").unwrap().neighbours.into_iter().map(|n| n.id).collect();
    assert_eq!(ids, ["ahead_101_1", "ahead_99_5", "behind_97_6", "behind_99"], "refreshed by the step");

    for radius in [f64::NAN, 0.0, -5.0, f64::INFINITY] {
        let err = sumo.subscribe_context("ego", radius).unwrap_err();
        assert!(matches!(err, lanegame::Error::Invalid { .. }), "{err}");
        assert!(err.to_string().contains("radius"), "{err}");
    }
    assert_eq!(sumo.context("behind_99").unwrap(), Default::default(), "no subscription: empty");
}

#[test]
fn bundled_flows_insert_mixed_sumo_drivers_on_every_lane_without_collisions() {
    let _guard = sumo_lock();
    for net in ["highway3", "motorway3", "curved3"] {
        let mut sumo = Sumo::start(&StartOptions::config(net_file(net, "flow_1800.sumocfg")).with_seed(7)).unwrap();
        assert_eq!(sumo.step_length_s(), 0.1);
        let types = sumo.vehicle_type_ids().unwrap();
        for id in ["aggressive", "cautious", "normal", "mixed"] {
            assert!(types.contains(&id.to_string()), "{net}: no vehicle type {id}: {types:?}");
        }
        for id in ["aggressive", "cautious", "normal"] {
            assert_eq!(sumo.vehicle_type_length_m(id).unwrap(), 5.0);
            assert_eq!(sumo.vehicle_type_width_m(id).unwrap(), 2.0);
        }
        let (mut kinds, mut lanes, mut inserted) = (BTreeSet::new(), BTreeSet::new(), 0);
        while sumo.time_s().unwrap() < 40.0 {
            sumo.step().unwrap();
            for id in sumo.departed_ids().unwrap() {
                let reading = sumo.vehicle(&id).unwrap();
                kinds.insert(reading.type_id.clone());
                lanes.insert(lane_of(&reading).index);
                inserted += 1;
            }
            assert_eq!(sumo.collisions().unwrap(), [], "{net}");
        }
        // 3 lanes x 1800 vehicles per hour for 40 s is 60 on average.
        assert!((35..=90).contains(&inserted), "{net}: {inserted} inserted");
        assert_eq!(kinds, ["aggressive", "cautious"].map(String::from).into(), "{net}");
        assert_eq!(lanes, [0, 1, 2].into(), "{net}");
        sumo.close().unwrap();
    }
}

#[test]
fn network_queries_describe_the_loaded_net() {
    let _guard = sumo_lock();
    let sumo = start_bare("highway3");
    assert_eq!(sumo.edge_ids(false).unwrap(), ["e0", "e1", "e2"]);
    assert_eq!(sumo.edge_ids(true).unwrap(), [":n1_0", ":n2_0", "e0", "e1", "e2"]);
    let lanes = sumo.lane_ids(false).unwrap();
    assert_eq!(lanes.len(), 9);
    assert!(sumo.lane_ids(true).unwrap().contains(&":n1_0_2".to_string()));
    assert_eq!(sumo.lane_shape("e0_0").unwrap(), [(0.0, -4.0), (1000.0, -4.0)]);
    assert_eq!(sumo.lane_shape("e2_2").unwrap(), [(2000.0, 4.0), (3500.0, 4.0)]);
    assert_eq!(sumo.lane_length_m("e2_2").unwrap(), 1500.0);
    assert_eq!(sumo.lane_width_m("e1_1").unwrap(), 4.0);
    assert_close(sumo.lane_length_m(":n1_0_1").unwrap(), 0.1, 1e-9, "internal lane length");
    drop(sumo);

    let mut sumo = start_bare("motorway3");
    assert_eq!(sumo.lane_shape("e0_2").unwrap(), [(0.0, 3.5), (1500.0, 3.5)]);
    sumo.add_route("first_edge", &["e0"]).unwrap();
    assert_eq!(sumo.route_edges("first_edge").unwrap(), ["e0"]);
}

#[test]
fn a_net_started_with_route_and_additional_files_runs_the_flows() {
    let _guard = sumo_lock();
    let additional = [net_file(".", "vtypes.add.xml"), net_file("highway3", "route.add.xml")];
    let additional: Vec<String> = additional.iter().map(|p| p.display().to_string()).collect();
    let options = StartOptions::net(net_file("highway3", "highway3.net.xml"))
        .with_routes(net_file("highway3", "flow_1800.rou.xml"))
        .with_args(["--additional-files".to_string(), additional.join(",")])
        .with_seed(3);
    let mut sumo = Sumo::start(&options).unwrap();
    assert_eq!(sumo.step_length_s(), 1.0, "SUMO's default step without the config");
    let mut inserted = 0;
    for _ in 0..20 {
        sumo.step().unwrap();
        inserted += sumo.departed_ids().unwrap().len();
    }
    assert!(inserted >= 10, "{inserted} inserted in 20 s");
}

/// Step `sumo` for `seconds` and return `id`'s lane index and lateral offset.
fn lane_after(sumo: &mut Sumo, id: &str, seconds: f64) -> (usize, f64) {
    for _ in 0..(seconds / sumo.step_length_s()).round() as usize {
        sumo.step().unwrap();
    }
    let reading = sumo.vehicle(id).unwrap();
    (lane_of(&reading).index, lane_of(&reading).lateral_m)
}

#[test]
fn change_lane_in_the_sublane_model_crosses_then_centres_only_with_alignment_on() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    // SUMO's default lane-change mode (1621) centres the vehicle once the request expires.
    sumo.add_vehicle("default", "main", "normal", at(1, 100.0, 20.0)).unwrap();
    sumo.add_vehicle("mode0", "main", "normal", at(0, 100.0, 20.0)).unwrap();
    sumo.step().unwrap();
    sumo.set_lane_change_mode("mode0", 0).unwrap();
    sumo.change_lane("default", 2, 3.0).unwrap();
    sumo.change_lane("mode0", 1, 3.0).unwrap();
    let (lane, lateral) = lane_after(&mut sumo, "default", 8.0);
    assert_eq!(lane, 2);
    assert_close(lateral, 0.0, 0.05, "centred after the request");
    // With mode 0 it stays where the manoeuvre ended: its right side on the lane border.
    let (lane, lateral) = lane_after(&mut sumo, "mode0", 0.0);
    assert_eq!(lane, 1);
    assert_close(lateral, -1.0, 0.01, "not centred with lane-change mode 0");
}

#[test]
fn a_released_speed_goes_back_to_the_car_following_model() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    sumo.add_vehicle("v", "main", "cautious", at(1, 100.0, 10.0)).unwrap();
    sumo.step().unwrap();
    sumo.set_speed("v", 10.0).unwrap();
    assert_eq!(lane_after(&mut sumo, "v", 2.0).0, 1);
    assert_eq!(sumo.vehicle("v").unwrap().speed_mps, 10.0, "held");
    sumo.release_speed("v").unwrap();
    lane_after(&mut sumo, "v", 2.0);
    let speed = sumo.vehicle("v").unwrap().speed_mps;
    assert!(speed > 12.0, "accelerating towards its desired speed again: {speed}");
}

/// What `core.disturbance.driver_lateral = "signalled"` relies on (docs/choices.md): a SUMO
/// driver's blinker is on from the first few centimetres of a lane change until it is over the
/// line, and what it does unsignalled is to move towards the centre of the lane it is in.
#[test]
fn a_sumo_driver_signals_its_lane_change_and_the_context_reports_it() {
    let _guard = sumo_lock();
    let mut sumo = start_bare("highway3");
    sumo.add_vehicle("mover", "main", "normal", at(0, 100.0, 20.0)).unwrap();
    sumo.add_vehicle("watcher", "main", "normal", at(2, 150.0, 20.0)).unwrap();
    sumo.step().unwrap();
    sumo.subscribe_context("watcher", 200.0).unwrap();
    let seen = |sumo: &Sumo| {
        let context = sumo.context("watcher").unwrap();
        let mover = context.neighbours.into_iter().find(|n| n.id == "mover").expect("mover within range");
        assert_eq!(mover, sumo.vehicle("mover").unwrap(), "the context reads what the getters read");
        mover
    };
    sumo.step().unwrap();
    assert!(!seen(&sumo).turn_signal_on(), "no signal before the lane change");
    sumo.change_lane("mover", 1, 3.0).unwrap();
    let (mut previous, mut signalled, mut centring) = (seen(&sumo), 0, 0);
    for _ in 0..100 {
        sumo.step().unwrap();
        let now = seen(&sumo);
        let (dy, lat, lat_before) = (now.y_m - previous.y_m, lane_of(&now).lateral_m, lane_of(&previous).lateral_m);
        if dy.abs() > 0.005 {
            // Left (+y on this net) is bit 1, right bit 0.
            let want = if dy > 0.0 { 0b10 } else { 0b01 };
            if now.signals & want != 0 {
                signalled += 1;
            } else {
                let same_lane = lane_of(&now).index == lane_of(&previous).index;
                assert!(
                    lat.abs() <= 0.05 || (same_lane && lat.abs() < lat_before.abs()),
                    "unsignalled {dy:+.3} m to lateral {lat:.3} (from {lat_before:.3})"
                );
                centring += usize::from(lat.abs() > 0.05);
            }
        }
        previous = now;
    }
    assert!(signalled >= 20 && centring >= 3, "{signalled} signalled steps, {centring} centring");
    let end = seen(&sumo);
    assert_eq!(lane_of(&end).index, 1);
    assert!(!end.turn_signal_on(), "signal off once centred in the new lane: {:#b}", end.signals);
}
