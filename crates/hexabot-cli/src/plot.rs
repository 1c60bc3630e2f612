//! Plots, PNG and SVG, with titles, axis labels and units (plotters, DejaVu Sans embedded).
//!
//! [`LineChart`] covers time series and planar paths; commands build one per figure and
//! call [`LineChart::render`], which writes `STEM.png` and `STEM.svg` atomically.
//! [`ensure_font`] registers the embedded font once, for any other drawing code.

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
pub fn render_png_svg(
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

fn padded((lo, hi): (f64, f64)) -> (f64, f64) {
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

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let xs = finite_range(self.series.iter().flat_map(|s| s.points.iter().map(|p| p.0))).unwrap_or((0.0, 1.0));
        let ys = finite_range(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.1))
                .chain(self.y_bands.iter().flat_map(|b| [b.0, b.1])),
        )
        .unwrap_or((0.0, 1.0));
        let (mut x, mut y) = (padded(xs), padded(ys));
        if self.equal_aspect {
            // Widen the narrower axis so one unit spans the same pixels on both.
            let (w, h) = (Self::SIZE.0 as f64 - 120.0, Self::SIZE.1 as f64 - 110.0);
            let per_px = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
            let (cx, cy) = ((x.0 + x.1) / 2.0, (y.0 + y.1) / 2.0);
            x = (cx - per_px * w / 2.0, cx + per_px * w / 2.0);
            y = (cy - per_px * h / 2.0, cy + per_px * h / 2.0);
        }
        (x, y)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("drawing '{}': {e:?}", self.title);
        root.fill(&WHITE).map_err(err)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(err)?;
        let shade = RGBColor(255, 200, 120).mix(0.35);
        for (i, &(a, b)) in self.x_spans.iter().enumerate() {
            let rect = Rectangle::new([(a, y0), (b.max(a + (x1 - x0) * 1e-3), y1)], shade.filled());
            let series = chart.draw_series(std::iter::once(rect)).map_err(err)?;
            if i == 0 && !self.x_spans_label.is_empty() {
                series
                    .label(self.x_spans_label.clone())
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], shade.filled()));
            }
        }
        let band = RGBColor(120, 120, 120).mix(0.2);
        for (lo, hi, label) in &self.y_bands {
            let rect = Rectangle::new([(x0, *lo), (x1, *hi)], band.filled());
            chart
                .draw_series(std::iter::once(rect))
                .map_err(err)?
                .label(label.clone())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], band.filled()));
        }
        for (i, s) in self.series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .collect();
            let style = color.stroke_width(2);
            let drawn = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))
                    .map_err(err)?
            } else {
                chart.draw_series(LineSeries::new(pts, style)).map_err(err)?
            };
            drawn
                .label(s.label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(err)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
