//! `rates_vs_<param>.png`: collision rate and lane-change rate against a swept numeric
//! parameter, one line per strategy (and per setting of the other parameters), with
//! 95 % Wilson intervals as error bars.

use std::collections::BTreeSet;
use std::path::Path;

use plotters::prelude::*;

use super::{Area, Drawn, Entry, FONT, PALETTE, draw_legend, error_bar, legend_width, render, strategy_colour, tick, titled};
use crate::Result;
use crate::report::stats::Rate;
use crate::report::summary::{Group, GroupKey, Summary};

/// The parameters that take several numeric values across the groups, by name.
#[must_use]
pub(in crate::report) fn swept_parameters(summary: &Summary) -> Vec<String> {
    let names: BTreeSet<&String> = summary.groups.iter().flat_map(|g| g.key.parameters.keys()).collect();
    names
        .into_iter()
        .filter(|name| {
            let values: BTreeSet<u64> =
                summary.groups.iter().filter_map(|g| g.key.parameters.get(*name)?.as_f64()).map(f64::to_bits).collect();
            values.len() >= 2
        })
        .cloned()
        .collect()
}

/// The file name of the plot against `param`.
#[must_use]
pub(in crate::report) fn file_name(param: &str) -> String {
    format!("rates_vs_{}.png", crate::experiment::naming::file_part(param))
}

/// One line: the groups sharing everything but `param`, by increasing value.
struct Series<'a> {
    context: GroupKey,
    points: Vec<(f64, &'a Group)>,
}

fn series<'a>(summary: &'a Summary, param: &str) -> Vec<Series<'a>> {
    let mut out: Vec<Series<'a>> = vec![];
    for g in &summary.groups {
        let Some(x) = g.key.parameters.get(param).and_then(serde_json::Value::as_f64) else {
            continue;
        };
        let mut context = g.key.clone();
        context.parameters.remove(param);
        match out.iter_mut().find(|s| s.context.order(&context).is_eq()) {
            Some(s) => s.points.push((x, g)),
            None => out.push(Series { context, points: vec![(x, g)] }),
        }
    }
    for s in &mut out {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    out.sort_by(|a, b| a.context.order(&b.context));
    out
}

/// Draw the plot of the rates against `param` to `dest`.
pub(in crate::report) fn draw(summary: &Summary, param: &str, dest: &Path) -> Result<()> {
    let lines = series(summary, param);
    let contexts: Vec<&GroupKey> = lines.iter().map(|s| &s.context).fold(vec![], |mut acc, c| {
        if !acc.iter().any(|a: &&GroupKey| a.same_block(c)) {
            acc.push(c);
        }
        acc
    });
    let one_context = contexts.len() == 1;
    let strategies_unique = lines.len() == lines.iter().map(|s| &s.context.strategy).collect::<BTreeSet<_>>().len();
    let styled: Vec<(String, RGBColor, &Series)> = lines
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let label = if one_context {
                s.context.strategy.clone()
            } else {
                format!("{}: {}", s.context.strategy, summary.block_label(&s.context))
            };
            let colour = if strategies_unique { strategy_colour(&s.context.strategy) } else { PALETTE[i % PALETTE.len()] };
            (label, colour, s)
        })
        .collect();
    let xs: Vec<f64> = lines.iter().flat_map(|s| s.points.iter().map(|p| p.0)).collect();
    let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let pad = 0.06 * (hi - lo);
    let x_range = (lo - pad)..(hi + pad);
    let subtitle = if one_context { summary.block_label(contexts[0]) } else { String::new() };
    let entries: Vec<Entry> = styled.iter().map(|(label, colour, _)| (label.clone(), *colour)).collect();
    render(dest, (1400, 960), |root| {
        let body = titled(root, &format!("Rates against {param}, with 95 % Wilson intervals"), &subtitle)?;
        let (plot, strip) = body.split_horizontally(1400 - legend_width(&entries));
        draw_legend(&strip, &entries)?;
        let (top, bottom) = plot.split_vertically(plot.dim_in_pixel().1 / 2);
        let collision =
            Panel { caption: "Collision rate of the ego (simulator's judge)", y_desc: "collision rate (%)", rate: |g| g.collision };
        let lane_change = Panel {
            caption: "Lane-change rate (target lane reached and held 1 s)",
            y_desc: "lane-change rate (%)",
            rate: |g| g.lane_change,
        };
        collision.draw(&top, param, &x_range, &styled)?;
        lane_change.draw(&bottom, param, &x_range, &styled)
    })
}

/// One of the two panels: which rate, and how it is labelled.
struct Panel {
    caption: &'static str,
    y_desc: &'static str,
    rate: fn(&Group) -> Rate,
}

impl Panel {
    fn draw(&self, area: &Area, param: &str, x_range: &std::ops::Range<f64>, lines: &[(String, RGBColor, &Series)]) -> Drawn {
        let (caption, y_desc, rate) = (self.caption, self.y_desc, self.rate);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 20))
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x_range.clone(), 0.0..104.0)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .y_label_formatter(&|v| format!("{v:.0}"))
            .x_label_formatter(&|v| tick(*v))
            .x_desc(param)
            .y_desc(y_desc)
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;
        let span = x_range.end - x_range.start;
        let n = lines.len() as f64;
        for (i, (_, colour, s)) in lines.iter().enumerate() {
            // Dodge the lines sideways a little so that their error bars do not hide each other.
            let dx = (i as f64 - (n - 1.0) / 2.0) * 0.008 * span;
            let pts: Vec<(f64, Rate)> = s.points.iter().map(|(x, g)| (x + dx, rate(g))).filter(|(_, r)| r.ci95.is_some()).collect();
            let style = ShapeStyle::from(colour).stroke_width(2);
            let centre = |r: &Rate| 100.0 * r.ci95.expect("filtered").estimate;
            chart.draw_series(LineSeries::new(pts.iter().map(|(x, r)| (*x, centre(r))), style))?;
            chart.draw_series(pts.iter().map(|(x, r)| Circle::new((*x, centre(r)), 4, colour.filled())))?;
            for (x, r) in &pts {
                let i = r.ci95.expect("filtered");
                chart.draw_series(error_bar(*x, 100.0 * i.low, 100.0 * i.high, 0.006 * span, style))?;
            }
        }
        Ok(())
    }
}
