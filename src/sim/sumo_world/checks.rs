//! A scenario's setup checked against its network: every start, lane and section on the
//! route, the ego's and the ground truth's vehicle types, and the decision period.

use super::route::{RouteGeometry, route_geometry, route_profile};
use super::setup::SumoSetup;
use crate::model::VehicleDims;
use crate::sim::LaneStart;
use crate::sim::sumo::{StartOptions, Sumo};
use crate::sim::sumo_net::RouteProfile;
use crate::{Error, Result};

/// Check every start against the route: its lane exists, and the vehicle lies on the route
/// (rear bumper at or after its start, front bumper at or before its end); the same for the
/// target lane, a flow's insertion lane and point and its section. Errors name the scenario
/// field; the warnings returned say what may spoil the run without making it wrong: an ego
/// far slower than the lane speed limits, a paper start that reaches the route's end.
pub(super) fn check_starts(setup: &SumoSetup, geometry: &RouteGeometry, profile: &RouteProfile) -> Result<Vec<String>> {
    let (lanes, length) = (geometry.road.lanes, geometry.frame.length());
    let on_route = format!(
        "route `{}` ({lanes} lanes, {length:.1} m long from its start, scenario x = 0 at sumo.origin_m = {} m)",
        setup.route, setup.origin_m
    );
    let bad = |name: &str, reason: String| Error::config(&setup.scenario_file, name, reason);
    let lane_error = |name: &str, lane: u32| bad(name, format!("lane {lane} does not exist on {on_route}, expected 0 to {}", lanes - 1));
    if setup.ego_target_lane >= lanes {
        return Err(lane_error("target_lane", setup.ego_target_lane));
    }
    let half = 0.5 * setup.ego_dims.length;
    let (lo, hi) = (half - setup.origin_m, length - half - setup.origin_m);
    let check = |name: &str, start: &LaneStart| {
        if start.lane >= lanes {
            return Err(lane_error(&format!("{name}.lane"), start.lane));
        }
        if !(lo..=hi).contains(&start.x_m) {
            return Err(bad(&format!("{name}.x_m"), format!("{} m is off {on_route}, expected x in [{lo:.1}, {hi:.1}] m", start.x_m)));
        }
        Ok(())
    };
    if let Some(ego) = &setup.ego_start {
        check("ego", ego)?;
    }
    let humans =
        setup.level_k.iter().flat_map(|k| k.humans.iter().map(|(_, _, start)| start)).chain(setup.sumo_drivers.iter().map(|d| &d.start));
    for (i, start) in humans.enumerate() {
        check(&format!("humans[{i}]"), start)?;
    }
    let mut warnings = Vec::new();
    // The stretch of road the run is about, in frame distance from the route start.
    let span = match (&setup.flow, &setup.ego_start) {
        (Some(flow), _) => {
            let (lowest, highest) = geometry.road.lanes_at(flow.insert_x_m + setup.origin_m);
            if !(lowest..=highest).contains(&i64::from(flow.insert_lane)) {
                return Err(bad(
                    "flow.insert_lane",
                    format!(
                        "lane {} does not exist at flow.insert_x_m = {} m of {on_route}, expected {lowest} to {highest} there",
                        flow.insert_lane, flow.insert_x_m
                    ),
                ));
            }
            if !(lo..=hi).contains(&flow.insert_x_m) {
                return Err(bad("flow.insert_x_m", format!("{} m is off {on_route}, expected x in [{lo:.1}, {hi:.1}] m", flow.insert_x_m)));
            }
            let end = flow.insert_x_m + flow.section_m;
            if end > hi {
                return Err(bad(
                    "flow.section_m",
                    format!(
                        "{} m from flow.insert_x_m = {} m ends at x = {end} m, past the end of {on_route}; expected at most {:.1} m",
                        flow.section_m,
                        flow.insert_x_m,
                        hi - flow.insert_x_m
                    ),
                ));
            }
            (flow.insert_x_m + setup.origin_m, end + setup.origin_m)
        }
        (None, Some(ego)) => {
            let reach = ego.x_m + ego.speed_mps * setup.duration_s;
            if reach > hi {
                warnings.push(format!(
                    "ego.x_m: at its start speed of {:.0} km/h the ego reaches the end of {on_route} before duration_s = {} s is over (x = {reach:.0} m > {hi:.1} m); the run may end with EgoArrived",
                    ego.speed_mps * 3.6,
                    setup.duration_s
                ));
            }
            (ego.x_m + setup.origin_m, reach.min(hi) + setup.origin_m)
        }
        (None, None) => (0.0, length),
    };
    if let Some(limit) = profile.max_speed_between_mps(span.0, span.1) {
        if setup.ego_v_max_mps < 0.8 * limit {
            warnings.push(format!(
                "core.vehicle.v_max_kmh: the ego's top speed of {:.0} km/h is far below the lane speed limit of {:.0} km/h on route `{}` there; it will drive slower than the traffic (set core.vehicle.v_max_kmh and core.reward.v_ref_kmh near the limit)",
                setup.ego_v_max_mps * 3.6,
                limit * 3.6,
                setup.route
            ));
        }
    }
    Ok(warnings)
}

/// Check a scenario's setup against its network without running it: SUMO is started on
/// the config alone (no flow traffic), the route read and every start, lane and section
/// checked as [`SumoWorld::start`] does, and the ego's type and the decision period too.
/// Returns the warnings a run would give.
pub fn check_setup(setup: &SumoSetup) -> Result<Vec<String>> {
    if !setup.config.is_file() {
        return Err(Error::invalid("SUMO config", format!("{} does not exist", setup.config.display())));
    }
    let mut sumo = Sumo::start(&StartOptions::config(&setup.config).with_args(setup.extra_args.iter().cloned()))?;
    let setup = &SumoSetup { ego_dims: check_types(&sumo, setup)?, ..setup.clone() };
    let geometry = route_geometry(&sumo, &setup.route)?;
    let warnings = check_starts(setup, &geometry, &route_profile(&sumo, &setup.route)?)?;
    let step = sumo.step_length_s();
    if crate::sim::levelk::steps_per_decision(setup.decision_period_s, step).is_err() {
        let reason = format!("{} s is not a whole number of SUMO steps of {step} s", setup.decision_period_s);
        return Err(Error::config(&setup.scenario_file, "core.timing.decision_period_s", reason));
    }
    sumo.close()?;
    Ok(warnings)
}

/// The ego's size in the run: its SUMO type's (with the modelled axle distances) when
/// the setup says so, else the modelled car's, which the type must then have; an error
/// when the ego's type or a type with a ground truth is not a type of the loaded files.
pub(super) fn check_types(sumo: &Sumo, setup: &SumoSetup) -> Result<VehicleDims> {
    let (type_id, dims) = (&setup.ego_type, setup.ego_dims);
    let known = sumo.vehicle_type_ids()?;
    let unknown = |field: &str, t: &str| {
        Error::invalid(field, format!("`{t}` is not a vehicle type of the loaded files (known: {})", known.join(", ")))
    };
    if let Some(t) = setup.truth_types.iter().find(|t| !known.contains(t)) {
        return Err(unknown(&format!("sumo.driver_levels.{t}"), t));
    }
    if !known.contains(type_id) {
        return Err(unknown("sumo.ego_type", type_id));
    }
    let (l, w) = (sumo.vehicle_type_length_m(type_id)?, sumo.vehicle_type_width_m(type_id)?);
    if setup.ego_size_from_type {
        use crate::config::{VEHICLE_LENGTH_M as LEN, VEHICLE_WIDTH_M as WID};
        if !LEN.contains(&l) || !WID.contains(&w) {
            let (lo_l, hi_l, lo_w, hi_w) = (LEN.start(), LEN.end(), WID.start(), WID.end());
            let reason = format!(
                "`{type_id}` is {l} m x {w} m, expected a length in [{lo_l}, {hi_l}] m and a width in [{lo_w}, {hi_w}] m for the modelled car"
            );
            return Err(Error::invalid("sumo.ego_type", reason));
        }
        return Ok(VehicleDims { length: l, width: w, ..dims });
    }
    if (l - dims.length).abs() > 0.01 || (w - dims.width).abs() > 0.01 {
        return Err(Error::invalid(
            "sumo.ego_type",
            format!(
                "`{type_id}` is {l} m x {w} m but the modelled car is {} m x {} m (core.vehicle, with sumo.ego_size = \"core\")",
                dims.length, dims.width
            ),
        ));
    }
    Ok(dims)
}
