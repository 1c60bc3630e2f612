//! Output files written atomically: into a temporary file beside the target, renamed over
//! it only when everything was written. A failure (or a panic) leaves no half-written file:
//! the temporary file is removed when the writer is dropped without [`AtomicFile::commit`].

use crate::failure::Failure;
use anyhow::Result;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file being written; visible at its path only after [`commit`](Self::commit).
pub struct AtomicFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Start writing `target` (through `.NAME.tmp-PID` in the same directory).
    pub fn create(target: &Path) -> Result<Self> {
        let name = target
            .file_name()
            .ok_or_else(|| Failure::bad_input(format!("{}: not a file name", target.display())))?;
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !dir.is_dir() {
            crate::bad_input!("{}: the directory {} does not exist", target.display(), dir.display());
        }
        let temp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
        let file = File::create(&temp)
            .map_err(|e| Failure::bad_input(format!("{}: cannot create the output file: {e}", target.display())))?;
        Ok(AtomicFile {
            target: target.to_path_buf(),
            temp,
            writer: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// Append bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<()> {
        let w = self.writer.as_mut().expect("not yet committed");
        w.write_all(bytes)
            .map_err(|e| anyhow::anyhow!("{}: write failed: {e}", self.target.display()))
    }

    /// Flush and rename the temporary file over the target (no fsync: the rename makes
    /// the file appear whole or not at all to other processes; durability across a power
    /// loss is not promised).
    pub fn commit(mut self) -> Result<()> {
        let w = self.writer.take().expect("not yet committed");
        let file = w
            .into_inner()
            .map_err(|e| anyhow::anyhow!("{}: write failed: {}", self.target.display(), e.error()))?;
        drop(file);
        std::fs::rename(&self.temp, &self.target).map_err(|e| {
            let _ = std::fs::remove_file(&self.temp);
            anyhow::anyhow!("{}: cannot move the finished file in place: {e}", self.target.display())
        })
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp); // not committed: leave nothing behind
        }
    }
}
