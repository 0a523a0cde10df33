//! The embedded interpreter: finding the project environment, importing libsumo, and turning
//! Python exceptions into [`Error`]s.
//!
//! An embedded interpreter does not activate a virtual environment by itself, so at first use
//! the site-packages of the project environment is put at the front of `sys.path`. Candidates,
//! in order: `$LANEGAME_VENV` (explicit: it must be usable), `$VIRTUAL_ENV`, the environment of
//! the interpreter the crate was built against (`LANEGAME_BUILD_PYTHON`, normally
//! `<repo>/.venv/bin/python`), and `<directory of the executable>/../../.venv` (the repository
//! of `target/<profile>/lanegame`). The first one that has `lib/pythonX.Y/site-packages` for the
//! running interpreter's `X.Y` and libsumo in it is used.

use std::fmt;
use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyList;

use crate::error::{Error, Result};

/// The command that installs libsumo into the project environment.
const SETUP_HINT: &str = "run scripts/setup.sh in the lanegame repository to install it";

/// The embedded interpreter and the project environment added to it.
#[derive(Debug, Clone)]
pub struct PythonEnvironment {
    /// `sys.executable` of the embedded interpreter.
    pub executable: String,
    /// `sys.version`.
    pub version: String,
    /// `sys.prefix`.
    pub prefix: String,
    /// The site-packages directory put at the front of `sys.path`, if any candidate was usable.
    pub site_packages: Option<PathBuf>,
    /// Every candidate environment, in the order they were looked at.
    pub probes: Vec<VenvProbe>,
}

/// One place the project environment was looked for.
#[derive(Debug, Clone)]
pub struct VenvProbe {
    /// Where the candidate came from, e.g. `$VIRTUAL_ENV`.
    pub source: &'static str,
    /// The candidate directory (`None` when the variable is unset).
    pub path: Option<PathBuf>,
    /// What was found there.
    pub status: VenvStatus,
}

/// What a [`VenvProbe`] found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum VenvStatus {
    /// Its site-packages was added to `sys.path`.
    Used,
    /// Not looked at: an earlier candidate was used.
    NotNeeded,
    /// The variable is unset.
    Unset,
    /// The directory does not exist.
    Missing,
    /// No `lib/pythonX.Y/site-packages` for the running interpreter's version.
    VersionMismatch {
        /// `pythonX.Y` of the running interpreter.
        running: String,
        /// The `pythonX.Y` directories found under `lib/`.
        found: Vec<String>,
    },
    /// The site-packages has no libsumo package.
    NoLibsumo,
}

impl fmt::Display for VenvProbe {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(path) => write!(f, "{} {}: ", self.source, path.display())?,
            None => write!(f, "{}: ", self.source)?,
        }
        match &self.status {
            VenvStatus::Used => write!(f, "used"),
            VenvStatus::NotNeeded => write!(f, "not needed"),
            VenvStatus::Unset => write!(f, "unset"),
            VenvStatus::Missing => write!(f, "no such directory"),
            VenvStatus::VersionMismatch { running, found } if found.is_empty() => {
                write!(f, "no lib/{running} (not a virtual environment for {running})")
            }
            VenvStatus::VersionMismatch { running, found } => {
                write!(f, "made for {}, but the interpreter is {running}", found.join(", "))
            }
            VenvStatus::NoLibsumo => write!(f, "site-packages has no libsumo"),
        }
    }
}

/// Where libsumo was imported from, and the SUMO it runs.
#[derive(Debug, Clone)]
pub struct LibsumoInfo {
    /// `libsumo.__file__`.
    pub file: String,
    /// SUMO's version string, e.g. `SUMO 1.28.0`.
    pub version: String,
    /// `SUMO_HOME` after importing libsumo (which sets it from the sumo data package if unset).
    pub sumo_home: Option<String>,
}

/// The prefix of the variables Python reads at start (`PYTHONHOME`, `PYTHONPATH`,
/// `PYTHONMALLOC`, `PYTHONIOENCODING`, ...): one that points at another Python, or holds a
/// value this one refuses, kills the embedded interpreter at start with a fatal error dump.
/// lanegame runs the interpreter it was built against, from that interpreter's own home, so
/// it ignores every one of them, as `python -E` does.
pub const IGNORED_PREFIX: &str = "PYTHON";

/// The two of them that redirect where Python finds its modules, which `doctor` always
/// shows (set or not).
pub const IGNORED_VARIABLES: [&str; 2] = ["PYTHONHOME", "PYTHONPATH"];

static IGNORED: std::sync::OnceLock<Vec<(String, String)>> = std::sync::OnceLock::new();

/// Remove every variable named `PYTHON...` ([`IGNORED_PREFIX`]) from the process
/// environment (so that neither the embedded interpreter nor a child process sees them)
/// and remember what they were, for [`ignored_variables`].
///
/// # Safety
///
/// Changes the process environment: call it before any other thread exists and before the
/// interpreter starts, i.e. first thing in `main`.
pub unsafe fn ignore_variables() {
    let mut seen: Vec<(String, String)> = std::env::vars_os()
        .filter_map(|(name, value)| {
            let name = name.into_string().ok()?;
            name.starts_with(IGNORED_PREFIX).then(|| (name, value.to_string_lossy().into_owned()))
        })
        .collect();
    seen.sort();
    for (name, _) in &seen {
        // SAFETY: the caller guarantees that no other thread reads the environment.
        unsafe { std::env::remove_var(name) };
    }
    let _ = IGNORED.set(seen);
}

/// The variables [`ignore_variables`] removed, with their values.
#[must_use]
pub fn ignored_variables() -> &'static [(String, String)] {
    IGNORED.get().map_or(&[], Vec::as_slice)
}

static HOSTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Use the interpreter lanegame is loaded into as it is: no project environment is looked
/// for or added to `sys.path` (the Python package calls this when Python imports it; libsumo
/// then comes from that Python's own packages).
pub fn use_host_interpreter() {
    HOSTED.store(true, std::sync::atomic::Ordering::SeqCst);
}

static ENVIRONMENT: PyOnceLock<std::result::Result<PythonEnvironment, String>> = PyOnceLock::new();

/// Start the interpreter (once per process) and add the project environment to `sys.path`.
pub fn environment() -> Result<PythonEnvironment> {
    Python::attach(|py| environment_in(py).cloned())
}

/// Import libsumo and report where it came from.
pub fn libsumo_info() -> Result<LibsumoInfo> {
    Python::attach(|py| {
        let libsumo = import_libsumo(py)?;
        let file = libsumo.getattr("__file__").and_then(|f| f.extract::<String>()).map_err(|e| python_error(py, "libsumo.__file__", e))?;
        let version = libsumo
            .getattr("getVersion")
            .and_then(|f| f.call0())
            .and_then(|v| v.get_item(1))
            .and_then(|v| v.extract::<String>())
            .map_err(|e| python_error(py, "libsumo.getVersion()", e))?;
        let sumo_home = py
            .import("os")
            .and_then(|os| os.getattr("environ"))
            .and_then(|env| env.call_method1("get", ("SUMO_HOME",)))
            .and_then(|home| home.extract::<Option<String>>())
            .map_err(|e| python_error(py, "os.environ", e))?;
        Ok(LibsumoInfo { file, version, sumo_home })
    })
}

/// The libsumo module, with the project environment set up first.
pub(super) fn import_libsumo(py: Python<'_>) -> Result<Bound<'_, PyModule>> {
    import_sumo_module(py, "libsumo")
}

/// The TraCI client module (`traci`, from the pinned SUMO packages), for `sumo-gui`.
pub(super) fn import_traci(py: Python<'_>) -> Result<Bound<'_, PyModule>> {
    import_sumo_module(py, "traci")
}

/// The `sumo-gui` program of the pinned SUMO package (`sumo.SUMO_HOME/bin/sumo-gui`).
pub(super) fn sumo_gui_program(py: Python<'_>) -> Result<String> {
    let home: String = import_sumo_module(py, "sumo")?
        .getattr("SUMO_HOME")
        .and_then(|h| h.str().map(|s| s.to_string()))
        .map_err(|e| python_error(py, "sumo.SUMO_HOME", e))?;
    let program = std::path::Path::new(&home).join("bin").join("sumo-gui");
    if !program.is_file() {
        return Err(Error::Python(format!("the SUMO package at {home} has no bin/sumo-gui; {SETUP_HINT}")));
    }
    Ok(program.display().to_string())
}

fn import_sumo_module<'py>(py: Python<'py>, name: &str) -> Result<Bound<'py, PyModule>> {
    let env = environment_in(py)?;
    py.import(name).map_err(|err| {
        if HOSTED.load(std::sync::atomic::Ordering::SeqCst) {
            return Error::Python(format!(
                "cannot import {name} ({}) in the Python at {}; install the pinned SUMO packages into it: pip install -r scripts/requirements.txt",
                exception_message(py, &err),
                env.prefix,
            ));
        }
        let looked: Vec<String> = env.probes.iter().map(ToString::to_string).collect();
        Error::Python(format!(
            "cannot import {name} ({}) in Python {} at {}; looked for the project environment in: {}; {SETUP_HINT}",
            exception_message(py, &err),
            env.version.split_whitespace().next().unwrap_or("?"),
            env.prefix,
            looked.join("; "),
        ))
    })
}

fn environment_in(py: Python<'_>) -> Result<&PythonEnvironment> {
    ENVIRONMENT.get_or_init(py, || set_up(py)).as_ref().map_err(|reason| Error::Python(reason.clone()))
}

fn set_up(py: Python<'_>) -> std::result::Result<PythonEnvironment, String> {
    let err = |what: &str, e: PyErr| format!("python {what}: {}", exception_message(py, &e));
    let sys = py.import("sys").map_err(|e| err("import sys", e))?;
    let get = |name: &str| -> std::result::Result<String, String> {
        sys.getattr(name).and_then(|v| v.str()).map(|v| v.to_string()).map_err(|e| err(name, e))
    };
    let (major, minor): (u32, u32) = sys
        .getattr("version_info")
        .and_then(|v| Ok((v.get_item(0)?.extract()?, v.get_item(1)?.extract()?)))
        .map_err(|e| err("sys.version_info", e))?;
    let mut environment = PythonEnvironment {
        executable: get("executable")?,
        version: get("version")?,
        prefix: get("prefix")?,
        site_packages: None,
        probes: Vec::new(),
    };
    if HOSTED.load(std::sync::atomic::Ordering::SeqCst) {
        return Ok(environment);
    }
    let python_dir = format!("python{major}.{minor}");
    for (source, path) in candidates() {
        if same_dir(&path, &environment.probes) {
            continue;
        }
        let status = match &path {
            None => VenvStatus::Unset,
            Some(_) if environment.site_packages.is_some() => VenvStatus::NotNeeded,
            Some(path) => match probe(path, &python_dir) {
                Ok(site_packages) => {
                    add_site_dir(py, &site_packages).map_err(|e| err("site.addsitedir", e))?;
                    environment.site_packages = Some(site_packages);
                    VenvStatus::Used
                }
                Err(status) => status,
            },
        };
        let probe = VenvProbe { source, path, status };
        if source == LANEGAME_VENV && probe.path.is_some() && probe.status != VenvStatus::Used {
            return Err(format!("{probe}; unset LANEGAME_VENV or point it at the environment made by scripts/setup.sh"));
        }
        environment.probes.push(probe);
    }
    Ok(environment)
}

const LANEGAME_VENV: &str = "$LANEGAME_VENV";

/// The candidate environments, in the order they are tried; a variable's path is `None` when
/// it is unset.
fn candidates() -> Vec<(&'static str, Option<PathBuf>)> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    let mut candidates = vec![(LANEGAME_VENV, var("LANEGAME_VENV")), ("$VIRTUAL_ENV", var("VIRTUAL_ENV"))];
    // `<repo>/.venv/bin/python` -> `<repo>/.venv`
    let build = Path::new(env!("LANEGAME_BUILD_PYTHON"))
        .parent()
        .filter(|bin| bin.file_name().is_some_and(|name| name == "bin"))
        .and_then(Path::parent);
    if let Some(build) = build {
        candidates.push(("build environment", Some(build.to_path_buf())));
    }
    // `<repo>/target/<profile>/lanegame` -> `<repo>/.venv`
    let exe = std::env::current_exe().ok();
    if let Some(repo) = exe.as_deref().and_then(Path::parent).and_then(Path::parent).and_then(Path::parent) {
        candidates.push(("next to the executable", Some(repo.join(".venv"))));
    }
    candidates
}

/// The site-packages of `venv` for `python_dir` (`pythonX.Y`), if it holds libsumo.
fn probe(venv: &Path, python_dir: &str) -> std::result::Result<PathBuf, VenvStatus> {
    if !venv.is_dir() {
        return Err(VenvStatus::Missing);
    }
    let site_packages = venv.join("lib").join(python_dir).join("site-packages");
    if !site_packages.is_dir() {
        let mut found: Vec<String> = std::fs::read_dir(venv.join("lib"))
            .into_iter()
            .flatten()
            .flatten()
            .filter_map(|entry| entry.file_name().into_string().ok())
            .filter(|name| name.starts_with("python"))
            .collect();
        found.sort();
        return Err(VenvStatus::VersionMismatch { running: python_dir.to_string(), found });
    }
    if !site_packages.join("libsumo").join("__init__.py").is_file() {
        return Err(VenvStatus::NoLibsumo);
    }
    Ok(site_packages)
}

/// Whether `path` is a directory that was already probed (by another name).
fn same_dir(path: &Option<PathBuf>, probes: &[VenvProbe]) -> bool {
    let canonical = |p: &Option<PathBuf>| p.as_ref().and_then(|p| p.canonicalize().ok());
    let this = canonical(path);
    this.is_some() && probes.iter().any(|probe| canonical(&probe.path) == this)
}

/// `site.addsitedir(dir)` (which also runs its `.pth` files), with the new entries moved to the
/// front of `sys.path` so that the environment wins over the base interpreter's packages, as in
/// an activated virtual environment.
fn add_site_dir(py: Python<'_>, dir: &Path) -> PyResult<()> {
    let path = py.import("sys")?.getattr("path")?.cast_into::<PyList>()?;
    let before = path.len();
    py.import("site")?.getattr("addsitedir")?.call1((dir,))?;
    let added = path.get_slice(before, path.len());
    path.del_slice(before, path.len())?;
    for (i, entry) in added.iter().enumerate() {
        path.insert(i, entry)?;
    }
    Ok(())
}

/// The message of a Python exception: `str(exception)`, or its type name when that is empty.
pub(super) fn exception_message(py: Python<'_>, err: &PyErr) -> String {
    let message = err.value(py).str().map(|s| s.to_string()).unwrap_or_default();
    if !message.trim().is_empty() {
        return message.trim().to_string();
    }
    err.get_type(py).name().map(|name| name.to_string()).unwrap_or_else(|_| "unknown Python exception".to_string())
}

/// A Python error in the interpreter set-up, naming what was being done.
fn python_error(py: Python<'_>, what: &str, err: PyErr) -> Error {
    Error::Python(format!("{what}: {}", exception_message(py, &err)))
}
