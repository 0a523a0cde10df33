//! `simulate`: run a SUMO configuration with no controller and print what happened.

/// Arguments of `simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {}

/// Run `simulate`.
pub fn run(_args: &SimulateArgs) -> anyhow::Result<i32> {
    anyhow::bail!("simulate: not built yet")
}
