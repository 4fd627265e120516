//! dispersion: Monte Carlo dispersion analyses of dual-spin spacecraft coning stability and of
//! rigid-sphere penetration, evaluated by twin kernels on the GPU (wgpu) and the CPU (rayon)
//! with bit-identical results. See ARCHITECTURE in the README for the data flow.

pub mod cli;
pub mod commands;
pub mod engine;
pub mod error;
pub mod exact;
pub mod kernels;
pub mod lanes;
pub mod methods;
pub mod model;
pub mod report;
pub mod run;
pub mod sampling;
pub mod shaders;
pub mod stats;
pub mod store;
pub mod study;
