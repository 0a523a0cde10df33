//! `sweep`: a grid over scenario fields x strategy x seed, in parallel processes,
//! resumable, shardable across machines.

use std::path::PathBuf;

use crate::experiment::run::Backend;
use std::time::Duration;

use crate::experiment::runner::{interrupted, parse_run_timeout, run_points, runs_dir, RunnerOptions};
use crate::experiment::sweep::{is_done, parse_shard, shard, Axis, Seeds, Sweep};

/// Arguments of `sweep`.
#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// A sweep file (TOML: scenario, backend, strategies, seeds, `[grid]`); without it the
    /// flags below describe the sweep.
    pub sweep_file: Option<PathBuf>,
    /// Scenario file (without a sweep file).
    #[arg(long, default_value_os_t = crate::cli::run::bundled_scenario("flow.toml"), conflicts_with = "sweep_file")]
    pub scenario: PathBuf,
    /// Simulator (without a sweep file).
    #[arg(long, value_enum, default_value_t = Backend::Sumo, conflicts_with = "sweep_file")]
    pub backend: Backend,
    /// Strategies, comma-separated (without a sweep file).
    #[arg(long, value_delimiter = ',', default_value = "nominal,adaptive,robust,sumo", conflicts_with = "sweep_file")]
    pub strategies: Vec<String>,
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
    /// Seeds whose runs also write per-step traces (for snapshot plots), comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub trace_seeds: Vec<u64>,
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

/// The sweep the arguments describe.
pub fn sweep_of(args: &SweepArgs) -> anyhow::Result<Sweep> {
    Ok(match &args.sweep_file {
        Some(file) => Sweep::from_file(file)?,
        None => Sweep::new(&args.scenario, args.backend, &args.strategies, &Seeds::Count(args.seeds), args.grid.clone(), "command line --grid")?,
    })
}

/// The number of cores, the default number of jobs.
#[must_use]
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
}

/// Run `sweep`.
pub fn run(args: &SweepArgs) -> anyhow::Result<i32> {
    let sweep = sweep_of(args)?;
    let jobs = args.jobs.map_or_else(default_jobs, usize::from);
    let code = execute(&sweep, &args.out, jobs, args.shard, &args.trace_seeds, args.run_timeout, args.dry_run)?;
    Ok(code)
}

/// Run a sweep into `out` (shared by `sweep` and `compare`); returns the exit code.
pub fn execute(sweep: &Sweep, out: &std::path::Path, jobs: usize, shard_of: Option<(usize, usize)>, trace_seeds: &[u64], run_timeout: Duration, dry_run: bool) -> anyhow::Result<i32> {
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
    eprintln!("sweep: {total} grid points{slice}, {} already done, {} to run, {jobs} at a time, records in {}", done.len(), todo.len(), runs.display());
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
        eprintln!("sweep: interrupted after {} runs ({} not started); run the same command again to resume", summary.ok + summary.failed, summary.not_run);
        return Ok(130);
    }
    eprintln!("sweep: {} runs done, {} failed", summary.ok, summary.failed);
    if summary.failed > 0 {
        eprintln!("sweep: {} run(s) failed; their records (status `failed`, with the error) are in {}; running the command again retries them", summary.failed, runs.display());
        return Ok(1);
    }
    Ok(0)
}
