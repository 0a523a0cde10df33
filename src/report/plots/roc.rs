//! `roc.png`: the ROC curve of the ego's final `P0` as a classifier of level-0-like
//! (aggressive) against level-1-like (cautious) drivers, one curve per strategy.

use std::path::Path;

use plotters::prelude::*;

use super::{Entry, FONT, PALETTE, draw_legend, layered_width, legend_height, render, strategy_colour, titled};
use crate::Result;
use crate::report::summary::{PooledClassifier, Summary};

/// Draw the plot to `dest`; `false` (nothing written) unless some strategy scored
/// neighbours of both classes.
pub(in crate::report) fn draw(summary: &Summary, dest: &Path) -> Result<bool> {
    let curves: Vec<&PooledClassifier> = summary.classifiers.iter().filter(|c| c.classifier.auc.is_some()).collect();
    if curves.is_empty() {
        return Ok(false);
    }
    let one_context = curves.iter().all(|c| c.key.same_block(&curves[0].key));
    let subtitle = if one_context { summary.block_label(&curves[0].key) } else { String::new() };
    let grey = RGBColor(150, 150, 150);
    let mut entries: Vec<Entry> = vec![("chance (AUC 0.5)".into(), grey)];
    for (i, c) in curves.iter().enumerate() {
        let colour = if one_context { strategy_colour(&c.key.strategy) } else { PALETTE[i % PALETTE.len()] };
        let k = &c.classifier;
        let mut label = format!(
            "{}: AUC {:.3}, accuracy at 0.5 {:.3} ({} positive, {} negative)",
            c.key.strategy,
            k.auc.unwrap_or(f64::NAN),
            k.accuracy_at_half,
            k.positives,
            k.negatives
        );
        if !one_context {
            label = format!("{label}, {}", summary.block_label(&c.key));
        }
        entries.push((label, colour));
    }
    let legend = legend_height(&entries);
    render(dest, (900, 900 + legend), |root| {
        let body = titled(root, "Final P0 as a classifier: aggressive / level-0 (positive) vs cautious / level-1", &subtitle)?;
        let (plot, strip) = body.split_vertically(body.dim_in_pixel().1 - legend);
        draw_legend(&strip.margin(0, 0, 60, 0), &entries)?;
        let mut chart =
            ChartBuilder::on(&plot).margin(20).x_label_area_size(56).y_label_area_size(70).build_cartesian_2d(-0.01..1.01, -0.01..1.01)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("false positive rate (cautious drivers scored above the threshold)")
            .y_desc("true positive rate (aggressive drivers scored above it)")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 16))
            .draw()?;
        chart.draw_series(DashedLineSeries::new([(0.0, 0.0), (1.0, 1.0)], 10, 8, ShapeStyle::from(&grey).stroke_width(2)))?;
        for (i, (c, (_, colour))) in curves.iter().zip(&entries[1..]).enumerate() {
            let width = layered_width(i, curves.len());
            chart.draw_series(LineSeries::new(c.roc.iter().copied(), ShapeStyle::from(colour).stroke_width(width)))?;
        }
        Ok(())
    })?;
    Ok(true)
}
