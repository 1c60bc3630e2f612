//! Writing results without half-written output, and without losing anything that is not
//! a previous result: files go to a temporary sibling (created exclusively, with a random
//! name) and are renamed into place; an output directory is staged whole and renamed at
//! the end, so a failed run leaves the previous results (or nothing) behind. A directory
//! is replaced only when it is empty or holds [`MARKER`], which every output directory
//! gets; and never when it holds one of the run's inputs. The `check_out_*` functions
//! refuse a bad output path (exit 2, naming the flag) before any work is done.

use crate::failure::Failure;
use anyhow::{Context, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

/// The file that marks a directory as a hexabot output, safe to replace whole.
pub const MARKER: &str = ".hexabot-output";
/// What the marker says to whoever opens it.
const MARKER_TEXT: &str =
    "This directory was written by hexabot; the next run with the same --out replaces it whole.\n";

fn sibling(path: &Path, tag: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    parent_of(path).join(format!(".{name}.{tag}-{}", std::process::id()))
}

/// The directory holding `path` (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// `path` made absolute and free of `.`, `..` and symlinks as far as it exists (the
/// missing tail appended as given).
fn resolved(path: &Path) -> PathBuf {
    let absolute = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut existing = absolute.as_path();
    let mut tail = Vec::new();
    loop {
        if let Ok(real) = existing.canonicalize() {
            return tail.iter().rev().fold(real, |p: PathBuf, c| p.join(c));
        }
        match (existing.parent(), existing.file_name()) {
            (Some(parent), Some(name)) => {
                tail.push(name.to_os_string());
                existing = parent;
            }
            _ => return absolute,
        }
    }
}

/// Refuse (exit 2, naming `flag`) an output directory `dir` that cannot be replaced
/// safely: an existing file, the current directory or one above it, a directory holding
/// files that are not a previous hexabot output, or one that holds any of `inputs`.
/// Call before computing.
pub fn check_out_dir(flag: &str, dir: &Path, inputs: &[&Path]) -> Result<()> {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        crate::bad_input!("{flag} {shown}: exists and is not a directory; give a directory for the outputs");
    }
    let target = resolved(dir);
    let cwd = resolved(Path::new("."));
    if target.parent().is_none() || cwd.starts_with(&target) {
        crate::bad_input!(
            "{flag} {shown}: the output directory is replaced whole, and this one holds the current directory; give a new directory such as out/run"
        );
    }
    for input in inputs {
        if resolved(input).starts_with(&target) {
            crate::bad_input!(
                "{flag} {shown}: the output directory is replaced whole, and it holds the input {}; give another directory",
                input.display()
            );
        }
    }
    check_replaceable(flag, dir)
}

/// Refuse a directory that exists, is not empty and has no [`MARKER`].
fn check_replaceable(flag: &str, dir: &Path) -> Result<()> {
    let Ok(mut entries) = std::fs::read_dir(dir) else {
        return Ok(()); // missing: created by the run
    };
    if entries.next().is_none() || dir.join(MARKER).is_file() {
        return Ok(());
    }
    crate::bad_input!(
        "{flag} {}: the directory holds files that hexabot did not write (it has no {MARKER} marker) and would be replaced whole; give a new or empty directory",
        dir.display()
    )
}

/// Refuse (exit 2, naming `flag`) an output file path that cannot be written: a
/// directory, or a file in a directory that does not exist. Call before computing.
pub fn check_out_file(flag: &str, file: &Path) -> Result<()> {
    if file.is_dir() || file.file_name().is_none() {
        crate::bad_input!(
            "{flag} {}: is a directory; give a file name such as {}",
            file.display(),
            file.join("out.csv").display()
        );
    }
    let dir = parent_of(file);
    if !dir.is_dir() {
        crate::bad_input!(
            "{flag} {}: the directory {} does not exist",
            file.display(),
            dir.display()
        );
    }
    Ok(())
}

/// Write `bytes` to `path` atomically (temporary sibling, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut file = AtomicFile::create(path)?;
    file.write_all(bytes)?;
    file.commit()
}

/// An output directory being filled: files go to [`StagedDir::path`]; [`StagedDir::commit`]
/// moves the whole directory into place (replacing an earlier one). Dropped without
/// commit, the staging directory is removed.
#[derive(Debug)]
pub struct StagedDir {
    staging: PathBuf,
    target: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Start staging the directory `target` (refused when it holds files that are not a
    /// previous hexabot output, see [`check_out_dir`]); the staging directory gets the
    /// [`MARKER`].
    pub fn new(target: &Path) -> Result<Self> {
        if let Some(parent) = target.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
        }
        if target.exists() && !target.is_dir() {
            anyhow::bail!("{} exists and is not a directory", target.display());
        }
        check_replaceable("--out", target)?;
        let staging = sibling(target, "staging");
        if staging.exists() {
            std::fs::remove_dir_all(&staging).ok();
        }
        std::fs::create_dir(&staging).with_context(|| format!("cannot create {}", staging.display()))?;
        let staged = StagedDir {
            staging,
            target: target.to_path_buf(),
            committed: false,
        };
        write_atomic(&staged.file(MARKER), MARKER_TEXT.as_bytes())?;
        Ok(staged)
    }

    /// Where to write the files now.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// A file inside the staging directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// The final location.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Move the staged directory into place.
    pub fn commit(mut self) -> Result<PathBuf> {
        let old = sibling(&self.target, "old");
        if self.target.exists() {
            std::fs::rename(&self.target, &old)
                .with_context(|| format!("cannot move the previous {} aside", self.target.display()))?;
        }
        std::fs::rename(&self.staging, &self.target)
            .with_context(|| format!("cannot move results into {}", self.target.display()))?;
        if old.exists() {
            std::fs::remove_dir_all(&old).ok();
        }
        self.committed = true;
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// A file being written; visible at its path only after [`commit`](Self::commit). The
/// temporary (`.NAME.XXXXXX.tmp` beside the target, random, created exclusively so a
/// planted file or symlink is never followed) is removed on every failure and on drop.
pub struct AtomicFile {
    target: PathBuf,
    writer: Option<BufWriter<NamedTempFile>>,
}

impl AtomicFile {
    /// Start writing `target`.
    pub fn create(target: &Path) -> Result<Self> {
        let name = target
            .file_name()
            .ok_or_else(|| Failure::bad_input(format!("{}: not a file name", target.display())))?;
        let dir = parent_of(target);
        if !dir.is_dir() {
            crate::bad_input!("{}: the directory {} does not exist", target.display(), dir.display());
        }
        let prefix = format!(".{}.", name.to_string_lossy());
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".tmp");
        #[cfg(unix)]
        {
            // An ordinary file's permissions (0666 less the umask), not a temporary's 0600.
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(std::fs::Permissions::from_mode(0o666));
        }
        let file = builder
            .tempfile_in(dir)
            .map_err(|e| Failure::bad_input(format!("{}: cannot create the output file: {e}", target.display())))?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            writer: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// Where the bytes go until the commit.
    pub fn temp_path(&self) -> Option<&Path> {
        self.writer.as_ref().map(|w| w.get_ref().path())
    }

    /// Append bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let w = self.writer.as_mut().expect("not yet committed");
        w.write_all(bytes)
            .map_err(|e| anyhow::anyhow!("{}: write failed: {e}", self.target.display()))
    }

    /// Flush and rename the temporary file over the target (no fsync: the rename makes
    /// the file appear whole or not at all to other processes; durability across a power
    /// loss is not promised). On failure the temporary is removed.
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("not yet committed");
        let file = w.into_inner().map_err(|e| {
            let error = anyhow::anyhow!("{}: write failed: {}", self.target.display(), e.error());
            // Dropping the writer drops the temporary, which removes it; its buffer is
            // discarded, not flushed again.
            let (file, _unwritten) = e.into_inner().into_parts();
            drop(file);
            error
        })?;
        file.persist(&self.target).map(drop).map_err(|e| {
            anyhow::anyhow!(
                "{}: cannot move the finished file in place: {}",
                self.target.display(),
                e.error
            )
        })
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if let Some(w) = self.writer.take() {
            drop(w.into_parts()); // not committed: discard the buffer; the temporary is removed
        }
    }
}

#[cfg(test)]
mod tests {
    use super::AtomicFile;
    use std::path::PathBuf;

    fn fresh_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hexabot-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_file_planted_at_the_old_predictable_temporary_name_is_not_followed() {
        let dir = fresh_dir("planted");
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "keep me").unwrap();
        let target = dir.join("out.txt");
        #[cfg(unix)]
        std::os::unix::fs::symlink(&victim, dir.join(format!(".out.txt.tmp-{}", std::process::id()))).unwrap();
        super::write_atomic(&target, b"result").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "result");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn two_writers_of_one_target_have_their_own_temporaries() {
        let dir = fresh_dir("two");
        let target = dir.join("out.txt");
        let mut a = AtomicFile::create(&target).unwrap();
        let mut b = AtomicFile::create(&target).unwrap();
        assert_ne!(a.temp_path(), b.temp_path());
        a.write_all(b"first").unwrap();
        b.write_all(b"second").unwrap();
        a.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "first");
        b.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "second");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["out.txt"], "no temporary left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_uncommitted_file_leaves_no_temporary() {
        let dir = fresh_dir("dropped");
        let mut f = AtomicFile::create(&dir.join("out.txt")).unwrap();
        f.write_all(b"data").unwrap();
        let temp = f.temp_path().unwrap().to_path_buf();
        assert!(temp.exists());
        drop(f);
        assert!(!temp.exists(), "dropped uncommitted: the temporary is removed");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
