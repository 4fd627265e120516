//! `dispersion adapters`: the GPU adapters of this machine, numbered as `--adapter` counts.

use crate::engine::GpuContext;
use std::io::Write;

/// Print the adapters; returns the exit code.
pub fn adapters_command() -> anyhow::Result<i32> {
    let adapters = GpuContext::adapters();
    let mut out = std::io::stdout().lock();
    if adapters.is_empty() {
        writeln!(out, "no GPU adapter found (runs use the CPU)")?;
    }
    for (i, a) in adapters.iter().enumerate() {
        writeln!(
            out,
            "{i}: {} ({}, {}, {})",
            a.name, a.device_type, a.backend, a.driver
        )?;
    }
    Ok(0)
}
