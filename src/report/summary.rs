//! Grouping records and aggregating each group: rates with Wilson intervals,
//! distributions of lane-change distance and time, gaps, speeds and latency, and the
//! classifier quality of the ego's final `P0`.
//!
//! A group is one scenario (name, version, digest), backend, set of swept parameters
//! (the record's `parameters` but the seed) and strategy. Rates are over the group's
//! completed runs; failed runs and runs whose ego was never inserted are counted apart.

use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet};

use serde::Serialize;

use super::collisions::CollisionCounts;
use super::load::{Loaded, LoadedRun};
use super::stats::{Classifier, Rate, Scored, Spread, roc_curve};
use crate::experiment::scenario::DriverLevel;
use crate::experiment::{RunRecord, RunStatus};

/// Version of the `summary.json` layout.
pub const SUMMARY_FORMAT: u32 = 2;

/// What identifies a group of runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupKey {
    /// Scenario name.
    pub scenario: String,
    /// Scenario version.
    pub version: u32,
    /// Scenario digest.
    pub digest: String,
    /// `kinematic` or `sumo`.
    pub backend: String,
    /// Swept scenario fields (dotted names), without the seed.
    pub parameters: BTreeMap<String, serde_json::Value>,
    /// The strategy.
    pub strategy: String,
}

impl GroupKey {
    /// The group a record belongs to.
    #[must_use]
    pub fn of(r: &RunRecord) -> Self {
        Self {
            scenario: r.scenario.name.clone(),
            version: r.scenario.version,
            digest: r.scenario.digest.clone(),
            backend: r.backend.clone(),
            parameters: swept(r).map(|(k, v)| (k.clone(), v.clone())).collect(),
            strategy: r.strategy.clone(),
        }
    }

    /// Report order: scenario, backend, parameters (numbers by value), then strategy
    /// (nominal, adaptive, robust, sumo, any other by name).
    #[must_use]
    pub fn order(&self, other: &Self) -> Ordering {
        self.block_order(other).then_with(|| strategy_rank(&self.strategy).cmp(&strategy_rank(&other.strategy)))
    }

    /// True when the two keys differ at most in the strategy: one table.
    #[must_use]
    pub fn same_block(&self, other: &Self) -> bool {
        self.block_order(other) == Ordering::Equal
    }

    fn block_order(&self, other: &Self) -> Ordering {
        (&self.scenario, self.version, &self.digest, &self.backend)
            .cmp(&(&other.scenario, other.version, &other.digest, &other.backend))
            .then_with(|| cmp_parameters(&self.parameters, &other.parameters))
    }

    /// The parameters as `name = value, ...` (empty without any).
    #[must_use]
    pub fn parameters_label(&self) -> String {
        self.parameters.iter().map(|(k, v)| format!("{k} = {}", value_label(v))).collect::<Vec<_>>().join(", ")
    }
}

/// The record's swept parameters: its `parameters` but the seed.
pub(crate) fn swept(r: &RunRecord) -> impl Iterator<Item = (&String, &serde_json::Value)> {
    r.parameters.iter().filter(|(k, _)| k.as_str() != "seed")
}

/// A parameter value as text: strings without quotes.
#[must_use]
pub(crate) fn value_label(v: &serde_json::Value) -> String {
    v.as_str().map_or_else(|| v.to_string(), str::to_string)
}

/// Rank of a strategy in report order.
pub(crate) fn strategy_rank(s: &str) -> (usize, &str) {
    let rank = ["nominal", "adaptive", "robust", "sumo"].iter().position(|k| *k == s).unwrap_or(4);
    (rank, s)
}

/// Compare two parameter sets name by name, numbers by value.
fn cmp_parameters(a: &BTreeMap<String, serde_json::Value>, b: &BTreeMap<String, serde_json::Value>) -> Ordering {
    for ((ka, va), (kb, vb)) in a.iter().zip(b) {
        let o = ka.cmp(kb).then_with(|| cmp_value(va, vb));
        if o != Ordering::Equal {
            return o;
        }
    }
    a.len().cmp(&b.len())
}

/// Numbers by value, anything else by its JSON text.
pub(crate) fn cmp_value(a: &serde_json::Value, b: &serde_json::Value) -> Ordering {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x.total_cmp(&y),
        _ => a.to_string().cmp(&b.to_string()),
    }
}

/// What a report uses of one completed run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RunFacts {
    pub collided: bool,
    pub collided_geometry: bool,
    pub off_road: bool,
    /// Lane change distance (m) and time from the run's start (s).
    pub lane_change: Option<(f64, f64)>,
    pub min_gap_m: Option<f64>,
    pub min_ttc_s: Option<f64>,
    pub mean_speed_mps: f64,
    /// Median and p99 decision latency (ms), when the run took decisions.
    pub latency_ms: Option<(f64, f64)>,
}

impl RunFacts {
    /// The facts of a completed run (`None` for the others).
    pub fn of(r: &RunRecord) -> Option<Self> {
        let (o, m) = (r.outcome.as_ref()?, r.measures.as_ref()?);
        if r.status != RunStatus::Completed {
            return None;
        }
        let l = &r.timing.latency;
        Some(Self {
            collided: o.collided,
            collided_geometry: o.collided_geometry,
            off_road: o.off_road_at_s.is_some(),
            lane_change: o.lane_change.map(|lc| (lc.distance_m, lc.time_s - o.start_time_s)),
            min_gap_m: m.min_gap_m,
            min_ttc_s: m.min_ttc_s,
            mean_speed_mps: m.mean_speed_mps,
            latency_ms: (l.decisions > 0).then_some((l.median_ms, l.p99_ms)),
        })
    }
}

/// The aggregates of one group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    /// The group.
    pub key: GroupKey,
    /// Runs.
    pub runs: usize,
    /// Runs that completed (the trials of every rate).
    pub completed: usize,
    /// Runs whose ego SUMO never inserted.
    pub ego_not_inserted: usize,
    /// Runs that failed.
    pub failed: usize,
    /// The first failure's error.
    pub first_error: Option<String>,
    /// Collision of the ego by the simulator's judge (SUMO's list; geometry in the kinematic backend).
    pub collision: Rate,
    /// Collision of the ego by overlap of the true rectangles.
    pub collision_geometry: Rate,
    /// Completed lane change.
    pub lane_change: Rate,
    /// Completed lane change with no collision and staying on the road (what the paper's
    /// lane-change rate appears to count: its nominal 78 % + 21 % collisions is 99 %).
    pub clean_lane_change: Rate,
    /// The ego's body left the road.
    pub off_road: Rate,
    /// The ego's collisions by the judge per kind and phase (see [`CollisionCounts`]).
    pub ego_collisions: CollisionCounts,
    /// Distance to the completed lane change (m).
    pub lane_change_distance_m: Option<Spread>,
    /// Time from the run's first decision to the completed lane change (s).
    pub lane_change_time_s: Option<Spread>,
    /// Per-run minimum gap to any vehicle (m).
    pub min_gap_m: Option<Spread>,
    /// Per-run minimum time to collision (s).
    pub min_ttc_s: Option<Spread>,
    /// Per-run mean ego speed (m/s).
    pub mean_speed_mps: Option<Spread>,
    /// Per-run median decision latency (ms).
    pub latency_median_ms: Option<Spread>,
    /// Largest per-run 99th percentile of decision latency (ms).
    pub latency_max_p99_ms: Option<f64>,
    /// Final `P0` against the neighbours' true types (see [`neighbour_scores`]).
    pub classifier: Option<Classifier>,
}

impl Group {
    fn of(key: GroupKey, runs: &[&LoadedRun]) -> Self {
        let facts: Vec<RunFacts> = runs.iter().filter_map(|r| RunFacts::of(&r.record)).collect();
        let count = |f: fn(&RunStatus) -> bool| runs.iter().filter(|r| f(&r.record.status)).count();
        let spread = |f: fn(&RunFacts) -> Option<f64>| Spread::of(facts.iter().filter_map(f));
        let scores: Vec<Scored> = runs.iter().flat_map(|r| neighbour_scores(&r.record)).collect();
        Self {
            runs: runs.len(),
            completed: facts.len(),
            ego_not_inserted: count(|s| matches!(s, RunStatus::EgoNotInserted { .. })),
            failed: count(|s| matches!(s, RunStatus::Failed { .. })),
            first_error: runs.iter().find_map(|r| match &r.record.status {
                RunStatus::Failed { error } => Some(error.clone()),
                _ => None,
            }),
            collision: Rate::of(facts.iter().map(|f| f.collided)),
            collision_geometry: Rate::of(facts.iter().map(|f| f.collided_geometry)),
            lane_change: Rate::of(facts.iter().map(|f| f.lane_change.is_some())),
            clean_lane_change: Rate::of(facts.iter().map(|f| f.lane_change.is_some() && !f.collided && !f.off_road)),
            off_road: Rate::of(facts.iter().map(|f| f.off_road)),
            ego_collisions: CollisionCounts::of(runs.iter().map(|r| &r.record)),
            lane_change_distance_m: spread(|f| f.lane_change.map(|l| l.0)),
            lane_change_time_s: spread(|f| f.lane_change.map(|l| l.1)),
            min_gap_m: spread(|f| f.min_gap_m),
            min_ttc_s: spread(|f| f.min_ttc_s),
            mean_speed_mps: spread(|f| Some(f.mean_speed_mps)),
            latency_median_ms: spread(|f| f.latency_ms.map(|l| l.0)),
            latency_max_p99_ms: facts.iter().filter_map(|f| f.latency_ms.map(|l| l.1)).reduce(f64::max),
            classifier: Classifier::of(&scores),
            key,
        }
    }
}

/// The final `P0` of every neighbour of a run that got at least one belief update and
/// has a known type, with whether it is truly level-0-like.
#[must_use]
pub fn neighbour_scores(r: &RunRecord) -> Vec<Scored> {
    r.beliefs.values().filter(|b| b.updates >= 1).filter_map(|b| r.level0_truth(&b.kind).map(|t| (b.final_p0, t))).collect()
}

/// The classifier quality of one strategy pooled over all parameters of a scenario and backend.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PooledClassifier {
    /// The scenario, backend and strategy (parameters empty: pooled over them).
    pub key: GroupKey,
    /// Its quality.
    pub classifier: Classifier,
    /// The ROC curve, `(false positive rate, true positive rate)` (empty unless both classes occur).
    pub roc: Vec<(f64, f64)>,
}

/// Everything a report says about a set of records.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// [`SUMMARY_FORMAT`].
    pub summary_format: u32,
    /// Records used.
    pub records: usize,
    /// Files skipped, with the reason.
    pub skipped: Vec<(String, String)>,
    /// Warnings from reading the records.
    pub warnings: Vec<String>,
    /// Scenarios whose records come in several versions (grouped apart).
    pub mixed_versions: BTreeSet<String>,
    /// The groups, in report order.
    pub groups: Vec<Group>,
    /// Classifier quality per scenario, backend and strategy.
    pub classifiers: Vec<PooledClassifier>,
    /// The ground truth the records' scenarios give their own vehicle types
    /// (`sumo.driver_levels`, the union over the records), by type.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub driver_levels: BTreeMap<String, DriverLevel>,
}

/// Group and aggregate the records.
#[must_use]
pub fn summarise(loaded: &Loaded) -> Summary {
    let groups: Vec<Group> = group_runs(&loaded.runs, GroupKey::of).into_iter().map(|(key, runs)| Group::of(key, &runs)).collect();
    let pooled_key = |r: &RunRecord| GroupKey { parameters: BTreeMap::new(), ..GroupKey::of(r) };
    let classifiers = group_runs(&loaded.runs, pooled_key)
        .into_iter()
        .filter_map(|(key, runs)| {
            let scores: Vec<Scored> = runs.iter().flat_map(|r| neighbour_scores(&r.record)).collect();
            Classifier::of(&scores).map(|classifier| PooledClassifier { key, classifier, roc: roc_curve(&scores) })
        })
        .collect();
    let mut versions: BTreeMap<&str, BTreeSet<(u32, &str)>> = BTreeMap::new();
    for r in &loaded.runs {
        versions.entry(&r.record.scenario.name).or_default().insert((r.record.scenario.version, &r.record.scenario.digest));
    }
    let driver_levels = loaded.runs.iter().flat_map(|r| r.record.driver_levels.iter().map(|(t, l)| (t.clone(), *l))).collect();
    Summary {
        summary_format: SUMMARY_FORMAT,
        records: loaded.runs.len(),
        driver_levels,
        skipped: loaded.skipped.iter().map(|(p, why)| (p.display().to_string(), why.clone())).collect(),
        warnings: loaded.warnings.clone(),
        mixed_versions: versions.into_iter().filter(|(_, v)| v.len() > 1).map(|(name, _)| name.to_string()).collect(),
        groups,
        classifiers,
    }
}

/// The runs grouped by a key, in report order.
pub(crate) fn group_runs(runs: &[LoadedRun], key: impl Fn(&RunRecord) -> GroupKey) -> Vec<(GroupKey, Vec<&LoadedRun>)> {
    let mut keyed: Vec<(GroupKey, &LoadedRun)> = runs.iter().map(|r| (key(&r.record), r)).collect();
    keyed.sort_by(|a, b| a.0.order(&b.0));
    let mut groups: Vec<(GroupKey, Vec<&LoadedRun>)> = vec![];
    for (k, run) in keyed {
        match groups.last_mut() {
            Some((last, members)) if last.order(&k) == Ordering::Equal => members.push(run),
            _ => groups.push((k, vec![run])),
        }
    }
    groups
}

impl Summary {
    /// The title of the table a key belongs to: scenario and version (with the digest
    /// when the scenario comes in several versions), backend, parameters.
    #[must_use]
    pub fn block_label(&self, key: &GroupKey) -> String {
        let mut s = format!("{} v{}", key.scenario, key.version);
        if self.mixed_versions.contains(&key.scenario) {
            s.push_str(&format!(" [{}]", &key.digest[..key.digest.len().min(8)]));
        }
        s.push_str(&format!(", {}", key.backend));
        let p = key.parameters_label();
        if !p.is_empty() {
            s.push_str(&format!(", {p}"));
        }
        s
    }
}
