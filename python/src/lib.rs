//! `lanegame._lanegame`: the extension module under the Python package `lanegame`
//! (python/lanegame/). It runs the command line in-process, reads records, and holds the
//! planner and the environment's simulation; the Python modules give them their API.
//!
//! Every entry point catches panics and turns errors into Python exceptions carrying the
//! command line's one-line message: a configuration, parse or value error is a `ValueError`,
//! a file error an `OSError` (`FileNotFoundError` for a missing one), a SUMO or interpreter failure a `RuntimeError`.

use std::path::PathBuf;

use clap::Parser as _;
use lanegame::cli::{Cli, one_line};
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::exceptions::{PyFileNotFoundError, PyKeyboardInterrupt, PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

mod env;
mod planner;

/// An error from the library as the Python exception a caller expects.
pub(crate) fn to_py(err: &anyhow::Error) -> PyErr {
    let message = one_line(err);
    match err.downcast_ref::<lanegame::Error>() {
        Some(lanegame::Error::Io { cause, .. }) if cause.kind() == std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        Some(lanegame::Error::Io { .. }) => PyOSError::new_err(message),
        Some(lanegame::Error::Sumo { .. } | lanegame::Error::Python(_)) => PyRuntimeError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// Run `f`, turning a panic into a `RuntimeError` (no Rust panic crosses into Python).
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|panic| {
        let what = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(ToString::to_string));
        Err(PyRuntimeError::new_err(format!("internal error in lanegame: {}", what.unwrap_or_else(|| "a panic".into()))))
    })
}

/// Parse command-line arguments (without the program name); `Ok(None)` when clap printed
/// help or the version.
fn parse(argv: &[String]) -> PyResult<Option<Cli>> {
    match Cli::try_parse_from(std::iter::once("lanegame".to_string()).chain(argv.iter().cloned())) {
        Ok(cli) => Ok(Some(cli)),
        Err(e) if !e.use_stderr() => {
            print!("{e}");
            Ok(None)
        }
        Err(e) => {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("invalid arguments").trim_start_matches("error: ").to_string();
            Err(PyValueError::new_err(first))
        }
    }
}

/// Set by Ctrl-C while a command runs.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_interrupt(_: libc::c_int) {
    INTERRUPTED.store(true, Ordering::SeqCst);
    lanegame::experiment::runner::interrupt();
}

/// Ctrl-C handled as the command line handles it (no new runs start) while a command runs,
/// and Python's own handler put back afterwards.
struct InterruptGuard(libc::sigaction);

impl InterruptGuard {
    fn install() -> Self {
        INTERRUPTED.store(false, Ordering::SeqCst);
        // SAFETY: plain sigaction calls; the handler only stores to atomics.
        unsafe {
            let mut handler: libc::sigaction = std::mem::zeroed();
            handler.sa_sigaction = on_interrupt as extern "C" fn(libc::c_int) as libc::sighandler_t;
            libc::sigemptyset(&raw mut handler.sa_mask);
            let mut previous: libc::sigaction = std::mem::zeroed();
            libc::sigaction(libc::SIGINT, &raw const handler, &raw mut previous);
            Self(previous)
        }
    }
}

impl Drop for InterruptGuard {
    fn drop(&mut self) {
        // SAFETY: restores the handler saved by `install`.
        unsafe { libc::sigaction(libc::SIGINT, &raw const self.0, std::ptr::null_mut()) };
    }
}

/// Run a `lanegame` command in-process, as the command line does, and return its exit code
/// and where it wrote its output (the record of `run`, the folder of `compare` and `sweep`).
/// Errors raise instead of printing; Ctrl-C stops handing out runs and raises
/// `KeyboardInterrupt` once the command has stopped.
#[pyfunction]
fn cli(py: Python<'_>, argv: Vec<String>) -> PyResult<(i32, Option<PathBuf>)> {
    let Some(cli) = parse(&argv)? else { return Ok((0, None)) };
    guarded(|| {
        let out = lanegame::cli::output_path(&cli).map_err(|e| to_py(&e))?;
        let result = {
            let _guard = InterruptGuard::install();
            py.detach(|| lanegame::cli::execute(cli))
        };
        if INTERRUPTED.load(Ordering::SeqCst) {
            return Err(PyKeyboardInterrupt::new_err("interrupted; the runs done so far are kept and a second call resumes"));
        }
        Ok((result.map_err(|e| to_py(&e))?, out))
    })
}

/// The command line itself (`python -m lanegame ...`): errors are printed on one line and
/// give exit code 1.
#[pyfunction]
fn main(py: Python<'_>, argv: Vec<String>) -> i32 {
    // As the binary does: a closed stdout ends the program quietly.
    // SAFETY: only changes the disposition of SIGPIPE, in the process running the command line.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    match cli(py, argv) {
        Ok((code, _)) => code,
        Err(err) if err.is_instance_of::<PyKeyboardInterrupt>(py) => 130,
        Err(err) => {
            eprintln!("error: {}", err.value(py));
            1
        }
    }
}

/// The records under `paths`, every scenario version kept apart.
fn loaded(paths: &[PathBuf]) -> PyResult<lanegame::report::Loaded> {
    lanegame::report::load(paths, lanegame::report::VersionPolicy::Separate).map_err(|e| to_py(&e.into()))
}

/// The run records under `paths` (files or folders) as JSON text, a list in file-name order.
#[pyfunction]
fn load_records(paths: Vec<PathBuf>) -> PyResult<String> {
    guarded(|| {
        let loaded = loaded(&paths)?;
        let records: Vec<serde_json::Value> = loaded.runs.iter().map(|r| serde_json::to_value(&r.record).unwrap_or_default()).collect();
        Ok(serde_json::Value::Array(records).to_string())
    })
}

/// The run records under `paths` as `runs.csv` text: one row per run.
#[pyfunction]
fn runs_csv(paths: Vec<PathBuf>) -> PyResult<String> {
    guarded(|| {
        let loaded = loaded(&paths)?;
        let csv = lanegame::report::runs_csv(&loaded).map_err(|e| to_py(&e.into()))?;
        Ok(String::from_utf8_lossy(&csv).into_owned())
    })
}

/// The report's summary of the records under `paths` (as `summary.json` holds it), JSON text.
#[pyfunction]
fn summary(paths: Vec<PathBuf>) -> PyResult<String> {
    guarded(|| {
        let loaded = loaded(&paths)?;
        serde_json::to_string(&lanegame::report::summarise(&loaded)).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    })
}

/// The bundled scenario file `name` (e.g. `flow.toml`).
#[pyfunction]
fn bundled_scenario(name: &str) -> PathBuf {
    lanegame::cli::run::bundled_scenario(name)
}

#[pymodule]
fn _lanegame(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // libsumo comes from the Python that imported us; child runs of `compare` and `sweep`
    // are this Python running the package's command line.
    lanegame::sim::sumo::use_host_interpreter();
    lanegame::experiment::runner::leave_interrupts_to_caller();
    // The process is the user's: no wall-time limit may end it (the child runs of compare and
    // sweep have theirs, as on the command line).
    lanegame::cli::disable_watchdog();
    let executable: String = m.py().import("sys")?.getattr("executable")?.extract()?;
    lanegame::experiment::runner::set_child_command(executable, vec!["-m".into(), "lanegame".into()]);
    let actions: Vec<String> = lanegame::model::ActionKind::ALL
        .iter()
        .map(|k| serde_json::to_value(k).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default())
        .collect();
    m.add("ACTIONS", actions)?;
    m.add_function(wrap_pyfunction!(cli, m)?)?;
    m.add_function(wrap_pyfunction!(main, m)?)?;
    m.add_function(wrap_pyfunction!(load_records, m)?)?;
    m.add_function(wrap_pyfunction!(runs_csv, m)?)?;
    m.add_function(wrap_pyfunction!(summary, m)?)?;
    m.add_function(wrap_pyfunction!(bundled_scenario, m)?)?;
    m.add_class::<planner::Planner>()?;
    m.add_class::<env::Simulation>()?;
    Ok(())
}
