//! The columns of the leg experiment's `samples.csv` (`hexabot simulate`, and the
//! Python package's `simulate`): names, units and the values of one sample.
//!
//! Columns (`docs/formats/samples-csv.md`): `t [s]`, `q1..3 [rad]`, `qd1..3 [rad/s]`,
//! the foot, its velocity, the commanded position and velocity (`foot_x [u]` …
//! `cmd_vz [u/s]`), `det_j [u^3]`, `sigma_min [u/rad]`, `manipulability [u^3]`,
//! `det_threshold [u^3]`, the flags `near_singular`, `pseudo_inverse`, `policy_active`,
//! `scale`, `damping [u/rad]`, `stopped`, `rate_limited`; then for a multibody run
//! `q_dyn1..3`, `qd_dyn1..3`, `tau1..3 [N·m]`, `e_q1..3 [rad]`, `foot_dyn_x..z [u]`,
//! `foot_error [u]`, `kinetic_energy [J]`, `potential_energy [J]`, `saturated1..3`
//! (u the scenario's length unit).

use crate::column::{Column, Style};
use hexabot::control::experiment::Sample;
use hexabot::control::resolved_rate::Solve;
use hexabot::dynamics::SimSample;

/// The file's name in an output directory.
pub const FILE_NAME: &str = "samples.csv";

/// The multibody run's per-joint columns, in order: name prefix and unit.
const DYNAMICS_JOINT_COLUMNS: [(&str, &str); 4] =
    [("q_dyn", "rad"), ("qd_dyn", "rad/s"), ("tau", "N·m"), ("e_q", "rad")];

/// The columns, `u` the length unit; the multibody ones `with_dynamics`.
pub fn columns(u: &str, with_dynamics: bool) -> Vec<Column> {
    let n = |name: String, unit: String| Column::number(name, unit, Style::Shortest);
    let mut c = vec![n("t".into(), "s".into())];
    for (prefix, unit) in [("q", "rad"), ("qd", "rad/s")] {
        c.extend((1..=3).map(|j| n(format!("{prefix}{j}"), unit.into())));
    }
    for (prefix, unit) in [
        ("foot_", u.to_string()),
        ("foot_v", format!("{u}/s")),
        ("cmd_", u.to_string()),
        ("cmd_v", format!("{u}/s")),
    ] {
        c.extend(["x", "y", "z"].map(|a| n(format!("{prefix}{a}"), unit.clone())));
    }
    c.push(n("det_j".into(), format!("{u}^3")));
    c.push(n("sigma_min".into(), format!("{u}/rad")));
    c.push(n("manipulability".into(), format!("{u}^3")));
    c.push(n("det_threshold".into(), format!("{u}^3")));
    c.push(Column::flag("near_singular", "1 inside the threshold"));
    c.push(Column::flag("pseudo_inverse", "1 J+v used (J numerically singular)"));
    c.push(Column::flag("policy_active", "1 the singularity policy acted"));
    c.push(n("scale".into(), String::new()));
    c.push(n("damping".into(), format!("{u}/rad")));
    c.push(Column::flag("stopped", "1 halted by the stop policy"));
    c.push(Column::flag("rate_limited", "1 joint rates scaled to the limit"));
    if with_dynamics {
        let p = |name: String, unit: String| Column::number(name, unit, Style::Plain);
        for (prefix, unit) in DYNAMICS_JOINT_COLUMNS {
            c.extend((1..=3).map(|j| p(format!("{prefix}{j}"), unit.into())));
        }
        c.extend(["x", "y", "z"].map(|a| p(format!("foot_dyn_{a}"), u.into())));
        c.push(p("foot_error".into(), u.into()));
        c.push(p("kinetic_energy".into(), "J".into()));
        c.push(p("potential_energy".into(), "J".into()));
        c.extend((1..=3).map(|j| Column::flag(format!("saturated{j}"), "1 torque at its limit")));
    }
    c
}

/// Append one sample's values in the order of [`columns`]: the kinematic sample `s` and,
/// for a multibody run, its simulated sample `d`; `k` converts m to the length unit,
/// `threshold` is the |det J| threshold in unit³. Flags are 1 or 0.
pub fn values(out: &mut Vec<f64>, s: &Sample, d: Option<&SimSample<3>>, k: f64, threshold: f64) {
    let k3 = k * k * k;
    let flag = |x: bool| f64::from(u8::from(x));
    out.push(s.t);
    out.extend(s.q.iter().chain(s.qd.iter()));
    for vec in [&s.foot, &s.foot_velocity, &s.target.position, &s.target.velocity] {
        out.extend(vec.iter().map(|v| v * k));
    }
    out.extend([
        s.det * k3,
        s.sigma_min * k,
        s.manipulability * k3,
        threshold,
        flag(s.near),
        flag(s.solve == Solve::PseudoInverse),
        flag(s.policy_active),
        s.scale,
        s.damping * k,
        flag(s.stopped),
        flag(s.rate_limited),
    ]);
    if let Some(d) = d {
        out.extend(
            d.q.iter()
                .chain(d.qd.iter())
                .chain(d.torque.iter())
                .chain(d.joint_error.iter()),
        );
        out.extend(d.foot.iter().map(|v| v * k));
        out.extend([d.foot_error * k, d.kinetic, d.potential]);
        out.extend(d.saturated.map(flag));
    }
}
