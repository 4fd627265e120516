//! Kernel `penetration`: the f32 twin of the rigid-sphere penetration model (f64 reference:
//! [`crate::model::penetration`]), so that a sample's record is bit-identical on the CPU and the
//! GPU. This file is the twin of `shaders/penetration.wgsl`: the same functions in the same order,
//! built only from [`crate::exact`] and written once over [`Real`] (`f32` for one sample,
//! [`Lanes`] for the CPU fast path). What both twins share is in [`layout`], a study's kernel in
//! [`setup`]. The numerics (the functions the exact op set lacks, the quadrature, the invalid
//! records, the compiler guard): `docs/penetration.md` §11.

pub mod layout;
pub mod setup;

use crate::exact::consts::{EXP_P3, EXP_P4, EXP_P5, EXP_P6, EXP_P7};
use crate::exact::{Lanes, Mask, Real, div, exp, finite, horner, ln, mad, mul, select, sqrt};
use crate::kernels::common::{KernelParams, sample_inputs};
use crate::sampling::dist::Descriptor;
use layout::consts::*;
use layout::{
    BISECTION_STEPS, COSINE_RK4_STEPS, FORCE_COSINE, LOCK_GIVEN, LOCK_IMPEDANCE, LOCK_RIGID,
    LOCK_SPHERE, MAX_INPUTS, N_BASE_INPUTS, N_OUTPUTS, RULE_EPS, RULE_FINITE, SPHERE_NEWTON_STEPS,
    flags,
};
use setup::PenetrationConsts;

// ---------------------------------------------------------------------------------------------
// Functions the exact op set lacks.

/// `x > 0` and finite.
#[inline(always)]
fn positive<R: Real>(x: R) -> R::Mask {
    x.gt(R::splat(0.0)) & finite(x)
}

/// `x >= 0` and finite.
#[inline(always)]
fn non_negative<R: Real>(x: R) -> R::Mask {
    x.ge(R::splat(0.0)) & finite(x)
}

/// `exp(x) - 1`: Taylor series to x^9/9! for |x| <= 1/2 (truncation below 1e-9 relative),
/// `exp(x) - 1` beyond (where it cancels by at most 1.6x).
#[inline(always)]
pub fn expm1<R: Real>(x: R) -> R {
    let c = R::splat;
    let mut p = c(PEN_INV_FACT9);
    for k in [PEN_INV_FACT8, EXP_P7, EXP_P6, EXP_P5, EXP_P4, EXP_P3, 0.5] {
        p = mad(p, x, c(k));
    }
    crate::select_lazy!(x.abs().le(c(0.5)), mad(mul(p, x), x, x), exp(x) - c(1.0))
}

/// An opaque copy (the WGSL twin XORs the bits with the runtime zero), so that no GPU compiler
/// can simplify `(1 + x) - 1` to `x` or `(1 + x) == 1` to `x == 0`; Rust never does.
#[inline(always)]
pub fn keep<R: Real>(x: R) -> R {
    x
}

/// `ln(1 + x)` for `x > -1`: `u = 1 + x`, then `ln(u) * x/(u - 1)`, which corrects the rounding
/// of `u` (Goldberg); `x` itself where `u` rounds to 1. `u` goes through [`keep`].
#[inline(always)]
pub fn log1p<R: Real>(x: R) -> R {
    let one = R::splat(1.0);
    let u = keep(one + x);
    let corrected = mul(ln(u), div(x, u - one));
    select(u.eq(one), x, corrected)
}

/// Cube root of `x >= 0`: `x^(-1/3)` from a bit-trick seed and four division-free Newton steps,
/// then `c = x y^2` and one correction `c + (x - c^3) y^2/3`. Arguments below 2^-90 are scaled
/// by 2^90 (exact) so the seed stays in range; `cbrt(0) = 0`.
#[inline(always)]
pub fn cbrt<R: Real>(x: R) -> R {
    let k = R::splat;
    let tiny = x.lt(k(PEN_TWO_M90));
    let xs = select(tiny, mul(x, k(PEN_TWO_P90)), x);
    let mut y = xs.map(|v| f32::from_bits(0x54A2_1D2Au32.wrapping_sub(v.to_bits() / 3)));
    for _ in 0..4 {
        let y3 = mul(mul(y, y), y);
        y = mul(y, mul(mad(-xs, y3, k(4.0)), k(PEN_THIRD)));
    }
    let y2 = mul(y, y);
    let c = mul(xs, y2);
    let r = mad(-mul(c, c), c, xs);
    let c = mad(mul(r, y2), k(PEN_THIRD), c);
    let c = select(tiny, mul(c, k(PEN_TWO_M30)), c);
    select(x.eq(k(0.0)), k(0.0), c)
}

/// `sum_{n=1}^{20} x^n/n^2` by Horner's rule from the smallest term up (x in [0, 1/2]).
#[inline(always)]
pub fn li2_series<R: Real>(x: R) -> R {
    mul(horner(&PEN_LI2_C, x), x)
}

/// `pi^2/6 - Li2(x) = ln(x) ln(1-x) + Li2(1-x)` for x in (1/2, 1): the reflection without its
/// cancelling `pi^2/6`; `1 - x` is exact there (Sterbenz).
#[inline(always)]
pub fn li2_reflected<R: Real>(x: R) -> R {
    let y = R::splat(1.0) - x;
    mad(ln(x), ln(y), li2_series(y))
}

/// Dilogarithm `Li2(x)` for x in [0, 1): the series up to 1/2, the reflection above. Both are
/// evaluated and one is selected (a branch per lane would not vectorize).
#[inline(always)]
pub fn li2<R: Real>(x: R) -> R {
    let c = R::splat;
    crate::select_lazy!(x.le(c(0.5)), li2_series(x), c(PEN_PI2_6) - li2_reflected(x))
}

/// `pi^2/6 - Li2(x)` for x in [0, 1): the hardening integral of `p_s`, accurate near 1 too.
#[inline(always)]
pub fn li2_complement<R: Real>(x: R) -> R {
    let c = R::splat;
    crate::select_lazy!(x.le(c(0.5)), c(PEN_PI2_6) - li2_series(x), li2_reflected(x))
}

// ---------------------------------------------------------------------------------------------
// Model steps (design §0, in the order of §6), written once over [`Real`]: `f32` is the twin of
// one WGSL invocation, [`Lanes`] the CPU fast path. Where the WGSL twin branches on a value, the
// lanes compute each side that some lane takes and select ([`crate::select_lazy`]); the rare
// stop of a shallow sphere is located by the scalar bisection, lane by lane ([`Real::patch`]).

/// Planar impedance match of the projectile on the target (design §3):
/// `u = 2c/(b + sqrt(b^2 + 4ac))`, `a = rho S - rho_p Sp`, `b = rho C0 + rho_p C0p + 2 rho_p Sp V`,
/// `c = rho_p V (C0p + Sp V)`.
#[inline(always)]
pub fn impedance_match<R: Real>(rho: R, c0: R, s: R, rho_p: R, c0p: R, sp: R, v: R) -> R {
    let k = R::splat;
    // §0 step 1 (§3): the planar impedance match u_p = 2c/(b + √(b^2 + 4ac)).
    let rps = mul(rho_p, sp);
    let a = mad(rho, s, -rps);
    let b = mad(rps + rps, v, mad(rho, c0, mul(rho_p, c0p)));
    let c = mul(mul(rho_p, v), mad(sp, v, c0p));
    let disc = mad(b, b, mul(k(4.0) * a, c));
    // >= 0 in exact arithmetic; the select guards rounding and lets NaN through.
    let disc = select(disc.lt(k(0.0)), k(0.0), disc);
    div(k(2.0) * c, b + sqrt(disc))
}

/// Particle velocity behind the spherical locking shock of a wall at `V` (design §3, `sphere`):
/// `lam` solves `S lam^3 + (C0/V) lam - 1 = 0`, which is increasing and convex for `lam > 0`, so
/// Newton from `min(V/C0, 1)` converges; `u_p = lam^2 V`.
#[inline(always)]
pub fn sphere_particle_velocity<R: Real>(c0: R, s: R, v: R) -> R {
    let k = R::splat;
    // §3, option sphere: Newton on S lam^3 + (C0/V) lam - 1 = 0, then u_p = lam^2 V.
    let q = div(c0, v);
    let start = div(v, c0);
    let mut lam = select(start.lt(k(1.0)), start, k(1.0));
    for _ in 0..SPHERE_NEWTON_STEPS {
        let l2 = mul(lam, lam);
        let g = mad(mul(s, l2), lam, mad(q, lam, k(-1.0)));
        let dg = mad(k(3.0) * s, l2, q);
        lam = lam - div(g, dg);
    }
    mul(mul(lam, lam), v)
}

/// Locking state `(u_p, eps_l)` for a locking-mode code (design §3); `u_p` is NaN for the modes
/// that do not use the Hugoniot.
#[inline(always)]
pub fn locking_state<R: Real>(pc: &PenetrationConsts, x: &Inputs<R>) -> (R, R) {
    let mode = pc.locking;
    let mut u_p = R::splat(f32::NAN);
    let mut eps = R::splat(0.0);
    if mode == LOCK_IMPEDANCE || mode == LOCK_RIGID || mode == LOCK_SPHERE {
        u_p = x.v;
        if mode == LOCK_IMPEDANCE {
            u_p = impedance_match(x.rho, x.c0, x.s, x.rho_p, x.c0p, x.sp, x.v);
        }
        if mode == LOCK_SPHERE {
            u_p = sphere_particle_velocity(x.c0, x.s, x.v);
        }
        // §0 step 2 (§3): eps_l = u_p/(C0 + S u_p).
        eps = div(u_p, mad(x.s, u_p, x.c0));
    }
    if mode == LOCK_GIVEN {
        eps = R::splat(pc.eps_given);
    }
    (u_p, eps)
}

/// Cavity-expansion coefficients (design §4.5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity<R = f32> {
    /// `lam = eps^(1/3)` (-).
    pub lam: R,
    /// `B1 = 1/(1 + lam + lam^2)` (-).
    pub b1: R,
    /// `B2 = 1.5 B1 + lam/2` (-).
    pub b2: R,
    /// `x_b = -expm1(-Y/(2G))` (-).
    pub x_b: R,
    /// Static pressure (Pa).
    pub p_s: R,
}

/// `(2Y/3) ln(1/x) + (4Et/9)(pi^2/6 - Li2(x))`: the strength integral over a plastic shell.
#[inline(always)]
pub fn plastic_shell<R: Real>(x: R, y: R, et: R) -> R {
    let c = R::splat;
    // §4.5: (2Y/3) ln(1/x) + (4Et/9) (pi^2/6 - Li2(x)).
    mad(
        mul(y, c(PEN_TWO_THIRDS)),
        -ln(x),
        mul(mul(et, c(PEN_FOUR_NINTHS)), li2_complement(x)),
    )
}

/// `p_s` on both branches (design §4.5): plastic shell only when `eps >= x_b`, otherwise with a
/// locked-elastic zone `(4G/3)[Li2(x_b) - Li2(eps)]`.
#[inline(always)]
pub fn static_pressure<R: Real>(eps: R, x_b: R, y: R, g: R, et: R) -> R {
    // §0 step 4 (§4.5): p_s, the plastic shell alone when eps_l >= x_b, else with the
    // locked-elastic zone (4G/3) [Li2(x_b) - Li2(eps_l)].
    crate::select_lazy!(eps.ge(x_b), plastic_shell(eps, y, et), {
        mad(
            mul(g, R::splat(PEN_FOUR_THIRDS)),
            li2(x_b) - li2(eps),
            plastic_shell(x_b, y, et),
        )
    })
}

/// `lam`, `B1`, `B2`, `x_b`, `p_s` for locking strain `eps` (design §0 steps 3-4).
#[inline(always)]
pub fn cavity<R: Real>(eps: R, y: R, g: R, et: R) -> Cavity<R> {
    let c = R::splat;
    // §0 step 3: lam = eps_l^(1/3), B1 = 1/(1 + lam + lam^2), B2 = 1.5 B1 + lam/2.
    let lam = cbrt(eps);
    let b1 = div(c(1.0), mad(lam, lam, c(1.0) + lam));
    let b2 = mad(c(1.5), b1, c(0.5) * lam);
    // §0 step 4: x_b = 1 - e^(-Y/(2G)) (§4.4), then p_s.
    let x_b = -expm1(-div(y, c(2.0) * g));
    let p_s = static_pressure(eps, x_b, y, g, et);
    Cavity {
        lam,
        b1,
        b2,
        x_b,
        p_s,
    }
}

/// `j(zeta; mu) = int_0^zeta s/(1 + mu s) dz`, `s = z(2 - z)`, by 16-point Gauss-Legendre on
/// `[0, zeta]`: a sum of positive terms, nothing cancels.
#[inline(always)]
pub fn j_integral<R: Real>(zeta: R, mu: R) -> R {
    let c = R::splat;
    // §0 step 5 (§5.1): j(zeta; mu) = int_0^zeta s/(1 + mu s) dz, s = z(2 - z).
    let mut acc = c(0.0);
    for k in 0..16 {
        let z = mul(zeta, c(PEN_GL_X[k]));
        let s = mul(z, c(2.0) - z);
        let w = PEN_GL_W[if k < 8 { k } else { 15 - k }];
        acc = mad(c(w), div(s, mad(mu, s, c(1.0))), acc);
    }
    mul(zeta, acc)
}

/// `j(1; mu)`, the shallow phase's whole energy integral, without quadrature. With `t = 1 - z`,
/// `j(1; mu) = int_0^1 (1 - t^2)/(1 + mu (1 - t^2)) dt = [1 - (1 - x) atanh(b)/b]/mu`, where
/// `x = b^2 = mu/(1 + mu)`; expanding `atanh(b)/b = sum x^n/(2n + 1)` gives
/// `j = (1 - x) sum_{n>=1} 2 x^(n-1)/(4n^2 - 1)`, a sum of positive terms used for `x <= 1/2`
/// (`mu <= 1`). Above, the closed form cancels by less than 3x. `1 - x = 1/(1 + mu)` and
/// `1 - b = (1 - x)/(1 + b)` are formed without cancellation.
#[inline(always)]
pub fn j_one<R: Real>(mu: R) -> R {
    let c = R::splat;
    // §5.1: j(1; mu), the energy integral of the whole shallow phase.
    let y = div(c(1.0), c(1.0) + mu);
    let x = mul(mu, y);
    crate::select_lazy!(x.le(c(0.5)), mul(y, horner(&PEN_J1_C, x)), {
        let b = sqrt(x);
        let artanh_b = c(0.5) * log1p(div(mul(c(2.0) * b, c(1.0) + b), y));
        let bracket = c(1.0) - mul(y, div(artanh_b, b));
        mul(div(y, x), bracket)
    })
}

/// Root in [0, 1] of `j(zeta; mu) = goal` by bisection (j is increasing).
#[inline(always)]
pub fn bisect_j(goal: f32, mu: f32) -> f32 {
    let mut lo = 0.0f32;
    let mut hi = 1.0f32;
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if j_integral(mid, mu) - goal < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// How the sphere ends up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penetration<R: Real = f32> {
    /// Speed at `q = D/2` (m/s); 0 if it stops before.
    pub v0: R,
    /// `q_t/D` (-).
    pub q_over_d: R,
    /// Whether it stops within the shallow phase.
    pub shallow: R::Mask,
}

/// Projected force model, closed form (design §5.1): `L = log1p(K V^2/p_s)`,
/// `E_R = (3K/(2 rho_p)) j(1; mu)`; deep if `L > E_R`, else the stop root of the j-equation.
#[inline(always)]
pub fn projected<R: Real>(p_s: R, k: R, rho_p: R, mu: R, v: R) -> Penetration<R> {
    let c = R::splat;
    // §0 step 5 (§5.1): L = ln(1 + K V^2/p_s), E_R = (3K/(2 rho_p)) j(1; mu).
    let rate = mul(c(1.5), div(k, rho_p));
    let l = log1p(div(mul(k, mul(v, v)), p_s));
    let e_r = mul(rate, j_one(mu));
    let deep = l.gt(e_r);
    let excess = l - e_r;
    // Deep (L > E_R): v0^2 = (p_s/K) (e^(L - E_R) - 1),
    // q_t/D = 1/2 + (rho_p (1 + mu)/(3K)) (L - E_R).
    let v0 = sqrt(mul(div(p_s, k), expm1(excess)));
    let q_deep = mad(div(mul(rho_p, c(1.0) + mu), c(3.0) * k), excess, c(0.5));
    // Shallow (L <= E_R): q_t/D = zeta*/2, where (3K/(2 rho_p)) j(zeta*; mu) = L.
    let goal = div(l, rate);
    let zeta = c(0.0).patch(!deep, |i| bisect_j(goal.lane(i), mu.lane(i)));
    Penetration {
        v0: select(deep, v0, c(0.0)),
        q_over_d: select(deep, q_deep, c(0.5) * zeta),
        shallow: !deep,
    }
}

/// `dw/dzeta` of the cosine shallow phase (design §5.3), `w = q_dot^2/V^2`, with the cap factors
/// written cancellation-free in `z`: `1-c^2 = z(2-z)`, `1-c^3 = z(3 + z(z-3))`,
/// `1-c^4 = (1-c^2)(1+c^2)`; `sr = (3/(2 rho_p)) p_s/V^2`, `dr = (3/(2 rho_p)) K/2`.
#[inline(always)]
pub fn cosine_slope<R: Real>(z: R, w: R, sr: R, dr: R, mu: R) -> R {
    let k = R::splat;
    // §5.3: du/dzeta = -(3/(2 rho_p)) [p_s (1-c^2) + (rho B2/2)(1-c^4) u]/(1 + mu_c (1-c^3)),
    // here in w = u/V^2.
    let c = k(1.0) - z;
    let cap2 = mul(z, k(2.0) - z);
    let cap3 = mul(z, mad(z, z - k(3.0), k(3.0)));
    let cap4 = mul(cap2, mad(c, c, k(1.0)));
    -div(mad(sr, cap2, mul(mul(dr, cap4), w)), mad(mu, cap3, k(1.0)))
}

/// One classical RK4 step of length `h` from `(z, w)`.
#[inline(always)]
pub fn cosine_rk4<R: Real>(z: R, w: R, h: R, sr: R, dr: R, mu: R) -> R {
    let c = R::splat;
    let hh = c(0.5) * h;
    let k1 = cosine_slope(z, w, sr, dr, mu);
    let k2 = cosine_slope(z + hh, mad(hh, k1, w), sr, dr, mu);
    let k3 = cosine_slope(z + hh, mad(hh, k2, w), sr, dr, mu);
    let k4 = cosine_slope(z + h, mad(h, k3, w), sr, dr, mu);
    mad(mul(h, c(PEN_SIXTH)), k1 + c(2.0) * k2 + c(2.0) * k3 + k4, w)
}

/// Fraction in [0, 1] of the step from `(z, w)` at which `w` reaches 0, by bisection on
/// `-rk4(z, w, h frac)` (which increases through 0).
#[inline(always)]
pub fn bisect_step(z: f32, w: f32, h: f32, sr: f32, dr: f32, mu: f32) -> f32 {
    let mut lo = 0.0f32;
    let mut hi = 1.0f32;
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if -cosine_rk4(z, w, mul(h, mid), sr, dr, mu) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Cosine force model (design §5.3): RK4 over the shallow phase in [`COSINE_RK4_STEPS`] steps
/// (stop located inside its step by bisection), then the closed-form deep phase
/// `q_t/D = 1/2 + (2 rho_p (1+mu_c)/(3K)) log1p(K v0^2/(2 p_s))`. A lane that stops keeps the
/// state of its last step; the loop ends when every lane has stopped.
#[inline(always)]
pub fn cosine<R: Real>(p_s: R, k: R, rho_p: R, mu: R, v: R) -> Penetration<R> {
    let c = R::splat;
    let v2 = mul(v, v);
    let sr = div(mul(c(1.5), p_s), mul(rho_p, v2));
    let dr = mul(c(0.75), div(k, rho_p));
    // §5.3 shallow phase: from w(0) = 1 (u(0) = V^2) to zeta = 1, or to the stop,
    // q_t/D = zeta/2.
    let h = PEN_COSINE_H;
    let mut w = c(1.0);
    let mut stopped = <R::Mask as Mask>::splat(false);
    let (mut z_stop, mut w_stop) = (c(0.0), c(0.0));
    for step in 0..COSINE_RK4_STEPS {
        let z = c(h * step as f32);
        let next = cosine_rk4(z, w, c(h), sr, dr, mu);
        let stops = !stopped & next.le(c(0.0));
        z_stop = select(stops, z, z_stop);
        w_stop = select(stops, w, w_stop);
        stopped = stopped | stops;
        w = select(stopped, w, next);
        if stopped.all() {
            break;
        }
    }
    // §5.3 deep phase: q_t/D = 1/2 + (2 rho_p (1 + mu_c)/(3K)) ln(1 + K v0^2/(2 p_s)).
    let v0_sq = mul(w, v2);
    let coef = div(mul(c(2.0) * rho_p, c(1.0) + mu), c(3.0) * k);
    let deep = mul(coef, log1p(div(mul(k, v0_sq), c(2.0) * p_s)));
    let zeta = c(0.0).patch(stopped, |i| {
        let (z, w) = (z_stop.lane(i), w_stop.lane(i));
        mad(
            h,
            bisect_step(z, w, h, sr.lane(i), dr.lane(i), mu.lane(i)),
            z,
        )
    });
    Penetration {
        v0: select(stopped, c(0.0), sqrt(v0_sq)),
        q_over_d: select(stopped, c(0.5) * zeta, c(0.5) + deep),
        shallow: stopped,
    }
}

// ---------------------------------------------------------------------------------------------
// One sample.

/// The sampled inputs by name (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs<R = f32> {
    pub d: R,
    pub rho_p: R,
    pub rho: R,
    pub y: R,
    pub e: R,
    pub et: R,
    pub c0: R,
    pub s: R,
    pub c0p: R,
    pub sp: R,
    pub v: R,
    /// Shear modulus: slot 11 if given, else `E/3`.
    pub g: R,
}

/// The inputs of slot values `x` (11 or 12 of them), with the invalid-input bits of the slots
/// and the mask of the samples that break none of them.
#[inline(always)]
pub fn inputs<R: Real>(x: &[R; MAX_INPUTS], n_inputs: usize) -> (Inputs<R>, R::Bits, R::Mask) {
    let has_g = n_inputs > N_BASE_INPUTS;
    let g = if has_g {
        x[11]
    } else {
        div(x[4], R::splat(3.0))
    };
    let inp = Inputs {
        d: x[0],
        rho_p: x[1],
        rho: x[2],
        y: x[3],
        e: x[4],
        et: x[5],
        c0: x[6],
        s: x[7],
        c0p: x[8],
        sp: x[9],
        v: x[10],
        g,
    };
    let sh = flags::INVALID_SHIFT;
    let mut ok = <R::Mask as Mask>::splat(true);
    let mut bad = R::bit(!ok, 0);
    for (i, &xi) in x.iter().enumerate().take(N_BASE_INPUTS) {
        let o = if i == 5 {
            non_negative(xi)
        } else {
            positive(xi)
        };
        bad = bad | R::bit(!o, sh + i as u32);
        ok = ok & o;
    }
    if has_g {
        let o = positive(x[11]);
        bad = bad | R::bit(!o, sh + 11);
        ok = ok & o;
    }
    (inp, bad, ok)
}

/// All outputs of one sample plus the flag word.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs<R: Real = f32> {
    /// In [`OUTPUT_NAMES`](layout::OUTPUT_NAMES) order.
    pub values: [R; 11],
    /// [`flags`] bits.
    pub flags: R::Bits,
}

/// The model for one sample of slot values `x` (design §0): validation, locking state,
/// cavity, added mass, penetration and limit states.
#[inline(always)]
pub fn model<R: Real>(pc: &PenetrationConsts, x: &[R; MAX_INPUTS], n_inputs: usize) -> Outputs<R> {
    let c = R::splat;
    let (inp, mut bad, mut ok) = inputs(x, n_inputs);
    let sh = flags::INVALID_SHIFT;
    // §3: locking state (steps 1-2).
    let (u_p, eps) = locking_state(pc, &inp);
    // Rules 12 and 13 are checked only for valid inputs: on invalid inputs they would depend on
    // arithmetic with NaN and inf, which GPU compilers may treat differently.
    let eps_ok = eps.ge(c(0.0)) & eps.lt(c(1.0));
    bad = bad | R::bit(ok & !eps_ok, sh + RULE_EPS);
    ok = ok & eps_ok;
    // §3: rho_l = rho/(1 - eps_l).
    let rho_l = div(inp.rho, c(1.0) - eps);
    // §4.5: cavity-pressure coefficients (steps 3-4).
    let cav = cavity(eps, inp.y, inp.g, inp.et);
    // §5: added mass, shallow and deep phases (step 5). mu = (3/4) B1 rho/rho_p (projected,
    // §5.1) or B1 rho/(2 rho_p) (cosine, §5.3), 0 without the B1 term; K = rho B2.
    let ratio = div(inp.rho, inp.rho_p);
    let coef = if pc.force == FORCE_COSINE { 0.5 } else { 0.75 };
    let mu = if pc.added_mass != 0 {
        mul(mul(c(coef), cav.b1), ratio)
    } else {
        c(0.0)
    };
    let k = mul(inp.rho, cav.b2);
    let pen = if pc.force == FORCE_COSINE {
        cosine(cav.p_s, k, inp.rho_p, mu, inp.v)
    } else {
        projected(cav.p_s, k, inp.rho_p, mu, inp.v)
    };
    let q_t = mul(pen.q_over_d, inp.d);
    let hugoniot = pc.locking <= LOCK_SPHERE;
    let mut all_finite = finite(eps)
        & finite(rho_l)
        & finite(cav.b1)
        & finite(cav.b2)
        & finite(cav.p_s)
        & finite(mu)
        & finite(pen.v0)
        & finite(q_t)
        & finite(pen.q_over_d);
    if hugoniot {
        all_finite = all_finite & finite(u_p);
    }
    bad = bad | R::bit(ok & !all_finite, sh + RULE_FINITE);
    ok = ok & all_finite;
    let nan = c(f32::NAN);
    let u_p = if hugoniot { select(ok, u_p, nan) } else { nan };
    let values = [
        u_p,
        select(ok, eps, nan),
        select(ok, rho_l, nan),
        select(ok, cav.b1, nan),
        select(ok, cav.b2, nan),
        select(ok, cav.p_s, nan),
        select(ok, mu, nan),
        select(ok, pen.v0, nan),
        select(ok, q_t, nan),
        select(ok, pen.q_over_d, nan),
        select(ok, select(pen.shallow, c(1.0), c(0.0)), nan),
    ];
    let q = values[8];
    let mut fl = bad | R::bit(ok & pen.shallow, 3);
    // §10: the limit states q_t > h and the perforation and spall proxies q_t > h/k.
    for (bit, h) in [(0, pc.h), (1, pc.h_perforation), (2, pc.h_spall)] {
        if h > 0.0 {
            fl = fl | R::bit(ok & q.gt(c(h)), bit);
        }
    }
    Outputs { values, flags: fl }
}

/// Evaluate sample `index` into `out` (`n_inputs + N_OUTPUTS` words: inputs, outputs, flags).
#[inline(always)]
pub fn eval(
    kp: &KernelParams,
    pc: &PenetrationConsts,
    dists: &[Descriptor],
    copula: &[Descriptor],
    given: &[f32],
    index: u64,
    out: &mut [u32],
) {
    let mut x = [0.0f32; MAX_INPUTS];
    let n = dists.len().min(MAX_INPUTS);
    sample_inputs(kp, &dists[..n], copula, given, index, &mut x[..n]);
    let o = model(pc, &x, n);
    for (w, xi) in out.iter_mut().zip(x[..n].iter()) {
        *w = xi.to_bits();
    }
    for (w, v) in out[n..].iter_mut().zip(o.values.iter()) {
        *w = v.to_bits();
    }
    out[n + o.values.len()] = o.flags;
}

/// [`eval`] for the `L` samples from `base` (CPU fast path): the same operations on
/// [`Lanes`].
#[inline(always)]
pub fn eval_lanes<const L: usize>(
    kp: &KernelParams,
    pc: &PenetrationConsts,
    dists: &[Descriptor],
    copula: &[Descriptor],
    given: &[f32],
    base: u64,
    mut cols: crate::lanes::LaneColumns<'_, L>,
) {
    use crate::kernels::common::sample_inputs_lanes;
    let n = dists.len().min(MAX_INPUTS);
    let xs = cols.inputs::<MAX_INPUTS>();
    sample_inputs_lanes(kp, &dists[..n], copula, given, base, &mut xs[..n]);
    let xs = *xs;
    let o = model(pc, &xs.map(Lanes), n);
    for (w, x) in xs[..n].iter().enumerate() {
        *cols.column(w) = x.map(f32::to_bits);
    }
    for (w, v) in o.values.iter().enumerate() {
        *cols.column(n + w) = v.0.map(f32::to_bits);
    }
    *cols.column(n + N_OUTPUTS - 1) = o.flags.0;
}
