//! Fuzz the scenario and sweep loaders for a time budget on the stable toolchain (see
//! `lanegame::fuzz`): `cargo run --release --example fuzz -- [SECONDS] [SEED]`.
//!
//! Each input that breaks a property or panics is saved under `target/fuzz-crashes/`; the
//! exit code is 1 when there was any. Accepted inputs join the corpus that later inputs are
//! mutated from.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::{Duration, Instant};

use lanegame::fuzz::{Mutator, check_scenario, check_sweep};

/// Largest accepted scenario that is also run (kinematic steps), to keep the rate up.
const MAX_STEPS: usize = 400;
/// Most inputs kept to mutate further.
const MAX_CORPUS: usize = 2000;

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let seed: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(1);
    let crashes_dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-crashes");
    let work = tempfile::tempdir().expect("a temporary folder");
    let mut mutator = Mutator::new(seed);
    let mut corpus: Vec<String> = Vec::new();
    let (mut execs, mut accepted, mut ran, mut crashes, mut slowest) = (0u64, 0u64, 0u64, 0u64, Duration::ZERO);
    let strategies = ["nominal", "adaptive", "robust"];
    let start = Instant::now();
    let mut last_report = start;
    while start.elapsed().as_secs_f64() < seconds {
        let sweep = execs % 10 == 9;
        let (input, overrides) = if sweep { (mutator.sweep(), vec![]) } else { mutator.scenario(&corpus) };
        let t = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| {
            if sweep {
                check_sweep(&input, work.path())
            } else {
                check_scenario(&input, &overrides, strategies[(execs % 3) as usize], MAX_STEPS)
            }
        }));
        slowest = slowest.max(t.elapsed());
        execs += 1;
        let failure = match result {
            Ok(Ok(v)) => {
                accepted += u64::from(v.accepted);
                ran += u64::from(v.steps.is_some());
                if v.accepted && !sweep && corpus.len() < MAX_CORPUS {
                    corpus.push(input.clone());
                }
                None
            }
            Ok(Err(property)) => Some(property),
            Err(_) => Some("panic".to_string()),
        };
        if let Some(why) = failure {
            crashes += 1;
            std::fs::create_dir_all(&crashes_dir).expect("the crash folder");
            let file = crashes_dir.join(format!("crash-{seed}-{execs}.toml"));
            let sets: String = overrides.iter().map(|(k, v)| format!("# --set {k}={v}\n")).collect();
            std::fs::write(&file, format!("# {why}\n{sets}{input}")).expect("the crash file");
            eprintln!("crash: {why} (input in {})", file.display());
        }
        if last_report.elapsed() >= Duration::from_secs(30) {
            last_report = Instant::now();
            eprintln!("fuzz: {:.0} s, {execs} execs, {accepted} accepted, {ran} run, {crashes} crashes", start.elapsed().as_secs_f64());
        }
    }
    println!(
        "fuzz: {execs} execs in {:.0} s ({:.0}/s), {accepted} accepted, {ran} run on the kinematic backend, slowest input {:.2} s, {crashes} crashes",
        start.elapsed().as_secs_f64(),
        execs as f64 / start.elapsed().as_secs_f64(),
        slowest.as_secs_f64()
    );
    std::process::exit(i32::from(crashes > 0));
}
