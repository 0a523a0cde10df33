//! `snapshots.png`: one seed at a few instants (rows) for nominal, adaptive and robust
//! side by side (columns), from their traces, as the paper's fig. 4: the road and its
//! lanes, the vehicles as rectangles (ego blue, humans red), and around each neighbour
//! the safe zone grown by its disturbance box, `s (+) W_i`, as the ego saw it at its
//! latest decision.

use std::path::Path;

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::{FONT, render, titled};
use crate::Result;
use crate::cosim::{TraceDecision, TraceRow};
use crate::experiment::RunStatus;
use crate::game::ZoneShape;
use crate::geometry::{Obb, Road};
use crate::model::VehicleDims;
use crate::report::load::{Loaded, LoadedRun};
use crate::report::summary::{GroupKey, Summary, strategy_rank};

/// The strategies drawn, in column order.
const STRATEGIES: [&str; 3] = ["nominal", "adaptive", "robust"];

/// The instants drawn, after the start of each trace (s).
const OFFSETS_S: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];

/// One column: a run and its trace.
pub(in crate::report) struct Column<'a> {
    run: &'a LoadedRun,
    trace: Vec<TraceRow>,
}

/// The seed and runs to draw.
pub(in crate::report) struct Choice<'a> {
    /// The seed.
    pub seed: u64,
    columns: Vec<Column<'a>>,
}

/// Read a trace (JSON Lines of [`TraceRow`]).
fn read_trace(path: &Path) -> std::result::Result<Vec<TraceRow>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| format!("{} line {}: {e}", path.display(), i + 1)))
        .collect()
}

/// The smallest seed (or `seed`) for which one scenario, backend and parameter set has
/// readable traces of at least two of the drawn strategies. Unreadable traces are
/// warned about and passed over.
pub(in crate::report) fn choose<'a>(loaded: &'a Loaded, seed: Option<u64>, warnings: &mut Vec<String>) -> Option<Choice<'a>> {
    let mut candidates: Vec<(GroupKey, &LoadedRun)> = loaded
        .runs
        .iter()
        .filter(|r| STRATEGIES.contains(&r.record.strategy.as_str()) && r.record.status == RunStatus::Completed)
        .filter(|r| seed.is_none_or(|s| r.record.seed == s) && r.trace_path().is_file())
        .map(|r| (GroupKey::of(&r.record), r))
        .collect();
    candidates.sort_by(|a, b| a.1.record.seed.cmp(&b.1.record.seed).then_with(|| a.0.order(&b.0)));
    let mut sets: Vec<Vec<&LoadedRun>> = vec![];
    for (i, (key, run)) in candidates.iter().enumerate() {
        let same_set = i > 0 && candidates[i - 1].1.record.seed == run.record.seed && candidates[i - 1].0.same_block(key);
        match sets.last_mut() {
            Some(set) if same_set => set.push(run),
            _ => sets.push(vec![run]),
        }
    }
    for set in sets.into_iter().filter(|s| s.len() >= 2) {
        let columns: Vec<Column> = set
            .into_iter()
            .filter_map(|run| match read_trace(&run.trace_path()) {
                Ok(trace) if !trace.is_empty() => Some(Column { run, trace }),
                Ok(_) => None,
                Err(e) => {
                    warnings.push(format!("snapshots: trace not used: {e}"));
                    None
                }
            })
            .collect();
        if columns.len() >= 2 {
            return Some(Choice { seed: columns[0].run.record.seed, columns });
        }
    }
    None
}

/// The road of a run, as its simulator had it.
fn road_of(run: &LoadedRun) -> Road {
    run.record.outcome.as_ref().map_or(Road::paper(), |o| o.road.clone())
}

/// The convex polygon `obb (+) [-hx, hx] x [-hy, hy]` (a rectangle grown by an
/// axis-aligned box), counter-clockwise.
fn grown_outline(obb: &Obb, (hx, hy): (f64, f64)) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> =
        obb.corners().iter().flat_map(|c| [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)].map(|(dx, dy)| (c.x + dx, c.y + dy))).collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    // Andrew's monotone chain.
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = vec![];
    for pass in [pts.clone(), pts.iter().rev().copied().collect()] {
        let start = hull.len();
        for p in pass {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 1e-12 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The trace row shown at `t`: the last one at or before it, with the latest decision.
fn row_at(trace: &[TraceRow], t: f64) -> (&TraceRow, Option<&TraceDecision>) {
    let i = trace.iter().rposition(|r| r.time_s <= t + 1e-6).unwrap_or(0);
    (&trace[i], trace[..=i].iter().rev().find_map(|r| r.decision.as_ref()))
}

const EGO: RGBColor = RGBColor(31, 119, 180);
const HUMAN: RGBColor = RGBColor(214, 39, 40);
const ZONE: RGBColor = RGBColor(140, 0, 0);
const PANEL: (u32, u32) = (600, 210);

/// Draw the snapshots of `choice` to `dest`.
pub(in crate::report) fn draw(summary: &Summary, choice: &mut Choice, dest: &Path) -> Result<()> {
    choice.columns.sort_by(|a, b| strategy_rank(&a.run.record.strategy).cmp(&strategy_rank(&b.run.record.strategy)));
    // The columns share scenario and parameters, so their road.
    let road = road_of(choice.columns[0].run);
    let span = choice.columns.iter().map(|c| c.trace[c.trace.len() - 1].time_s - c.trace[0].time_s).fold(f64::INFINITY, f64::min);
    let offsets: Vec<f64> = OFFSETS_S.iter().copied().filter(|o| *o <= span + 1e-6).collect();
    let (rows, cols) = (offsets.len(), choice.columns.len());
    let first = &choice.columns[0].run.record;
    let title =
        format!("Snapshots of seed {}: ego blue, humans red; dashed: s \u{2295} W_i of each neighbour as the ego saw it", choice.seed);
    let subtitle = format!(
        "{}; the box at each instant is from the ego's latest decision (nominal: W_i = 0)",
        summary.block_label(&GroupKey::of(first))
    );
    render(dest, (PANEL.0 * cols as u32, PANEL.1 * rows as u32 + 66), |root| {
        let body = titled(root, &title, &subtitle)?;
        let panels = body.split_evenly((rows, cols));
        for (r, offset) in offsets.iter().enumerate() {
            for (c, column) in choice.columns.iter().enumerate() {
                let (head, area) = panels[r * cols + c].split_vertically(24);
                let caption = format!("{}, t = {:.1} s", column.run.record.strategy, offset);
                head.draw(&Text::new(
                    caption,
                    (head.dim_in_pixel().0 as i32 / 2, 4),
                    TextStyle::from((FONT, 17).into_font()).pos(Pos::new(HPos::Center, VPos::Top)),
                ))?;
                let (row, decision) = row_at(&column.trace, column.trace[0].time_s + offset);
                draw_panel(&area, column, &road, row, decision)?;
            }
        }
        Ok(())
    })
}

fn draw_panel(area: &super::Area, column: &Column, road: &Road, row: &TraceRow, decision: Option<&TraceDecision>) -> super::Drawn {
    let config = &column.run.record.config;
    let (margin, x_label, y_label) = (6u32, 34u32, 44u32);
    let (w, h) = area.dim_in_pixel();
    let (plot_w, plot_h) = (w.saturating_sub(2 * margin + y_label).max(1), h.saturating_sub(2 * margin + x_label).max(1));
    // Equal scales on both axes.
    let y_range = -1.0..road.width() + 1.0;
    let x_span = (y_range.end - y_range.start) * f64::from(plot_w) / f64::from(plot_h);
    let centre = row.ego.x + 0.15 * x_span;
    let (x0, x1) = (centre - x_span / 2.0, centre + x_span / 2.0);
    let mut chart =
        ChartBuilder::on(area).margin(margin).x_label_area_size(x_label).y_label_area_size(y_label).build_cartesian_2d(x0..x1, y_range)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .draw()?;
    chart.draw_series([Rectangle::new([(x0, 0.0), (x1, road.width())], RGBColor(232, 232, 232).filled())])?;
    for k in 1..road.lanes {
        let y = f64::from(k) * road.lane_width;
        chart.draw_series(DashedLineSeries::new([(x0, y), (x1, y)], 12, 9, ShapeStyle::from(&RGBColor(120, 120, 120)).stroke_width(2)))?;
    }
    for y in [0.0, road.width()] {
        chart.draw_series(LineSeries::new([(x0, y), (x1, y)], ShapeStyle::from(&BLACK).stroke_width(2)))?;
    }
    let visible = |o: &Obb| o.corners().iter().any(|p| p.x > x0 && p.x < x1);
    let label = |text: &str, o: &Obb| {
        Text::new(
            text.to_string(),
            (o.centre.x, o.centre.y),
            TextStyle::from((FONT, 12).into_font()).color(&WHITE).pos(Pos::new(HPos::Center, VPos::Center)),
        )
    };
    let vehicle = |o: &Obb, colour: RGBColor| Polygon::new(o.corners().iter().map(|p| (p.x, p.y)).collect::<Vec<_>>(), colour.filled());
    for n in &row.neighbours {
        let dims = VehicleDims::with_size(n.length_m, n.width_m);
        let body = n.state.body(&dims);
        let box_m = decision.and_then(|d| d.forecasts.iter().find(|f| f.id == n.id)).map(|f| f.box_m);
        if let Some(b) = box_m {
            let shape = ZoneShape::new(&dims, &config.reward);
            let mut outline = grown_outline(&shape.s_of(&shape.c_at(&n.state)), b);
            outline.push(outline[0]);
            if outline.iter().any(|p| p.0 > x0 && p.0 < x1) {
                chart.draw_series(DashedLineSeries::new(outline, 7, 5, ShapeStyle::from(&ZONE).stroke_width(2)))?;
            }
        }
        if visible(&body) {
            chart.draw_series([vehicle(&body, HUMAN)])?;
            chart.draw_series([label(&n.id, &body)])?;
        }
    }
    let ego = row.ego.body(&config.dims());
    chart.draw_series([vehicle(&ego, EGO)])?;
    chart.draw_series([label("ego", &ego)])?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

    #[test]
    fn grown_outline_of_an_aligned_rectangle_is_a_rectangle() {
        let o = Obb::new(Vec2::new(10.0, 2.0), 0.0, 2.0, 1.0);
        let mut hull = grown_outline(&o, (0.5, 0.25));
        hull.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        assert_eq!(hull, vec![(7.5, 0.75), (7.5, 3.25), (12.5, 0.75), (12.5, 3.25)]);
        assert_eq!(grown_outline(&o, (0.0, 0.0)).len(), 4);
    }

    #[test]
    fn grown_outline_of_a_yawed_rectangle_is_an_octagon() {
        let o = Obb::new(Vec2::new(0.0, 0.0), 0.3, 2.0, 1.0);
        assert_eq!(grown_outline(&o, (0.5, 0.25)).len(), 8);
    }
}
