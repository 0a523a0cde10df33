//! `compare`: one scenario, every strategy, S seeds each; prints a table like the
//! paper's table I and writes the report. With no arguments it runs the bundled
//! default scenario (the paper's lane change in SUMO): the project's main job.

use std::path::PathBuf;
use std::time::Duration;

use crate::experiment::naming::{file_part, join_parts};
use crate::experiment::run::Backend;
use crate::experiment::runner::parse_run_timeout;
use crate::experiment::scenario::COMMAND_LINE;
use crate::experiment::sweep::{Seeds, Sweep};
use crate::report::{Options, VersionPolicy};

/// Arguments of `compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Scenario file (default: the paper's Monte Carlo, paper-mc.toml).
    #[arg(long, default_value_os_t = crate::cli::run::bundled_scenario("paper-mc.toml"))]
    pub scenario: PathBuf,
    /// Simulator.
    #[arg(long, value_enum, default_value_t = Backend::Sumo)]
    pub backend: Backend,
    /// Strategies, comma-separated (default: all four; without `sumo` on the kinematic backend).
    #[arg(long, value_delimiter = ',')]
    pub strategies: Option<Vec<String>>,
    /// Seeds per strategy (0 to S-1).
    #[arg(long, default_value_t = 100)]
    pub seeds: u64,
    /// Override a scenario field for every run, e.g. `--set mismatch_scale=3` (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE", value_parser = crate::cli::run::parse_override)]
    pub overrides: Vec<(String, String)>,
    /// Folder for the runs and the report (default: out/compare/<scenario>-<backend>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Wall-time limit of each run in seconds: a run still going is stopped and recorded
    /// as failed with the reason, and the rest go on.
    #[arg(long, value_name = "SECONDS", default_value = "1800", value_parser = parse_run_timeout)]
    pub run_timeout: Duration,
    /// Runs at once, 1 to 512 (default: the number of cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=512))]
    pub jobs: Option<u16>,
    /// Seeds whose runs also write traces, for the snapshot and belief plots.
    #[arg(long, value_delimiter = ',', default_value = "0")]
    pub trace_seeds: Vec<u64>,
}

/// The strategies of a compare or sweep that names none: all four, without `sumo` (SUMO's own
/// model) on the kinematic backend.
#[must_use]
pub fn default_strategies(backend: Backend) -> Vec<String> {
    let all = ["nominal", "adaptive", "robust", "sumo"];
    let n = if backend == Backend::Kinematic { 3 } else { 4 };
    all[..n].iter().map(|s| s.to_string()).collect()
}

/// The folder of a compare without `--out`: `out/compare/<scenario name>-<backend>`.
#[must_use]
pub fn default_out(scenario_name: &str, backend: Backend) -> PathBuf {
    PathBuf::from("out/compare").join(join_parts(&[file_part(scenario_name), backend.name().into()]))
}

/// The folder `compare` writes its runs and report into.
pub fn out_folder(args: &CompareArgs) -> anyhow::Result<PathBuf> {
    match &args.out {
        Some(out) => Ok(out.clone()),
        None => {
            Ok(default_out(&crate::experiment::LoadedScenario::load_with(&args.scenario, &args.overrides)?.scenario.name, args.backend))
        }
    }
}

/// Run `compare`.
pub fn run(args: &CompareArgs) -> anyhow::Result<i32> {
    // Fixed overrides are axes with a single value: they appear in the record names and
    // parameters, and a folder holding runs with other fixed values is refused.
    let axes = args.overrides.iter().map(|(k, v)| crate::experiment::sweep::Axis { field: k.clone(), values: vec![v.clone()] }).collect();
    let strategies = args.strategies.clone().unwrap_or_else(|| default_strategies(args.backend));
    if args.backend == Backend::Sumo {
        // Checked once against the network before any run starts: a bad start or section
        // fails here in one line instead of in every run's record.
        let loaded = crate::experiment::LoadedScenario::load_with(&args.scenario, &args.overrides)?;
        let warnings = crate::experiment::run::check_on_net(&loaded)
            .map_err(|e| crate::experiment::scenario::blame_override(e, &args.overrides, COMMAND_LINE))?;
        for w in warnings {
            eprintln!("warning: {w}");
        }
    }
    let sweep = Sweep::new(&args.scenario, args.backend, &strategies, &Seeds::Count(args.seeds), axes, COMMAND_LINE)?;
    crate::cli::sweep::check_trace_seeds(&args.trace_seeds, &[&sweep])?;
    let out = args.out.clone().unwrap_or_else(|| default_out(&sweep.base.scenario.name, args.backend));
    let jobs = args.jobs.map_or_else(crate::cli::sweep::default_jobs, usize::from);
    let code = crate::cli::sweep::execute(&sweep, &out, jobs, None, &args.trace_seeds, args.run_timeout, false)?;
    if code == 130 {
        return Ok(code);
    }
    let report_code =
        crate::cli::report::report_on(&[out.join("runs")], &out.join("report"), &Options::default(), VersionPolicy::Refuse, true)?;
    Ok(code.max(report_code))
}
