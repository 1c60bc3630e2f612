//! The figures of a simulation, drawn from its samples (or from a `samples.csv`): foot
//! position and velocity against time, det J with the threshold band, joint angles and
//! rates, and the foot path in the x–z and x–y planes; for a multibody run the torques and
//! the tracking error ([`DynTrace`]). Every title names the scenario, and the seed
//! report's figure number only on the seed's own runs (`seed-a70`: figures 7, 8 and 10;
//! `seed-a150`: figure 11). `simulate` and `plot` both draw through [`Trace::render_all`]
//! and [`DynTrace::render`], with the charts of `plot.rs`.

use crate::plot::{LineChart, Series};
use anyhow::{Context, Result};
use std::path::Path;

/// The columns the figures need, in output units (lengths in `length_unit`, angles rad).
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// The scenario's name (named in every title), when known.
    pub scenario: Option<String>,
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

/// The seed report's figures reproduced by its two runs: (scenario, figure stem, figure).
const SEED_FIGURES: [(&str, &str, &str); 4] = [
    ("seed-a70", "foot_position", "seed figure 7"),
    ("seed-a70", "foot_velocity", "seed figure 8"),
    ("seed-a70", "det_j", "seed figure 10"),
    ("seed-a150", "det_j", "seed figure 11"),
];

/// The power of ten, a multiple of 3, at or below `peak` (0 for zero or a non-finite
/// peak): the axis unit `10^p` that keeps tick labels short.
fn thousands_power(peak: f64) -> i32 {
    if peak > 0.0 && peak.is_finite() {
        3 * (peak.log10() / 3.0).floor() as i32 // |log10| ≤ 324: no overflow
    } else {
        0
    }
}

/// `what` followed by the scenario's name and, on the seed's own run, the seed's figure.
fn title(what: &str, scenario: Option<&str>, stem: &str) -> String {
    let Some(name) = scenario else {
        return what.to_string();
    };
    match SEED_FIGURES.iter().find(|(sc, st, _)| *sc == name && *st == stem) {
        Some((_, _, figure)) => format!("{what}: {name} ({figure})"),
        None => format!("{what}: {name}"),
    }
}

impl Trace {
    fn per_axis(
        &self,
        title: String,
        y_label: String,
        actual: &[Vec<f64>; 3],
        cmd: Option<&[Vec<f64>; 3]>,
    ) -> LineChart {
        let mut series: Vec<Series> = (0..3)
            .map(|i| Series::new(format!("foot {}", AXES[i]), &self.t, &actual[i]))
            .collect();
        if let Some(c) = cmd {
            series.extend((0..3).map(|i| Series::new(format!("commanded {}", AXES[i]), &self.t, &c[i]).dashed()));
        }
        LineChart {
            title,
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
        let sc = self.scenario.as_deref();
        let deg = |v: &Vec<f64>| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
        // det J spans millions of mm³: plot it in 10^p u³ so the tick labels stay short.
        let peak = self.det.iter().chain(self.det_threshold.iter()).fold(0.0f64, |m, v| {
            if v.is_finite() {
                m.max(v.abs())
            } else {
                m
            }
        });
        let p = thousands_power(peak);
        let det_scale = 10f64.powi(-p);
        let det_unit = if p == 0 {
            format!("{u}^3")
        } else {
            format!("10^{p} {u}^3")
        };
        let det_scaled: Vec<f64> = self.det.iter().map(|v| v * det_scale).collect();
        let mut det = LineChart {
            title: title("det J against time", sc, "det_j"),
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
        let angles = |what: &str, unit: &str, v: &[Vec<f64>; 3]| LineChart {
            title: title(what, sc, "joint_angles"),
            x_label: "t [s]".into(),
            y_label: unit.into(),
            series: (0..3)
                .map(|j| Series::new(format!("q{}", j + 1), &self.t, &deg(&v[j])))
                .collect(),
            ..Default::default()
        };
        let path = |what: &str, stem: &str, a: usize, b: usize| {
            let mut series = vec![Series::new("foot", &self.foot[a], &self.foot[b])];
            if let Some(c) = &self.cmd {
                series.push(Series::new("commanded", &c[a], &c[b]).dashed());
            }
            LineChart {
                title: title(what, sc, stem),
                x_label: format!("{} [{u}]", AXES[a]),
                y_label: format!("{} [{u}]", AXES[b]),
                series,
                equal_aspect: true,
                ..Default::default()
            }
        };
        // Joint rates in rad/s (as in the CSV), scaled by 10^p when they blow up.
        let peak = self.qd.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let p = if peak >= 1e4 { thousands_power(peak) } else { 0 };
        let rate_unit = if p == 0 {
            "rad/s".to_string()
        } else {
            format!("10^{p} rad/s")
        };
        let rates = LineChart {
            title: title("Joint rates against time", sc, "joint_rates"),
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
                    title("Foot position against time", sc, "foot_position"),
                    format!("position [{u}]"),
                    &self.foot,
                    self.cmd.as_ref(),
                ),
            ),
            (
                "foot_velocity",
                self.per_axis(
                    title("Foot velocity against time", sc, "foot_velocity"),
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
            ("path_xz", path("Foot path in the x-z plane (frame 0)", "path_xz", 0, 2)),
            ("path_xy", path("Foot path in the x-y plane (frame 0)", "path_xy", 0, 1)),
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

/// Figures: `torques` (τ_j and the limit) and `tracking_error` (foot error and joint errors).
pub const DYN_FIGURES: [&str; 2] = ["torques", "tracking_error"];

/// What the dynamics figures draw, in output units: from a run ([`DynTrace::from_run`])
/// or from the dynamics columns of a samples.csv (`formats/leg_samples.rs`).
#[derive(Debug, Clone, Default)]
pub struct DynTrace {
    /// The scenario's name (named in the titles), when known.
    pub scenario: Option<String>,
    /// Length unit of the foot error.
    pub length_unit: String,
    /// t, s.
    pub t: Vec<f64>,
    /// τ_j, N·m.
    pub torque: [Vec<f64>; 3],
    /// |FK(q) − FK(q_ref)|, length unit.
    pub foot_error: Vec<f64>,
    /// q_ref − q, rad.
    pub joint_error: [Vec<f64>; 3],
    /// |τ| limit, N·m, when known and finite.
    pub torque_limit: Option<f64>,
    /// The reference tracked (`resolved_rate`, `ik`), when known: named in a title.
    pub reference: Option<String>,
}

impl DynTrace {
    /// Every `every`-th sample of a run (plus the last); `k` converts m to `u`.
    pub fn from_run(r: &hexabot_formats::experiment::DynamicsRun, every: usize, u: &str, k: f64) -> Self {
        let n = r.tracking.samples.len();
        let mut tr = DynTrace {
            length_unit: u.to_string(),
            torque_limit: Some(r.setup.actuator.torque_limit()).filter(|v| v.is_finite()),
            reference: Some(r.setup.reference.as_str().to_string()),
            ..Default::default()
        };
        for (_, s) in r
            .tracking
            .samples
            .iter()
            .enumerate()
            .filter(|(i, _)| i % every.max(1) == 0 || *i + 1 == n)
        {
            tr.t.push(s.t);
            for j in 0..3 {
                tr.torque[j].push(s.torque[j]);
                tr.joint_error[j].push(s.joint_error[j]);
            }
            tr.foot_error.push(s.foot_error * k);
        }
        tr
    }

    /// The two charts, keyed by file stem ([`DYN_FIGURES`]).
    pub fn charts(&self) -> Vec<(&'static str, LineChart)> {
        let (t, u) = (&self.t, &self.length_unit);
        let sc = self.scenario.as_deref();
        let series: Vec<Series> = (0..3)
            .map(|j| Series::new(format!("τ{}", j + 1), t, &self.torque[j]))
            .collect();
        // The limits are reference lines: they do not set the scale, so torques far below
        // the limit still fill the plot.
        let y_lines = self
            .torque_limit
            .map(|l| vec![(l, format!("+{l} N·m limit")), (-l, format!("−{l} N·m limit"))])
            .unwrap_or_default();
        let torques = LineChart {
            title: title("Joint torques", sc, DYN_FIGURES[0]),
            x_label: "t [s]".into(),
            y_label: "τ [N·m]".into(),
            series,
            y_lines,
            ..Default::default()
        };
        let mut series = vec![Series::new(format!("foot error [{u}]"), t, &self.foot_error)];
        series.extend((0..3).map(|j| {
            let mrad: Vec<f64> = self.joint_error[j].iter().map(|e| e * 1e3).collect();
            Series::new(format!("e_q{} [mrad]", j + 1), t, &mrad).dashed()
        }));
        let against = match self.reference.as_deref() {
            Some("ik") => "IK reference of the foot path",
            Some("resolved_rate") => "kinematic reference",
            _ => "joint reference",
        };
        let tracking = LineChart {
            title: title(&format!("Tracking error (multibody vs {against})"), sc, DYN_FIGURES[1]),
            x_label: "t [s]".into(),
            y_label: format!("foot error [{u}], joint error [mrad]"),
            series,
            ..Default::default()
        };
        vec![(DYN_FIGURES[0], torques), (DYN_FIGURES[1], tracking)]
    }

    /// Write both figures as `DIR/STEM.png` and `DIR/STEM.svg`.
    pub fn render(&self, dir: &Path) -> Result<()> {
        for (stem, chart) in self.charts() {
            chart.render(&dir.join(stem))?;
        }
        Ok(())
    }
}

/// Points of a heat map's curve: where `f` changes sign on a grid of `LOCUS_GRID` steps
/// per axis over `x` × `y` (each crossing linearly interpolated along its row or column).
fn zero_set(x: (f64, f64), y: (f64, f64), f: impl Fn(f64, f64) -> f64) -> Vec<(f64, f64)> {
    const LOCUS_GRID: usize = 800;
    let at = |k: usize, (lo, hi): (f64, f64)| lo + (hi - lo) * k as f64 / LOCUS_GRID as f64;
    let mut pts = Vec::new();
    for i in 0..=LOCUS_GRID {
        for j in 0..LOCUS_GRID {
            // along y at x_i, then along x at y_i
            let (xa, ya, yb) = (at(i, x), at(j, y), at(j + 1, y));
            let (fa, fb) = (f(xa, ya), f(xa, yb));
            if fa == 0.0 || fa * fb < 0.0 {
                pts.push((xa, ya + (yb - ya) * fa / (fa - fb)));
            }
            let (yc, xa, xb) = (at(i, y), at(j, x), at(j + 1, x));
            let (fa, fb) = (f(xa, yc), f(xb, yc));
            if fa == 0.0 || fa * fb < 0.0 {
                pts.push((xa + (xb - xa) * fa / (fa - fb), yc));
            }
        }
    }
    pts
}

/// The |det J| map over q2 × q3 as a heat map, `STEM.png` and `STEM.svg` (`stem` the
/// CSV's path, its extension replaced), with the two singular loci drawn over it:
/// sin(q3 + θ3) = 0 (knee straight or folded) and ρ = 0 (the foot on the coxa axis).
/// `values` are |det J| in the leg's unit³, q2-major as in the CSV. Returns the stem.
pub fn det_j_map(
    g: &hexabot::LegGeometry,
    leg: &crate::leg_file::LoadedLeg,
    (q2s, q3s): (Vec<f64>, Vec<f64>),
    values: Vec<f64>,
    q1: f64,
    stem: &Path,
) -> Result<std::path::PathBuf> {
    let u = leg.length_unit.as_str();
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<_>>();
    let (x, y) = (deg(&q2s), deg(&q3s));
    let x_range = (q2s[0], q2s[q2s.len() - 1]);
    let y_range = (q3s[0], q3s[q3s.len() - 1]);
    let in_deg = |pts: Vec<(f64, f64)>| pts.into_iter().map(|(a, b)| (a.to_degrees(), b.to_degrees())).collect();
    let knee = zero_set(x_range, y_range, |_, q3| hexabot::math::sin(q3 + g.offsets[2]));
    let coxa = zero_set(x_range, y_range, |q2, q3| g.rho(&nalgebra::Vector3::new(q1, q2, q3)));
    let map = crate::plot::HeatMap {
        title: format!("|det J| over q2 × q3: leg '{}' (any q1)", leg.model.name()),
        x_label: "q2 [deg]".into(),
        y_label: "q3 [deg]".into(),
        value_label: format!("|det J| [{u}^3]"),
        x,
        y,
        values,
        curves: vec![
            ("sin q3 = 0: knee straight or folded".into(), in_deg(knee)),
            ("ρ = 0: foot on the coxa axis".into(), in_deg(coxa)),
        ],
    };
    let stem = stem.with_extension("");
    map.render(&stem)?;
    Ok(stem)
}

#[cfg(test)]
mod tests {
    use super::title;

    /// The seed report's captions (figures 7, 8: foot position and velocity; 10: det J at
    /// A = 70; 11: det J at A = 150) appear on the seed's runs only.
    #[test]
    fn the_seed_figure_is_named_only_on_the_seed_run() {
        assert_eq!(
            title("Foot position against time", Some("seed-a70"), "foot_position"),
            "Foot position against time: seed-a70 (seed figure 7)"
        );
        assert!(title("det J against time", Some("seed-a70"), "det_j").ends_with("(seed figure 10)"));
        assert!(title("det J against time", Some("seed-a150"), "det_j").ends_with("(seed figure 11)"));
        for (scenario, stem) in [
            ("seed-a150", "foot_position"),
            ("line", "det_j"),
            ("seed-a70-servo", "det_j"),
        ] {
            let t = title("x", Some(scenario), stem);
            assert!(t.contains(scenario) && !t.contains("seed figure"), "{t}");
        }
        assert_eq!(title("det J against time", None, "det_j"), "det J against time");
    }
}
