//! Batch CSV: many joint configurations in, one output row per configuration out
//! (`hexabot fk --input FILE.csv`, `hexabot jacobian --input FILE.csv`).
//!
//! Input: a header naming each joint column and its unit, `q1 [deg],q2 [deg],q3 [deg]`
//! (revolute joints: `rad` or `deg`; prismatic joints: `mm` or `m`; each column chooses),
//! then one configuration per line. Fields may have spaces around them; empty lines are
//! skipped; `\r\n` line ends work. The whole file is parsed and checked first (number,
//! count, finiteness, inclusive limits), so an error names the file, line and column and
//! nothing is written. Output (stdout, or `--out FILE` written atomically): a header
//! naming each column's unit, then row k for input configuration k.
//!
//! Numbers are parsed by a fast path for plain decimals (at most 19 significant digits and
//! a power of ten up to 22: Clinger's exact case, correctly rounded) and by `str::parse`
//! otherwise; they are written with `zmij` (Żmij) (shortest representation that reads back
//! exactly).

use crate::failure::Failure;
use crate::leg_file::LoadedLeg;
use crate::output::AtomicFile;
use crate::units::{AngleUnit, LengthUnit};
use anyhow::Result;
use hexabot::JointKind;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Joint configurations read from a batch CSV, SI (rad, m), row-major.
#[derive(Debug, Clone)]
pub struct JointTable {
    /// Values per row (the leg's joint count).
    pub dof: usize,
    /// `rows × dof` values, row-major, rad or m.
    pub values: Vec<f64>,
}

impl JointTable {
    /// Number of configurations.
    pub fn rows(&self) -> usize {
        self.values.len().checked_div(self.dof).unwrap_or(0)
    }
    /// Configuration `i`.
    pub fn row(&self, i: usize) -> &[f64] {
        &self.values[i * self.dof..(i + 1) * self.dof]
    }
}

/// Unit of one input column.
#[derive(Debug, Clone, Copy)]
enum ColumnUnit {
    Angle(AngleUnit),
    Length(LengthUnit),
}

impl ColumnUnit {
    fn unit_to_si(self, v: f64) -> f64 {
        match self {
            ColumnUnit::Angle(u) => u.unit_to_si(v),
            ColumnUnit::Length(u) => u.unit_to_si(v),
        }
    }
    fn si_to_unit(self, v: f64) -> f64 {
        match self {
            ColumnUnit::Angle(u) => u.si_to_unit(v),
            ColumnUnit::Length(u) => u.si_to_unit(v),
        }
    }
    fn as_str(self) -> &'static str {
        match self {
            ColumnUnit::Angle(u) => u.as_str(),
            ColumnUnit::Length(u) => u.as_str(),
        }
    }
}

fn trim(mut b: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = b {
        if first.is_ascii_whitespace() {
            b = rest;
        } else {
            break;
        }
    }
    while let [rest @ .., last] = b {
        if last.is_ascii_whitespace() {
            b = rest;
        } else {
            break;
        }
    }
    b
}

/// Powers of ten exactly representable as f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// Plain decimals `[+-]digits[.digits][(e|E)[+-]digits]` whose value is exactly m·10^e with
/// m < 2⁵³ and |e| ≤ 22: one correctly rounded multiplication or division (Clinger's fast
/// path). `None` for anything else (the caller then uses `str::parse`).
#[inline]
pub fn parse_fast(b: &[u8]) -> Option<f64> {
    let mut i = 0;
    let negative = match b.first()? {
        b'-' => {
            i += 1;
            true
        }
        b'+' => {
            i += 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let mut digits = 0u32; // significant digits taken into the mantissa
    let mut any = false;
    let mut exp10: i32 = 0;
    while let Some(&c) = b.get(i) {
        if !c.is_ascii_digit() {
            break;
        }
        any = true;
        if mantissa != 0 || c != b'0' {
            digits += 1;
        }
        mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
        i += 1;
    }
    if b.get(i) == Some(&b'.') {
        i += 1;
        while let Some(&c) = b.get(i) {
            if !c.is_ascii_digit() {
                break;
            }
            any = true;
            if mantissa != 0 || c != b'0' {
                digits += 1;
            }
            mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(c - b'0'));
            exp10 -= 1;
            i += 1;
        }
    }
    if !any || digits > 19 {
        return None;
    }
    if let Some(b'e' | b'E') = b.get(i) {
        i += 1;
        let exp_negative = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut e: i32 = 0;
        while let Some(&c) = b.get(i) {
            if !c.is_ascii_digit() || e > 10_000 {
                break;
            }
            e = e * 10 + i32::from(c - b'0');
            i += 1;
        }
        if i == start {
            return None;
        }
        exp10 += if exp_negative { -e } else { e };
    }
    if i != b.len() || mantissa > (1u64 << 53) || exp10.unsigned_abs() > 22 {
        return None;
    }
    let m = mantissa as f64; // exact: m ≤ 2⁵³
    let v = if exp10 >= 0 {
        m * POW10[exp10 as usize]
    } else {
        m / POW10[(-exp10) as usize]
    };
    Some(if negative { -v } else { v })
}

/// Parse a field: the fast path, else `str::parse::<f64>`.
#[inline]
fn parse_field(field: &[u8]) -> Option<f64> {
    parse_fast(field).or_else(|| std::str::from_utf8(field).ok()?.parse().ok())
}

/// Read and check a batch CSV of joint configurations for `leg`; every error names the
/// file, line and column.
pub fn read(path: &Path, leg: &LoadedLeg) -> Result<JointTable> {
    let bytes = std::fs::read(path)
        .map_err(|e| Failure::bad_input(format!("{}: cannot read the input CSV: {e}", path.display())))?;
    parse(&bytes, &path.display().to_string(), leg)
}

/// [`read`] on bytes already in memory; `source` names them in messages.
pub fn parse(bytes: &[u8], source: &str, leg: &LoadedLeg) -> Result<JointTable> {
    let model = &leg.model;
    let dof = model.dof();
    let mut lines = bytes.split(|&c| c == b'\n').enumerate().map(|(i, l)| (i + 1, l));
    let expected_header = (0..dof)
        .map(|j| match model.joint(j).joint {
            JointKind::Prismatic => format!("q{} [mm|m]", j + 1),
            _ => format!("q{} [rad|deg]", j + 1),
        })
        .collect::<Vec<_>>()
        .join(",");
    // header
    let (header_line, header) = loop {
        match lines.next() {
            None => crate::bad_input!(
                "{source}: the input CSV is empty: expected a header such as {expected_header}, then one configuration per line"
            ),
            Some((n, l)) if trim(l).is_empty() => {
                let _ = n;
                continue;
            }
            Some((n, l)) => break (n, l),
        }
    };
    let header_fields: Vec<&[u8]> = header.split(|&c| c == b',').map(trim).collect();
    if header_fields.len() != dof {
        crate::bad_input!(
            "{source}: line {header_line}: the header has {} columns, but leg '{}' has {dof} joints: expected {expected_header}",
            header_fields.len(),
            model.name()
        );
    }
    let mut units = Vec::with_capacity(dof);
    for (j, field) in header_fields.iter().enumerate() {
        let text = String::from_utf8_lossy(field);
        let name = format!("q{}", j + 1);
        let unit_text = text
            .strip_prefix(name.as_str())
            .map(str::trim_start)
            .and_then(|r| r.strip_prefix('['))
            .and_then(|r| r.strip_suffix(']'))
            .map(str::trim);
        let kind = model.joint(j).joint;
        let unit = match (kind, unit_text) {
            (JointKind::Prismatic, Some("mm")) => Some(ColumnUnit::Length(LengthUnit::Mm)),
            (JointKind::Prismatic, Some("m")) => Some(ColumnUnit::Length(LengthUnit::M)),
            (JointKind::Prismatic, _) => None,
            (_, Some("rad")) => Some(ColumnUnit::Angle(AngleUnit::Rad)),
            (_, Some("deg")) => Some(ColumnUnit::Angle(AngleUnit::Deg)),
            _ => None,
        };
        match unit {
            Some(u) => units.push(u),
            None => {
                let allowed = if kind == JointKind::Prismatic {
                    format!("'{name} [mm]' or '{name} [m]'")
                } else {
                    format!("'{name} [rad]' or '{name} [deg]'")
                };
                crate::bad_input!(
                    "{source}: line {header_line}, column {}: header '{text}': expected {allowed} (joint {} '{}' is {})",
                    j + 1,
                    j + 1,
                    model.joint(j).name,
                    kind.as_str()
                );
            }
        }
    }
    // rows
    let mut values = Vec::with_capacity(bytes.len() / (8 * dof.max(1)) * dof);
    let limits: Vec<_> = (0..dof).map(|j| model.joint(j).limits).collect();
    for (n, line) in lines {
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if trim(line).is_empty() {
            continue;
        }
        let mut count = 0;
        for field in line.split(|&c| c == b',') {
            count += 1;
            if count > dof {
                break;
            }
            let j = count - 1;
            let unit = units[j];
            let text = trim(field);
            let at = || format!("{source}: line {n}, column {} (q{} [{}])", j + 1, j + 1, unit.as_str());
            let v = match parse_field(text) {
                Some(v) if v.is_finite() => v,
                Some(v) => crate::bad_input!(
                    "{}: '{}' is not a finite number ({v})",
                    at(),
                    String::from_utf8_lossy(text)
                ),
                None => crate::bad_input!("{}: '{}' is not a number", at(), String::from_utf8_lossy(text)),
            };
            let si = unit.unit_to_si(v);
            if let Some(l) = limits[j] {
                if !l.contains(si) {
                    crate::bad_input!(
                        "{}: joint '{}' = {v} {u} is outside its limits [{}, {}] {u} (inclusive)",
                        at(),
                        model.joint(j).name,
                        crate::units::for_message(unit.si_to_unit(l.lower)),
                        crate::units::for_message(unit.si_to_unit(l.upper)),
                        u = unit.as_str()
                    );
                }
            }
            values.push(si);
        }
        if count != dof {
            let found = line.split(|&c| c == b',').count();
            // drop this row's partial values is unnecessary: the whole read fails
            crate::bad_input!("{source}: line {n}: expected {dof} values (one per joint), found {found}");
        }
    }
    Ok(JointTable { dof, values })
}

/// Where batch output goes: stdout, or a file written atomically.
pub enum Sink {
    /// Standard output.
    Stdout(std::io::BufWriter<std::io::StdoutLock<'static>>),
    /// `--out FILE`.
    File(AtomicFile),
}

impl Sink {
    /// Stdout when `out` is `None`, else a file committed by [`finish`](Self::finish).
    pub fn open(out: Option<&PathBuf>) -> Result<Self> {
        Ok(match out {
            None => Sink::Stdout(std::io::BufWriter::with_capacity(1 << 20, std::io::stdout().lock())),
            Some(p) => Sink::File(AtomicFile::create(p)?),
        })
    }

    /// Append bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        match self {
            Sink::Stdout(w) => w.write_all(bytes).map_err(|e| anyhow::anyhow!("stdout: {e}")),
            Sink::File(f) => f.write_all(bytes),
        }
    }

    /// Flush stdout, or commit the file.
    pub fn finish(self) -> Result<()> {
        match self {
            Sink::Stdout(mut w) => w.flush().map_err(|e| anyhow::anyhow!("stdout: {e}")),
            Sink::File(f) => f.commit(),
        }
    }
}

/// A CSV row builder: numbers by `zmij`, separated by commas.
pub struct RowWriter {
    buf: Vec<u8>,
    fmt: zmij::Buffer,
}

impl Default for RowWriter {
    fn default() -> Self {
        RowWriter {
            buf: Vec::with_capacity(1 << 21),
            fmt: zmij::Buffer::new(),
        }
    }
}

impl RowWriter {
    /// Append one row of finite numbers.
    #[inline]
    pub fn row(&mut self, values: &[f64]) {
        for (i, &v) in values.iter().enumerate() {
            if i > 0 {
                self.buf.push(b',');
            }
            self.buf.extend_from_slice(self.fmt.format_finite(v).as_bytes());
        }
        self.buf.push(b'\n');
    }

    /// Append raw text (a header line).
    pub fn text(&mut self, s: &str) {
        self.buf.extend_from_slice(s.as_bytes());
    }

    /// Move the buffered bytes to `sink` when more than 1 MiB (or `force`).
    pub fn drain_to(&mut self, sink: &mut Sink, force: bool) -> Result<()> {
        if force || self.buf.len() >= 1 << 20 {
            sink.write_all(&self.buf)?;
            self.buf.clear();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::parse_fast;
    use proptest::prelude::*;

    /// The fast path must give exactly `str::parse`'s (correctly rounded) value whenever it
    /// answers, and answer for the plain decimals people write.
    fn agrees(text: &str) -> Result<(), TestCaseError> {
        let std: f64 = text.parse().unwrap();
        if let Some(v) = parse_fast(text.as_bytes()) {
            prop_assert_eq!(v.to_bits(), std.to_bits(), "{}", text);
        }
        Ok(())
    }

    proptest! {
        #[test]
        fn fast_path_equals_std(x in -1e6..1e6f64, digits in 0usize..12) {
            agrees(&format!("{x:.digits$}"))?;
            agrees(&format!("{x:e}"))?;
            agrees(&format!("{x}"))?;
            prop_assert!(parse_fast(format!("{x:.6}").as_bytes()).is_some(), "plain decimals take the fast path");
        }

        #[test]
        fn fast_path_equals_std_on_small_and_large(m in 1u64..(1 << 53), e in -30i32..30) {
            agrees(&format!("{m}e{e}"))?;
            agrees(&format!("-{m}E{e:+}"))?;
        }
    }

    #[test]
    fn fast_path_declines_what_it_cannot_do_exactly() {
        for s in [
            "",
            "-",
            ".",
            "1e",
            "1e+",
            "inf",
            "NaN",
            "0x10",
            "1,5",
            "12345678901234567890123",
            "1e400",
            "1 2",
        ] {
            assert_eq!(parse_fast(s.as_bytes()), None, "{s:?}");
        }
        assert_eq!(parse_fast(b"-0").map(f64::to_bits), Some((-0.0f64).to_bits()));
        assert_eq!(parse_fast(b".5"), Some(0.5));
        assert_eq!(parse_fast(b"+3."), Some(3.0));
        assert_eq!(parse_fast(b"-110"), Some(-110.0));
    }
}
