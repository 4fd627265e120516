//! The one place that writes output files: each appears whole or not at all, so no output is
//! ever left half-written.

use anyhow::Context;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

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
    /// Left in place when dropped uncommitted: a run's samples.csv, which a resume continues.
    keep: bool,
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
                let tmp = Self::partial_path(path);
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
            keep: false,
        })
    }

    /// The temporary file of `dest`: where its bytes are until [`Self::commit`].
    pub fn partial_path(dest: &Path) -> PathBuf {
        dest.with_extension("partial")
    }

    /// Continue the output for `dest` from its first `len` bytes, taken from its temporary file
    /// or, if there is none, from `dest` itself (moved back to the temporary name): what a
    /// resumed run does with the samples.csv it was writing. Kept when dropped.
    pub fn resume(dest: &Path, len: u64) -> anyhow::Result<Self> {
        let tmp = Self::partial_path(dest);
        if !tmp.exists() {
            std::fs::rename(dest, &tmp).with_context(|| {
                format!("moving '{}' back to '{}'", dest.display(), tmp.display())
            })?;
        }
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .open(&tmp)
            .with_context(|| format!("opening '{}'", tmp.display()))?;
        let have = file.metadata()?.len();
        anyhow::ensure!(
            have >= len,
            "'{}' holds {have} bytes, fewer than the {len} of the checkpoint",
            tmp.display()
        );
        file.set_len(len)
            .and_then(|()| file.seek(std::io::SeekFrom::End(0)).map(drop))
            .with_context(|| format!("cutting '{}' to {len} bytes", tmp.display()))?;
        Ok(Self {
            file: std::io::BufWriter::with_capacity(1 << 16, file),
            tmp,
            dest: Some(dest.to_path_buf()),
            renamed: false,
            keep: true,
        })
    }

    /// Keep the temporary file when dropped uncommitted (a run's samples.csv).
    pub fn kept(mut self) -> Self {
        self.keep = true;
        self
    }

    /// Flush everything written to the disk (a checkpoint's point of no loss).
    pub fn sync(&mut self) -> std::io::Result<()> {
        self.file.flush()?;
        self.file.get_ref().sync_data()
    }

    /// Append `bytes`.
    pub fn append(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        self.file
            .write_all(bytes)
            .with_context(|| format!("writing '{}'", self.tmp.display()))
    }

    /// Put the output in place: rename it to its destination or copy it to standard output.
    pub fn commit(self) -> anyhow::Result<()> {
        self.commit_with(false)
    }

    /// [`Self::commit`], the bytes put on the disk before the rename: a crash of the machine
    /// never leaves a named, empty file (a checkpoint's state).
    pub fn commit_durable(self) -> anyhow::Result<()> {
        self.commit_with(true)
    }

    fn commit_with(mut self, durable: bool) -> anyhow::Result<()> {
        self.file
            .flush()
            .with_context(|| format!("writing '{}'", self.tmp.display()))?;
        match &self.dest {
            Some(path) => {
                if durable {
                    self.file
                        .get_ref()
                        .sync_data()
                        .with_context(|| format!("writing '{}'", self.tmp.display()))?;
                }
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

/// For writers that stream into the output (samples.csv); errors come back unwrapped, for the
/// caller to give context.
impl Write for PendingOutput {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.file.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl crate::report::samples_csv::SyncWrite for PendingOutput {
    fn sync(&mut self) -> std::io::Result<()> {
        PendingOutput::sync(self)
    }
}

impl Drop for PendingOutput {
    fn drop(&mut self) {
        if !self.renamed && !self.keep {
            // Best effort: the error that matters is the one returned.
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Write `bytes` to `path` atomically (temporary file, then rename), so no half-written
/// output is ever left behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let mut out = PendingOutput::create(Some(path))?;
    out.append(bytes)?;
    out.commit()
}
