//! Shader-shaped Rust twins of the GPU kernels: each file has the name of its
//! `shaders/<name>.wgsl` twin and the same functions, evaluated with the same operations in the
//! same order (`crate::exact`), so the CPU and GPU records are bit-identical.

pub mod common;
pub mod coning;
pub mod cubic;
pub mod energy_sink;
pub mod penetration;
