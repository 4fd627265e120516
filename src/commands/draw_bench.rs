//! The sampling table of `dispersion bench`: the inputs of the default study drawn alone, with
//! the v2 uniform and with each v3 design, in one run, and what the v3 draw costs the
//! closed-form kernel.
//!
//! The v2 row is a reference kept here only: v2's 24-bit uniform `((w >> 8) | 1) 2^-24` fed
//! to the v3 transforms at `(min(u, 1 - u), u > 1/2)`, so that it differs from the v3 Monte
//! Carlo row exactly by what v3 changed in a draw (the tail mass, its refinement test and the
//! rare refinement word).

use crate::exact::consts::TWO_M24;
use crate::kernels::common::{KernelParams, sample_inputs_lanes};
use crate::kernels::energy_sink::MAX_INPUTS;
use crate::sampling::dist::{Descriptor, sample_lanes};
use crate::sampling::philox::draw;
use crate::study::{DEFAULT_STUDY, Overrides, parse};
use rayon::prelude::*;
use std::time::Instant;

/// The draws timed, by name: the v2 reference and the three v3 designs.
const VARIANTS: [(&str, &str); 4] = [
    ("v2 uniform", "mc"),
    ("v3", "mc"),
    ("v3", "lhs"),
    ("v3", "sobol"),
];

/// The v2 draws of `L` samples from `first` (see the module comment), inlined into the
/// vector-width task as `sample_inputs_lanes` is.
#[inline(always)]
fn v2_inputs_lanes<const L: usize>(
    kp: &KernelParams,
    dists: &[Descriptor],
    first: u64,
    x: &mut [[f32; L]],
) {
    let mut words = [[0u32; L]; 4];
    let mut block = u32::MAX;
    for (xp, d) in x.iter_mut().zip(dists) {
        let b = d.slot / 4;
        if b != block {
            for (l, _) in xp.iter().enumerate() {
                for (k, w) in draw(kp.key, first + l as u64, b, kp.stream)
                    .into_iter()
                    .enumerate()
                {
                    words[k][l] = w;
                }
            }
            block = b;
        }
        let u = words[(d.slot % 4) as usize].map(|w| ((w >> 8) | 1) as i32 as f32 * TWO_M24);
        let t = u.map(|u| if u > 0.5 { 1.0 - u } else { u });
        let upper = u.map(|u| if u > 0.5 { u32::MAX } else { 0 });
        sample_lanes(d, &t, &upper, xp);
    }
}

/// Samples per task: the run's statistics sub-block.
const CHUNK: u64 = 2048;

/// The draws of one chunk of samples, compiled for the CPU's vector width as the kernels are;
/// the sum of the draws' bits keeps the work alive.
struct Draws<'a> {
    kp: &'a KernelParams,
    dists: &'a [Descriptor],
    first: u64,
    v2: bool,
}

impl crate::lanes::SimdTask for Draws<'_> {
    type Output = u64;
    #[inline(always)]
    fn run<const BLOCK: usize, const SET: usize>(self) -> u64 {
        let mut buf = [[0.0f32; BLOCK]; MAX_INPUTS];
        let x = &mut buf[..self.dists.len()];
        let mut sum = 0u64;
        for b in (self.first..self.first + CHUNK).step_by(BLOCK) {
            if self.v2 {
                v2_inputs_lanes(self.kp, self.dists, b, x);
            } else {
                sample_inputs_lanes(self.kp, self.dists, &[], &[], b, x);
            }
            sum += x
                .iter()
                .flatten()
                .map(|v| u64::from(v.to_bits()))
                .sum::<u64>();
        }
        sum
    }
}

/// Seconds to draw the inputs of `samples` samples (a whole number of chunks) of `kp`'s study
/// on the current pool, the v2 reference when `v2`.
fn time_draws(kp: &KernelParams, dists: &[Descriptor], samples: u64, v2: bool) -> (f64, u64) {
    let t = Instant::now();
    let sum = (0..samples / CHUNK)
        .into_par_iter()
        .map(|c| {
            crate::lanes::simd(Draws {
                kp,
                dists,
                first: c * CHUNK,
                v2,
            })
        })
        .sum();
    (t.elapsed().as_secs_f64(), sum)
}

/// The sampling table for `requested` samples on `threads` threads, each figure the fastest of
/// `repeat`, and the closed-form kernel's cost of v3 (`kernel_seconds`: the kernel row's time
/// for `requested` samples).
pub fn draw_table(
    requested: u64,
    threads: usize,
    repeat: u32,
    kernel_seconds: f64,
) -> anyhow::Result<String> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let mut lines = vec![
        "| draws | design | threads | samples | seconds | samples/s | ratio to v2 |".to_string(),
        "|---|---|---|---|---|---|---|".to_string(),
    ];
    // Whole chunks, at least one: the samples timed (and shown).
    let samples = requested.div_ceil(CHUNK) * CHUNK;
    let mut secs = Vec::new();
    for (draws, design) in VARIANTS {
        let text = format!("design = \"{design}\"\n{DEFAULT_STUDY}");
        let ov = Overrides {
            samples: Some(samples.min(crate::sampling::design::MAX_DESIGN_SAMPLES)),
            ..Overrides::default()
        };
        let study = parse(&text, "bench study", &ov)?;
        let k = crate::run::dualspin_kernel(&study);
        let v2 = draws.starts_with("v2");
        let s = (0..repeat)
            .map(|_| pool.install(|| time_draws(&k.kp, &k.dists, samples, v2)).0)
            .fold(f64::INFINITY, f64::min);
        secs.push(s);
        lines.push(format!(
            "| {draws} | {design} | {threads} | {samples} | {s:.3} | {:.3e} | {:.2} |",
            samples as f64 / s,
            secs[0] / s
        ));
    }
    let k = kernel_seconds;
    let extra = (secs[1] - secs[0]) * requested as f64 / samples as f64;
    lines.push(format!(
        "\nclosed-form dualspin kernel, {threads} thread(s), {requested} samples: {k:.3} s with \
         v3 draws, {:.3} s with v2's (the kernel less the draws' difference, {extra:+.3} s): v3 \
         runs at {:.2} of v2's throughput",
        k - extra,
        (k - extra) / k
    ));
    Ok(lines.join("\n"))
}
