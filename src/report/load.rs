//! Reading run records from files and folders for a report: which files are records,
//! which are skipped with a warning, and which scenario versions may be pooled.
//!
//! A folder is searched recursively for `*.json` files, in name order. Names starting
//! with `.` (temporary files of atomic writes, hidden folders), sweep manifests
//! (`sweep.json`) and report summaries (`summary.json`) are ignored silently, other JSON files that are not records (no
//! `record_format`) with one warning counting them; a byte-order mark before a record is
//! allowed; traces (`*.trace.jsonl`) are read later, next to their records. A file that is not valid
//! JSON, a record of another format, or a record that does not parse is skipped with a
//! warning naming it, and so is a second record of a run already read. Records of an
//! older format are refused rather than read with parts missing: format 3 added the
//! classified ego collisions (`outcome.ego_collisions`), which every report table of
//! collisions uses.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::experiment::record::RECORD_FORMAT;
use crate::experiment::{RunRecord, RunStatus};
use crate::{Error, Result};

/// Whether records of one scenario with different versions (or digests) may meet in
/// one report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VersionPolicy {
    /// Refuse: an error naming both versions and where they came from.
    #[default]
    Refuse,
    /// Accept, and keep each version in groups of its own, labelled.
    Separate,
}

/// A record and the file it was read from.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedRun {
    /// The record file.
    pub path: PathBuf,
    /// The record.
    pub record: RunRecord,
}

impl LoadedRun {
    /// The run's name: the record's file name without `.json`.
    #[must_use]
    pub fn name(&self) -> String {
        self.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
    }

    /// Where its optional trace would be: `<name>.trace.jsonl` beside the record.
    #[must_use]
    pub fn trace_path(&self) -> PathBuf {
        self.path.with_file_name(format!("{}.trace.jsonl", self.name()))
    }
}

/// The records of a report and what was wrong with the rest.
#[derive(Debug, Clone, Default)]
pub struct Loaded {
    /// The inputs, as given.
    pub inputs: Vec<PathBuf>,
    /// Every record read, in input then file-name order.
    pub runs: Vec<LoadedRun>,
    /// Files that looked like records but were not used, each with the reason.
    pub skipped: Vec<(PathBuf, String)>,
    /// Everything to tell the user (one line each, without the `warning:` prefix).
    pub warnings: Vec<String>,
}

/// What a candidate file turned out to be.
enum Candidate {
    Record(Box<RunRecord>),
    NotRecord,
    Bad(String),
}

/// Read the run records under `inputs` (folders, searched recursively, or files).
///
/// Errors: an input that cannot be read, no record at all, or (with
/// [`VersionPolicy::Refuse`]) one scenario in several versions.
pub fn load(inputs: &[PathBuf], versions: VersionPolicy) -> Result<Loaded> {
    let mut loaded = Loaded { inputs: inputs.to_vec(), ..Loaded::default() };
    let mut files_seen = BTreeSet::new();
    let mut empty = vec![];
    let mut not_records = vec![];
    for input in inputs {
        let is_dir = std::fs::metadata(input).map_err(|e| Error::io(input, e))?.is_dir();
        let files = if is_dir { json_files(input)? } else { vec![input.clone()] };
        let before = loaded.runs.len();
        for file in files {
            if !files_seen.insert(std::fs::canonicalize(&file).unwrap_or_else(|_| file.clone())) {
                continue;
            }
            match read_candidate(&file) {
                Candidate::Record(record) => loaded.runs.push(LoadedRun { path: file, record: *record }),
                Candidate::NotRecord if !is_dir => {
                    loaded.warnings.push(format!("{} is not a run record (no `record_format`); ignored", file.display()))
                }
                // A sweep's manifest and a report's summary beside the runs are expected; any
                // other JSON is counted.
                Candidate::NotRecord if file.file_name().is_some_and(|n| n == "sweep.json" || n == "summary.json") => {}
                Candidate::NotRecord => not_records.push(file),
                Candidate::Bad(reason) => loaded.skip(file, reason),
            }
        }
        if loaded.runs.len() == before {
            empty.push(input.display().to_string());
        }
    }
    if loaded.runs.is_empty() {
        let mut message = format!("no run records under {}", empty.join(", "));
        if !loaded.skipped.is_empty() {
            let bad: Vec<String> = loaded.skipped.iter().map(|(p, why)| format!("{}: {why}", p.display())).collect();
            message.push_str(&format!("; skipped {}", bad.join("; ")));
        }
        return Err(Error::invalid("report input", message));
    }
    for input in empty {
        loaded.warnings.push(format!("no run records under {input}"));
    }
    if let Some(first) = not_records.first() {
        loaded.warnings.push(format!(
            "{} JSON file(s) are not run records (no `record_format`) and were ignored, e.g. {}",
            not_records.len(),
            first.display()
        ));
    }
    loaded.drop_repeated_runs();
    if versions == VersionPolicy::Refuse {
        check_single_version(&loaded.runs)?;
    }
    Ok(loaded)
}

impl Loaded {
    fn skip(&mut self, path: PathBuf, reason: String) {
        self.warnings.push(format!("skipped {}: {reason}", path.display()));
        self.skipped.push((path, reason));
    }

    /// Keep the first record of each run (scenario, backend, strategy, parameters,
    /// seed): a second one, e.g. from overlapping shards, would count a run twice.
    fn drop_repeated_runs(&mut self) {
        let mut first: BTreeMap<String, PathBuf> = BTreeMap::new();
        let mut kept = Vec::with_capacity(self.runs.len());
        for run in std::mem::take(&mut self.runs) {
            let r = &run.record;
            let identity = serde_json::to_string(&(
                &r.scenario.name,
                r.scenario.version,
                &r.scenario.digest,
                &r.backend,
                &r.strategy,
                &r.parameters,
                r.seed,
            ))
            .expect("record fields serialise");
            match first.get(&identity) {
                Some(earlier) => {
                    let reason = format!("the same run (strategy {}, seed {}) as {}; counted once", r.strategy, r.seed, earlier.display());
                    self.skip(run.path, reason);
                }
                None => {
                    first.insert(identity, run.path.clone());
                    kept.push(run);
                }
            }
        }
        self.runs = kept;
    }
}

/// Every `*.json` file under `dir`, skipping names that start with `.`, in name order.
fn json_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut entries: Vec<_> =
        std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?.collect::<std::io::Result<_>>().map_err(|e| Error::io(dir, e))?;
    entries.sort_by_key(std::fs::DirEntry::file_name);
    let mut files = vec![];
    for entry in entries {
        let path = entry.path();
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let kind = entry.file_type().map_err(|e| Error::io(&path, e))?;
        if kind.is_dir() {
            files.extend(json_files(&path)?);
        } else if path.extension().is_some_and(|e| e == "json") && path.is_file() {
            files.push(path);
        }
    }
    Ok(files)
}

/// Read one file that may be a record.
fn read_candidate(path: &Path) -> Candidate {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return Candidate::Bad(e.to_string()),
    };
    // A byte-order mark (some editors write one) is not part of the JSON.
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let value: serde_json::Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => return Candidate::Bad(format!("not valid JSON: {e}")),
    };
    let Some(format) = value.get("record_format") else {
        return Candidate::NotRecord;
    };
    if format.as_u64() != Some(u64::from(RECORD_FORMAT)) {
        let older = format.as_u64().is_some_and(|f| f < u64::from(RECORD_FORMAT));
        let hint = if older { " (older records lack the collision taxonomy, `outcome.ego_collisions`: run them again)" } else { "" };
        return Candidate::Bad(format!("record format {format}, but this lanegame reads format {RECORD_FORMAT}{hint}"));
    }
    match serde_json::from_str::<RunRecord>(text) {
        Ok(r) if r.status == RunStatus::Completed && (r.outcome.is_none() || r.measures.is_none()) => {
            Candidate::Bad("a completed run without outcome or measures".into())
        }
        Ok(r) => Candidate::Record(Box::new(r)),
        Err(e) => Candidate::Bad(format!("not a valid run record: {e}")),
    }
}

/// An error when one scenario name comes in several versions or digests.
fn check_single_version(runs: &[LoadedRun]) -> Result<()> {
    let mut first: BTreeMap<&str, (u32, &str, &Path)> = BTreeMap::new();
    for run in runs {
        let s = &run.record.scenario;
        let (version, digest, path) = *first.entry(&s.name).or_insert((s.version, &s.digest, &run.path));
        if (version, digest) != (s.version, s.digest.as_str()) {
            let folder = |p: &Path| p.parent().map_or_else(|| ".".into(), |d| d.display().to_string());
            return Err(Error::invalid(
                "report input",
                format!(
                    "records of scenario `{}` come from different scenario versions: version {version} (digest {digest}) under {} and version {} (digest {}) under {}; report them separately, or allow mixed versions (--allow-mixed-versions) to group them apart",
                    s.name,
                    folder(path),
                    s.version,
                    s.digest,
                    folder(&run.path)
                ),
            ));
        }
    }
    Ok(())
}
