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
//! Records are split by the `csv` crate and numbers read by `str::parse` (correctly
//! rounded); they are written with `zmij` (Żmij) (shortest representation that reads back
//! exactly). The header cells follow the one grammar of `header.rs`.

use super::header;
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

/// Read and check a batch CSV of joint configurations for `leg`; every error names the
/// file, line and column.
pub fn read(path: &Path, leg: &LoadedLeg) -> Result<JointTable> {
    let bytes = crate::input::read_bytes(path, "the input CSV", crate::input::MAX_CSV_BYTES)?;
    parse(&bytes, &path.display().to_string(), leg)
}

/// The unit of joint `j`'s column from its header cell, or the message naming what it
/// should be.
fn input_column_unit(leg: &LoadedLeg, j: usize, cell: &str) -> std::result::Result<ColumnUnit, String> {
    let model = &leg.model;
    let name = format!("q{}", j + 1);
    let (cell_name, unit) = header::split(cell);
    let kind = model.joint(j).joint;
    let unit = match (kind, cell_name == name, unit) {
        (_, false, _) => None,
        (JointKind::Prismatic, _, "mm") => Some(ColumnUnit::Length(LengthUnit::Mm)),
        (JointKind::Prismatic, _, "m") => Some(ColumnUnit::Length(LengthUnit::M)),
        (JointKind::Prismatic, _, _) => None,
        (_, _, "rad") => Some(ColumnUnit::Angle(AngleUnit::Rad)),
        (_, _, "deg") => Some(ColumnUnit::Angle(AngleUnit::Deg)),
        _ => None,
    };
    unit.ok_or_else(|| {
        let allowed = if kind == JointKind::Prismatic {
            format!("'{name} [mm]' or '{name} [m]'")
        } else {
            format!("'{name} [rad]' or '{name} [deg]'")
        };
        format!(
            "header '{}': expected {allowed} (joint {} '{}' is {})",
            cell.trim_start_matches('\u{feff}').trim(),
            j + 1,
            model.joint(j).name,
            kind.as_str()
        )
    })
}

/// [`read`] on bytes already in memory; `source` names them in messages.
///
/// The `csv` crate splits the records (quotes, `\r\n`, a byte-order mark, empty lines);
/// each field, trimmed, is read by `str::parse::<f64>` (correctly rounded).
pub fn parse(bytes: &[u8], source: &str, leg: &LoadedLeg) -> Result<JointTable> {
    let model = &leg.model;
    let dof = model.dof();
    let expected_header = (0..dof)
        .map(|j| match model.joint(j).joint {
            JointKind::Prismatic => format!("q{} [mm|m]", j + 1),
            _ => format!("q{} [rad|deg]", j + 1),
        })
        .collect::<Vec<_>>()
        .join(",");
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .buffer_capacity(1 << 16)
        .from_reader(bytes);
    let mut record = csv::ByteRecord::new();
    let line_of = |r: &csv::ByteRecord| r.position().map_or(0, |p| p.line());
    let read_record = |reader: &mut csv::Reader<&[u8]>, record: &mut csv::ByteRecord| {
        reader
            .read_byte_record(record)
            .map_err(|e| Failure::bad_input(format!("{source}: {e}")))
    };
    // header
    loop {
        if !read_record(&mut reader, &mut record)? {
            crate::bad_input!(
                "{source}: the input CSV is empty: expected a header such as {expected_header}, then one configuration per line"
            );
        }
        if !is_blank(&record) {
            break;
        }
    }
    let header_line = line_of(&record);
    if record.len() != dof {
        crate::bad_input!(
            "{source}: line {header_line}: the header has {} columns, but leg '{}' has {dof} joints: expected {expected_header}",
            record.len(),
            model.name()
        );
    }
    let mut units = Vec::with_capacity(dof);
    for (j, field) in record.iter().enumerate() {
        match input_column_unit(leg, j, &String::from_utf8_lossy(field)) {
            Ok(u) => units.push(u),
            Err(why) => crate::bad_input!("{source}: line {header_line}, column {}: {why}", j + 1),
        }
    }
    // rows
    let mut values = Vec::with_capacity(bytes.len() / (8 * dof.max(1)) * dof);
    let limits: Vec<_> = (0..dof).map(|j| model.joint(j).limits).collect();
    while read_record(&mut reader, &mut record)? {
        if is_blank(&record) {
            continue;
        }
        let n = line_of(&record);
        if record.len() != dof {
            crate::bad_input!(
                "{source}: line {n}: expected {dof} values (one per joint), found {}",
                record.len()
            );
        }
        for (j, field) in record.iter().enumerate() {
            let unit = units[j];
            let text = field.trim_ascii();
            let at = || format!("{source}: line {n}, column {} (q{} [{}])", j + 1, j + 1, unit.as_str());
            let parsed = std::str::from_utf8(text).ok().and_then(|s| s.parse::<f64>().ok());
            let v = match parsed {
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
    }
    Ok(JointTable { dof, values })
}

/// A record of one empty or all-space field: a blank line, skipped.
fn is_blank(record: &csv::ByteRecord) -> bool {
    record.len() == 1 && record[0].trim_ascii().is_empty()
}

/// What each output row holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchKind {
    /// `x, y, z` of the foot in frame 0 (the leg's length unit).
    Foot,
    /// The 3×n position Jacobian row-major (`J11 … J3n`), then det J when n = 3.
    Jacobian,
}

/// Unit of Jacobian column j: `mm/rad` for a revolute joint, `1` for a prismatic one.
fn jacobian_column_unit(leg: &LoadedLeg, j: usize) -> String {
    match leg.model.joint(j).joint {
        JointKind::Prismatic => "1".into(),
        _ => format!("{}/rad", leg.length_unit.as_str()),
    }
}

/// The CSV header line for `kind`.
pub fn header(leg: &LoadedLeg, kind: BatchKind) -> String {
    let u = leg.length_unit.as_str();
    let n = leg.model.dof();
    match kind {
        BatchKind::Foot => format!("x [{u}],y [{u}],z [{u}]\n"),
        BatchKind::Jacobian => {
            let mut cols: Vec<String> = (0..3)
                .flat_map(|r| (0..n).map(move |c| (r, c)))
                .map(|(r, c)| format!("J{}{} [{}]", r + 1, c + 1, jacobian_column_unit(leg, c)))
                .collect();
            if n == 3 {
                let revolute = (0..n)
                    .filter(|&j| leg.model.joint(j).joint != JointKind::Prismatic)
                    .count();
                let unit = match revolute {
                    0 => "1".to_string(),
                    1 => u.to_string(),
                    k => format!("{u}^{k}"),
                };
                cols.push(format!("det [{unit}]"));
            }
            cols.join(",") + "\n"
        }
    }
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
