//! The XML text both exports share: escaping, comments, numbers, the DH row's origin.

use crate::math;
use crate::model::{dh_transform, DhFrame};
use alloc::{format, string::String};
use nalgebra::Matrix3;

/// Roll, pitch, yaw (rad) of a rotation, with R = Rz(yaw)·Ry(pitch)·Rx(roll) (the URDF
/// convention). At gimbal lock (|cos pitch| < 1e-9) only roll ± yaw is defined; all of it
/// goes in yaw.
///
/// ```
/// use nalgebra::Rotation3;
/// let r = Rotation3::from_euler_angles(0.1, -0.2, 0.3); // roll, pitch, yaw
/// let [roll, pitch, yaw] = hexabot::export::rpy_from_rotation(r.matrix());
/// assert!((roll - 0.1).abs() < 1e-12 && (pitch + 0.2).abs() < 1e-12 && (yaw - 0.3).abs() < 1e-12);
/// ```
pub fn rpy_from_rotation(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = math::atan2(
        -r[(2, 0)],
        math::sqrt(math::powi(r[(0, 0)], 2) + math::powi(r[(1, 0)], 2)),
    );
    if math::cos(pitch).abs() < 1e-9 {
        let yaw = math::atan2(-r[(0, 1)], r[(1, 1)]);
        return [0.0, pitch, yaw];
    }
    [
        math::atan2(r[(2, 1)], r[(2, 2)]),
        pitch,
        math::atan2(r[(1, 0)], r[(0, 0)]),
    ]
}

/// `T_i^{i-1}` at q = 0 of a row: its (translation m, rotation).
pub(super) fn origin(f: &DhFrame) -> ([f64; 3], Matrix3<f64>) {
    let t = dh_transform(f.d, f.alpha, f.r, f.theta);
    let p = t.translation.vector;
    ([p.x, p.y, p.z], *t.rotation.matrix())
}

/// `s` as the value of a double-quoted XML attribute: `&`, `<`, `>`, `"` and `'` as
/// entities (names come from the user's leg file and may hold any of them).
///
/// ```
/// assert_eq!(hexabot::export::xml_attr(r#"a<b & "c""#), "a&lt;b &amp; &quot;c&quot;");
/// ```
pub fn xml_attr(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// `s` inside an XML comment, which may not hold `--` nor end in `-`.
pub(super) fn xml_comment(s: &str) -> String {
    let mut out = s.replace("--", "- -");
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

/// A number in full precision (shortest round-trip form) without noise such as `-0`.
pub(super) fn n(v: f64) -> String {
    let v = if v.abs() < 1e-15 { 0.0 } else { v };
    format!("{v}")
}

/// Three numbers separated by spaces, as both formats write vectors.
pub(super) fn v3(a: [f64; 3]) -> String {
    format!("{} {} {}", n(a[0]), n(a[1]), n(a[2]))
}
