//! Command-line interface: clap definitions and dispatch to the subcommands.

use clap::{Parser, Subcommand};

mod compare;
mod doctor;
pub mod inspect;
pub mod report;
mod routes;
pub mod run;
mod simulate;
pub mod sweep;

/// Adaptive robust level-k lane changing in SUMO.
#[derive(Debug, Parser)]
#[command(name = "lanegame", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Report the Python interpreter, libpython, libsumo and SUMO_HOME in use.
    Doctor(doctor::DoctorArgs),
    /// Run a SUMO configuration with no controller and print what happened.
    Simulate(simulate::SimulateArgs),
    /// One run of a scenario with a strategy and a seed; writes its run record.
    Run(run::RunArgs),
    /// Compare every strategy on one scenario over many seeds (the paper's table I).
    Compare(compare::CompareArgs),
    /// Run a grid over scenario fields x strategy x seed in parallel processes (resumable).
    Sweep(sweep::SweepArgs),
    /// Read run records and write tables and plots.
    Report(report::ReportArgs),
    /// What a SUMO network or config offers a scenario (routes, lanes, widths, lengths,
    /// speed limits), or a scenario checked against its network.
    Inspect(inspect::InspectArgs),
    /// Write the flow route file a flow scenario runs with (for a bare SUMO run).
    Routes(routes::RoutesArgs),
}

/// Parse the command line, run it, and return the process exit code.
///
/// Errors are printed on one line (`error: ...`), never as a panic or backtrace; a closed
/// stdout ends the program quietly (by SIGPIPE, as for any Unix tool). Every `PYTHON...`
/// variable is ignored (see [`crate::sim::sumo::IGNORED_PREFIX`]).
pub fn main() -> i32 {
    // SAFETY: first thing in the process: no other thread exists, Python has not started.
    unsafe { crate::sim::sumo::ignore_variables() };
    // A closed stdout (`lanegame report ... | head -n 1`) ends the program quietly, as it ends
    // any Unix tool: Rust starts with SIGPIPE ignored, which turns such a write into a panic.
    // SAFETY: as above; the embedded Python is started without signal handlers of its own.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Doctor(args) => doctor::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::Run(args) => run::run_command(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Routes(args) => routes::run(&args),
        Command::Inspect(args) => inspect::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(err) => {
            // One line whatever a message holds (a file name may contain a newline).
            eprintln!("error: {}", format!("{err:#}").replace('\n', "\\n"));
            1
        }
    }
}
