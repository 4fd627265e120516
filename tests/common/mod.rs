//! Shared helpers of the integration tests: GPU gating and small builders.
#![allow(dead_code, reason = "each test binary uses a different subset")]

use dispersion::engine::{AdapterPolicy, GpuContext};

/// The GPU context for twin tests, per `DISPERSION_GPU_TESTS` = require | auto | skip
/// (default: require when `CI` is set, auto otherwise). `None` means "skip", said loudly.
pub fn gpu() -> Option<GpuContext> {
    let mode = std::env::var("DISPERSION_GPU_TESTS").unwrap_or_else(|_| {
        if std::env::var_os("CI").is_some() {
            "require"
        } else {
            "auto"
        }
        .into()
    });
    if mode == "skip" {
        eprintln!("skipped: DISPERSION_GPU_TESTS=skip");
        return None;
    }
    match GpuContext::new(AdapterPolicy::Any) {
        Ok(ctx) => {
            eprintln!("GPU adapter: {:?}", ctx.description());
            Some(ctx)
        }
        Err(e) if mode == "require" => panic!("DISPERSION_GPU_TESTS=require but no GPU: {e}"),
        Err(e) => {
            eprintln!("skipped: no adapter ({e})");
            None
        }
    }
}

/// Position and values of the first differing word, for diagnosis.
pub fn first_difference(a: &[u32], b: &[u32], words: usize) -> Option<String> {
    let pos = a.iter().zip(b).position(|(x, y)| x != y)?;
    let n_diff = a.iter().zip(b).filter(|(x, y)| x != y).count();
    Some(format!(
        "{n_diff} words differ; first: sample {} word {}: {:#010x} ({}) vs {:#010x} ({})",
        pos / words,
        pos % words,
        a[pos],
        f32::from_bits(a[pos]),
        b[pos],
        f32::from_bits(b[pos])
    ))
}
