//! `belief_<run>.png`: the ego's `P0` of each neighbour over one run, as the paper's
//! fig. 5: piecewise constant from the recorded change points, from when the neighbour
//! was first seen to when it was last seen.

use std::path::Path;

use plotters::prelude::*;

use super::{Entry, FONT, PALETTE, draw_legend, layered_width, legend_width, render, titled};
use crate::Result;
use crate::cosim::BeliefHistory;
use crate::report::load::LoadedRun;

/// Most neighbours drawn; a run with more shows those with the most updates.
const MAX_NEIGHBOURS: usize = 10;

/// The default run: the first adaptive record with a neighbour that got belief updates.
#[must_use]
pub(in crate::report) fn default_run(runs: &[LoadedRun]) -> Option<&LoadedRun> {
    runs.iter().find(|r| r.record.strategy == "adaptive" && r.record.beliefs.values().any(|b| b.updates >= 1))
}

/// The file name of a run's belief plot.
#[must_use]
pub(in crate::report) fn file_name(run: &LoadedRun) -> String {
    format!("belief_{}.png", run.name())
}

/// The step function of a belief history: `(t, P0)` corners.
fn steps(b: &BeliefHistory) -> Vec<(f64, f64)> {
    let mut pts = vec![];
    for (i, &(t, p)) in b.p0.iter().enumerate() {
        if let Some(&(_, before)) = i.checked_sub(1).and_then(|j| b.p0.get(j)) {
            pts.push((t, before));
        }
        pts.push((t, p));
    }
    if let Some(&(t, p)) = pts.last() {
        if b.last_seen_s > t {
            pts.push((b.last_seen_s, p));
        }
    }
    pts
}

/// Draw the belief plot of `run` to `dest`.
pub(in crate::report) fn draw(run: &LoadedRun, dest: &Path) -> Result<()> {
    let r = &run.record;
    let mut shown: Vec<(&String, &BeliefHistory)> = r.beliefs.iter().collect();
    let total = shown.len();
    if total > MAX_NEIGHBOURS {
        shown.sort_by(|a, b| b.1.updates.cmp(&a.1.updates).then_with(|| a.0.cmp(b.0)));
        shown.truncate(MAX_NEIGHBOURS);
        shown.sort_by(|a, b| a.0.cmp(b.0));
    }
    let t0 = shown.iter().map(|b| b.1.first_seen_s).fold(f64::INFINITY, f64::min);
    let t1 = shown.iter().map(|b| b.1.last_seen_s).fold(f64::NEG_INFINITY, f64::max);
    let (t0, t1) = if t0.is_finite() && t1 > t0 { (t0, t1) } else { (0.0, 1.0) };
    let mut subtitle =
        format!("{}: strategy {}, seed {}, {} v{}, {}", run.name(), r.strategy, r.seed, r.scenario.name, r.scenario.version, r.backend);
    if total > MAX_NEIGHBOURS {
        subtitle.push_str(&format!("; the {MAX_NEIGHBOURS} of {total} neighbours with the most updates"));
    }
    let entries: Vec<Entry> = shown
        .iter()
        .enumerate()
        .map(|(i, (id, b))| {
            let label = format!("vehicle {id} ({}): {} updates, final P0 {:.2}", b.kind, b.updates, b.final_p0);
            (label, PALETTE[i % PALETTE.len()])
        })
        .collect();
    render(dest, (1400, 640), |root| {
        let body = titled(root, "The ego's belief P0 (probability of level-0) of each neighbour", &subtitle)?;
        let (plot, strip) = body.split_horizontally(1400 - legend_width(&entries));
        let mut chart =
            ChartBuilder::on(&plot).margin(16).x_label_area_size(50).y_label_area_size(64).build_cartesian_2d(t0..t1, 0.0..1.05)?;
        chart
            .configure_mesh()
            .light_line_style(TRANSPARENT)
            .x_desc("time (s)")
            .y_desc("P0")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()?;
        for (i, ((_, b), (_, colour))) in shown.iter().zip(&entries).enumerate() {
            let width = layered_width(i, shown.len());
            chart.draw_series(LineSeries::new(steps(b), ShapeStyle::from(colour).stroke_width(width)))?;
        }
        draw_legend(&strip, &entries)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn belief_steps_hold_each_value_until_the_next_change() {
        let b = BeliefHistory {
            kind: "level1".into(),
            first_seen_s: 0.0,
            last_seen_s: 3.0,
            p0: vec![(0.0, 1.0), (1.0, 0.5), (2.0, 0.25)],
            updates: 2,
            final_p0: 0.25,
            log: vec![],
        };
        assert_eq!(steps(&b), vec![(0.0, 1.0), (1.0, 1.0), (1.0, 0.5), (2.0, 0.5), (2.0, 0.25), (3.0, 0.25)]);
    }
}
