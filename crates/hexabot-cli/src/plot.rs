//! Every chart of the command, PNG and SVG, with titles, axis labels and units (plotters,
//! DejaVu Sans embedded). Nothing else draws.
//!
//! - [`LineChart`]: time series and planar paths, with shaded bands and intervals and
//!   reference lines (limits) that never set the scale;
//! - [`Panels`]: line charts side by side under one title;
//! - [`Timeline`]: labelled rows of intervals (a gait diagram);
//! - [`HeatMap`]: a scalar over a grid, with a colour bar and curves drawn over it.
//!
//! Each `render` writes `STEM.png` and `STEM.svg` atomically. Legends sit in a strip to the
//! right of the plotting area, so they never cover data.

use anyhow::{anyhow, Result};
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// Register DejaVu Sans as plotters' `sans-serif` (once per process).
pub fn ensure_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // The font is compiled in; registration fails only on a corrupt font file.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// Write `STEM.png` and `STEM.svg` atomically from one figure drawn on each backend
/// (each closure draws and `present()`s its area). The PNG goes through a temporary
/// sibling that keeps the `.png` ending (plotters picks the encoder from it), then is
/// renamed; the SVG is drawn to a string and written with `output::write_atomic`.
fn render_png_svg(
    stem: &Path,
    size: (u32, u32),
    draw_png: impl FnOnce(DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<()>,
    draw_svg: impl FnOnce(DrawingArea<SVGBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    ensure_font();
    let png = stem.with_extension("png");
    let dir = png
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = png
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp_png = dir.join(format!(".tmp-{}-{name}", std::process::id()));
    if let Err(e) = draw_png(BitMapBackend::new(&tmp_png, size).into_drawing_area()) {
        let _ = std::fs::remove_file(&tmp_png);
        return Err(e);
    }
    std::fs::rename(&tmp_png, &png).map_err(|e| anyhow!("cannot write {}: {e}", png.display()))?;
    let mut text = String::new();
    draw_svg(SVGBackend::with_string(&mut text, size).into_drawing_area())?;
    crate::output::write_atomic(&stem.with_extension("svg"), text.as_bytes())
}

/// Colours for successive series.
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// One line of a chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (x, y) in the chart's units.
    pub points: Vec<(f64, f64)>,
    /// Dashed line (e.g. a commanded reference).
    pub dashed: bool,
}

impl Series {
    /// A solid series from x and y slices of equal length.
    pub fn new(label: impl Into<String>, x: &[f64], y: &[f64]) -> Self {
        Series {
            label: label.into(),
            points: x.iter().copied().zip(y.iter().copied()).collect(),
            dashed: false,
        }
    }
    /// The same series drawn dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A line chart: title, axis labels with units, series, optional horizontal bands
/// (e.g. a threshold |y| < c) and shaded x intervals (e.g. time spent saturated).
#[derive(Debug, Clone, Default)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// x-axis label with unit, e.g. `t [s]`.
    pub x_label: String,
    /// y-axis label with unit, e.g. `x [mm]`.
    pub y_label: String,
    /// Lines.
    pub series: Vec<Series>,
    /// Horizontal bands (y_low, y_high, label), shaded.
    pub y_bands: Vec<(f64, f64, String)>,
    /// Shaded x intervals (x_start, x_end); labelled once with `x_spans_label`.
    pub x_spans: Vec<(f64, f64)>,
    /// Legend entry for the shaded x intervals.
    pub x_spans_label: String,
    /// Same scale on both axes (for paths in a plane).
    pub equal_aspect: bool,
    /// Horizontal reference lines (y, label), dashed; they do not widen the scale (a
    /// line outside the data's range is named in the legend as off the scale).
    pub y_lines: Vec<(f64, String)>,
    /// Draw the lines 1 pixel wide (wide strokes overshoot on one-sample spikes).
    pub thin: bool,
    /// Values the y scale must include (e.g. 0 on a margin plot, so its zero line shows).
    pub y_include: Vec<f64>,
}

/// One legend entry: a line (solid or dashed) or a filled box, and its label.
struct LegendEntry {
    label: String,
    color: RGBAColor,
    kind: LegendKind,
}

#[derive(Clone, Copy, PartialEq)]
enum LegendKind {
    Line,
    Dashed,
    Box,
}

/// Legend font size, px, and the height of one entry.
const LEGEND_FONT: u32 = 15;
const LEGEND_ROW: i32 = 22;

/// Width of a legend strip for `labels`, px (0 without labels): the longest label at about
/// 0.6 em per character, plus the key and margins.
fn legend_width<'a>(labels: impl Iterator<Item = &'a str>) -> u32 {
    let chars = labels.map(|l| l.chars().count()).max();
    chars.map_or(0, |c| {
        (50 + (c as f64 * 0.6 * LEGEND_FONT as f64) as u32).clamp(110, 420)
    })
}

/// Draw `entries` top-down in `area` (the strip right of a chart).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[LegendEntry],
    top: i32,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing a legend: {e:?}");
    let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
    for (i, e) in entries.iter().enumerate() {
        let y = top + LEGEND_ROW * i as i32;
        let (x0, x1) = (8, 32);
        match e.kind {
            LegendKind::Line => area
                .draw(&PathElement::new(vec![(x0, y), (x1, y)], e.color.stroke_width(2)))
                .map_err(err)?,
            LegendKind::Dashed => {
                for (a, b) in [(x0, x0 + 7), (x0 + 10, x0 + 17), (x0 + 20, x1)] {
                    area.draw(&PathElement::new(vec![(a, y), (b, y)], e.color.stroke_width(2)))
                        .map_err(err)?;
                }
            }
            LegendKind::Box => area
                .draw(&Rectangle::new([(x0, y - 6), (x1, y + 6)], e.color.filled()))
                .map_err(err)?,
        }
        area.draw(&Text::new(
            e.label.clone(),
            (x1 + 8, y - (LEGEND_FONT as i32) / 2 - 1),
            font.clone(),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then_some((lo, hi))
}

/// Largest magnitude an axis spans: beyond it the padded range (or its ticks) would
/// overflow to infinity; larger data are drawn clipped.
const AXIS_MAX: f64 = 1e300;

fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
    let (lo, hi) = (lo.clamp(-AXIS_MAX, AXIS_MAX), hi.clamp(-AXIS_MAX, AXIS_MAX));
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        lo.abs().max(1.0) * 0.05
    };
    (lo - pad, hi + pad)
}

impl LineChart {
    /// Size of the rendered figure, pixels.
    pub const SIZE: (u32, u32) = (1000, 600);

    /// Write `STEM.png` and `STEM.svg` (atomically).
    pub fn render(&self, stem: &Path) -> Result<()> {
        let png = stem.with_extension("png");
        let svg = stem.with_extension("svg");
        render_png_svg(
            stem,
            Self::SIZE,
            |root| {
                self.draw(&root)?;
                root.present()
                    .map_err(|e| anyhow!("cannot write {}: {e}", png.display()))
            },
            |root| {
                self.draw(&root)?;
                root.present()
                    .map_err(|e| anyhow!("cannot draw {}: {e}", svg.display()))
            },
        )
    }

    fn ranges(&self, plot_px: (u32, u32)) -> ((f64, f64), (f64, f64)) {
        let xs = finite_range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0))).unwrap_or((0.0, 1.0));
        let ys = finite_range(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .chain(self.y_bands.iter().flat_map(|b| [b.0, b.1]))
                .chain(self.y_include.iter().copied()),
        )
        .unwrap_or((0.0, 1.0));
        let (mut x, mut y) = (padded(xs), padded(ys));
        if self.equal_aspect {
            // Widen the narrower axis so one unit spans the same pixels on both.
            let (w, h) = (plot_px.0 as f64 - 120.0, plot_px.1 as f64 - 110.0);
            let per_px = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
            let (cx, cy) = ((x.0 + x.1) / 2.0, (y.0 + y.1) / 2.0);
            x = (cx - per_px * w / 2.0, cx + per_px * w / 2.0);
            y = (cy - per_px * h / 2.0, cy + per_px * h / 2.0);
        }
        (x, y)
    }

    /// The legend entries, in drawing order.
    fn legend(&self, y_range: (f64, f64)) -> Vec<LegendEntry> {
        let mut out = Vec::new();
        if !self.x_spans.is_empty() && !self.x_spans_label.is_empty() {
            out.push(LegendEntry {
                label: self.x_spans_label.clone(),
                color: SPAN_SHADE,
                kind: LegendKind::Box,
            });
        }
        for (_, _, label) in &self.y_bands {
            out.push(LegendEntry {
                label: label.clone(),
                color: BAND_SHADE,
                kind: LegendKind::Box,
            });
        }
        for (i, s) in self.series.iter().enumerate() {
            out.push(LegendEntry {
                label: s.label.clone(),
                color: PALETTE[i % PALETTE.len()].to_rgba(),
                kind: if s.dashed { LegendKind::Dashed } else { LegendKind::Line },
            });
        }
        for (y, label) in &self.y_lines {
            let shown = (y_range.0..=y_range.1).contains(y);
            out.push(LegendEntry {
                label: if shown {
                    label.clone()
                } else {
                    format!("{label} (off the scale)")
                },
                color: REFERENCE_LINE.to_rgba(),
                kind: LegendKind::Dashed,
            });
        }
        out
    }

    /// Width of the legend strip, px (room for every label, a line off the scale included).
    fn legend_px(&self) -> u32 {
        let entries = self.legend((f64::INFINITY, f64::NEG_INFINITY));
        legend_width(entries.iter().map(|e| e.label.as_str()))
    }

    /// Draw the chart, its title and its legend on `root`.
    pub fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        self.draw_sized(root, 1.0)
    }

    /// [`draw`](Self::draw) with every font scaled by `font_scale` (small panels).
    fn draw_sized<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        font_scale: f64,
    ) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing '{}': {e:?}", self.title);
        let px = |v: f64| (v * font_scale).round() as u32;
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(&self.title, ("sans-serif", px(24.0))).map_err(err)?;
        let (w, h) = root.dim_in_pixel();
        let legend_w = self.legend_px().min(w * 2 / 5);
        let (plot_area, legend_area) = root.split_horizontally(w - legend_w);
        let ((x0, x1), (y0, y1)) = self.ranges((w - legend_w, h));
        let mut chart = ChartBuilder::on(&plot_area)
            .margin(px(15.0))
            .x_label_area_size(px(45.0))
            .y_label_area_size(px(75.0))
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", px(15.0)))
            .axis_desc_style(("sans-serif", px(17.0)))
            .draw()
            .map_err(err)?;
        for &(a, b) in &self.x_spans {
            let rect = Rectangle::new([(a, y0), (b.max(a + (x1 - x0) * 1e-3), y1)], SPAN_SHADE.filled());
            chart.draw_series(std::iter::once(rect)).map_err(err)?;
        }
        for (lo, hi, _) in &self.y_bands {
            let rect = Rectangle::new([(x0, lo.max(y0)), (x1, hi.min(y1))], BAND_SHADE.filled());
            chart.draw_series(std::iter::once(rect)).map_err(err)?;
        }
        let width = if self.thin { 1 } else { 2 };
        for (i, s) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|(x, y)| (x.clamp(x0, x1), y.clamp(y0, y1))) // only data beyond AXIS_MAX move
                .collect();
            let style = color.stroke_width(width);
            if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                    .map_err(err)?;
            } else {
                chart.draw_series(LineSeries::new(pts, style)).map_err(err)?;
            }
        }
        for (y, _) in self.y_lines.iter().filter(|(y, _)| (y0..=y1).contains(y)) {
            chart
                .draw_series(DashedLineSeries::new(
                    [(x0, *y), (x1, *y)],
                    8,
                    5,
                    REFERENCE_LINE.stroke_width(1),
                ))
                .map_err(err)?;
        }
        draw_legend(&legend_area, &self.legend((y0, y1)), px(15.0 + 10.0) as i32)
    }
}

/// Shade of the x intervals (e.g. near-singular time).
const SPAN_SHADE: RGBAColor = RGBAColor(255, 200, 120, 0.35);
/// Shade of the horizontal bands (e.g. |det J| below its threshold).
const BAND_SHADE: RGBAColor = RGBAColor(120, 120, 120, 0.2);
/// Colour of the reference lines (limits, zero).
const REFERENCE_LINE: RGBColor = RGBColor(90, 90, 90);

/// Line charts on a grid of panels under one title (e.g. one panel per leg).
#[derive(Debug, Clone)]
pub struct Panels {
    /// Title over all panels.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<LineChart>,
    /// Panels per row.
    pub columns: usize,
    /// Size of the figure, pixels.
    pub size: (u32, u32),
}

impl Panels {
    /// Write `STEM.png` and `STEM.svg` (atomically).
    pub fn render(&self, stem: &Path) -> Result<()> {
        render_png_svg(stem, self.size, |root| self.draw(root), |root| self.draw(root))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing '{}': {e:?}", self.title);
        root.fill(&WHITE).map_err(err)?;
        let area = root.titled(&self.title, ("sans-serif", 22)).map_err(err)?;
        let rows = self.panels.len().div_ceil(self.columns.max(1));
        for (panel, chart) in area.split_evenly((rows, self.columns.max(1))).iter().zip(&self.panels) {
            chart.draw_sized(panel, 0.75)?;
        }
        root.present().map_err(err)
    }
}

/// Labelled rows of intervals against time (a gait diagram: a bar per stance).
#[derive(Debug, Clone, Default)]
pub struct Timeline {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Row labels, top to bottom.
    pub rows: Vec<String>,
    /// Bars: (row, x_start, x_end).
    pub bars: Vec<(usize, f64, f64)>,
    /// End of the x axis.
    pub x_end: f64,
}

impl Timeline {
    /// Size of the rendered figure, pixels.
    pub const SIZE: (u32, u32) = (1000, 420);

    /// Write `STEM.png` and `STEM.svg` (atomically).
    pub fn render(&self, stem: &Path) -> Result<()> {
        render_png_svg(stem, Self::SIZE, |root| self.draw(root), |root| self.draw(root))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing '{}': {e:?}", self.title);
        root.fill(&WHITE).map_err(err)?;
        let n = self.rows.len().max(1);
        let top = (n - 1) as f64;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..self.x_end.max(1e-9), -0.5..(top + 0.5))
            .map_err(err)?;
        let label = |y: &f64| {
            let i = y.round();
            if (y - i).abs() < 1e-6 && (0.0..=top).contains(&i) {
                self.rows.get(n - 1 - i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .y_labels(2 * n + 1)
            .y_label_formatter(&label)
            .disable_y_mesh()
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        for &(row, a, b) in &self.bars {
            let y = (n - 1 - row) as f64;
            let color = PALETTE[row % PALETTE.len()];
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(a, y - 0.35), (b, y + 0.35)],
                    color.filled(),
                )))
                .map_err(err)?;
        }
        root.present().map_err(err)
    }
}

/// A scalar over a regular grid, coloured from dark (small) to bright (large), with a
/// colour bar and curves (e.g. singular loci) drawn over it.
#[derive(Debug, Clone, Default)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: String,
    /// y-axis label with unit.
    pub y_label: String,
    /// Label of the colour bar with unit.
    pub value_label: String,
    /// Grid values along x (ascending).
    pub x: Vec<f64>,
    /// Grid values along y (ascending).
    pub y: Vec<f64>,
    /// Values, `x.len() × y.len()`, x-major (`values[i * y.len() + j]` at (x_i, y_j)).
    pub values: Vec<f64>,
    /// Curves over the map: label and points; each curve is drawn as dots, so it may have
    /// several branches.
    pub curves: Vec<(String, Vec<(f64, f64)>)>,
}

/// Colour of `t` in [0, 1]: a dark-blue → green → yellow ramp (close to viridis).
fn ramp(t: f64) -> RGBColor {
    const STOPS: [(f64, [f64; 3]); 5] = [
        (0.0, [68.0, 1.0, 84.0]),
        (0.25, [59.0, 82.0, 139.0]),
        (0.5, [33.0, 145.0, 140.0]),
        (0.75, [94.0, 201.0, 98.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let k = STOPS.iter().position(|s| s.0 >= t).unwrap_or(4).max(1);
    let ((t0, a), (t1, b)) = (STOPS[k - 1], STOPS[k]);
    let f = (t - t0) / (t1 - t0);
    let c = |i: usize| (a[i] + (b[i] - a[i]) * f).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// Colours of the curves over a heat map (they must stand out of the ramp).
const CURVE_COLOURS: [RGBColor; 3] = [RGBColor(255, 255, 255), RGBColor(230, 40, 40), RGBColor(255, 140, 0)];

impl HeatMap {
    /// Size of the rendered figure, pixels.
    pub const SIZE: (u32, u32) = (1000, 760);

    /// Write `STEM.png` and `STEM.svg` (atomically).
    pub fn render(&self, stem: &Path) -> Result<()> {
        render_png_svg(stem, Self::SIZE, |root| self.draw(root), |root| self.draw(root))
    }

    fn cell_edges(v: &[f64], i: usize) -> (f64, f64) {
        let lo = if i == 0 { v[0] } else { 0.5 * (v[i - 1] + v[i]) };
        let hi = if i + 1 == v.len() {
            v[i]
        } else {
            0.5 * (v[i] + v[i + 1])
        };
        (lo, hi)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing '{}': {e:?}", self.title);
        root.fill(&WHITE).map_err(err)?;
        let root = root.titled(&self.title, ("sans-serif", 22)).map_err(err)?;
        let legend_w = legend_width(self.curves.iter().map(|c| c.0.as_str()));
        let (w, _) = root.dim_in_pixel();
        let (map_area, side) = root.split_horizontally(w - legend_w.max(150));
        let (nx, ny) = (self.x.len(), self.y.len());
        if nx == 0 || ny == 0 {
            return root.present().map_err(err);
        }
        let (x0, x1) = (self.x[0], self.x[nx - 1]);
        let (y0, y1) = (self.y[0], self.y[ny - 1]);
        let vmax = self
            .values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        let scale = if vmax > 0.0 { 1.0 / vmax } else { 0.0 };
        let mut chart = ChartBuilder::on(&map_area)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        let cells = (0..nx).flat_map(|i| (0..ny).map(move |j| (i, j))).map(|(i, j)| {
            let (xa, xb) = Self::cell_edges(&self.x, i);
            let (ya, yb) = Self::cell_edges(&self.y, j);
            Rectangle::new([(xa, ya), (xb, yb)], ramp(self.values[i * ny + j] * scale).filled())
        });
        chart.draw_series(cells).map_err(err)?;
        for (k, (_, pts)) in self.curves.iter().enumerate() {
            let color = CURVE_COLOURS[k % CURVE_COLOURS.len()];
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 1, color.filled())))
                .map_err(err)?;
        }
        // colour bar, then the curves' legend, in the side strip
        let (sw, sh) = side.dim_in_pixel();
        let (bar_top, bar_bottom) = (30i32, (sh as i32 - 260).max(120));
        let bar_x = 20i32;
        for py in bar_top..bar_bottom {
            let t = 1.0 - f64::from(py - bar_top) / f64::from(bar_bottom - bar_top);
            side.draw(&Rectangle::new([(bar_x, py), (bar_x + 24, py + 1)], ramp(t).filled()))
                .map_err(err)?;
        }
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        for (t, y) in [(1.0, bar_top), (0.5, (bar_top + bar_bottom) / 2), (0.0, bar_bottom)] {
            side.draw(&Text::new(
                format!("{:.3e}", t * vmax),
                (bar_x + 30, y - 7),
                font.clone(),
            ))
            .map_err(err)?;
        }
        side.draw(&Text::new(self.value_label.clone(), (8, bar_bottom + 14), font.clone()))
            .map_err(err)?;
        let entries: Vec<LegendEntry> = self
            .curves
            .iter()
            .enumerate()
            .map(|(k, (label, _))| LegendEntry {
                label: label.clone(),
                color: match CURVE_COLOURS[k % CURVE_COLOURS.len()] {
                    RGBColor(255, 255, 255) => RGBColor(160, 160, 160).to_rgba(),
                    c => c.to_rgba(),
                },
                kind: LegendKind::Line,
            })
            .collect();
        let _ = sw;
        draw_legend(&side, &entries, bar_bottom + 50)?;
        root.present().map_err(err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A limit line far outside the data does not set the scale; the data's range does.
    #[test]
    fn reference_lines_do_not_widen_the_scale() {
        let t = [0.0, 1.0, 2.0];
        let y = [-0.1, 0.2, 0.1];
        let chart = LineChart {
            series: vec![Series::new("tau", &t, &y)],
            y_lines: vec![(1.5, "limit".into()), (-1.5, "limit".into())],
            ..Default::default()
        };
        let (_, (lo, hi)) = chart.ranges(LineChart::SIZE);
        assert!(lo > -0.2 && hi < 0.3, "[{lo}, {hi}] spans the data only");
        let off = chart.legend((lo, hi));
        assert!(off.iter().filter(|e| e.label.ends_with("(off the scale)")).count() == 2);
    }

    #[test]
    fn renders_png_and_svg_with_text() {
        let dir = std::env::temp_dir().join(format!("hexabot-plot-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.04).collect();
        let y: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let chart = LineChart {
            title: "sine".into(),
            x_label: "t [s]".into(),
            y_label: "y [mm]".into(),
            series: vec![Series::new("y", &t, &y), Series::new("ref", &t, &y).dashed()],
            y_bands: vec![(-0.1, 0.1, "|y| < 0.1 mm".into())],
            x_spans: vec![(1.0, 2.0)],
            x_spans_label: "span".into(),
            equal_aspect: false,
            y_lines: vec![(0.5, "limit".into()), (5.0, "far limit".into())],
            thin: false,
            y_include: vec![],
        };
        chart.render(&dir.join("fig")).unwrap();
        let png = std::fs::read(dir.join("fig.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
        let svg = std::fs::read_to_string(dir.join("fig.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("t [s]"));
        if std::env::var_os("HEXABOT_KEEP_PLOT").is_none() {
            std::fs::remove_dir_all(&dir).ok();
        }
    }
}
