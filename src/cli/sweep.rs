//! `sweep`: a grid over scenario fields x strategy x seed, in parallel processes,
//! resumable, shardable across machines.

use std::path::PathBuf;

use crate::experiment::run::Backend;
use std::time::Duration;

use crate::experiment::runner::{RunnerOptions, interrupted, parse_run_timeout, run_points, runs_dir};
use crate::experiment::study::{NamedSweep, Study};
use crate::experiment::sweep::{Axis, Seeds, Sweep, is_done, parse_shard, shard};

/// Arguments of `sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// A sweep file (TOML: scenario, backend, strategies, seeds, trace_seeds, `[grid]`; a
    /// study adds named `[[sweep]]`s, each run into `<out>/<name>/`, and the `[[report]]`s
    /// written when every run is done); without it the flags below describe the sweep.
    pub sweep_file: Option<PathBuf>,
    /// Scenario file (without a sweep file).
    #[arg(long, default_value_os_t = crate::cli::run::bundled_scenario("flow.toml"), conflicts_with = "sweep_file")]
    pub scenario: PathBuf,
    /// Simulator (without a sweep file).
    #[arg(long, value_enum, default_value_t = Backend::Sumo, conflicts_with = "sweep_file")]
    pub backend: Backend,
    /// Strategies, comma-separated (without a sweep file; default: all four, without `sumo`
    /// on the kinematic backend, as `compare`).
    #[arg(long, value_delimiter = ',', conflicts_with = "sweep_file")]
    pub strategies: Option<Vec<String>>,
    /// Number of seeds, 0 to N-1 (without a sweep file).
    #[arg(long, default_value_t = 10, conflicts_with = "sweep_file")]
    pub seeds: u64,
    /// A scenario field and its values, `FIELD=V1,V2,...` (repeatable; without a sweep file).
    #[arg(long = "grid", value_name = "FIELD=V1,V2,...", value_parser = parse_axis, conflicts_with = "sweep_file")]
    pub grid: Vec<Axis>,
    /// Folder of the sweep: `sweep.json` and `runs/`.
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Wall-time limit of each run in seconds: a run still going is stopped and recorded
    /// as failed with the reason, and the rest go on.
    #[arg(long, value_name = "SECONDS", default_value = "1800", value_parser = parse_run_timeout)]
    pub run_timeout: Duration,
    /// Runs at once, 1 to 512 (default: the number of cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=512))]
    pub jobs: Option<u16>,
    /// Run only slice K of N of the grid (1-based), e.g. `--shard 2/8` in array job 2 of 8.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Seeds whose runs also write per-step traces (for snapshot plots), comma-separated
    /// (default: the sweep file's `trace_seeds`, else none).
    #[arg(long, value_delimiter = ',')]
    pub trace_seeds: Option<Vec<u64>>,
    /// List the runs that would be done and exit.
    #[arg(long)]
    pub dry_run: bool,
}

/// Parse `FIELD=V1,V2,...`.
fn parse_axis(s: &str) -> Result<Axis, String> {
    let (field, values) = s.split_once('=').ok_or_else(|| format!("`{s}` is not FIELD=V1,V2,..."))?;
    let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect();
    if field.trim().is_empty() || values.is_empty() {
        return Err(format!("`{s}` needs a field and at least one value"));
    }
    Ok(Axis { field: field.trim().to_string(), values })
}

/// The sweeps the arguments describe: a sweep file's, or the flags' one.
pub fn study_of(args: &SweepArgs) -> anyhow::Result<Study> {
    Ok(match &args.sweep_file {
        Some(file) => Study::from_file(file)?,
        None => {
            let strategies = args.strategies.clone().unwrap_or_else(|| crate::cli::compare::default_strategies(args.backend));
            let sweep =
                Sweep::new(&args.scenario, args.backend, &strategies, &Seeds::Count(args.seeds), args.grid.clone(), "command line --grid")?;
            Study { sweeps: vec![NamedSweep { name: None, sweep, trace_seeds: None }], reports: vec![] }
        }
    })
}

/// Refuse trace seeds that no sweep runs (they would trace nothing, silently).
pub fn check_trace_seeds(asked: &[u64], sweeps: &[&Sweep]) -> anyhow::Result<()> {
    let outside: Vec<String> = asked.iter().filter(|s| !sweeps.iter().any(|w| w.seeds.contains(s))).map(ToString::to_string).collect();
    if !outside.is_empty() {
        let mut seeds: Vec<u64> = sweeps.iter().flat_map(|w| w.seeds.iter().copied()).collect();
        seeds.sort_unstable();
        seeds.dedup();
        let range = match (seeds.first(), seeds.last()) {
            (Some(a), Some(b)) if (b - a + 1) as usize == seeds.len() => format!("seeds {a} to {b}"),
            _ => format!("{} seeds", seeds.len()),
        };
        anyhow::bail!("--trace-seeds {}: not a seed of this sweep ({range}), so nothing would be traced", outside.join(","));
    }
    Ok(())
}

/// The number of cores, the default number of jobs.
#[must_use]
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
}

/// Run `sweep`: every sweep of the file in order, then its reports (not for one shard of it,
/// nor when a run failed: the reports wait for the whole study).
pub fn run(args: &SweepArgs) -> anyhow::Result<i32> {
    let study = study_of(args)?;
    if let Some(asked) = &args.trace_seeds {
        let runs: Vec<&Sweep> = study.sweeps.iter().map(|n| &n.sweep).collect();
        check_trace_seeds(asked, &runs)?;
    }
    let jobs = args.jobs.map_or_else(default_jobs, usize::from);
    let mut code = 0;
    for (i, named) in study.sweeps.iter().enumerate() {
        if let Some(name) = &named.name {
            eprintln!("sweep {}/{}: {name}", i + 1, study.sweeps.len());
        }
        let trace_seeds = args.trace_seeds.clone().or_else(|| named.trace_seeds.clone()).unwrap_or_default();
        let c = execute(&named.sweep, &named.folder(&args.out), jobs, args.shard, &trace_seeds, args.run_timeout, args.dry_run)?;
        if c == 130 {
            return Ok(c);
        }
        code = code.max(c);
    }
    if study.reports.is_empty() || args.dry_run {
        return Ok(code);
    }
    if args.shard.is_some() || code != 0 {
        let why = if code == 0 { "this is one shard of the runs" } else { "some runs failed" };
        eprintln!("sweep: {} report(s) not written: {why}; run the file again without --shard once every run is done", study.reports.len());
        return Ok(code);
    }
    for r in &study.reports {
        let inputs: Vec<PathBuf> = r.sweeps.iter().map(|&i| runs_dir(&study.sweeps[i].folder(&args.out))).collect();
        let c = crate::cli::report::report_replacing(&inputs, &r.out)?;
        eprintln!("sweep: report in {}", r.out.display());
        code = code.max(c);
    }
    Ok(code)
}

/// Run a sweep into `out` (shared by `sweep` and `compare`); returns the exit code.
pub fn execute(
    sweep: &Sweep,
    out: &std::path::Path,
    jobs: usize,
    shard_of: Option<(usize, usize)>,
    trace_seeds: &[u64],
    run_timeout: Duration,
    dry_run: bool,
) -> anyhow::Result<i32> {
    sweep.claim(out, false)?;
    let all = sweep.points();
    let total = all.len();
    let mine = match shard_of {
        Some((k, n)) => shard(all, k, n),
        None => all,
    };
    let runs = runs_dir(out);
    let (done, todo): (Vec<_>, Vec<_>) = mine.into_iter().partition(|p| is_done(&runs, p));
    let slice = shard_of.map_or(String::new(), |(k, n)| format!(" ({} in shard {k}/{n})", done.len() + todo.len()));
    if !dry_run {
        // A folder that cannot be made is refused before anything is said of the runs.
        crate::experiment::record::create_folder(&runs)?;
    }
    eprintln!(
        "sweep: {total} grid points{slice}, {} already done, {} to run, {jobs} at a time, records in {}",
        done.len(),
        todo.len(),
        runs.display()
    );
    if dry_run {
        for p in &todo {
            println!("{}", p.file_name);
        }
        return Ok(0);
    }
    sweep.claim(out, true)?;
    let options = RunnerOptions {
        scenario: sweep.scenario.clone(),
        backend: sweep.backend,
        runs_dir: runs.clone(),
        jobs,
        trace_seeds: trace_seeds.to_vec(),
        progress: true,
        run_timeout,
    };
    let summary = run_points(todo, &options)?;
    if interrupted() {
        eprintln!(
            "sweep: interrupted after {} runs ({} not started); run the same command again to resume",
            summary.ok + summary.failed,
            summary.not_run
        );
        return Ok(130);
    }
    eprintln!("sweep: {} runs done, {} failed", summary.ok, summary.failed);
    if summary.failed > 0 {
        eprintln!(
            "sweep: {} run(s) failed; their records (status `failed`, with the error) are in {}; running the command again retries them",
            summary.failed,
            runs.display()
        );
        return Ok(1);
    }
    Ok(0)
}
