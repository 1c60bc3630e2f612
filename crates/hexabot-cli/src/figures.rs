//! The figures of a simulation, drawn from its samples (or from a `samples.csv`): foot
//! position and velocity against time (the seed's figures 7 and 8), det J with the
//! threshold band (figures 10–11), joint angles and rates, and the foot path in the
//! x–z and x–y planes. `simulate` and `plot` both draw through [`Trace::render_all`].

use crate::plot::{LineChart, Series};
use anyhow::{Context, Result};
use std::path::Path;

/// The columns the figures need, in output units (lengths in `length_unit`, angles rad).
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// Length unit of positions (and of det J's unit³).
    pub length_unit: String,
    /// t, s.
    pub t: Vec<f64>,
    /// Joint angles, rad.
    pub q: [Vec<f64>; 3],
    /// Joint rates, rad/s.
    pub qd: [Vec<f64>; 3],
    /// Foot position.
    pub foot: [Vec<f64>; 3],
    /// Foot velocity.
    pub foot_v: [Vec<f64>; 3],
    /// Commanded position, when known.
    pub cmd: Option<[Vec<f64>; 3]>,
    /// Commanded velocity, when known.
    pub cmd_v: Option<[Vec<f64>; 3]>,
    /// det J, length_unit³.
    pub det: Vec<f64>,
    /// The |det J| threshold, length_unit³, when known.
    pub det_threshold: Option<f64>,
    /// Near-singular flag per sample, when known.
    pub near: Option<Vec<bool>>,
}

/// The figure files written (stems; each has `.png` and `.svg`).
pub const FIGURES: [&str; 7] = [
    "foot_position",
    "foot_velocity",
    "det_j",
    "joint_angles",
    "joint_rates",
    "path_xz",
    "path_xy",
];

const AXES: [&str; 3] = ["x", "y", "z"];

impl Trace {
    fn per_axis(&self, title: &str, y_label: String, actual: &[Vec<f64>; 3], cmd: Option<&[Vec<f64>; 3]>) -> LineChart {
        let mut series: Vec<Series> = (0..3)
            .map(|i| Series::new(format!("foot {}", AXES[i]), &self.t, &actual[i]))
            .collect();
        if let Some(c) = cmd {
            series.extend((0..3).map(|i| Series::new(format!("commanded {}", AXES[i]), &self.t, &c[i]).dashed()));
        }
        LineChart {
            title: title.to_string(),
            x_label: "t [s]".into(),
            y_label,
            series,
            ..Default::default()
        }
    }

    fn near_spans(&self) -> Vec<(f64, f64)> {
        let Some(near) = &self.near else { return vec![] };
        let mut spans = Vec::new();
        let mut open: Option<f64> = None;
        for (i, &n) in near.iter().enumerate() {
            match (n, open) {
                (true, None) => open = Some(self.t[i]),
                (false, Some(a)) => {
                    spans.push((a, self.t[i]));
                    open = None;
                }
                _ => {}
            }
        }
        if let (Some(a), Some(&b)) = (open, self.t.last()) {
            spans.push((a, b));
        }
        spans
    }

    /// The charts, keyed by file stem (see [`FIGURES`]).
    pub fn charts(&self) -> Vec<(&'static str, LineChart)> {
        let u = &self.length_unit;
        let deg = |v: &Vec<f64>| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
        // det J spans millions of mm³: plot it in 10^p u³ so the tick labels stay short.
        let peak = self.det.iter().chain(self.det_threshold.iter()).fold(0.0f64, |m, v| {
            if v.is_finite() {
                m.max(v.abs())
            } else {
                m
            }
        });
        let p = if peak > 0.0 {
            3 * (peak.log10() / 3.0).floor() as i32
        } else {
            0
        };
        let det_scale = 10f64.powi(-p);
        let det_unit = if p == 0 {
            format!("{u}^3")
        } else {
            format!("10^{p} {u}^3")
        };
        let det_scaled: Vec<f64> = self.det.iter().map(|v| v * det_scale).collect();
        let mut det = LineChart {
            title: "det J against time (seed figures 10-11)".into(),
            x_label: "t [s]".into(),
            y_label: format!("det J [{det_unit}]"),
            series: vec![Series::new("det J", &self.t, &det_scaled)],
            x_spans: self.near_spans(),
            x_spans_label: "near-singular".into(),
            ..Default::default()
        };
        if let Some(th) = self.det_threshold {
            det.y_bands
                .push((-th * det_scale, th * det_scale, format!("|det J| < {th:e} {u}^3")));
        }
        let angles = |title: &str, unit: &str, v: &[Vec<f64>; 3]| LineChart {
            title: title.into(),
            x_label: "t [s]".into(),
            y_label: unit.into(),
            series: (0..3)
                .map(|j| Series::new(format!("q{}", j + 1), &self.t, &deg(&v[j])))
                .collect(),
            ..Default::default()
        };
        let path = |title: &str, a: usize, b: usize| {
            let mut series = vec![Series::new("foot", &self.foot[a], &self.foot[b])];
            if let Some(c) = &self.cmd {
                series.push(Series::new("commanded", &c[a], &c[b]).dashed());
            }
            LineChart {
                title: title.into(),
                x_label: format!("{} [{u}]", AXES[a]),
                y_label: format!("{} [{u}]", AXES[b]),
                series,
                equal_aspect: true,
                ..Default::default()
            }
        };
        // Joint rates in rad/s (as in the CSV), scaled by 10^p when they blow up.
        let peak = self.qd.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let p = if peak >= 1e4 {
            3 * (peak.log10() / 3.0).floor() as i32
        } else {
            0
        };
        let rate_unit = if p == 0 {
            "rad/s".to_string()
        } else {
            format!("10^{p} rad/s")
        };
        let rates = LineChart {
            title: "Joint rates against time".into(),
            x_label: "t [s]".into(),
            y_label: format!("joint rate [{rate_unit}]"),
            series: (0..3)
                .map(|j| {
                    let v: Vec<f64> = self.qd[j].iter().map(|x| x * 10f64.powi(-p)).collect();
                    Series::new(format!("q{} rate", j + 1), &self.t, &v)
                })
                .collect(),
            ..Default::default()
        };
        vec![
            (
                "foot_position",
                self.per_axis(
                    "Foot position against time (seed figure 7)",
                    format!("position [{u}]"),
                    &self.foot,
                    self.cmd.as_ref(),
                ),
            ),
            (
                "foot_velocity",
                self.per_axis(
                    "Foot velocity against time (seed figure 8)",
                    format!("velocity [{u}/s]"),
                    &self.foot_v,
                    self.cmd_v.as_ref(),
                ),
            ),
            ("det_j", det),
            (
                "joint_angles",
                angles("Joint angles against time", "joint angle [deg]", &self.q),
            ),
            ("joint_rates", rates),
            ("path_xz", path("Foot path in the x-z plane (frame 0)", 0, 2)),
            ("path_xy", path("Foot path in the x-y plane (frame 0)", 0, 1)),
        ]
    }

    /// Write every figure as `DIR/STEM.png` and `DIR/STEM.svg`, the figures drawn on
    /// parallel threads (each writes its own files atomically).
    pub fn render_all(&self, dir: &Path) -> Result<()> {
        crate::plot::ensure_font();
        let charts = self.charts();
        std::thread::scope(|scope| {
            let handles: Vec<_> = charts
                .iter()
                .map(|(stem, chart)| {
                    scope.spawn(move || chart.render(&dir.join(stem)).with_context(|| format!("drawing {stem}")))
                })
                .collect();
            handles.into_iter().try_for_each(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("a figure thread panicked")))
            })
        })
    }
}
