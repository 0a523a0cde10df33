//! Benchmarks of the decision core: one overlap test, one level-0 policy, one full
//! ego decision at several neighbour counts and horizons (the paper's form on its road,
//! and the motorway mode of the flow scenarios), and one whole control step of the
//! paper's four-vehicle scenario (every vehicle decides).
//!
//! Run with `cargo bench --bench core`; `scripts/bench_cost.sh` runs the decision group
//! and plots its cost growth into `results/cost-growth/`.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use lanegame::config::CoreConfig;
use lanegame::game::policy::level0;
use lanegame::game::{Belief, Model, Reward};
use lanegame::geometry::{Obb, Road, Vec2, intersects_obb_grown, intersects_obb_obb};
use lanegame::planner::{Neighbour, Planner, Strategy};

mod scene;
use scene::{agent, config};

/// `n` neighbours spread over the three lanes, 8 to 60 m from the ego, ahead and behind.
fn traffic(cfg: &CoreConfig, road: &Road, n: usize) -> Vec<Neighbour> {
    (0..n)
        .map(|i| {
            let lane = (i % 3) as u32;
            let side = if i % 2 == 0 { 1.0 } else { -1.0 };
            let x = 5.0 + side * (8.0 + 13.0 * (i / 2) as f64 * 0.9);
            let v = 17.0 + (i % 5) as f64;
            Neighbour { id: format!("n{i}"), agent: agent(cfg, road, x, lane, v, lane), belief: Belief { p0: 0.6 }, signalling: None }
        })
        .collect()
}

fn overlap(c: &mut Criterion) {
    let a = Obb::new(Vec2::new(0.0, 0.0), 0.05, 2.75, 1.25);
    let b = Obb::new(Vec2::new(4.0, 2.0), -0.03, 2.75, 1.25);
    let grow = Vec2::new(3.4, 0.7);
    c.bench_function("overlap/obb_obb", |bn| bn.iter(|| intersects_obb_obb(black_box(&a), black_box(&b))));
    c.bench_function("overlap/obb_grown", |bn| bn.iter(|| intersects_obb_grown(black_box(&a), black_box(&b), black_box(&grow))));
}

fn policy(c: &mut Criterion) {
    let cfg = config(2);
    let road = Road::paper();
    let model = Model::new(&cfg);
    let reward = Reward::new(&cfg.reward, &road, &model.actions).for_body(&cfg.dims());
    let v = 70.0 / 3.6;
    let agents = [
        agent(&cfg, &road, 5.0, 1, v, 2),
        agent(&cfg, &road, 25.0, 0, v, 0),
        agent(&cfg, &road, 30.0, 1, v, 1),
        agent(&cfg, &road, 5.0, 2, v, 2),
    ];
    c.bench_function("policy/level0_paper_N2", |bn| bn.iter(|| level0(&model, &reward, black_box(&agents), 0)));
}

/// The motorway mode of `flow.toml`: 3.5 m lanes, 120 km/h, the paper's lateral
/// acceleration, the safe-distance rules and the lateral reaction on.
fn motorway(horizon: usize) -> CoreConfig {
    let mut c = config(horizon);
    c.vehicle.v_min_kmh = 0.0;
    c.vehicle.v_max_kmh = 120.0;
    c.reward.v_ref_kmh = 120.0;
    c.actions.steer_nom = 0.00427;
    c.actions.steer_max = 0.00594;
    c.safety.safe_distance_ahead = true;
    c.safety.cut_in = true;
    c.safety.lateral_reaction = true;
    c
}

/// One adaptive ego decision: the paper's form on its road at N = 2, 3 (3, 8, 16
/// neighbours), and the motorway mode at N = 2, 3, 4 (3, 8, 16, 32 neighbours, spread
/// like traffic at 1.6 times the paper's speeds and spacing).
fn decision(c: &mut Criterion) {
    let mut group = c.benchmark_group("decision");
    group.sample_size(10);
    let paper = Road::paper();
    let lanes35 = Road::uniform(3, 3.5);
    let cases = [("paper", paper, 1.0, vec![2, 3], vec![3, 8, 16]), ("motorway", lanes35, 1.6, vec![2, 3, 4], vec![3, 8, 16, 32])];
    for (mode, road, scale, horizons, counts) in cases {
        for horizon in horizons {
            let cfg = if mode == "paper" { config(horizon) } else { motorway(horizon) };
            let planner = Planner::new(cfg.clone());
            let ego = agent(&cfg, &road, 5.0, 1, 19.4 * scale, 2);
            for &n in &counts {
                let neighbours: Vec<Neighbour> = traffic(&cfg, &road, n)
                    .into_iter()
                    .map(|mut nb| {
                        nb.agent.state.x = 5.0 + (nb.agent.state.x - 5.0) * scale;
                        nb.agent.state.v *= scale;
                        nb
                    })
                    .collect();
                group.bench_with_input(BenchmarkId::new(format!("{mode}_adaptive_N{horizon}"), n), &neighbours, |bn, ns| {
                    bn.iter(|| planner.decide(Strategy::Adaptive, &road, black_box(&ego), black_box(ns)).unwrap())
                });
            }
        }
    }
    group.finish();
}

/// Every vehicle of the paper scenario decides once ([`scene::PaperStep`]).
fn control_step(c: &mut Criterion) {
    let mut step = scene::PaperStep::paper();
    c.bench_function("control_step/paper_N2", |bn| bn.iter(|| step.run()));
}

criterion_group!(benches, overlap, policy, decision, control_step);
criterion_main!(benches);
