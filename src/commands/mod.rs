//! The commands behind the CLI. This is the one layer that touches the file system and the
//! terminal; everything below it returns values.

pub mod bench;
pub mod chart;
pub mod eval;
pub mod penetration;
pub mod run;
pub mod signals;
pub mod simulate;
pub mod table1;

use crate::error::{InputError, InputProblem};
use std::path::Path;

/// Read a whole input file; an unreadable file is bad input (exit code 2).
pub fn read_input(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| {
        InputError::one(
            path.display().to_string(),
            InputProblem::new("(file)", path.display(), format!("cannot be read: {e}")),
        )
    })
}

/// Write `bytes` to `path` atomically (temporary file, then rename), so no half-written
/// output is ever left behind.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    use anyhow::Context;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("creating folder '{}'", dir.display()))?;
    }
    let tmp = path.with_extension("partial");
    let written = std::fs::write(&tmp, bytes)
        .with_context(|| format!("writing '{}'", tmp.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path).with_context(|| format!("renaming to '{}'", path.display()))
        });
    if written.is_err() {
        // Best effort: the error that matters is the one returned.
        let _ = std::fs::remove_file(&tmp);
    }
    written
}
