//! A column of a `samples.csv` the project writes: its name, its unit, and how its
//! numbers are printed, so that the command's writer and the Python package's arrays
//! share one list.

/// How a column's values are printed in the CSV (the Python package hands out the numbers
/// themselves; flags as booleans).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// The shortest text that reads back exactly; exponent form below 1e-4 and from 1e15.
    Shortest,
    /// The shortest text that reads back exactly, never in exponent form.
    Plain,
    /// Fixed decimals (the walk's columns).
    Fixed(usize),
    /// A count (an integer).
    Count,
    /// A flag, 1 or 0; the text says what 1 and 0 mean.
    Flag(&'static str),
}

/// One column: `NAME [UNIT]` in the header, or `NAME` when the unit is empty.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Column {
    /// The name, e.g. `det_j`.
    pub name: String,
    /// The unit, e.g. `mm^3`; empty for flags, counts and ratios.
    pub unit: String,
    /// How its values are printed.
    pub style: Style,
}

impl Column {
    /// A number column.
    pub fn number(name: impl Into<String>, unit: impl Into<String>, style: Style) -> Self {
        Column {
            name: name.into(),
            unit: unit.into(),
            style,
        }
    }

    /// A flag column (no unit).
    pub fn flag(name: impl Into<String>, meaning: &'static str) -> Self {
        Column {
            name: name.into(),
            unit: String::new(),
            style: Style::Flag(meaning),
        }
    }

    /// The header cell, in the grammar of [`crate::header`].
    pub fn header(&self) -> String {
        if self.unit.is_empty() {
            self.name.clone()
        } else {
            format!("{} [{}]", self.name, self.unit)
        }
    }

    /// `v` as this column prints it.
    pub fn format(&self, v: f64) -> String {
        match self.style {
            Style::Shortest if v != 0.0 && (v.abs() < 1e-4 || v.abs() >= 1e15) => format!("{v:e}"),
            Style::Shortest | Style::Plain => format!("{v}"),
            Style::Fixed(decimals) => format!("{v:.decimals$}"),
            Style::Count => format!("{v:.0}"),
            Style::Flag(_) => u8::from(v != 0.0).to_string(),
        }
    }
}

/// The header line of `columns`, comma-separated, without a newline.
pub fn header_line(columns: &[Column]) -> String {
    columns.iter().map(Column::header).collect::<Vec<_>>().join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_read_back_through_the_header_grammar() {
        let c = Column::number("det_j", "mm^3", Style::Shortest);
        assert_eq!(crate::header::split(&c.header()), ("det_j", "mm^3"));
        let f = Column::flag("stopped", "1 stopped");
        assert_eq!(crate::header::split(&f.header()), ("stopped", ""));
    }

    #[test]
    fn numbers_print_as_their_style_says() {
        let c = |style| Column::number("x", "", style);
        assert_eq!(c(Style::Shortest).format(1.5e-5), "1.5e-5");
        assert_eq!(c(Style::Shortest).format(0.25), "0.25");
        assert_eq!(c(Style::Plain).format(1.5e-5), "0.000015");
        assert_eq!(c(Style::Fixed(3)).format(0.25), "0.250");
        assert_eq!(c(Style::Count).format(4.0), "4");
        assert_eq!(Column::flag("f", "").format(1.0), "1");
        // the shortest form reads back bit for bit
        for v in [0.1 + 0.2, 1.0 / 3.0, 6.02e23, -2.5e-300] {
            assert_eq!(
                c(Style::Shortest).format(v).parse::<f64>().unwrap().to_bits(),
                v.to_bits()
            );
        }
    }
}
