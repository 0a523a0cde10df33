//! `collision_kinds.png`: the ego's collisions by the simulator's judge per 100
//! completed runs, a bar per strategy stacked by kind, one panel per scenario, backend
//! and parameter set (so a swept parameter gives a panel per value, in order).

use std::path::Path;

use plotters::prelude::*;

use super::{
    Entry, PALETTE, draw_legend, legend_width, panel_grid, render, strategy_chart, titled,
};
use crate::Result;
use crate::cosim::CollisionKind;
use crate::report::summary::{Group, Summary};

/// The groups of each panel, in report order.
fn panels(summary: &Summary) -> Vec<Vec<&Group>> {
    let mut panels: Vec<Vec<&Group>> = vec![];
    for g in &summary.groups {
        match panels.last_mut() {
            Some(p) if p[0].key.same_block(&g.key) => p.push(g),
            _ => panels.push(vec![g]),
        }
    }
    panels
}

/// The colour of a kind, the same in every report.
fn colour(kind: CollisionKind) -> RGBColor {
    PALETTE[CollisionKind::ALL
        .iter()
        .position(|k| *k == kind)
        .unwrap_or(0)
        + 1]
}

/// Collisions of `kind` per 100 completed runs of `g`.
fn per_100(g: &Group, kind: CollisionKind) -> f64 {
    if g.completed == 0 {
        return 0.0;
    }
    100.0 * g.ego_collisions.kind(kind).count as f64 / g.completed as f64
}

/// Draw the plot to `dest`; `false` (nothing written) when no run collided.
pub(in crate::report) fn draw(summary: &Summary, dest: &Path) -> Result<bool> {
    let kinds: Vec<CollisionKind> = CollisionKind::ALL
        .into_iter()
        .filter(|&k| {
            summary
                .groups
                .iter()
                .any(|g| g.ego_collisions.kind(k).count > 0)
        })
        .collect();
    if kinds.is_empty() {
        return Ok(false);
    }
    let panels = panels(summary);
    let tallest = summary
        .groups
        .iter()
        .map(|g| kinds.iter().map(|&k| per_100(g, k)).sum::<f64>())
        .fold(0.0, f64::max);
    let y_range = 0.0..(tallest * 1.1).max(1.0);
    let entries: Vec<Entry> = kinds.iter().map(|&k| (k.label(), colour(k))).collect();
    let (rows, cols) = panel_grid(panels.len());
    let plot_width = 640 * cols as u32;
    let size = (plot_width + legend_width(&entries), 500 * rows as u32 + 66);
    render(dest, size, |root| {
        let body = titled(
            root,
            "Ego collisions by kind",
            "per 100 completed runs, by the simulator's judge; bars stacked by kind",
        )?;
        let (plot, strip) = body.split_horizontally(plot_width);
        draw_legend(&strip, &entries)?;
        for (area, groups) in plot.split_evenly((rows, cols)).iter().zip(&panels) {
            let labels: Vec<String> = groups
                .iter()
                .map(|g| {
                    format!(
                        "{} ({}/{})",
                        g.key.strategy, g.ego_collisions.collisions, g.completed
                    )
                })
                .collect();
            let mut chart = strategy_chart(
                area,
                &summary.block_label(&groups[0].key),
                &labels,
                y_range.clone(),
                (
                    "strategy (collisions / completed runs)",
                    "ego collisions per 100 runs",
                ),
            )?;
            for (i, g) in groups.iter().enumerate() {
                let x = i as f64;
                let mut base = 0.0;
                for &k in &kinds {
                    let h = per_100(g, k);
                    if h > 0.0 {
                        let corners = [(x - 0.3, base), (x + 0.3, base + h)];
                        chart.draw_series([Rectangle::new(corners, colour(k).filled())])?;
                        chart.draw_series([Rectangle::new(
                            corners,
                            ShapeStyle::from(&BLACK).stroke_width(1),
                        )])?;
                    }
                    base += h;
                }
            }
        }
        Ok(())
    })?;
    Ok(true)
}
