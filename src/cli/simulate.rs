//! `simulate`: run a SUMO configuration with no controller and print what happened.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::Context as _;

use crate::sim::sumo::{Collision, StartOptions, Sumo};

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The SUMO configuration to run (e.g. sumo_nets/motorway3/flow_1200.sumocfg).
    #[arg(long, value_name = "FILE")]
    pub config: PathBuf,
    /// Simulated time to run, seconds.
    #[arg(long, value_name = "SECONDS", default_value_t = 300.0, allow_negative_numbers = true)]
    pub time: f64,
    /// Seed of SUMO's random number generator (SUMO's default seed if not given).
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// An extra SUMO option, one word per use: --sumo-arg=--fcd-output --sumo-arg=fcd.xml
    #[arg(long = "sumo-arg", value_name = "ARG", allow_hyphen_values = true)]
    pub sumo_args: Vec<String>,
    /// Wall-time limit in seconds: a simulation still going is stopped with an error (exit 124).
    #[arg(long, value_name = "SECONDS", default_value = "1800", value_parser = crate::experiment::runner::parse_run_timeout)]
    pub timeout: std::time::Duration,
}

/// Longest `--time` (s): a week of simulated traffic.
const MAX_SIMULATE_S: f64 = 604_800.0;

/// A validated `simulate` run.
#[derive(Debug)]
struct Plan {
    options: StartOptions,
    time_s: f64,
}

impl Plan {
    fn from_args(args: &SimulateArgs) -> anyhow::Result<Plan> {
        if !(args.time.is_finite() && (0.0..=MAX_SIMULATE_S).contains(&args.time)) {
            anyhow::bail!("--time {}: out of range, expected seconds in [0, {MAX_SIMULATE_S}] (a week)", crate::config::show(args.time));
        }
        let mut options = StartOptions::config(&args.config).with_args(args.sumo_args.iter().cloned());
        if let Some(seed) = args.seed {
            options = options.with_seed(seed);
        }
        Ok(Plan { options, time_s: args.time })
    }
}

/// One collision as it lasted: the same pair in contact over consecutive steps.
#[derive(Debug)]
struct CollisionEvent {
    start_s: f64,
    steps: u64,
    first: Collision,
}

/// What a run counted.
#[derive(Debug, Default)]
struct Outcome {
    inserted: usize,
    arrived: usize,
    running: usize,
    collisions: Vec<CollisionEvent>,
}

/// Run `simulate`.
pub fn run(args: &SimulateArgs) -> anyhow::Result<i32> {
    crate::cli::arm_watchdog(args.timeout, "the simulation", "--timeout");
    let plan = Plan::from_args(args)?;
    let wall = Instant::now();
    let mut sumo = Sumo::start(&plan.options)?;
    let outcome = drive(&mut sumo, plan.time_s).with_context(|| format!("running {}", args.config.display()))?;
    let step_s = sumo.step_length_s();
    sumo.close()?;
    print_outcome(&plan, step_s, &outcome, wall.elapsed());
    Ok(0)
}

/// Step `sumo` for `time_s`, counting insertions, arrivals and collisions.
fn drive(sumo: &mut Sumo, time_s: f64) -> crate::Result<Outcome> {
    let steps = (time_s / sumo.step_length_s()).round() as u64;
    let mut outcome = Outcome::default();
    // The collision event each pair in contact during the previous step belongs to.
    let mut ongoing: HashMap<(String, String), usize> = HashMap::new();
    for _ in 0..steps {
        sumo.step()?;
        outcome.inserted += sumo.departed_ids()?.len();
        outcome.arrived += sumo.arrived_ids()?.len();
        let collisions = sumo.collisions()?;
        if collisions.is_empty() && ongoing.is_empty() {
            continue;
        }
        let now_s = sumo.time_s()?;
        let mut still = HashMap::new();
        for collision in collisions {
            let pair = (collision.collider.clone(), collision.victim.clone());
            let event = match ongoing.get(&pair) {
                Some(&event) => {
                    outcome.collisions[event].steps += 1;
                    event
                }
                None => {
                    outcome.collisions.push(CollisionEvent { start_s: now_s, steps: 1, first: collision });
                    outcome.collisions.len() - 1
                }
            };
            still.insert(pair, event);
        }
        ongoing = still;
    }
    outcome.running = sumo.vehicle_ids()?.len();
    Ok(outcome)
}

fn print_outcome(plan: &Plan, step_s: f64, outcome: &Outcome, wall: Duration) {
    println!("simulated {:.1} s of {} (step {step_s} s)", plan.time_s, plan.options.main_file().display());
    println!("vehicles inserted:      {}", outcome.inserted);
    println!("vehicles arrived:       {}", outcome.arrived);
    println!("vehicles still running: {}", outcome.running);
    println!("collisions:             {}", outcome.collisions.len());
    for event in &outcome.collisions {
        let c = &event.first;
        println!(
            "  t = {:.1} s: {} ({}, {:.1} m/s) hit {} ({}, {:.1} m/s), {} on lane {} at {:.1} m, in contact {:.1} s",
            event.start_s,
            c.collider,
            c.collider_type,
            c.collider_speed_mps,
            c.victim,
            c.victim_type,
            c.victim_speed_mps,
            c.kind,
            c.lane_id,
            c.pos_m,
            event.steps as f64 * step_s,
        );
    }
    let wall_s = wall.as_secs_f64();
    println!("wall time:              {wall_s:.3} s ({:.0}x real time)", plan.time_s / wall_s.max(1e-9));
}
