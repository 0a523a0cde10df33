//! Loading a scenario file: its kind's defaults underneath, a `base` file merged in,
//! `--set` overrides on top, every field validated, and errors blamed on the override that
//! caused them.

use std::path::{Path, PathBuf};

use super::{FlowDemand, MAX_DURATION_S, MAX_HUMANS, MAX_LANES, MAX_POSITION_M, Scenario, ScenarioKind, Start, check_name};
use crate::config::{MAX_SPEED_KMH, parse_toml, plain_message, range_text, show};
use crate::geometry::Road;
use crate::{Error, Result};

/// What a `flow` scenario holds unless the scenario says otherwise: the motorway mode beyond
/// the paper (DESIGN section 10, docs/motorway-mode.md) and a belief that classifies SUMO's
/// drivers (DESIGN section 11, docs/classifier.md: the `rss` rule with the `signalled` box,
/// AUC 0.82-0.84 on fresh seeds, results/flow-belief). `[sumo]` applies only to a scenario
/// that has one. Paper scenarios keep the paper's form, every extension off.
pub const FLOW_DEFAULTS: &str = "\
[sumo]
announce_lane_change = true

[core.safety]
safe_distance_ahead = true
cut_in = true
cut_in_grading_m = 2.5
cut_in_weight = 0.2
cut_in_hard_brake_mps2 = 5.5
lateral_reaction = true

[core.prediction]
level0_others = \"constant_speed\"
safe_distance_ahead = \"level1\"

[core.belief]
update = \"likelihood\"
distance = \"longitudinal\"
noise = 0.2
p_min = 1e-6
prior_p0 = 0.5

[core.disturbance]
driver_lateral = \"signalled\"
";

/// The table with the defaults of its kind underneath (see [`FLOW_DEFAULTS`]).
fn with_kind_defaults(table: toml::Table) -> toml::Table {
    if table.get("kind").and_then(toml::Value::as_str) != Some("flow") {
        return table;
    }
    let mut under: toml::Table = toml::from_str(FLOW_DEFAULTS).expect("the flow defaults are valid TOML");
    if !table.contains_key("sumo") {
        under.remove("sumo");
    }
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

/// The table of a scenario file merged onto that of its `base` file, if it names one, or onto
/// those of its `base` files merged in the order given (a list: a scenario and fragments
/// that change part of it, e.g. `experiments/scenarios/paper-belief.toml`).
fn with_base(mut table: toml::Table, path: &Path, depth: usize) -> Result<toml::Table> {
    let Some(base) = table.remove("base") else { return Ok(table) };
    let label = path.display().to_string();
    let expected = || Error::config(&label, "base", "expected the path of another scenario file, or a list of them");
    let bases: Vec<&str> = match &base {
        toml::Value::String(one) => vec![one.as_str()],
        toml::Value::Array(many) if !many.is_empty() => many.iter().map(toml::Value::as_str).collect::<Option<_>>().ok_or_else(expected)?,
        _ => return Err(expected()),
    };
    if depth > 8 {
        return Err(Error::config(&label, "base", "a chain of more than 8 base files (a cycle?)"));
    }
    let mut merged = toml::Table::new();
    for base in bases {
        let base_path = path.parent().unwrap_or(Path::new(".")).join(base);
        let text = std::fs::read_to_string(&base_path).map_err(|e| Error::io(&base_path, e))?;
        let mut one = with_base(parse_toml(&text, &base_path.display().to_string())?, &base_path, depth + 1)?;
        rebase_paths(&mut one, Path::new(base).parent().unwrap_or(Path::new("")));
        merge(&mut merged, one);
    }
    merge(&mut merged, table);
    Ok(merged)
}

/// A base file's relative paths (`sumo.config`) made relative to the file that names it,
/// which names the base by `base_dir`/...: a path is relative to the file it is written in.
fn rebase_paths(table: &mut toml::Table, base_dir: &Path) {
    if base_dir.as_os_str().is_empty() {
        return;
    }
    if let Some(toml::Value::String(config)) = table.get_mut("sumo").and_then(toml::Value::as_table_mut).and_then(|t| t.get_mut("config")) {
        if Path::new(config.as_str()).is_relative() {
            *config = base_dir.join(config.as_str()).display().to_string();
        }
    }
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

/// How errors caused by a `--set` override name their origin.
pub const COMMAND_LINE: &str = "command line --set";

/// True when an error on `field` (saying `reason`) concerns the override of `key`: the same
/// field, one inside the other, or the overridden field named (dotted, as cross-field
/// checks name them) in the reason.
fn related(key: &str, field: &str, reason: &str) -> bool {
    let inside = |outer: &str, inner: &str| inner.strip_prefix(outer).is_some_and(|rest| rest.starts_with('.') || rest.starts_with('['));
    let named = key.strip_prefix("core.").unwrap_or(key);
    key == field || inside(key, field) || inside(field, key) || named.contains('.') && reason.contains(named)
}

/// The override an error on `field` (saying `reason`) concerns, as `<origin> <key>=<value>`.
fn culprit(overrides: &[(String, String)], origin: &str, field: &str, reason: &str) -> Option<String> {
    overrides.iter().find(|(k, _)| related(k, field, reason)).map(|(k, v)| format!("{origin} {k}={v}"))
}

/// A configuration error blamed on the override it concerns (see [`COMMAND_LINE`]) instead
/// of the file; other errors unchanged. For checks made after loading, e.g. the lanes of
/// the kinematic backend's road.
#[must_use]
pub fn blame_override(error: Error, overrides: &[(String, String)], origin: &str) -> Error {
    match error {
        Error::Config { path, field, reason } => {
            Error::Config { path: culprit(overrides, origin, &field, &reason).unwrap_or(path), field, reason }
        }
        other => other,
    }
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
        Self::from_toml_with(text, path, &[], COMMAND_LINE)
    }

    /// Read a scenario file with fields overridden: each override is a dotted field
    /// name (`flow.density_veh_h_lane`, `core.timing.horizon`) and a TOML value
    /// (`1200`, `"cautious"`, `true`); a bare word that is not TOML is taken as a string.
    /// An error caused by an override names it as coming from the command line.
    pub fn load_with(path: &Path, overrides: &[(String, String)]) -> Result<Self> {
        Self::load_with_origin(path, overrides, COMMAND_LINE)
    }

    /// [`Self::load_with`], with errors caused by an override blamed on `origin`
    /// (`command line --set`, `sweep.toml [grid]`) and the override, not on the file.
    pub fn load_with_origin(path: &Path, overrides: &[(String, String)], origin: &str) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml_with(&text, path, overrides, origin)
    }

    /// Parse scenario text, apply overrides (errors they cause blamed on `origin`),
    /// validate. A file may name another as its `base` (relative to itself): it then
    /// holds only what differs from that one.
    pub fn from_toml_with(text: &str, path: &Path, overrides: &[(String, String)], origin: &str) -> Result<Self> {
        let label = path.display().to_string();
        let raw: toml::Table = parse_toml(text, &label)?;
        let plain = overrides.is_empty() && !raw.contains_key("base");
        let mut table = with_base(raw, path, 0)?;
        let blame = |field: &str, reason: &str| culprit(overrides, origin, field, reason);
        for (key, value) in overrides {
            set_dotted(&mut table, key, parse_value(value))
                .map_err(|reason| Error::config(format!("{origin} {key}={value}"), key, reason))?;
        }
        if plain {
            // Straight from the text first, so that errors carry line numbers.
            let _: Scenario = parse_toml(text, &label)?;
        }
        let table = with_kind_defaults(table);
        let scenario: Scenario = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
            let field = e.path().to_string();
            let message = plain_message(e.inner().message());
            match blame(&field, &message) {
                Some(culprit) => Error::config(culprit, field, message),
                None if field == "." => Error::Parse { path: label.clone(), message },
                None => Error::config(&label, field, message),
            }
        })?;
        let loaded = Self { scenario, path: path.to_path_buf() };
        loaded.validate().map_err(|e| blame_override(e, overrides, origin))?;
        Ok(loaded)
    }

    /// Resolve a path of the scenario relative to its file.
    #[must_use]
    pub fn resolve(&self, p: &Path) -> PathBuf {
        if p.is_absolute() { p.to_path_buf() } else { self.path.parent().unwrap_or(Path::new(".")).join(p) }
    }

    /// The SUMO config path, resolved; an error when the scenario has no `[sumo]`.
    pub fn sumo_config(&self) -> Result<PathBuf> {
        let sumo = self.scenario.sumo.as_ref().ok_or_else(|| self.err("sumo", "missing: this scenario has no [sumo] section"))?;
        Ok(self.resolve(&sumo.config))
    }

    fn err(&self, field: &str, reason: impl Into<String>) -> Error {
        Error::config(self.path.display().to_string(), field, reason)
    }

    /// Check every field against its plausible range (listed in docs/input-limits.md) and the
    /// fields against each other; errors name the file, the field and the range. Lanes and
    /// positions are checked against the road here when the scenario can only run on the
    /// kinematic backend, else by [`Self::check_on_road`] and the SUMO backend.
    pub fn validate(&self) -> Result<()> {
        let s = &self.scenario;
        let label = self.path.display().to_string();
        s.core.validate(&label).map_err(|e| match e {
            Error::Config { path, field, reason } => Error::Config { path, field: format!("core.{field}"), reason },
            other => other,
        })?;
        check_name(&s.name, 100).map_err(|reason| self.err("name", reason))?;
        let period = s.core.timing.decision_period_s;
        self.within("duration_s", s.duration_s, period, MAX_DURATION_S, "s (at least core.timing.decision_period_s)")?;
        self.within("sensor_radius_m", s.sensor_radius_m, 1.0, 1000.0, "m")?;
        if s.sensor_ahead_m != 0.0 {
            let expected = format!("0 (off) or a number in [{}, 1000] m (sensor_radius_m up)", show(s.sensor_radius_m));
            if !(s.sensor_ahead_m.is_finite() && (s.sensor_radius_m..=1000.0).contains(&s.sensor_ahead_m)) {
                return Err(self.err("sensor_ahead_m", format!("{} is out of range, expected {expected}", show(s.sensor_ahead_m))));
            }
        }
        self.within("mismatch_scale", s.mismatch_scale, 0.0, 100.0, "")?;
        if !(1..=MAX_LANES).contains(&s.road.lanes) {
            return Err(self.err("road.lanes", format!("{} is out of range, expected 1 to {MAX_LANES} lanes", s.road.lanes)));
        }
        self.within("road.lane_width", s.road.lane_width, 2.0, 6.0, "m")?;
        if let Some(step) = s.kinematic_step_s {
            self.within("kinematic_step_s", step, 0.01, period, "s (at most core.timing.decision_period_s)")?;
            if crate::sim::levelk::steps_per_decision(period, step).is_err() {
                return Err(self.err(
                    "kinematic_step_s",
                    format!("{step} s does not divide core.timing.decision_period_s = {period} s into whole steps"),
                ));
            }
        }
        match s.kind {
            ScenarioKind::Paper | ScenarioKind::PaperSumo => {
                let ego = s.ego.as_ref().ok_or_else(|| self.err("ego", "missing: a paper scenario needs an [ego] start"))?;
                self.check_start("ego", ego)?;
                if s.humans.len() > MAX_HUMANS {
                    return Err(self.err("humans", format!("{} humans is out of range, expected at most {MAX_HUMANS}", s.humans.len())));
                }
                let mut ids = std::collections::BTreeSet::new();
                for (i, h) in s.humans.iter().enumerate() {
                    self.check_start(&format!("humans[{i}]"), &h.start())?;
                    let field = format!("humans[{i}].id");
                    check_name(&h.id, 64).map_err(|reason| self.err(&field, reason))?;
                    if h.id.chars().any(char::is_whitespace) || h.id == crate::experiment::EGO_ID || !ids.insert(h.id.as_str()) {
                        return Err(self.err(&field, format!("`{}` has a space, is repeated or is reserved for the ego", h.id)));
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
                match (f.demand, f.density_veh_h_lane) {
                    (FlowDemand::Generated, Some(d)) => {
                        self.within("flow.density_veh_h_lane", d, 1.0, 3600.0, "vehicles per hour per lane")?
                    }
                    (FlowDemand::Generated, None) => {
                        return Err(self.err(
                            "flow.density_veh_h_lane",
                            "missing: generated flows need a density (or set flow.demand = \"config\" for the config's own traffic)",
                        ));
                    }
                    (FlowDemand::Config, _) => {}
                }
                if i64::from(f.insert_lane) == i64::from(s.target_lane) {
                    return Err(self
                        .err("flow.insert_lane", format!("{} is the target lane: the ego would start where it is to go", f.insert_lane)));
                }
                self.within("flow.aggressive_share", f.aggressive_share, 0.0, 1.0, "")?;
                self.within("flow.warmup_s", f.warmup_s, 0.0, MAX_DURATION_S, "s")?;
                self.within("flow.insert_x_m", f.insert_x_m, 0.0, MAX_POSITION_M, "m")?;
                self.within("flow.section_m", f.section_m, 1.0, MAX_POSITION_M, "m")?;
                self.within("flow.insert_timeout_s", f.insert_timeout_s, 0.1, MAX_DURATION_S, "s")?;
            }
        }
        if let Some(sumo) = &s.sumo {
            self.within("sumo.origin_m", sumo.origin_m, 0.0, MAX_POSITION_M, "m")?;
            check_extra_args(&sumo.extra_args).map_err(|reason| self.err("sumo.extra_args", reason))?;
        } else {
            self.check_on_road(&s.road, "a road of")?;
        }
        Ok(())
    }

    /// Check that the target lane and every start lane exist on `road` (the kinematic
    /// backend's road, whether or not the scenario also has a `[sumo]` section);
    /// `whose` says which road in the message.
    pub fn check_on_road(&self, road: &Road, whose: &str) -> Result<()> {
        let s = &self.scenario;
        let lanes = road.lanes;
        let missing = |field: &str, lane: u32| {
            self.err(
                field,
                format!("lane {lane} does not exist on {whose} {lanes} lanes, expected 0 to {} (0 is the rightmost)", lanes - 1),
            )
        };
        if s.kind != ScenarioKind::Flow && s.target_lane >= lanes {
            return Err(missing("target_lane", s.target_lane));
        }
        if let Some(ego) = s.ego.filter(|e| e.lane >= lanes) {
            return Err(missing("ego.lane", ego.lane));
        }
        if let Some((i, h)) = s.humans.iter().enumerate().find(|(_, h)| h.lane >= lanes) {
            return Err(missing(&format!("humans[{i}].lane"), h.lane));
        }
        Ok(())
    }

    fn within(&self, field: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
        if value.is_finite() && (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(self.err(field, format!("{} is out of range, expected {}", show(value), range_text(lo, hi, unit))))
        }
    }

    fn check_start(&self, field: &str, start: &Start) -> Result<()> {
        self.within(&format!("{field}.x_m"), start.x_m, -MAX_POSITION_M, MAX_POSITION_M, "m")?;
        self.within(&format!("{field}.speed_kmh"), start.speed_kmh, 0.0, MAX_SPEED_KMH, "km/h")
    }
}

/// The SUMO options `sumo.extra_args` may hold: those that change how the simulation runs
/// (step, sublane model, collisions, teleports, insertion, driver defaults, randomness of
/// departures) and those that only quiet SUMO's log (its verbose log is refused: it would mix
/// into lanegame's output). Outputs, inputs, process control
/// (remote ports, help, version) and the seed (each run's own) are refused: they would write
/// outside the run's folder, hang, or change what the run is.
pub const SUMO_OPTIONS_ALLOWED: [&str; 26] = [
    "--step-length",
    "--step-method.ballistic",
    "--lateral-resolution",
    "--collision.action",
    "--collision.mingap-factor",
    "--collision.check-junctions",
    "--collision.stoptime",
    "--time-to-teleport",
    "--time-to-teleport.highways",
    "--time-to-teleport.disconnected",
    "--max-depart-delay",
    "--sloppy-insert",
    "--eager-insert",
    "--random-depart-offset",
    "--scale",
    "--ignore-junction-blocker",
    "--default.speeddev",
    "--default.carfollowmodel",
    "--default.action-step-length",
    "--default.emergencydecel",
    "--lanechange.duration",
    "--lanechange.overtake-right",
    "--emergencydecel.warning-threshold",
    "--no-warnings",
    "--no-step-log",
    "--duration-log.disable",
];

/// Refuse any option of `args` that [`SUMO_OPTIONS_ALLOWED`] does not list, naming it. A
/// token is an option when it starts with `-` and a letter or a second `-`; the others are
/// values (`-1` included).
fn check_extra_args(args: &[String]) -> std::result::Result<(), String> {
    for arg in args {
        let mut chars = arg.chars();
        let is_option = chars.next() == Some('-') && chars.next().is_some_and(|c| c == '-' || c.is_ascii_alphabetic());
        if !is_option {
            continue;
        }
        let name = arg.split_once('=').map_or(arg.as_str(), |(n, _)| n);
        if !SUMO_OPTIONS_ALLOWED.contains(&name) {
            return Err(format!(
                "`{}` is not allowed: extra_args may change how SUMO simulates (e.g. --step-length, --lateral-resolution, --collision.action), not its outputs, inputs, seed or process (docs/input-limits.md lists the options)",
                crate::error::printable(name)
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::related;
    use crate::experiment::scenario::LoadedScenario;

    #[test]
    fn a_base_file_in_another_folder_keeps_its_paths_relative_to_itself() {
        let dir = tempfile::tempdir().unwrap();
        let nested = dir.path().join("a/b");
        std::fs::create_dir_all(&nested).unwrap();
        let bundled = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/flow-onramp.toml");
        let file = nested.join("mine.toml");
        std::fs::write(&file, format!("base = {:?}\nsensor_ahead_m = 0.0\n", bundled.display().to_string())).unwrap();
        let loaded = LoadedScenario::load(&file).unwrap();
        let config = loaded.sumo_config().unwrap().canonicalize().unwrap();
        let expected = bundled.parent().unwrap().join("../ramp3/merge.sumocfg").canonicalize().unwrap();
        assert_eq!(config, expected);
        // A relative base is rebased by its folder; the including file's own paths stay its own.
        let relative = pathdiff(&bundled, &nested);
        std::fs::write(&file, format!("base = {relative:?}\n")).unwrap();
        assert_eq!(LoadedScenario::load(&file).unwrap().sumo_config().unwrap().canonicalize().unwrap(), expected);
        std::fs::write(&file, format!("base = {relative:?}\n[sumo]\nconfig = \"mine.sumocfg\"\n")).unwrap();
        assert_eq!(LoadedScenario::load(&file).unwrap().sumo_config().unwrap(), nested.join("mine.sumocfg"));
    }

    /// Flow scenarios get the classifying belief unless they say otherwise; paper scenarios
    /// keep the paper's belief and predictions.
    #[test]
    fn the_belief_defaults_follow_the_scenario_kind() {
        use crate::config::{ActionDistance, DriverLateral, Level0Others, NeighbourGaps, UpdateRule};
        let bundled = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios");
        let flow = LoadedScenario::load(&bundled.join("flow.toml")).unwrap().scenario;
        let (b, p) = (&flow.core.belief, &flow.core.prediction);
        assert_eq!(
            (b.update, b.distance, b.noise, b.p_min, b.prior_p0),
            (UpdateRule::Likelihood, ActionDistance::Longitudinal, 0.2, 1e-6, 0.5)
        );
        assert_eq!((p.level0_others, p.safe_distance_ahead), (Level0Others::ConstantSpeed, NeighbourGaps::Level1));
        assert_eq!(flow.core.disturbance.driver_lateral, DriverLateral::Signalled);
        assert!(flow.sumo.as_ref().unwrap().announce_lane_change);
        // A scenario's own value wins over its kind's default.
        let own = LoadedScenario::load_with(&bundled.join("flow.toml"), &[("core.belief.prior_p0".into(), "0.8".into())]).unwrap();
        assert_eq!(own.scenario.core.belief.prior_p0, 0.8);
        for paper in ["paper.toml", "paper-sumo.toml"] {
            let s = LoadedScenario::load(&bundled.join(paper)).unwrap().scenario;
            assert_eq!(s.core.belief, crate::config::BeliefConfig::default(), "{paper}");
            assert!(s.core.prediction.is_paper() && s.core.disturbance.driver_lateral == DriverLateral::Always, "{paper}");
            assert!(!s.sumo.as_ref().is_some_and(|x| x.announce_lane_change), "{paper}");
        }
    }

    /// A list of base files is merged in order, each one's paths relative to itself, and
    /// the file itself on top; an empty list or one with a non-path is refused in one line.
    #[test]
    fn a_list_of_base_files_is_merged_in_order() {
        let dir = tempfile::tempdir().unwrap();
        let bundled = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sumo_nets/scenarios/flow-onramp.toml");
        let fragment = dir.path().join("fragment.toml");
        std::fs::write(&fragment, "sensor_ahead_m = 0.0\n[core.belief]\nprior_p0 = 1.0\nnoise = 0.3\n").unwrap();
        let file = dir.path().join("mine.toml");
        std::fs::write(&file, format!("base = [{:?}, \"fragment.toml\"]\n[core.belief]\nnoise = 0.25\n", bundled.display().to_string()))
            .unwrap();
        let s = LoadedScenario::load(&file).unwrap();
        assert_eq!((s.scenario.sensor_ahead_m, s.scenario.core.belief.prior_p0, s.scenario.core.belief.noise), (0.0, 1.0, 0.25));
        assert_eq!(s.scenario.name, "flow-onramp");
        assert!(s.sumo_config().unwrap().ends_with("sumo_nets/scenarios/../ramp3/merge.sumocfg"), "{:?}", s.sumo_config());
        for bad in ["base = []\n", "base = [1]\n", "base = 2\n"] {
            std::fs::write(&file, bad).unwrap();
            let e = LoadedScenario::load(&file).unwrap_err().to_string();
            assert!(
                e.contains("`base`") && e.contains("expected the path of another scenario file, or a list of them") && !e.contains('\n'),
                "{bad}: {e}"
            );
        }
    }

    /// `target` relative to `from` (both absolute), through `..` up to the root.
    fn pathdiff(target: &std::path::Path, from: &std::path::Path) -> String {
        let up = from.components().count() - 1;
        format!("{}{}", "../".repeat(up), target.strip_prefix("/").unwrap().display())
    }

    #[test]
    fn an_error_is_blamed_on_the_override_it_concerns_only() {
        assert!(related("ego.lane", "ego.lane", ""));
        assert!(related("humans", "humans[0].x_m", ""));
        assert!(related("core.timing.horizon", "core.timing", ""));
        assert!(related("core.actions.steer_max", "core.actions.steer_nom", "expected ... (at most actions.steer_max)"));
        assert!(related("sumo.origin_m", "ego.x_m", "off route `main` (at sumo.origin_m = 9 m)"));
        assert!(!related("ego", "ego_type", ""));
        assert!(!related("name", "humans[0].id", "\"\" is not a name"));
        assert!(!related("duration_s", "core.timing.decision_period_s", "1e-9 is out of range"));
    }
}
