//! Fuzzing the scenario and sweep loaders on the stable toolchain: a mutator that turns the
//! bundled scenarios into hostile variants (values out of every range, wrong types, missing
//! and unknown fields, repeated entries, names that would leave a folder, damaged bytes),
//! and the properties every input must keep. `examples/fuzz.rs` drives them for a time
//! budget; `tests/fuzz_loaders.rs` runs them as property tests.
//!
//! The properties: loading never panics; a refusal is one line; a scenario the loader accepts
//! either runs to its end on the kinematic backend within `ceil(duration / step) + 1` steps
//! or is refused by the run with one line; an accepted sweep has at most
//! [`MAX_GRID_POINTS`] points, each with a distinct record name that stays in its folder.

use std::path::{Path, PathBuf};

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::cosim::EgoStrategy;
use crate::experiment::run::{Backend, RunRequest, run, scenario_digest};
use crate::experiment::scenario::COMMAND_LINE;
use crate::experiment::study::Study;
use crate::experiment::sweep::MAX_GRID_POINTS;
use crate::experiment::{LoadedScenario, ScenarioKind};

/// What one input did, when it kept every property.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Verdict {
    /// The loader accepted it.
    pub accepted: bool,
    /// It also ran on the kinematic backend, for this many steps.
    pub steps: Option<usize>,
}

/// The bundled scenario folder: fuzz inputs pretend to be files in it, so that `base` and
/// `sumo.config` resolve as for the real files.
#[must_use]
pub fn scenario_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios")
}

/// Check one line of refusal.
fn one_line(what: &str, message: &str) -> Result<(), String> {
    if message.trim().is_empty() || message.contains('\n') || message.contains("panicked") {
        return Err(format!("{what}: a refusal must be one non-empty line, got {message:?}"));
    }
    Ok(())
}

/// Load `text` (with `overrides`, as `--set` gives them) as a scenario; when it loads as a
/// `paper` scenario of at most `max_steps` kinematic steps, run it with `strategy`.
/// `Err` names the property the input broke.
pub fn check_scenario(text: &str, overrides: &[(String, String)], strategy: &str, max_steps: usize) -> Result<Verdict, String> {
    let path = scenario_dir().join("fuzz-input.toml");
    let loaded = match LoadedScenario::from_toml_with(text, &path, overrides, COMMAND_LINE) {
        Ok(l) => l,
        Err(e) => return one_line("scenario refusal", &e.to_string()).map(|()| Verdict::default()),
    };
    let s = &loaded.scenario;
    let step = s.kinematic_step_s.unwrap_or(s.core.timing.decision_period_s);
    let bound = (s.duration_s / step).ceil() + 1.0;
    if s.kind != ScenarioKind::Paper || bound > max_steps as f64 {
        return Ok(Verdict { accepted: true, steps: None });
    }
    let strategy: EgoStrategy = strategy.parse().map_err(|e| format!("bad strategy for the harness: {e}"))?;
    let req = RunRequest {
        base_digest: scenario_digest(&loaded),
        scenario: loaded,
        parameters: Default::default(),
        strategy,
        seed: 0,
        backend: Backend::Kinematic,
        trace: true,
        sumo_outputs: None,
        gui: None,
    };
    match run(&req) {
        Ok(out) if out.trace.len() as f64 <= bound => Ok(Verdict { accepted: true, steps: Some(out.trace.len()) }),
        Ok(out) => Err(format!("an accepted scenario ran {} steps, more than its bound {bound}", out.trace.len())),
        Err(e) => one_line("run refusal", &e.to_string()).map(|()| Verdict { accepted: true, steps: None }),
    }
}

/// Load `text` as a sweep file written into `dir`; `Err` names the property it broke.
pub fn check_sweep(text: &str, dir: &Path) -> Result<Verdict, String> {
    let path = dir.join("fuzz-sweep.toml");
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let study = match Study::from_file(&path) {
        Ok(s) => s,
        Err(e) => return one_line("sweep refusal", &e.to_string()).map(|()| Verdict::default()),
    };
    for named in &study.sweeps {
        let points = named.sweep.points();
        if points.len() > MAX_GRID_POINTS {
            return Err(format!("an accepted sweep has {} points", points.len()));
        }
        let mut names = std::collections::BTreeSet::new();
        for p in &points {
            let n = &p.file_name;
            if n.contains('/') || n.starts_with('.') || n.len() > 255 || n.chars().any(|c| c.is_control()) || !names.insert(n.clone()) {
                return Err(format!("record name {n:?} is unsafe or repeated"));
            }
        }
    }
    Ok(Verdict { accepted: true, steps: None })
}

/// Hostile and ordinary values, as TOML literals.
const VALUES: &[&str] = &[
    "0",
    "1",
    "-1",
    "2",
    "3",
    "5",
    "8",
    "9",
    "255",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "0.0",
    "-0.0",
    "1e-9",
    "1e-20",
    "0.01",
    "0.05",
    "0.1",
    "0.5",
    "0.8",
    "1.5",
    "5.0",
    "12.0",
    "70.0",
    "250.0",
    "3600.0",
    "3601.0",
    "1e5",
    "1e12",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "true",
    "false",
    "\"\"",
    "\"x\"",
    "\"../x\"",
    "\"/tmp/abs\"",
    "\"a\\nb\"",
    "\"ego\"",
    "\"paper.toml\"",
    "\"fuzz-input.toml\"",
    "\"level0\"",
    "\"level1\"",
    "\"observed\"",
    "\"paper\"",
    "\"flow\"",
    "\"paper_sumo\"",
    "\"normalised\"",
    "\"raw\"",
    "[]",
    "[1, 1, 2]",
    "[5, 5.0]",
    "{}",
    "{ x_m = 5.0, lane = 1, speed_kmh = 70.0 }",
];

/// Field names that are not in any scenario.
const UNKNOWN: &[&str] = &["speed", "core.timing.horizn", "flow.density", "sumo.x", "ego.y_m", "base"];

/// Builds hostile inputs from seeds, deterministically from a seed.
#[derive(Debug)]
pub struct Mutator {
    rng: ChaCha8Rng,
    seeds: Vec<String>,
    fields: Vec<String>,
}

impl Mutator {
    /// A mutator over the bundled scenarios, drawing from `seed`.
    pub fn new(seed: u64) -> Self {
        let mut seeds = Vec::new();
        let mut fields = std::collections::BTreeSet::new();
        for name in ["paper.toml", "paper-mc.toml", "paper-sumo.toml", "flow.toml"] {
            let path = scenario_dir().join(name);
            let text = std::fs::read_to_string(&path).unwrap_or_default();
            // The complete scenario names every field, with its defaults.
            if let Ok(l) = LoadedScenario::load(&path)
                && let Ok(table) = toml::Table::try_from(&l.scenario)
            {
                leaves(&table, "", &mut fields);
            }
            seeds.push(text);
        }
        Self { rng: ChaCha8Rng::seed_from_u64(seed), seeds, fields: fields.into_iter().collect() }
    }

    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.rng.random_range(0..items.len())]
    }

    fn field(&mut self) -> String {
        if self.rng.random_range(0..10) == 0 { self.pick(UNKNOWN).to_string() } else { self.pick(&self.fields.clone()).clone() }
    }

    fn value(&mut self) -> String {
        self.pick(VALUES).to_string()
    }

    /// A scenario text and `--set` overrides: a seed (or an earlier accepted input from
    /// `corpus`) with a few fields changed, removed or added, and sometimes damaged bytes.
    pub fn scenario(&mut self, corpus: &[String]) -> (String, Vec<(String, String)>) {
        let base = if !corpus.is_empty() && self.rng.random_range(0..2) == 0 {
            self.pick(corpus).clone()
        } else {
            self.pick(&self.seeds.clone()).clone()
        };
        let mut table: toml::Table = toml::from_str(&base).unwrap_or_default();
        for _ in 0..self.rng.random_range(1..4) {
            let field = self.field();
            match self.rng.random_range(0..6) {
                0 => remove(&mut table, &field),
                1 => self.duplicate_humans(&mut table),
                _ => {
                    let value = self.value();
                    if let Ok(v) =
                        toml::from_str::<toml::Table>(&format!("v = {value}")).map(|mut t| t.remove("v").unwrap_or(toml::Value::Integer(0)))
                    {
                        set(&mut table, &field, v);
                    }
                }
            }
        }
        let mut text = toml::to_string(&table).unwrap_or(base);
        if self.rng.random_range(0..8) == 0 {
            self.damage(&mut text);
        }
        let overrides = (0..self.rng.random_range(0..3)).map(|_| (self.field(), self.value())).collect();
        (text, overrides)
    }

    /// A sweep file over a bundled scenario, with hostile strategies, seeds and grid.
    pub fn sweep(&mut self) -> String {
        let scenario = scenario_dir().join(self.pick(&["paper.toml", "paper-mc.toml", "flow.toml", "missing.toml"])).display().to_string();
        let backend = self.pick(&["\"kinematic\"", "\"sumo\"", "\"gpu\"", "1"]).to_string();
        let strategies = self
            .pick(&["[\"nominal\"]", "[\"robust\", \"robust\"]", "[\"adaptive\", \"sumo\"]", "[]", "[\"fast\"]", "\"nominal\""])
            .to_string();
        let seeds = self
            .pick(&["2", "0", "-1", "[1, 1, 2]", "[3, 5]", "18446744073709551615", "1000000000", "\"ten\"", "[-1]", "100000"])
            .to_string();
        let mut text = format!("scenario = {scenario:?}\nbackend = {backend}\nstrategies = {strategies}\nseeds = {seeds}\n[grid]\n");
        for _ in 0..self.rng.random_range(0..3) {
            let values: Vec<String> = (0..self.rng.random_range(0..4)).map(|_| self.value()).collect();
            let field = self.field();
            text.push_str(&format!("{field:?} = [{}]\n", values.join(", ")));
        }
        if self.rng.random_range(0..8) == 0 {
            self.damage(&mut text);
        }
        text
    }

    /// Copy a human (the same id twice) or add many.
    fn duplicate_humans(&mut self, table: &mut toml::Table) {
        if let Some(toml::Value::Array(humans)) = table.get_mut("humans")
            && let Some(first) = humans.first().cloned()
        {
            for _ in 0..self.rng.random_range(1..20) {
                humans.push(first.clone());
            }
        }
    }

    /// Flip, insert or delete a few bytes (kept valid UTF-8).
    fn damage(&mut self, text: &mut String) {
        let mut bytes = std::mem::take(text).into_bytes();
        for _ in 0..self.rng.random_range(1..5) {
            let at = self.rng.random_range(0..=bytes.len());
            match self.rng.random_range(0..3) {
                0 if at < bytes.len() => bytes[at] = self.rng.random_range(0x20..0x7f),
                1 => bytes.insert(at, *self.pick(b"[]{}=\"'\n.#,0-e")),
                _ if at < bytes.len() => {
                    bytes.remove(at);
                }
                _ => {}
            }
        }
        *text = String::from_utf8_lossy(&bytes).into_owned();
    }
}

/// Every dotted path to a value that is not a table.
fn leaves(table: &toml::Table, prefix: &str, out: &mut std::collections::BTreeSet<String>) {
    for (k, v) in table {
        let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => leaves(t, &path, out),
            _ => {
                out.insert(path);
            }
        }
    }
}

fn set(table: &mut toml::Table, path: &str, value: toml::Value) {
    let (head, last) = path.rsplit_once('.').map_or(("", path), |(h, l)| (h, l));
    let mut t = table;
    for part in head.split('.').filter(|p| !p.is_empty()) {
        let entry = t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        match entry {
            toml::Value::Table(inner) => t = inner,
            _ => return,
        }
    }
    t.insert(last.to_string(), value);
}

fn remove(table: &mut toml::Table, path: &str) {
    let (head, last) = path.rsplit_once('.').map_or(("", path), |(h, l)| (h, l));
    let mut t = table;
    for part in head.split('.').filter(|p| !p.is_empty()) {
        match t.get_mut(part) {
            Some(toml::Value::Table(inner)) => t = inner,
            _ => return,
        }
    }
    t.remove(last);
}
