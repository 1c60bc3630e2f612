//! Joint values from the command line: `--q Q1,Q2,Q3`, with `--deg` for degrees; and the
//! other comma-separated number lists (points, poses), whose messages say what they take.
//!
//! Revolute values are in rad (or deg with `--deg`); prismatic values in the leg file's
//! length unit. Checked here for count, finiteness, the library's numeric domain
//! (`docs/conventions.md`, "Numeric domain") and inclusive limits, so messages show the
//! numbers as the user typed them, with the bound in the same unit.

use crate::leg_file::LoadedLeg;
use anyhow::Result;
use hexabot::model::leg::domain;
use hexabot::JointKind;

/// Parse a joint list `a,b,c` (one value per joint) into numbers; `flag` names the
/// option in messages. For a list of anything else, [`parse_numbers`] says what it is.
pub fn parse_list(text: &str, flag: &str) -> Result<Vec<f64>> {
    parse_numbers(text, flag, "one value per joint, comma-separated, such as 30,20,-110")
}

/// Parse `a,b,c` into finite numbers; a bad value's message names `flag`, the value's
/// position and text, and what the flag takes (`expected`, e.g. "a point X,Y,Z in mm,
/// such as 120,0,-80").
pub fn parse_numbers(text: &str, flag: &str, expected: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let s = part.trim();
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => out.push(v),
            Ok(v) => crate::bad_input!(
                "{flag}: value {} ('{s}') is not a finite number ({v}); expected {expected}",
                i + 1
            ),
            Err(_) => crate::bad_input!("{flag}: value {} ('{s}') is not a number; expected {expected}", i + 1),
        }
    }
    Ok(out)
}

/// Refuse a list of joint values whose count is not the leg's number of joints.
pub fn check_count(leg: &LoadedLeg, values: &[f64], flag: &str) -> Result<()> {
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
    Ok(())
}

/// Convert typed joint values to SI (rad, m), checking count, finiteness and limits.
/// `deg` says revolute values are in degrees.
pub fn typed_to_si(leg: &LoadedLeg, values: &[f64], deg: bool, flag: &str) -> Result<Vec<f64>> {
    check_count(leg, values, flag)?;
    let model = &leg.model;
    let mut q = Vec::with_capacity(values.len());
    for (j, &v) in values.iter().enumerate() {
        let f = model.joint(j);
        let (si, unit) = match f.joint {
            JointKind::Prismatic => (leg.length_unit.unit_to_si(v), leg.length_unit.as_str()),
            _ if deg => (v.to_radians(), "deg"),
            _ => (v, "rad"),
        };
        let (bound_si, _) = model.joint_bound(j);
        if si.abs() > bound_si {
            let bound = match f.joint {
                JointKind::Prismatic => leg.length_unit.si_to_unit(bound_si),
                _ if deg => bound_si.to_degrees(),
                _ => bound_si,
            };
            crate::bad_input!(
                "{flag}: joint {} ('{}') = {v:e} {unit} is beyond the numeric domain |q| ≤ {bound:e} {unit} ({})",
                j + 1,
                f.name,
                leg.source
            );
        }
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

/// Refuse a joint rate, acceleration or effort `si` (SI) of joint `j` beyond the numeric
/// domain ([`domain::MAX_JOINT_INPUT`]); `typed` and `unit` are the value as given.
pub fn check_input_domain(leg: &LoadedLeg, j: usize, si: f64, typed: f64, unit: &str, flag: &str) -> Result<()> {
    if si.abs() > domain::MAX_JOINT_INPUT {
        let bound = domain::MAX_JOINT_INPUT * (typed / si).abs(); // in the unit as given
        crate::bad_input!(
            "{flag}: joint {} ('{}') = {typed:e} {unit} is too large: beyond the numeric domain |{}| ≤ {bound:e} {unit}, where the dynamics are not finite ({})",
            j + 1,
            leg.model.joint(j).name,
            flag.trim_start_matches('-'),
            leg.source
        );
    }
    Ok(())
}

/// Refuse a target coordinate `si` (m) beyond the numeric domain
/// ([`domain::MAX_LENGTH`]); `what` names it (`--target: X`, `FILE: line 3, column x`).
pub fn check_length_domain(leg: &LoadedLeg, si: f64, what: &str) -> Result<()> {
    if si.abs() > domain::MAX_LENGTH {
        let lu = leg.length_unit;
        crate::bad_input!(
            "{what} = {:e} {u} is beyond the numeric domain |x| ≤ {:e} {u}",
            lu.si_to_unit(si),
            lu.si_to_unit(domain::MAX_LENGTH),
            u = lu.as_str()
        );
    }
    Ok(())
}
