//! `lane_change_distance.png`: the distribution of the lane-change distance per
//! strategy (box from q1 to q3 with the median, whiskers to the extremes, every run a
//! dot), one panel per scenario, backend and parameter set.

use std::path::Path;

use plotters::prelude::*;

use super::{jitter, panel_grid, render, strategy_chart, strategy_colour, titled};
use crate::Result;
use crate::report::load::Loaded;
use crate::report::stats::Spread;
use crate::report::summary::{GroupKey, RunFacts, Summary, group_runs};

/// One strategy in a panel: its key, completed runs, and lane-change distances.
struct Column {
    key: GroupKey,
    completed: usize,
    distances: Vec<f64>,
}

/// The columns of each panel, in report order.
fn panels(loaded: &Loaded) -> Vec<Vec<Column>> {
    let mut panels: Vec<Vec<Column>> = vec![];
    for (key, runs) in group_runs(&loaded.runs, GroupKey::of) {
        let facts: Vec<RunFacts> = runs.iter().filter_map(|r| RunFacts::of(&r.record)).collect();
        let column = Column { completed: facts.len(), distances: facts.iter().filter_map(|f| f.lane_change.map(|l| l.0)).collect(), key };
        match panels.last_mut() {
            Some(p) if p[0].key.same_block(&column.key) => p.push(column),
            _ => panels.push(vec![column]),
        }
    }
    panels
}

/// Draw the plot to `dest`; `false` (nothing written) when no run changed lanes.
pub(in crate::report) fn draw(summary: &Summary, loaded: &Loaded, dest: &Path) -> Result<bool> {
    let panels = panels(loaded);
    let all: Vec<f64> = panels.iter().flatten().flat_map(|c| c.distances.iter().copied()).collect();
    let Some(range) = Spread::of(all.iter().copied()) else {
        return Ok(false);
    };
    let y_range = range.min.min(0.0)..(range.max * 1.08).max(1.0);
    let (rows, cols) = panel_grid(panels.len());
    let size = (640 * cols as u32, 500 * rows as u32 + 66);
    render(dest, size, |root| {
        let body = titled(root, "Lane-change distance per strategy", "box: quartiles and median; whiskers: extremes; dots: runs")?;
        for (area, columns) in body.split_evenly((rows, cols)).iter().zip(&panels) {
            let labels: Vec<String> =
                columns.iter().map(|c| format!("{} ({}/{})", c.key.strategy, c.distances.len(), c.completed)).collect();
            let mut chart = strategy_chart(
                area,
                &summary.block_label(&columns[0].key),
                &labels,
                y_range.clone(),
                ("strategy (lane changes / completed runs)", "lane-change distance (m)"),
            )?;
            for (i, c) in columns.iter().enumerate() {
                let x = i as f64;
                let colour = strategy_colour(&c.key.strategy);
                if let Some(s) = Spread::of(c.distances.iter().copied()) {
                    let line = ShapeStyle::from(&BLACK).stroke_width(2);
                    chart.draw_series([Rectangle::new([(x - 0.28, s.q1), (x + 0.28, s.q3)], colour.mix(0.35).filled())])?;
                    chart.draw_series([Rectangle::new([(x - 0.28, s.q1), (x + 0.28, s.q3)], line)])?;
                    chart.draw_series([
                        PathElement::new(vec![(x - 0.28, s.median), (x + 0.28, s.median)], ShapeStyle::from(&BLACK).stroke_width(3)),
                        PathElement::new(vec![(x, s.q3), (x, s.max)], line),
                        PathElement::new(vec![(x, s.q1), (x, s.min)], line),
                        PathElement::new(vec![(x - 0.12, s.max), (x + 0.12, s.max)], line),
                        PathElement::new(vec![(x - 0.12, s.min), (x + 0.12, s.min)], line),
                    ])?;
                }
                let dots =
                    |style: ShapeStyle| c.distances.iter().enumerate().map(move |(k, &d)| Circle::new((x + 0.4 * jitter(k), d), 4, style));
                chart.draw_series(dots(colour.filled()))?;
                chart.draw_series(dots(ShapeStyle::from(&BLACK).stroke_width(1)))?;
            }
        }
        Ok(())
    })?;
    Ok(true)
}
