//! Kernel `cubic`: the linearized-stability cubic of `docs/dualspin.md` §3b in f32, for the
//! study model `dualspin-linear`. Per sample: the inputs and the energy-sink words exactly as
//! the `energy_sink` kernel records them, then the dominant root of the cubic (solved about the
//! rigid nutation root, so f32 is enough), its `T_lin`, `P_lin` and a flag word. Twin of
//! `shaders/cubic.wgsl`, built only from [`crate::exact`]; f64 reference
//! [`crate::model::dualspin::linear`]. Why the cubic is solved this way, the root finder and the
//! degenerate cases: `docs/dualspin.md` §9.

use crate::exact::consts::TAU;
use crate::exact::{bit, canonical, div, exp, finite, hex_f32, ln, mad, mul, rcp, select};
use crate::kernels::common::{KernelParams, sample_inputs, sample_inputs_lanes};
use crate::kernels::energy_sink::EnergySinkKernel;
use crate::kernels::energy_sink::{self as es, EnergySinkConsts, Groups, MAX_INPUTS, SinkResult};
use crate::lanes::LaneColumns;
use crate::sampling::dist::Descriptor;

/// Aberth sweeps (all three roots each).
pub const ABERTH_STEPS: usize = 16;
/// Newton steps polishing a dominant root that lies nearer `s = 0` than `s = i lambda`.
pub const POLISH_STEPS: usize = 2;

/// Word offsets in a record, counted from the end of the `n_inputs` input words.
pub mod rec {
    use crate::kernels::energy_sink as es;
    /// First energy-sink word: `energy_sink::N_OUTPUTS` words as that kernel records them
    /// (groups, results, its flag word last).
    pub const SINK: usize = 0;
    /// The energy-sink flag word (`energy_sink::flags`).
    pub const SINK_FLAGS: usize = es::N_OUTPUTS - 1;
    /// `Re s` of the dominant root (units of Omega).
    pub const RE_S: usize = es::N_OUTPUTS;
    /// `Im s` of the dominant root (units of Omega).
    pub const IM_S: usize = RE_S + 1;
    /// `T_lin = -1/Re s` (tau).
    pub const T_LIN_TAU: usize = RE_S + 2;
    /// `P_lin = 2 pi/|Im s|` (tau).
    pub const P_LIN_TAU: usize = RE_S + 3;
    /// `T_lin / Omega` (the unit of T).
    pub const T_LIN: usize = RE_S + 4;
    /// `P_lin / Omega` (the unit of T).
    pub const P_LIN: usize = RE_S + 5;
    /// The cubic's flag word ([`super::flags`]), the last word of the record.
    pub const FLAGS: usize = RE_S + 6;
    /// Words after the inputs.
    pub const N_OUTPUTS: usize = FLAGS + 1;
    /// Words of a record with `n_inputs` inputs.
    pub const fn words(n_inputs: usize) -> usize {
        n_inputs + N_OUTPUTS
    }
}

/// Output words after the inputs: the energy-sink words, the six cubic outputs, the flag word.
pub const N_OUTPUTS: usize = rec::N_OUTPUTS;

/// Names of the six cubic outputs, in record order after the energy-sink words.
pub const OUTPUT_NAMES: [&str; 6] = ["Re_s", "Im_s", "T_lin_tau", "P_lin_tau", "T_lin", "P_lin"];

/// Bits of the last word of a record.
pub mod flags {
    /// Linearly stable: `Re s < 0` for the dominant root.
    pub const STABLE: u32 = 1 << 0;
    /// Eq. 6 (`energy_sink::flags::STABLE`) and the cubic ([`STABLE`]) disagree (not set for a
    /// degenerate cubic).
    pub const DISAGREES_EQ6: u32 = 1 << 1;
    /// No finite roots (see the module docs); the cubic outputs are NaN.
    pub const DEGENERATE: u32 = 1 << 2;
    /// Set by the host after the kernel (`run::linear`), from the energy-sink Eq. 6 bits (which
    /// the kernel keeps in the energy-sink part of the record) and `T_lin`:
    /// linearly unstable (a root with Re s >= 0, not degenerate), the limit state.
    pub const LIN_UNSTABLE: u32 = 1 << 3;
    /// Set by the host: Eq. 6 not satisfied (copied from the energy-sink flags).
    pub const EQ6_UNSTABLE: u32 = 1 << 4;
    /// Set by the host: Eq. 6 exactly 0 (copied).
    pub const EQ6_NEUTRAL: u32 = 1 << 5;
    /// Set by the host: T_lin outside (0, t_max) (only with a t_max).
    pub const FAIL_T_LIN: u32 = 1 << 6;
    /// The energy-sink invalid-input and unrealizable-groups bits, copied at their positions.
    pub const COPIED_MASK: u32 = (((1 << super::es::INVALID_RULES.len()) - 1)
        << super::es::flags::INVALID_SHIFT)
        | (((1 << super::es::UNREALIZABLE_RULES.len()) - 1)
            << super::es::flags::UNREALIZABLE_SHIFT);
}

/// The float columns the cubic adds after the energy-sink ones, as (word after the inputs, name).
pub const COLUMNS: [(usize, &str); 4] = [
    (rec::RE_S, "Re_s"),
    (rec::IM_S, "Im_s"),
    (rec::T_LIN, "T_lin"),
    (rec::P_LIN, "P_lin"),
];

/// Kernel-specific f32 constants, emitted into the WGSL module as exact hex floats.
pub mod consts {
    /// 2^-60: floor of a coefficient modulus relative to their sum (start values only).
    pub const CUBIC_FLOOR: f32 = f32::from_bits(0x2180_0000);
    /// 1/3 (f32).
    pub const CUBIC_THIRD: f32 = (1.0 / 3.0) as f32;
    /// Every constant by its WGSL name.
    pub const TABLE: [(&str, f32); 2] =
        [("CUBIC_FLOOR", CUBIC_FLOOR), ("CUBIC_THIRD", CUBIC_THIRD)];
}
use consts::*;

/// WGSL `const` declarations of this kernel's constants (exact hex floats).
pub fn wgsl_constants() -> String {
    let mut s = String::from("// Generated from src/kernels/cubic.rs: exact bit patterns.\n");
    for (name, v) in consts::TABLE {
        s.push_str(&format!("const {name}: f32 = {};\n", hex_f32(v)));
    }
    s.push_str(&format!("const ABERTH_STEPS: u32 = {ABERTH_STEPS}u;\n"));
    s.push_str(&format!("const POLISH_STEPS: u32 = {POLISH_STEPS}u;\n"));
    s.push_str(&format!(
        "const CUBIC_COPIED_MASK: u32 = 0x{:08x}u;\n",
        flags::COPIED_MASK
    ));
    s
}

/// The complete WGSL module of this kernel (as [`crate::kernels::Kernel::shader_source`]).
pub fn module_source() -> String {
    let mut kernel = String::from(crate::kernels::energy_sink::functions());
    kernel.push_str(&wgsl_constants());
    kernel.push_str(include_str!("../../shaders/cubic.wgsl"));
    crate::shaders::module(&kernel)
}

// ---------------------------------------------------------------------------------------------
// Complex arithmetic in the exact op set (WGSL: vec2<f32>, x = re, y = im).

/// A complex number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cx {
    pub re: f32,
    pub im: f32,
}

#[inline(always)]
fn cx(re: f32, im: f32) -> Cx {
    Cx { re, im }
}

#[inline(always)]
fn csub(a: Cx, b: Cx) -> Cx {
    cx(a.re - b.re, a.im - b.im)
}

#[inline(always)]
fn cadd(a: Cx, b: Cx) -> Cx {
    cx(a.re + b.re, a.im + b.im)
}

#[inline(always)]
fn cmul(a: Cx, b: Cx) -> Cx {
    cx(
        mad(a.re, b.re, -mul(a.im, b.im)),
        mad(a.re, b.im, mul(a.im, b.re)),
    )
}

/// `a / b`: `b` scaled by `1/(|re| + |im|)` first.
#[inline(always)]
fn cdiv(a: Cx, b: Cx) -> Cx {
    let s = rcp(b.re.abs() + b.im.abs());
    let br = mul(b.re, s);
    let bi = mul(b.im, s);
    let k = mul(s, rcp(mad(br, br, mul(bi, bi))));
    cx(
        mul(mad(a.re, br, mul(a.im, bi)), k),
        mul(mad(a.im, br, -mul(a.re, bi)), k),
    )
}

/// `1 / b`, scaled like [`cdiv`].
#[inline(always)]
fn crcp(b: Cx) -> Cx {
    let s = rcp(b.re.abs() + b.im.abs());
    let br = mul(b.re, s);
    let bi = mul(b.im, s);
    let k = mul(s, rcp(mad(br, br, mul(bi, bi))));
    cx(mul(br, k), -mul(bi, k))
}

// ---------------------------------------------------------------------------------------------
// The cubic.

/// Coefficients of the cubic in `w = s - i lambda` (module docs):
/// `ib w^3 + (eta + i b) w^2 + (c + i le) w + i c0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cubic {
    /// `I_b` (real leading coefficient).
    pub ib: f32,
    /// `2 I_b` (exact), for the derivative.
    pub ib2: f32,
    /// `eta`, the real part of the `w^2` coefficient.
    pub eta: f32,
    /// `B`, its imaginary part.
    pub b: f32,
    /// `C`, the real part of the `w` coefficient.
    pub c: f32,
    /// `lambda eta`, its imaginary part.
    pub le: f32,
    /// `h1 Lambda^2`, the imaginary constant term.
    pub c0: f32,
}

/// The shifted cubic from the groups and the energy-sink `lambda`, `Lambda`.
#[inline(always)]
pub fn cubic_coefficients(g: &Groups, lambda: f32, cap_lambda: f32) -> Cubic {
    // §3b about the rigid nutation root, w = s - i lambda (docs/dualspin.md §9):
    // I_b w^3 + (eta + i B) w^2 + (C + i lambda eta) w + i h1 Lambda^2 = 0.
    // h1 = alpha rho + beta1 = lambda + q, the factor of Eq. 6.
    let h1 = mad(g.alpha, g.rho, g.beta1);
    // §2: I_b = beta2 (1 - beta2) - gamma, the free-free bending inertia.
    let ib = mad(g.beta2, 1.0 - g.beta2, -g.gamma);
    // B = (I_b - gamma) h1 + Lambda (1 - 2 beta2),
    // C = sigma + h1 (gamma h1 - Lambda (1 - 2 beta2)) + Lambda^2.
    let u = mad(-2.0, g.beta2, 1.0);
    let lu = mul(cap_lambda, u);
    let b = mad(ib - g.gamma, h1, lu);
    let c = mad(
        h1,
        mad(g.gamma, h1, -lu),
        mad(cap_lambda, cap_lambda, g.sigma),
    );
    let c0 = mul(mul(h1, cap_lambda), cap_lambda);
    Cubic {
        ib,
        ib2: 2.0 * ib,
        eta: g.eta,
        b,
        c,
        le: mul(lambda, g.eta),
        c0,
    }
}

/// `(F(z), F'(z))` by Horner's rule; the derivative's second step is `2 I_b z + c2`.
#[inline(always)]
pub fn horner(k: &Cubic, z: Cx) -> (Cx, Cx) {
    let v1 = cx(mad(k.ib, z.re, k.eta), mad(k.ib, z.im, k.b));
    let d2 = cx(mad(k.ib2, z.re, k.eta), mad(k.ib2, z.im, k.b));
    let v2 = cadd(cmul(v1, z), cx(k.c, k.le));
    let d3 = cadd(cmul(d2, z), v2);
    let t = cmul(v2, z);
    (cx(t.re, t.im + k.c0), d3)
}

/// The unshifted cubic of §3b in `s` (same layout: `c0` is the imaginary constant term and `le`
/// the imaginary part of the `s` coefficient), for polishing a root near `s = 0`, where the
/// `w` form loses `Im s = lambda + Im w` to cancellation. With `q = r + rho`, `p = 1 + rho`,
/// `E = beta2 q - beta1 p`, `G = E + beta2 q`, `e = E + lambda`:
/// `B0 = (1 - beta2) G - beta2 e - gamma (2q - lambda)`,
/// `C0 = sigma + gamma q (q - 2 lambda) + G e - (1 - beta2) q E`,
/// `D0 = q E e - lambda (sigma + gamma q^2)`; the cubic is
/// `I_b s^3 + (eta + i B0) s^2 + (C0 - i lambda eta) s + i D0`.
#[inline(always)]
pub fn cubic_coefficients_s(g: &Groups, lambda: f32, ib: f32) -> Cubic {
    // §3b in s, with q = r + rho, p = 1 + rho, E = beta2 q - beta1 p, G = E + beta2 q:
    // I_b s^3 + (eta + i B0) s^2 + (C0 - i lambda eta) s + i D0 = 0.
    let q = g.r + g.rho;
    let p = 1.0 + g.rho;
    let e = mad(g.beta2, q, -mul(g.beta1, p));
    let gy = mad(g.beta2, q, e);
    let el = e + lambda;
    let ob = 1.0 - g.beta2;
    let b = mad(
        ob,
        gy,
        -mad(g.beta2, el, mul(g.gamma, mad(2.0, q, -lambda))),
    );
    let gq = mul(g.gamma, q);
    let c = mad(gq, mad(-2.0, lambda, q), mad(gy, el, g.sigma)) - mul(mul(ob, q), e);
    let c0 = mad(mul(q, e), el, -mul(lambda, mad(gq, q, g.sigma)));
    Cubic {
        ib,
        ib2: 2.0 * ib,
        eta: g.eta,
        b,
        c,
        le: -mul(lambda, g.eta),
        c0,
    }
}

/// Newton steps on the unshifted cubic from `s` (a non-finite step is skipped).
#[inline(always)]
pub fn polish_s(k: &Cubic, s: Cx) -> Cx {
    let mut s = s;
    for _ in 0..POLISH_STEPS {
        let (p, dp) = horner(k, s);
        let corr = cdiv(p, dp);
        let ok = finite(corr.re) && finite(corr.im);
        s = cx(
            select(ok, s.re - corr.re, s.re),
            select(ok, s.im - corr.im, s.im),
        );
    }
    s
}

/// Start values: Newton-polygon radii of the coefficient moduli at three fixed directions.
#[inline(always)]
pub fn start_values(k: &Cubic) -> [Cx; 3] {
    let a0 = k.c0.abs();
    let a1 = k.c.abs() + k.le.abs();
    let a2 = k.eta.abs() + k.b.abs();
    let a3 = k.ib.abs();
    let fl = mul(((a0 + a1) + a2) + a3, CUBIC_FLOOR);
    let l0 = ln(select(a0 < fl, fl, a0));
    let l1 = ln(select(a1 < fl, fl, a1));
    let l2 = ln(select(a2 < fl, fl, a2));
    let l3 = ln(select(a3 < fl, fl, a3));
    // Vertex 1 (2) of the upper hull: not below the chords that span it.
    let on1 = mul(2.0, l1) >= l0 + l2 && mul(3.0, l1) >= mad(2.0, l0, l3);
    let on2 = mul(2.0, l2) >= l1 + l3 && mul(3.0, l2) >= mad(2.0, l3, l0);
    let e01 = l0 - l1;
    let e12 = l1 - l2;
    let e23 = l2 - l3;
    let e02 = mul(0.5, l0 - l2);
    let e13 = mul(0.5, l1 - l3);
    let e03 = mul(l0 - l3, CUBIC_THIRD);
    let ea = select(on1, e01, select(on2, e02, e03));
    let eb = select(on1, select(on2, e12, e13), select(on2, e02, e03));
    let ec = select(on2, e23, select(on1, e13, e03));
    let ra = exp(ea);
    let rb = exp(eb);
    let rc = exp(ec);
    [
        cx(mul(ra, 0.75), mul(ra, 0.5)),
        cx(mul(rb, -0.5), mul(rb, 0.75)),
        cx(mul(rc, -0.25), -rc),
    ]
}

/// One Aberth correction of `z` against the other iterates `a`, `b` (skipped if not finite).
#[inline(always)]
pub fn aberth_step(k: &Cubic, z: Cx, a: Cx, b: Cx) -> Cx {
    let (p, dp) = horner(k, z);
    let n = cdiv(p, dp);
    let s = cadd(crcp(csub(z, a)), crcp(csub(z, b)));
    let ns = cmul(n, s);
    let corr = cdiv(n, cx(1.0 - ns.re, -ns.im));
    let ok = finite(corr.re) && finite(corr.im);
    cx(
        select(ok, z.re - corr.re, z.re),
        select(ok, z.im - corr.im, z.im),
    )
}

/// The three roots `w` of the shifted cubic.
#[inline(always)]
pub fn roots(k: &Cubic) -> [Cx; 3] {
    let [mut z0, mut z1, mut z2] = start_values(k);
    for _ in 0..ABERTH_STEPS {
        z0 = aberth_step(k, z0, z1, z2);
        z1 = aberth_step(k, z1, z0, z2);
        z2 = aberth_step(k, z2, z0, z1);
    }
    [z0, z1, z2]
}

/// The dominant root in `s`, its `T_lin`, `P_lin` (tau) and whether the cubic is degenerate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModeF32 {
    pub re_s: f32,
    pub im_s: f32,
    pub t_lin_tau: f32,
    pub p_lin_tau: f32,
    pub degenerate: bool,
}

/// The root with the largest `Re w` (first of equal ones), polished in `s` when it lies nearer
/// `s = 0` than `s = i lambda` (`ks`: [`cubic_coefficients_s`]), and its `T_lin`, `P_lin`.
#[inline(always)]
pub fn dominant(k: &Cubic, ks: &Cubic, z: &[Cx; 3], lambda: f32) -> LinearModeF32 {
    let coef_ok = k.ib != 0.0
        && finite(k.ib)
        && finite(k.eta)
        && finite(k.b)
        && finite(k.c)
        && finite(k.le)
        && finite(k.c0);
    let roots_ok = finite(z[0].re)
        && finite(z[0].im)
        && finite(z[1].re)
        && finite(z[1].im)
        && finite(z[2].re)
        && finite(z[2].im);
    // §3b: the dominant mode is the root with the largest real part; s = i lambda + w.
    let up1 = z[1].re > z[0].re;
    let wr = select(up1, z[1].re, z[0].re);
    let wi = select(up1, z[1].im, z[0].im);
    let up2 = z[2].re > wr;
    let wr = select(up2, z[2].re, wr);
    let wi = select(up2, z[2].im, wi);
    let s0 = cx(wr, lambda + wi);
    let near0 = s0.re.abs() + s0.im.abs() < wr.abs() + wi.abs();
    let sp = polish_s(ks, s0);
    let re_s = select(near0, sp.re, s0.re);
    let im_s = select(near0, sp.im, s0.im);
    // §3b: T_lin = -1/Re s, P_lin = 2 pi/|Im s|.
    let t_lin_tau = select(re_s == 0.0, f32::INFINITY, div(-1.0, re_s));
    let p_lin_tau = select(im_s == 0.0, f32::INFINITY, div(TAU, im_s.abs()));
    LinearModeF32 {
        re_s,
        im_s,
        t_lin_tau,
        p_lin_tau,
        degenerate: !(coef_ok && roots_ok),
    }
}

/// The linear mode of the groups (the cubic part of one sample, in tau units).
#[inline(always)]
pub fn linear_mode(g: &Groups, sr: &SinkResult) -> LinearModeF32 {
    let k = cubic_coefficients(g, sr.lambda, sr.cap_lambda);
    let ks = cubic_coefficients_s(g, sr.lambda, k.ib);
    let z = roots(&k);
    dominant(&k, &ks, &z, sr.lambda)
}

// ---------------------------------------------------------------------------------------------
// Records.

/// The six cubic outputs and the flag word from the mode, `1/Omega` and the sink flags.
#[inline(always)]
fn cubic_words(m: &LinearModeF32, rw: f32, sink_flags: u32) -> [u32; 7] {
    let dg = m.degenerate;
    let nan = f32::NAN;
    let vals = [
        select(dg, nan, m.re_s),
        select(dg, nan, m.im_s),
        select(dg, nan, m.t_lin_tau),
        select(dg, nan, m.p_lin_tau),
        select(dg, nan, mul(m.t_lin_tau, rw)),
        select(dg, nan, mul(m.p_lin_tau, rw)),
    ];
    // The cubic's stability (Re s < 0) against Eq. 6's (the energy-sink STABLE bit).
    let stable = m.re_s < 0.0;
    let sink_stable = (sink_flags & es::flags::STABLE) != 0;
    let fl = (sink_flags & flags::COPIED_MASK)
        | bit(stable && !dg, 0)
        | bit(stable != sink_stable && !dg, 1)
        | bit(dg, 2);
    let mut r = [0u32; 7];
    for (o, v) in r.iter_mut().zip(vals.iter()) {
        *o = canonical(*v).to_bits();
    }
    r[6] = fl;
    r
}

/// The output words of one sample from its groups and invalid-input bits.
#[inline(always)]
fn finish_groups(ec: &EnergySinkConsts, (g, bad): (Groups, u32)) -> [u32; N_OUTPUTS] {
    let (sw, sr, rw) = es::sink_words(ec, &g, bad);
    let m = linear_mode(&g, &sr);
    let cw = cubic_words(&m, rw, sw[es::N_OUTPUTS - 1]);
    let mut r = [0u32; N_OUTPUTS];
    r[..es::N_OUTPUTS].copy_from_slice(&sw);
    r[es::N_OUTPUTS..].copy_from_slice(&cw);
    r
}

/// Evaluate sample `index` into `out` (`n_inputs + N_OUTPUTS` words).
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
    let r = finish_groups(ec, es::groups_of(ec, &x));
    for (o, xi) in out.iter_mut().zip(x[..n].iter()) {
        *o = xi.to_bits();
    }
    out[n..n + N_OUTPUTS].copy_from_slice(&r);
}

/// Evaluate the `L` samples from `base` into columns (CPU fast path): inputs drawn together,
/// the groups and sink words per lane, then the Aberth sweeps with the lanes innermost
/// (structure of arrays), so the compiler vectorizes across samples. The same operations as
/// [`eval`] for every sample.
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
    let mut sw = [[0u32; es::N_OUTPUTS]; L];
    let mut lam = [0.0f32; L];
    let none = Cubic {
        ib: 0.0,
        ib2: 0.0,
        eta: 0.0,
        b: 0.0,
        c: 0.0,
        le: 0.0,
        c0: 0.0,
    };
    let (mut ks, mut kss) = ([none; L], [none; L]);
    let mut rws = [0.0f32; L];
    let mut z = [[cx(0.0, 0.0); 3]; L];
    for l in 0..L {
        let mut x = [0.0f32; MAX_INPUTS];
        for (xp, col) in x.iter_mut().zip(&xs) {
            *xp = col[l];
        }
        let (g, bad) = es::groups_of(ec, &x);
        let (w, sr, rw) = es::sink_words(ec, &g, bad);
        sw[l] = w;
        lam[l] = sr.lambda;
        rws[l] = rw;
        ks[l] = cubic_coefficients(&g, sr.lambda, sr.cap_lambda);
        kss[l] = cubic_coefficients_s(&g, sr.lambda, ks[l].ib);
        z[l] = start_values(&ks[l]);
    }
    aberth_lanes(&ks, &mut z);
    for (w, x) in xs[..n].iter().enumerate() {
        *cols.column(w) = x.map(f32::to_bits);
    }
    let cw: [[u32; 7]; L] = std::array::from_fn(|l| {
        let m = dominant(&ks[l], &kss[l], &z[l], lam[l]);
        cubic_words(&m, rws[l], sw[l][es::N_OUTPUTS - 1])
    });
    cols.put_lanes(n, &sw);
    cols.put_lanes(n + es::N_OUTPUTS, &cw);
}

/// [`roots`]' sweeps for `L` samples, lanes innermost.
#[inline(always)]
fn aberth_lanes<const L: usize>(ks: &[Cubic; L], z: &mut [[Cx; 3]; L]) {
    for _ in 0..ABERTH_STEPS {
        for (k, zl) in ks.iter().zip(z.iter_mut()) {
            let [mut z0, mut z1, mut z2] = *zl;
            z0 = aberth_step(k, z0, z1, z2);
            z1 = aberth_step(k, z1, z0, z2);
            z2 = aberth_step(k, z2, z0, z1);
            *zl = [z0, z1, z2];
        }
    }
}

/// The cubic kernel of one study: the energy-sink kernel's constants, distributions and given
/// cases (the cubic record extends the energy-sink record).
#[derive(Debug, Clone)]
pub struct CubicKernel {
    pub sink: EnergySinkKernel,
}

impl CubicKernel {
    /// A kernel over `dists` (one per input slot of `ec.form`, in slot order).
    pub fn new(kp: KernelParams, ec: EnergySinkConsts, dists: Vec<Descriptor>) -> Self {
        Self {
            sink: EnergySinkKernel::new(kp, ec, dists),
        }
    }

    /// A batch kernel: every input of row `i` of `given` (`n_inputs` values a row) is used as is.
    pub fn batch(ec: EnergySinkConsts, n_inputs: usize, given: Vec<f32>) -> Self {
        Self {
            sink: EnergySinkKernel::batch(ec, n_inputs, given),
        }
    }
}

impl crate::kernels::Kernel for CubicKernel {
    fn name(&self) -> &'static str {
        "cubic"
    }
    fn shader_source(&self) -> String {
        module_source()
    }
    fn record_words(&self) -> usize {
        rec::words(self.sink.dists.len())
    }
    fn uniform(&self, base: u64, count: u32) -> [u32; 16] {
        let mut u = self.sink.uniform(base, count);
        u[11] = self.record_words() as u32;
        u
    }
    fn storage(&self) -> &[u8] {
        crate::kernels::Kernel::storage(&self.sink)
    }
    fn design(&self) -> &[u32] {
        crate::kernels::Kernel::design(&self.sink)
    }
    fn given(&self) -> &[f32] {
        &self.sink.given
    }
    fn samples(&self) -> u64 {
        crate::kernels::Kernel::samples(&self.sink)
    }
    fn eval_cpu(&self, index: u64, out: &mut [u32]) {
        let k = &self.sink;
        eval(&k.kp, &k.ec, &k.dists, &k.copula, &k.given, index, out);
    }
    fn eval_cpu_columns(&self, first: u64, cols: &mut [u32]) {
        crate::lanes::with_simd(self, first, cols);
    }
}

impl crate::lanes::LaneBlock for CubicKernel {
    #[inline(always)]
    fn words(&self) -> usize {
        self.sink.dists.len() + N_OUTPUTS
    }
    #[inline(always)]
    fn one(&self, index: u64, rec: &mut [u32]) {
        let k = &self.sink;
        eval(&k.kp, &k.ec, &k.dists, &k.copula, &k.given, index, rec);
    }
    #[inline(always)]
    fn lanes<const L: usize>(&self, base: u64, cols: LaneColumns<'_, L>) {
        let k = &self.sink;
        eval_lanes(&k.kp, &k.ec, &k.dists, &k.copula, &k.given, base, cols);
    }
}
