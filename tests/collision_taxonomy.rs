//! The collision taxonomy on staged real runs: the ego at maximum acceleration into
//! vehicle 3, 25 m ahead in its lane, is `ego_into_leader` before any lane change, for
//! the kinematic backend's geometric judge and for SUMO's; steered left into vehicle 4
//! alongside, a `side_contact` during the lateral move. libsumo runs one simulation per
//! process: the SUMO runs take a lock.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Mutex;

use lanegame::cosim::{CollisionKind, CollisionPhase, EgoCollision, EgoStrategy};
use lanegame::experiment::LoadedScenario;
use lanegame::experiment::run::{Backend, RunOutput, RunRequest, run, scenario_digest};
use lanegame::model::ActionKind;
use lanegame::sim::CollisionSource;

static SUMO: Mutex<()> = Mutex::new(());

fn staged(actions: Vec<ActionKind>, backend: Backend) -> RunOutput {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
    let scenario = LoadedScenario::load_with(&path, &[("kinematic_step_s".into(), "0.1".into())]).unwrap();
    let req = RunRequest {
        base_digest: scenario_digest(&scenario),
        scenario,
        parameters: BTreeMap::new(),
        strategy: EgoStrategy::Fixed(actions),
        seed: 0,
        backend,
        trace: false,
        sumo_outputs: None,
        gui: None,
    };
    let _g = (backend == Backend::Sumo).then(|| SUMO.lock().unwrap_or_else(|p| p.into_inner()));
    run(&req).unwrap()
}

fn by(out: &RunOutput, source: CollisionSource, other: &str) -> EgoCollision {
    let o = out.record.outcome.as_ref().unwrap();
    o.ego_collisions
        .iter()
        .find(|e| e.source == source && e.other == other)
        .unwrap_or_else(|| panic!("no {source:?} collision with {other}: {:?}", o.ego_collisions))
        .clone()
}

/// Both at 70 km/h, 20 m bumper to bumper: the ego gains speed and hits vehicle 3 from
/// behind a few seconds in, still on its lane's centre line, closing at a few m/s, the
/// gap shrinking and TTC falling over the seconds before.
fn check_rear_end(e: &EgoCollision) {
    assert_eq!((e.kind, e.phase), (CollisionKind::EgoIntoLeader, CollisionPhase::Before), "{e:?}");
    assert!(e.time_s > 2.0, "{e:?}");
    let closing = e.closing_speed_mps.unwrap();
    assert!(closing > 0.5 && closing < 10.0, "{e:?}");
    assert!(e.lateral_overlap_m.unwrap() > 1.9, "{e:?}");
    assert!(e.gap_m.unwrap() >= 0.0 && e.gap_m.unwrap() < closing * 0.1 + 1e-6, "{e:?}");
    assert_eq!(e.history.len(), 6, "{e:?}");
    assert!(e.history.windows(2).all(|w| w[1].gap_m < w[0].gap_m), "{e:?}");
    assert!(e.history.iter().all(|s| s.ttc_s.is_some_and(|t| t > 0.0)), "{e:?}");
    assert!(e.history[5].ttc_s < e.history[0].ttc_s, "{e:?}");
}

#[test]
fn ego_at_full_acceleration_into_vehicle_3_is_ego_into_leader_before() {
    let k = staged(vec![ActionKind::MaxAccelerate], Backend::Kinematic);
    let e = by(&k, CollisionSource::Geometry, "3");
    check_rear_end(&e);
    assert_eq!(e.sumo_collider, None);

    let s = staged(vec![ActionKind::MaxAccelerate], Backend::Sumo);
    let judge = by(&s, CollisionSource::Sumo, "3");
    check_rear_end(&judge);
    assert_eq!(judge.sumo_collider.as_deref(), Some("ego"), "SUMO names the ego the collider: {judge:?}");
    let geometry = by(&s, CollisionSource::Geometry, "3");
    check_rear_end(&geometry);
    // The kinematic backend at SUMO's step and SUMO itself see the same contact.
    assert!((judge.time_s - e.time_s).abs() < 0.25, "{judge:?} vs {e:?}");
}

#[test]
fn ego_steered_into_vehicle_4_alongside_is_side_contact_during() {
    let k = staged(vec![ActionKind::LeftAccelerate], Backend::Kinematic);
    let e = by(&k, CollisionSource::Geometry, "4");
    assert_eq!((e.kind, e.phase), (CollisionKind::SideContact, CollisionPhase::During), "{e:?}");
    assert!(e.lateral_closing_speed_mps.unwrap() > 0.0 && e.lateral_overlap_m.unwrap() < 0.3, "{e:?}");
    // The ego's own move: its speed across the road is the closing speed across.
    assert!((e.ego_lateral_speed_mps.unwrap() - e.lateral_closing_speed_mps.unwrap()).abs() < 0.5, "{e:?}");
    let s = staged(vec![ActionKind::LeftAccelerate], Backend::Sumo);
    for source in [CollisionSource::Sumo, CollisionSource::Geometry] {
        let e = by(&s, source, "4");
        assert_eq!((e.kind, e.phase), (CollisionKind::SideContact, CollisionPhase::During), "{e:?}");
    }
}
