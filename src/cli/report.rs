//! `report`: read run records from folders and write tables and plots.
//!
//! Exit codes: 0 when every record was read; 2 when the report was written but some
//! files that looked like records were skipped (each named in a `warning:` line);
//! 1 on an error (no records, mixed scenario versions, unreadable input or output).

use std::path::PathBuf;

use crate::report::{self, Options, VersionPolicy};

/// Arguments of `report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Folders (searched recursively) or files of run records.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Where to write the report.
    #[arg(long, default_value = "out/report")]
    pub out: PathBuf,
    /// The record whose belief history to plot (default: the first adaptive record
    /// with a neighbour that got belief updates).
    #[arg(long, value_name = "FILE")]
    pub belief_run: Option<PathBuf>,
    /// The seed of the snapshot plot (default: the smallest seed with traces of two
    /// strategies).
    #[arg(long, value_name = "N")]
    pub snapshot_seed: Option<u64>,
    /// Accept records of one scenario in several versions, grouped apart and labelled.
    #[arg(long)]
    pub allow_mixed_versions: bool,
}

/// Run `report`.
pub fn run(args: &ReportArgs) -> anyhow::Result<i32> {
    let versions = if args.allow_mixed_versions { VersionPolicy::Separate } else { VersionPolicy::Refuse };
    let options = Options { belief_run: args.belief_run.clone(), snapshot_seed: args.snapshot_seed };
    report_on(&args.inputs, &args.out, &options, versions)
}

/// Report on the records under `inputs` into `out`: print the tables, write the files,
/// and return the exit code (shared with `compare`).
pub fn report_on(inputs: &[PathBuf], out: &std::path::Path, options: &Options, versions: VersionPolicy) -> anyhow::Result<i32> {
    let loaded = report::load(inputs, versions)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let summary = report::summarise(&loaded);
    print!("{}", summary.table_text());
    let written = report::write(&summary, &loaded, out, options)?;
    for w in &written.warnings {
        eprintln!("warning: {w}");
    }
    for n in &written.notes {
        println!("note: {n}");
    }
    println!("wrote:");
    for f in &written.files {
        println!("  {}", f.display());
    }
    if loaded.skipped.is_empty() {
        Ok(0)
    } else {
        eprintln!("warning: {} file(s) skipped; the report covers the other {} records", loaded.skipped.len(), loaded.runs.len());
        Ok(2)
    }
}
