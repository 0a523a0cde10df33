//! `routes`: write the flow route file a `flow` scenario runs with, for a bare SUMO run
//! of the same traffic (`lanegame simulate` or `sumo -c ... -r <file>`).

use std::path::PathBuf;

use crate::experiment::LoadedScenario;
use crate::experiment::record::write_atomic;
use crate::experiment::run::flow_route_file;

/// Arguments of `routes`.
#[derive(Debug, clap::Args)]
pub struct RoutesArgs {
    /// A `flow` scenario file.
    #[arg(long, default_value_os_t = crate::cli::run::bundled_scenario("flow.toml"))]
    pub scenario: PathBuf,
    /// Override a scenario field, e.g. `--set flow.density_veh_h_lane=1800` (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE", value_parser = crate::cli::run::parse_override)]
    pub overrides: Vec<(String, String)>,
    /// Where to write the route file.
    #[arg(long)]
    pub out: PathBuf,
}

/// Run `routes`.
pub fn run(args: &RoutesArgs) -> anyhow::Result<i32> {
    let scenario = LoadedScenario::load_with(&args.scenario, &args.overrides)?;
    write_atomic(&args.out, flow_route_file(&scenario)?.as_bytes())?;
    println!("routes: {}", args.out.display());
    Ok(0)
}
