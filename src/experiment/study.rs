//! Sweep files: one sweep, or a study of named sweeps and the reports made from them, so that
//! an experiment is data that `lanegame sweep FILE` runs as it is.
//!
//! A plain sweep file gives `scenario`, `backend`, `strategies`, `seeds`, `trace_seeds` and a
//! `[grid]`. A study adds `[[sweep]]` entries, each with a `name` and any of those fields,
//! which override the top level's (a `grid` entry's fields are added to the top level's
//! grid, replacing a field of the same name; record names list the fields in name order);
//! each named sweep runs into its own folder
//! `<out>/<name>/`. `[[report]]` entries (`out`, relative to the file, and the `sweeps` they
//! cover, default all) are written once every run is done. `[summary]` is free-form data for
//! the scripts that summarise a study (`scripts/lib/summaries.py`); lanegame does not read it.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::naming::MAX_FILE_PART;
use super::run::Backend;
use super::sweep::{Axis, Seeds, Sweep};
use crate::config::parse_toml;
use crate::{Error, Result};

/// Seeds whose runs write traces: a list, or `"all"` of the sweep's seeds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TraceSeeds {
    /// Every seed of the sweep.
    All,
    /// These seeds.
    List(Vec<u64>),
}

impl<'de> Deserialize<'de> for TraceSeeds {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            List(Vec<u64>),
            Word(String),
        }
        match Raw::deserialize(deserializer)
            .map_err(|_| serde::de::Error::custom("expected a list of seeds (whole numbers >= 0) or \"all\""))?
        {
            Raw::List(v) => Ok(TraceSeeds::List(v)),
            Raw::Word(w) if w == "all" => Ok(TraceSeeds::All),
            Raw::Word(w) => Err(serde::de::Error::custom(format!("`{w}`: expected a list of seeds or \"all\""))),
        }
    }
}

impl TraceSeeds {
    /// The traced seeds among `seeds`.
    #[must_use]
    pub fn resolve(&self, seeds: &[u64]) -> Vec<u64> {
        match self {
            TraceSeeds::All => seeds.to_vec(),
            TraceSeeds::List(v) => v.clone(),
        }
    }
}

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    scenario: Option<PathBuf>,
    backend: Option<Backend>,
    strategies: Option<Vec<String>>,
    seeds: Option<Seeds>,
    trace_seeds: Option<TraceSeeds>,
    #[serde(default)]
    grid: toml::Table,
    #[serde(default)]
    sweep: Vec<SweepEntry>,
    #[serde(default)]
    report: Vec<ReportEntry>,
    #[serde(default)]
    #[allow(dead_code, reason = "read by the scripts that summarise a study, not by lanegame")]
    summary: toml::Table,
}

/// One `[[sweep]]` of a study.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepEntry {
    name: String,
    scenario: Option<PathBuf>,
    backend: Option<Backend>,
    strategies: Option<Vec<String>>,
    seeds: Option<Seeds>,
    trace_seeds: Option<TraceSeeds>,
    #[serde(default)]
    grid: toml::Table,
}

/// One `[[report]]` of a study.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReportEntry {
    out: PathBuf,
    sweeps: Option<Vec<String>>,
}

/// True for a name that is safe as one folder: ASCII letters, digits and `._+-`, not
/// starting with `.` or `-`, at most [`MAX_FILE_PART`] bytes.
fn is_folder_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= MAX_FILE_PART
        && !name.starts_with(['.', '-'])
        && name.chars().all(|c| c.is_ascii_alphanumeric() || "._+-".contains(c))
}

/// `dir/p` with each `name/..` pair removed, so that records and messages name
/// `sumo_nets/x.toml` rather than `experiments/../sumo_nets/x.toml`.
fn joined(dir: &Path, p: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in dir.join(p).components() {
        match c {
            Component::ParentDir if matches!(out.components().next_back(), Some(Component::Normal(_))) => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    if out.as_os_str().is_empty() { PathBuf::from(".") } else { out }
}

/// One sweep of a sweep file, checked.
#[derive(Debug, Clone)]
pub struct NamedSweep {
    /// Its name in a study (`None` for a plain sweep file): the folder under the study's output.
    pub name: Option<String>,
    /// The sweep.
    pub sweep: Sweep,
    /// Seeds whose runs write traces, as the file gives them.
    pub trace_seeds: Option<Vec<u64>>,
}

impl NamedSweep {
    /// The sweep's folder under the study's output folder `out`.
    #[must_use]
    pub fn folder(&self, out: &Path) -> PathBuf {
        self.name.as_ref().map_or_else(|| out.to_path_buf(), |n| out.join(n))
    }
}

/// A report a study writes: the records of some of its sweeps, into a folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StudyReport {
    /// The report's folder (resolved against the sweep file's folder).
    pub out: PathBuf,
    /// The sweeps whose records it covers, by index into [`Study::sweeps`].
    pub sweeps: Vec<usize>,
}

/// A sweep file, checked: every sweep and report, validated before any run starts.
#[derive(Debug, Clone)]
pub struct Study {
    /// The sweeps, in file order.
    pub sweeps: Vec<NamedSweep>,
    /// The reports, in file order.
    pub reports: Vec<StudyReport>,
}

impl Study {
    /// Read and check a sweep file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let label = path.display().to_string();
        let file: SweepFile = parse_toml(&text, &label)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let top = SweepEntry {
            name: String::new(),
            scenario: file.scenario.clone(),
            backend: file.backend,
            strategies: file.strategies.clone(),
            seeds: file.seeds.clone(),
            trace_seeds: file.trace_seeds.clone(),
            grid: toml::Table::new(),
        };
        let entries: Vec<(Option<String>, SweepEntry)> = if file.sweep.is_empty() {
            vec![(None, top.clone())]
        } else {
            let mut names = std::collections::BTreeSet::new();
            let mut out = Vec::new();
            for (i, e) in file.sweep.iter().enumerate() {
                let field = format!("sweep[{i}].name");
                if !is_folder_name(&e.name) {
                    return Err(Error::config(
                        &label,
                        field,
                        format!("`{}` is not a folder name: use letters, digits and `._+-`, not starting with `.` or `-`", e.name),
                    ));
                }
                if !names.insert(e.name.clone()) {
                    return Err(Error::config(&label, field, format!("`{}` names two sweeps; name each once", e.name)));
                }
                out.push((Some(e.name.clone()), e.clone()));
            }
            out
        };
        let mut sweeps = Vec::new();
        for (name, e) in entries {
            let at = |field: &str| name.as_ref().map_or_else(|| field.to_string(), |n| format!("sweep `{n}`: {field}"));
            let missing = |field: &str| Error::config(&label, at(field), "missing: give it at the top level or in the sweep");
            let scenario = e.scenario.as_ref().or(top.scenario.as_ref()).ok_or_else(|| missing("scenario"))?;
            let strategies = e.strategies.as_ref().or(top.strategies.as_ref()).ok_or_else(|| missing("strategies"))?;
            let seeds = e.seeds.as_ref().or(top.seeds.as_ref()).ok_or_else(|| missing("seeds"))?;
            let backend = e.backend.or(top.backend).unwrap_or(Backend::Sumo);
            let mut grid = file.grid.clone();
            grid.extend(e.grid.clone());
            let axes = grid
                .iter()
                .map(|(field, values)| Axis {
                    field: field.clone(),
                    values: match values {
                        toml::Value::Array(a) => a.iter().map(ToString::to_string).collect(),
                        other => vec![other.to_string()],
                    },
                })
                .collect();
            let origin = format!("{label} {}", name.as_ref().map_or_else(|| "[grid]".to_string(), |n| format!("sweep `{n}` grid")));
            let sweep = Sweep::new(&joined(dir, scenario), backend, strategies, seeds, axes, &origin)?;
            let trace_seeds = e.trace_seeds.as_ref().or(top.trace_seeds.as_ref()).map(|t| t.resolve(&sweep.seeds));
            sweeps.push(NamedSweep { name, sweep, trace_seeds });
        }
        let mut reports = Vec::new();
        for (i, r) in file.report.iter().enumerate() {
            let indices = match &r.sweeps {
                None => (0..sweeps.len()).collect(),
                Some(names) if names.is_empty() => {
                    return Err(Error::config(
                        &label,
                        format!("report[{i}].sweeps"),
                        "empty: name at least one sweep, or leave it out for all",
                    ));
                }
                Some(names) => names
                    .iter()
                    .map(|n| {
                        sweeps.iter().position(|s| s.name.as_deref() == Some(n.as_str())).ok_or_else(|| {
                            Error::config(
                                &label,
                                format!("report[{i}].sweeps"),
                                format!("`{n}` is not the name of a [[sweep]] of this file"),
                            )
                        })
                    })
                    .collect::<Result<Vec<_>>>()?,
            };
            reports.push(StudyReport { out: joined(dir, &r.out), sweeps: indices });
        }
        Ok(Study { sweeps, reports })
    }

    /// True when the file has named sweeps (each runs into a folder of its own).
    #[must_use]
    pub fn is_study(&self) -> bool {
        self.sweeps.iter().any(|s| s.name.is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn study(text: &str) -> Result<Study> {
        let dir = tempfile::tempdir().unwrap();
        let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios");
        let path = dir.path().join("study.toml");
        std::fs::write(&path, text.replace("SCENARIOS", &scenarios.display().to_string())).unwrap();
        Study::from_file(&path)
    }

    #[test]
    fn a_plain_sweep_file_is_one_unnamed_sweep() {
        let s = study("scenario = \"SCENARIOS/paper.toml\"\nbackend = \"kinematic\"\nstrategies = [\"robust\"]\nseeds = 2\ntrace_seeds = [1]\n[grid]\nmismatch_scale = [0.0, 1.0]\n").unwrap();
        assert!(!s.is_study());
        assert_eq!(s.sweeps.len(), 1);
        assert_eq!(s.sweeps[0].folder(Path::new("o")), PathBuf::from("o"));
        assert_eq!(s.sweeps[0].sweep.points().len(), 4);
        assert_eq!(s.sweeps[0].trace_seeds, Some(vec![1]));
    }

    #[test]
    fn named_sweeps_inherit_the_top_level_and_add_to_its_grid() {
        let s = study(
            "scenario = \"SCENARIOS/paper.toml\"\nbackend = \"kinematic\"\nstrategies = [\"robust\"]\nseeds = 3\ntrace_seeds = \"all\"\n[grid]\nmismatch_scale = 1.0\n\
             [[sweep]]\nname = \"base\"\n[[sweep]]\nname = \"two\"\nstrategies = [\"nominal\", \"adaptive\"]\nseeds = [7, 9]\ngrid = { mismatch_scale = 2.0, duration_s = 5.0 }\n\
             [[report]]\nout = \"r/all\"\n[[report]]\nout = \"r/two\"\nsweeps = [\"two\"]\n",
        )
        .unwrap();
        assert!(s.is_study());
        let (a, b) = (&s.sweeps[0], &s.sweeps[1]);
        assert_eq!(a.folder(Path::new("o")), PathBuf::from("o/base"));
        assert_eq!(a.sweep.seeds, vec![0, 1, 2]);
        assert_eq!(a.trace_seeds, Some(vec![0, 1, 2]));
        assert_eq!(a.sweep.points()[0].file_name, "paper-robust-mismatch_scale=1.0-seed0.json");
        assert_eq!(b.sweep.seeds, vec![7, 9]);
        assert_eq!(b.trace_seeds, Some(vec![7, 9]));
        let names: Vec<_> = b.sweep.points().iter().map(|p| p.file_name.clone()).collect();
        assert_eq!(names[0], "paper-nominal-duration_s=5.0-mismatch_scale=2.0-seed7.json");
        assert_eq!(names.len(), 4);
        assert_eq!(s.reports[0].sweeps, vec![0, 1]);
        assert_eq!(s.reports[1].sweeps, vec![1]);
        assert!(s.reports[1].out.ends_with("r/two"));
        assert_eq!(joined(Path::new("experiments"), Path::new("../results/x")), PathBuf::from("results/x"));
        assert_eq!(joined(Path::new("a/b"), Path::new("../../../c")), PathBuf::from("../c"));
        assert_eq!(joined(Path::new("/e"), Path::new("./s.toml")), PathBuf::from("/e/s.toml"));
    }

    #[test]
    fn bad_studies_are_refused_naming_the_field() {
        let head = "scenario = \"SCENARIOS/paper.toml\"\nbackend = \"kinematic\"\nstrategies = [\"robust\"]\n";
        let err = |text: &str| study(text).unwrap_err().to_string();
        assert!(err(head).contains("field `seeds`: missing"), "{}", err(head));
        let e = err(&format!("{head}seeds = 1\n[[sweep]]\nname = \"a\"\n[[sweep]]\nname = \"a\"\n"));
        assert!(e.contains("sweep[1].name") && e.contains("names two sweeps"), "{e}");
        let e = err(&format!("{head}seeds = 1\n[[sweep]]\nname = \"../up\"\n"));
        assert!(e.contains("is not a folder name"), "{e}");
        let e = err(&format!("{head}seeds = 1\n[[sweep]]\nname = \"a\"\n[[report]]\nout = \"r\"\nsweeps = [\"b\"]\n"));
        assert!(e.contains("report[0].sweeps") && e.contains("`b` is not the name"), "{e}");
        let e = err(&format!("{head}seeds = 1\ntrace_seeds = \"some\"\n"));
        assert!(e.contains("\"all\""), "{e}");
        let e = err(&format!("{head}seeds = 1\n[[sweep]]\nname = \"a\"\ngrid = {{ duration_s = -1.0 }}\n"));
        assert!(e.contains("sweep `a` grid duration_s=-1.0"), "{e}");
        let e = err(&format!("{head}seeds = 1\n[[sweep]]\nname = \"a\"\ncolour = 1\n"));
        assert!(e.contains("unknown field `colour`"), "{e}");
    }
}
