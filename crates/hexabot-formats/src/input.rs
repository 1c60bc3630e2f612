//! Reading the user's input files: bounded in size, a UTF-8 byte-order mark accepted, and
//! messages that quote the file without flooding the terminal.
//!
//! Every file the command reads goes through [`read_text`] with the cap of its kind, so a
//! path such as `/dev/zero` or a runaway file is refused with the cap in the message
//! instead of being read until memory runs out.

use crate::FormatError;
use std::io::Read;
use std::path::Path;

/// Largest leg, robot or scenario file (TOML) the command reads, bytes (4 MiB: the
/// largest real one is a few kilobytes).
pub const MAX_TOML_BYTES: u64 = 4 << 20;

/// Largest CSV input (batch `--input`, a replayed or plotted `samples.csv`), bytes (1 GiB:
/// about 15 million rows of joint values).
pub const MAX_CSV_BYTES: u64 = 1 << 30;

/// Longest line of a file quoted in an error message, characters; longer ones are cut.
pub const MAX_QUOTED_LINE: usize = 160;

/// The text of `path`, a `what` (e.g. "leg file") of at most `cap` bytes, without a
/// leading UTF-8 byte-order mark. Errors are bad input naming the path and the cap.
pub fn read_text(path: &Path, what: &str, cap: u64) -> Result<String, FormatError> {
    let bytes = read_bytes(path, what, cap)?;
    let file = path.display().to_string();
    let text = String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        FormatError::bad(
            &file,
            "",
            format!("byte {offset}"),
            format!("{file}: cannot read {what}: not UTF-8 text (invalid byte at offset {offset})"),
        )
    })?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// The bytes of `path`, a `what` of at most `cap` bytes; see [`read_text`].
pub fn read_bytes(path: &Path, what: &str, cap: u64) -> Result<Vec<u8>, FormatError> {
    let name = path.display().to_string();
    let cannot = |source: std::io::Error| FormatError::Read {
        context: String::new(),
        file: name.clone(),
        what: what.to_string(),
        source,
    };
    let file = std::fs::File::open(path).map_err(cannot)?;
    if file.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(FormatError::bad(
            &name,
            "",
            "",
            format!("{name}: cannot read {what}: it is a directory"),
        ));
    }
    let mut bytes = Vec::new();
    file.take(cap + 1).read_to_end(&mut bytes).map_err(cannot)?;
    if bytes.len() as u64 > cap {
        return Err(FormatError::bad(
            &name,
            "",
            format!("more than {cap} bytes"),
            format!(
                "{name}: {what} larger than {} (the limit for a {what}); is it the right file?",
                human_bytes(cap)
            ),
        ));
    }
    Ok(bytes)
}

/// `n` bytes in words, e.g. `4 MiB`.
pub fn human_bytes(n: u64) -> String {
    const UNITS: [(u64, &str); 3] = [(1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")];
    for (size, unit) in UNITS {
        if n >= size && n.is_multiple_of(size) {
            return format!("{} {unit}", n / size);
        }
    }
    format!("{n} bytes")
}

/// A parser's message made safe to print: every line cut to [`MAX_QUOTED_LINE`]
/// characters, control characters (other than newlines and tabs) shown as `\u{…}`.
pub fn quote_message(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(4096));
    for (i, line) in message.trim_end().lines().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        let mut chars = line.chars();
        let kept: String = chars.by_ref().take(MAX_QUOTED_LINE).collect();
        out.push_str(&escape_controls(&kept));
        if chars.next().is_some() {
            out.push_str(" …");
        }
    }
    out
}

/// `s` with control characters other than `\n` and `\t` (and Unicode bidi controls)
/// written as `\u{…}`, so that text taken from a file cannot drive the terminal.
pub fn escape_controls(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if is_unsafe_char(c) {
            out.push_str(&format!("\\u{{{:x}}}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

/// Control characters and the Unicode bidirectional overrides, which reorder what a
/// terminal shows.
pub fn is_unsafe_char(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t') || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// Check a name taken from a file (a leg, frame, joint or robot name): no control
/// characters. `file` and `field` name where it is, `at` says so in the message.
pub fn check_name(file: &str, field: &str, at: &str, name: &str) -> Result<(), FormatError> {
    if let Some(c) = name.chars().find(|&c| is_unsafe_char(c) || c == '\n' || c == '\t') {
        let shown = escape_controls(&name.replace(['\n', '\t'], " "));
        return Err(FormatError::bad(
            file,
            field,
            &shown,
            format!(
                "{at}: the name \"{shown}\" holds the control character U+{:04X}: names are printed and exported, use printable characters",
                c as u32
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const LINE_CAP_SLACK: usize = 4; // the " …" marker and a newline

    #[test]
    fn dev_zero_is_refused_with_the_cap() {
        let cap = 1 << 16;
        let err = read_text(Path::new("/dev/zero"), "leg file", cap).unwrap_err();
        assert!(
            err.to_string().contains("/dev/zero") && err.to_string().contains("64 KiB"),
            "{err}"
        );
    }

    #[test]
    fn bom_is_dropped_and_non_utf8_named() {
        let dir = std::env::temp_dir().join(format!("hexabot-input-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bom.toml");
        std::fs::write(&p, b"\xef\xbb\xbfname = 1\n").unwrap();
        assert_eq!(read_text(&p, "leg file", MAX_TOML_BYTES).unwrap(), "name = 1\n");
        std::fs::write(&p, b"name = \xff\n").unwrap();
        let err = read_text(&p, "leg file", MAX_TOML_BYTES).unwrap_err();
        assert!(err.to_string().contains("offset 7"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn quoted_lines_are_cut_and_controls_escaped() {
        let long = "x".repeat(50_000);
        let q = quote_message(&format!("error at\n{long}\n\u{1b}[2J"));
        assert!(q.lines().all(|l| l.chars().count() <= MAX_QUOTED_LINE + LINE_CAP_SLACK));
        assert!(!q.contains('\u{1b}') && q.contains("\\u{1b}[2J"));
    }

    #[test]
    fn names_with_controls_are_refused() {
        assert!(check_name("f", "name", "f: name", "coxa <b>&\"").is_ok());
        let err = check_name("f", "name", "f: name", "a\u{1b}[2Jb")
            .unwrap_err()
            .to_string();
        assert!(err.to_string().contains("U+001B") && !err.to_string().contains('\u{1b}'));
    }
}
