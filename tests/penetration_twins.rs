//! The f32 penetration kernel (`src/kernels/penetration/` + `shaders/penetration.wgsl`):
//! golden rows G1-G9 of `tests/data/penetration_cases.md` §4 on the CPU twin and the GPU, agreement with the
//! f64 reference model over random inputs spanning the design's ranges, CPU vs GPU bit identity
//! on a dispersed study and on every model option, invalid samples, and the shader's op policy.

mod common;

use dispersion::engine::cpu::CpuBackend;
use dispersion::kernels::Kernel;
use dispersion::kernels::common::KernelParams;
use dispersion::kernels::penetration as pen;
use dispersion::kernels::penetration::layout::{
    self, INVALID_RULES, MAX_INPUTS, N_BASE_INPUTS, N_OUTPUTS, flags,
};
use dispersion::kernels::penetration::setup::{LimitState, PenetrationConsts, PenetrationKernel};
use dispersion::model::penetration::{
    self as model, AddedMass, ForceModel, LockingMode, Options, Projectile, ProjectileMass, Target,
};
use dispersion::sampling::dist::{Descriptor, Distribution as D};
use dispersion::sampling::philox::draw;

/// Output positions in the record after the inputs.
const U_P: usize = 0;
const EPS: usize = 1;
const RHO_L: usize = 2;
const B1: usize = 3;
const B2: usize = 4;
const P_S: usize = 5;
const MU: usize = 6;
const V0: usize = 7;
const Q_T: usize = 8;
const Q_D: usize = 9;
const SHALLOW: usize = 10;

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { ((a - b) / b).abs() }
}

fn opts(locking: LockingMode, force: ForceModel, added_mass: AddedMass) -> Options {
    Options {
        locking,
        force,
        added_mass,
    }
}

const DEFAULT: Options = Options {
    locking: LockingMode::Impedance,
    force: ForceModel::Projected,
    added_mass: AddedMass::Included,
};

/// Slot values of a steel sphere (D = 3.175 mm) on `t` at `v`.
fn slots(t: &Target, v: f64) -> Vec<f64> {
    vec![
        3.175e-3,
        Projectile::STEEL_DENSITY,
        t.density,
        t.yield_stress,
        t.youngs_modulus,
        t.tangent_modulus,
        t.c0,
        t.s,
        Projectile::STEEL_C0,
        Projectile::STEEL_S,
        v,
    ]
}

/// The f64 model's inputs for slot values (11 or 12).
fn model_inputs(x: &[f64]) -> model::Inputs {
    model::Inputs {
        projectile: Projectile {
            diameter: x[0],
            mass: ProjectileMass::Density(x[1]),
            c0: x[8],
            s: x[9],
        },
        target: Target {
            density: x[2],
            yield_stress: x[3],
            youngs_modulus: x[4],
            tangent_modulus: x[5],
            shear_modulus: x.get(11).copied(),
            c0: x[6],
            s: x[7],
        },
        velocity: x[10],
    }
}

/// The f32 model on slot values rounded to f32.
fn f32_model(o: &Options, x: &[f64]) -> pen::Outputs {
    let pc = PenetrationConsts::new(o, &LimitState::default()).expect("valid options");
    let mut xs = [0.0f32; MAX_INPUTS];
    for (d, s) in xs.iter_mut().zip(x) {
        *d = *s as f32;
    }
    pen::model(&pc, &xs, x.len())
}

struct Golden {
    id: &'static str,
    target: Target,
    v: f64,
    options: Options,
    /// eps_l, B1, B2, p_s, mu, v0, q_t, q_t/D.
    want: [f64; 8],
}

fn golden() -> Vec<Golden> {
    use AddedMass::{Included as Am, Neglected as NoAm};
    use ForceModel::{Cosine, Projected};
    use LockingMode::*;
    let (al24, al61) = (Target::AL_2024_T3, Target::AL_6061_T6);
    let g = |id, target, v, options, want| Golden {
        id,
        target,
        v,
        options,
        want,
    };
    vec![
        g(
            "G1",
            al24,
            5000.0,
            opts(Impedance, Projected, Am),
            [
                0.341239907553,
                0.457221679261,
                1.03523282104,
                698516217.629,
                0.121658825803,
                4220.94459672,
                0.0155221964856,
                4.88888078287,
            ],
        ),
        g(
            "G2",
            al24,
            5000.0,
            opts(Incompressible, Projected, Am),
            [
                0.0,
                1.0,
                1.5,
                1951391747.36,
                0.266082802548,
                3992.23586055,
                0.0105480884147,
                3.32223257154,
            ],
        ),
        g(
            "G3",
            al24,
            2000.0,
            opts(Impedance, Projected, Am),
            [
                0.191203429586,
                0.524110892747,
                1.07421679284,
                893838274.125,
                0.139456895188,
                1658.75200817,
                0.00893899854644,
                2.81543261305,
            ],
        ),
        g(
            "G4",
            al24,
            8000.0,
            opts(Impedance, Projected, NoAm),
            [
                0.426484032145,
                0.431162551918,
                1.02310452374,
                608972545.265,
                0.0,
                6667.35566641,
                0.0171642332372,
                5.40605771251,
            ],
        ),
        g(
            "G5",
            al61,
            3000.0,
            opts(Rigid, Projected, Am),
            [
                0.320170757737,
                0.46465782898,
                1.03904275358,
                376424863.177,
                0.119997144433,
                2540.64171861,
                0.0144921545458,
                4.56445812465,
            ],
        ),
        g(
            "G6",
            al24,
            5000.0,
            opts(Impedance, Cosine, Am),
            [
                0.341239907553,
                0.457221679261,
                1.03523282104,
                698516217.629,
                0.0811058838689,
                4501.54231529,
                0.0249956845748,
                7.872656559,
            ],
        ),
        g(
            "G7",
            al24,
            300.0,
            opts(Incompressible, Projected, Am),
            [
                0.0,
                1.0,
                1.5,
                1951391747.36,
                0.266082802548,
                0.0,
                0.00088694775087,
                0.279353622321,
            ],
        ),
        g(
            "G8",
            al24,
            1000.0,
            opts(Given(0.003), Projected, Am),
            [
                0.003,
                0.858350093249,
                1.35963761839,
                1853851883.06,
                0.228392198379,
                707.374730787,
                0.00348517861221,
                1.09769405109,
            ],
        ),
        g(
            "G9",
            al61,
            10000.0,
            opts(Impedance, Cosine, NoAm),
            [
                0.465577389653,
                0.420918535345,
                1.01890361182,
                283692592.478,
                0.0,
                8999.14761066,
                0.0376451695861,
                11.8567463263,
            ],
        ),
    ]
}

/// Golden outputs of a record's output words (eps_l, B1, B2, p_s, mu, v0, q_t, q_t/D).
fn golden_view(v: &[f32; 11]) -> [f64; 8] {
    [EPS, B1, B2, P_S, MU, V0, Q_T, Q_D].map(|i| f64::from(v[i]))
}

const NAMES: [&str; 8] = ["eps_l", "B1", "B2", "p_s", "mu", "v0", "q_t", "q_t/D"];

/// Relative error of each golden quantity; zeros compare absolutely.
fn golden_errors(got: &[f64; 8], want: &[f64; 8]) -> [f64; 8] {
    let mut e = [0.0; 8];
    for i in 0..8 {
        e[i] = if want[i] == 0.0 {
            got[i].abs()
        } else {
            rel(got[i], want[i])
        };
    }
    e
}

/// Golden tolerance: 1e-5 relative on q_t (the brief) and on every other quantity.
const GOLDEN_TOL: f64 = 1e-5;

#[test]
fn golden_rows_on_the_cpu_twin() {
    let mut worst = 0.0f64;
    for g in golden() {
        let o = f32_model(&g.options, &slots(&g.target, g.v));
        assert_eq!(
            o.flags & flags::INVALID_MASK,
            0,
            "{}: flags {:#x}",
            g.id,
            o.flags
        );
        let e = golden_errors(&golden_view(&o.values), &g.want);
        for (i, err) in e.iter().enumerate() {
            assert!(
                *err < GOLDEN_TOL,
                "{} {}: {} vs {} (rel {err:.2e})",
                g.id,
                NAMES[i],
                o.values[[EPS, B1, B2, P_S, MU, V0, Q_T, Q_D][i]],
                g.want[i]
            );
        }
        let shallow = g.id == "G7";
        assert_eq!(
            o.values[SHALLOW],
            if shallow { 1.0 } else { 0.0 },
            "{} shallow",
            g.id
        );
        assert_eq!(
            o.flags & flags::SHALLOW_STOP != 0,
            shallow,
            "{} shallow flag",
            g.id
        );
        let q = e[6];
        eprintln!(
            "{}: q_t rel err {q:.2e}, worst of all outputs {:.2e}",
            g.id,
            e.iter().fold(0.0f64, |a, b| a.max(*b))
        );
        worst = worst.max(e.iter().fold(0.0, |a, b| a.max(*b)));
    }
    eprintln!("golden rows, CPU twin: worst relative error {worst:.2e}");
}

/// A kernel of fixed inputs (every sample the same) for `x`.
fn fixed_kernel(o: &Options, x: &[f64], limits: &LimitState) -> PenetrationKernel {
    let dists: Vec<Descriptor> = x
        .iter()
        .enumerate()
        .map(|(i, v)| D::Fixed(*v).descriptor(i as u32))
        .collect();
    PenetrationKernel::new(KernelParams::new([5, 6], 0), dists, o, limits).expect("valid kernel")
}

fn cpu_records(k: &dyn Kernel, start: u64, n: u64, threads: Option<usize>) -> Vec<u32> {
    let mut out = vec![0u32; n as usize * k.record_words()];
    CpuBackend::new(threads).eval(k, start, n, &mut out);
    out
}

#[test]
fn golden_rows_on_the_gpu() {
    let Some(mut gpu) = common::gpu() else { return };
    for g in golden() {
        let x = slots(&g.target, g.v);
        let k = fixed_kernel(&g.options, &x, &LimitState::default());
        let w = k.record_words();
        let mut rec = vec![0u32; 4 * w];
        gpu.eval(&k, 0, 4, &mut rec).expect("GPU evaluation");
        let cpu = cpu_records(&k, 0, 4, Some(1));
        if let Some(d) = common::first_difference(&rec, &cpu, w) {
            panic!("{}: GPU vs CPU: {d}", g.id);
        }
        let mut v = [0.0f32; 11];
        for (i, o) in v.iter_mut().enumerate() {
            *o = f32::from_bits(rec[x.len() + i]);
        }
        let e = golden_errors(&golden_view(&v), &g.want);
        assert!(
            e.iter().all(|x| *x < GOLDEN_TOL),
            "{} on the GPU: errors {e:?}",
            g.id
        );
    }
}

/// Uniform in [lo, hi] from a Philox word.
fn uni(w: u32, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((f64::from(w) + 0.5) / 4_294_967_296.0)
}

/// Log-uniform in [lo, hi].
fn log_uni(w: u32, lo: f64, hi: f64) -> f64 {
    (lo.ln() + (hi / lo).ln() * ((f64::from(w) + 0.5) / 4_294_967_296.0)).exp()
}

/// Random slot values over (and beyond) the design's ranges: V 50 m/s - 15 km/s, projectiles
/// from aluminium to tungsten, targets from magnesium to copper, Et from 0, and an explicit G in
/// a third of the cases.
fn random_slots(i: u64) -> Vec<f64> {
    let a = draw([0x1234, 0x5678], i, 0, 9);
    let b = draw([0x1234, 0x5678], i, 1, 9);
    let c = draw([0x1234, 0x5678], i, 2, 9);
    let e = uni(b[0], 40e9, 210e9);
    let mut x = vec![
        log_uni(a[0], 0.5e-3, 20e-3),
        uni(a[1], 2500.0, 19_300.0),
        uni(a[2], 1700.0, 8900.0),
        log_uni(a[3], 0.05e9, 1.5e9),
        e,
        if b[1].is_multiple_of(8) {
            0.0
        } else {
            uni(b[1], 0.0, 5e9)
        },
        uni(b[2], 3900.0, 6000.0),
        uni(b[3], 1.0, 1.8),
        uni(c[0], 3000.0, 5500.0),
        uni(c[1], 1.0, 1.8),
        log_uni(c[2], 50.0, 15_000.0),
    ];
    if c[3].is_multiple_of(3) {
        x.push(e / uni(c[3], 2.5, 3.0));
    }
    x
}

/// Largest relative error per output of the f32 kernel against the f64 model, on f32-exact
/// inputs (so input rounding is not counted).
#[derive(Default, Debug)]
struct Errors {
    q_t: f64,
    q_d: f64,
    eps: f64,
    b: f64,
    p_s: f64,
    mu: f64,
    /// |v0 - v0_ref| / V: v0 itself goes to 0 at the shallow-stop threshold.
    v0: f64,
    n: usize,
    shallow: usize,
    elastic: usize,
}

fn compare(o: &Options, n: u64, salt: u64) -> Errors {
    let mut er = Errors::default();
    for i in 0..n {
        let x: Vec<f64> = random_slots(i + salt)
            .iter()
            .map(|v| f64::from(*v as f32))
            .collect();
        let Ok(r) = model::evaluate(&model_inputs(&x), o) else {
            continue;
        };
        let g = f32_model(o, &x);
        assert_eq!(
            g.flags & flags::INVALID_MASK,
            0,
            "valid in f64, flagged in f32: {x:?} {:#x}",
            g.flags
        );
        let v = |k: usize| f64::from(g.values[k]);
        er.q_t = er.q_t.max(rel(v(Q_T), r.q_t));
        er.q_d = er.q_d.max(rel(v(Q_D), r.q_t_over_d));
        er.eps = er.eps.max(if r.eps_l == 0.0 {
            v(EPS).abs()
        } else {
            rel(v(EPS), r.eps_l)
        });
        er.b = er.b.max(rel(v(B1), r.b1)).max(rel(v(B2), r.b2));
        er.p_s = er.p_s.max(rel(v(P_S), r.p_s));
        er.mu = er.mu.max(if r.mu == 0.0 {
            v(MU).abs()
        } else {
            rel(v(MU), r.mu)
        });
        er.v0 = er.v0.max((v(V0) - r.v0).abs() / x[10]);
        if let Some(u) = r.u_p {
            assert!(rel(v(U_P), u) < 1e-5, "u_p {} vs {u} at {x:?}", v(U_P));
        } else {
            assert!(g.values[U_P].is_nan(), "u_p is NaN without a Hugoniot");
        }
        assert!(rel(v(RHO_L), r.rho_l) < 1e-5, "rho_l at {x:?}");
        er.shallow += usize::from(r.shallow_stop);
        let g_mod = x.get(11).copied().unwrap_or(x[4] / 3.0);
        er.elastic += usize::from(r.eps_l < -(-x[3] / (2.0 * g_mod)).exp_m1());
        er.n += 1;
    }
    er
}

/// f32 vs f64 over random inputs: the default model on 10^4 samples, every option on 2000.
/// Bound: 1e-5 relative on q_t (the design expects 1e-6 to 1e-5 in f32).
#[test]
fn f32_kernel_against_f64_model_over_random_inputs() {
    use AddedMass::{Included as Am, Neglected as NoAm};
    use ForceModel::{Cosine, Projected};
    use LockingMode::*;
    let cases = [
        ("default (impedance, projected, AM)", DEFAULT, 10_000),
        ("rigid", opts(Rigid, Projected, Am), 2000),
        ("sphere", opts(Sphere, Projected, Am), 2000),
        ("incompressible", opts(Incompressible, Projected, Am), 2000),
        (
            "given eps_l = 0.003",
            opts(Given(0.003), Projected, Am),
            2000,
        ),
        ("given eps_l = 0.9", opts(Given(0.9), Projected, Am), 2000),
        ("no added mass", opts(Impedance, Projected, NoAm), 2000),
        ("cosine", opts(Impedance, Cosine, Am), 2000),
        (
            "cosine, no AM, incompressible",
            opts(Incompressible, Cosine, NoAm),
            2000,
        ),
    ];
    for (k, (name, o, n)) in cases.iter().enumerate() {
        let e = compare(o, *n, 1_000_000 * k as u64);
        eprintln!(
            "{name}: n = {} (shallow stops {}, elastic-zone branch {}): max rel err q_t {:.2e}, \
             q_t/D {:.2e}, eps_l {:.2e}, B1/B2 {:.2e}, p_s {:.2e}, mu {:.2e}, |dv0|/V {:.2e}",
            e.n, e.shallow, e.elastic, e.q_t, e.q_d, e.eps, e.b, e.p_s, e.mu, e.v0
        );
        assert!(
            e.n as u64 > n * 9 / 10,
            "{name}: too many invalid samples ({})",
            e.n
        );
        assert!(e.q_t < 1e-5 && e.q_d < 1e-5, "{name}: q_t {:.2e}", e.q_t);
        assert!(
            e.eps < 1e-5 && e.b < 1e-5 && e.p_s < 1e-5 && e.mu < 1e-5,
            "{name}: {e:?}"
        );
        assert!(e.v0 < 1e-5, "{name}: v0 {:.2e}", e.v0);
    }
}

/// `j(1; mu)` of the kernels (series in `mu/(1 + mu)` up to `mu = 1`, closed form above)
/// against the f64 reference `j(zeta; mu)` (closed form, or its own series in `mu` below 1e-4),
/// as scalar and as lanes, from no added mass to `mu = 1e4`, across the switch.
#[test]
fn j_of_one_against_the_f64_reference_on_both_branches() {
    use dispersion::exact::Lanes;
    let mut mus = vec![0.0, 1e-7, 1e-4, 0.999_999, 1.0, 1.000_001];
    mus.extend((0..400).map(|i| 10f64.powf(-6.0 + 10.0 * f64::from(i) / 399.0)));
    let mut worst = (0.0, 0.0);
    for chunk in mus.chunks(16) {
        let mut lanes = [0.0f32; 16];
        for (l, &mu) in lanes.iter_mut().zip(chunk) {
            *l = mu as f32;
        }
        let got_lanes = pen::j_one(Lanes(lanes)).0;
        for (i, &mu) in chunk.iter().enumerate() {
            let mu32 = mu as f32;
            let got = pen::j_one(mu32);
            assert_eq!(got.to_bits(), got_lanes[i].to_bits(), "lanes at mu = {mu}");
            let want = model::depth::j_integral(1.0, f64::from(mu32));
            let e = rel(f64::from(got), want);
            if e > worst.0 {
                worst = (e, mu);
            }
        }
    }
    eprintln!(
        "j(1; mu): worst relative error {:.2e} at mu = {:.3e}",
        worst.0, worst.1
    );
    assert!(worst.0 < 5e-7, "j(1; mu) worst error {worst:?}");
}

/// Units of the study below: SI.
fn steel_on_2024_dists() -> Vec<Descriptor> {
    let lognormal = |mean: f64, cov: f64| {
        let s2 = (1.0 + cov * cov).ln();
        D::LogNormal {
            mu: mean.ln() - 0.5 * s2,
            sigma: s2.sqrt(),
        }
    };
    let d = [
        D::Normal {
            mean: 3.175e-3,
            sd: 3.175e-3 * 0.003,
        },
        D::Normal {
            mean: 7850.0,
            sd: 7850.0 * 0.005,
        },
        D::Normal {
            mean: 2785.0,
            sd: 2785.0 * 0.005,
        },
        lognormal(345e6, 0.07),
        D::Normal {
            mean: 73.1e9,
            sd: 73.1e9 * 0.02,
        },
        lognormal(0.8e9, 0.4),
        D::Normal {
            mean: 5328.0,
            sd: 53.28,
        },
        D::Normal {
            mean: 1.338,
            sd: 0.04,
        },
        D::Normal {
            mean: 4570.0,
            sd: 45.7,
        },
        D::Normal {
            mean: 1.49,
            sd: 0.045,
        },
        D::TruncatedNormal {
            mean: 6500.0,
            sd: 500.0,
            min: 5000.0,
            max: 8000.0,
        },
    ];
    d.iter()
        .enumerate()
        .map(|(i, d)| d.descriptor(i as u32))
        .collect()
}

const PLATE: LimitState = LimitState {
    h: 0.035,
    perforation_factor: 1.0 / 1.8,
    spall_factor: 1.0 / 3.0,
};

fn study_kernel(o: &Options, dists: Vec<Descriptor>) -> PenetrationKernel {
    PenetrationKernel::new(KernelParams::new([20_261_214, 0], 0), dists, o, &PLATE)
        .expect("valid kernel")
}

/// Counts of the flag bits over records.
fn flag_counts(rec: &[u32], w: usize) -> [usize; 5] {
    let mut c = [0usize; 5];
    for r in rec.chunks_exact(w) {
        let f = r[w - 1];
        for (b, n) in c.iter_mut().take(4).enumerate() {
            *n += usize::from(f & (1 << b) != 0);
        }
        c[4] += usize::from(f & flags::INVALID_MASK != 0);
    }
    c
}

#[test]
fn dispersed_steel_on_2024_cpu_gpu_identical() {
    let k = study_kernel(&DEFAULT, steel_on_2024_dists());
    let n = 100_000;
    let Some(rec) = common::twin_parity(&k, 0, n, &k.column_names()) else {
        return;
    };
    let w = k.record_words();
    let c = flag_counts(&rec, w);
    eprintln!(
        "1e5 samples identical; q_t > h: {}, perforation: {}, spall: {}, shallow: {}, invalid: {}",
        c[0], c[1], c[2], c[3], c[4]
    );
    assert_eq!(c[4], 0, "no invalid samples in this study");
}

/// The same study's records do not depend on the thread count or the range split.
#[test]
fn records_independent_of_threads_and_split() {
    let k = study_kernel(&DEFAULT, steel_on_2024_dists());
    let w = k.record_words();
    let all = cpu_records(&k, 0, 20_000, Some(2));
    let one = cpu_records(&k, 0, 20_000, Some(1));
    assert_eq!(all, one, "1 vs 2 threads");
    let tail = cpu_records(&k, 12_345, 20_000 - 12_345, Some(2));
    assert_eq!(&all[12_345 * w..], &tail[..], "split range");
    let mut scalar = vec![0u32; all.len()];
    for (i, r) in scalar.chunks_mut(w).enumerate() {
        k.eval_cpu(i as u64, r);
    }
    assert_eq!(
        all, scalar,
        "the vectorized CPU path equals the scalar twin"
    );
}

/// Wide inputs that exercise every branch: shallow stops at low V, the elastic-zone branch,
/// and invalid samples (negative densities and strengths from wide normals).
fn wide_dists(with_g: bool) -> Vec<Descriptor> {
    let mut d = vec![
        D::Uniform {
            min: 1e-3,
            max: 10e-3,
        },
        // Wide enough for negative densities and for light spheres in dense targets, whose
        // added-mass ratios above 1 take j(1; mu) from its series to the closed form.
        D::Normal {
            mean: 7850.0,
            sd: 3500.0,
        },
        D::Normal {
            mean: 5000.0,
            sd: 4000.0,
        },
        D::LogNormal {
            mu: (345e6f64).ln(),
            sigma: 0.5,
        },
        D::Normal {
            mean: 73.1e9,
            sd: 10e9,
        },
        D::Normal {
            mean: 0.8e9,
            sd: 0.5e9,
        },
        D::Normal {
            mean: 5328.0,
            sd: 300.0,
        },
        D::Uniform { min: 0.5, max: 1.7 },
        D::Normal {
            mean: 4570.0,
            sd: 300.0,
        },
        D::Uniform { min: 1.2, max: 1.7 },
        D::LogNormal {
            mu: (1500.0f64).ln(),
            sigma: 1.3,
        },
    ];
    if with_g {
        d.push(D::Normal {
            mean: 26e9,
            sd: 10e9,
        });
    }
    d.iter()
        .enumerate()
        .map(|(i, d)| d.descriptor(i as u32))
        .collect()
}

/// Every locking mode and force model, with and without added mass.
fn every_option() -> [Options; 8] {
    use AddedMass::{Included as Am, Neglected as NoAm};
    use ForceModel::{Cosine, Projected};
    use LockingMode::*;
    [
        opts(Impedance, Projected, Am),
        opts(Rigid, Projected, Am),
        opts(Sphere, Projected, Am),
        opts(Incompressible, Projected, Am),
        opts(Given(0.003), Projected, Am),
        opts(Impedance, Projected, NoAm),
        opts(Impedance, Cosine, Am),
        opts(Sphere, Cosine, NoAm),
    ]
}

#[test]
fn every_option_cpu_gpu_identical() {
    for (i, o) in every_option().iter().enumerate() {
        for with_g in [false, true] {
            let k = study_kernel(o, wide_dists(with_g));
            let Some(rec) = common::twin_parity(&k, 1000 * i as u64, 4000, &k.column_names())
            else {
                return;
            };
            let w = k.record_words();
            let c = flag_counts(&rec, w);
            let mu_above_1 = rec
                .chunks_exact(w)
                .filter(|r| f32::from_bits(r[w - N_OUTPUTS + MU]) > 1.0)
                .count();
            eprintln!(
                "{o:?} G={with_g}: identical; shallow {}, invalid {}, mu > 1: {mu_above_1}",
                c[3], c[4]
            );
            assert!(
                c[3] > 0 && c[4] > 0,
                "{o:?}: the wide study exercises shallow stops and invalid samples"
            );
            assert!(
                o.added_mass == AddedMass::Neglected || mu_above_1 > 0,
                "{o:?}: the wide study reaches mu > 1 (the closed form of j(1; mu) when projected)"
            );
        }
    }
}

/// The vectorized CPU path (lanes) equals the scalar twin for every option on the wide inputs
/// (shallow stops patched lane by lane, blocks that mix both `p_s` branches and both sides of
/// each dilogarithm, invalid samples) and on the steel-on-2024 study, whose blocks take one
/// side only (the lanes skip the other).
#[test]
fn lanes_equal_the_scalar_twin_for_every_option() {
    for o in &every_option() {
        let studies = [
            ("wide", wide_dists(false)),
            ("wide with G", wide_dists(true)),
            ("steel on 2024", steel_on_2024_dists()),
        ];
        for (name, dists) in studies {
            let wide = name.starts_with("wide");
            let k = study_kernel(o, dists);
            let w = k.record_words();
            let mut scalar = vec![0u32; 1000 * w];
            for (i, r) in scalar.chunks_mut(w).enumerate() {
                k.eval_cpu(77 + i as u64, r);
            }
            // 1000 samples: full lane blocks and a partial one at every block size.
            common::on_every_isa(|isa| {
                let lanes = cpu_records(&k, 77, 1000, Some(1));
                if let Some(d) = common::first_difference(&lanes, &scalar, w) {
                    panic!("{o:?} {name}, {}: lanes vs scalar: {d}", isa.name());
                }
            });
            let c = flag_counts(&scalar, w);
            assert!(
                !wide || (c[3] > 0 && c[4] > 0),
                "{o:?}: the wide study exercises shallow stops and invalid samples"
            );
        }
    }
}

#[test]
fn invalid_samples_get_nan_outputs_and_their_rule_bits() {
    let k = study_kernel(&DEFAULT, wide_dists(true));
    let n = 20_000;
    let w = k.record_words();
    let rec = cpu_records(&k, 0, n, None);
    let mut seen = 0u32;
    for r in rec.chunks_exact(w) {
        let x: Vec<f64> = r[..MAX_INPUTS]
            .iter()
            .map(|b| f64::from(f32::from_bits(*b)))
            .collect();
        let fl = r[w - 1];
        let reference = model::evaluate(&model_inputs(&x), &DEFAULT);
        // Skip the knife edge eps_l ~ 1, where f32 and f64 may round to different sides.
        let near_one = match reference {
            Ok(r) => r.eps_l > 1.0 - 1e-5,
            Err(model::InputError::LockingStrainTooLarge { value, .. }) => value < 1.0 + 1e-5,
            Err(_) => false,
        };
        if near_one {
            continue;
        }
        let f64_ok = reference.is_ok();
        let bad = fl & flags::INVALID_MASK;
        seen |= bad;
        assert_eq!(
            bad == 0,
            f64_ok,
            "f32 validity agrees with the f64 model at {x:?} ({fl:#x})"
        );
        let outs = &r[MAX_INPUTS..w - 1];
        if bad != 0 {
            assert!(
                outs.iter().all(|b| *b == 0x7FC0_0000),
                "canonical NaN outputs"
            );
            assert_eq!(fl & 0xF, 0, "no limit state counted for an invalid sample");
        } else {
            assert!(
                outs.iter().all(|b| f32::from_bits(*b).is_finite()),
                "finite outputs"
            );
        }
    }
    let sh = flags::INVALID_SHIFT;
    for (i, rule) in INVALID_RULES.iter().enumerate() {
        eprintln!(
            "rule {i} ({rule}): {}",
            if seen & (1 << (sh + i as u32)) != 0 {
                "seen"
            } else {
                "-"
            }
        );
    }
    // Negative densities, strengths and moduli from the wide normals, S < 1 locking past 1.
    for slot in [1, 2, 5, 11, 12] {
        assert!(
            seen & (1 << (sh + slot)) != 0,
            "rule {} never triggered",
            INVALID_RULES[slot as usize]
        );
    }
}

#[test]
fn limit_state_bits_follow_thresholds() {
    let k = study_kernel(&DEFAULT, steel_on_2024_dists());
    let w = k.record_words();
    let rec = cpu_records(&k, 0, 5000, None);
    for r in rec.chunks_exact(w) {
        let q = f64::from(f32::from_bits(r[N_BASE_INPUTS + Q_T]));
        let f = r[w - 1];
        assert_eq!(
            f & 1 != 0,
            q > f64::from(PLATE.h as f32),
            "bit 0 at q_t = {q}"
        );
        assert_eq!(
            f & 2 != 0,
            q > f64::from((PLATE.h / 1.8) as f32),
            "bit 1 at q_t = {q}"
        );
        assert_eq!(
            f & 4 != 0,
            q > f64::from((PLATE.h / 3.0) as f32),
            "bit 2 at q_t = {q}"
        );
    }
    // Factors of 0 switch the proxies off.
    let off = LimitState {
        h: 0.02,
        perforation_factor: 0.0,
        spall_factor: 0.0,
    };
    let k = PenetrationKernel::new(
        KernelParams::new([1, 2], 0),
        steel_on_2024_dists(),
        &DEFAULT,
        &off,
    )
    .expect("valid");
    let rec = cpu_records(&k, 0, 2000, None);
    assert!(
        rec.chunks_exact(w).all(|r| r[w - 1] & 6 == 0),
        "proxies off"
    );
    assert!(
        rec.chunks_exact(w).any(|r| r[w - 1] & 1 != 0),
        "q_t > 20 mm happens"
    );
}

#[test]
fn setup_errors_name_field_and_value() {
    let kp = KernelParams::new([0, 0], 0);
    let e = PenetrationKernel::new(
        kp.clone(),
        steel_on_2024_dists()[..10].to_vec(),
        &DEFAULT,
        &PLATE,
    )
    .expect_err("10 inputs");
    assert!(e.to_string().starts_with("inputs: 10 distributions"), "{e}");
    let bad = LimitState { h: -1.0, ..PLATE };
    let e = PenetrationKernel::new(kp.clone(), steel_on_2024_dists(), &DEFAULT, &bad)
        .expect_err("h < 0");
    assert_eq!(
        e.to_string(),
        "limit_state.h: -1: must be a finite number >= 0 (0 = off)"
    );
    let given = opts(
        LockingMode::Given(1.0),
        ForceModel::Projected,
        AddedMass::Included,
    );
    let e = PenetrationKernel::new(kp, steel_on_2024_dists(), &given, &PLATE).expect_err("eps 1");
    assert_eq!(
        e.to_string(),
        "options.eps_l: 1: must be a finite number in [0, 1)"
    );
}

/// The shader keeps the exact-op policy: no forbidden builtin, no float division, outside
/// comments.
#[test]
fn shader_uses_only_the_exact_op_set() {
    let src = include_str!("../shaders/penetration.wgsl");
    let code: String = src
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    for f in [
        "fma",
        "sqrt",
        "exp",
        "log",
        "sin",
        "cos",
        "pow",
        "inverseSqrt",
        "dot",
        "mix",
        "f16",
        "exp2",
        "log2",
    ] {
        let mut rest = code.as_str();
        while let Some(p) = rest.find(f) {
            let before = rest[..p].chars().last();
            let after = rest[p + f.len()..].trim_start().chars().next();
            let ident = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
            assert!(
                ident(before) || after != Some('('),
                "forbidden builtin {f}( in penetration.wgsl"
            );
            rest = &rest[p + f.len()..];
        }
    }
    assert!(!code.contains('/'), "no division in penetration.wgsl code");
}

/// Parse an exact WGSL hex-float literal `[-]0x1.hhhhhhpEf` (or `0.0f`).
fn parse_hex_f32(s: &str) -> f32 {
    let (neg, s) = s.strip_prefix('-').map_or((false, s), |r| (true, r));
    let s = s.trim_end_matches('f');
    if s == "0.0" {
        return if neg { -0.0 } else { 0.0 };
    }
    let body = s.strip_prefix("0x1.").expect("hex float");
    let (m, e) = body.split_once('p').expect("exponent");
    let m = u32::from_str_radix(m, 16).expect("mantissa") >> 1;
    let e: i32 = e.parse().expect("exponent");
    let bits = (u32::from(neg) << 31) | (((e + 127) as u32) << 23) | m;
    f32::from_bits(bits)
}

#[test]
fn generated_constants_are_exact_and_in_the_module() {
    let wgsl = layout::wgsl_constants();
    let table = layout::consts::table();
    for (name, v) in &table {
        let line = wgsl
            .lines()
            .find(|l| l.starts_with(&format!("const {name}: f32 = ")))
            .unwrap_or_else(|| panic!("{name} not emitted"));
        let lit = line
            .rsplit(' ')
            .next()
            .expect("literal")
            .trim_end_matches(';');
        assert_eq!(parse_hex_f32(lit).to_bits(), v.to_bits(), "{name}: {lit}");
    }
    let k = study_kernel(&DEFAULT, steel_on_2024_dists());
    let module = k.shader_source();
    for (name, _) in &table {
        assert!(
            module.contains(&format!("const {name}: f32")),
            "{name} in the module"
        );
    }
    // Every PEN_ constant the shader code uses is defined.
    let src = include_str!("../shaders/penetration.wgsl");
    let code: String = src
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    for tok in code.split(|c: char| !(c.is_alphanumeric() || c == '_')) {
        if tok.starts_with("PEN_") {
            assert!(
                table.iter().any(|(n, _)| n == tok),
                "{tok} used but not generated"
            );
        }
    }
}

/// CPU throughput of the kernel on the dispersed study, 1 and 2 threads (run with
/// `--ignored --nocapture`).
#[test]
#[ignore = "timing; run explicitly"]
fn cpu_throughput() {
    for (name, o) in [
        ("default", DEFAULT),
        (
            "cosine",
            opts(
                LockingMode::Impedance,
                ForceModel::Cosine,
                AddedMass::Included,
            ),
        ),
    ] {
        let k = study_kernel(&o, steel_on_2024_dists());
        let n = if name == "default" {
            1_000_000
        } else {
            100_000
        };
        for threads in [1, 2] {
            let _ = cpu_records(&k, 0, 10_000, Some(threads));
            let t = std::time::Instant::now();
            let rec = cpu_records(&k, 0, n, Some(threads));
            let s = t.elapsed().as_secs_f64();
            eprintln!(
                "{name}, {threads} thread(s): {:.3e} samples/s ({} words)",
                n as f64 / s,
                rec.len()
            );
        }
    }
}

/// Writes the showcase charts and CSV to `$PEN_CHART_DIR` for a visual check (run with
/// `--ignored`).
#[test]
#[ignore = "writes files; run explicitly"]
fn write_curve_charts() {
    use dispersion::model::penetration::curves::{Alloy, plot_speeds};
    use dispersion::report::curves::{curves_csv, curves_svg};
    let dir = std::env::var("PEN_CHART_DIR")
        .unwrap_or_else(|_| std::env::temp_dir().display().to_string());
    for (alloy, name) in [(Alloy::Al2024T3, "2024"), (Alloy::Al6061T6, "6061")] {
        std::fs::write(
            format!("{dir}/penetration_curves_{name}.svg"),
            curves_svg(alloy, &plot_speeds()),
        )
        .expect("write svg");
    }
    std::fs::write(
        format!("{dir}/penetration_curves.csv"),
        curves_csv(&plot_speeds()),
    )
    .expect("write csv");
}
