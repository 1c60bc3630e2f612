//! A CSV file read whole, its header cells split by `header.rs`: what the readers of the
//! command's own `samples.csv` files share. Columns are found by name; cells are read as
//! finite numbers; messages name the file, line and column.

use super::header::{self, Column};
use crate::failure::Failure;
use anyhow::Result;
use std::path::Path;

/// A header-named CSV table, read whole.
pub struct Table {
    /// The file's path as given, for messages.
    pub file: String,
    /// The header cells, split.
    pub headers: Vec<Column>,
    records: Vec<csv::StringRecord>,
}

impl Table {
    /// Read `path`; `what` says what the file is in the message when it cannot be read
    /// (e.g. "the replay's samples"). A malformed header or record is bad input.
    pub fn read(path: &Path, what: &str) -> Result<Table> {
        let file = path.display().to_string();
        let text = crate::input::read_bytes(path, what, crate::input::MAX_CSV_BYTES)?;
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .from_reader(text.as_slice());
        let headers = header::columns(
            reader
                .headers()
                .map_err(|e| Failure::bad_input(format!("{file}: header: {e}")))?
                .iter(),
        );
        let mut records = Vec::new();
        for (i, rec) in reader.records().enumerate() {
            // Line numbers in the file: the header is line 1.
            records.push(rec.map_err(|e| Failure::bad_input(format!("{file}: line {}: {e}", i + 2)))?);
        }
        Ok(Table { file, headers, records })
    }

    /// The first column whose name satisfies `pred`.
    pub fn position(&self, pred: &dyn Fn(&str) -> bool) -> Option<usize> {
        self.headers.iter().position(|c| pred(&c.name))
    }

    /// The column named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.position(&|n| n == name)
    }

    /// The records with their line numbers in the file.
    pub fn rows(&self) -> impl Iterator<Item = (usize, &csv::StringRecord)> {
        self.records.iter().enumerate().map(|(i, r)| (i + 2, r))
    }

    /// Cell `c` of the record `rec` at `line`, as a finite number.
    pub fn cell(&self, line: usize, rec: &csv::StringRecord, c: usize) -> Result<f64> {
        let s = rec.get(c).unwrap_or("");
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => crate::bad_input!(
                "{}: line {line}, column {} ('{}'): '{s}' is not a finite number",
                self.file,
                c + 1,
                self.headers[c].name
            ),
        }
    }

    /// Column `c` of every record as the sample times, s: non-decreasing, at least one.
    pub fn times(&self, c: usize) -> Result<Vec<f64>> {
        let mut t: Vec<f64> = Vec::with_capacity(self.records.len());
        for (line, rec) in self.rows() {
            let ti = self.cell(line, rec, c)?;
            if let Some(&prev) = t.last() {
                if ti < prev {
                    crate::bad_input!(
                        "{}: line {line}: t = {ti} s is before the previous sample's {prev} s",
                        self.file
                    );
                }
            }
            t.push(ti);
        }
        if t.is_empty() {
            crate::bad_input!("{}: no samples (only a header)", self.file);
        }
        Ok(t)
    }
}

/// `DIR/summary.json`, when present and valid JSON.
pub fn read_summary(dir: &Path) -> Option<serde_json::Value> {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
}
