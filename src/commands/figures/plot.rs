//! Stacked time-series panels drawn with plotters into a PNG (text in embedded DejaVu Sans).

use std::ops::Range;
use std::path::Path;
use std::sync::Once;

use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// Colour-blind-friendly palette (Okabe–Ito, darkened yellow left out), then black.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(0, 0, 0),
];

/// Grey used for reference lines (K_max, task position).
pub const GREY: RGBColor = RGBColor(110, 110, 110);

const FONT: &str = "sans-serif";

/// Register DejaVu Sans (regular and bold) as plotters' "sans-serif" font, once.
pub fn register_fonts() -> anyhow::Result<()> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        let fonts = [
            (FontStyle::Normal, dejavu::sans::regular()),
            (FontStyle::Bold, dejavu::sans::bold()),
            (FontStyle::Italic, dejavu::sans::oblique()),
        ];
        for (style, bytes) in fonts {
            if plotters::style::register_font(FONT, style, bytes).is_err() {
                result = Err(anyhow!("the embedded DejaVu Sans font could not be parsed"));
            }
        }
    });
    result
}

/// One curve.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text; empty: no legend entry.
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
    pub width: u32,
}

impl Line {
    pub fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            points,
            dashed: false,
            width: 2,
        }
    }

    pub fn width(mut self, w: u32) -> Self {
        self.width = w;
        self
    }

    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A horizontal reference line across the panel.
#[derive(Debug, Clone)]
pub struct HLine {
    pub y: f64,
    pub label: String,
    pub color: RGBColor,
}

/// Where a panel's legend goes.
pub type LegendAt = SeriesLabelPosition;

/// One chart.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Small heading above the chart.
    pub heading: Option<String>,
    /// Y axis title, with its unit.
    pub y_desc: String,
    /// X axis title (usually only on the bottom row).
    pub x_desc: Option<String>,
    pub x_range: Range<f64>,
    /// Fixed y range; `None`: fitted to the data in `x_range`, with a margin.
    pub y_range: Option<Range<f64>>,
    pub lines: Vec<Line>,
    pub hlines: Vec<HLine>,
    /// Y axis shows pain classes I..IV (y = 1..4).
    pub class_axis: bool,
    pub legend: LegendAt,
}

impl Panel {
    pub fn new(y_desc: impl Into<String>, x_range: Range<f64>) -> Self {
        Self {
            heading: None,
            y_desc: y_desc.into(),
            x_desc: None,
            x_range,
            y_range: None,
            lines: Vec::new(),
            hlines: Vec::new(),
            class_axis: false,
            legend: SeriesLabelPosition::UpperRight,
        }
    }
}

/// A figure: a title and rows of panels (each row split evenly among its panels; rows share
/// the height according to `row_weights`, equal when empty).
#[derive(Debug, Clone)]
pub struct Figure {
    pub title: String,
    /// Second title line (what was run), smaller.
    pub subtitle: String,
    pub size: (u32, u32),
    pub rows: Vec<Vec<Panel>>,
    pub row_weights: Vec<f64>,
}

impl Figure {
    /// One panel per row.
    pub fn stacked(title: String, subtitle: String, size: (u32, u32), panels: Vec<Panel>) -> Self {
        Self {
            title,
            subtitle,
            size,
            rows: panels.into_iter().map(|p| vec![p]).collect(),
            row_weights: Vec::new(),
        }
    }
}

fn plot_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow!("drawing: {e}")
}

/// Draw `fig` into the PNG file `path`.
pub fn render(fig: &Figure, path: &Path) -> anyhow::Result<()> {
    let root = BitMapBackend::new(path, fig.size).into_drawing_area();
    root.fill(&WHITE).map_err(plot_err)?;
    let (w, _) = root.dim_in_pixel();
    let (head, body) = root.split_vertically(78);
    let title_style = TextStyle::from((FONT, 30).into_font().style(FontStyle::Bold)).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ),
    );
    head.draw_text(&fig.title, &title_style, (w as i32 / 2, 10))
        .map_err(plot_err)?;
    let sub_style = TextStyle::from((FONT, 19).into_font())
        .color(&RGBColor(60, 60, 60))
        .pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Top,
        ));
    head.draw_text(&fig.subtitle, &sub_style, (w as i32 / 2, 48))
        .map_err(plot_err)?;
    let n = fig.rows.len().max(1);
    let weights: Vec<f64> = if fig.row_weights.len() == fig.rows.len() {
        fig.row_weights.clone()
    } else {
        vec![1.0; n]
    };
    let total: f64 = weights.iter().sum();
    let (_, body_h) = body.dim_in_pixel();
    let mut acc = 0.0;
    let mut breaks = Vec::new();
    for w in &weights[..weights.len().saturating_sub(1)] {
        acc += w;
        breaks.push((acc / total * f64::from(body_h)).round() as i32);
    }
    let row_areas = body.split_by_breakpoints(Vec::<i32>::new(), breaks);
    for (row, area) in fig.rows.iter().zip(row_areas.iter()) {
        let cells = area.split_evenly((1, row.len().max(1)));
        for (panel, cell) in row.iter().zip(cells.iter()) {
            draw_panel(panel, cell)?;
        }
    }
    root.present().map_err(plot_err)?;
    Ok(())
}

fn fitted_range(panel: &Panel) -> Range<f64> {
    if let Some(r) = &panel.y_range {
        return r.clone();
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for l in &panel.lines {
        for &(x, y) in &l.points {
            if x >= panel.x_range.start && x <= panel.x_range.end && y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    for h in &panel.hlines {
        lo = lo.min(h.y);
        hi = hi.max(h.y);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = hi - lo;
    let span = if span > 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        span
    } else {
        hi.abs().max(1.0)
    };
    // Room above for the legend.
    (lo - 0.06 * span)..(hi + 0.22 * span)
}

/// Keep, per horizontal pixel bucket, the first, lowest, highest and last point (in order):
/// the drawn line is the same as with every point, peaks included.
pub fn decimate(points: &[(f64, f64)], x: &Range<f64>, buckets: usize) -> Vec<(f64, f64)> {
    let start = points.partition_point(|p| p.0 < x.start).saturating_sub(1);
    let end = (points.partition_point(|p| p.0 <= x.end) + 1).min(points.len());
    let pts = &points[start.min(end)..end];
    if pts.len() <= 4 * buckets.max(1) {
        return pts.to_vec();
    }
    let w = (x.end - x.start) / buckets as f64;
    let bucket = |px: f64| ((px - x.start) / w).floor() as i64;
    let mut out = Vec::with_capacity(4 * buckets + 8);
    let mut i = 0;
    while i < pts.len() {
        let b = bucket(pts[i].0);
        let (mut imin, mut imax) = (i, i);
        let mut j = i;
        while j < pts.len() && bucket(pts[j].0) == b {
            if pts[j].1 < pts[imin].1 {
                imin = j;
            }
            if pts[j].1 > pts[imax].1 {
                imax = j;
            }
            j += 1;
        }
        let mut idx = [i, imin, imax, j - 1];
        idx.sort_unstable();
        let mut last = usize::MAX;
        for k in idx {
            if k != last {
                out.push(pts[k]);
                last = k;
            }
        }
        i = j;
    }
    out
}

fn roman(v: f64) -> String {
    let r = v.round();
    if (v - r).abs() > 1e-6 || !(1.0..=4.0).contains(&r) {
        return String::new();
    }
    arns_core::PainClass::from_number(r as u8).map_or_else(String::new, |c| c.to_string())
}

/// Tick text without trailing noise: integers as integers, else up to 4 significant digits.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (v - v.round()).abs() < 1e-9 * a.max(1.0) && a < 1e7 {
        return format!("{}", v.round() as i64).replace('-', "−");
    }
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}").replace('-', "−");
    }
    let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.digits$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    };
    s.replace('-', "−")
}

fn draw_panel(panel: &Panel, area: &DrawingArea<BitMapBackend<'_>, Shift>) -> anyhow::Result<()> {
    let y = fitted_range(panel);
    let x = panel.x_range.clone();
    let mut cb = ChartBuilder::on(area);
    cb.margin_left(12)
        .margin_right(30)
        .margin_top(if panel.heading.is_some() { 4 } else { 12 })
        .margin_bottom(4)
        .x_label_area_size(if panel.x_desc.is_some() { 62 } else { 34 })
        .y_label_area_size(110);
    if let Some(h) = &panel.heading {
        cb.caption(h, (FONT, 21).into_font().style(FontStyle::Bold));
    }
    let mut chart = cb
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(plot_err)?;
    let px = chart.plotting_area().dim_in_pixel().0 as usize;
    let y_fmt = |v: &f64| tick(*v);
    let class_fmt = |v: &f64| roman(*v);
    let x_fmt = |v: &f64| tick(*v);
    {
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(panel.y_desc.as_str())
            .label_style((FONT, 17))
            .axis_desc_style((FONT, 19))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .x_labels((px / 90).clamp(3, 14))
            .x_label_formatter(&x_fmt);
        if let Some(xd) = &panel.x_desc {
            mesh.x_desc(xd.as_str());
        }
        if panel.class_axis {
            mesh.y_labels(9).y_label_formatter(&class_fmt);
        } else {
            mesh.y_labels(8).y_label_formatter(&y_fmt);
        }
        mesh.draw().map_err(plot_err)?;
    }
    let mut any_label = false;
    for h in &panel.hlines {
        let style = h.color.stroke_width(2);
        let s = chart
            .draw_series(DashedLineSeries::new(
                vec![(x.start, h.y), (x.end, h.y)],
                10,
                6,
                style,
            ))
            .map_err(plot_err)?;
        if !h.label.is_empty() {
            any_label = true;
            s.label(h.label.as_str()).legend(move |(px, py)| {
                DashedPathElement::new(vec![(px, py), (px + 28, py)], 6, 4, style)
            });
        }
    }
    for l in &panel.lines {
        let pts = decimate(&l.points, &x, 2 * px.max(1));
        let style = l.color.stroke_width(l.width);
        // Solid lines are drawn as separate two-point segments: plotters joins the segments
        // of a wide polyline with unbounded miters, which turns a one-sample spike (an
        // impact lasts ~9 ms on a 3 s axis) into a needle far outside the panel.
        let s = if l.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 9, 6, style))
                .map_err(plot_err)?
        } else {
            chart
                .draw_series(
                    pts.windows(2)
                        .map(move |w| PathElement::new(vec![w[0], w[1]], style)),
                )
                .map_err(plot_err)?
        };
        if !l.label.is_empty() {
            any_label = true;
            if l.dashed {
                s.label(l.label.as_str()).legend(move |(px, py)| {
                    DashedPathElement::new(vec![(px, py), (px + 28, py)], 6, 4, style)
                });
            } else {
                s.label(l.label.as_str())
                    .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 28, py)], style));
            }
        }
    }
    if any_label {
        chart
            .configure_series_labels()
            .position(panel.legend.clone())
            .label_font((FONT, 17))
            .legend_area_size(36)
            .margin(8)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .draw()
            .map_err(plot_err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimate_keeps_peaks_and_ends() {
        let pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64 * 1e-4, if i == 5_003 { 7.0 } else { 0.0 }))
            .collect();
        let d = decimate(&pts, &(0.0..1.0), 100);
        assert!(d.len() < 1_000);
        assert!(d.contains(&(5_003.0 * 1e-4, 7.0)));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
    }

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(5500.0), "5500");
        assert_eq!(tick(0.25), "0.25");
        assert_eq!(tick(-1.5), "−1.5");
        assert_eq!(tick(0.0), "0");
        assert_eq!(roman(3.0), "III");
        assert_eq!(roman(2.5), "");
    }
}
