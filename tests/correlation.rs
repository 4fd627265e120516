//! Correlated inputs (`[correlation]`, a Gaussian copula): the sample Pearson matrix of the
//! normal scores and the Spearman matrix of 10^6 draws within 0.005 of their targets, every
//! marginal still the study's (Kolmogorov-Smirnov against its exact CDF), the inputs outside
//! the copula drawn exactly as without it, and CPU and GPU records identical for every study
//! model, the normal tail and the score transforms included.

mod common;

use dispersion::kernels::Kernel;
use dispersion::kernels::common::{KernelParams, sample_inputs, sample_inputs_lanes};
use dispersion::run::{dualspin_kernel, spec_of};
use dispersion::sampling::copula::spearman_of_pearson;
use dispersion::sampling::dist::{Descriptor, Distribution, normal_tail, sample, sample_score};
use dispersion::sampling::philox::{draw, is_upper, needs_refine, tail_mass};
use dispersion::sampling::special::normal_quantile;
use dispersion::study::{Overrides, Study, parse};
use rayon::prelude::*;

/// Six dispersed groups of five marginal kinds (uniform, truncated normal, normal, lognormal,
/// triangular), three fixed ones.
const GROUPS: &str = r#"
name = "correlated groups"
samples = 1000
seed = 77
[inputs]
alpha = { dist = "uniform", min = 0.85, max = 1.9 }
beta1 = 0.8
beta2 = { dist = "truncated_normal", mean = 0.6, sd = 0.05, min = 0.5, max = 0.7 }
rho = { dist = "normal", mean = 0.0, sd = 0.5 }
sigma = { dist = "lognormal", mu = 1.0, sigma = 0.4 }
eta = { dist = "triangular", min = 1.0, mode = 2.0, max = 4.0 }
r = { dist = "uniform", min = 0.0, max = 1.0 }
"#;

/// The pairs of [`GROUPS`] (a tree of pairs, so positive definite either way they are read).
const PAIRS: [(&str, &str, f64); 6] = [
    ("alpha", "beta2", 0.5),
    ("alpha", "rho", -0.5),
    ("rho", "sigma", 0.6),
    ("sigma", "eta", -0.4),
    ("eta", "r", 0.5),
    ("beta2", "eta", 0.3),
];

/// The dispersed slots of [`GROUPS`] and their names.
const DISPERSED: [(usize, &str); 6] = [
    (0, "alpha"),
    (2, "beta2"),
    (3, "rho"),
    (4, "sigma"),
    (5, "eta"),
    (6, "r"),
];

fn study(text: &str) -> Study {
    parse(text, "test study", &Overrides::default()).expect("a valid study")
}

fn correlated_groups(method: &str) -> Study {
    let pairs: Vec<String> = PAIRS
        .iter()
        .map(|(a, b, r)| format!("[\"{a}\", \"{b}\", {r}]"))
        .collect();
    study(&format!(
        "{GROUPS}[correlation]\nmethod = \"{method}\"\npairs = [{}]\n",
        pairs.join(", ")
    ))
}

/// Samples per block of the lane sampler here.
const LANES: usize = 64;

/// The inputs of samples `0..n` (the kernels' lane sampler), input-major.
fn draws(kp: &KernelParams, dists: &[Descriptor], copula: &[Descriptor], n: u64) -> Vec<Vec<f32>> {
    let blocks: Vec<Vec<[f32; LANES]>> = (0..n / LANES as u64)
        .into_par_iter()
        .map(|b| {
            let mut x = vec![[0.0f32; LANES]; dists.len()];
            sample_inputs_lanes(kp, dists, copula, &[], b * LANES as u64, &mut x);
            x
        })
        .collect();
    (0..dists.len())
        .map(|p| blocks.iter().flat_map(|x| x[p]).collect())
        .collect()
}

/// Pearson correlation of two columns.
fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// Ranks 0..n of a column (ties broken by position: f32 values of 10^6 draws repeat a few
/// times, which moves a rank correlation by far less than the tolerance).
fn ranks(x: &[f32]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&i, &j| x[i].total_cmp(&x[j]).then(i.cmp(&j)));
    let mut r = vec![0.0; x.len()];
    for (k, &i) in order.iter().enumerate() {
        r[i] = k as f64;
    }
    r
}

/// Kolmogorov-Smirnov statistic of `x` against `d`'s exact CDF.
fn ks(x: &[f32], d: &Distribution) -> f64 {
    let mut v: Vec<f64> = x.iter().map(|&v| f64::from(v)).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    v.iter().enumerate().fold(0.0, |m: f64, (i, &x)| {
        let f = d.cdf(x);
        m.max((f - i as f64 / n).abs())
            .max(((i + 1) as f64 / n - f).abs())
    })
}

/// The normal score of a draw from its exact marginal CDF (f64), kept finite at the ends.
fn score(d: &Distribution, x: f32) -> f64 {
    let p = d.cdf(f64::from(x));
    normal_quantile(p.clamp(2f64.powi(-70), 1.0 - 2f64.powi(-53)))
}

/// The target of pair (a, b) as written, 0 for a pair not listed.
fn written(a: &str, b: &str) -> f64 {
    PAIRS
        .iter()
        .find(|(x, y, _)| (*x, *y) == (a, b) || (*y, *x) == (a, b))
        .map_or(0.0, |p| p.2)
}

/// 10^6 draws of the correlated groups, read as Pearson correlations of the normal scores and
/// as Spearman correlations: both sample matrices within 0.005 of the targets, unlisted pairs
/// at 0, and every marginal the study's (KS at significance 1e-4).
#[test]
fn a_million_draws_have_the_target_correlations_and_the_exact_marginals() {
    const N: u64 = 1 << 20;
    for method in ["pearson", "spearman"] {
        let s = correlated_groups(method);
        let k = dualspin_kernel(&s);
        let x = draws(&k.kp, &k.dists, &k.copula, N);
        let inputs = s.inputs();
        let scores: Vec<Vec<f64>> = DISPERSED
            .iter()
            .map(|&(p, _)| x[p].iter().map(|&v| score(&inputs[p].dist, v)).collect())
            .collect();
        let rank: Vec<Vec<f64>> = DISPERSED.iter().map(|&(p, _)| ranks(&x[p])).collect();
        let mut worst = (0.0f64, 0.0f64);
        for i in 0..DISPERSED.len() {
            for j in i + 1..DISPERSED.len() {
                let (a, b) = (DISPERSED[i].1, DISPERSED[j].1);
                let r = written(a, b);
                let (want_p, want_s) = match method {
                    "pearson" => (r, spearman_of_pearson(r)),
                    _ => (dispersion::sampling::copula::pearson_of_spearman(r), r),
                };
                let got_p = pearson(&scores[i], &scores[j]);
                let got_s = pearson(&rank[i], &rank[j]);
                worst = (
                    worst.0.max((got_p - want_p).abs()),
                    worst.1.max((got_s - want_s).abs()),
                );
                assert!(
                    (got_p - want_p).abs() < 0.005 && (got_s - want_s).abs() < 0.005,
                    "{method} ({a}, {b}): Pearson of the scores {got_p:.4} (want {want_p:.4}), \
                     Spearman {got_s:.4} (want {want_s:.4})"
                );
            }
        }
        eprintln!(
            "{method}: worst deviation of the Pearson matrix {:.4}, of the Spearman matrix {:.4}",
            worst.0, worst.1
        );
        for &(p, name) in &DISPERSED {
            let d = ks(&x[p], &inputs[p].dist);
            let limit = 2.2 / (N as f64).sqrt() + 1e-6;
            assert!(d < limit, "{method}: KS of {name} {d:.2e} >= {limit:.2e}");
        }
    }
}

/// Without a copula every input is the v3 draw of its own word; with one, the inputs outside
/// it keep those bits, and the scalar sampler gives the lanes' bits.
#[test]
fn inputs_outside_the_copula_draw_exactly_as_without_it() {
    let plain = dualspin_kernel(&study(GROUPS));
    let text = format!("{GROUPS}[correlation]\npairs = [[\"alpha\", \"r\", 0.7]]\n");
    let corr = dualspin_kernel(&study(&text));
    assert!(
        plain.copula.is_empty() && corr.copula.len() == 4,
        "copula records"
    );
    let n = 1u64 << 16;
    let (xp, xc) = (
        draws(&plain.kp, &plain.dists, &[], n),
        draws(&corr.kp, &corr.dists, &corr.copula, n),
    );
    let mut refined = 0;
    for i in 0..n {
        let mut scalar = [0.0f32; 9];
        sample_inputs(&corr.kp, &corr.dists, &corr.copula, &[], i, &mut scalar);
        for (p, d) in plain.dists.iter().enumerate() {
            let s = d.slot;
            let w = draw(plain.kp.key, i, s / 4, 0)[(s % 4) as usize];
            let w2 = if needs_refine(w) {
                refined += 1;
                draw(plain.kp.key, i, s / 4, 1 << 31)[(s % 4) as usize]
            } else {
                0
            };
            let own = sample(d, tail_mass(w, w2), is_upper(w));
            let i = i as usize;
            assert_eq!(xp[p][i].to_bits(), own.to_bits(), "sample {i} input {p}");
            assert_eq!(scalar[p].to_bits(), xc[p][i].to_bits(), "scalar vs lanes");
            if p != 0 && p != 6 {
                assert_eq!(xc[p][i].to_bits(), own.to_bits(), "sample {i} input {p}");
            }
        }
    }
    assert!(refined > 0, "refined words taken");
}

/// The probe's WGSL: row `row` is a score z; its record is the normal tail of |z| and each
/// distribution's value at z.
const SCORE_PROBE: &str = "
fn probe(row: u32, base: u32) {
    let z = given[row];
    records[base] = bitcast<u32>(normal_tail(abs(z)));
    for (var i = 0u; i < P.n_inputs; i++) {
        records[base + 1u + i] = bitcast<u32>(dist_score(dists[i], z));
    }
}
";

/// The normal tail and the score transforms of every marginal kind, fed chosen scores from
/// 0 to beyond the clamp on both sides: the GPU's bits are the CPU's.
#[test]
fn normal_tail_and_score_transforms_are_identical_on_the_gpu() {
    let dists: Vec<Descriptor> = [
        Distribution::Normal { mean: 1.0, sd: 2.0 },
        Distribution::LogNormal {
            mu: 0.5,
            sigma: 0.3,
        },
        Distribution::Uniform {
            min: -1.0,
            max: 3.0,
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
    ]
    .iter()
    .enumerate()
    .map(|(i, d)| d.descriptor(i as u32))
    .collect();
    let mut given: Vec<f32> = (0..=4000).map(|i| i as f32 * 2.5e-3 - 5.0).collect();
    given.extend((0..=600).map(|i| 5.0 + i as f32 * 0.0125));
    given.extend((0..=600).map(|i| -5.0 - i as f32 * 0.0125));
    given.extend([0.0, -0.0, 9.155, -9.155, 9.5, 12.0, -30.0, 1e-30, -1e-30]);
    let twin = dists.clone();
    let probe = common::probe::Probe::new(
        "score_probe",
        SCORE_PROBE,
        dists,
        given,
        1,
        move |g, out| {
            let z = g[0];
            out[0] = normal_tail(z.abs()).to_bits();
            for (o, d) in out[1..].iter_mut().zip(&twin) {
                *o = sample_score(d, z).to_bits();
            }
        },
    );
    common::twin_parity(
        &probe,
        0,
        probe.samples(),
        &[
            "tail",
            "normal",
            "lognormal",
            "uniform",
            "trunc",
            "trunc_far",
            "triangular",
        ],
    );
}

/// The studies of every closed-form model with correlated inputs of four marginal kinds (the
/// penetration one ships its Hugoniot pairs): 2^18 samples, where correlated words take their
/// refinement word, CPU and GPU records bit-identical.
#[test]
fn correlated_studies_are_cpu_gpu_identical() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/studies");
    let read = |f: &str| std::fs::read_to_string(format!("{dir}/{f}")).expect("study file");
    let extra = "\n[correlation]\npairs = [[\"k\", \"c\", 0.6], [\"A1\", \"A2\", 0.5], [\"a\", \"b\", -0.7], [\"Omega\", \"r\", 0.4], [\"B1\", \"k\", -0.3]]\n";
    let n = 1u64 << 18;
    for file in [
        "dualspin_default.toml",
        "dualspin_linear.toml",
        "penetration_steel_2024.toml",
    ] {
        let text = if file.starts_with("dualspin") {
            format!("{}{extra}", read(file))
        } else {
            read(file)
        };
        let s = study(&text);
        let copula = s
            .correlation()
            .expect("correlated")
            .copula()
            .inputs()
            .to_vec();
        let key = dispersion::sampling::philox::key_of_seed(s.seed());
        let refined: usize = (0..n)
            .map(|i| {
                copula
                    .iter()
                    .filter(|&&p| needs_refine(draw(key, i, p as u32 / 4, 0)[p % 4]))
                    .count()
            })
            .sum();
        assert!(refined > 0, "{file}: the run takes refinement words");
        let spec = spec_of(&s).expect("spec");
        let kernels = spec.eval.kernels();
        common::twin_parity(kernels[0], 0, n, &[]);
    }
}

/// The simulated model draws through the energy-sink kernel: a correlated simulated study's
/// samples.csv is the same file on both backends.
#[test]
fn a_correlated_simulated_study_is_byte_identical_across_backends() {
    if common::gpu().is_none() {
        return;
    }
    let text = format!(
        "{}\n[correlation]\npairs = [[\"k\", \"c\", 0.6], [\"Omega\", \"r\", 0.4]]\n",
        common::shipped_study("dualspin_sim")
    );
    let files = common::samples_csv_on_both_backends(&text, 256);
    assert!(files[0] == files[1], "CPU and GPU samples.csv differ");
}
