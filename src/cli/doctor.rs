//! `doctor`: report the Python, libpython, libsumo and SUMO_HOME in use.

/// Arguments of `doctor`.
#[derive(Debug, clap::Args)]
pub struct DoctorArgs {}

/// Run `doctor`.
pub fn run(_args: &DoctorArgs) -> anyhow::Result<i32> {
    anyhow::bail!("doctor: not built yet")
}
