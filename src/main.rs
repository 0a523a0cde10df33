//! The `lanegame` command: parse arguments, run, map an error to a one-line message and exit code.

fn main() {
    std::process::exit(lanegame::cli::main());
}
