//! The one grammar of a CSV header cell the command writes and reads: `NAME [UNIT]`
//! (`q1 [rad]`, `det_j [mm^3]`, `tau1 [N·m]`) or a bare `NAME` (`near_singular`).
//! Spaces around the name and inside the brackets are ignored; a UTF-8 byte-order mark
//! before the first cell is dropped (spreadsheets write one).

/// One header cell split into its column name and unit (`""` when it has none).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// The name, e.g. `det_j`.
    pub name: String,
    /// The unit as written, e.g. `mm^3`; empty for a bare name.
    pub unit: String,
}

/// The UTF-8 byte-order mark as a `char`.
const BOM: char = '\u{feff}';

/// `NAME [UNIT]` → (`NAME`, `UNIT`); `NAME` (or anything not ending in `]`) → (`NAME`, ``).
pub fn split(cell: &str) -> (&str, &str) {
    let cell = cell.trim_start_matches(BOM).trim();
    match (cell.find('['), cell.ends_with(']')) {
        (Some(open), true) => (cell[..open].trim(), cell[open + 1..cell.len() - 1].trim()),
        _ => (cell, ""),
    }
}

/// Every cell of a header record, split.
pub fn columns<'a>(cells: impl IntoIterator<Item = &'a str>) -> Vec<Column> {
    cells
        .into_iter()
        .map(|c| {
            let (name, unit) = split(c);
            Column {
                name: name.to_string(),
                unit: unit.to_string(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::split;

    #[test]
    fn cells_split_into_name_and_unit() {
        assert_eq!(split(" q1 [rad] "), ("q1", "rad"));
        assert_eq!(split("det_j [mm^3]"), ("det_j", "mm^3"));
        assert_eq!(split("q1[ deg ]"), ("q1", "deg"));
        assert_eq!(split("t"), ("t", ""));
        assert_eq!(split("odd [x"), ("odd [x", ""));
        assert_eq!(split("\u{feff}t [s]"), ("t", "s"));
    }
}
