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
    report_on(&args.inputs, &args.out, &options, versions, false)
}

/// Report on the records under `inputs` into `out`: print the tables (with `compact`, only
/// the key columns in at most [`TERMINAL_COLUMNS`]; the rest is in `tables.md`), write the
/// files, and return the exit code (shared with `compare`).
pub fn report_on(
    inputs: &[PathBuf],
    out: &std::path::Path,
    options: &Options,
    versions: VersionPolicy,
    compact: bool,
) -> anyhow::Result<i32> {
    let loaded = report::load(inputs, versions)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let summary = report::summarise(&loaded);
    if compact {
        print!("{}", compact_table(&summary));
        println!("{COMPACT_LEGEND}");
        println!("all columns: {}", out.join("tables.md").display());
    } else {
        print!("{}", summary.table_text());
    }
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

/// Write a fresh report of the records under `inputs` as the folder `out`, quietly: into a
/// temporary folder beside it, which then replaces `out` whole (so that no plot of an earlier
/// report stays behind), keeping the `README.md` a study's discussion lives in.
pub fn report_replacing(inputs: &[PathBuf], out: &std::path::Path) -> anyhow::Result<i32> {
    let loaded = report::load(inputs, VersionPolicy::Refuse)?;
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    crate::experiment::record::create_folder(parent)?;
    let fresh = tempfile::Builder::new().prefix(".report-").tempdir_in(parent).map_err(|e| crate::Error::io(parent, e))?;
    let written = report::write(&report::summarise(&loaded), &loaded, fresh.path(), &Options::default())?;
    for w in written.warnings.iter().chain(loaded.warnings.iter()) {
        eprintln!("warning: {w}");
    }
    let readme = out.join("README.md");
    if readme.is_file() {
        std::fs::copy(&readme, fresh.path().join("README.md")).map_err(|e| crate::Error::io(&readme, e))?;
    }
    std::fs::set_permissions(fresh.path(), std::os::unix::fs::PermissionsExt::from_mode(0o755))
        .map_err(|e| crate::Error::io(fresh.path(), e))?;
    let fresh = fresh.keep();
    if out.exists() {
        let old = tempfile::Builder::new().prefix(".old-report-").tempdir_in(parent).map_err(|e| crate::Error::io(parent, e))?;
        std::fs::rename(out, old.path().join("old")).map_err(|e| crate::Error::io(out, e))?;
    }
    std::fs::rename(&fresh, out).map_err(|e| crate::Error::io(out, e))?;
    Ok(if loaded.skipped.is_empty() { 0 } else { 2 })
}

/// The width of `compare`'s terminal table.
pub const TERMINAL_COLUMNS: usize = 100;

/// A rate as `21.0 [13.9, 30.2]` (percent), or `-`.
fn rate_cell(r: &report::stats::Rate) -> String {
    r.ci95.map_or("-".into(), |i| format!("{:.1} [{:.1}, {:.1}]", 100.0 * i.estimate, 100.0 * i.low, 100.0 * i.high))
}

/// `text` cut to `n` characters, the last one `~` when cut.
fn cut(text: &str, n: usize) -> String {
    if text.chars().count() <= n {
        text.to_string()
    } else {
        let mut s: String = text.chars().take(n.saturating_sub(1)).collect();
        s.push('~');
        s
    }
}

/// What the compact table's last columns are: not the same statistic as `tables.md`'s
/// "mean speed km/h", the mean over runs.
pub const COMPACT_LEGEND: &str = "LC m, LC s, gap m, km/h: medians over runs (km/h: of each run's mean speed; tables.md: their mean)";

/// The key columns of the strategy tables, a block per scenario, backend and parameter set,
/// every line at most [`TERMINAL_COLUMNS`] characters: strategy, completed runs, collision
/// and lane-change rates with their 95 % intervals, and the medians of lane-change distance
/// and time, minimum gap and mean speed.
#[must_use]
pub fn compact_table(summary: &report::Summary) -> String {
    let header = ["strategy", "runs", "collision % [95% CI]", "lane change % [95% CI]", "LC m", "LC s", "gap m", "km/h"];
    let median =
        |s: Option<&report::stats::Spread>, scale: f64, digits: usize| s.map_or("-".into(), |s| format!("{:.digits$}", s.median * scale));
    let mut blocks: Vec<(String, Vec<[String; 8]>, Vec<String>)> = Vec::new();
    for (i, g) in summary.groups.iter().enumerate() {
        if i == 0 || !summary.groups[i - 1].key.same_block(&g.key) {
            blocks.push((summary.block_label(&g.key), vec![], vec![]));
        }
        let (_, rows, notes) = blocks.last_mut().expect("a block was just started");
        let runs = if g.completed == g.runs { g.runs.to_string() } else { format!("{}/{}", g.completed, g.runs) };
        rows.push([
            cut(&g.key.strategy, 12),
            runs,
            rate_cell(&g.collision),
            rate_cell(&g.lane_change),
            median(g.lane_change_distance_m.as_ref(), 1.0, 1),
            median(g.lane_change_time_s.as_ref(), 1.0, 1),
            median(g.min_gap_m.as_ref(), 1.0, 2),
            median(g.mean_speed_mps.as_ref(), 3.6, 1),
        ]);
        if g.completed < g.runs {
            let mut note = format!("{}: {} of {} runs completed", g.key.strategy, g.completed, g.runs);
            if g.ego_not_inserted > 0 {
                note.push_str(&format!("; ego not inserted in {}", g.ego_not_inserted));
            }
            if let Some(e) = &g.first_error {
                note.push_str(&format!("; {} failed (first error: {e})", g.failed));
            }
            notes.push(note);
        }
    }
    let mut s = String::new();
    for (k, (title, rows, notes)) in blocks.iter().enumerate() {
        if k > 0 {
            s.push('\n');
        }
        s.push_str(&cut(title, TERMINAL_COLUMNS));
        s.push('\n');
        let widths: Vec<usize> =
            (0..header.len()).map(|i| rows.iter().map(|r| r[i].chars().count()).chain([header[i].len()]).max().unwrap_or(0)).collect();
        let line = |cells: Vec<&str>| {
            let padded: Vec<String> = cells
                .iter()
                .zip(&widths)
                .enumerate()
                .map(|(i, (c, w))| if i == 0 { format!("{c:<w$}") } else { format!("{c:>w$}") })
                .collect();
            format!("  {}\n", cut(padded.join("  ").trim_end(), TERMINAL_COLUMNS - 2))
        };
        s.push_str(&line(header.to_vec()));
        for r in rows {
            s.push_str(&line(r.iter().map(String::as_str).collect()));
        }
        for n in notes {
            s.push_str(&format!("  {}\n", cut(n, TERMINAL_COLUMNS - 2)));
        }
    }
    s
}
