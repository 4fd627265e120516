//! Kernel `energy_sink`: sampling, the groups of Eqs. 1-4 (from physical inputs or given
//! directly), the energy-sink quantities of Eqs. 5-8, 27, 29 and the limit states, for one
//! sample. Twin of `shaders/energy_sink.wgsl`: the same functions in the same order.
//!
//! Degenerate cases have defined results, never a silent NaN: when the Eq. 5 denominator
//! vanishes (lambda = 0, eta = 0, Lambda = 0 or alpha rho + beta1 = 0) the decay rate is zero and
//! T is infinite, signed by Eq. 6 (+inf when Eq. 6 is exactly 0, "neutral"); P is infinite for
//! lambda = 0; |T|min is infinite when Lambda or alpha rho + beta1 vanishes.

use crate::exact::{Lanes, Mask, Real, div, finite, mad, mul, normal_or_zero, select};
use crate::kernels::common::{KernelParams, sample_inputs, sample_inputs_lanes};
use crate::lanes::LaneColumns;
use crate::model::dualspin::inputs::Form;
use crate::sampling::copula::Copula;
use crate::sampling::dist::Descriptor;

/// Input form: the nondimensional groups (alpha, beta1, beta2, rho, sigma, eta, r, omega, gamma).
pub const FORM_GROUPS: u32 = 0;
/// Input form: physical SI inputs with the platform inertias A1, A2 first.
pub const FORM_PHYSICAL_A: u32 = 1;
/// Input form: physical SI inputs with the system inertias I, J first.
pub const FORM_PHYSICAL_IJ: u32 = 2;

/// The kernel's code of each input form: the model names the forms, the kernel numbers them.
impl Form {
    pub fn code(self) -> u32 {
        match self {
            Form::Groups => FORM_GROUPS,
            Form::PhysicalA => FORM_PHYSICAL_A,
            Form::PhysicalIJ => FORM_PHYSICAL_IJ,
        }
    }
}

/// Number of input slots of each form.
pub const N_GROUP_INPUTS: usize = 9;
pub const N_PHYSICAL_INPUTS: usize = 13;
/// Largest number of input slots.
pub const MAX_INPUTS: usize = 13;

/// Output words after the inputs: groups (8), results (10), flags (1).
pub const N_OUTPUTS: usize = 19;

/// Flag bits of the last word of a record.
pub mod flags {
    /// Eq. 6 holds strictly: T > 0.
    pub const STABLE: u32 = 1 << 0;
    /// Eq. 6 is exactly zero ("neutral": T infinite).
    pub const NEUTRAL: u32 = 1 << 1;
    /// Limit state 1 failed: Eq. 6 not satisfied (unstable or neutral).
    pub const FAIL_UNSTABLE: u32 = 1 << 2;
    /// Limit state 2 failed: not (0 < T < t_max) (only when a t_max is set).
    pub const FAIL_T_MAX: u32 = 1 << 3;
    /// First invalid-input bit; the rule index is added (see `INVALID_RULES`).
    pub const INVALID_SHIFT: u32 = 8;
    /// First unrealizable-groups bit (see `UNREALIZABLE_RULES`).
    pub const UNREALIZABLE_SHIFT: u32 = 24;
    /// Unrealizable rule 2, gamma >= beta2 (1 - beta2): no positive bending inertia, so the
    /// equations of motion have no meaning (a simulated study does not integrate the sample).
    pub const NO_BENDING_INERTIA: u32 = 1 << (UNREALIZABLE_SHIFT + 2);
}

/// The rules whose violation makes a sample meaningless (bit `INVALID_SHIFT + i`).
pub const INVALID_RULES: [&str; 16] = [
    "beta1 > 0",
    "alpha > beta1",
    "0 < beta2 < 1",
    "sigma >= 0",
    "eta >= 0",
    "Omega > 0",
    "0 <= r <= 1",
    "masses mA, mB > 0",
    "inertias A1, A2, B1, B2 > 0 (A1 = I - B1, A2 = J - B2 - M (a+b)^2)",
    "distances a, b >= 0",
    "platform axial inertia A1 <= 2 A2",
    "rotor axial inertia B1 <= 2 B2",
    "stiffness k >= 0 and damping c >= 0",
    "gamma >= 0",
    "inputs and groups zero or in the f32 normal range (1.1754944e-38 <= |x| <= 3.4028235e38)",
    "non-finite output (the Eq. 6 product not finite, or T NaN)",
];

/// Bit index (after `INVALID_SHIFT`) of the f32-range rule.
const RULE_RANGE: u32 = 14;
/// Bit index (after `INVALID_SHIFT`) of the non-finite-output rule.
const RULE_NON_FINITE: u32 = 15;

/// Groups no pair of real axisymmetric bodies can produce (bit `UNREALIZABLE_SHIFT + i`):
/// computed anyway, flagged and counted.
pub const UNREALIZABLE_RULES: [&str; 3] = [
    "rotor: beta1 <= 2 (beta2 - gamma) (B1 <= 2 B2)",
    "platform: alpha - beta1 <= 2 (1 - beta2 - gamma) (A1 <= 2 A2)",
    "gamma < beta2 (1 - beta2)",
];

/// Column names of the outputs, in record order after the inputs.
pub const OUTPUT_NAMES: [&str; 18] = [
    "alpha",
    "beta1",
    "beta2",
    "rho",
    "sigma",
    "eta",
    "gamma",
    "r",
    "lambda",
    "Lambda",
    "T_tau",
    "T",
    "T_abs_min",
    "P",
    "dissipation",
    "sigma_min",
    "k_min",
    "decay_rate",
];

/// Whether an output means something in a study: `sigma_min` and `k_min` answer "for |T| >= t0"
/// and need `t0`; `k_min` is a stiffness (N m/rad) and needs the physical form. The kernel
/// computes them regardless; outputs and statistics leave them out.
pub fn output_meaningful(name: &str, form: Form, t0_set: bool) -> bool {
    match name {
        "sigma_min" => t0_set,
        "k_min" => t0_set && form.is_physical(),
        _ => true,
    }
}

/// The float output columns of a record, as (word after the inputs, name): the derived groups
/// (physical inputs only, without a second `r`), then the results that mean something.
pub fn output_columns(form: Form, t0_set: bool) -> impl Iterator<Item = (usize, &'static str)> {
    let first = if form.is_physical() { 0 } else { 8 };
    OUTPUT_NAMES
        .iter()
        .copied()
        .enumerate()
        .skip(first)
        .filter(move |&(_, name)| {
            !(form.is_physical() && name == "r") && output_meaningful(name, form, t0_set)
        })
}

/// Study constants of this kernel beyond the common ones (f32 bits in the uniform).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergySinkConsts {
    /// One of the `FORM_*` codes.
    pub form: u32,
    /// Required stabilizing time constant T0 for sigma_min, in the unit of T; 0 = none.
    pub t0: f32,
    /// Upper bound of T for limit state 2, in the unit of T; 0 = not set.
    pub t_max: f32,
    /// 1 when r outside [0, 1] is explicitly allowed.
    pub allow_r: u32,
}

/// The groups of Eqs. 1-4 and 22 plus gamma and Omega, from the sampled inputs: `f32` for one
/// sample, [`Lanes`] for many.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Groups<R = f32> {
    pub alpha: R,
    pub beta1: R,
    pub beta2: R,
    pub rho: R,
    pub sigma: R,
    pub eta: R,
    pub gamma: R,
    pub r: R,
    pub omega: R,
    /// J in kg m^2 (1 for the nondimensional form), for k_min.
    pub j: R,
}

/// Physical SI inputs to groups (Eqs. 1, 2, 3, 22) with the invalid-input bits.
#[inline(always)]
pub fn physical_groups<R: Real>(x: &[R], form: u32, allow_r: u32) -> (Groups<R>, R::Bits) {
    let c = R::splat;
    let (x1, x2, b1, b2, ma, mb, a, b) = (x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7]);
    let (k, cd, s, omega, r) = (x[8], x[9], x[10], x[11], x[12]);
    // Eqs. 1-3 and 22: the groups of a physical design (gamma = M a b / J).
    let m = div(mul(ma, mb), ma + mb);
    let ab = a + b;
    let mab2 = mul(mul(m, ab), ab);
    let ij = form == FORM_PHYSICAL_IJ;
    let a1 = if ij { x1 - b1 } else { x1 };
    let a2 = if ij { x2 - b2 - mab2 } else { x2 };
    let i_sys = a1 + b1;
    let j = if ij { x2 } else { a2 + b2 + mab2 };
    let rj = div(c(1.0), j);
    let g = Groups {
        alpha: mul(i_sys, rj),
        beta1: mul(b1, rj),
        beta2: mul(mad(mul(m, b), ab, b2), rj),
        rho: div(s, omega),
        sigma: div(k, mul(mul(j, omega), omega)),
        eta: div(cd, mul(j, omega)),
        gamma: mul(mul(mul(m, a), b), rj),
        r,
        omega,
        j,
    };
    let sh = flags::INVALID_SHIFT;
    let zero = c(0.0);
    let mut bad = R::bit(!omega.gt(zero), sh + 5)
        | R::bit(!(ma.gt(zero) & mb.gt(zero)), sh + 7)
        | R::bit(
            !(a1.gt(zero) & a2.gt(zero) & b1.gt(zero) & b2.gt(zero)),
            sh + 8,
        )
        | R::bit(!(a.ge(zero) & b.ge(zero)), sh + 9)
        | R::bit(!a1.le(c(2.0) * a2), sh + 10)
        | R::bit(!b1.le(c(2.0) * b2), sh + 11)
        | R::bit(!(k.ge(zero) & cd.ge(zero)), sh + 12);
    if allow_r == 0 {
        bad = bad | R::bit(!(r.ge(zero) & r.le(c(1.0))), sh + 6);
    }
    (g, bad)
}

/// Nondimensional inputs with the invalid-input bits (only rules that leave the model
/// meaningless; unrealizable groups are flagged separately).
#[inline(always)]
pub fn given_groups<R: Real>(x: &[R], allow_r: u32) -> (Groups<R>, R::Bits) {
    let c = R::splat;
    let g = Groups {
        alpha: x[0],
        beta1: x[1],
        beta2: x[2],
        rho: x[3],
        sigma: x[4],
        eta: x[5],
        r: x[6],
        omega: x[7],
        gamma: x[8],
        j: c(1.0),
    };
    let sh = flags::INVALID_SHIFT;
    let zero = c(0.0);
    let mut bad = R::bit(!g.beta1.gt(zero), sh)
        | R::bit(!g.alpha.gt(g.beta1), sh + 1)
        | R::bit(!(g.beta2.gt(zero) & g.beta2.lt(c(1.0))), sh + 2)
        | R::bit(!g.sigma.ge(zero), sh + 3)
        | R::bit(!g.eta.ge(zero), sh + 4)
        | R::bit(!g.omega.gt(zero), sh + 5)
        | R::bit(!g.gamma.ge(zero), sh + 13);
    if allow_r == 0 {
        bad = bad | R::bit(!(g.r.ge(zero) & g.r.le(c(1.0))), sh + 6);
    }
    (g, bad)
}

/// Unrealizable-groups bits (flag only).
#[inline(always)]
pub fn unrealizable<R: Real>(g: &Groups<R>) -> R::Bits {
    let c = R::splat;
    let sh = flags::UNREALIZABLE_SHIFT;
    let bg = g.beta2 - g.gamma;
    R::bit(!g.beta1.le(c(2.0) * bg), sh)
        | R::bit(
            !(g.alpha - g.beta1).le(c(2.0) * (c(1.0) - g.beta2 - g.gamma)),
            sh + 1,
        )
        | R::bit(!g.gamma.lt(mul(g.beta2, c(1.0) - g.beta2)), sh + 2)
}

/// Energy-sink results, in units of tau = Omega t unless named otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinkResult<R = f32> {
    pub lambda: R,
    pub cap_lambda: R,
    pub t_tau: R,
    pub t_abs_min: R,
    pub p: R,
    pub dissipation: R,
    pub sigma_min: R,
    /// (alpha rho + beta1) lambda, the Eq. 6 product.
    pub eq6: R,
    /// 1 / T_tau, zero where T_tau is infinite: finite across lambda = 0, where T changes sign
    /// through infinity, so its moments exist.
    pub decay_tau: R,
}

/// Eqs. 4, 2c, 5, 6, 8, 27, 29 and sigma_min for T0 (in tau units).
#[inline(always)]
pub fn energy_sink<R: Real>(g: &Groups<R>, t0_tau: R) -> SinkResult<R> {
    let c = R::splat;
    let (zero, inf) = (c(0.0), c(f32::INFINITY));
    // Eq. 4: lambda, the coning rate of the rigid spacecraft.
    let lambda = mad(g.rho, g.alpha - c(1.0), g.beta1) - g.r;
    // Eq. 2c: Lambda, the bending excitation.
    let cap_lambda = mad(
        g.rho,
        mad(g.alpha, g.beta2, -g.beta1),
        mul(g.beta1, g.beta2 - c(1.0)),
    );
    let h1 = mad(g.alpha, g.rho, g.beta1);
    // Eq. 6: stable when (alpha rho + beta1) lambda > 0.
    let eq6 = mul(h1, lambda);
    let lam2 = mul(cap_lambda, cap_lambda);
    let le = mul(lambda, g.eta);
    // Eq. 5: T = (sigma^2 + lambda^2 eta^2) / (Lambda^2 eta (alpha rho + beta1) lambda).
    let num = mad(g.sigma, g.sigma, mul(le, le));
    let den = mul(mul(lam2, g.eta), eq6);
    let inf_signed = select(eq6.lt(zero), c(f32::NEG_INFINITY), inf);
    let t_tau = select(den.eq(zero), inf_signed, div(num, den));
    let decay_tau = select(den.eq(zero), zero, div(den, num));
    // Eq. 8: |T|min = 2 sigma / (Lambda^2 |alpha rho + beta1|).
    let tmin_den = mul(lam2, h1.abs());
    let t_abs_min = select(tmin_den.eq(zero), inf, div(c(2.0) * g.sigma, tmin_den));
    // Eq. 27: P = 2 pi / |lambda|.
    let p = select(
        lambda.eq(zero),
        inf,
        div(c(crate::exact::consts::TAU), lambda.abs()),
    );
    // Eq. 29 divided by J Omega^3 xi^2; zero excitation or damping dissipates nothing.
    let diss_num = mul(mul(g.eta, mul(lambda, lambda)), lam2);
    let dissipation = select(diss_num.eq(zero), zero, div(diss_num, num));
    // The stiffness guideline: Eq. 8 solved for sigma at |T|min = T0.
    let sigma_min = mul(c(0.5) * lam2, mul(t0_tau, h1).abs());
    SinkResult {
        lambda,
        cap_lambda,
        t_tau,
        t_abs_min,
        p,
        dissipation,
        sigma_min,
        eq6,
        decay_tau,
    }
}

/// Evaluate sample `index` into `out` (`n_inputs + N_OUTPUTS` words, f32 bits and the flags).
#[inline(always)]
pub fn eval(
    kp: &KernelParams,
    ec: &EnergySinkConsts,
    dists: &[Descriptor],
    copula: &[Descriptor],
    given: &[f32],
    index: u64,
    out: &mut [u32],
) {
    let mut x = [0.0f32; MAX_INPUTS];
    let n = dists.len();
    sample_inputs(kp, dists, copula, given, index, &mut x[..n]);
    let r = record_outputs(ec, &x);
    for (o, xi) in out.iter_mut().zip(x[..n].iter()) {
        *o = xi.to_bits();
    }
    out[n..n + N_OUTPUTS].copy_from_slice(&r);
}

/// Evaluate the `L` samples from `base` into columns (CPU fast path): the same operations
/// as [`eval`], on [`Lanes`].
#[inline(always)]
pub fn eval_lanes<const L: usize>(
    kp: &KernelParams,
    ec: &EnergySinkConsts,
    dists: &[Descriptor],
    copula: &[Descriptor],
    given: &[f32],
    base: u64,
    mut cols: LaneColumns<'_, L>,
) {
    let n = dists.len();
    let xs = cols.inputs::<MAX_INPUTS>();
    sample_inputs_lanes(kp, dists, copula, given, base, &mut xs[..n]);
    let xs = *xs;
    let (vals, fl, _, _) = sink_values(ec, groups_of(ec, &xs.map(Lanes)));
    for (w, x) in xs[..n].iter().enumerate() {
        *cols.column(w) = x.map(f32::to_bits);
    }
    for (w, v) in vals.iter().enumerate() {
        *cols.column(n + w) = crate::exact::canonical(*v).0.map(f32::to_bits);
    }
    *cols.column(n + N_OUTPUTS - 1) = fl.0;
}

/// The groups and invalid-input bits of the study's input form.
#[inline(always)]
pub fn groups_of<R: Real>(ec: &EnergySinkConsts, x: &[R; MAX_INPUTS]) -> (Groups<R>, R::Bits) {
    let (g, bad) = if ec.form == FORM_GROUPS {
        given_groups(x, ec.allow_r)
    } else {
        physical_groups(x, ec.form, ec.allow_r)
    };
    let groups = [
        g.alpha, g.beta1, g.beta2, g.rho, g.sigma, g.eta, g.gamma, g.r, g.omega, g.j,
    ];
    let in_range = x
        .iter()
        .chain(&groups)
        .fold(R::Mask::splat(true), |m, &v| m & normal_or_zero(v));
    (
        g,
        bad | R::bit(!in_range, flags::INVALID_SHIFT + RULE_RANGE),
    )
}

/// The model and limit states of one sample from its inputs: the output words of its record.
#[inline(always)]
fn record_outputs(ec: &EnergySinkConsts, x: &[f32; MAX_INPUTS]) -> [u32; N_OUTPUTS] {
    let (g, bad) = groups_of(ec, x);
    sink_words(ec, &g, bad).0
}

/// The output values (before the flag word) and the flag word of a record from the groups and
/// the invalid-input bits, with the energy-sink result and 1/Omega.
#[inline(always)]
pub fn sink_values<R: Real>(
    ec: &EnergySinkConsts,
    (g, bad): (Groups<R>, R::Bits),
) -> ([R; N_OUTPUTS - 1], R::Bits, SinkResult<R>, R) {
    let c = R::splat;
    let rw = div(c(1.0), g.omega);
    let sr = energy_sink(&g, mul(c(ec.t0), g.omega));
    let t = mul(sr.t_tau, rw);
    let k_min = mul(mul(mul(sr.sigma_min, g.j), g.omega), g.omega);
    let zero = c(0.0);
    let stable = sr.eq6.gt(zero);
    let mut fl = bad
        | unrealizable(&g)
        | R::bit(stable, 0)
        | R::bit(sr.eq6.eq(zero), 1)
        | R::bit(!stable, 2);
    if ec.t_max > 0.0 {
        fl = fl | R::bit(!(t.gt(zero) & t.lt(c(ec.t_max))), 3);
    }
    fl = fl
        | R::bit(
            !(finite(sr.eq6) & !t.is_nan()),
            flags::INVALID_SHIFT + RULE_NON_FINITE,
        );
    let vals = [
        g.alpha,
        g.beta1,
        g.beta2,
        g.rho,
        g.sigma,
        g.eta,
        g.gamma,
        g.r,
        sr.lambda,
        sr.cap_lambda,
        sr.t_tau,
        t,
        mul(sr.t_abs_min, rw),
        mul(sr.p, rw),
        sr.dissipation,
        sr.sigma_min,
        k_min,
        mul(sr.decay_tau, g.omega),
    ];
    (vals, fl, sr, rw)
}

/// The output words of one sample's record from the groups and the invalid-input bits, with
/// the energy-sink result and 1/Omega (the cubic kernel builds on them).
#[inline(always)]
pub fn sink_words(
    ec: &EnergySinkConsts,
    g: &Groups,
    bad: u32,
) -> ([u32; N_OUTPUTS], SinkResult, f32) {
    let (vals, fl, sr, rw) = sink_values(ec, (*g, bad));
    let mut r = [0u32; N_OUTPUTS];
    for (o, v) in r.iter_mut().zip(vals.iter()) {
        *o = crate::exact::canonical(*v).to_bits();
    }
    r[N_OUTPUTS - 1] = fl;
    (r, sr, rw)
}

/// The energy-sink kernel of one study: constants and input distributions.
#[derive(Debug, Clone)]
pub struct EnergySinkKernel {
    pub kp: KernelParams,
    pub ec: EnergySinkConsts,
    pub dists: Vec<Descriptor>,
    /// The copula's records (`sampling::copula::Copula::records`); empty without one.
    pub copula: Vec<Descriptor>,
    /// Given cases (row-major, `dists.len()` values a row) for batch evaluation.
    pub given: Vec<f32>,
    bytes: Vec<u8>,
}

impl EnergySinkKernel {
    /// A kernel over `dists` (one per input slot of `ec.form`, in slot order).
    pub fn new(kp: KernelParams, ec: EnergySinkConsts, dists: Vec<Descriptor>) -> Self {
        let bytes = bytemuck::cast_slice(&dists).to_vec();
        Self {
            kp,
            ec,
            dists,
            copula: Vec::new(),
            given: Vec::new(),
            bytes,
        }
    }

    /// The kernel with its inputs correlated by `copula`: the storage binding carries the
    /// copula's records after the input descriptors.
    pub fn with_copula(mut self, copula: &Copula) -> Self {
        copula.mark(&mut self.dists);
        self.copula = copula.records();
        self.bytes = bytemuck::cast_slice(&[&self.dists[..], &self.copula[..]].concat()).to_vec();
        self
    }

    /// A batch kernel: every input of row `i` of `given` (`n_inputs` values a row) is used as is.
    pub fn batch(ec: EnergySinkConsts, n_inputs: usize, given: Vec<f32>) -> Self {
        let dists = (0..n_inputs as u32)
            .map(|slot| Descriptor {
                kind: crate::sampling::dist::KIND_GIVEN,
                slot,
                row: 0,
                pad: 0,
                p: [0.0; 8],
            })
            .collect();
        let mut k = Self::new(KernelParams::new([0; 2], 0), ec, dists);
        k.given = given;
        k
    }
}

/// The twin of this file.
const SOURCE: &str = include_str!("../../shaders/energy_sink.wgsl");

/// The line of [`SOURCE`] where its entry point starts.
const ENTRY_POINT: &str = "// ---- ENTRY_POINT";

/// The functions of `shaders/energy_sink.wgsl` without its entry point: the groups and
/// energy-sink part that the cubic module shares (WGSL has no imports).
pub fn functions() -> &'static str {
    let end = SOURCE
        .find(ENTRY_POINT)
        .expect("invariant: energy_sink.wgsl marks its entry point");
    &SOURCE[..end]
}

/// The complete WGSL module of this kernel (as [`crate::kernels::Kernel::shader_source`]).
pub fn module_source() -> String {
    crate::shaders::module(SOURCE)
}

impl crate::kernels::Kernel for EnergySinkKernel {
    fn name(&self) -> &'static str {
        "energy_sink"
    }
    fn shader_source(&self) -> String {
        module_source()
    }
    fn record_words(&self) -> usize {
        self.dists.len() + N_OUTPUTS
    }
    fn uniform(&self, base: u64, count: u32) -> [u32; 16] {
        [
            self.kp.key[0],
            self.kp.key[1],
            0,
            self.dists.len() as u32,
            base as u32,
            (base >> 32) as u32,
            count,
            self.ec.form,
            self.ec.t0.to_bits(),
            self.ec.t_max.to_bits(),
            self.ec.allow_r,
            self.record_words() as u32,
            self.kp.stream,
            0,
            0,
            0,
        ]
    }
    fn storage(&self) -> &[u8] {
        &self.bytes
    }
    fn design(&self) -> &[u32] {
        &self.kp.design
    }
    fn given(&self) -> &[f32] {
        &self.given
    }
    fn samples(&self) -> u64 {
        if self
            .dists
            .iter()
            .any(|d| d.kind == crate::sampling::dist::KIND_GIVEN)
        {
            (self.given.len() / self.dists.len()) as u64
        } else {
            u64::MAX
        }
    }
    fn eval_cpu(&self, index: u64, out: &mut [u32]) {
        eval(
            &self.kp,
            &self.ec,
            &self.dists,
            &self.copula,
            &self.given,
            index,
            out,
        );
    }
    fn eval_cpu_columns(&self, first: u64, cols: &mut [u32]) {
        crate::lanes::with_simd(self, first, cols);
    }
}

impl crate::lanes::LaneBlock for EnergySinkKernel {
    #[inline(always)]
    fn words(&self) -> usize {
        self.dists.len() + N_OUTPUTS
    }
    #[inline(always)]
    fn one(&self, index: u64, rec: &mut [u32]) {
        eval(
            &self.kp,
            &self.ec,
            &self.dists,
            &self.copula,
            &self.given,
            index,
            rec,
        );
    }
    #[inline(always)]
    fn lanes<const L: usize>(&self, base: u64, cols: LaneColumns<'_, L>) {
        eval_lanes(
            &self.kp,
            &self.ec,
            &self.dists,
            &self.copula,
            &self.given,
            base,
            cols,
        );
    }
}
