//! Kernel `coning`: one coning trajectory of the dual-spin spacecraft with a flexible bushing,
//! integrated in f32 by Lawson's integrating-factor RK4 (or classical RK4, `integrator = "rk4"`)
//! and measured by the protocol of `docs/dualspin.md` §6.
//! This file is the twin of `shaders/coning.wgsl`: the same functions in the same order, each
//! evaluated with the same operations (`crate::exact`), so CPU and GPU records are
//! bit-identical. The kernel ([`advance`]) keeps a trajectory's whole progress in its record, so
//! any cut into calls gives the same result. Beside it: the record layouts (`layout.rs`), the
//! host's f64 precompute and reduction ([`ConingCase::new`], [`result_of`]; `host.rs`) and the CPU
//! lane runner (`lanes.rs`). The design: `docs/dualspin.md` §10.

mod host;
mod lanes;
mod layout;

pub use host::{ConingCase, result_of, work_rhs, work_steps};
pub use layout::{flags, input, integrator, rec, sim_record};

use crate::exact::consts::{LN2_HI, LN2_LO, PI, TAU};
use crate::exact::{Real, atan2, finite, ln, mad, mul, rcp, select, sincos};
use crate::model::dualspin::sim::SimOptions;

/// The groups of one sample in f32 (Eqs. 2-4 plus gamma, §2), the twin of WGSL `Groups32`; the
/// f64 conversions are the host's, in `host.rs`.
pub type Groups32 = crate::model::dualspin::eom::Groups<f32>;

/// The input record of one trajectory (twin of WGSL `Input`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input {
    pub groups: Groups32,
    /// `h/2`, `h`, `h/6`, the RK4 step and its fractions (tau).
    pub h2: f32,
    pub h: f32,
    pub h6: f32,
    pub substeps: u32,
    pub k_last: u32,
    pub k1_pre: u32,
    pub centre: u32,
    /// `ln xi0`.
    pub y0: f32,
    pub y_init: [f32; 7],
    /// [`integrator`] code.
    pub integrator: u32,
    pub linear: Linear<f32>,
}

/// A 7x7 matrix, row-major.
pub type Mat7<R> = [[R; 7]; 7];

/// The linear part of a Lawson step (input words `LIN`, `INC`, `HALF`): the steady-spin Jacobian
/// `L` and the increments `A = phi1(hL) L`, `B = phi1(hL/2) L` (`model::dualspin::propagator`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear<R> {
    pub lin: Mat7<R>,
    pub inc: Mat7<R>,
    pub half: Mat7<R>,
}

impl Input {
    /// Read from words laid out as [`input`].
    pub fn load(w: &[u32]) -> Self {
        let f = |i: usize| f32::from_bits(w[i]);
        Self {
            groups: Groups32::from_array(std::array::from_fn(|i| f(input::GROUPS + i))),
            h2: f(input::H2),
            h: f(input::H),
            h6: f(input::H6),
            substeps: w[input::SUBSTEPS],
            k_last: w[input::K_LAST],
            k1_pre: w[input::K1_PRE],
            centre: w[input::CENTRE],
            y0: f(input::Y0),
            y_init: std::array::from_fn(|i| f(input::Y_INIT + i)),
            integrator: w[input::INTEGRATOR],
            linear: Linear {
                lin: std::array::from_fn(|r| std::array::from_fn(|c| f(input::LIN + 7 * r + c))),
                inc: std::array::from_fn(|r| std::array::from_fn(|c| f(input::INC + 7 * r + c))),
                half: std::array::from_fn(|r| std::array::from_fn(|c| f(input::HALF + 7 * r + c))),
            },
        }
    }

    /// Write as [`input`] words.
    pub fn to_words(&self) -> [u32; input::WORDS] {
        let mut w = [0u32; input::WORDS];
        for (i, v) in self.groups.to_array().iter().enumerate() {
            w[input::GROUPS + i] = v.to_bits();
        }
        w[input::H2] = self.h2.to_bits();
        w[input::H] = self.h.to_bits();
        w[input::H6] = self.h6.to_bits();
        w[input::SUBSTEPS] = self.substeps;
        w[input::K_LAST] = self.k_last;
        w[input::K1_PRE] = self.k1_pre;
        w[input::CENTRE] = self.centre;
        w[input::Y0] = self.y0.to_bits();
        for (i, v) in self.y_init.iter().enumerate() {
            w[input::Y_INIT + i] = v.to_bits();
        }
        w[input::INTEGRATOR] = self.integrator;
        let l = &self.linear;
        for (base, m) in [
            (input::LIN, &l.lin),
            (input::INC, &l.inc),
            (input::HALF, &l.half),
        ] {
            for (k, v) in m.iter().flatten().enumerate() {
                w[base + k] = v.to_bits();
            }
        }
        w
    }
}

// ---- Kernel: the same functions, in the same order, as shaders/coning.wgsl ----

type V3<R> = [R; 3];

/// Opaque sum: the twin of WGSL `fence` (an XOR with the runtime zero), which keeps GPU
/// compilers from simplifying the compensated sums algebraically. Rust never does, so here it is
/// the identity.
#[inline(always)]
fn fence<R: Real>(x: R) -> R {
    x
}

/// f32 bits with every NaN made the one quiet NaN, so that NaN payloads, which drivers do not
/// agree on, never reach a record.
#[inline(always)]
fn canon(x: f32) -> u32 {
    let b = x.to_bits();
    if (b & 0x7FFF_FFFF) > 0x7F80_0000 {
        0x7FC0_0000
    } else {
        b
    }
}

#[inline(always)]
fn add3<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
fn scale3<R: Real>(s: R, a: V3<R>) -> V3<R> {
    [mul(s, a[0]), mul(s, a[1]), mul(s, a[2])]
}

/// `s a + b`.
#[inline(always)]
fn mad3<R: Real>(s: R, a: V3<R>, b: V3<R>) -> V3<R> {
    [mad(s, a[0], b[0]), mad(s, a[1], b[1]), mad(s, a[2], b[2])]
}

/// `(a0 b0 + a1 b1) + a2 b2`.
#[inline(always)]
fn dot3<R: Real>(a: V3<R>, b: V3<R>) -> R {
    mad(a[2], b[2], mad(a[1], b[1], mul(a[0], b[0])))
}

#[inline(always)]
fn cross3<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [
        mul(a[1], b[2]) - mul(a[2], b[1]),
        mul(a[2], b[0]) - mul(a[0], b[2]),
        mul(a[0], b[1]) - mul(a[1], b[0]),
    ]
}

/// The realization of §2 used by the kernel: `a = b = 1/2`, `M = 4 gamma`, so that
/// `A2 + M a² = 1 - beta2 - gamma`, `B2 + M b² = beta2 - gamma` and `M a b = gamma` for every
/// gamma >= 0 without a branch (gamma = 0 gives M = 0). Every product here is exact.
/// Generic over [`Real`]: `f32` for one trajectory, [`Lanes`] for several in lockstep.
///
/// [`Lanes`]: crate::exact::Lanes
#[derive(Debug, Clone, Copy)]
pub struct Model<R> {
    a1: R,
    a2: R,
    b2: R,
    db: R,
    m: R,
    a: R,
    b: R,
    r: R,
    rr: R,
    sigma: R,
    eta: R,
    rho: R,
}

/// The model of the groups `[alpha, beta1, beta2, gamma, rho, r, sigma, eta]`.
#[inline(always)]
pub fn model<R: Real>(g: [R; 8]) -> Model<R> {
    let [alpha, beta1, beta2, gamma, rho, r, sigma, eta] = g;
    let c = R::splat;
    // §2, with M a² = M b² = gamma: A2 = 1 - beta2 - 2 gamma, B2 = beta2 - 2 gamma.
    let g2 = c(2.0) * gamma;
    let b2 = beta2 - g2;
    Model {
        a1: alpha - beta1,
        a2: (c(1.0) - beta2) - g2,
        b2,
        db: beta1 - b2,
        m: c(4.0) * gamma,
        a: c(0.5),
        b: c(0.5),
        r,
        rr: c(1.0) - r,
        sigma,
        eta,
        rho,
    }
}

/// `IA v`, the platform's central inertia (Eq. 17).
#[inline(always)]
fn inertia_a<R: Real>(md: &Model<R>, v: V3<R>) -> V3<R> {
    [mul(md.a1, v[0]), mul(md.a2, v[1]), mul(md.a2, v[2])]
}

/// `IB v = B2 v + (B1 - B2)(v . d1) d1`, the rotor's central inertia (§3 step 5).
#[inline(always)]
fn inertia_b<R: Real>(md: &Model<R>, v: V3<R>, d1: V3<R>) -> V3<R> {
    mad3(mul(md.db, dot3(v, d1)), d1, scale3(md.b2, v))
}

/// Gaussian elimination without pivoting (the mass matrix is symmetric positive definite), one
/// reciprocal per pivot reused in the back substitution, as `eom::solve5`. The WGSL twin is the
/// same loops unrolled.
#[inline(always)]
#[expect(
    clippy::needless_range_loop,
    reason = "index loops keep the elimination comparable with the unrolled WGSL twin"
)]
fn solve5<R: Real>(mut m: [[R; 5]; 5], mut f: [R; 5]) -> [R; 5] {
    let mut inv = [R::splat(0.0); 5];
    for k in 0..5 {
        inv[k] = rcp(m[k][k]);
        for i in k + 1..5 {
            let l = mul(m[i][k], inv[k]);
            for j in k + 1..5 {
                m[i][j] = m[i][j] - mul(l, m[k][j]);
            }
            f[i] = f[i] - mul(l, f[k]);
        }
    }
    let mut u = [R::splat(0.0); 5];
    for k in (0..5).rev() {
        let mut s = f[k];
        for j in k + 1..5 {
            s = s - mul(m[k][j], u[j]);
        }
        u[k] = mul(s, inv[k]);
    }
    u
}

/// The exact right-hand side of §3 at `x = (th2, th3, du1, u2, u3, u4, u5)`, `u1 = rho + du1`.
/// The partial angular velocities are c1, c2, c3, 0, 0 (A) and c1, c2, c3, c2, d3 (B); their
/// products with the inertia operators are written out (`e_i . v` is `v[i]`).
#[inline(always)]
pub fn rhs<R: Real>(md: &Model<R>, x: &[R; 7]) -> [R; 7] {
    let zero = R::splat(0.0);
    // §7: the state holds du1 = u1 - rho.
    let u1 = md.rho + x[2];
    let (u2, u3, u4, u5) = (x[3], x[4], x[5], x[6]);
    let (s2, c2) = sincos(x[0]);
    let (s3, c3) = sincos(x[1]);
    // Step 1: bushing axes and angular velocities.
    let d1 = [mul(c2, c3), s3, -mul(s2, c3)];
    let d3 = [s2, zero, c2];
    let wa = [u1, u2, u3];
    let wc = [u1 + md.r, u2, u3];
    let wd = [mad(u5, s2, wc[0]), wc[1] + u4, mad(u5, c2, wc[2])];
    let wb = mad3(md.rr, d1, wd);
    // Step 3: partial velocities of the reduced mass, v_r = a (wA_r x c1) + b (wB_r x d1).
    let bd1 = scale3(md.b, d1);
    let v0 = [zero, -bd1[2], bd1[1]];
    let v3 = [bd1[2], zero, -bd1[0]];
    let v1 = [v3[0], zero, v3[2] - md.a];
    let v2 = [-bd1[1], md.a + bd1[0], zero];
    let v4 = scale3(md.b, cross3(d3, d1));
    // Step 4: the accelerations with every u' = 0.
    let al_a = [zero, -mul(md.r, u3), mul(md.r, u2)];
    let al_d = mad3(u4, [-wc[2], zero, wc[0]], scale3(u5, cross3(wd, d3)));
    let al_b = mad3(md.rr, cross3(wd, d1), al_d);
    let acc_a = [-mad(u3, u3, mul(u2, u2)), mul(wc[0], u2), mul(wc[0], u3)];
    let acc_b = add3(cross3(al_d, d1), cross3(wd, cross3(wd, d1)));
    let acc = mad3(md.a, acc_a, scale3(md.b, acc_b));
    // Step 5: inertia torques.
    let t_a = add3(inertia_a(md, al_a), cross3(wa, inertia_a(md, wa)));
    let t_b = add3(inertia_b(md, al_b, d1), cross3(wb, inertia_b(md, wb, d1)));
    // Step 6: IB applied to the rotor partials c1, c2, c3 and d3 (c2 serves r = 2 and 4).
    let g0 = [
        mad(mul(md.db, d1[0]), d1[0], md.b2),
        mul(mul(md.db, d1[0]), d1[1]),
        mul(mul(md.db, d1[0]), d1[2]),
    ];
    let g1 = [
        mul(mul(md.db, d1[1]), d1[0]),
        mad(mul(md.db, d1[1]), d1[1], md.b2),
        mul(mul(md.db, d1[1]), d1[2]),
    ];
    let g2 = [
        mul(mul(md.db, d1[2]), d1[0]),
        mul(mul(md.db, d1[2]), d1[1]),
        mad(mul(md.db, d1[2]), d1[2], md.b2),
    ];
    let g4 = inertia_b(md, d3, d1);
    let m = md.m;
    let m00 = mad(m, dot3(v0, v0), md.a1 + g0[0]);
    let m01 = mad(m, dot3(v0, v1), g1[0]);
    let m02 = mad(m, dot3(v0, v2), g2[0]);
    let m03 = mad(m, dot3(v0, v3), g1[0]);
    let m04 = mad(m, dot3(v0, v4), g4[0]);
    let m11 = mad(m, dot3(v1, v1), md.a2 + g1[1]);
    let m12 = mad(m, dot3(v1, v2), g2[1]);
    let m13 = mad(m, dot3(v1, v3), g1[1]);
    let m14 = mad(m, dot3(v1, v4), g4[1]);
    let m22 = mad(m, dot3(v2, v2), md.a2 + g2[2]);
    let m23 = mad(m, dot3(v2, v3), g1[2]);
    let m24 = mad(m, dot3(v2, v4), g4[2]);
    let m33 = mad(m, dot3(v3, v3), g1[1]);
    let m34 = mad(m, dot3(v3, v4), g4[1]);
    let m44 = mad(m, dot3(v4, v4), dot3(d3, g4));
    let f = [
        -mad(m, dot3(v0, acc), t_a[0] + t_b[0]),
        -mad(m, dot3(v1, acc), t_a[1] + t_b[1]),
        -mad(m, dot3(v2, acc), t_a[2] + t_b[2]),
        // Eq. 21: the bushing's restoring and damping moment in the bending rows.
        -mad(md.sigma, x[0], mul(md.eta, u4)) - mad(m, dot3(v3, acc), t_b[1]),
        -mad(md.sigma, x[1], mul(md.eta, u5)) - mad(m, dot3(v4, acc), dot3(d3, t_b)),
    ];
    // Step 7.
    let mm = [
        [m00, m01, m02, m03, m04],
        [m01, m11, m12, m13, m14],
        [m02, m12, m22, m23, m24],
        [m03, m13, m23, m33, m34],
        [m04, m14, m24, m34, m44],
    ];
    let du = solve5(mm, f);
    [u4, u5, du[0], du[1], du[2], du[3], du[4]]
}

/// `y + a x` per component.
#[inline(always)]
fn axpy7<R: Real>(a: R, x: &[R; 7], y: &[R; 7]) -> [R; 7] {
    std::array::from_fn(|i| mad(a, x[i], y[i]))
}

/// `y + d` with Kahan compensation `c` (the low-order part the previous updates lost).
#[inline(always)]
fn kahan<R: Real>(y: R, d: R, c: R) -> (R, R) {
    let e = fence(d + c);
    let t = fence(y + e);
    (t, fence(e - fence(t - y)))
}

/// One classical RK4 step, `y + h/6 (((k1 + 2 k2) + 2 k3) + k4)`, the update compensated (Kahan):
/// an increment far below the ulp of its component (the slow drift of du1, the amplitude change
/// of a nearly neutral coning mode) is then not lost step after step. Returns `(y, c)`.
///
/// The four stages are one loop, so that the right-hand side is compiled once, not four times:
/// four inlined copies more than double the lane runner's code and slow its build, and run no
/// faster.
#[inline(always)]
pub fn rk4_step<R: Real>(
    md: &Model<R>,
    y: &[R; 7],
    c: &[R; 7],
    h2: R,
    h: R,
    h6: R,
) -> ([R; 7], [R; 7]) {
    // Stage s evaluates the right-hand side at `y + a[s] k[s - 1]` (stage 0 at `y`).
    let a = [h2, h2, h];
    let mut k = [[R::splat(0.0); 7]; 4];
    let mut at = *y;
    for s in 0..4 {
        k[s] = rhs(md, &at);
        if s < 3 {
            at = axpy7(a[s], &k[s], y);
        }
    }
    let [k1, k2, k3, k4] = k;
    let two = R::splat(2.0);
    let mut yn = *y;
    let mut cn = *c;
    for i in 0..7 {
        let d = mul(h6, mad(two, k3[i], mad(two, k2[i], k1[i])) + k4[i]);
        (yn[i], cn[i]) = kahan(y[i], d, c[i]);
    }
    (yn, cn)
}

/// `m x`, each row a chain of mads from its first column (WGSL `matvec7`).
#[inline(always)]
fn matvec7<R: Real>(m: &Mat7<R>, x: &[R; 7]) -> [R; 7] {
    std::array::from_fn(|i| {
        let r = &m[i];
        let mut acc = mul(r[0], x[0]);
        for j in 1..7 {
            acc = mad(r[j], x[j], acc);
        }
        acc
    })
}

#[inline(always)]
fn add7<R: Real>(a: &[R; 7], b: &[R; 7]) -> [R; 7] {
    std::array::from_fn(|i| a[i] + b[i])
}

/// The nonlinear rest `N(x) = f(x) - L x`.
#[inline(always)]
fn nonlinear<R: Real>(md: &Model<R>, lin: &Mat7<R>, x: &[R; 7]) -> [R; 7] {
    let f = rhs(md, x);
    let l = matvec7(lin, x);
    std::array::from_fn(|i| f[i] - l[i])
}

/// One step of Lawson's integrating-factor RK4 (`docs/dualspin.md` §7b): RK4 on
/// `v = e^{-tL} y`, written back in `y` with the exact increments of [`Linear`],
/// `y + h A y + h/6 (((k1 + h A k1) + 2 (s + h/2 B s)) + k4)`, `s = k2 + k3`, the stages at
/// `e^{hL/2}(y + h/2 k1)`, `e^{hL/2} y + h/2 k2` and `e^{hL} y + h e^{hL/2} k3`, each `k` the
/// rest `N` there. The stiff bending root is in `L`, so the step is stable at any `h`; the update
/// is compensated as in [`rk4_step`], and the stages are one loop for the same reason.
#[inline(always)]
pub fn lawson_step<R: Real>(
    md: &Model<R>,
    m: &Linear<R>,
    y: &[R; 7],
    c: &[R; 7],
    h2: R,
    h: R,
    h6: R,
) -> ([R; 7], [R; 7]) {
    let ay = matvec7(&m.inc, y);
    let mut k = [[R::splat(0.0); 7]; 4];
    let mut at = *y;
    for s in 0..4 {
        k[s] = nonlinear(md, &m.lin, &at);
        at = match s {
            0 => {
                let z = axpy7(h2, &k[0], y);
                axpy7(h2, &matvec7(&m.half, &z), &z)
            }
            1 => axpy7(h2, &add7(&matvec7(&m.half, y), &k[1]), y),
            2 => axpy7(
                h,
                &add7(&ay, &axpy7(h2, &matvec7(&m.half, &k[2]), &k[2])),
                y,
            ),
            _ => at,
        };
    }
    let [k1, k2, k3, k4] = k;
    let s = add7(&k2, &k3);
    let ak1 = matvec7(&m.inc, &k1);
    let bs = matvec7(&m.half, &s);
    let two = R::splat(2.0);
    let mut yn = *y;
    let mut cn = *c;
    for i in 0..7 {
        let t1 = mad(h, ak1[i], k1[i]);
        let t2 = mad(h2, bs[i], s[i]);
        let d = mad(h, ay[i], mul(h6, mad(two, t2, t1) + k4[i]));
        (yn[i], cn[i]) = kahan(y[i], d, c[i]);
    }
    (yn, cn)
}

/// What one sample shows: `lw = ln(|w|/xi0)`, the raw phase `atan2(u3, u2)` and whether |w| is
/// tiny. `w` is first scaled by the power of two that brings its larger component to [1, 2), so
/// neither the squares nor the quotient in `atan2` leave the normal range while `w` is normal.
/// Generic so that the lane runner observes all its lanes at once.
#[inline(always)]
fn observe<R: Real>(u2: R, u3: R, y0: R) -> (R, R, R::Mask) {
    let a2 = u2.abs();
    let a3 = u3.abs();
    let big = select(a3.gt(a2), a3, a2);
    let scale = big.map(|b| f32::from_bits((254 - biased_exponent(b)) << 23));
    let e = big.map(|b| (biased_exponent(b) as i32 - 127) as f32);
    let x2 = mul(u2, scale);
    let x3 = mul(u3, scale);
    let r2 = mad(x2, x2, mul(x3, x3));
    let t = mad(e, R::splat(LN2_HI), -y0);
    let t = mad(e, R::splat(LN2_LO), t);
    let lw = mad(R::splat(0.5), ln(r2), t);
    // Biased exponent below 27.
    (lw, atan2(x3, x2), e.lt(R::splat(-100.0)))
}

/// The biased exponent of `x >= 0`, kept in [1, 253] so that `2^(127 - e)` is normal.
#[inline(always)]
fn biased_exponent(x: f32) -> u32 {
    (x.to_bits() >> 23).clamp(1, 253)
}

/// The unwrapped phase of a sample from its raw angle; updates the turn count and `prev_raw`.
/// An increment of at least pi in size counts as a wrap (`sim.rs`: `d - 2 pi round(d / 2 pi)`).
#[inline(always)]
fn unwrap(s: &mut Trajectory, raw: f32) -> f32 {
    let d = raw - s.prev_raw;
    s.turns = s.turns - i32::from(d >= PI) + i32::from(d <= -PI);
    s.prev_raw = raw;
    mad(TAU, s.turns as f32, raw)
}

/// `(hi, lo) + x` in double-f32: TwoSum, then Fast2Sum of the high part and the errors.
#[inline(always)]
fn dd_add(hl: [f32; 2], x: f32) -> [f32; 2] {
    let s = fence(hl[0] + x);
    let bb = fence(s - hl[0]);
    let err = fence(hl[0] - fence(s - bb)) + fence(x - bb);
    let t = fence(hl[1] + err);
    let hi = fence(s + t);
    [hi, t - fence(hi - s)]
}

/// Adds sample `k` to the four window sums (and keeps the values of the window's first sample).
#[inline(always)]
fn accumulate(s: &mut Trajectory, k: u32, centre: u32, lw: f32, phi: f32) {
    if k == s.k1 {
        s.lw_first = lw;
        s.phi_first = phi;
    }
    let j = (k as i32 - centre as i32) as f32;
    s.sums[0] = dd_add(s.sums[0], lw);
    s.sums[1] = dd_add(s.sums[1], mul(j, lw));
    s.sums[2] = dd_add(s.sums[2], phi);
    s.sums[3] = dd_add(s.sums[3], mul(j, phi));
}

/// The working state and result of one trajectory (twin of WGSL `Trajectory`; layout [`rec`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trajectory {
    pub flags: u32,
    pub k: u32,
    pub sub: u32,
    pub y: [f32; 7],
    pub c: [f32; 7],
    pub prev_raw: f32,
    pub turns: i32,
    pub lw_prev: f32,
    pub maxb2: f32,
    pub k_stop: u32,
    pub k1: u32,
    pub kb_end: u32,
    pub k_cross: u32,
    pub lw_c0: f32,
    pub lw_c1: f32,
    pub lw_first: f32,
    pub phi_first: f32,
    pub sums: [[f32; 2]; 4],
    pub y_stop: [f32; 7],
    pub steps: u32,
}

impl Trajectory {
    /// Read from words laid out as [`rec`] (all zero: not yet initialized).
    pub fn load(w: &[u32]) -> Self {
        let f = |i: usize| f32::from_bits(w[i]);
        Self {
            flags: w[rec::FLAGS],
            k: w[rec::K],
            sub: w[rec::SUB],
            y: std::array::from_fn(|i| f(rec::Y + i)),
            c: std::array::from_fn(|i| f(rec::C + i)),
            prev_raw: f(rec::PREV_RAW),
            turns: w[rec::TURNS] as i32,
            lw_prev: f(rec::LW_PREV),
            maxb2: f(rec::MAXB2),
            k_stop: w[rec::K_STOP],
            k1: w[rec::K1],
            kb_end: w[rec::KB_END],
            k_cross: w[rec::K_CROSS],
            lw_c0: f(rec::LW_C0),
            lw_c1: f(rec::LW_C1),
            lw_first: f(rec::LW_FIRST),
            phi_first: f(rec::PHI_FIRST),
            sums: std::array::from_fn(|i| [f(rec::SUMS + 2 * i), f(rec::SUMS + 2 * i + 1)]),
            y_stop: std::array::from_fn(|i| f(rec::Y_STOP + i)),
            steps: w[rec::STEPS],
        }
    }

    /// Write as [`rec`] words, every NaN canonical.
    pub fn store(&self, w: &mut [u32]) {
        w[rec::FLAGS] = self.flags;
        w[rec::K] = self.k;
        w[rec::SUB] = self.sub;
        for i in 0..7 {
            w[rec::Y + i] = canon(self.y[i]);
            w[rec::C + i] = canon(self.c[i]);
            w[rec::Y_STOP + i] = canon(self.y_stop[i]);
        }
        w[rec::PREV_RAW] = canon(self.prev_raw);
        w[rec::TURNS] = self.turns as u32;
        w[rec::LW_PREV] = canon(self.lw_prev);
        w[rec::MAXB2] = canon(self.maxb2);
        w[rec::K_STOP] = self.k_stop;
        w[rec::K1] = self.k1;
        w[rec::KB_END] = self.kb_end;
        w[rec::K_CROSS] = self.k_cross;
        w[rec::LW_C0] = canon(self.lw_c0);
        w[rec::LW_C1] = canon(self.lw_c1);
        w[rec::LW_FIRST] = canon(self.lw_first);
        w[rec::PHI_FIRST] = canon(self.phi_first);
        for i in 0..4 {
            w[rec::SUMS + 2 * i] = canon(self.sums[i][0]);
            w[rec::SUMS + 2 * i + 1] = canon(self.sums[i][1]);
        }
        w[rec::STEPS] = self.steps;
    }
}

/// `th2² + th3²`.
#[inline(always)]
fn bend2(y: &[f32; 7]) -> f32 {
    mad(y[1], y[1], mul(y[0], y[0]))
}

/// Starts a pass at sample 0 from the initial state; returns `lw` and the phase of sample 0.
#[inline(always)]
fn begin(inp: &Input, s: &mut Trajectory) -> (f32, f32) {
    // Eqs. 25-26 at tau = 0, as the host rounded them.
    s.y = inp.y_init;
    s.c = [0.0; 7];
    s.k = 0;
    s.sub = 0;
    let (lw, raw, _) = observe(s.y[3], s.y[4], inp.y0);
    s.prev_raw = raw;
    s.turns = 0;
    (lw, raw)
}

/// `ceil(2 k / 5)`: the first sample of the fit window of a run that ends at sample `k`.
#[inline(always)]
pub fn window_start(k: u32) -> u32 {
    (2 * k).div_ceil(5)
}

/// Pass A ends at sample `s.k`: stop, or restart for pass B when a growth stop left the head of
/// the window unsummed.
#[inline(always)]
fn stop(inp: &Input, s: &mut Trajectory) {
    s.k_stop = s.k;
    s.y_stop = s.y;
    s.flags |= flags::STOPPED;
    let k1 = window_start(s.k);
    if k1 < inp.k1_pre {
        // Only after growth: samples k1 .. k1_pre are missing. k1 >= 1, so sample 0 never is.
        s.k1 = k1;
        s.kb_end = (inp.k1_pre - 1).min(s.k);
        s.flags |= flags::RESTARTED;
        begin(inp, s);
    } else {
        s.flags |= flags::DONE;
    }
}

/// The first call on a record: sample 0 of pass A.
#[inline(always)]
fn init(inp: &Input, s: &mut Trajectory) {
    s.flags = flags::INIT;
    s.k1 = inp.k1_pre;
    let (lw, raw) = begin(inp, s);
    s.lw_prev = lw;
    s.maxb2 = bend2(&s.y);
    if inp.k1_pre == 0 {
        accumulate(s, 0, inp.centre, lw, raw);
    }
    if inp.k_last == 0 {
        stop(inp, s);
    }
}

/// Sample `s.k >= 1` of pass A: divergence, measurement, crossing, sums, stop.
#[inline(always)]
fn sample_a(inp: &Input, s: &mut Trajectory, (lw, raw, tiny): (f32, f32, bool)) {
    let y = s.y;
    if !(finite(y[0])
        && finite(y[1])
        && finite(y[2])
        && finite(y[3])
        && finite(y[4])
        && finite(y[5])
        && finite(y[6]))
    {
        s.k_stop = s.k;
        s.y_stop = y;
        s.flags |= flags::DIVERGED | flags::STOPPED | flags::DONE;
        return;
    }
    let phi = unwrap(s, raw);
    let b2 = bend2(&y);
    s.maxb2 = select(b2 > s.maxb2, b2, s.maxb2);
    if tiny {
        s.flags |= flags::TINY;
    }
    if (s.flags & flags::CROSSED) == 0 && (lw <= -1.0 || lw >= 1.0) {
        s.flags |= flags::CROSSED;
        s.k_cross = s.k;
        s.lw_c0 = s.lw_prev;
        s.lw_c1 = lw;
    }
    s.lw_prev = lw;
    if s.k >= inp.k1_pre {
        accumulate(s, s.k, inp.centre, lw, phi);
    }
    let grew = lw >= 2.0;
    if grew {
        s.flags |= flags::GREW;
    }
    if grew || s.k >= inp.k_last {
        stop(inp, s);
    }
}

/// Sample `s.k >= 1` of pass B: the same samples again, summed only in the window head.
#[inline(always)]
fn sample_b(inp: &Input, s: &mut Trajectory, lw: f32, raw: f32) {
    let phi = unwrap(s, raw);
    if s.k >= s.k1 {
        accumulate(s, s.k, inp.centre, lw, phi);
    }
    if s.k >= s.kb_end {
        s.flags |= flags::DONE;
    }
}

/// Sample `s.k >= 1` of either pass, from `obs`, the [`observe`] of `s.y` (made by the caller, so
/// that the lane runner observes all its lanes at once).
#[inline(always)]
fn sample(inp: &Input, s: &mut Trajectory, obs: (f32, f32, bool)) {
    if (s.flags & flags::STOPPED) == 0 {
        sample_a(inp, s, obs);
    } else {
        sample_b(inp, s, obs.0, obs.1);
    }
}

/// Advance one trajectory by at most `budget` steps, initializing the record on the first
/// call. Twin of the WGSL `main` for one invocation.
#[inline(always)]
pub fn advance(inp: &Input, s: &mut Trajectory, budget: u32) {
    let md = model(inp.groups.to_array());
    if (s.flags & flags::INIT) == 0 {
        init(inp, s);
    }
    let mut i = 0u32;
    while i < budget && (s.flags & flags::DONE) == 0 {
        (s.y, s.c) = if inp.integrator == integrator::LAWSON {
            lawson_step(&md, &inp.linear, &s.y, &s.c, inp.h2, inp.h, inp.h6)
        } else {
            rk4_step(&md, &s.y, &s.c, inp.h2, inp.h, inp.h6)
        };
        s.steps += 1;
        s.sub += 1;
        if s.sub >= inp.substeps {
            s.sub = 0;
            s.k += 1;
            let obs = observe(s.y[3], s.y[4], inp.y0);
            sample(inp, s, obs);
        }
        i += 1;
    }
}

/// [`advance`] on words: `input` laid out as [`input`], `record` as [`rec`].
pub fn advance_words(input_words: &[u32], record: &mut [u32], budget: u32) {
    let inp = Input::load(input_words);
    let mut s = Trajectory::load(record);
    advance(&inp, &mut s, budget);
    s.store(record);
}

// ---- The kernel object for the trajectory runner ----

/// The coning trajectory kernel: stateless, every per-sample value is in the input record.
#[derive(Debug, Clone, Copy, Default)]
pub struct ConingKernel;

/// The complete WGSL module of this kernel (as [`super::TrajectoryKernel::shader_source`]).
pub fn module_source() -> String {
    let mut s = layout::wgsl_layout();
    s.push_str(include_str!("../../../shaders/coning.wgsl"));
    crate::shaders::module(&s)
}

impl crate::kernels::TrajectoryKernel for ConingKernel {
    fn name(&self) -> &'static str {
        "coning"
    }
    fn self_test_inputs(&self) -> Vec<u32> {
        // Golden cases G01 (decays), G07 (grows, stops and restarts), G10 (counter-rotating
        // platform), capped at 3000 steps so the test takes milliseconds.
        let opts = SimOptions {
            rhs_budget: 12_000,
            ..SimOptions::default()
        };
        [
            [0.9, 0.8, 0.6, 0.0, 0.0, 0.0, 0.3, 0.375],
            [1.5, 0.75, 0.5, 0.03, 0.0, 1.0, 1.0, 4.0],
            [1.5, 1.25, 0.5, 0.04, -1.5, 0.0, 2.0, 4.0],
        ]
        .iter()
        .flat_map(|g| {
            ConingCase::new(Groups32::from_array(*g), &opts)
                .input
                .to_words()
        })
        .collect()
    }
    fn shader_source(&self) -> String {
        module_source()
    }
    fn input_words(&self) -> usize {
        input::WORDS
    }
    fn record_words(&self) -> usize {
        rec::WORDS
    }
    fn max_steps(&self, input: &[u32]) -> u64 {
        ConingCase::max_steps_of(&Input::load(input))
    }
    fn run_queue(
        &self,
        inputs: &[u32],
        next: &dyn Fn() -> Option<usize>,
        budget: u32,
        done: &mut dyn FnMut(usize, &[u32]),
    ) {
        lanes::run_queue(inputs, next, budget, done);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_start_is_ceil_two_fifths() {
        for k in 0..1000u32 {
            let exact = (2.0 * f64::from(k) / 5.0).ceil() as u32;
            assert_eq!(window_start(k), exact, "k = {k}");
        }
    }

    #[test]
    fn dd_add_keeps_what_f32_loses() {
        let mut s = [0.0f32; 2];
        let mut exact = 0.0f64;
        for i in 0..100_000 {
            let x = 1.0 + (i as f32) * 1e-7;
            s = dd_add(s, x);
            exact += f64::from(x);
        }
        let got = f64::from(s[0]) + f64::from(s[1]);
        assert!(((got - exact) / exact).abs() < 1e-12, "{got} vs {exact}");
    }

    #[test]
    fn observe_matches_f64_over_the_range() {
        for &(u2, u3) in &[
            (0.01f32, 0.0f32),
            (-3e-20, 2e-21),
            (1e-30, -1e-30),
            (0.5, 0.25),
            (-1e5, 3.0),
        ] {
            let (lw, raw, _) = observe(u2, u3, 0.0);
            let w = f64::from(u2).hypot(f64::from(u3));
            assert!(
                (f64::from(lw) - w.ln()).abs() < 1e-5,
                "ln|w| of ({u2}, {u3}): {lw}"
            );
            let a = f64::from(u3).atan2(f64::from(u2));
            assert!(
                (f64::from(raw) - a).abs() < 1e-6,
                "phase of ({u2}, {u3}): {raw}"
            );
        }
    }

    #[test]
    fn rhs_matches_the_f64_exact_model() {
        use crate::model::dualspin::eom::{Dynamics, ExactModel};
        let g = crate::model::dualspin::eom::tests::G;
        let g32 = Groups32::from_f64(&g);
        let x = [0.01, -0.007, 0.003, 0.05, -0.03, 0.008, -0.005];
        let mut x64 = x;
        x64[2] += g.rho;
        let want = ExactModel::new(&g32.to_f64()).rhs(&x64);
        let got = rhs(&model(g32.to_array()), &x.map(|v| v as f32));
        for i in 0..7 {
            let err = (f64::from(got[i]) - want[i]).abs();
            assert!(
                err < 1e-6 * (1.0 + want[i].abs()),
                "component {i}: {} vs {}",
                got[i],
                want[i]
            );
        }
    }
}
