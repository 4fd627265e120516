//! The energy-sink model against independently computed values: the `analytic` block of every
//! golden case, the paper's Table 1 rows, an f64 reference, and a study whose failure
//! probability is known in closed form. Also the invariances of the determinism contract.

mod common;

use dispersion::engine::cpu::CpuBackend;
use dispersion::kernels::Kernel;
use dispersion::kernels::common::KernelParams;
use dispersion::kernels::energy_sink::{
    EnergySinkConsts, EnergySinkKernel, FORM_GROUPS, FORM_PHYSICAL_IJ, N_OUTPUTS, flags,
};
use dispersion::model::dualspin::energy_sink as es;
use dispersion::model::dualspin::eom::Groups;
use dispersion::model::dualspin::inputs::{Form, derive};
use dispersion::sampling::dist::Distribution as D;

const TABLE1: &str = include_str!("data/table1_paper.csv");

/// Relative tolerance of the f32 kernel: a dozen roundings of 2^-24 each, with margin.
const F32_REL: f64 = 4e-6;

fn groups_consts() -> EnergySinkConsts {
    EnergySinkConsts {
        form: FORM_GROUPS,
        t0: 0.0,
        t_max: 0.0,
        allow_r: 0,
    }
}

/// Evaluate rows of (alpha, beta1, beta2, rho, sigma, eta, r, omega, gamma) with the batch
/// kernel on the CPU, and on the GPU when one is available (asserting identical words).
fn eval_rows(rows: &[[f64; 9]]) -> Vec<Vec<u32>> {
    let given: Vec<f32> = rows.iter().flat_map(|r| r.map(|x| x as f32)).collect();
    let k = EnergySinkKernel::batch(groups_consts(), 9, given);
    let (w, n) = (k.record_words(), rows.len() as u64);
    let cpu = common::twin_parity(&k, 0, n, &[]).unwrap_or_else(|| {
        let mut cpu = vec![0u32; rows.len() * w];
        CpuBackend::new(None).eval(&k, 0, n, &mut cpu);
        cpu
    });
    cpu.chunks(w).map(<[u32]>::to_vec).collect()
}

fn out(rec: &[u32], j: usize) -> f64 {
    f64::from(f32::from_bits(rec[9 + j]))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    a == b || (a - b).abs() <= rel * b.abs()
}

#[test]
fn golden_analytic_blocks() {
    let cases = &*common::golden::CASES;
    let rows: Vec<[f64; 9]> = cases
        .iter()
        .map(|c| {
            let g = &c.groups;
            [
                g.alpha, g.beta1, g.beta2, g.rho, g.sigma, g.eta, g.r, 1.0, g.gamma,
            ]
        })
        .collect();
    let recs = eval_rows(&rows);
    for (c, rec) in cases.iter().zip(&recs) {
        let (id, g) = (&c.id, &c.groups);
        let want = [
            ("lambda", 8, c.lambda, es::lambda(g)),
            ("Lambda", 9, c.cap_lambda, es::cap_lambda(g)),
            ("T", 10, c.t_eq5, es::time_constant(g)),
            ("Tmin", 12, c.t_min_eq8, es::t_abs_min(g)),
            ("P", 13, c.p_eq27, es::period(g)),
        ];
        for (name, j, golden, reference) in want {
            assert!(
                close(reference, golden, 1e-12),
                "{id} {name}: f64 reference {reference} vs golden {golden}"
            );
            assert!(
                close(out(rec, j), golden, F32_REL),
                "{id} {name}: kernel {} vs golden {golden}",
                out(rec, j)
            );
        }
        let stable = rec[9 + N_OUTPUTS - 1] & flags::STABLE != 0;
        assert_eq!(stable, c.eq6_stable, "{id}: Eq. 6 flag");
    }
}

#[test]
fn table1_rows_and_optimal_damping() {
    let mut rows = Vec::new();
    let mut optimal = Vec::new();
    for line in TABLE1.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let num = |i: usize| c[i].parse::<f64>().expect("number");
        // alpha of configuration 1 is missing from the source text: 0.9 (see docs/dualspin.md).
        let alpha = if c[1].is_empty() { 0.9 } else { num(1) };
        rows.push([
            alpha,
            num(2),
            num(3),
            num(4),
            num(6),
            num(7),
            num(5),
            1.0,
            0.0,
        ]);
        optimal.push(c[8] == "true");
    }
    let recs = eval_rows(&rows);
    for ((row, rec), opt) in rows.iter().zip(&recs).zip(optimal) {
        let sg = Groups {
            alpha: row[0],
            beta1: row[1],
            beta2: row[2],
            gamma: row[8],
            rho: row[3],
            r: row[6],
            sigma: row[4],
            eta: row[5],
        };
        let t = es::time_constant(&sg);
        assert!(
            close(out(rec, 10), t, F32_REL),
            "Eq. 5 for {row:?}: {} vs {t}",
            out(rec, 10)
        );
        assert!(
            close(out(rec, 13), es::period(&sg), F32_REL),
            "Eq. 27 for {row:?}"
        );
        // "Optimal" eta minimizes |T| (Eq. 8): the paper's eta is rounded to 3 digits.
        if opt {
            assert!(
                close(es::t_abs_min(&sg), t, 2e-3),
                "optimal eta gives |T|min for {row:?}"
            );
            assert!(
                close(es::eta_optimal(&sg), row[5], 1e-2),
                "eta = sigma/|lambda| for {row:?}"
            );
        } else {
            assert!(
                t > es::t_abs_min(&sg) * 1.01,
                "non-optimal eta gives |T| > |T|min for {row:?}"
            );
        }
    }
}

#[test]
fn dissipation_and_sigma_min_by_hand() {
    // G02 by hand: lambda = 0.8, Lambda = -0.32, sigma = 3, eta = 3.75.
    // Eq. 29: eta lambda^2 Lambda^2 / (sigma^2 + eta^2 lambda^2) = 0.24576 / 18 = 0.013653...
    let k = EnergySinkKernel::batch(
        EnergySinkConsts {
            form: FORM_GROUPS,
            t0: 100.0,
            t_max: 0.0,
            allow_r: 0,
        },
        9,
        vec![0.9, 0.8, 0.6, 0.0, 3.0, 3.75, 0.0, 1.0, 0.0],
    );
    let mut rec = vec![0u32; k.record_words()];
    k.eval_cpu(0, &mut rec);
    assert!(
        close(out(&rec, 14), 0.24576 / 18.0, F32_REL),
        "Eq. 29 coefficient {}",
        out(&rec, 14)
    );
    // sigma_min = 1/2 Lambda^2 |T0 (alpha rho + beta1)| = 0.5 * 0.1024 * 80 = 4.096.
    assert!(
        close(out(&rec, 15), 4.096, F32_REL),
        "sigma_min {}",
        out(&rec, 15)
    );
}

#[test]
fn degenerate_cases_are_defined() {
    // lambda = 0 (r = beta1 at rho = 0): neutral, T and P infinite.
    // eta = 0: T infinite with the Eq. 6 sign. Lambda = 0: T and |T|min infinite.
    let rows = [
        [0.9, 0.8, 0.6, 0.0, 3.0, 3.75, 0.8, 1.0, 0.0],
        [0.9, 0.8, 0.6, 0.0, 3.0, 0.0, 0.0, 1.0, 0.0],
        [1.5, 0.75, 0.5, 0.0, 1.0, 4.0, 1.0, 1.0, 0.0],
        // Lambda = rho (alpha beta2 - beta1) + beta1 (beta2 - 1) = 2 * 0.125 - 0.25 = 0, exactly.
        [1.5, 1.0, 0.75, 2.0, 2.0, 1.0, 0.0, 1.0, 0.0],
    ];
    let recs = eval_rows(&rows);
    let fl = |r: &Vec<u32>| r[9 + N_OUTPUTS - 1];
    assert_eq!(out(&recs[0], 10), f64::INFINITY, "lambda = 0: T = +inf");
    assert_eq!(out(&recs[0], 13), f64::INFINITY, "lambda = 0: P = inf");
    assert!(
        fl(&recs[0]) & flags::NEUTRAL != 0 && fl(&recs[0]) & flags::FAIL_UNSTABLE != 0,
        "neutral counts as failing Eq. 6"
    );
    assert_eq!(
        out(&recs[1], 10),
        f64::INFINITY,
        "eta = 0, stable: T = +inf"
    );
    assert_eq!(out(&recs[1], 14), 0.0, "eta = 0 dissipates nothing");
    assert!(
        out(&recs[2], 10) < 0.0,
        "rotor bushing with beta1 < 1 is unstable"
    );
    assert_eq!(out(&recs[3], 9), 0.0, "Lambda = 0 exactly");
    assert_eq!(
        out(&recs[3], 10),
        f64::INFINITY,
        "Lambda = 0: no excitation, T = +inf (stable side)"
    );
    assert_eq!(out(&recs[3], 12), f64::INFINITY, "Lambda = 0: |T|min = inf");
    for r in &recs {
        for j in 8..N_OUTPUTS - 1 {
            assert!(!out(r, j).is_nan(), "no NaN output: column {j} of {r:?}");
        }
    }
}

#[test]
fn physical_inputs_match_an_f64_derivation() {
    let x = [
        620.0, 650.0, 560.0, 340.0, 350.0, 450.0, 0.35, 0.15, 1.0e5, 2.0e4, 0.05, 6.3, 0.3,
    ];
    let k = EnergySinkKernel::batch(
        EnergySinkConsts {
            form: FORM_PHYSICAL_IJ,
            t0: 30.0,
            t_max: 0.0,
            allow_r: 0,
        },
        13,
        x.map(|v| v as f32).to_vec(),
    );
    let mut rec = vec![0u32; k.record_words()];
    k.eval_cpu(0, &mut rec);
    let d = derive(Form::PhysicalIJ, &x);
    let o = |j: usize| f64::from(f32::from_bits(rec[13 + j]));
    for (name, j, want) in [
        ("alpha", 0, d.alpha),
        ("beta1", 1, d.beta1),
        ("beta2", 2, d.beta2),
        ("rho", 3, d.rho),
        ("sigma", 4, d.sigma),
        ("eta", 5, d.eta),
        ("gamma", 6, d.gamma),
    ] {
        assert!(close(o(j), want, F32_REL), "{name}: {} vs {want}", o(j));
    }
    let sg = Groups {
        alpha: d.alpha,
        beta1: d.beta1,
        beta2: d.beta2,
        gamma: d.gamma,
        rho: d.rho,
        r: 0.3,
        sigma: d.sigma,
        eta: d.eta,
    };
    let t_seconds = es::time_constant(&sg) / 6.3;
    assert!(
        close(o(11), t_seconds, 2e-5),
        "T in seconds: {} vs {t_seconds}",
        o(11)
    );
    let k_min = es::sigma_min(&sg, 30.0 * 6.3) * d.j * 6.3 * 6.3;
    assert!(close(o(16), k_min, 2e-5), "k_min: {} vs {k_min}", o(16));
}

fn study_kernel(seed: u64) -> EnergySinkKernel {
    // rho = 0 and r ~ U(0, 1): lambda = beta1 - r, unstable iff r > beta1 = 0.8, P = 0.2 exactly.
    let dists = [
        D::Uniform {
            min: 0.85,
            max: 1.9,
        },
        D::Fixed(0.8),
        D::Uniform { min: 0.2, max: 0.9 },
        D::Fixed(0.0),
        D::LogNormal {
            mu: 0.0,
            sigma: 1.0,
        },
        D::Uniform { min: 0.1, max: 5.0 },
        D::Uniform { min: 0.0, max: 1.0 },
        D::Fixed(1.0),
        D::Fixed(0.0),
    ];
    EnergySinkKernel::new(
        KernelParams::new(dispersion::sampling::philox::key_of_seed(seed), 0),
        groups_consts(),
        dists
            .iter()
            .enumerate()
            .map(|(i, d)| d.descriptor(i as u32))
            .collect(),
    )
}

#[test]
fn known_failure_probability() {
    let n = 400_000u64;
    let k = study_kernel(77);
    let w = k.record_words();
    let mut rec = vec![0u32; n as usize * w];
    CpuBackend::new(None).eval(&k, 0, n, &mut rec);
    let fails = rec
        .chunks(w)
        .filter(|r| r[w - 1] & flags::FAIL_UNSTABLE != 0)
        .count() as u64;
    let s = dispersion::stats::summarize(fails, n);
    let sigma = (0.2f64 * 0.8 / n as f64).sqrt();
    assert!(
        (s.p_hat - 0.2).abs() < 4.0 * sigma,
        "p_hat {} vs exact 0.2",
        s.p_hat
    );
    assert!(
        s.clopper_pearson95.lo < 0.2 && 0.2 < s.clopper_pearson95.hi,
        "CP interval {:?} holds 0.2",
        s.clopper_pearson95
    );
}

#[test]
fn results_do_not_depend_on_threads_blocks_or_path() {
    let k = study_kernel(5);
    let w = k.record_words();
    let n = 50_003u64;
    let mut one = vec![0u32; n as usize * w];
    CpuBackend::new(Some(1)).eval(&k, 0, n, &mut one);
    let mut two = vec![0u32; n as usize * w];
    CpuBackend::new(Some(2)).eval(&k, 0, n, &mut two);
    assert!(one == two, "thread count changed records");
    let mut split = vec![0u32; n as usize * w];
    let cut = 12_345u64;
    CpuBackend::new(Some(2)).eval(&k, 0, cut, &mut split[..cut as usize * w]);
    CpuBackend::new(Some(2)).eval(&k, cut, n - cut, &mut split[cut as usize * w..]);
    assert!(one == split, "block split changed records");
    let mut scalar = vec![0u32; n as usize * w];
    for (i, r) in scalar.chunks_mut(w).enumerate() {
        k.eval_cpu(i as u64, r);
    }
    assert!(
        one == scalar,
        "the vectorized CPU path differs from the scalar twin"
    );
    let mut other = vec![0u32; 100 * w];
    CpuBackend::new(Some(1)).eval(&study_kernel(6), 0, 100, &mut other);
    assert!(
        other[..] != one[..100 * w],
        "another seed gives other draws"
    );
}
