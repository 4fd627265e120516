//! The CPU lane machinery: blocks of consecutive samples evaluated together in
//! columns, compiled for the widest vector unit the CPU has. Below the kernels (whose CPU fast
//! paths are written over it) and below the engine and the run (which drive it), so that both
//! call down into it.

mod block;
mod columns;
mod isa;
mod scratch;

pub use block::{LaneBlock, LaneColumns, MAX_LANE_INPUTS, with_simd};
pub use columns::{columns_to_records, records_to_columns};
pub use isa::{ISA_VAR, Isa, SimdTask, simd, with_cap};
pub use scratch::Scratch;
