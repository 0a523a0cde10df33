//! `collision_kinds.png` and `collision_phases.png`: the ego's collisions by the
//! simulator's judge per 100 completed runs, a bar per strategy stacked by kind (or by
//! lane-change phase), one panel per scenario, backend and parameter set (so a swept
//! parameter gives a panel per value, in order).

use std::path::Path;

use plotters::prelude::*;

use super::{Entry, PALETTE, draw_legend, legend_width, panel_grid, render, strategy_chart, titled};
use crate::Result;
use crate::cosim::{CollisionKind, CollisionPhase};
use crate::report::collisions::CollisionCounts;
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

/// One part of a stacked bar: its legend entry and how many collisions of a group it holds.
struct Part {
    entry: Entry,
    count: Box<dyn Fn(&CollisionCounts) -> usize>,
}

/// Draw the kinds plot to `dest` (the kinds that occur, each in its colour of every
/// report); `false` (nothing written) when no run collided.
pub(in crate::report) fn draw_kinds(summary: &Summary, dest: &Path) -> Result<bool> {
    let parts = CollisionKind::ALL
        .into_iter()
        .enumerate()
        .map(|(i, kind)| Part { entry: (kind.label(), PALETTE[i + 1]), count: Box::new(move |c: &CollisionCounts| c.kind(kind).count) })
        .collect();
    draw(summary, dest, "Ego collisions by kind", "kind", parts)
}

/// Draw the phases plot to `dest`; `false` (nothing written) when no run collided.
pub(in crate::report) fn draw_phases(summary: &Summary, dest: &Path) -> Result<bool> {
    let parts = CollisionPhase::ALL
        .into_iter()
        .zip([PALETTE[5], PALETTE[4], PALETTE[6]])
        .map(|(phase, colour)| Part {
            entry: (format!("{} the lane change", phase.name()), colour),
            count: Box::new(move |c: &CollisionCounts| c.phase(phase)),
        })
        .collect();
    draw(summary, dest, "Ego collisions by lane-change phase", "phase", parts)
}

/// Draw the bars stacked by `parts` (those that occur) to `dest`.
fn draw(summary: &Summary, dest: &Path, title: &str, by: &str, parts: Vec<Part>) -> Result<bool> {
    let parts: Vec<Part> = parts.into_iter().filter(|p| summary.groups.iter().any(|g| (p.count)(&g.ego_collisions) > 0)).collect();
    if parts.is_empty() {
        return Ok(false);
    }
    let per_100 = |g: &Group, p: &Part| {
        if g.completed == 0 { 0.0 } else { 100.0 * (p.count)(&g.ego_collisions) as f64 / g.completed as f64 }
    };
    let panels = panels(summary);
    let tallest = summary.groups.iter().map(|g| parts.iter().map(|p| per_100(g, p)).sum::<f64>()).fold(0.0, f64::max);
    let y_range = 0.0..(tallest * 1.1).max(1.0);
    let entries: Vec<Entry> = parts.iter().map(|p| p.entry.clone()).collect();
    let (rows, cols) = panel_grid(panels.len());
    let plot_width = 640 * cols as u32;
    let size = (plot_width + legend_width(&entries), 500 * rows as u32 + 66);
    render(dest, size, |root| {
        let subtitle = format!("per 100 completed runs, by the simulator's judge; bars stacked by {by}");
        let body = titled(root, title, &subtitle)?;
        let (plot, strip) = body.split_horizontally(plot_width);
        draw_legend(&strip, &entries)?;
        for (area, groups) in plot.split_evenly((rows, cols)).iter().zip(&panels) {
            let labels: Vec<String> = groups
                .iter()
                .map(|g| {
                    let n = g.ego_collisions.collisions;
                    format!("{} ({n}/{})", g.key.strategy, g.completed)
                })
                .collect();
            let mut chart = strategy_chart(
                area,
                &summary.block_label(&groups[0].key),
                &labels,
                y_range.clone(),
                ("strategy (collisions / completed runs)", "ego collisions per 100 runs"),
            )?;
            for (i, g) in groups.iter().enumerate() {
                let x = i as f64;
                let mut base = 0.0;
                for p in &parts {
                    let h = per_100(g, p);
                    if h > 0.0 {
                        let corners = [(x - 0.3, base), (x + 0.3, base + h)];
                        chart.draw_series([Rectangle::new(corners, p.entry.1.filled())])?;
                        let edge = ShapeStyle::from(&BLACK).stroke_width(1);
                        chart.draw_series([Rectangle::new(corners, edge)])?;
                    }
                    base += h;
                }
            }
        }
        Ok(())
    })?;
    Ok(true)
}
