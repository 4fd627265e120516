//! Exporters: each returns text or bytes; the command layer writes the files.

pub mod summary;
pub mod svg;
