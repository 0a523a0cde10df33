//! `doctor`: report the Python, libpython, libsumo and SUMO_HOME in use, and what to do when
//! something is missing.

use crate::sim::sumo::{self, PythonEnvironment};

/// Arguments of `doctor`.
#[derive(Debug, clap::Args)]
pub struct DoctorArgs {}

/// Run `doctor`: exit code 0 when everything is in place, 1 otherwise.
pub fn run(_args: &DoctorArgs) -> anyhow::Result<i32> {
    let mut problems: Vec<String> = Vec::new();
    match sumo::environment() {
        Ok(env) => {
            report_python(&env, &mut problems);
            report_libsumo(&mut problems);
        }
        Err(err) => problems.push(err.to_string()),
    }
    if problems.is_empty() {
        println!("doctor: everything lanegame needs is in place");
        return Ok(0);
    }
    for problem in &problems {
        println!("problem: {problem}");
    }
    Ok(1)
}

/// Print where libsumo comes from, noting what is wrong.
fn report_libsumo(problems: &mut Vec<String>) {
    println!("libsumo");
    match sumo::libsumo_info() {
        Ok(info) => {
            println!("  module:        {}", info.file);
            println!("  version:       {}", info.version);
            match info.sumo_home {
                Some(home) => println!("  SUMO_HOME:     {home}"),
                None => problems.push(
                    "SUMO_HOME is unset and libsumo found no sumo data package to set it from: \
                     run scripts/setup.sh"
                        .to_string(),
                ),
            }
        }
        Err(err) => {
            println!("  not importable");
            problems.push(err.to_string());
        }
    }
}

/// Print the interpreter and environment, noting what is wrong.
fn report_python(env: &PythonEnvironment, problems: &mut Vec<String>) {
    println!("Python");
    println!("  executable:    {}", env.executable);
    println!("  version:       {}", env.version.replace('\n', " "));
    println!("  sys.prefix:    {}", env.prefix);
    match loaded_libpython() {
        Some(lib) => {
            println!("  libpython:     {lib}");
            if !lib.starts_with(&env.prefix) {
                problems.push(format!(
                    "the loader picked {lib}, not the libpython under sys.prefix {}: rebuild with \
                     `cargo build --release` (build.rs adds an rpath to the right one)",
                    env.prefix
                ));
            }
        }
        None => println!("  libpython:     unknown (no libpython in /proc/self/maps)"),
    }
    for name in sumo::IGNORED_VARIABLES {
        match sumo::ignored_variables().iter().find(|(n, _)| n == name) {
            Some((_, value)) => {
                println!("  {name}:{:pad$}{value:?} ignored (lanegame runs its interpreter from its own home)", "", pad = 14 - name.len())
            }
            None => println!("  {name}:{:pad$}unset", "", pad = 14 - name.len()),
        }
    }
    for (name, value) in sumo::ignored_variables().iter().filter(|(n, _)| !sumo::IGNORED_VARIABLES.contains(&n.as_str())) {
        println!("  {name}: {value:?} ignored (lanegame ignores every {}* variable, as `python -E` does)", sumo::IGNORED_PREFIX);
    }
    println!("Project environment");
    match &env.site_packages {
        Some(dir) => println!("  site-packages: {} (added to sys.path)", dir.display()),
        None => println!("  site-packages: none found"),
    }
    for (i, probe) in env.probes.iter().enumerate() {
        let label = if i == 0 { "  looked in:     " } else { "                 " };
        println!("{label}{probe}");
    }
}

/// The libpython mapped into this process, from `/proc/self/maps` (Linux).
fn loaded_libpython() -> Option<String> {
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines()
        .filter_map(|line| line.split_whitespace().nth(5))
        .find(|path| path.rsplit('/').next().is_some_and(|name| name.starts_with("libpython")))
        .map(str::to_string)
}
