//! Errors the command reports to its user: a kind (stable, for `--json`), a message
//! naming the file, field and value, and exit code 2.

use serde_json::{json, Value};
use std::fmt;

/// A user-facing failure with a stable `kind` and optional numeric details.
#[derive(Debug)]
pub struct Failure {
    /// Stable machine-readable kind, e.g. `bad_input`, `unreachable`, `not_converged`.
    pub kind: &'static str,
    /// Message for people.
    pub message: String,
    /// Extra fields for the JSON error object (numbers with their units).
    pub details: Value,
}

impl Failure {
    /// A failure of the given kind with a message and no extra details.
    pub fn new(kind: &'static str, message: impl Into<String>) -> Self {
        Failure {
            kind,
            message: message.into(),
            details: Value::Null,
        }
    }
    /// Bad input: a file, flag or value the command cannot use.
    pub fn bad_input(message: impl Into<String>) -> Self {
        Self::new("bad_input", message)
    }
    /// Attach details (a JSON object) for `--json` output.
    #[allow(dead_code)] // used by commands that report numeric failures
    pub fn with_details(mut self, details: Value) -> Self {
        self.details = details;
        self
    }
    /// The user's failure `err` is (exit 2): a [`Failure`], a file the readers refuse, or
    /// a scenario that does not run; any other error is given back (exit 1).
    pub fn of(err: anyhow::Error) -> Result<Failure, anyhow::Error> {
        use hexabot_formats::experiment::RunError;
        let err = match err.downcast::<Failure>() {
            Ok(f) => return Ok(f),
            Err(e) => e,
        };
        let err = match err.downcast::<hexabot_formats::FormatError>() {
            Ok(f) => return Ok(Failure::bad_input(f.to_string())),
            Err(e) => e,
        };
        match err.downcast::<RunError>() {
            Ok(RunError::Refused(f)) => Ok(Failure::bad_input(f.to_string())),
            Ok(RunError::Reference {
                kind,
                message,
                t,
                target,
                length_unit,
                reason,
            }) => Ok(Failure::new(kind, message)
                .with_details(json!({"t": t, "target": target, "length_unit": length_unit, "reason": reason}))),
            Err(e) => Err(e),
        }
    }

    /// The `{"error": {...}}` object printed with `--json`.
    pub fn to_json(&self) -> Value {
        let mut obj = json!({"kind": self.kind, "message": self.message});
        if let (Value::Object(extra), Value::Object(map)) = (&self.details, &mut obj) {
            for (k, v) in extra {
                map.insert(k.clone(), v.clone());
            }
        }
        json!({ "error": obj })
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for Failure {}

/// `return Err(Failure::bad_input(format!(...)).into())` in one line.
#[macro_export]
macro_rules! bad_input {
    ($($arg:tt)*) => {
        return Err($crate::failure::Failure::bad_input(format!($($arg)*)).into())
    };
}
