//! The report as text: one table per scenario, backend and parameter set with a row
//! per strategy (as the paper's table I), rendered as markdown or aligned plain text,
//! and the CSV of every run.

use std::collections::BTreeSet;

use super::collisions;
use super::load::Loaded;
use super::stats::{Rate, Spread};
use super::summary::{Group, RunFacts, Summary, swept, value_label};
use crate::cosim::{CollisionKind, CollisionPhase};
use crate::experiment::RunStatus;
use crate::experiment::scenario::DriverLevel;
use crate::{Error, Result};

/// One table: a title, a header, rows of cells, notes below.
struct Table {
    title: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    notes: Vec<String>,
}

/// A rate as `21.0 % [13.9, 30.2]`, or `-` without trials.
fn rate_ci(r: &Rate) -> String {
    r.ci95.map_or("-".into(), |i| format!("{:.1} % [{:.1}, {:.1}]", 100.0 * i.estimate, 100.0 * i.low, 100.0 * i.high))
}

/// A rate as `21.0 %`.
fn rate(r: &Rate) -> String {
    r.ci95.map_or("-".into(), |i| format!("{:.1} %", 100.0 * i.estimate))
}

/// `median [q1, q3]`.
fn quartiles(s: Option<&Spread>, digits: usize) -> String {
    s.map_or("-".into(), |s| format!("{:.d$} [{:.d$}, {:.d$}]", s.median, s.q1, s.q3, d = digits))
}

/// `median (min)`.
fn median_min(s: Option<&Spread>) -> String {
    s.map_or("-".into(), |s| format!("{:.2} ({:.2})", s.median, s.min))
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The strategy tables, one per scenario, backend and parameter set.
fn tables(summary: &Summary) -> Vec<Table> {
    let mut tables: Vec<(Table, bool)> = vec![];
    for (i, g) in summary.groups.iter().enumerate() {
        if i == 0 || !summary.groups[i - 1].key.same_block(&g.key) {
            let classified = summary.groups.iter().any(|o| o.key.same_block(&g.key) && o.classifier.is_some());
            let mut header: Vec<String> = [
                "strategy",
                "runs",
                "collision [95 % CI]",
                "geom. collision",
                "lane change [95 % CI]",
                "LC, no collision [95 % CI]",
                "off-road",
                "LC distance m: median [q1, q3]",
                "LC time s: median [q1, q3]",
                "min gap m: median (min)",
                "min TTC s: median (min)",
                "mean speed km/h",
                "latency ms: median / max p99",
            ]
            .map(String::from)
            .to_vec();
            if classified {
                header.extend(["AUC of P0".to_string(), "accuracy at P0 = 0.5".to_string()]);
            }
            tables.push((Table { title: summary.block_label(&g.key), header, rows: vec![], notes: vec![] }, classified));
        }
        let (table, classified) = tables.last_mut().expect("a table was just started");
        table.rows.push(row(g, *classified));
        if g.completed < g.runs {
            let mut note = format!("{}: {} of {} runs completed", g.key.strategy, g.completed, g.runs);
            if g.ego_not_inserted > 0 {
                note.push_str(&format!("; ego not inserted in {}", g.ego_not_inserted));
            }
            if let Some(e) = &g.first_error {
                note.push_str(&format!("; {} failed (first error: {e})", g.failed));
            }
            table.notes.push(note);
        }
    }
    tables.into_iter().map(|(t, _)| t).collect()
}

/// The cells of a group's row.
fn row(g: &Group, classified: bool) -> Vec<String> {
    let runs = if g.completed == g.runs { g.runs.to_string() } else { format!("{} ({} completed)", g.runs, g.completed) };
    let latency = match (&g.latency_median_ms, g.latency_max_p99_ms) {
        (Some(m), Some(p99)) => format!("{:.3} / {:.3}", m.median, p99),
        _ => "-".into(),
    };
    let mut cells = vec![
        g.key.strategy.clone(),
        runs,
        rate_ci(&g.collision),
        rate(&g.collision_geometry),
        rate_ci(&g.lane_change),
        rate_ci(&g.clean_lane_change),
        rate(&g.off_road),
        quartiles(g.lane_change_distance_m.as_ref(), 1),
        quartiles(g.lane_change_time_s.as_ref(), 2),
        median_min(g.min_gap_m.as_ref()),
        median_min(g.min_ttc_s.as_ref()),
        opt(g.mean_speed_mps.map(|s| 3.6 * s.mean), 1),
        latency,
    ];
    if classified {
        cells.push(opt(g.classifier.and_then(|c| c.auc), 3));
        cells.push(opt(g.classifier.map(|c| c.accuracy_at_half), 3));
    }
    cells
}

/// The classifier table: final `P0` pooled over parameters, per scenario, backend and strategy.
fn classifier_table(summary: &Summary) -> Option<Table> {
    if summary.classifiers.is_empty() {
        return None;
    }
    let header = ["scenario", "strategy", "neighbours (level-0-like / level-1-like)", "AUC of P0", "accuracy at P0 = 0.5"]
        .map(String::from)
        .to_vec();
    let rows = summary
        .classifiers
        .iter()
        .map(|p| {
            let c = &p.classifier;
            vec![
                summary.block_label(&p.key),
                p.key.strategy.clone(),
                format!("{} / {}", c.positives, c.negatives),
                opt(c.auc, 3),
                format!("{:.3}", c.accuracy_at_half),
            ]
        })
        .collect();
    let mut notes = vec![
        "Score: the ego's final P0 of each neighbour with at least one belief update. Positive: type `aggressive` or `level0`; negative: `cautious` or `level1`; other types are not scored. AUC counts ties as one half; at 0.5, P0 >= 0.5 means level-0.".into(),
    ];
    if !summary.driver_levels.is_empty() {
        let name = |l: &DriverLevel| match l {
            DriverLevel::Level0 => "positive",
            DriverLevel::Level1 => "negative",
            DriverLevel::Unscored => "not scored",
        };
        let mapped: Vec<String> = summary.driver_levels.iter().map(|(t, l)| format!("`{t}` {}", name(l))).collect();
        notes.push(format!("The scenarios' `sumo.driver_levels` come first: {}.", mapped.join(", ")));
    }
    Some(Table { title: "Classifier: final P0 against the true driver type".into(), header, rows, notes })
}

/// The collision taxonomy table: the ego's collisions by the judge per kind and phase,
/// a row per group; `None` when no run collided.
fn collision_table(summary: &Summary) -> Option<Table> {
    let groups = &summary.groups;
    if groups.iter().all(|g| g.ego_collisions.collisions == 0) {
        return None;
    }
    let kinds: Vec<CollisionKind> = CollisionKind::ALL
        .into_iter()
        .filter(|&k| k != CollisionKind::Unknown || groups.iter().any(|g| g.ego_collisions.kind(k).count > 0))
        .collect();
    let mut header = vec!["scenario".to_string(), "strategy".into(), "ego collisions".into()];
    header.extend(kinds.iter().map(|k| k.label()));
    header.extend(CollisionPhase::ALL.map(|p| format!("{} LC", p.name())));
    let rows = groups
        .iter()
        .map(|g| {
            let c = &g.ego_collisions;
            let mut cells = vec![summary.block_label(&g.key), g.key.strategy.clone(), c.collisions.to_string()];
            cells.extend(kinds.iter().map(|&k| match (c.kind(k).count, c.telling_median(k)) {
                (0, _) => "0".to_string(),
                (n, Some(v)) => format!("{n} ({v:.1})"),
                (n, None) => n.to_string(),
            }));
            cells.extend(CollisionPhase::ALL.map(|p| c.phase(p).to_string()));
            cells
        })
        .collect();
    let notes = vec![format!(
        "Every ego collision of a completed run by the simulator's judge (first per pair of vehicles; SUMO's list, or rectangle overlap in the kinematic backend), classified from the states at the last step before contact. Kinds: at insertion, less than {} s after the start of the run; otherwise, with the two bodies overlapping across the road by at least {} m, ego into leader or follower into ego by whose centre is ahead; otherwise side contact. In brackets: the median closing speed then, m/s (along the road; across it for side contact). Phase of the lane change (LC): before, the ego's centre not yet {} m off its start lane's centre line; during, from then until the lane change settled; after, from then on.",
        crate::cosim::taxonomy::AT_INSERTION_S,
        crate::cosim::taxonomy::LATERAL_OVERLAP_MIN_M,
        crate::cosim::taxonomy::LANE_DEPARTURE_M
    )];
    Some(Table { title: "Ego collisions by kind and by lane-change phase".into(), header, rows, notes })
}

fn markdown_table(t: &Table) -> String {
    let line = |cells: &[String]| format!("| {} |\n", cells.iter().map(|c| c.replace('|', "\\|")).collect::<Vec<_>>().join(" | "));
    let mut s = format!("## {}\n\n", t.title);
    s.push_str(&line(&t.header));
    s.push_str(&format!("|{}\n", t.header.iter().enumerate().map(|(i, _)| if i == 0 { ":---|" } else { "---:|" }).collect::<String>()));
    for r in &t.rows {
        s.push_str(&line(r));
    }
    for n in &t.notes {
        s.push_str(&format!("\n{n}\n"));
    }
    s.push('\n');
    s
}

fn text_table(t: &Table) -> String {
    let widths: Vec<usize> =
        (0..t.header.len()).map(|i| t.rows.iter().chain([&t.header]).map(|r| r[i].chars().count()).max().unwrap_or(0)).collect();
    let line = |cells: &[String]| {
        let padded: Vec<String> =
            cells.iter().zip(&widths).enumerate().map(|(i, (c, w))| if i == 0 { format!("{c:<w$}") } else { format!("{c:>w$}") }).collect();
        format!("  {}\n", padded.join("  ").trim_end())
    };
    let mut s = format!("{}\n", t.title);
    s.push_str(&line(&t.header));
    for r in &t.rows {
        s.push_str(&line(r));
    }
    for n in &t.notes {
        s.push_str(&format!("  note: {n}\n"));
    }
    s
}

impl Summary {
    fn all_tables(&self) -> Vec<Table> {
        let mut all = tables(self);
        all.extend(collision_table(self));
        all.extend(classifier_table(self));
        all
    }

    /// The report as markdown (`tables.md`): a preamble saying how the numbers are
    /// made, then every table.
    #[must_use]
    pub fn table_markdown(&self) -> String {
        let mut s = String::from("# Report\n\n");
        s.push_str(&format!(
            "{} run records. Rates are over completed runs, with 95 % Wilson score intervals in percent. Collision: the simulator's judge (SUMO's collision list; rectangle overlap in the kinematic backend); geom. collision: overlap of the true rectangles. Lane change (LC): the ego's centre held within 0.5 m of the target lane's centre line for 1 s; \"LC, no collision\" also asks that the ego neither collided nor left the road (the paper's lane-change rate seems to count this: its nominal 78 % + 21 % collisions make 99 %). LC distance is travelled from the start; LC time is counted from the start of the run (the ego's insertion in `flow`). Min gap and min TTC: median over runs (smallest over runs). Latency: median of the per-run medians / largest per-run 99th percentile.\n\n",
            self.records
        ));
        if !self.skipped.is_empty() {
            s.push_str(&format!("**{} file(s) skipped:**\n\n", self.skipped.len()));
            for (file, why) in &self.skipped {
                s.push_str(&format!("- `{file}`: {why}\n"));
            }
            s.push('\n');
        }
        for t in self.all_tables() {
            s.push_str(&markdown_table(&t));
        }
        s
    }

    /// The tables as aligned plain text for a terminal.
    #[must_use]
    pub fn table_text(&self) -> String {
        self.all_tables().iter().map(text_table).collect::<Vec<_>>().join("\n")
    }
}

/// `runs.csv`: one row per run, every parameter a column.
pub fn runs_csv(loaded: &Loaded) -> Result<Vec<u8>> {
    let params: BTreeSet<&String> = loaded.runs.iter().flat_map(|r| swept(&r.record).map(|(k, _)| k)).collect();
    let mut w = csv::Writer::from_writer(vec![]);
    let mut header: Vec<&str> = vec!["file", "scenario", "version", "backend", "strategy", "seed"];
    header.extend(params.iter().map(|p| p.as_str()));
    header.extend([
        "status",
        "collided",
        "collided_geometry",
        "off_road",
        "lane_change_distance_m",
        "lane_change_time_s",
        "min_gap_m",
        "min_ttc_s",
        "mean_speed_mps",
        "latency_median_ms",
        "latency_p99_ms",
        "first_collision_kind",
        "first_collision_phase",
        "first_collision_other",
        "first_collision_closing_speed_mps",
        "first_collision_lateral_closing_speed_mps",
    ]);
    let csv_err = |e: csv::Error| Error::invalid("runs.csv", e.to_string());
    w.write_record(&header).map_err(csv_err)?;
    for run in &loaded.runs {
        let r = &run.record;
        let f = RunFacts::of(r);
        let num = |v: Option<f64>| v.map_or_else(String::new, |v| v.to_string());
        let flag = |v: Option<bool>| v.map_or_else(String::new, |v| v.to_string());
        let status = match &r.status {
            RunStatus::Completed => "completed",
            RunStatus::EgoNotInserted { .. } => "ego_not_inserted",
            RunStatus::Failed { .. } => "failed",
        };
        let mut cells = vec![
            run.path.display().to_string(),
            r.scenario.name.clone(),
            r.scenario.version.to_string(),
            r.backend.clone(),
            r.strategy.clone(),
            r.seed.to_string(),
        ];
        cells.extend(params.iter().map(|p| r.parameters.get(*p).map(value_label).unwrap_or_default()));
        cells.extend([
            status.to_string(),
            flag(f.map(|f| f.collided)),
            flag(f.map(|f| f.collided_geometry)),
            flag(f.map(|f| f.off_road)),
            num(f.and_then(|f| f.lane_change.map(|l| l.0))),
            num(f.and_then(|f| f.lane_change.map(|l| l.1))),
            num(f.and_then(|f| f.min_gap_m)),
            num(f.and_then(|f| f.min_ttc_s)),
            num(f.map(|f| f.mean_speed_mps)),
            num(f.and_then(|f| f.latency_ms.map(|l| l.0))),
            num(f.and_then(|f| f.latency_ms.map(|l| l.1))),
        ]);
        let first = collisions::first(r);
        cells.extend([
            first.map_or_else(String::new, |e| e.kind.name().to_string()),
            first.map_or_else(String::new, |e| e.phase.name().to_string()),
            first.map_or_else(String::new, |e| e.other.clone()),
            num(first.and_then(|e| e.closing_speed_mps)),
            num(first.and_then(|e| e.lateral_closing_speed_mps)),
        ]);
        w.write_record(&cells).map_err(csv_err)?;
    }
    w.into_inner().map_err(|e| Error::invalid("runs.csv", e.to_string()))
}
