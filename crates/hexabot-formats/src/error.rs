//! The readers' one error type: what was wrong (the file, the field and the value as
//! written) and the message the command prints.

use std::fmt;

/// A file the readers cannot use. Its `Display` is the whole message, which starts with
/// the file (its path, or the name of an embedded file).
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// The file holds something the reader refuses.
    #[error("{message}")]
    BadInput {
        /// The file: its path as given, or e.g. `embedded scenario seed-a70 (scenarios/seed-a70.toml)`.
        file: String,
        /// The field as a TOML path, e.g. `frame[2].d`, `controller.gain`; empty when the
        /// fault is the file as a whole.
        field: String,
        /// The value as written (in the file's units); empty when the field is missing.
        value: String,
        /// The message.
        message: String,
    },
    /// The file cannot be opened or read.
    #[error("{context}{file}: cannot read {what}: {source}")]
    Read {
        /// Where the file was named (e.g. `robot.toml: leg 2 (id = 'lm'): file: `), or empty.
        context: String,
        /// The path as given.
        file: String,
        /// What the file is, e.g. `leg file`.
        what: String,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
}

impl FormatError {
    /// A refusal of `value` in `field` of `file`, with its message.
    pub fn bad(file: &str, field: &str, value: impl fmt::Display, message: String) -> Self {
        FormatError::BadInput {
            file: file.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            message,
        }
    }

    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            FormatError::BadInput { file, .. } | FormatError::Read { file, .. } => file,
        }
    }

    /// The field (a TOML path), empty when none.
    pub fn field(&self) -> &str {
        match self {
            FormatError::BadInput { field, .. } => field,
            FormatError::Read { .. } => "",
        }
    }

    /// The value as written, empty when none.
    pub fn value(&self) -> &str {
        match self {
            FormatError::BadInput { value, .. } => value,
            FormatError::Read { .. } => "",
        }
    }

    /// The same error with `prefix` (e.g. `scenario.toml: leg = "x.toml": `) before its
    /// message; the file, field and value stay those of the fault.
    pub fn within(self, prefix: &str) -> Self {
        match self {
            FormatError::BadInput {
                file,
                field,
                value,
                message,
            } => FormatError::BadInput {
                file,
                field,
                value,
                message: format!("{prefix}{message}"),
            },
            FormatError::Read {
                context,
                file,
                what,
                source,
            } => FormatError::Read {
                context: format!("{prefix}{context}"),
                file,
                what,
                source,
            },
        }
    }
}

/// `return Err(FormatError::bad(file, field, value, format!(...)))` in one line.
#[macro_export]
#[doc(hidden)]
macro_rules! bad {
    ($file:expr, $field:expr, $value:expr, $($fmt:tt)*) => {
        return Err($crate::error::FormatError::bad(&$file, &$field, &$value, format!($($fmt)*)))
    };
}

/// A TOML parser's error in `text` from `source`: the parser's message (cut and stripped
/// of controls), the field it names or the key on the line it points at, and the text
/// it points at.
pub fn toml_error(source: &str, text: &str, e: &toml::de::Error) -> FormatError {
    let message = format!("{source}: {}", crate::input::quote_message(&e.to_string()));
    let span = e.span().filter(|s| {
        s.start <= s.end && s.end <= text.len() && text.is_char_boundary(s.start) && text.is_char_boundary(s.end)
    });
    let pointed = span.clone().map(|s| text[s].trim()).unwrap_or("");
    let table = span.clone().map(|s| table_at(text, s.start)).unwrap_or_default();
    let named = backticked(e.message());
    let (field, value) = match (named, span) {
        // unknown, missing or duplicate field: the parser names it
        (Some(name), _) => {
            let value = if pointed == name { "" } else { pointed };
            (join(&table, name), value.to_string())
        }
        // a bad value: the key before `=` on its line
        (None, Some(s)) => {
            let line_start = text[..s.start].rfind('\n').map_or(0, |i| i + 1);
            let before = &text[line_start..s.start];
            match before.find('=') {
                Some(eq) => (join(&table, before[..eq].trim()), pointed.to_string()),
                None => (table, pointed.to_string()),
            }
        }
        (None, None) => (String::new(), String::new()),
    };
    FormatError::BadInput {
        file: source.to_string(),
        field,
        value: crate::input::quote_message(&value),
        message,
    }
}

/// `table.key`, or `key` at the top level.
fn join(table: &str, key: &str) -> String {
    if table.is_empty() {
        key.to_string()
    } else {
        format!("{table}.{key}")
    }
}

/// The field a parser's message names (`unknown field `foo``, `missing field `foo``,
/// `duplicate field `foo``).
fn backticked(message: &str) -> Option<&str> {
    let start = message.find("field `")? + "field `".len();
    let len = message[start..].find('`')?;
    Some(&message[start..start + len]).filter(|n| !n.is_empty())
}

/// The `[table]` or `[[table]]` header in force at byte `at` of `text` (empty: the top).
fn table_at(text: &str, at: usize) -> String {
    text[..at]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| {
            let l = l.split('#').next().unwrap_or("").trim();
            l.trim_start_matches('[').trim_end_matches(']').trim().to_string()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)] // read by serde only
    struct T {
        a: f64,
        #[serde(default)]
        s: Option<S>,
    }
    #[derive(serde::Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct S {
        b: String,
    }

    fn err(text: &str) -> FormatError {
        let e = toml::from_str::<T>(text).unwrap_err();
        toml_error("f.toml", text, &e)
    }

    #[test]
    fn parser_errors_name_the_field_and_value() {
        let e = err("a = 1\nzz = 3\n");
        assert_eq!((e.file(), e.field()), ("f.toml", "zz"), "{e}");
        let e = err("a = \"one\"\n");
        assert_eq!((e.field(), e.value()), ("a", "\"one\""), "{e}");
        let e = err("a = 1\n[s]\nb = 2\n");
        assert_eq!((e.field(), e.value()), ("s.b", "2"), "{e}");
        let e = err("a = 1\n[s]\nc = 2\n");
        assert_eq!(e.field(), "s.c", "{e}");
        assert!(e.to_string().starts_with("f.toml: "), "{e}");
    }
}
