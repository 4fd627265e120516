//! The `cubic` kernel (linearized-stability cubic, docs/dualspin.md §3b): against the golden
//! T_lin/P_lin, against the f64 reference `model::dualspin::linear`, CPU vs GPU bit identity,
//! its energy-sink words against the `energy_sink` kernel, and the Eq. 6 vs cubic disagreement
//! over the charts' range.

mod common;

use dispersion::engine::cpu::CpuBackend;
use dispersion::kernels::Kernel;
use dispersion::kernels::common::KernelParams;
use dispersion::kernels::cubic::{CubicKernel, flags, rec};
use dispersion::kernels::energy_sink::{self as es, EnergySinkConsts, FORM_GROUPS, N_GROUP_INPUTS};
use dispersion::model::dualspin::eom::Groups as G64;
use dispersion::model::dualspin::linear;
use dispersion::sampling::dist::Distribution as D;

/// Group inputs in the kernel's slot order: alpha, beta1, beta2, rho, sigma, eta, r, omega, gamma.
#[derive(Debug, Clone, Copy)]
struct Case {
    alpha: f32,
    beta1: f32,
    beta2: f32,
    rho: f32,
    sigma: f32,
    eta: f32,
    r: f32,
    gamma: f32,
}

impl Case {
    fn row(&self) -> [f32; N_GROUP_INPUTS] {
        [
            self.alpha, self.beta1, self.beta2, self.rho, self.sigma, self.eta, self.r, 1.0,
            self.gamma,
        ]
    }
    /// The f64 groups of the f32 inputs (so input rounding is not counted as kernel error).
    fn g64(&self) -> G64 {
        G64 {
            alpha: self.alpha as f64,
            beta1: self.beta1 as f64,
            beta2: self.beta2 as f64,
            gamma: self.gamma as f64,
            rho: self.rho as f64,
            r: self.r as f64,
            sigma: self.sigma as f64,
            eta: self.eta as f64,
        }
    }
}

fn consts() -> EnergySinkConsts {
    EnergySinkConsts {
        form: FORM_GROUPS,
        t0: 0.0,
        t_max: 0.0,
        allow_r: 0,
    }
}

fn batch(cases: &[Case]) -> CubicKernel {
    let given = cases.iter().flat_map(|c| c.row()).collect();
    CubicKernel::batch(consts(), N_GROUP_INPUTS, given)
}

fn eval_cpu(k: &dyn Kernel, n: usize) -> Vec<u32> {
    let mut out = vec![0u32; n * k.record_words()];
    CpuBackend::new(None).eval(k, 0, n as u64, &mut out);
    out
}

fn word(recs: &[u32], words: usize, i: usize, off: usize) -> f32 {
    f32::from_bits(recs[i * words + N_GROUP_INPUTS + off])
}

fn flag(recs: &[u32], words: usize, i: usize) -> u32 {
    recs[i * words + N_GROUP_INPUTS + rec::FLAGS]
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// SplitMix64, for reproducible random cases.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn log_uniform(&mut self, a: f64, b: f64) -> f64 {
        self.uniform(a.ln(), b.ln()).exp()
    }
}

/// Random groups: alpha in (beta1, 2), beta1 0.1-1.9, beta2 0.05-0.95,
/// gamma in [0, beta2 (1 - beta2)), rho in [-rho_max, rho_max], r in [0, 1], sigma 0.1-30
/// log-uniform, eta 0.1-100 log-uniform.
fn random_cases(n: usize, rho_max: f64, seed: u64) -> Vec<Case> {
    let mut rng = Rng(seed);
    (0..n)
        .map(|_| {
            let beta1 = rng.uniform(0.1, 1.9);
            let alpha = rng.uniform(beta1, 2.0);
            let beta2 = rng.uniform(0.05, 0.95);
            let gamma = beta2 * (1.0 - beta2) * rng.uniform(0.0, 0.999);
            Case {
                alpha: alpha as f32,
                beta1: beta1 as f32,
                beta2: beta2 as f32,
                rho: rng.uniform(-rho_max, rho_max) as f32,
                sigma: rng.log_uniform(0.1, 30.0) as f32,
                eta: rng.log_uniform(0.1, 100.0) as f32,
                r: rng.next() as f32,
                gamma: gamma as f32,
            }
        })
        .collect()
}

#[test]
fn golden_t_lin_and_p_lin_cpu_and_gpu() {
    let mut cases = Vec::new();
    let mut refs = Vec::new();
    for c in common::golden::CASES.iter() {
        let g = &c.groups;
        cases.push(Case {
            alpha: g.alpha as f32,
            beta1: g.beta1 as f32,
            beta2: g.beta2 as f32,
            rho: g.rho as f32,
            sigma: g.sigma as f32,
            eta: g.eta as f32,
            r: g.r as f32,
            gamma: g.gamma as f32,
        });
        refs.push((c.id.clone(), c.t_lin, c.p_lin));
    }
    assert!(!cases.is_empty(), "golden cases present");
    let k = batch(&cases);
    let w = k.record_words();
    let cpu = eval_cpu(&k, cases.len());
    let check = |recs: &[u32], label: &str| {
        let (mut worst_t, mut worst_p) = (0.0f64, 0.0f64);
        for (i, (id, t_ref, p_ref)) in refs.iter().enumerate() {
            let t = word(recs, w, i, rec::T_LIN_TAU) as f64;
            let p = word(recs, w, i, rec::P_LIN_TAU) as f64;
            let (et, ep) = (rel(t, *t_ref), rel(p, *p_ref));
            let m64 = linear::dominant_mode(&cases[i].g64());
            eprintln!(
                "{label} {id}: T_lin {t:.9e} (ref {t_ref:.9e}, rel {et:.2e}; f64 of f32 inputs rel {:.2e}), P_lin {p:.9e} (rel {ep:.2e})",
                rel(t, m64.t_lin)
            );
            assert!(et < 1e-5, "{label} {id}: T_lin {t} vs {t_ref} (rel {et:e})");
            assert!(ep < 1e-5, "{label} {id}: P_lin {p} vs {p_ref} (rel {ep:e})");
            assert_eq!(
                word(recs, w, i, rec::T_LIN).to_bits(),
                (t as f32).to_bits(),
                "{id}: Omega = 1, so T_lin in the unit of T is T_lin in tau"
            );
            let stable = flag(recs, w, i) & flags::STABLE != 0;
            assert_eq!(stable, *t_ref > 0.0, "{label} {id}: stability flag");
            worst_t = worst_t.max(et);
            worst_p = worst_p.max(ep);
        }
        eprintln!("{label}: worst rel error T_lin {worst_t:.2e}, P_lin {worst_p:.2e}");
    };
    check(&cpu, "cpu");
    if let Some(mut gpu) = common::gpu() {
        let mut g = vec![0u32; cases.len() * w];
        gpu.eval(&k, 0, cases.len() as u64, &mut g)
            .expect("GPU evaluation");
        check(&g, "gpu");
        if let Some(d) = common::first_difference(&g, &cpu, w) {
            panic!("golden batch: {d}");
        }
    }
}

#[test]
fn f32_kernel_matches_the_f64_reference() {
    let n = 10_000;
    let cases = random_cases(n, 2.0, 0xC0B1C);
    let k = batch(&cases);
    let w = k.record_words();
    let recs = eval_cpu(&k, n);
    let mut errs = Vec::with_capacity(n);
    let (mut err_p, mut err_t_cap) = (0.0f64, 0.0f64);
    let (mut ratio_t, mut ratio_p) = (0.0f64, 0.0f64);
    let (mut sign_bad, mut sign_noise, mut degenerate) = (0, 0, 0);
    let mut worst = (0.0f64, 0usize);
    for (i, c) in cases.iter().enumerate() {
        let m = linear::dominant_mode(&c.g64());
        let fl = flag(&recs, w, i);
        if fl & flags::DEGENERATE != 0 {
            degenerate += 1;
            continue;
        }
        let t = word(&recs, w, i, rec::T_LIN_TAU) as f64;
        let p = word(&recs, w, i, rec::P_LIN_TAU) as f64;
        let (et, ep) = (rel(t, m.t_lin), rel(p, m.p_lin));
        errs.push(et);
        if et > worst.0 {
            worst = (et, i);
        }
        err_p = err_p.max(ep);
        if m.t_lin.abs() <= 2e4 {
            err_t_cap = err_t_cap.max(et);
        }
        // Against what one f32 rounding of the inputs does to the f64 result.
        let (st, sp) = input_sensitivity(c);
        ratio_t = ratio_t.max(et / st.max(1e-7));
        ratio_p = ratio_p.max(ep / sp.max(1e-7));
        let stable = fl & flags::STABLE != 0;
        if stable != (m.root.re < 0.0) {
            // f32 noise level: |Re s| within a few ulps of the root's modulus.
            if m.root.re.abs() < 1e-6 * m.root.abs() {
                sign_noise += 1;
            } else {
                sign_bad += 1;
                eprintln!("sign disagreement: {c:?}: f64 root {:?}", m.root);
            }
        }
    }
    errs.sort_by(f64::total_cmp);
    let q = |p: f64| errs[((errs.len() - 1) as f64 * p) as usize];
    eprintln!(
        "{n} random groups: T_lin rel error vs f64 (same f32 inputs): median {:.2e}, 99% {:.2e}, 99.9% {:.2e}, max {:.2e} ({:?}); max where |T_lin| <= 2e4: {err_t_cap:.2e}; P_lin max {err_p:.2e}",
        q(0.5),
        q(0.99),
        q(0.999),
        worst.0,
        cases[worst.1]
    );
    eprintln!(
        "  error / (change of the f64 result under a 1-ulp input change, floor 1e-7): T_lin max {ratio_t:.1}, P_lin max {ratio_p:.1}; stability-sign disagreements {sign_bad} (+ {sign_noise} at f32 noise level, |Re s| < 1e-6 |s|); degenerate {degenerate}"
    );
    assert_eq!(degenerate, 0, "no degenerate cubic in the admissible range");
    assert_eq!(sign_bad, 0, "stability signs agree away from f32 noise");
    assert!(
        ratio_t < 50.0 && ratio_p < 50.0,
        "errors within 50x of the input-rounding sensitivity: {ratio_t}, {ratio_p}"
    );
    assert!(q(0.5) < 1e-6, "median T_lin rel error {:e}", q(0.5));
}

/// Largest relative change of (T_lin, P_lin) of the f64 reference when one input moves by one
/// f32 rounding unit (2^-24 relative): the accuracy that f32 inputs alone allow.
fn input_sensitivity(c: &Case) -> (f64, f64) {
    let g = c.g64();
    let m = linear::dominant_mode(&g);
    let u = 2f64.powi(-24);
    let (mut st, mut sp) = (0.0f64, 0.0f64);
    for i in 0..8 {
        for sgn in [-1.0, 1.0] {
            let mut h = g;
            let f = 1.0 + sgn * u;
            match i {
                0 => h.alpha *= f,
                1 => h.beta1 *= f,
                2 => h.beta2 *= f,
                3 => h.gamma *= f,
                4 => h.rho *= f,
                5 => h.r *= f,
                6 => h.sigma *= f,
                _ => h.eta *= f,
            }
            let mh = linear::dominant_mode(&h);
            st = st.max(rel(mh.t_lin, m.t_lin));
            sp = sp.max(rel(mh.p_lin, m.p_lin));
        }
    }
    (st, sp)
}

/// Eq. 6 vs cubic disagreements of `cases`: (count, count with |T| < 5 P, count with r > 0).
fn disagreements(cases: &[Case]) -> (usize, usize, usize) {
    let n = cases.len();
    let k = batch(cases);
    let w = k.record_words();
    let recs = eval_cpu(&k, n);
    let (mut dis, mut short, mut rotating) = (0, 0, 0);
    for (i, c) in cases.iter().enumerate() {
        let fl = flag(&recs, w, i);
        let sink = recs[i * w + N_GROUP_INPUTS + rec::SINK_FLAGS];
        let d = fl & flags::DISAGREES_EQ6 != 0;
        let cubic_stable = fl & flags::STABLE != 0;
        let eq6_stable = sink & es::flags::STABLE != 0;
        assert_eq!(d, cubic_stable != eq6_stable, "disagreement bit");
        if d {
            dis += 1;
            // T (tau) and P (unit of T = tau here, Omega = 1) from the energy-sink words.
            let at = |name: &str| {
                rec::SINK
                    + es::OUTPUT_NAMES
                        .iter()
                        .position(|n| *n == name)
                        .expect(name)
            };
            let t = word(&recs, w, i, at("T_tau")).abs();
            let p = word(&recs, w, i, at("P"));
            short += (t < 5.0 * p) as usize;
            rotating += (c.r > 0.0) as usize;
        }
    }
    (dis, short, rotating)
}

#[test]
fn eq6_vs_cubic_disagreement_over_the_charts_range() {
    let n = 20_000;
    let report = |label: &str, cases: &[Case]| {
        let (dis, short, rot) = disagreements(cases);
        let frac = dis as f64 / cases.len() as f64;
        eprintln!(
            "Eq. 6 vs cubic, {label}: {dis} of {} disagree ({:.1}%); of those {:.1}% have |T| < 5P, {:.1}% have r > 0",
            cases.len(),
            100.0 * frac,
            100.0 * short as f64 / dis.max(1) as f64,
            100.0 * rot as f64 / dis.max(1) as f64
        );
        frac
    };
    // alpha in (beta1, 2), rho in [-4, 4], the other groups as in the f64 comparison.
    let cases = random_cases(n, 4.0, 0xE96);
    let f_uniform = report("eta log-uniform 0.1-100, r uniform in [0, 1]", &cases);
    // The chart grids use r = 0 and r = 1 only.
    let ends: Vec<Case> = cases
        .iter()
        .enumerate()
        .map(|(i, c)| Case {
            r: (i % 2) as f32,
            ..*c
        })
        .collect();
    report("eta log-uniform 0.1-100, r in {0, 1}", &ends);
    // eta near the optimum sigma/|lambda| (x/÷ 5, at most 100), as in the design's §7 sampling.
    let mut rng = Rng(0x0E7A);
    let near_opt: Vec<Case> = cases
        .iter()
        .map(|c| {
            let lam = (c.rho as f64 * (c.alpha as f64 - 1.0) + c.beta1 as f64 - c.r as f64).abs();
            let eta =
                (c.sigma as f64 / lam.max(1e-3) * 5f64.powf(rng.uniform(-1.0, 1.0))).min(100.0);
            Case {
                eta: eta as f32,
                ..*c
            }
        })
        .collect();
    let f_opt = report("eta = sigma/|lambda| x/÷ 5 (<= 100), r uniform", &near_opt);
    assert!(
        (0.04..0.35).contains(&f_uniform) && (0.04..0.35).contains(&f_opt),
        "disagreement fractions {f_uniform}, {f_opt} far from the design's ~13%"
    );
}

fn sampled_groups_kernel() -> CubicKernel {
    let dists = [
        D::Uniform { min: 0.3, max: 2.0 },
        D::TruncatedNormal {
            mean: 0.8,
            sd: 0.3,
            min: 0.05,
            max: f64::INFINITY,
        },
        D::Uniform {
            min: 0.05,
            max: 0.95,
        },
        D::Normal { mean: 0.0, sd: 1.5 },
        D::LogNormal {
            mu: 0.0,
            sigma: 1.5,
        },
        D::Triangular {
            min: 0.0,
            mode: 0.5,
            max: 20.0,
        },
        D::Uniform { min: 0.0, max: 1.0 },
        D::Fixed(2.0),
        D::TruncatedNormal {
            mean: 0.0,
            sd: 0.05,
            min: 0.0,
            max: 0.2,
        },
    ];
    CubicKernel::new(
        KernelParams::new([7, 9], 0),
        EnergySinkConsts {
            form: FORM_GROUPS,
            t0: 100.0,
            t_max: 50.0,
            allow_r: 0,
        },
        dists
            .iter()
            .enumerate()
            .map(|(i, d)| d.descriptor(i as u32))
            .collect(),
    )
}

fn sampled_physical_kernel() -> CubicKernel {
    CubicKernel {
        sink: common::physical_sink(),
    }
}

/// The first `n_inputs + energy_sink::N_OUTPUTS` words are the energy-sink kernel's record, and
/// the lane fast path equals the per-sample twin.
#[test]
fn sink_words_and_fast_path_match() {
    for k in [sampled_groups_kernel(), sampled_physical_kernel()] {
        let n = 5_000usize;
        let w = k.record_words();
        let ni = k.sink.dists.len();
        assert_eq!(w, ni + es::N_OUTPUTS + 6 + 1, "record layout");
        let cubic = eval_cpu(&k, n);
        let sink = k.sink.clone();
        let ws = sink.record_words();
        let s = eval_cpu(&sink, n);
        for i in 0..n {
            assert_eq!(
                &cubic[i * w..i * w + ws],
                &s[i * ws..(i + 1) * ws],
                "sample {i}: energy-sink words"
            );
        }
        let mut scalar = vec![0u32; n * w];
        for (i, r) in scalar.chunks_exact_mut(w).enumerate() {
            k.eval_cpu(i as u64, r);
        }
        common::on_every_isa(|isa| {
            if let Some(d) = common::first_difference(&eval_cpu(&k, n), &scalar, w) {
                panic!("fast path ({}) vs eval_cpu: {d}", isa.name());
            }
        });
    }
}

fn parity(kernel: &CubicKernel, n: u64) {
    let Some(c) = common::twin_parity(kernel, 3, n, &[]) else {
        return;
    };
    let w = kernel.record_words();
    let stable = (0..n as usize)
        .filter(|&i| c[i * w + w - 1] & flags::STABLE != 0)
        .count();
    let dg = (0..n as usize)
        .filter(|&i| c[i * w + w - 1] & flags::DEGENERATE != 0)
        .count();
    eprintln!("{n} samples bit-identical; {stable} linearly stable, {dg} degenerate");
}

#[test]
fn cubic_groups_bit_identical() {
    parity(&sampled_groups_kernel(), 100_000);
}

#[test]
fn cubic_physical_bit_identical() {
    parity(&sampled_physical_kernel(), 20_000);
}

#[test]
fn cubic_random_batch_bit_identical() {
    let Some(mut gpu) = common::gpu() else { return };
    let n = 10_000;
    let k = batch(&random_cases(n, 4.0, 0xB17));
    let w = k.record_words();
    let mut g = vec![0u32; n * w];
    gpu.eval(&k, 0, n as u64, &mut g).expect("GPU evaluation");
    let c = eval_cpu(&k, n);
    if let Some(d) = common::first_difference(&g, &c, w) {
        panic!("random batch: {d}");
    }
}

/// Degenerate and boundary inputs: defined results, identical on both backends.
#[test]
fn edge_cases_have_defined_identical_results() {
    let base = Case {
        alpha: 1.5,
        beta1: 0.5,
        beta2: 0.5,
        rho: 0.2,
        sigma: 1.0,
        eta: 1.0,
        r: 0.0,
        gamma: 0.0,
    };
    let rows = [
        // 0: I_b = 0 exactly: no cubic.
        Case {
            gamma: 0.25,
            ..base
        },
        // 1: sigma = eta = 0.
        Case {
            sigma: 0.0,
            eta: 0.0,
            ..base
        },
        // 2: eta = 0 (conservative: Re s is rounding noise).
        Case { eta: 0.0, ..base },
        // 3: Lambda = 0 exactly: a root at s = i lambda.
        Case { rho: 1.0, ..base },
        // 4: alpha rho + beta1 = 0 exactly.
        Case {
            alpha: 2.0,
            beta1: 1.0,
            rho: -0.5,
            ..base
        },
        // 5: lambda = 0 exactly.
        Case {
            alpha: 2.0,
            rho: 0.5,
            r: 1.0,
            ..base
        },
        // 6: NaN sigma, 7: infinite eta.
        Case {
            sigma: f32::NAN,
            ..base
        },
        Case {
            eta: f32::INFINITY,
            ..base
        },
        // 8: everything zero.
        Case {
            alpha: 0.0,
            beta1: 0.0,
            beta2: 0.0,
            rho: 0.0,
            sigma: 0.0,
            eta: 0.0,
            r: 0.0,
            gamma: 0.0,
        },
        // 9: beta2 > 1 (invalid, I_b < 0).
        Case { beta2: 1.5, ..base },
        // 10: an ordinary case.
        base,
    ];
    let k = batch(&rows);
    let w = k.record_words();
    let c = eval_cpu(&k, rows.len());
    for (i, r) in rows.iter().enumerate() {
        let fl = flag(&c, w, i);
        let t = word(&c, w, i, rec::T_LIN_TAU);
        let re = word(&c, w, i, rec::RE_S);
        eprintln!(
            "edge {i}: {r:?}: flags {fl:#010x}, Re s {re:e}, T_lin {t:e}, P_lin {:e}",
            word(&c, w, i, rec::P_LIN_TAU)
        );
        if fl & flags::DEGENERATE != 0 {
            for off in rec::RE_S..rec::FLAGS {
                assert_eq!(
                    c[i * w + N_GROUP_INPUTS + off],
                    0x7fc0_0000,
                    "edge {i}: canonical NaN"
                );
            }
            assert_eq!(fl & (flags::STABLE | flags::DISAGREES_EQ6), 0, "edge {i}");
        } else {
            assert!(!re.is_nan() && !t.is_nan(), "edge {i}: defined outputs");
        }
    }
    for i in [0, 6, 7, 8] {
        assert!(
            flag(&c, w, i) & flags::DEGENERATE != 0,
            "edge {i} is degenerate"
        );
    }
    for i in [1, 2, 3, 4, 5, 9, 10] {
        assert!(
            flag(&c, w, i) & flags::DEGENERATE == 0,
            "edge {i} has a cubic"
        );
    }
    // Lambda = 0: the root i lambda exactly, neutral.
    assert_eq!(word(&c, w, 3, rec::RE_S), 0.0, "Lambda = 0: Re s");
    assert_eq!(word(&c, w, 3, rec::T_LIN_TAU), f32::INFINITY, "Lambda = 0");
    if let Some(mut gpu) = common::gpu() {
        let mut g = vec![0u32; rows.len() * w];
        gpu.eval(&k, 0, rows.len() as u64, &mut g)
            .expect("GPU evaluation");
        // The cubic words must agree; the energy-sink words are that kernel's (with a NaN
        // input its NaN outputs are not canonical, so they may differ in the sign bit).
        for i in 0..rows.len() {
            let o = i * w + N_GROUP_INPUTS;
            assert_eq!(
                &g[o + rec::RE_S..o + rec::N_OUTPUTS],
                &c[o + rec::RE_S..o + rec::N_OUTPUTS],
                "edge {i}: cubic words"
            );
            if g[i * w..o + rec::RE_S] != c[i * w..o + rec::RE_S] {
                eprintln!(
                    "edge {i}: energy-sink words differ between the backends (not this kernel's)"
                );
            }
        }
    }
}

/// Both dual-spin kernels take sampling and the energy-sink part of a record from the one
/// shared `sink_record` (the functions of shaders/energy_sink.wgsl), not from copies of it.
#[test]
fn energy_sink_words_come_from_the_shared_wgsl() {
    let groups = dispersion::kernels::energy_sink::functions();
    let sink_entry = include_str!("../shaders/energy_sink.wgsl")
        .strip_prefix(groups)
        .expect("the shared functions open energy_sink.wgsl");
    for (name, src) in [
        ("energy_sink", sink_entry),
        ("cubic", include_str!("../shaders/cubic.wgsl")),
    ] {
        assert!(
            src.contains("sink_record(local)"),
            "{name} calls sink_record"
        );
        assert!(
            !src.contains("philox_words("),
            "{name} samples only through sink_record"
        );
        assert!(
            !src.contains("struct Params"),
            "{name} uses the shared uniform"
        );
    }
    assert!(
        groups.contains("fn sink_record(local: u32)"),
        "the shared function"
    );
}

/// The kernel's own constants arrive in the WGSL module with their exact bits.
#[test]
fn kernel_constants_arrive_bit_exact() {
    let src = dispersion::kernels::cubic::module_source();
    let module = naga::front::wgsl::parse_str(&src).expect("cubic module parses");
    let table = dispersion::kernels::cubic::consts::TABLE;
    let mut found = 0;
    for (_, c) in module.constants.iter() {
        let Some(name) = &c.name else { continue };
        if let Some((_, v)) = table.iter().find(|(n, _)| n == name) {
            match module.global_expressions[c.init] {
                naga::Expression::Literal(naga::Literal::F32(x)) => {
                    assert_eq!(x.to_bits(), v.to_bits(), "{name}: bits differ");
                }
                ref e => panic!("{name}: not an f32 literal: {e:?}"),
            }
            found += 1;
        }
    }
    assert_eq!(found, table.len(), "every kernel constant is declared");
}

/// CPU throughput (run with `--ignored --nocapture`).
#[test]
#[ignore = "timing"]
fn cpu_throughput() {
    let k = sampled_groups_kernel();
    let n = 400_000u64;
    let w = k.record_words();
    let mut out = vec![0u32; n as usize * w];
    for threads in [1, 2] {
        let b = CpuBackend::new(Some(threads));
        b.eval(&k, 0, 20_000, &mut out);
        let t0 = std::time::Instant::now();
        b.eval(&k, 0, n, &mut out);
        let dt = t0.elapsed().as_secs_f64();
        eprintln!(
            "cubic, {threads} thread(s): {:.3e} samples/s",
            n as f64 / dt
        );
    }
    let t0 = std::time::Instant::now();
    let m = 100_000usize;
    for (i, r) in out[..m * w].chunks_exact_mut(w).enumerate() {
        k.eval_cpu(i as u64, r);
    }
    eprintln!(
        "cubic, per-sample twin (no lanes), 1 thread: {:.3e} samples/s",
        m as f64 / t0.elapsed().as_secs_f64()
    );
    let sink = k.sink.clone();
    let mut o2 = vec![0u32; n as usize * sink.record_words()];
    let b = CpuBackend::new(Some(1));
    let t0 = std::time::Instant::now();
    b.eval(&sink, 0, n, &mut o2);
    eprintln!(
        "energy_sink, 1 thread: {:.3e} samples/s",
        n as f64 / t0.elapsed().as_secs_f64()
    );
}
