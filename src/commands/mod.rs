//! The commands behind the CLI. This is the one layer that touches the file system and the
//! terminal; everything below it returns values.

pub mod bench;
pub mod cases;
pub mod chart;
pub mod eval;
pub mod penetration;
pub mod run;
pub mod signals;
pub mod simulate;
pub mod table1;

use crate::error::{InputError, InputProblem};
use anyhow::Context;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

/// An input that cannot be opened or read: bad input (exit code 2).
fn unreadable(path: &Path, e: std::io::Error) -> InputError {
    InputError::one(
        path.display().to_string(),
        InputProblem::new("(file)", path.display(), format!("cannot be read: {e}")),
    )
}

/// Read a whole input file; an unreadable file is bad input (exit code 2).
pub fn read_input(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| unreadable(path, e))
}

/// Open an input file to read as a stream; one that cannot be opened is bad input.
pub fn open_input(path: &Path) -> Result<std::fs::File, InputError> {
    std::fs::File::open(path).map_err(|e| unreadable(path, e))
}

/// An output that appears whole or not at all. It is written to a temporary file (beside the
/// destination, or in the temporary folder for standard output) that only [`Self::commit`]
/// renames into place or copies to standard output; dropped before that, it is removed. So
/// output too big to hold in memory can be written as it is computed, and still never be left
/// half-written or be written at all when a later row turns out to be bad.
pub struct PendingOutput {
    file: std::io::BufWriter<std::fs::File>,
    tmp: PathBuf,
    dest: Option<PathBuf>,
    renamed: bool,
}

impl PendingOutput {
    /// Start the output for `dest`, or for standard output when `None`.
    pub fn create(dest: Option<&Path>) -> anyhow::Result<Self> {
        let (tmp, file) = match dest {
            Some(path) => {
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir)
                        .with_context(|| format!("creating folder '{}'", dir.display()))?;
                }
                let tmp = path.with_extension("partial");
                let file = std::fs::File::create(&tmp);
                (tmp, file)
            }
            None => {
                let nanos = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.subsec_nanos());
                let name = format!("dispersion-{}-{nanos}.partial", std::process::id());
                let tmp = std::env::temp_dir().join(name);
                // New and readable: it is read back for standard output.
                let file = std::fs::OpenOptions::new()
                    .read(true)
                    .write(true)
                    .create_new(true)
                    .open(&tmp);
                (tmp, file)
            }
        };
        let file = file.with_context(|| format!("creating '{}'", tmp.display()))?;
        Ok(Self {
            file: std::io::BufWriter::with_capacity(1 << 16, file),
            tmp,
            dest: dest.map(Path::to_path_buf),
            renamed: false,
        })
    }

    /// Append `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        self.file
            .write_all(bytes)
            .with_context(|| format!("writing '{}'", self.tmp.display()))
    }

    /// Put the output in place: rename it to its destination or copy it to standard output.
    pub fn commit(mut self) -> anyhow::Result<()> {
        self.file
            .flush()
            .with_context(|| format!("writing '{}'", self.tmp.display()))?;
        match &self.dest {
            Some(path) => {
                std::fs::rename(&self.tmp, path)
                    .with_context(|| format!("renaming to '{}'", path.display()))?;
                self.renamed = true;
            }
            None => {
                let file = self.file.get_mut();
                file.seek(std::io::SeekFrom::Start(0))
                    .with_context(|| format!("reading '{}'", self.tmp.display()))?;
                // Unwrapped, so that a closed pipe is still recognised as one.
                std::io::copy(file, &mut std::io::stdout().lock())?;
            }
        }
        Ok(())
    }
}

impl Drop for PendingOutput {
    fn drop(&mut self) {
        if !self.renamed {
            // Best effort: the error that matters is the one returned.
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Write `bytes` to `path` atomically (temporary file, then rename), so no half-written
/// output is ever left behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut out = PendingOutput::create(Some(path))?;
    out.write(bytes)?;
    out.commit()
}
