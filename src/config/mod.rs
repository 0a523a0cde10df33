//! The decision core's parameters: one serde configuration with validated defaults.
//!
//! Every number of DESIGN sections 2 to 7 is here, not buried in code. Speeds are
//! given in km/h in the file (as in the paper) and converted once. A configuration
//! is validated when it is loaded, so nothing downstream re-checks it.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::model::{ActionSet, ActionSetConfig, SpeedLimits, VehicleDims};
use crate::{Error, Result};

mod drivers;
mod safety;

pub use drivers::{
    ActionDistance, BeliefConfig, DisturbanceConfig, DriverLateral, Level0Others, NeighbourGaps, PredictionConfig, UpdateRule,
};
pub use safety::SafetyConfig;

/// Longest prediction horizon the planner accepts (`9^4` sequences per policy).
pub const MAX_HORIZON: usize = 4;

/// All parameters of the decision core.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct CoreConfig {
    /// Decision period, horizon and discount.
    pub timing: TimingConfig,
    /// The modelled car and its speed limits.
    pub vehicle: VehicleConfig,
    /// Magnitudes of the nine actions.
    pub actions: ActionSetConfig,
    /// Reward weights, zones and references.
    pub reward: RewardConfig,
    /// Driver-level estimation.
    pub belief: BeliefConfig,
    /// Disturbance sets of the robust decision.
    pub disturbance: DisturbanceConfig,
    /// Safe-distance rules of the ego's planner, beyond the paper (all off by default).
    pub safety: SafetyConfig,
    /// The level-k predictions (the paper's by default; left out of the digest then).
    #[serde(skip_serializing_if = "PredictionConfig::is_paper")]
    pub prediction: PredictionConfig,
}

/// Decision period, horizon and discount (DESIGN section 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingConfig {
    /// Time between decisions, also the prediction step (s).
    pub decision_period_s: f64,
    /// Number of prediction steps `N` (1 to 4).
    pub horizon: usize,
    /// Discount factor `lambda` in [0, 1].
    pub discount: f64,
}

impl Default for TimingConfig {
    fn default() -> Self {
        Self { decision_period_s: 0.5, horizon: 2, discount: 0.8 }
    }
}

/// The modelled car (DESIGN section 2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleConfig {
    /// Body length (m).
    pub length_m: f64,
    /// Body width (m).
    pub width_m: f64,
    /// Centre of mass to rear axle (m).
    pub l_r_m: f64,
    /// Centre of mass to front axle (m).
    pub l_f_m: f64,
    /// Lowest model speed (km/h).
    pub v_min_kmh: f64,
    /// Highest model speed (km/h).
    pub v_max_kmh: f64,
}

impl Default for VehicleConfig {
    fn default() -> Self {
        Self { length_m: 5.0, width_m: 2.0, l_r_m: 2.5, l_f_m: 2.5, v_min_kmh: 50.0, v_max_kmh: 90.0 }
    }
}

/// Reward weights (`alpha`), zones and references (DESIGN section 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// `alpha1`: per pair of overlapping collision zones.
    pub w_collision: f64,
    /// `alpha2`: collision zone off the paved road.
    pub w_off_road: f64,
    /// `alpha3`: per pair of overlapping safe zones.
    pub w_safe_zone: f64,
    /// `alpha4`, longitudinal: per metre short of the objective point.
    pub w_progress: f64,
    /// `alpha4`, lateral: per metre from the target lane centre.
    pub w_target_lateral: f64,
    /// `alpha5`: per metre from the centre of the current lane.
    pub w_lane_centre: f64,
    /// `alpha6`: per m/s from the reference speed.
    pub w_speed: f64,
    /// Factor on `w_speed` while the centre is not in the target lane.
    pub speed_factor_off_target: f64,
    /// Measure the lateral features where the vehicle would settle if it straightened
    /// out now, and count an unavoidable overshoot off the road as off-road (see
    /// [`crate::game::Reward::own_terms`]); `false` gives the paper's pointwise form.
    pub lateral_settling: bool,
    /// The ego's planner counts a collision at the last prediction step when braking at
    /// full deceleration from there could not keep its collision zone off a slower
    /// vehicle ahead (see [`crate::game::reward::TerminalBraking`]); `false` gives the
    /// paper's form. Predictions of other drivers never use it.
    pub terminal_braking: bool,
    /// Reference speed `v_ref`, the legislated speed (km/h).
    pub v_ref_kmh: f64,
    /// Distance of the objective point ahead of the vehicle at decision time (m).
    pub lookahead_m: f64,
    /// Collision zone length as a multiple of the body length.
    pub collision_scale_length: f64,
    /// Collision zone width as a multiple of the body width.
    pub collision_scale_width: f64,
    /// Safe zone margin ahead of and behind the collision zone (m).
    pub safe_margin_long_m: f64,
    /// Safe zone margin on each side of the collision zone (m).
    pub safe_margin_side_m: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            w_collision: 1e6,
            w_off_road: 1e6,
            w_safe_zone: 1e4,
            w_progress: 100.0,
            w_target_lateral: 3000.0,
            w_lane_centre: 10.0,
            w_speed: 100.0,
            speed_factor_off_target: 0.01,
            v_ref_kmh: 70.0,
            lateral_settling: true,
            terminal_braking: true,
            lookahead_m: 200.0,
            collision_scale_length: 1.1,
            collision_scale_width: 1.25,
            safe_margin_long_m: 2.0,
            safe_margin_side_m: 0.5,
        }
    }
}

/// Serde's test for a field left out at zero.
pub(crate) fn is_zero<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

/// Serde's test for a field left out at `true`.
pub(crate) fn is_true(b: &bool) -> bool {
    *b
}

/// Serde's test for a field left out at 1.
pub(crate) fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// Checks a value against a predicate and names the field when it fails.
pub(crate) struct Checker<'a> {
    path: &'a str,
}

impl Checker<'_> {
    pub(crate) fn check(&self, field: &str, value: f64, ok: bool, expected: &str) -> Result<()> {
        if value.is_finite() && ok {
            Ok(())
        } else {
            Err(Error::config(self.path, field, format!("{} is out of range, expected {expected}", show(value))))
        }
    }

    /// `value` in the closed interval `[lo, hi]` of `unit` (empty for a pure number).
    pub(crate) fn within(&self, field: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
        self.check(field, value, (lo..=hi).contains(&value), &range_text(lo, hi, unit))
    }

    /// `value` in `(0, hi]` of `unit`.
    pub(crate) fn positive_up_to(&self, field: &str, value: f64, hi: f64, unit: &str) -> Result<()> {
        self.check(field, value, value > 0.0 && value <= hi, &format!("a number in (0, {hi}]{}", unit_suffix(unit)))
    }
}

/// A number as a message shows it: plainly, or in exponent form when very large or small
/// (`1e308`, not 309 digits).
#[must_use]
pub fn show(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e9).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

/// `a number in [lo, hi] unit`, the range as error messages and docs/input-limits.md name it.
pub fn range_text(lo: f64, hi: f64, unit: &str) -> String {
    format!("a number in [{lo}, {hi}]{}", unit_suffix(unit))
}

fn unit_suffix(unit: &str) -> String {
    if unit.is_empty() { String::new() } else { format!(" {unit}") }
}

/// Highest speed of any speed field (km/h): motorway traffic with margin.
pub const MAX_SPEED_KMH: f64 = 300.0;
/// Plausible body length of the modelled car (m).
pub const VEHICLE_LENGTH_M: std::ops::RangeInclusive<f64> = 0.5..=30.0;
/// Plausible body width of the modelled car (m).
pub const VEHICLE_WIDTH_M: std::ops::RangeInclusive<f64> = 0.5..=5.0;
/// Decision periods the planner accepts (s).
pub const DECISION_PERIOD_S: (f64, f64) = (0.05, 5.0);
/// Highest reward weight: far above the defaults (1e6), far below overflow.
pub(crate) const MAX_WEIGHT: f64 = 1e9;
/// Most halvings of the disturbance boxes before the nominal fallback (1/64 of a box).
pub(crate) const MAX_FALLBACK_HALVINGS: u32 = 6;

impl CoreConfig {
    /// Parse and validate a configuration from TOML text; `path` names it in errors.
    pub fn from_toml(text: &str, path: &str) -> Result<Self> {
        let config: Self = parse_toml(text, path)?;
        config.validate(path)?;
        Ok(config)
    }

    /// Check every field against its plausible range (listed in docs/input-limits.md) and the
    /// fields against each other; `path` names the source in the error.
    pub fn validate(&self, path: &str) -> Result<()> {
        let c = Checker { path };
        let t = &self.timing;
        c.within("timing.decision_period_s", t.decision_period_s, DECISION_PERIOD_S.0, DECISION_PERIOD_S.1, "s")?;
        if !(1..=MAX_HORIZON).contains(&t.horizon) {
            return Err(Error::config(path, "timing.horizon", format!("{} is out of range, expected 1 to {MAX_HORIZON}", t.horizon)));
        }
        c.within("timing.discount", t.discount, 0.0, 1.0, "")?;

        let v = &self.vehicle;
        c.within("vehicle.length_m", v.length_m, *VEHICLE_LENGTH_M.start(), *VEHICLE_LENGTH_M.end(), "m")?;
        c.within("vehicle.width_m", v.width_m, *VEHICLE_WIDTH_M.start(), *VEHICLE_WIDTH_M.end(), "m")?;
        c.within("vehicle.l_r_m", v.l_r_m, 0.1, 20.0, "m")?;
        c.within("vehicle.l_f_m", v.l_f_m, 0.1, 20.0, "m")?;
        c.within("vehicle.v_min_kmh", v.v_min_kmh, 0.0, MAX_SPEED_KMH, "km/h")?;
        c.check(
            "vehicle.v_max_kmh",
            v.v_max_kmh,
            v.v_max_kmh > v.v_min_kmh && v.v_max_kmh <= MAX_SPEED_KMH,
            &format!("a number in (vehicle.v_min_kmh = {}, {MAX_SPEED_KMH}] km/h", v.v_min_kmh),
        )?;

        let a = &self.actions;
        c.within("actions.accel_max", a.accel_max, 0.0, 20.0, "m/s^2")?;
        c.within("actions.accel_nom", a.accel_nom, 0.0, a.accel_max, "m/s^2 (at most actions.accel_max)")?;
        // Braking must be possible: the terminal braking check counts down to a stop.
        c.within("actions.decel_max", a.decel_max, 0.1, 20.0, "m/s^2")?;
        c.within("actions.decel_nom", a.decel_nom, 0.0, a.decel_max, "m/s^2 (at most actions.decel_max)")?;
        c.check(
            "actions.steer_max",
            a.steer_max,
            a.steer_max > 0.0 && a.steer_max < std::f64::consts::FRAC_PI_2,
            "an angle in (0, pi/2) rad",
        )?;
        c.within("actions.steer_nom", a.steer_nom, 0.0, a.steer_max, "rad (at most actions.steer_max)")?;

        let r = &self.reward;
        for (f, x) in [
            ("reward.w_collision", r.w_collision),
            ("reward.w_off_road", r.w_off_road),
            ("reward.w_safe_zone", r.w_safe_zone),
            ("reward.w_progress", r.w_progress),
            ("reward.w_target_lateral", r.w_target_lateral),
            ("reward.w_lane_centre", r.w_lane_centre),
            ("reward.w_speed", r.w_speed),
        ] {
            c.within(f, x, 0.0, MAX_WEIGHT, "")?;
        }
        c.within("reward.speed_factor_off_target", r.speed_factor_off_target, 0.0, 10.0, "")?;
        c.within("reward.safe_margin_long_m", r.safe_margin_long_m, 0.0, 100.0, "m")?;
        c.within("reward.safe_margin_side_m", r.safe_margin_side_m, 0.0, 100.0, "m")?;
        c.within("reward.lookahead_m", r.lookahead_m, 1.0, 10_000.0, "m")?;
        c.within("reward.v_ref_kmh", r.v_ref_kmh, 0.0, MAX_SPEED_KMH, "km/h")?;
        c.within("reward.collision_scale_length", r.collision_scale_length, 1.0, 10.0, "")?;
        c.within("reward.collision_scale_width", r.collision_scale_width, 1.0, 10.0, "")?;

        // 0 keeps every belief at the prior (the frozen-belief ablation).
        c.within("belief.delta_p", self.belief.delta_p, 0.0, 10.0, "")?;
        c.positive_up_to("belief.noise", self.belief.noise, 10.0, "")?;
        c.positive_up_to("belief.p_min", self.belief.p_min, 0.25, "")?;
        c.positive_up_to("belief.prior_p0", self.belief.prior_p0, 1.0, "")?;
        c.check("belief.outlier", self.belief.outlier, (0.0..1.0).contains(&self.belief.outlier), "a number in [0, 1)")?;

        let d = &self.disturbance;
        for (f, x) in [
            ("disturbance.model_x_m", d.model_x_m),
            ("disturbance.model_y_m", d.model_y_m),
            ("disturbance.driver_x_m", d.driver_x_m),
            ("disturbance.driver_y_m", d.driver_y_m),
        ] {
            c.within(f, x, 0.0, 50.0, "m")?;
        }
        c.within("disturbance.driver_p0_min", d.driver_p0_min, 0.0, 1.0, "")?;
        c.within("disturbance.driver_p0_max", d.driver_p0_max, d.driver_p0_min, 1.0, "")?;
        self.safety.validate(&c)
    }

    /// The configuration as TOML text (for `--print-config`).
    #[must_use]
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a configuration of plain numbers always serialises")
    }

    /// The modelled car's dimensions.
    #[must_use]
    pub fn dims(&self) -> VehicleDims {
        let v = &self.vehicle;
        VehicleDims { length: v.length_m, width: v.width_m, l_r: v.l_r_m, l_f: v.l_f_m }
    }

    /// Speed limits in m/s.
    #[must_use]
    pub fn limits(&self) -> SpeedLimits {
        SpeedLimits { v_min: self.vehicle.v_min_kmh / 3.6, v_max: self.vehicle.v_max_kmh / 3.6 }
    }

    /// The action set.
    #[must_use]
    pub fn action_set(&self) -> ActionSet {
        ActionSet::new(&self.actions).steering_for(&self.actions, self.reward.v_ref_kmh / 3.6)
    }
}

/// Parse TOML into `T`, turning any error into one line that names the file and line.
pub fn parse_toml<T: DeserializeOwned>(text: &str, path: &str) -> Result<T> {
    toml::from_str(text).map_err(|e| {
        let at = e.span().map(|s| format!("line {}: ", text[..s.start.min(text.len())].matches('\n').count() + 1)).unwrap_or_default();
        Error::Parse { path: path.to_string(), message: format!("{at}{}", plain_message(e.message())) }
    })
}

/// A deserializer's message on one line, with Rust type names said in words
/// (`expected usize` becomes `expected a whole number >= 0`).
#[must_use]
pub fn plain_message(message: &str) -> String {
    let mut m = message.replace('\n', " ");
    for (rust, words) in
        [("u64", "a whole number >= 0"), ("u32", "a whole number >= 0"), ("usize", "a whole number >= 0"), ("f64", "a number")]
    {
        m = m.replace(&format!("expected {rust}"), &format!("expected {words}"));
    }
    // A value where an enum's name belongs (toml's words for it), a value where a table belongs.
    m = m.replace("invalid type: unit variant, expected string only", "invalid type, expected one of its names as a string");
    if let Some(at) = m.find("expected struct ") {
        let rest = &m[at + "expected struct ".len()..];
        let end = rest.find(|c: char| !c.is_alphanumeric()).unwrap_or(rest.len());
        m = format!("{}expected a table{}", &m[..at], &rest[end..]);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_round_trip_through_toml() {
        let c = CoreConfig::default();
        c.validate("<defaults>").unwrap();
        let back = CoreConfig::from_toml(&c.to_toml(), "<printed>").unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn partial_files_fill_in_defaults() {
        let c = CoreConfig::from_toml("[timing]\nhorizon = 3\n", "x.toml").unwrap();
        assert_eq!(c.timing.horizon, 3);
        assert_eq!(c.timing.discount, 0.8);
    }

    fn err(text: &str) -> String {
        CoreConfig::from_toml(text, "bad.toml").unwrap_err().to_string()
    }

    /// Options at their defaults are left out of a written configuration, so that the
    /// records (and digests) of runs made before an option existed stay the same.
    #[test]
    fn options_at_their_defaults_are_not_written() {
        let json = serde_json::to_string(&CoreConfig::default()).unwrap();
        assert!(
            !json.contains("prior_p0")
                && !json.contains("outlier")
                && !json.contains("prediction")
                && !json.contains("fallback")
                && !json.contains("driver_lateral")
                && !json.contains("driver_p0_"),
            "{json}"
        );
        let mut c = CoreConfig::default();
        c.prediction.level0_others = Level0Others::ConstantSpeed;
        let json = serde_json::to_string(&c).unwrap();
        assert!(json.contains(r#""prediction":{"level0_others":"constant_speed"}"#), "{json}");
        c.prediction.safe_distance_ahead = NeighbourGaps::Level1;
        c.belief.prior_p0 = 0.5;
        c.belief.outlier = 0.03;
        let json = serde_json::to_string(&c).unwrap();
        assert!(
            json.contains(r#""prediction":{"level0_others":"constant_speed","safe_distance_ahead":"level1"}"#)
                && json.contains(r#""prior_p0":0.5,"outlier":0.03"#),
            "{json}"
        );
        let c = CoreConfig::from_toml("[disturbance]\ndriver_lateral = \"signalled\"\n", "x.toml").unwrap();
        assert_eq!(c.disturbance.driver_lateral, DriverLateral::Signalled);
        assert!(serde_json::to_string(&c).unwrap().contains(r#""driver_lateral":"signalled""#));
        let e = err("[disturbance]\ndriver_lateral = \"sometimes\"\n");
        assert!(e.contains("unknown variant `sometimes`, expected `always` or `signalled`") && !e.contains('\n'), "{e}");
    }

    #[test]
    fn bad_values_are_rejected_with_the_field_and_range() {
        assert_eq!(
            err("[vehicle]\nv_min_kmh = 95.0\n"),
            "bad.toml: field `vehicle.v_max_kmh`: 90 is out of range, expected a number in (vehicle.v_min_kmh = 95, 300] km/h"
        );
        assert!(err("[timing]\ndiscount = 1.5\n").contains("`timing.discount`: 1.5 is out of range, expected a number in [0, 1]"));
        assert!(err("[timing]\nhorizon = 0\n").contains("`timing.horizon`: 0 is out of range, expected 1 to 4"));
        assert!(err("[safety]\nreaction_s = -1.0\n").contains("`safety.reaction_s`: -1 is out of range, expected a number in [0, 5] s"));
        assert!(
            err("[safety]\nleader_brake_mps2 = 0.1\n")
                .contains("`safety.leader_brake_mps2`: 0.1 is out of range, expected a number in [0.5, 15] m/s^2")
        );
        assert!(
            err("[safety]\nlateral_margin_m = 3.0\n")
                .contains("`safety.lateral_margin_m`: 3 is out of range, expected a number in [0, 2] m")
        );
        assert!(
            err("[safety]\ncut_in_grading_m = -0.5\n")
                .contains("`safety.cut_in_grading_m`: -0.5 is out of range, expected a number in [0, 10] m")
        );
        assert!(
            err("[safety]\nfallback_halvings = 7\n")
                .contains("`safety.fallback_halvings`: 7 is out of range, expected an integer in [0, 6]")
        );
        assert!(
            err("[safety]\ngap_approach_s = 0.1\n")
                .contains("`safety.gap_approach_s`: 0.1 is out of range, expected a number in [0.5, 60] s")
        );
        assert!(err("[safety]\ncut_in_weight = 0.0\n").contains("`safety.cut_in_weight`: 0 is out of range, expected a number in (0, 1]"));
        assert!(
            err("[safety]\ncut_in_hard_brake_mps2 = 2.0\n")
                .contains("`safety.cut_in_hard_brake_mps2`: 2 is out of range, expected 0 (off) or a number in [3, 15] m/s^2")
        );
        assert!(err("[reward]\nw_collision = nan\n").contains("`reward.w_collision`: NaN is out of range"));
        assert!(err("[belief]\ndelta_p = -0.5\n").contains("`belief.delta_p`"));
        assert!(err("[belief]\nnoise = 0.0\n").contains("`belief.noise`: 0 is out of range, expected a number in (0, 10]"));
        assert!(err("[belief]\np_min = 0.5\n").contains("`belief.p_min`: 0.5 is out of range, expected a number in (0, 0.25]"));
        assert!(err("[belief]\nprior_p0 = 0.0\n").contains("`belief.prior_p0`: 0 is out of range, expected a number in (0, 1]"));
        assert!(err("[belief]\noutlier = 1.0\n").contains("`belief.outlier`: 1 is out of range, expected a number in [0, 1)"));
        assert!(
            err("[prediction]\nsafe_distance_ahead = \"ahead\"\n")
                .contains("unknown variant `ahead`, expected one of `none`, `level1`, `both`")
        );
        assert!(err("[disturbance]\nmodel_y_m = -1.0\n").contains("`disturbance.model_y_m`"));
        let e = err("[disturbance]\ndriver_p0_max = 1.5\n");
        assert!(e.contains("`disturbance.driver_p0_max`") && e.contains("[0, 1]") && !e.contains('\n'), "{e}");
        let e = err("[disturbance]\ndriver_p0_min = 0.6\ndriver_p0_max = 0.5\n");
        assert!(e.contains("`disturbance.driver_p0_max`: 0.5 is out of range, expected a number in [0.6, 1]"), "{e}");
    }

    #[test]
    fn implausible_values_and_contradictions_are_rejected_with_the_range() {
        assert!(
            err("[vehicle]\nv_max_kmh = 1e308\n")
                .contains("`vehicle.v_max_kmh`: 1e308 is out of range, expected a number in (vehicle.v_min_kmh = 50, 300] km/h")
        );
        assert!(
            err("[timing]\ndecision_period_s = 1e-9\n")
                .contains("`timing.decision_period_s`: 1e-9 is out of range, expected a number in [0.05, 5] s")
        );
        assert!(err("[timing]\ndecision_period_s = 1e308\n").contains("[0.05, 5] s"));
        assert!(err("[actions]\nsteer_nom = 0.02\n").contains(
            "`actions.steer_nom`: 0.02 is out of range, expected a number in [0, 0.017453292519943295] rad (at most actions.steer_max)"
        ));
        assert!(
            err("[actions]\ndecel_max = 0.0\n").contains("`actions.decel_max`: 0 is out of range, expected a number in [0.1, 20] m/s^2")
        );
        assert!(err("[actions]\naccel_nom = 5.0\n").contains("at most actions.accel_max"));
        assert!(err("[reward]\nw_speed = 1e300\n").contains("`reward.w_speed`"));
        assert!(err("[vehicle]\nlength_m = 1e5\n").contains("[0.5, 30] m"));
        // The motorway speeds someone runs on a 160 km/h net are accepted.
        CoreConfig::from_toml("[vehicle]\nv_min_kmh = 0.0\nv_max_kmh = 250.0\n[reward]\nv_ref_kmh = 160.0\n", "fast.toml").unwrap();
    }

    #[test]
    fn type_errors_are_said_in_words() {
        let e = err("[timing]\nhorizon = 2.5\n");
        assert!(e.contains("expected a whole number >= 0") && !e.contains("usize"), "{e}");
    }

    #[test]
    fn unknown_fields_and_syntax_errors_name_the_line() {
        let e = err("[timing]\n\nhorizn = 2\n");
        assert!(e.starts_with("bad.toml: line 3: unknown field `horizn`"), "{e}");
        assert!(!e.contains('\n'));
        assert!(err("[timing\n").starts_with("bad.toml: line 1:"));
    }
}
