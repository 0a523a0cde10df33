//! Scenario files: what a run sets up, as TOML the user can copy and edit.
//!
//! Three kinds (DESIGN section 8, issue 4): `paper`, the four-vehicle scenario with
//! remote-controlled level-k humans (kinematic backend or SUMO); `paper_sumo`, the
//! same start with SUMO drivers as humans; `flow`, realistic traffic from SUMO flows
//! with the ego inserted after a warm-up. Paths are relative to the scenario file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::{parse_toml, CoreConfig};
use crate::cosim::NeighbourSpeedRef;
use crate::game::Level;
use crate::geometry::Road;
use crate::{Error, Result};

/// The kinds of scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// The paper's four vehicles; humans are remote-controlled level-k drivers.
    Paper,
    /// The paper's start; humans are SUMO drivers.
    PaperSumo,
    /// SUMO flows at a density, the ego inserted after a warm-up.
    Flow,
}

/// A scenario as written in its file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Version of this scenario's content, chosen by its author; run records carry it
    /// and reports refuse to pool records of different versions.
    pub version: u32,
    /// Short name, used in record names and reports.
    pub name: String,
    /// Which kind of scenario.
    pub kind: ScenarioKind,
    /// Run length after the ego starts (s).
    #[serde(default = "defaults::duration")]
    pub duration_s: f64,
    /// The lane the ego must reach (0 is the rightmost).
    #[serde(default = "defaults::target_lane")]
    pub target_lane: u32,
    /// End the run at the ego's first collision.
    #[serde(default)]
    pub stop_on_collision: bool,
    /// Sensor range around the ego (m).
    #[serde(default = "defaults::sensor_radius")]
    pub sensor_radius_m: f64,
    /// Reference speed the ego assumes for neighbours.
    #[serde(default)]
    pub neighbour_speed_ref: NeighbourSpeedRef,
    /// Where the ego starts (`paper`, `paper_sumo`).
    #[serde(default)]
    pub ego: Option<Start>,
    /// The human vehicles (`paper`, `paper_sumo`).
    #[serde(default)]
    pub humans: Vec<Human>,
    /// Random model mismatch of level-k humans, as a multiple of `W_m` (0: none).
    #[serde(default)]
    pub mismatch_scale: f64,
    /// The road of the kinematic backend (SUMO takes it from the network).
    #[serde(default = "defaults::road")]
    pub road: Road,
    /// Kinematic backend step (s); defaults to the decision period, as in the paper.
    #[serde(default)]
    pub kinematic_step_s: Option<f64>,
    /// The SUMO side.
    #[serde(default)]
    pub sumo: Option<SumoSetup>,
    /// The traffic of a `flow` scenario.
    #[serde(default)]
    pub flow: Option<FlowSetup>,
    /// Decision-core parameters (defaults from DESIGN; override any field).
    #[serde(default)]
    pub core: CoreConfig,
}

/// A vehicle's start: position along the road, lane, speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// Distance along the road of the centre (m).
    pub x_m: f64,
    /// Lane (0 is the rightmost).
    pub lane: u32,
    /// Speed (km/h).
    pub speed_kmh: f64,
}

/// A human vehicle of a `paper` scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Human {
    /// Vehicle id.
    pub id: String,
    /// Distance along the road of the centre (m).
    pub x_m: f64,
    /// Lane (0 is the rightmost).
    pub lane: u32,
    /// Speed (km/h).
    pub speed_kmh: f64,
    /// Its level when remote-controlled (`paper`).
    #[serde(default = "defaults::level")]
    pub level: Level,
}

impl Human {
    /// Its start.
    #[must_use]
    pub fn start(&self) -> Start {
        Start { x_m: self.x_m, lane: self.lane, speed_kmh: self.speed_kmh }
    }
}

/// The SUMO files and mapping of a scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SumoSetup {
    /// The `.sumocfg` to start (relative to the scenario file).
    pub config: PathBuf,
    /// The route every scenario vehicle follows; defines the road frame.
    #[serde(default = "defaults::route")]
    pub route: String,
    /// Where the scenario's `x = 0` lies along the route (m).
    #[serde(default = "defaults::origin")]
    pub origin_m: f64,
    /// SUMO vehicle type of the ego.
    #[serde(default = "defaults::ego_type")]
    pub ego_type: String,
    /// SUMO vehicle type of the humans of `paper_sumo`.
    #[serde(default = "defaults::human_type")]
    pub human_type: String,
    /// More SUMO options, appended to the command line.
    #[serde(default)]
    pub extra_args: Vec<String>,
}

/// The traffic of a `flow` scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowSetup {
    /// Vehicles per hour per lane.
    pub density_veh_h_lane: f64,
    /// Share of `aggressive` drivers; the rest are `cautious`.
    #[serde(default = "defaults::aggressive_share")]
    pub aggressive_share: f64,
    /// Time before the ego is inserted (s).
    #[serde(default = "defaults::warmup")]
    pub warmup_s: f64,
    /// Where along the route the ego is inserted (m).
    pub insert_x_m: f64,
    /// Length of the road section within which the lane change counts (m).
    pub section_m: f64,
    /// Longest wait for a free spot to insert the ego (s).
    #[serde(default = "defaults::insert_timeout")]
    pub insert_timeout_s: f64,
    /// Insert the ego only where the safe-distance rules of `[core.safety]` hold towards
    /// the vehicles ahead and behind, at the speed of the one ahead (beyond the paper;
    /// `false`: a 1 s headway each side at the neighbours' mean speed).
    #[serde(default = "defaults::safe_insertion")]
    pub safe_insertion: bool,
}

mod defaults {
    use crate::game::Level;
    use crate::geometry::Road;
    pub fn duration() -> f64 {
        12.0
    }
    pub fn target_lane() -> u32 {
        2
    }
    pub fn sensor_radius() -> f64 {
        100.0
    }
    pub fn road() -> Road {
        Road::paper()
    }
    pub fn level() -> Level {
        Level::Level1
    }
    pub fn route() -> String {
        "main".into()
    }
    pub fn origin() -> f64 {
        200.0
    }
    pub fn ego_type() -> String {
        "normal".into()
    }
    pub fn human_type() -> String {
        "cautious".into()
    }
    pub fn aggressive_share() -> f64 {
        0.5
    }
    pub fn warmup() -> f64 {
        120.0
    }
    pub fn insert_timeout() -> f64 {
        30.0
    }
    pub fn safe_insertion() -> bool {
        true
    }
}

/// What a `flow` scenario's `[core]` holds unless the scenario says otherwise: the
/// motorway mode beyond the paper (DESIGN section 10, README "Choices"). Paper scenarios
/// keep the paper's form, every extension off.
pub const FLOW_CORE_DEFAULTS: &str = "\
[core.safety]
safe_distance_ahead = true
cut_in = true
lateral_reaction = true
";

/// The table with the defaults of its kind underneath (see [`FLOW_CORE_DEFAULTS`]).
fn with_kind_defaults(table: toml::Table) -> toml::Table {
    if table.get("kind").and_then(toml::Value::as_str) != Some("flow") {
        return table;
    }
    let mut under: toml::Table = toml::from_str(FLOW_CORE_DEFAULTS).expect("the flow defaults are valid TOML");
    merge(&mut under, table);
    under
}

/// A value given on the command line: TOML if it parses as one, else a string.
fn parse_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// The table of a scenario file merged onto that of its `base` file, if it names one.
fn with_base(mut table: toml::Table, path: &Path, depth: usize) -> Result<toml::Table> {
    let Some(base) = table.remove("base") else { return Ok(table) };
    let label = path.display().to_string();
    let base = base.as_str().ok_or_else(|| Error::config(&label, "base", "expected the path of another scenario file"))?;
    if depth > 8 {
        return Err(Error::config(&label, "base", "a chain of more than 8 base files (a cycle?)"));
    }
    let base_path = path.parent().unwrap_or(Path::new(".")).join(base);
    let text = std::fs::read_to_string(&base_path).map_err(|e| Error::io(&base_path, e))?;
    let mut merged = with_base(parse_toml(&text, &base_path.display().to_string())?, &base_path, depth + 1)?;
    merge(&mut merged, table);
    Ok(merged)
}

/// Merge `over` into `under`, tables recursively, other values replaced.
fn merge(under: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (under.get_mut(&k), v) {
            (Some(toml::Value::Table(u)), toml::Value::Table(o)) => merge(u, o),
            (_, v) => {
                under.insert(k, v);
            }
        }
    }
}

/// Set `a.b.c = value` in a table, creating intermediate tables.
fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> std::result::Result<(), String> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().filter(|p| !p.is_empty()).ok_or("an empty field name")?;
    let mut t = table;
    for p in parts {
        let entry = t.entry(p.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| format!("`{p}` is not a table, so `{key}` cannot be set"))?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// A scenario loaded from a file, with its location for resolving paths.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedScenario {
    /// The scenario.
    pub scenario: Scenario,
    /// The file it came from.
    pub path: PathBuf,
}

impl LoadedScenario {
    /// Read, parse and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml(&text, path)
    }

    /// Parse and validate scenario text that came from `path`.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        Self::from_toml_with(text, path, &[])
    }

    /// Read a scenario file with fields overridden: each override is a dotted field
    /// name (`flow.density_veh_h_lane`, `core.timing.horizon`) and a TOML value
    /// (`1200`, `"cautious"`, `true`); a bare word that is not TOML is taken as a string.
    pub fn load_with(path: &Path, overrides: &[(String, String)]) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml_with(&text, path, overrides)
    }

    /// Parse scenario text, apply overrides, validate. A file may name another as its
    /// `base` (relative to itself): it then holds only what differs from that one.
    pub fn from_toml_with(text: &str, path: &Path, overrides: &[(String, String)]) -> Result<Self> {
        let label = path.display().to_string();
        let raw: toml::Table = parse_toml(text, &label)?;
        let plain = overrides.is_empty() && !raw.contains_key("base");
        let mut table = with_base(raw, path, 0)?;
        for (key, value) in overrides {
            set_dotted(&mut table, key, parse_value(value)).map_err(|reason| Error::config(&label, key, reason))?;
        }
        if plain {
            // Straight from the text first, so that errors carry line numbers.
            let _: Scenario = parse_toml(text, &label)?;
        }
        let table = with_kind_defaults(table);
        let scenario = Scenario::deserialize(toml::Value::Table(table)).map_err(|e| Error::Parse { path: label.clone(), message: e.message().replace('\n', " ") })?;
        let loaded = Self { scenario, path: path.to_path_buf() };
        loaded.validate()?;
        Ok(loaded)
    }

    /// Resolve a path of the scenario relative to its file.
    #[must_use]
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join(p)
        }
    }

    /// The SUMO config path, resolved; an error when the scenario has no `[sumo]`.
    pub fn sumo_config(&self) -> Result<PathBuf> {
        let sumo = self.scenario.sumo.as_ref().ok_or_else(|| self.err("sumo", "missing: this scenario has no [sumo] section"))?;
        Ok(self.resolve(&sumo.config))
    }

    fn err(&self, field: &str, reason: impl Into<String>) -> Error {
        Error::config(self.path.display().to_string(), field, reason)
    }

    /// Check every field; errors name the file and field.
    pub fn validate(&self) -> Result<()> {
        let s = &self.scenario;
        let label = self.path.display().to_string();
        s.core.validate(&label).map_err(|e| match e {
            Error::Config { path, field, reason } => Error::Config { path, field: format!("core.{field}"), reason },
            other => other,
        })?;
        let positive = |field: &str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(self.err(field, format!("{v} is out of range, expected a finite number > 0"))) };
        positive("duration_s", s.duration_s)?;
        positive("sensor_radius_m", s.sensor_radius_m)?;
        if !(s.mismatch_scale.is_finite() && s.mismatch_scale >= 0.0) {
            return Err(self.err("mismatch_scale", format!("{} is out of range, expected a finite number >= 0", s.mismatch_scale)));
        }
        if s.road.lanes == 0 {
            return Err(self.err("road.lanes", "0 lanes, expected at least 1"));
        }
        positive("road.lane_width", s.road.lane_width)?;
        if let Some(step) = s.kinematic_step_s {
            positive("kinematic_step_s", step)?;
        }
        match s.kind {
            ScenarioKind::Paper | ScenarioKind::PaperSumo => {
                let ego = s.ego.as_ref().ok_or_else(|| self.err("ego", "missing: a paper scenario needs an [ego] start"))?;
                self.check_start("ego", ego)?;
                let mut ids = std::collections::BTreeSet::new();
                for (i, h) in s.humans.iter().enumerate() {
                    self.check_start(&format!("humans[{i}]"), &h.start())?;
                    if h.id.is_empty() || h.id == super::EGO_ID || !ids.insert(h.id.as_str()) {
                        return Err(self.err(&format!("humans[{i}].id"), format!("`{}` is empty, repeated or reserved for the ego", h.id)));
                    }
                }
                if s.kind == ScenarioKind::PaperSumo && s.sumo.is_none() {
                    return Err(self.err("sumo", "missing: paper_sumo runs in SUMO and needs a [sumo] section"));
                }
            }
            ScenarioKind::Flow => {
                let f = s.flow.as_ref().ok_or_else(|| self.err("flow", "missing: a flow scenario needs a [flow] section"))?;
                if s.sumo.is_none() {
                    return Err(self.err("sumo", "missing: a flow scenario runs in SUMO and needs a [sumo] section"));
                }
                if !(f.density_veh_h_lane.is_finite() && f.density_veh_h_lane > 0.0 && f.density_veh_h_lane <= 3600.0) {
                    return Err(self.err("flow.density_veh_h_lane", format!("{} is out of range, expected vehicles per hour per lane in (0, 3600]", f.density_veh_h_lane)));
                }
                if !(0.0..=1.0).contains(&f.aggressive_share) {
                    return Err(self.err("flow.aggressive_share", format!("{} is out of range, expected a share in [0, 1]", f.aggressive_share)));
                }
                if !(f.warmup_s.is_finite() && f.warmup_s >= 0.0) {
                    return Err(self.err("flow.warmup_s", format!("{} is out of range, expected a finite number >= 0", f.warmup_s)));
                }
                positive("flow.insert_x_m", f.insert_x_m)?;
                positive("flow.section_m", f.section_m)?;
                positive("flow.insert_timeout_s", f.insert_timeout_s)?;
            }
        }
        if let Some(sumo) = &s.sumo {
            if !sumo.origin_m.is_finite() || sumo.origin_m < 0.0 {
                return Err(self.err("sumo.origin_m", format!("{} is out of range, expected a finite number >= 0", sumo.origin_m)));
            }
        }
        if s.kind != ScenarioKind::Flow && s.target_lane >= s.road.lanes && s.sumo.is_none() {
            return Err(self.err("target_lane", format!("lane {} does not exist on a road of {} lanes (0 is the rightmost)", s.target_lane, s.road.lanes)));
        }
        Ok(())
    }

    fn check_start(&self, field: &str, start: &Start) -> Result<()> {
        if !start.x_m.is_finite() {
            return Err(self.err(&format!("{field}.x_m"), format!("{} is not a finite number", start.x_m)));
        }
        if !(start.speed_kmh.is_finite() && start.speed_kmh >= 0.0) {
            return Err(self.err(&format!("{field}.speed_kmh"), format!("{} is out of range, expected a finite number >= 0", start.speed_kmh)));
        }
        if self.scenario.sumo.is_none() && start.lane >= self.scenario.road.lanes {
            return Err(self.err(&format!("{field}.lane"), format!("lane {} does not exist on a road of {} lanes", start.lane, self.scenario.road.lanes)));
        }
        Ok(())
    }
}
