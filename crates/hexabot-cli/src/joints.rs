//! Joint values from the command line: `--q Q1,Q2,Q3`, with `--deg` for degrees.
//!
//! Revolute values are in rad (or deg with `--deg`); prismatic values in the leg file's
//! length unit. Checked here for count, finiteness and inclusive limits, so messages
//! show the numbers as the user typed them.

use crate::leg_file::LoadedLeg;
use anyhow::Result;
use hexabot::JointKind;

/// Parse `a,b,c` into numbers; `flag` names the option in messages.
pub fn parse_list(text: &str, flag: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let s = part.trim();
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            Ok(v) => crate::bad_input!("{flag}: value {} ('{s}') is not a finite number ({v})", i + 1),
            Err(_) => crate::bad_input!(
                "{flag}: value {} ('{s}') is not a number; expected a comma-separated list such as 30,20,-110",
                i + 1
            ),
        }
    }
    Ok(out)
}

/// Convert typed joint values to SI (rad, m), checking count, finiteness and limits.
/// `deg` says revolute values are in degrees.
pub fn typed_to_si(leg: &LoadedLeg, values: &[f64], deg: bool, flag: &str) -> Result<Vec<f64>> {
    let model = &leg.model;
    if values.len() != model.dof() {
        crate::bad_input!(
            "{flag}: expected {} joint values for leg '{}' ({}), got {}",
            model.dof(),
            model.name(),
            leg.source,
            values.len()
        );
    }
    let mut q = Vec::with_capacity(values.len());
    for (j, &v) in values.iter().enumerate() {
        let f = model.joint(j);
        let (si, unit) = match f.joint {
            JointKind::Prismatic => (leg.length_unit.unit_to_si(v), leg.length_unit.as_str()),
            _ if deg => (v.to_radians(), "deg"),
            _ => (v, "rad"),
        };
        if let Some(l) = f.limits {
            if !l.contains(si) {
                let back = |x: f64| match f.joint {
                    JointKind::Prismatic => leg.length_unit.si_to_unit(x),
                    _ if deg => x.to_degrees(),
                    _ => x,
                };
                crate::bad_input!(
                    "{flag}: joint {} ('{}') = {v} {unit} is outside its limits [{}, {}] {unit} ({})",
                    j + 1,
                    f.name,
                    crate::units::for_message(back(l.lower)),
                    crate::units::for_message(back(l.upper)),
                    leg.source
                );
            }
        }
        q.push(si);
    }
    Ok(q)
}
