//! Notes on standard error that never panic: `eprint!` panics when the write fails (a
//! closed pipe, a terminal gone), which would turn a finished run into exit code 101, or
//! leave the servos of `drive` in mid-walk. A note that cannot be written is dropped.

/// `eprint!` that drops a failed write instead of panicking.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($arg)*);
    }};
}

/// `eprintln!` that drops a failed write instead of panicking.
macro_rules! noteln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

pub(crate) use {note, noteln};
