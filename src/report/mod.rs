//! Reports over run records (DESIGN section 9): aggregates per strategy with 95 %
//! Wilson intervals, tables, plots.
//!
//! Three steps, usable on their own (`compare` runs them on its fresh records):
//! [`load`] reads records from folders and files, skipping bad ones with a warning;
//! [`summarise`] groups them by scenario, backend, parameters and strategy and
//! aggregates each group; [`write()`] writes `summary.json`, `runs.csv`, `tables.md` and
//! the PNG plots, every file atomically.
//!
//! ```no_run
//! use lanegame::report::{self, Options, VersionPolicy};
//! let loaded = report::load(&["out/sweep".into()], VersionPolicy::Refuse)?;
//! let summary = report::summarise(&loaded);
//! print!("{}", summary.table_text());
//! let written = report::write(&summary, &loaded, "out/report".as_ref(), &Options::default())?;
//! # Ok::<(), lanegame::Error>(())
//! ```

mod collisions;
mod load;
mod plots;
pub mod stats;
mod summary;
mod tables;

use std::path::{Path, PathBuf};

pub use collisions::{CollisionCounts, KindCount, PhaseCount};
pub use load::{Loaded, LoadedRun, VersionPolicy, load};
pub use summary::{Group, GroupKey, PooledClassifier, SUMMARY_FORMAT, Summary, neighbour_scores, summarise};
pub use tables::runs_csv;

use crate::experiment::RunRecord;
use crate::experiment::record::write_atomic;
use crate::{Error, Result};

/// Choices of [`write()`].
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The record whose beliefs to plot (default: the first adaptive record with a
    /// neighbour that got belief updates).
    pub belief_run: Option<PathBuf>,
    /// The seed of the snapshots (default: the smallest with traces of two strategies).
    pub snapshot_seed: Option<u64>,
}

impl Options {
    /// Plot the beliefs of this record.
    #[must_use]
    pub fn with_belief_run(mut self, record: impl Into<PathBuf>) -> Self {
        self.belief_run = Some(record.into());
        self
    }

    /// Draw the snapshots of this seed.
    #[must_use]
    pub fn with_snapshot_seed(mut self, seed: u64) -> Self {
        self.snapshot_seed = Some(seed);
        self
    }
}

/// What [`write()`] wrote, and what it did not draw and why.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Written {
    /// Every file written, in order.
    pub files: Vec<PathBuf>,
    /// Plots not drawn because the records hold nothing for them.
    pub notes: Vec<String>,
    /// Problems met on the way (an unreadable trace, a requested seed without traces).
    pub warnings: Vec<String>,
}

impl Written {
    fn file(&mut self, path: PathBuf, bytes: &[u8]) -> Result<()> {
        write_atomic(&path, bytes)?;
        self.files.push(path);
        Ok(())
    }
}

/// Why no ROC curve was drawn; when the ego believed things of neighbours whose types have no
/// ground truth at all (a user's own config), say which types and how to give them one.
fn unscored_note(loaded: &Loaded) -> String {
    let mut untyped = std::collections::BTreeSet::new();
    let mut known = false;
    for r in &loaded.runs {
        for b in r.record.beliefs.values().filter(|b| b.updates >= 1) {
            match r.record.level0_truth(&b.kind) {
                Some(_) => known = true,
                None => {
                    untyped.insert(b.kind.as_str());
                }
            }
        }
    }
    if known || untyped.is_empty() {
        return "no strategy scored neighbours of both classes (level-0-like, level-1-like): no roc.png".into();
    }
    let types: Vec<&str> = untyped.into_iter().collect();
    format!(
        "no neighbour's type has a ground truth (types seen: {}), so the classifier is not scored and there is no roc.png: \
         truth is known for the bundled `aggressive` and `cautious` types, level-k drivers, and the types a scenario's \
         `sumo.driver_levels` maps (docs/own-network.md)",
        types.join(", ")
    )
}

/// Write the report of `summary` (made from `loaded`) into `out_dir`.
pub fn write(summary: &Summary, loaded: &Loaded, out_dir: &Path, options: &Options) -> Result<Written> {
    let belief_run = match &options.belief_run {
        Some(path) => Some(LoadedRun { path: path.clone(), record: RunRecord::read(path)? }),
        None => plots::belief::default_run(&loaded.runs).cloned(),
    };
    crate::experiment::record::create_folder(out_dir)?;
    let mut w = Written::default();
    let json = serde_json::to_string_pretty(summary).map_err(|e| Error::invalid("summary.json", e.to_string()))?;
    w.file(out_dir.join("summary.json"), json.as_bytes())?;
    w.file(out_dir.join("runs.csv"), &tables::runs_csv(loaded)?)?;
    w.file(out_dir.join("tables.md"), summary.table_markdown().as_bytes())?;

    let swept = plots::rates::swept_parameters(summary);
    if swept.is_empty() {
        w.notes.push("no parameter takes several numeric values: no rates_vs_<parameter>.png".into());
    }
    for param in &swept {
        let path = out_dir.join(plots::rates::file_name(param));
        plots::rates::draw(summary, param, &path)?;
        w.files.push(path);
    }
    let collision_plots = [
        ("collision_kinds.png", plots::collisions::draw_kinds as fn(&Summary, &Path) -> Result<bool>),
        ("collision_phases.png", plots::collisions::draw_phases),
    ];
    let mut undrawn = vec![];
    for (name, draw) in collision_plots {
        let path = out_dir.join(name);
        if draw(summary, &path)? {
            w.files.push(path);
        } else {
            undrawn.push(name);
        }
    }
    if !undrawn.is_empty() {
        w.notes.push(format!("no ego collision: no {}", undrawn.join(" or ")));
    }
    let path = out_dir.join("lane_change_distance.png");
    if plots::distance::draw(summary, loaded, &path)? {
        w.files.push(path);
    } else {
        w.notes.push("no run changed lanes: no lane_change_distance.png".into());
    }
    match belief_run {
        Some(run) if run.record.beliefs.is_empty() => {
            w.warnings
                .push(format!("{} holds no belief history (no neighbour seen, or SUMO drove the ego): no belief plot", run.path.display()));
        }
        Some(run) => {
            let path = out_dir.join(plots::belief::file_name(&run));
            plots::belief::draw(&run, &path)?;
            w.files.push(path);
        }
        None => w.notes.push("no adaptive run whose neighbours got belief updates: no belief plot (choose one with --belief-run)".into()),
    }
    match plots::snapshots::choose(loaded, options.snapshot_seed, &mut w.warnings) {
        Some(mut choice) => {
            let path = out_dir.join("snapshots.png");
            plots::snapshots::draw(summary, &mut choice, &path)?;
            w.files.push(path);
        }
        None => {
            let why = "traces (*.trace.jsonl) of at least two of nominal, adaptive and robust";
            match options.snapshot_seed {
                Some(seed) => w.warnings.push(format!("seed {seed} has no {why}: no snapshots.png")),
                None => w.notes.push(format!("no seed has {why}: no snapshots.png")),
            }
        }
    }
    let path = out_dir.join("roc.png");
    if plots::roc::draw(summary, &path)? {
        w.files.push(path);
    } else {
        w.notes.push(unscored_note(loaded));
    }
    Ok(w)
}
