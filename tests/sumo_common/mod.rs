//! Shared by the `tests/sumo_*.rs` integration tests: the bundled networks and a lock that
//! serialises tests in one binary (libsumo runs one simulation per process).

#![allow(dead_code)] // each test binary uses its own part of this

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use lanegame::sim::sumo::{Departure, StartOptions, Sumo, VehicleReading};

/// Hold this while a test uses SUMO. A test that failed while holding it poisons the mutex;
/// the next test goes on (libsumo was closed by the failed test's `Sumo` being dropped).
pub fn sumo_lock() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// `sumo_nets/<net>/<file>` in the repository.
pub fn net_file(net: &str, file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("sumo_nets").join(net).join(file)
}

/// Start `<net>/bare.sumocfg` (the net, the vehicle types and the route `main`; no traffic).
pub fn start_bare(net: &str) -> Sumo {
    Sumo::start(&StartOptions::config(net_file(net, "bare.sumocfg"))).expect("bare config starts")
}

/// A departure on `lane` at `pos_m` with `speed_mps`.
pub fn at(lane: usize, pos_m: f64, speed_mps: f64) -> Departure {
    Departure { lane, pos_m, speed_mps }
}

/// Add `id` of type `normal` on route `main`, step once so that it is inserted, and make it a
/// remote-controlled vehicle (no speed checks, no lane changes of its own).
pub fn add_remote(sumo: &mut Sumo, id: &str, departure: Departure) {
    sumo.add_vehicle(id, "main", "normal", departure).expect("add vehicle");
    sumo.step().expect("step");
    assert!(sumo.vehicle_ids().unwrap().contains(&id.to_string()), "{id} was not inserted");
    sumo.set_speed_mode(id, 0).unwrap();
    sumo.set_lane_change_mode(id, 0).unwrap();
    sumo.set_speed(id, departure.speed_mps).unwrap();
}

/// `a` and `b` agree to `tol`.
#[track_caller]
pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

/// The lane a reading is on; panics naming the vehicle when it is off the network.
pub fn lane_of(reading: &VehicleReading) -> &lanegame::sim::sumo::LanePlace {
    reading.lane.as_ref().unwrap_or_else(|| panic!("{} is off the network", reading.id))
}
