//! The columns of the walk's `samples.csv` (`hexabot walk`, and the Python package's
//! `Robot.walk`): names, units and the values of one tick.
//!
//! Columns (`docs/formats/walk-samples-csv.md`): `t [s]`, `body_x/y/z [u]`,
//! `body_roll/pitch/yaw [rad]`, the 18 joints `<leg>_q<j> [rad]` and their rates
//! `<leg>_qd<j> [rad/s]`, the feet in the world `<leg>_foot_x/y/z [u]`, the contact flags
//! `<leg>_contact` (1 stance, 0 swing), `com_x/y [u]`, `support_vertices` and
//! `margin [u]` (u the robot file's length unit).

use crate::column::{Column, Style};
use crate::units::LengthUnit;
use hexabot::hexapod::walk::TickData;
use hexabot::LegId;

/// The file's name in an output directory.
pub const FILE_NAME: &str = "samples.csv";

/// Decimals of times, positions and rates in the file (µs, µm for mm files).
const DECIMALS: usize = 6;
/// Decimals of angles in the file (nrad).
const ANGLE_DECIMALS: usize = 9;

/// The columns, lengths in `lu`.
pub fn columns(lu: LengthUnit) -> Vec<Column> {
    let l = lu.as_str();
    let n = |name: String, unit: &str, decimals| Column::number(name, unit, Style::Fixed(decimals));
    let mut c = vec![n("t".into(), "s", DECIMALS)];
    c.extend(["x", "y", "z"].map(|a| n(format!("body_{a}"), l, DECIMALS)));
    c.extend(["roll", "pitch", "yaw"].map(|a| n(format!("body_{a}"), "rad", ANGLE_DECIMALS)));
    for id in LegId::ALL {
        c.extend((1..=3).map(|j| n(format!("{}_q{j}", id.short()), "rad", ANGLE_DECIMALS)));
    }
    for id in LegId::ALL {
        c.extend((1..=3).map(|j| n(format!("{}_qd{j}", id.short()), "rad/s", DECIMALS)));
    }
    for id in LegId::ALL {
        c.extend(["x", "y", "z"].map(|a| n(format!("{}_foot_{a}", id.short()), l, DECIMALS)));
    }
    for id in LegId::ALL {
        c.push(Column::flag(format!("{}_contact", id.short()), "1 stance, 0 swing"));
    }
    c.push(n("com_x".into(), l, DECIMALS));
    c.push(n("com_y".into(), l, DECIMALS));
    c.push(Column::number("support_vertices", "", Style::Count));
    c.push(n("margin".into(), l, DECIMALS));
    c
}

/// Append one tick's values in the order of [`columns`], lengths in `lu`; the body's
/// attitude is R = Rz(heading + offset yaw)·Ry(offset pitch)·Rx(offset roll), its
/// position `world_from_body`'s origin.
pub fn values(out: &mut Vec<f64>, d: &TickData, lu: LengthUnit) {
    let s = |v: f64| lu.si_to_unit(v);
    out.push(d.t);
    let origin = d.world_from_body.translation.vector;
    let o = &d.body_offset;
    out.extend([s(origin.x), s(origin.y), s(origin.z)]);
    out.extend([o.roll, o.pitch, d.body.yaw + o.yaw]);
    for id in LegId::ALL {
        out.extend(d.q[id].iter());
    }
    for id in LegId::ALL {
        out.extend(d.qd[id].iter());
    }
    for id in LegId::ALL {
        out.extend(d.feet_in_world[id].iter().map(|v| s(*v)));
    }
    for id in LegId::ALL {
        out.push(f64::from(u8::from(d.contact[id])));
    }
    out.extend([s(d.com_xy.x), s(d.com_xy.y)]);
    out.push(d.support.vertices().len() as f64);
    out.push(s(d.margin));
}
