//! Sampling contract v3 in the tails: the counts and extremes of 2^28 normal draws against the
//! exact normal tail, the inverse CDF to its documented accuracy down to a tail mass of 1e-15
//! on both backends (through a probe kernel fed chosen Philox words), and CPU/GPU identity of
//! a study kernel over enough samples to take the rare refinement words.

mod common;

use dispersion::kernels::Kernel;
use dispersion::kernels::common::{KernelParams, sample_inputs_lanes};
use dispersion::sampling::dist::{Descriptor, Distribution, normal_cdf, sample};
use dispersion::sampling::philox::{draw, is_upper, key_of_seed, needs_refine, tail_mass};
use rayon::prelude::*;

/// Two-sided counts beyond `THRESHOLDS` standard deviations, and the largest `|z|`, of the
/// `2^28` standard normal draws of a study input (the kernels' lane sampler).
#[test]
fn tail_counts_of_2_28_draws_match_the_exact_normal_tail() {
    const N: u64 = 1 << 28;
    const THRESHOLDS: [f32; 5] = [4.0, 5.0, 5.4, 5.8, 6.2];
    const LANES: usize = 64;
    let dists = [Distribution::Normal { mean: 0.0, sd: 1.0 }.descriptor(0)];
    let kp = KernelParams::new(key_of_seed(2026), 0);
    let (counts, largest) = (0..N / LANES as u64)
        .into_par_iter()
        .fold(
            || ([0u64; 5], 0.0f32),
            |(mut counts, mut largest), block| {
                let mut x = [[0.0f32; LANES]; 1];
                sample_inputs_lanes(&kp, &dists, &[], &[], block * LANES as u64, &mut x);
                for z in x[0] {
                    let a = z.abs();
                    largest = largest.max(a);
                    for (c, k) in counts.iter_mut().zip(THRESHOLDS) {
                        *c += u64::from(a > k);
                    }
                }
                (counts, largest)
            },
        )
        .reduce(
            || ([0u64; 5], 0.0f32),
            |(a, la), (b, lb)| (std::array::from_fn(|i| a[i] + b[i]), la.max(lb)),
        );
    for (c, k) in counts.iter().zip(THRESHOLDS) {
        let expected = N as f64 * 2.0 * normal_cdf(-f64::from(k));
        let sd = expected.sqrt();
        eprintln!("beyond {k} sd: {c} draws, {expected:.1} expected");
        assert!(
            (*c as f64 - expected).abs() <= 4.0 * sd + 1.0,
            "beyond {k} sd: {c} draws, {expected:.1} expected (Poisson sd {sd:.1})"
        );
    }
    // Contract v2 cut every normal at 5.29 sd; 2^28 draws reach past 5.6 but (almost surely)
    // not past 7.
    eprintln!("largest |z| of 2^28 draws: {largest}");
    assert!(
        (5.6..7.0).contains(&largest),
        "largest |z| {largest} of 2^28 draws"
    );
}

/// The probe's WGSL: row `row` holds two Philox words as four 16-bit halves (exact in f32); its
/// record is the tail mass and each distribution's draw.
const TAIL_PROBE: &str = "
fn probe_word(i: u32) -> u32 {
    return (u32(given[i]) << 16u) | u32(given[i + 1u]);
}

fn probe(row: u32, base: u32) {
    let w = probe_word(row * 4u);
    let t = tail_mass(w, probe_word(row * 4u + 2u));
    records[base] = bitcast<u32>(t);
    for (var i = 0u; i < P.n_inputs; i++) {
        records[base + 1u + i] = bitcast<u32>(dist_sample(dists[i], t, is_upper(w)));
    }
}
";

/// The tail probe of `dists` at `words`, with its Rust twin.
fn tail_probe(
    dists: &[Distribution],
    words: &[(u32, u32)],
) -> common::probe::Probe<impl Fn(&[f32], &mut [u32]) + Sync> {
    let descriptors: Vec<Descriptor> = dists
        .iter()
        .enumerate()
        .map(|(i, d)| d.descriptor(i as u32))
        .collect();
    let halves = |w: u32| [(w >> 16) as f32, (w & 0xFFFF) as f32];
    let given = words
        .iter()
        .flat_map(|&(w, w2)| [halves(w), halves(w2)].concat())
        .collect();
    let twin = descriptors.clone();
    common::probe::Probe::new(
        "tail_probe",
        TAIL_PROBE,
        descriptors,
        given,
        4,
        move |g, out| {
            let word = |i: usize| ((g[i] as u32) << 16) | g[i + 1] as u32;
            let w = word(0);
            let t = tail_mass(w, word(2));
            out[0] = t.to_bits();
            for (o, d) in out[1..].iter_mut().zip(&twin) {
                *o = sample(d, t, is_upper(w)).to_bits();
            }
        },
    )
}

/// The words whose tail mass is nearest `t` from below, on the side `upper`.
fn words_of(t: f64, upper: bool) -> (u32, u32) {
    let v = (t * 2f64.powi(64)) as u128;
    let sign = if upper { 0x8000_0000 } else { 0 };
    (sign | (v >> 32) as u32, v as u32)
}

/// The f64 standard normal quantile of `t` (bisection on the f64 CDF).
fn quantile(t: f64) -> f64 {
    let (mut lo, mut hi) = (-40.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if normal_cdf(mid) < t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Tail masses from 1e-15 to 1/2 on both sides: the normal draw within 3e-7 relative of the
/// f64 quantile of its tail mass (the accuracy `inv_norm_cdf` documents), the tail mass
/// within f32 rounding of the words' exact value, every distribution bit-identical on the GPU.
#[test]
fn inverse_cdf_down_to_1e_15_on_both_backends() {
    let mut words = Vec::new();
    for k in 0..=150 {
        let t = 0.5 * 10f64.powf(-f64::from(k) * 0.1);
        for upper in [false, true] {
            words.push(words_of(t.max(1e-15), upper));
        }
    }
    // Either side of the refinement split.
    words.extend([
        (0x7FFF, 0xFFFF_FFFF),
        (0x8000, 0),
        (0x8000_7FFF, 1),
        (0x8000_8000, 7),
    ]);
    let dists = [
        Distribution::Normal { mean: 0.0, sd: 1.0 },
        Distribution::Uniform {
            min: -1.0,
            max: 3.0,
        },
        Distribution::LogNormal {
            mu: 0.5,
            sigma: 0.3,
        },
        Distribution::TruncatedNormal {
            mean: 1.0,
            sd: 2.0,
            min: -3.0,
            max: f64::INFINITY,
        },
        Distribution::TruncatedNormal {
            mean: 0.0,
            sd: 1.0,
            min: 6.0,
            max: 9.0,
        },
        Distribution::Triangular {
            min: 0.0,
            mode: 1.0,
            max: 4.0,
        },
    ];
    let probe = tail_probe(&dists, &words);
    let n = words.len() as u64;
    let mut cpu = vec![0u32; n as usize * probe.record_words()];
    dispersion::engine::cpu::CpuBackend::new(None).eval(&probe, 0, n, &mut cpu);
    let mut worst = 0.0f64;
    for (rec, &(w, w2)) in cpu.chunks_exact(probe.record_words()).zip(&words) {
        let t = f64::from(f32::from_bits(rec[0]));
        let m = u64::from(w & 0x7FFF_FFFF);
        let exact = if needs_refine(w) {
            ((m << 32) as f64 + f64::from(w2) + 0.5) * 2f64.powi(-64)
        } else {
            (m as f64 + 0.5) * 2f64.powi(-32)
        };
        assert!(
            (t - exact).abs() <= exact * 2f64.powi(-23),
            "words {w:#x} {w2:#x}: tail mass {t:e}, exact {exact:e}"
        );
        let want = if is_upper(w) {
            -quantile(t)
        } else {
            quantile(t)
        };
        let z = f64::from(f32::from_bits(rec[1]));
        if want != 0.0 {
            let e = ((z - want) / want).abs();
            worst = worst.max(e);
            assert!(
                e < 3e-7,
                "tail mass {t:e}: z {z}, want {want}, relative error {e:.2e}"
            );
        }
    }
    eprintln!("normal quantile, tail masses 1e-15..1/2: worst relative error {worst:.2e}");
    assert!(worst > 0.0, "the comparison ran");
    let columns = [
        "t",
        "normal",
        "uniform",
        "lognormal",
        "trunc",
        "trunc_far",
        "triangular",
    ];
    if let Some(c) = common::twin_parity(&probe, 0, n, &columns) {
        assert_eq!(c, cpu, "the parity run's CPU records");
    }
}

/// A study kernel over 2^18 samples and 11 dispersed inputs, where about 44 input words take
/// their refinement word (probability 2^-16 each): CPU and GPU records bit-identical.
#[test]
fn refined_draws_cpu_gpu_identical() {
    let kernel = common::physical_sink();
    let n = 1u64 << 18;
    // The key of `common::physical_sink`; its fixed inputs are slots 4 and 5.
    let key = [1, 0];
    let refined = (0..n)
        .map(|i| {
            (0..13u32)
                .filter(|&s| {
                    s != 4 && s != 5 && needs_refine(draw(key, i, s / 4, 0)[(s % 4) as usize])
                })
                .count()
        })
        .sum::<usize>();
    eprintln!("{refined} refined input words in {n} samples");
    assert!(refined > 10, "the run takes refinement words: {refined}");
    common::twin_parity(&kernel, 0, n, &[]);
}
