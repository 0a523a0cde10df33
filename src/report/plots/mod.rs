//! The report's PNG plots, drawn with plotters and the bundled DejaVu Sans font
//! (`src/report/DejaVuSans.LICENSE`), each written atomically.

pub(super) mod belief;
pub(super) mod collisions;
pub(super) mod distance;
pub(super) mod rates;
pub(super) mod roc;
pub(super) mod snapshots;

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::experiment::record::write_atomic;
use crate::{Error, Result};

/// The font family every plot's text uses.
pub(super) const FONT: &str = "sans-serif";

/// What a drawing closure returns.
pub(super) type Drawn = std::result::Result<(), Box<dyn std::error::Error>>;

/// The drawing area of a plot.
pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

/// Register the bundled font once; false if it cannot be read.
fn font_registered() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED.get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, include_bytes!("../DejaVuSans.ttf")).is_ok())
}

/// Draw a plot of `size` pixels with `draw` and write it to `dest` as PNG, atomically.
pub(super) fn render(dest: &Path, size: (u32, u32), draw: impl FnOnce(&Area) -> Drawn) -> Result<()> {
    let what = || format!("plot {}", dest.display());
    if !font_registered() {
        return Err(Error::invalid(what(), "the bundled font does not parse"));
    }
    let tmp = tempfile::tempdir().map_err(|e| Error::io(std::env::temp_dir(), e))?;
    let file = tmp.path().join("plot.png");
    {
        let root = BitMapBackend::new(&file, size).into_drawing_area();
        let drawn = root.fill(&WHITE).map_err(Into::into).and_then(|()| draw(&root)).and_then(|()| root.present().map_err(Into::into));
        drawn.map_err(|e| Error::invalid(what(), e.to_string()))?;
    }
    let bytes = std::fs::read(&file).map_err(|e| Error::io(&file, e))?;
    write_atomic(dest, &bytes)
}

/// The colour of a strategy (Okabe-Ito, distinguishable with colour blindness).
pub(super) fn strategy_colour(strategy: &str) -> RGBColor {
    match strategy {
        "nominal" => RGBColor(230, 159, 0),
        "adaptive" => RGBColor(0, 158, 115),
        "robust" => RGBColor(0, 114, 178),
        "sumo" => RGBColor(204, 121, 167),
        _ => RGBColor(90, 90, 90),
    }
}

/// Colours for series that are not strategies.
pub(super) const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
    RGBColor(148, 103, 189),
];

/// A title line over `area`, returning the area below it.
pub(super) fn titled<'a>(area: &Area<'a>, title: &str, subtitle: &str) -> std::result::Result<Area<'a>, Box<dyn std::error::Error>> {
    let height = if subtitle.is_empty() { 40 } else { 66 };
    let (head, body) = area.split_vertically(height);
    let centre = |y| (head.dim_in_pixel().0 as i32 / 2, y);
    let style = |size| TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    head.draw(&Text::new(title.to_string(), centre(8), style(24)))?;
    if !subtitle.is_empty() {
        head.draw(&Text::new(subtitle.to_string(), centre(40), style(17).color(&RGBColor(70, 70, 70))))?;
    }
    Ok(body)
}

/// A legend entry: a label and the colour of its line.
pub(super) type Entry = (String, RGBColor);

/// The width a legend of `entries` needs (px).
pub(super) fn legend_width(entries: &[Entry]) -> u32 {
    let longest = entries.iter().map(|e| e.0.chars().count()).max().unwrap_or(0);
    (56 + 9 * longest as u32).clamp(160, 640)
}

/// The height a legend of `entries` needs (px).
pub(super) fn legend_height(entries: &[Entry]) -> u32 {
    24 + 26 * entries.len() as u32
}

/// Draw a legend in `strip`, one entry per line from the top: a line of its colour, its label.
pub(super) fn draw_legend(strip: &Area, entries: &[Entry]) -> Drawn {
    let text = TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, (label, colour)) in entries.iter().enumerate() {
        let y = 24 + 26 * k as i32;
        strip.draw(&PathElement::new(vec![(8, y), (40, y)], ShapeStyle::from(colour).stroke_width(4)))?;
        strip.draw(&Text::new(label.clone(), (48, y), text.clone()))?;
    }
    Ok(())
}

/// A categorical axis of `n` slots centred at 0, 1, ..., n - 1, labelled by the chart's
/// formatter; values between slots place marks inside a slot.
#[derive(Debug, Clone, Copy)]
pub(super) struct Slots(pub usize);

impl Ranged for Slots {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let r = self.range();
        let t = (v - r.start) / (r.end - r.start);
        (f64::from(limit.0) + t * f64::from(limit.1 - limit.0)).round() as i32
    }

    fn key_points<H: KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        (0..self.0).map(|i| i as f64).collect()
    }

    fn range(&self) -> Range<f64> {
        -0.5..self.0 as f64 - 0.5
    }
}

/// Rows and columns of a grid of `n` panels: at most three a row.
pub(super) fn panel_grid(n: usize) -> (usize, usize) {
    let cols = n.clamp(1, 3);
    (n.div_ceil(cols), cols)
}

/// A chart in one panel with a slot per strategy on x, labelled `labels`, and
/// `y_range` on y: the mesh drawn, ready for the series.
pub(super) fn strategy_chart<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    labels: &'a [String],
    y_range: Range<f64>,
    (x_desc, y_desc): (&str, &str),
) -> std::result::Result<ChartContext<'a, BitMapBackend<'b>, Cartesian2d<Slots, RangedCoordf64>>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 17))
        .margin(12)
        .x_label_area_size(62)
        .y_label_area_size(64)
        .build_cartesian_2d(Slots(labels.len()), y_range)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(TRANSPARENT)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_labels(labels.len())
        .x_label_formatter(&|v| labels.get(v.round() as usize).cloned().unwrap_or_default())
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .draw()?;
    Ok(chart)
}

/// The line width of series `i` of `n`: from 7 px for the first down to 2 px for the
/// last, so that series drawn on top of each other stay visible.
pub(super) fn layered_width(i: usize, n: usize) -> u32 {
    if n <= 1 {
        return 3;
    }
    let rest = (n - 1 - i.min(n - 1)) as u32;
    let steps = (n - 1) as u32;
    2 + (5 * rest + steps / 2) / steps
}

/// A tick label: at most three decimals, without trailing zeros.
pub(super) fn tick(v: f64) -> String {
    let s = format!("{v:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A deterministic spread of `k` within `[-0.5, 0.5)` (golden-ratio sequence), for strip plots.
pub(super) fn jitter(k: usize) -> f64 {
    (k as f64 * 0.618_033_988_749_895).fract() - 0.5
}

/// A vertical error bar from `low` to `high` at `x`, with caps `cap` wide.
pub(super) fn error_bar(x: f64, low: f64, high: f64, cap: f64, style: ShapeStyle) -> [PathElement<(f64, f64)>; 3] {
    [
        PathElement::new(vec![(x, low), (x, high)], style),
        PathElement::new(vec![(x - cap, low), (x + cap, low)], style),
        PathElement::new(vec![(x - cap, high), (x + cap, high)], style),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_font_registers() {
        assert!(font_registered());
    }

    #[test]
    fn ticks_drop_trailing_zeros() {
        assert_eq!([tick(800.0), tick(0.5), tick(0.30000000000000004), tick(-2.0)], ["800", "0.5", "0.3", "-2"]);
    }

    #[test]
    fn layered_widths_fall_from_seven_to_two() {
        assert_eq!((0..3).map(|i| layered_width(i, 3)).collect::<Vec<_>>(), [7, 5, 2]);
        assert_eq!([layered_width(0, 10), layered_width(9, 10), layered_width(0, 1)], [7, 2, 3]);
    }

    #[test]
    fn slots_map_centres_evenly() {
        let s = Slots(3);
        assert_eq!([s.map(&0.0, (0, 300)), s.map(&1.0, (0, 300)), s.map(&2.0, (0, 300))], [50, 150, 250]);
        assert_eq!(s.key_points(5usize), vec![0.0, 1.0, 2.0]);
    }
}
