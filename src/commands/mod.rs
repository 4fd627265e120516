//! The commands behind the CLI. This layer and the run store below it (`store`) are the ones
//! that touch the file system; this one alone the terminal. Everything below returns values.

pub mod adapters;
pub mod bench;
pub mod cases;
pub mod chart;
pub mod draw_bench;
pub mod eval;
pub mod merge;
pub mod penetration;
pub mod rare_bench;
pub mod report;
pub mod run;
pub mod sample;
pub mod signals;
pub mod simulate;
pub mod slurm;
pub mod store_bench;
pub mod table1;

use crate::error::{InputError, InputProblem};
use std::path::Path;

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
