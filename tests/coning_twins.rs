//! The coning trajectory kernel: (1) the f32 CPU twin against the f64 reference simulation on the
//! golden cases, (2) the bookkeeping of the kernel (window sums, restart, statuses) against
//! `sim::measure` on the twin's own samples, (3) independence of the step chunking and (4) CPU vs
//! GPU bit identity of whole records (on the software Vulkan driver in CI).

mod common;

use common::golden::Case as Golden;
use dispersion::engine::trajectory::{GpuRunOptions, TrajectoryPipeline, run_cpu, run_gpu};
use dispersion::kernels::TrajectoryKernel;
use dispersion::kernels::coning::{
    self, ConingCase, ConingKernel, Groups32, Input, advance_words, flags, rec, result_of,
};
use dispersion::model::dualspin::eom::Groups;
use dispersion::model::dualspin::sim::{self, Integrator, SimOptions, Status};

/// The golden file: `DISPERSION_GOLDEN` or the repository's.
fn golden() -> Vec<Golden> {
    let path = match std::env::var_os("DISPERSION_GOLDEN") {
        Some(p) => p.into(),
        None => {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dualspin_golden.json")
        }
    };
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("reading {} (set DISPERSION_GOLDEN): {e}", path.display()));
    common::golden::parse(&text)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// Inputs of many cases, concatenated.
fn input_words(cases: &[ConingCase]) -> Vec<u32> {
    cases.iter().flat_map(|c| c.input.to_words()).collect()
}

fn run_cases_cpu(cases: &[ConingCase], budget: u32) -> Vec<u32> {
    let inputs = input_words(cases);
    let mut records = vec![0u32; cases.len() * rec::WORDS];
    run_cpu(&ConingKernel, &inputs, &mut records, budget);
    records
}

/// A small deterministic generator (splitmix64) for the random cases.
struct Mix(u64);

impl Mix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Random admissible groups over the design space of `docs/dualspin.md` §7 (shorter runs:
/// sigma up to 3), rounded to f32.
fn random_groups(rng: &mut Mix) -> Groups32 {
    let beta2 = rng.range(0.2, 0.8);
    let beta1 = rng.range(0.3, 1.4);
    let alpha = rng.range(beta1 + 0.05, 2.0);
    let gamma = if rng.next() < 0.3 {
        0.0
    } else {
        rng.range(0.0, 0.5) * beta2 * (1.0 - beta2)
    };
    let rho = rng.range(-2.0, 2.0);
    let r = [0.0, 0.5, 1.0, rng.next()][(rng.next() * 4.0) as usize % 4];
    let sigma = 10f64.powf(rng.range(-1.0, 0.5));
    let lam = (rho * (alpha - 1.0) + beta1 - r).abs().max(0.05);
    let eta = (sigma / lam * 5f64.powf(rng.range(-1.0, 1.0))).min(100.0);
    Groups32::from_f64(&Groups {
        alpha,
        beta1,
        beta2,
        gamma,
        rho,
        r,
        sigma,
        eta,
    })
}

/// 200 random cases with a small step cap (so that lavapipe finishes in seconds), plus edge
/// cases: a diverging start, a cap below one sample, a cap of a few samples and deep decays.
fn random_cases() -> Vec<ConingCase> {
    let mut rng = Mix(2026);
    let opts = SimOptions {
        xi0: 0.01,
        rhs_budget: 48_000,
        integrator: Integrator::Rk4,
    };
    // Every other case by Lawson's integrator (the same budget): a lane set mixes them.
    let lawson = SimOptions {
        integrator: Integrator::Lawson,
        ..opts
    };
    let mut cases: Vec<ConingCase> = (0..200)
        .map(|i| {
            let o = if i % 2 == 0 { &opts } else { &lawson };
            ConingCase::new(random_groups(&mut rng), o)
        })
        .collect();
    let g = Groups32::from_f64(&golden()[1].groups);
    cases.push(ConingCase::new(
        g,
        &SimOptions {
            xi0: 1e3,
            rhs_budget: 48_000,
            integrator: Integrator::Rk4,
        },
    ));
    cases.push(ConingCase::new(
        g,
        &SimOptions {
            xi0: 0.01,
            rhs_budget: 4,
            integrator: Integrator::Rk4,
        },
    ));
    cases.push(ConingCase::new(
        g,
        &SimOptions {
            xi0: 0.01,
            rhs_budget: 28,
            integrator: Integrator::Rk4,
        },
    ));
    // The deepest decays found among 2e5 wide random groups (about 33 e-folds over the horizon:
    // |w| down to ~1e-16).
    let deep = [
        [
            1.9709525, 1.4575623, 0.60160774, 0.08438306, 1.3043817, 0.27205023, 0.84916717,
            1.3215497,
        ],
        [
            1.3166369,
            0.6004909,
            0.74035895,
            0.016925922,
            -2.6002166,
            0.9135166,
            3.394586,
            5.778089,
        ],
        [
            1.5717051,
            1.250475,
            0.22765756,
            0.109916456,
            1.7487175,
            0.13916922,
            10.978712,
            10.3339815,
        ],
    ];
    for [alpha, beta1, beta2, gamma, rho, r, sigma, eta] in deep {
        let g = Groups32 {
            alpha,
            beta1,
            beta2,
            gamma,
            rho,
            r,
            sigma,
            eta,
        };
        cases.push(ConingCase::new(g, &with(Integrator::Rk4)));
    }
    cases
}

/// The default options with `integrator`.
fn with(integrator: Integrator) -> SimOptions {
    SimOptions {
        integrator,
        ..SimOptions::default()
    }
}

fn golden_cases_by(integrator: Integrator) -> Vec<(Golden, ConingCase)> {
    golden()
        .into_iter()
        .map(|g| {
            let c = ConingCase::new(Groups32::from_f64(&g.groups), &with(integrator));
            (g, c)
        })
        .collect()
}

/// The golden cases with RK4, whose steps the reference file counts.
fn golden_cases() -> Vec<(Golden, ConingCase)> {
    golden_cases_by(Integrator::Rk4)
}

#[test]
fn golden_f32_twin_matches_the_f64_reference() {
    let cases = golden_cases();
    let plans: Vec<ConingCase> = cases.iter().map(|(_, c)| *c).collect();
    let t0 = std::time::Instant::now();
    let records = run_cases_cpu(&plans, u32::MAX);
    let secs = t0.elapsed().as_secs_f64();
    let mut work = 0;
    for ((g, c), r) in cases.iter().zip(records.chunks_exact(rec::WORDS)) {
        let res = result_of(c, r);
        work += coning::work_steps(r);
        assert_eq!(res.status, Status::Ok, "{}: {res:?}", g.id);
        let got = [res.t_37, res.t_fit, res.p_star];
        let names = ["T37", "Tfit", "P*"];
        let mut line = format!(
            "{:32} steps {:6} (f64 RK4 {:6})",
            g.id, res.steps, g.rk4_steps
        );
        for i in 0..3 {
            let e = rel(got[i], g.reference[i]);
            line += &format!(
                " | {} {:.9}: ref {:.1e} rk4 {:.1e} f32d {:.1e}",
                names[i],
                got[i],
                e,
                rel(got[i], g.rk4[i]),
                rel(got[i], g.f32_delta[i])
            );
            assert!(
                e < g.rel_tol[i],
                "{}: {} = {} vs reference {} (rel {e:.2e} > {})",
                g.id,
                names[i],
                got[i],
                g.reference[i],
                g.rel_tol[i]
            );
            // The twin must be as good as the design's own f32 delta-state run: that run is within
            // 1.1e-5 of f64 RK4 on every case (docs/dualspin.md §7).
            assert!(
                rel(got[i], g.rk4[i]) < 1e-5,
                "{}: {} off the f64 RK4 check",
                g.id,
                names[i]
            );
        }
        let grid_steps = res.steps as f64;
        assert!(
            rel(grid_steps, g.rk4_steps as f64) < 2e-3,
            "{}: {} steps vs {}",
            g.id,
            res.steps,
            g.rk4_steps
        );
        eprintln!("{line}");
    }
    eprintln!(
        "golden: {work} RK4 steps in {secs:.2} s on {} threads: {:.0} steps/s",
        rayon::current_num_threads(),
        work as f64 / secs
    );
}

/// The kernel's record, reduced by `result_of`, against `sim::measure` on the samples of the same
/// f32 trajectory recorded step by step: this checks the window sums, the restart after a growth
/// stop (G07, G10, G11 grow), the unwrapping and the T*_37 bookkeeping, apart from the arithmetic.
#[test]
fn record_reduces_like_sim_measure_of_its_own_samples() {
    let mut checked = 0;
    let mut restarted = 0;
    let mut worst = 0.0f64;
    let mut rng = Mix(7);
    let opts = SimOptions {
        xi0: 0.01,
        rhs_budget: 120_000,
        integrator: Integrator::Rk4,
    };
    let mut cases: Vec<ConingCase> = golden_cases().into_iter().map(|(_, c)| c).collect();
    cases.extend((0..40).map(|_| ConingCase::new(random_groups(&mut rng), &opts)));
    for c in &cases {
        let inp = c.input;
        let md = coning::model(inp.groups.to_array());
        let mut y = inp.y_init;
        let mut comp = [0.0f32; 7];
        let mut samples = vec![[f64::from(y[3]), f64::from(y[4])]];
        let grow = (2.0f64).exp() * c.xi0;
        for _ in 0..inp.k_last {
            for _ in 0..inp.substeps {
                (y, comp) = coning::rk4_step(&md, &y, &comp, inp.h2, inp.h, inp.h6);
            }
            let w = [f64::from(y[3]), f64::from(y[4])];
            samples.push(w);
            if !y.iter().all(|v| v.is_finite()) || w[0].hypot(w[1]) >= grow {
                break;
            }
        }
        let mut r = vec![0u32; rec::WORDS];
        advance_words(&inp.to_words(), &mut r, u32::MAX);
        assert!(r[rec::FLAGS] & flags::DONE != 0, "record finished");
        if r[rec::FLAGS] & flags::RESTARTED != 0 {
            restarted += 1;
        }
        let got = result_of(c, &r);
        assert_eq!(
            got.steps,
            (samples.len() as u64 - 1) * c.substeps,
            "{inp:?}: stop sample"
        );
        let Some(want) = sim::measure(&samples, c.dtau, c.xi0) else {
            assert!(
                matches!(got.status, Status::Undetermined | Status::Diverged),
                "{got:?}"
            );
            continue;
        };
        let tol = 2e-6;
        assert!(
            rel(got.t_fit, want.t_fit) < tol,
            "{inp:?}: Tfit {} vs {}",
            got.t_fit,
            want.t_fit
        );
        assert!(
            rel(got.p_star, want.p_star) < tol,
            "{inp:?}: P* {} vs {}",
            got.p_star,
            want.p_star
        );
        worst = worst
            .max(rel(got.t_fit, want.t_fit))
            .max(rel(got.p_star, want.p_star));
        assert!(
            rel(got.t_37, want.t_37) < tol || (got.t_37.is_nan() && want.t_37.is_nan()),
            "{inp:?}: T37 {} vs {}",
            got.t_37,
            want.t_37
        );
        checked += 1;
    }
    eprintln!(
        "{checked} cases checked, {restarted} needed pass B; worst Tfit/P* deviation {worst:.1e}"
    );
    assert!(
        checked > 30 && restarted >= 3,
        "coverage: {checked} checked, {restarted} restarted"
    );
}

#[test]
fn statuses_match_sim() {
    let gold = golden();
    let (g08, g02) = (
        Groups32::from_f64(&gold[7].groups),
        Groups32::from_f64(&gold[1].groups),
    );
    let cases = [
        (
            g08,
            SimOptions {
                xi0: 0.01,
                rhs_budget: 60_000,
                integrator: Integrator::Rk4,
            },
            Status::Capped,
        ),
        (
            g08,
            SimOptions {
                xi0: 0.01,
                rhs_budget: 4,
                integrator: Integrator::Rk4,
            },
            Status::Undetermined,
        ),
        (
            g02,
            SimOptions {
                xi0: 1e3,
                rhs_budget: 800_000,
                integrator: Integrator::Rk4,
            },
            Status::Diverged,
        ),
    ];
    for (g32, opts, want) in cases {
        let c = ConingCase::new(g32, &opts);
        let r = run_cases_cpu(&[c], u32::MAX);
        let got = result_of(&c, &r);
        let reference = sim::simulate(&g32.to_f64(), &opts);
        assert_eq!(got.status, want, "{opts:?}: {got:?}");
        assert_eq!(reference.status, want, "{opts:?}: reference {reference:?}");
        match want {
            Status::Capped => {
                assert_eq!(got.steps, reference.steps, "{opts:?}: steps");
                assert!(
                    rel(got.t_fit, reference.t_fit) < 1e-4,
                    "capped Tfit {got:?} vs {reference:?}"
                );
                assert!(
                    rel(got.p_star, reference.p_star) < 1e-5,
                    "capped P* {got:?} vs {reference:?}"
                );
            }
            _ => {
                assert!(
                    got.t_fit.is_nan() && got.t_37.is_nan() && got.p_star.is_nan(),
                    "NaN measures"
                );
            }
        }
    }
}

#[test]
fn records_do_not_depend_on_the_step_chunking() {
    let mut cases = random_cases();
    cases.truncate(40);
    cases.extend(
        golden_cases()
            .into_iter()
            .map(|(_, c)| c)
            .filter(|c| c.max_steps() < 30_000),
    );
    let whole = run_cases_cpu(&cases, u32::MAX);
    for budget in [1, 7, 100] {
        let chunked = run_cases_cpu(&cases, budget);
        if let Some(d) = common::first_difference(&chunked, &whole, rec::WORDS) {
            panic!("budget {budget}: {d}");
        }
    }
    // Threads do not matter either.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let one = pool.install(|| run_cases_cpu(&cases, 100));
    assert!(one == whole, "one thread vs all");
}

/// The CPU runner (trajectories in SIMD lanes, refilled from a queue) gives every trajectory the
/// record of the scalar twin `advance` run alone, on every lane path of this CPU: more cases
/// than lanes, of very different lengths, growth stops with restarts, and call boundaries every
/// 7 steps.
#[test]
fn lane_runner_matches_the_scalar_twin() {
    let mut cases = random_cases();
    // More cases than the widest lane set holds.
    cases.truncate(3 * dispersion::lanes::Isa::Avx512.shape().1 + 5);
    cases.extend(
        golden_cases()
            .into_iter()
            .map(|(_, c)| c)
            .filter(|c| c.max_steps() < 30_000),
    );
    for budget in [u32::MAX, 7] {
        let want: Vec<u32> = cases
            .iter()
            .flat_map(|c| {
                let mut want = vec![0u32; rec::WORDS];
                while want[rec::FLAGS] & flags::DONE == 0 {
                    advance_words(&c.input.to_words(), &mut want, budget);
                }
                want
            })
            .collect();
        common::on_every_isa(|isa| {
            let lanes = run_cases_cpu(&cases, budget);
            if let Some(d) = common::first_difference(&lanes, &want, rec::WORDS) {
                panic!("{}, budget {budget}: {d}", isa.name());
            }
        });
    }
}

fn gpu_parity(cases: &[ConingCase], what: &str) {
    let Some(mut gpu) = common::gpu() else { return };
    let inputs = input_words(cases);
    let t0 = std::time::Instant::now();
    let cpu = run_cases_cpu(cases, u32::MAX);
    let cpu_s = t0.elapsed().as_secs_f64();
    let mut g = vec![0u32; cpu.len()];
    let t0 = std::time::Instant::now();
    let stats = run_gpu(
        &mut gpu,
        &ConingKernel,
        &inputs,
        &mut g,
        GpuRunOptions::default(),
    )
    .expect("GPU run");
    let gpu_s = t0.elapsed().as_secs_f64();
    let work: u64 = cpu.chunks_exact(rec::WORDS).map(coning::work_steps).sum();
    let identical = g
        .chunks_exact(rec::WORDS)
        .zip(cpu.chunks_exact(rec::WORDS))
        .filter(|(a, b)| a == b)
        .count();
    let mut by_status = std::collections::BTreeMap::new();
    for (c, r) in cases.iter().zip(cpu.chunks_exact(rec::WORDS)) {
        *by_status
            .entry(format!("{:?}", result_of(c, r).status))
            .or_insert(0) += 1;
    }
    eprintln!(
        "{what}: {identical}/{} records identical; {work} RK4 steps; CPU {cpu_s:.2} s \
         ({:.0} steps/s), GPU {gpu_s:.2} s ({:.0} steps/s, {} dispatches); statuses {by_status:?}",
        cases.len(),
        work as f64 / cpu_s,
        work as f64 / gpu_s,
        stats.dispatches
    );
    if let Some(d) = common::first_difference(&g, &cpu, rec::WORDS) {
        panic!("{what}: {d}");
    }
}

#[test]
fn random_trajectories_bit_identical_on_gpu() {
    gpu_parity(&random_cases(), "random");
}

#[test]
fn golden_trajectories_bit_identical_on_gpu() {
    let cases: Vec<ConingCase> = golden_cases().into_iter().map(|(_, c)| c).collect();
    gpu_parity(&cases, "golden");
    let cases: Vec<ConingCase> = golden_cases_by(Integrator::Lawson)
        .into_iter()
        .map(|(_, c)| c)
        .collect();
    gpu_parity(&cases, "golden, Lawson");
}

/// Lawson's integrator against RK4 and the f64 references: T*_fit within 1e-4 and P* within
/// 1e-5 (relative) of the f64 RK4 run and of the DOP853 reference on every golden case, and of
/// the f32 RK4 twin on every Table 1 row, with the right-hand sides each takes.
#[test]
fn lawson_matches_rk4_and_the_references_with_fewer_right_hand_sides() {
    let gold = golden_cases_by(Integrator::Lawson);
    let plans: Vec<ConingCase> = gold.iter().map(|(_, c)| *c).collect();
    let records = run_cases_cpu(&plans, u32::MAX);
    let mut ratios = Vec::new();
    for ((g, c), r) in gold.iter().zip(records.chunks_exact(rec::WORDS)) {
        let res = result_of(c, r);
        assert_eq!(res.status, Status::Ok, "{}: {res:?}", g.id);
        let rhs = coning::work_rhs(r) as f64;
        ratios.push(4.0 * g.rk4_steps as f64 / rhs);
        for (name, got, rk4, reference, tol) in [
            ("T*_fit", res.t_fit, g.rk4[1], g.reference[1], 1e-4),
            ("P*", res.p_star, g.rk4[2], g.reference[2], 1e-5),
        ] {
            let (e_rk4, e_ref) = (rel(got, rk4), rel(got, reference));
            eprintln!(
                "{:32} {name} {got:.9}: f64 RK4 {e_rk4:.1e}, reference {e_ref:.1e}",
                g.id
            );
            assert!(
                e_rk4 < tol && e_ref < tol,
                "{}: {name} {got} vs f64 RK4 {rk4}, reference {reference}",
                g.id
            );
        }
    }
    eprintln!("golden: RK4 / Lawson right-hand sides {ratios:.1?}");
    let rows = dispersion::model::dualspin::table1::ROWS;
    let budget = dispersion::model::dualspin::table1::RHS_BUDGET;
    let by = |integrator| -> Vec<ConingCase> {
        rows.iter()
            .map(|row| {
                let o = SimOptions {
                    rhs_budget: budget,
                    integrator,
                    ..SimOptions::default()
                };
                ConingCase::new(Groups32::from_f64(&row.groups()), &o)
            })
            .collect()
    };
    let (lc, rc) = (by(Integrator::Lawson), by(Integrator::Rk4));
    let (lr, rr) = (run_cases_cpu(&lc, u32::MAX), run_cases_cpu(&rc, u32::MAX));
    for (i, (l, r)) in lr
        .chunks_exact(rec::WORDS)
        .zip(rr.chunks_exact(rec::WORDS))
        .enumerate()
    {
        let (a, b) = (result_of(&lc[i], l), result_of(&rc[i], r));
        eprintln!(
            "Table 1 row {i}: T*_fit {:.7} vs RK4 {:.7} ({:.1e}), P* {:.1e}, rhs {} vs {}",
            a.t_fit,
            b.t_fit,
            rel(a.t_fit, b.t_fit),
            rel(a.p_star, b.p_star),
            coning::work_rhs(l),
            coning::work_rhs(r)
        );
        assert!(
            rel(a.t_fit, b.t_fit) < 1e-4 && rel(a.p_star, b.p_star) < 1e-5,
            "Table 1 row {i}: {a:?} vs {b:?}"
        );
        assert!(
            coning::work_rhs(l) < coning::work_rhs(r),
            "row {i}: fewer right-hand sides"
        );
    }
}

/// Steps per second of the CPU twin on 1 and 2 threads and of the GPU (prints only).
#[test]
#[ignore = "timing only"]
fn throughput() {
    let mut rng = Mix(99);
    let opts = SimOptions {
        xi0: 0.01,
        rhs_budget: 200_000,
        integrator: Integrator::Rk4,
    };
    let cases: Vec<ConingCase> = (0..256)
        .map(|_| ConingCase::new(random_groups(&mut rng), &opts))
        .collect();
    let mut work = 0;
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let t0 = std::time::Instant::now();
        let r = pool.install(|| run_cases_cpu(&cases, u32::MAX));
        let s = t0.elapsed().as_secs_f64();
        work = r.chunks_exact(rec::WORDS).map(coning::work_steps).sum();
        eprintln!(
            "CPU twin, {threads} thread(s): {work} steps in {s:.2} s = {:.0} steps/s",
            work as f64 / s
        );
    }
    let Some(gpu) = common::gpu() else { return };
    let inputs = input_words(&cases);
    let mut g = vec![0u32; cases.len() * rec::WORDS];
    let pipeline = TrajectoryPipeline::new(&gpu, &ConingKernel).expect("pipeline");
    let t0 = std::time::Instant::now();
    pipeline
        .run(
            &gpu,
            &ConingKernel,
            &inputs,
            &mut g,
            GpuRunOptions::default(),
        )
        .expect("GPU run");
    let s = t0.elapsed().as_secs_f64();
    eprintln!(
        "GPU ({}): {work} steps in {s:.2} s = {:.0} steps/s (pipeline built before timing)",
        gpu.description().name,
        work as f64 / s
    );
}

#[test]
fn kernel_metadata_is_consistent() {
    let k = ConingKernel;
    assert_eq!(k.input_words(), coning::input::WORDS, "input words");
    assert_eq!(k.record_words(), rec::WORDS, "record words");
    let c = ConingCase::new(
        Groups32::from_f64(&golden()[0].groups),
        &SimOptions::default(),
    );
    let w = c.input.to_words();
    assert_eq!(Input::load(&w), c.input, "input round trip");
    assert_eq!(k.max_steps(&w), c.max_steps(), "max steps");
    let src = k.shader_source();
    let kernel_part = include_str!("../shaders/coning.wgsl");
    for bad in [
        "fma(",
        "sqrt(",
        "exp(",
        "log(",
        "sin(",
        "cos(",
        "pow(",
        "inverseSqrt(",
        "dot(",
        "mix(",
        "f16",
    ] {
        let hit = kernel_part.match_indices(bad).any(|(i, _)| {
            i == 0
                || !kernel_part.as_bytes()[i - 1].is_ascii_alphanumeric()
                    && kernel_part.as_bytes()[i - 1] != b'_'
        });
        assert!(!hit, "coning.wgsl uses the forbidden builtin {bad}");
    }
    assert!(
        src.contains(&format!("const R_WORDS: u32 = {}u;", rec::WORDS)),
        "layout constants are generated"
    );
}

/// Wider than `random_groups`: sigma to 31.6, eta to 100, rho to ±4, alpha down to beta1, so that
/// fast decays (|w| far below xi0, `flags::TINY`), near-neutral and unstable cases all occur.
fn wide_groups(rng: &mut Mix) -> Groups32 {
    let beta2 = rng.range(0.05, 0.95);
    let beta1 = rng.range(0.05, 1.9);
    let alpha = rng.range(beta1 + 0.001, 2.0);
    let gamma = if rng.next() < 0.3 {
        0.0
    } else {
        rng.range(0.0, 0.95) * beta2 * (1.0 - beta2)
    };
    let rho = rng.range(-4.0, 4.0);
    let r = rng.next();
    let sigma = 10f64.powf(rng.range(-1.0, 1.5));
    let lam = (rho * (alpha - 1.0) + beta1 - r).abs().max(0.01);
    let eta = (sigma / lam * 5f64.powf(rng.range(-1.0, 1.0))).min(100.0);
    Groups32::from_f64(&Groups {
        alpha,
        beta1,
        beta2,
        gamma,
        rho,
        r,
        sigma,
        eta,
    })
}

#[test]
#[ignore = "slow on lavapipe: 2000 wide random trajectories"]
fn wide_random_scan_bit_identical_on_gpu() {
    let mut rng = Mix(31);
    let opts = SimOptions {
        xi0: 0.01,
        rhs_budget: 80_000,
        integrator: Integrator::Rk4,
    };
    let cases: Vec<ConingCase> = (0..2000)
        .map(|_| ConingCase::new(wide_groups(&mut rng), &opts))
        .collect();
    let cpu = run_cases_cpu(&cases, u32::MAX);
    let mut counts = std::collections::BTreeMap::new();
    for r in cpu.chunks_exact(rec::WORDS) {
        for (bit, name) in [
            (flags::GREW, "grew"),
            (flags::RESTARTED, "restarted"),
            (flags::TINY, "tiny"),
            (flags::DIVERGED, "diverged"),
            (flags::CROSSED, "crossed"),
        ] {
            if r[rec::FLAGS] & bit != 0 {
                *counts.entry(name).or_insert(0) += 1;
            }
        }
    }
    eprintln!("wide scan flags: {counts:?}");
    gpu_parity(&cases, "wide");
}

/// The f32 twin against the f64 reference over wide random cases: same status, and the measures
/// close wherever the fit is well conditioned. Prints the distribution of the deviations.
#[test]
#[ignore = "slow: 400 f64 reference simulations"]
fn wide_random_twin_agrees_with_f64_reference() {
    use rayon::prelude::*;
    let mut rng = Mix(32);
    let opts = SimOptions {
        xi0: 0.01,
        rhs_budget: 80_000,
        integrator: Integrator::Rk4,
    };
    let cases: Vec<ConingCase> = (0..400)
        .map(|_| ConingCase::new(wide_groups(&mut rng), &opts))
        .collect();
    let cpu = run_cases_cpu(&cases, u32::MAX);
    let refs: Vec<_> = cases
        .par_iter()
        .map(|c| sim::simulate(&c.input.groups.to_f64(), &opts))
        .collect();
    let mut devs = [Vec::new(), Vec::new(), Vec::new()];
    let mut status_diff = 0;
    for ((c, r), want) in cases.iter().zip(cpu.chunks_exact(rec::WORDS)).zip(&refs) {
        let got = result_of(c, r);
        if got.status != want.status || got.steps != want.steps {
            status_diff += 1;
            eprintln!(
                "status/steps differ: {:?} {} vs {:?} {} for {:?}",
                got.status, got.steps, want.status, want.steps, c.input.groups
            );
            continue;
        }
        for (i, (a, b)) in [
            (got.t_37, want.t_37),
            (got.t_fit, want.t_fit),
            (got.p_star, want.p_star),
        ]
        .into_iter()
        .enumerate()
        {
            if a.is_finite() && b.is_finite() {
                if rel(a, b) > 1e-3 {
                    eprintln!(
                        "outlier {i}: twin {a} vs f64 {b} ({:.1e}); k_stop {} k1 {} T_lin {} P_lin {} substeps {} {:?} flags {:#x} {:?}",
                        rel(a, b),
                        r[rec::K_STOP],
                        r[rec::K1],
                        c.t_lin,
                        c.p_lin,
                        c.substeps,
                        want.status,
                        r[rec::FLAGS],
                        c.input.groups
                    );
                }
                devs[i].push(rel(a, b));
            } else {
                assert!(a.is_nan() == b.is_nan(), "{:?}: {a} vs {b}", c.input.groups);
            }
        }
    }
    for (name, d) in ["T37", "Tfit", "P*"].iter().zip(devs.iter_mut()) {
        d.sort_by(f64::total_cmp);
        let q = |p: f64| d[((d.len() - 1) as f64 * p) as usize];
        eprintln!(
            "{name}: n {} median {:.1e} p90 {:.1e} p99 {:.1e} max {:.1e}",
            d.len(),
            q(0.5),
            q(0.9),
            q(0.99),
            q(1.0)
        );
    }
    eprintln!(
        "{status_diff} of {} differ in status or stop sample",
        cases.len()
    );
    // Measured: T37 max 1.9e-6, P* max 7.6e-5, Tfit p99 1.3e-4 (the largest deviations are nearly
    // neutral runs, |T*| ~ 1e7, where the rate itself is off by ~1e-9 per tau).
    let p99 = |d: &Vec<f64>| d[(d.len() - 1) * 99 / 100];
    assert!(devs[0].last().is_some_and(|&m| m < 1e-4), "T37 deviation");
    assert!(devs[2].last().is_some_and(|&m| m < 1e-3), "P* deviation");
    assert!(p99(&devs[1]) < 1e-3, "Tfit deviation (p99)");
    assert!(
        status_diff <= cases.len() / 100,
        "{status_diff} status differences"
    );
}

/// Right-hand sides per trajectory over 3000 cases of the charts' ranges (`wide_groups`: sigma
/// 0.1-31.6, eta about its optimum x/÷ 5, rho ±4), at the default budget: Lawson's counted, and
/// RK4's over the same span of the same grid (`substeps` RK4 steps per grid point, the grid
/// points Lawson's samples cover), as an uncapped RK4 run would take them.
#[test]
fn wide_population_costs_far_fewer_right_hand_sides() {
    let mut rng = Mix(33);
    let groups: Vec<Groups32> = (0..3000).map(|_| wide_groups(&mut rng)).collect();
    let cases: Vec<ConingCase> = groups
        .iter()
        .map(|g| ConingCase::new(*g, &with(Integrator::Lawson)))
        .collect();
    let records = run_cases_cpu(&cases, u32::MAX);
    let (mut lawson, mut rk4, mut capped) = (Vec::new(), Vec::new(), 0);
    for ((g, c), r) in groups
        .iter()
        .zip(&cases)
        .zip(records.chunks_exact(rec::WORDS))
    {
        let plan = ConingCase::new(*g, &with(Integrator::Rk4));
        lawson.push(coning::work_rhs(r) as f64);
        rk4.push((4 * plan.substeps * coning::work_steps(r) * sim::LAWSON_STRIDE) as f64);
        capped += usize::from(result_of(c, r).status == Status::Capped);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (ml, mr) = (mean(&lawson), mean(&rk4));
    let (dl, dr) = (median(&mut lawson), median(&mut rk4));
    eprintln!(
        "right-hand sides per trajectory: Lawson median {dl:.3e} mean {ml:.3e}, RK4 median {dr:.3e} \
         mean {mr:.3e}: {:.1}x and {:.1}x fewer; 99th percentile Lawson {:.3e}, RK4 {:.3e}; \
         {capped} of 3000 capped",
        dr / dl,
        mr / ml,
        lawson[lawson.len() * 99 / 100],
        rk4[rk4.len() * 99 / 100]
    );
    assert!(dr / dl >= 20.0 && mr / ml >= 20.0, "at least 20x fewer");
    assert!(capped * 100 < 3000, "under 1% capped: {capped}");
}
