//! Sweeps: a grid over scenario fields x strategy x seed, run as independent processes
//! (libsumo allows one simulation per process), resumable and shardable.
//!
//! A sweep's folder holds `sweep.json` (what sweep it is) and `runs/<name>.json`, one
//! record per grid point under a name derived from its parameters. Every record is
//! written atomically by its run, so an interrupted sweep (Ctrl-C, a killed process, a
//! crash) leaves only whole records, and running the same command again does only the
//! missing ones (and the failed ones again).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::record::{write_atomic, RunRecord, RunStatus};
use super::run::{scenario_digest, Backend};
use super::naming::{file_part, join_parts};
use super::LoadedScenario;
use crate::config::parse_toml;
use crate::cosim::EgoStrategy;
use crate::{Error, Result};

/// Version of the `sweep.json` layout.
pub const MANIFEST_FORMAT: u32 = 1;

/// A sweep as written in a sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The scenario file, relative to the sweep file.
    pub scenario: PathBuf,
    /// Which simulator.
    #[serde(default = "default_backend")]
    pub backend: Backend,
    /// Strategies to run (`nominal`, `adaptive`, `robust`, `sumo`).
    pub strategies: Vec<String>,
    /// Seeds: a count `n` (seeds 0 to n-1) or a list.
    pub seeds: Seeds,
    /// Scenario fields to vary, each with its values (dotted names, TOML values).
    #[serde(default)]
    pub grid: toml::Table,
}

fn default_backend() -> Backend {
    Backend::Sumo
}

/// Seeds of a sweep: how many (from 0), or which.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Seeds {
    /// Seeds 0 to n-1.
    Count(u64),
    /// These seeds.
    List(Vec<u64>),
}

impl Seeds {
    /// The seeds, in order.
    #[must_use]
    pub fn list(&self) -> Vec<u64> {
        match self {
            Seeds::Count(n) => (0..*n).collect(),
            Seeds::List(v) => v.clone(),
        }
    }
}

/// One axis of the grid: a scenario field and its values (as TOML literals).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Axis {
    /// Dotted scenario field.
    pub field: String,
    /// Values, as TOML literals.
    pub values: Vec<String>,
}

/// A sweep, checked and ready to expand into grid points.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The scenario file.
    pub scenario: PathBuf,
    /// The scenario as loaded, without overrides.
    pub base: LoadedScenario,
    /// Which simulator.
    pub backend: Backend,
    /// Strategies, in order.
    pub strategies: Vec<EgoStrategy>,
    /// Seeds, in order.
    pub seeds: Vec<u64>,
    /// Grid axes, in order.
    pub axes: Vec<Axis>,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct GridPoint {
    /// Position in the whole grid (for sharding).
    pub index: usize,
    /// How the ego is driven.
    pub strategy: EgoStrategy,
    /// The seed.
    pub seed: u64,
    /// Field overrides of this point.
    pub overrides: Vec<(String, String)>,
    /// The record's file name (no folder).
    pub file_name: String,
}

/// What identifies a sweep: a folder holds the records of one sweep only.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub manifest_format: u32,
    /// Scenario name.
    pub scenario: String,
    /// Scenario digest before overrides.
    pub scenario_digest: String,
    /// Backend.
    pub backend: Backend,
    /// The swept fields (values and seeds may grow; the fields may not change).
    pub fields: Vec<String>,
}

impl Sweep {
    /// A sweep from its parts; validates everything before any run starts, including
    /// every grid point's scenario with its overrides.
    pub fn new(scenario: &Path, backend: Backend, strategies: &[String], seeds: Vec<u64>, axes: Vec<Axis>) -> Result<Self> {
        let base = LoadedScenario::load(scenario)?;
        let bad = |field: &str, reason: String| Error::config("<sweep>", field, reason);
        if strategies.is_empty() {
            return Err(bad("strategies", "empty: name at least one of nominal, adaptive, robust, sumo".into()));
        }
        let strategies = strategies.iter().map(|s| s.parse::<EgoStrategy>().map_err(|e| bad("strategies", e))).collect::<Result<Vec<_>>>()?;
        if backend == Backend::Kinematic && strategies.contains(&EgoStrategy::Sumo) {
            return Err(bad("strategies", "`sumo` hands the ego to SUMO's lane-change model and needs the SUMO backend".into()));
        }
        if seeds.is_empty() {
            return Err(bad("seeds", "no seeds: give a count > 0 or a list".into()));
        }
        let mut seen = std::collections::BTreeSet::new();
        for a in &axes {
            if a.values.is_empty() {
                return Err(bad(&a.field, "an axis with no values".into()));
            }
            if !seen.insert(a.field.as_str()) {
                return Err(bad(&a.field, "the same field twice".into()));
            }
        }
        let sweep = Sweep { scenario: scenario.to_path_buf(), base, backend, strategies, seeds, axes };
        for combo in sweep.combinations() {
            LoadedScenario::load_with(scenario, &combo)?;
        }
        Ok(sweep)
    }

    /// A sweep from a sweep file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let file: SweepFile = parse_toml(&text, &path.display().to_string())?;
        let scenario = path.parent().unwrap_or(Path::new(".")).join(&file.scenario);
        let mut axes = Vec::new();
        for (field, values) in &file.grid {
            let values = match values {
                toml::Value::Array(a) => a.iter().map(ToString::to_string).collect(),
                other => vec![other.to_string()],
            };
            axes.push(Axis { field: field.clone(), values });
        }
        Self::new(&scenario, file.backend, &file.strategies, file.seeds.list(), axes)
    }

    /// Every combination of axis values, as overrides, in grid order.
    fn combinations(&self) -> Vec<Vec<(String, String)>> {
        let mut out: Vec<Vec<(String, String)>> = vec![vec![]];
        for a in &self.axes {
            out = out
                .into_iter()
                .flat_map(|prefix| a.values.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push((a.field.clone(), v.clone()));
                    p
                }))
                .collect();
        }
        out
    }

    /// Every grid point, in a fixed order: axis values, then strategy, then seed.
    #[must_use]
    pub fn points(&self) -> Vec<GridPoint> {
        let mut points = Vec::new();
        for overrides in self.combinations() {
            for strategy in &self.strategies {
                for &seed in &self.seeds {
                    let file_name = record_name(&self.base.scenario.name, strategy, &overrides, seed);
                    points.push(GridPoint { index: points.len(), strategy: strategy.clone(), seed, overrides: overrides.clone(), file_name });
                }
            }
        }
        points
    }

    /// What identifies this sweep.
    #[must_use]
    pub fn manifest(&self) -> Manifest {
        Manifest {
            manifest_format: MANIFEST_FORMAT,
            scenario: self.base.scenario.name.clone(),
            scenario_digest: scenario_digest(&self.base),
            backend: self.backend,
            fields: self.axes.iter().map(|a| a.field.clone()).collect(),
        }
    }

    /// Claim `out` for this sweep: check that a manifest there is this sweep's (an error
    /// if the folder holds another sweep's records), and with `write`, write it if absent.
    pub fn claim(&self, out: &Path, write: bool) -> Result<()> {
        let path = out.join("sweep.json");
        let mine = self.manifest();
        if path.exists() {
            let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
            let theirs: Manifest = serde_json::from_str(&text).map_err(|e| Error::Parse { path: path.display().to_string(), message: e.to_string() })?;
            if theirs != mine {
                return Err(Error::invalid(
                    format!("output folder {}", out.display()),
                    format!(
                        "it holds records of another sweep (scenario {} digest {}, backend {}, fields [{}]; this one: scenario {} digest {}, backend {}, fields [{}]); use another --out",
                        theirs.scenario, theirs.scenario_digest, theirs.backend.name(), theirs.fields.join(", "),
                        mine.scenario, mine.scenario_digest, mine.backend.name(), mine.fields.join(", ")
                    ),
                ));
            }
            return Ok(());
        }
        if !write {
            return Ok(());
        }
        write_atomic(&path, serde_json::to_string_pretty(&mine).expect("manifests serialise").as_bytes())
    }
}

/// A record file name from a run's parameters: `<scenario>-<strategy>[-<field>=<value>...]-seed<n>.json`,
/// every part made safe by [`file_part`].
#[must_use]
pub fn record_name(scenario: &str, strategy: &EgoStrategy, overrides: &[(String, String)], seed: u64) -> String {
    let mut parts = vec![file_part(scenario), file_part(&strategy.to_string())];
    parts.extend(overrides.iter().map(|(k, v)| format!("{}={}", file_part(k), file_part(v.trim_matches('"')))));
    parts.push(format!("seed{seed}"));
    format!("{}.json", join_parts(&parts))
}

/// Parse a shard `K/N` (1 <= K <= N).
pub fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let (k, n) = s.split_once('/').ok_or_else(|| format!("`{s}` is not K/N"))?;
    let k: usize = k.trim().parse().map_err(|_| format!("`{s}`: K is not a number"))?;
    let n: usize = n.trim().parse().map_err(|_| format!("`{s}`: N is not a number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("`{s}`: expected 1 <= K <= N"));
    }
    Ok((k, n))
}

/// The points of shard `k` of `n`: every n-th point of the grid, starting at the k-th.
#[must_use]
pub fn shard(points: Vec<GridPoint>, k: usize, n: usize) -> Vec<GridPoint> {
    points.into_iter().filter(|p| p.index % n == k - 1).collect()
}

/// True when a finished record for the point is in `runs` (failed runs are done again).
#[must_use]
pub fn is_done(runs: &Path, point: &GridPoint) -> bool {
    RunRecord::read(&runs.join(&point.file_name)).is_ok_and(|r| !matches!(r.status, RunStatus::Failed { .. }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sweep(axes: Vec<Axis>, seeds: u64) -> Sweep {
        let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
        Sweep::new(&scenario, Backend::Kinematic, &["nominal".into(), "robust".into()], (0..seeds).collect(), axes).unwrap()
    }

    #[test]
    fn grid_is_the_cartesian_product_in_a_fixed_order() {
        let s = sweep(vec![Axis { field: "mismatch_scale".into(), values: vec!["0.0".into(), "2.0".into()] }], 3);
        let p = s.points();
        assert_eq!(p.len(), 2 * 2 * 3);
        assert_eq!(p[0].file_name, "paper-nominal-mismatch_scale=0.0-seed0.json");
        assert_eq!(p[3].file_name, "paper-robust-mismatch_scale=0.0-seed0.json");
        assert_eq!(p[11].file_name, "paper-robust-mismatch_scale=2.0-seed2.json");
        let names: std::collections::BTreeSet<_> = p.iter().map(|x| x.file_name.clone()).collect();
        assert_eq!(names.len(), p.len(), "names are unique");
    }

    #[test]
    fn shards_cover_the_grid_exactly_once() {
        let p = sweep(vec![Axis { field: "mismatch_scale".into(), values: vec!["0.0".into(), "1.0".into(), "2.0".into()] }], 5).points();
        for n in 1..5 {
            let mut all: Vec<usize> = (1..=n).flat_map(|k| shard(p.clone(), k, n)).map(|g| g.index).collect();
            all.sort_unstable();
            assert_eq!(all, (0..p.len()).collect::<Vec<_>>(), "n = {n}");
        }
    }

    #[test]
    fn bad_grids_are_refused_before_running() {
        let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/paper.toml");
        let e = |strategies: &[&str], seeds: Vec<u64>, axes: Vec<Axis>| {
            let s: Vec<String> = strategies.iter().map(|x| x.to_string()).collect();
            Sweep::new(&scenario, Backend::Kinematic, &s, seeds, axes).unwrap_err().to_string()
        };
        assert!(e(&[], vec![0], vec![]).contains("strategies"));
        assert!(e(&["fast"], vec![0], vec![]).contains("unknown strategy `fast`"));
        assert!(e(&["robust"], vec![], vec![]).contains("no seeds"));
        assert!(e(&["robust"], vec![0], vec![Axis { field: "duration_s".into(), values: vec![] }]).contains("no values"));
        assert!(e(&["robust"], vec![0], vec![Axis { field: "nonsense".into(), values: vec!["1".into()] }]).contains("unknown field `nonsense`"));
        assert!(e(&["robust"], vec![0], vec![Axis { field: "duration_s".into(), values: vec!["-1.0".into()] }]).contains("duration_s"));
        assert_eq!(parse_shard("3/2").unwrap_err(), "`3/2`: expected 1 <= K <= N");
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        assert!(parse_shard("0/3").is_err() && parse_shard("a/3").is_err() && parse_shard("3").is_err());
    }

    #[test]
    fn a_folder_holds_one_sweep() {
        let dir = tempfile::tempdir().unwrap();
        let a = sweep(vec![], 2);
        a.claim(dir.path(), true).unwrap();
        a.claim(dir.path(), true).unwrap();
        let b = sweep(vec![Axis { field: "mismatch_scale".into(), values: vec!["1.0".into()] }], 2);
        let err = b.claim(dir.path(), false).unwrap_err().to_string();
        assert!(err.contains("holds records of another sweep"), "{err}");
    }
}
