//! The deterministic f32 op set shared by the Rust kernels and their WGSL twins.
//!
//! Every kernel result must be bit-identical on the CPU and on any GPU that passes the
//! self-test (ARCHITECTURE.md, determinism contract). Hardware division, square root and
//! transcendentals differ between drivers, and GPU compilers fuse `a*b+c`, so kernels use only
//! `+ - *`, comparisons, `floor`, `abs`, selects and bit casts, and build everything else here:
//! division and square root by Newton refinement from bit-trick seeds, `exp`, `ln`, `sin`/`cos`
//! and `atan2` by range reduction and fixed polynomials.
//!
//! The WGSL twin is `shaders/exact.wgsl`. Its `mul` passes each product through a contraction
//! barrier (an XOR with a runtime zero) so that no driver can fuse it into an FMA; Rust never
//! fuses, so here `mul(a, b)` is plain `a * b`. Both sides evaluate each function with the same
//! operations in the same order. The constants live once, in [`CONSTANTS`], and are emitted into
//! the WGSL prelude as exact hex-float literals by [`wgsl_constants`].

pub mod consts;
pub mod real;

use consts::*;
pub use consts::{CONSTANTS, U32_CONSTANTS, hex_f32, wgsl_constants};
pub use real::{LaneMask, Lanes, Mask, Real};

/// Product whose result may feed an addition (the WGSL twin adds the contraction barrier).
#[inline(always)]
pub fn mul<R: Real>(a: R, b: R) -> R {
    a * b
}

/// `a * b + c` with the product rounded first (never fused).
#[inline(always)]
pub fn mad<R: Real>(a: R, b: R, c: R) -> R {
    mul(a, b) + c
}

/// Horner's rule for the coefficients `k` (lowest first), from the top: `mad(p, x, k[i])` down
/// to `k[0]`, the order of the WGSL twins' unrolled chains. Constants are splatted where used:
/// a lane array of each would cost stores.
#[inline(always)]
pub fn horner<R: Real>(k: &[f32], x: R) -> R {
    let mut p = R::splat(k[k.len() - 1]);
    for &ki in k[..k.len() - 1].iter().rev() {
        p = mad(p, x, R::splat(ki));
    }
    p
}

/// Branch-free select, the twin of WGSL `select(f, t, cond)`.
#[inline(always)]
pub fn select<R: Real>(cond: R::Mask, t: R, f: R) -> R {
    R::select(cond, t, f)
}

/// `select(cond, t, f)` that evaluates only the sides some lane takes: lanes skip a branch that
/// none of them selects, and a scalar evaluates one side, as an `if` in the WGSL twin does.
/// Each lane's result has the same bits either way. A macro, not a function of two closures:
/// a closure is compiled as a function of its own, outside the vector-width code of the lane
/// kernels ([`crate::lanes::simd`]).
#[macro_export]
macro_rules! select_lazy {
    ($cond:expr, $t:expr, $f:expr $(,)?) => {{
        let cond = $cond;
        let t = if $crate::exact::Mask::all(!cond) {
            None
        } else {
            Some($t)
        };
        let f = if $crate::exact::Mask::all(cond) {
            None
        } else {
            Some($f)
        };
        match (t, f) {
            (Some(t), Some(f)) => $crate::exact::select(cond, t, f),
            (Some(v), None) | (None, Some(v)) => v,
            (None, None) => unreachable!("invariant: no mask is both all true and all false"),
        }
    }};
}

/// Reciprocal: magic-constant seed, three Newton steps (about 1 ulp). `rcp(0)` is NaN:
/// callers that can meet a zero divisor select their own defined result.
#[inline(always)]
pub fn rcp<R: Real>(b: R) -> R {
    let one = R::splat(1.0);
    let ab = b.abs();
    let mut y = ab.map(|v| f32::from_bits(0x7EF3_11C3u32.wrapping_sub(v.to_bits())));
    let mut e = mad(-ab, y, one);
    y = mad(y, e, y);
    e = mad(-ab, y, one);
    y = mad(y, e, y);
    e = mad(-ab, y, one);
    y = mad(y, e, y);
    select(b.lt(R::splat(0.0)), -y, y)
}

/// Division `a / b` (within 1.25 ulp of the correctly rounded quotient for normal operands).
#[inline(always)]
pub fn div<R: Real>(a: R, b: R) -> R {
    let y = rcp(b);
    let q = mul(a, y);
    let r = mad(-b, q, a);
    mad(r, y, q)
}

/// Square root for x >= 0 (0.75 ulp); `sqrt(0) = 0`, negative input gives NaN.
#[inline(always)]
pub fn sqrt<R: Real>(x: R) -> R {
    let mut y = x.map(|v| f32::from_bits(0x5F37_59DFu32.wrapping_sub(v.to_bits() >> 1)));
    let hx = R::splat(0.5) * x;
    for _ in 0..3 {
        let t = mul(hx, y);
        let e = mad(-t, y, R::splat(1.5));
        y = mul(y, e);
    }
    let s = mul(x, y);
    let h = R::splat(0.5) * y;
    let r = mad(-s, s, x);
    let root = mad(r, h, s);
    let zero = R::splat(0.0);
    let inf = R::splat(f32::INFINITY);
    let root = select(x.eq(zero), zero, root);
    let root = select(x.eq(inf), inf, root);
    select(x.lt(zero), R::splat(f32::NAN), root)
}

/// `2^k` for an integral `k` in [-126, 127], built from the exponent bits. The biased exponent
/// `k + 127` is read off the mantissa of `k + 127 + 2^23` (exact), not by a float-to-int cast,
/// whose saturation would keep the CPU lanes from vectorizing.
#[inline(always)]
fn pow2i(k: f32) -> f32 {
    let biased = (k + 127.0) + 8_388_608.0;
    f32::from_bits((biased.to_bits() - 0x4B00_0000) << 23)
}

/// Natural exponential: `x = k ln2 + r` (two-part ln2), degree-7 polynomial in r, scale by 2^k
/// in two halves. Results below the normal range are flushed to 0 on purpose, so no driver's
/// subnormal handling can make the twins differ.
#[inline(always)]
pub fn exp<R: Real>(x: R) -> R {
    let c = R::splat;
    let xc = x.clamp(EXP_X_MIN, EXP_X_MAX);
    let k = mad(xc, c(LOG2_E), c(0.5)).floor();
    let r = mad(-k, c(LN2_HI), xc);
    let r = mad(-k, c(LN2_LO), r);
    let mut p = c(EXP_P7);
    p = mad(p, r, c(EXP_P6));
    p = mad(p, r, c(EXP_P5));
    p = mad(p, r, c(EXP_P4));
    p = mad(p, r, c(EXP_P3));
    p = mad(p, r, c(0.5));
    p = mad(p, r, c(1.0));
    p = mad(p, r, c(1.0));
    let k1 = (c(0.5) * k).floor();
    let k2 = k - k1;
    let y = mul(mul(p, k1.map(pow2i)), k2.map(pow2i));
    let y = select(x.lt(c(EXP_X_MIN)), c(0.0), y);
    let y = select(x.gt(c(EXP_X_MAX)), c(f32::INFINITY), y);
    select(x.is_nan(), c(f32::NAN), y)
}

/// The mantissa of a normal `x` folded into [sqrt(1/2), sqrt(2)), for [`ln`].
#[inline(always)]
fn ln_mantissa(x: f32) -> f32 {
    let m_bits = (x.to_bits() & 0x007F_FFFF) | 0x3F80_0000;
    f32::from_bits(select_u32(
        m_bits > SQRT2_BITS,
        m_bits - 0x0080_0000,
        m_bits,
    ))
}

/// The exponent that goes with [`ln_mantissa`].
#[inline(always)]
fn ln_exponent(x: f32) -> f32 {
    let bits = x.to_bits();
    let m_bits = (bits & 0x007F_FFFF) | 0x3F80_0000;
    let e = ((bits >> 23) as i32 - 127) as f32;
    e + select(m_bits > SQRT2_BITS, 1.0, 0.0)
}

/// Natural logarithm: `x = 2^e m`, m folded into [sqrt(1/2), sqrt(2)), `f = m - 1` (exact),
/// `ln m = f + f^2 Q(f)` with the polynomial `Q` of [`consts::LN_Q`] (no division).
/// ln(0) = -inf, ln(x<0) = NaN, ln(inf) = inf.
#[inline(always)]
pub fn ln<R: Real>(x: R) -> R {
    let c = R::splat;
    // Subnormals are scaled into the normal range first (exact).
    let tiny = x.lt(c(f32::MIN_POSITIVE));
    let xs = select(tiny, mul(x, c(TWO_P24)), x);
    let m = xs.map(ln_mantissa);
    let e = xs.map(ln_exponent) - select(tiny, c(24.0), c(0.0));
    let f = m - c(1.0);
    let lnm = mad(mul(f, f), horner(&LN_Q, f), f);
    let y = mad(e, c(LN2_HI), mad(e, c(LN2_LO), lnm));
    let y = select(x.eq(c(0.0)), c(f32::NEG_INFINITY), y);
    let y = select(x.eq(c(f32::INFINITY)), c(f32::INFINITY), y);
    select(x.lt(c(0.0)) | x.is_nan(), c(f32::NAN), y)
}

/// Neither infinite nor NaN, on the exponent bits (twin: `finite` in the prelude).
#[inline(always)]
pub fn finite<R: Real>(x: R) -> R::Mask {
    x.test_bits(|b| b & 0x7F80_0000 != 0x7F80_0000)
}

/// Zero or an f32 normal number (neither subnormal, infinite nor NaN): what the kernels
/// accept as an input or group, on the bits (twin: `normal_or_zero` in the prelude).
#[inline(always)]
pub fn normal_or_zero<R: Real>(x: R) -> R::Mask {
    x.test_bits(|b| {
        let e = b & 0x7F80_0000;
        e != 0x7F80_0000 && (e != 0 || b & 0x7FFF_FFFF == 0)
    })
}

/// NaN as the one bit pattern `0x7fc00000` (drivers disagree on NaN signs and payloads);
/// anything else unchanged. Twin of `canonical` in the prelude.
#[inline(always)]
pub fn canonical<R: Real>(x: R) -> R {
    select(x.is_nan(), R::splat(f32::NAN), x)
}

/// `1 << shift` if `cond`, else 0: a flag bit (twin of the shaders' `bit`).
#[inline(always)]
pub fn bit(cond: bool, shift: u32) -> u32 {
    if cond { 1u32 << shift } else { 0 }
}

/// u32 select (twin of WGSL `select` on u32).
#[inline(always)]
pub fn select_u32(cond: bool, t: u32, f: u32) -> u32 {
    if cond { t } else { f }
}

/// `i32(k) & 3` for an integral `k`, in floats: `k - 4 floor(k/4)` (exact), and 3 from 2^31 up,
/// where the integer conversion saturates.
#[inline(always)]
fn quadrant<R: Real>(k: R) -> R {
    let q = k - R::splat(4.0) * (R::splat(0.25) * k).floor();
    select(k.ge(R::splat(I32_LIMIT)), R::splat(3.0), q)
}

/// `(sin x, cos x)`: `x = k pi/2 + r` with a three-part pi/2, Taylor polynomials on
/// |r| <= pi/4, quadrant from k. Accurate to ~1.5e-7 absolute for |x| up to ~1e4.
///
/// The quadrant is the WGSL twin's `i32(k) & 3` in floats ([`quadrant`]), so that it vectorizes
/// on lanes. Only a non-finite x, whose sine and cosine are NaN either way, takes another branch
/// than the integer form.
#[inline(always)]
pub fn sincos<R: Real>(x: R) -> (R, R) {
    let c = R::splat;
    let k = mad(x, c(TWO_OVER_PI), c(0.5)).floor();
    let r = mad(-k, c(PIO2_1), x);
    let r = mad(-k, c(PIO2_2), r);
    let r = mad(-k, c(PIO2_3), r);
    let r2 = mul(r, r);
    let mut sp = c(SIN_P9);
    sp = mad(sp, r2, c(SIN_P7));
    sp = mad(sp, r2, c(SIN_P5));
    sp = mad(sp, r2, c(SIN_P3));
    let s = mad(mul(sp, r2), r, r);
    let mut cp = c(COS_P10);
    cp = mad(cp, r2, c(COS_P8));
    cp = mad(cp, r2, c(COS_P6));
    cp = mad(cp, r2, c(COS_P4));
    cp = mad(cp, r2, c(-0.5));
    let co = mad(cp, r2, c(1.0));
    let q = quadrant(k);
    let (q0, q1, q2) = (q.eq(c(0.0)), q.eq(c(1.0)), q.eq(c(2.0)));
    let sin = select(q0, s, select(q1, co, select(q2, -s, -co)));
    let cos = select(q0, co, select(q1, -s, select(q2, -co, s)));
    (sin, cos)
}

/// Four-quadrant arctangent: fold to [0, 1] by |y|/|x| or |x|/|y|, shift by pi/4 above
/// tan(pi/8), minimax odd polynomial (Cephes atanf coefficients), unfold. atan2(0, 0) = 0.
#[inline(always)]
pub fn atan2<R: Real>(y: R, x: R) -> R {
    let c = R::splat;
    let ax = x.abs();
    let ay = y.abs();
    let swap = ay.gt(ax);
    let num = select(swap, ax, ay);
    let den = select(swap, ay, ax);
    let t = div(num, select(den.eq(c(0.0)), c(1.0), den));
    // atan(t) = pi/4 + atan((t-1)/(t+1)) for t > tan(pi/8).
    let shift = t.gt(c(TAN_PI_8));
    let tr = select(shift, div(t - c(1.0), t + c(1.0)), t);
    let t2 = mul(tr, tr);
    let mut p = c(ATAN_P9);
    p = mad(p, t2, c(ATAN_P7));
    p = mad(p, t2, c(ATAN_P5));
    p = mad(p, t2, c(ATAN_P3));
    let a = mad(mul(p, t2), tr, tr);
    let a = select(shift, a + c(FRAC_PI_4), a);
    let a = select(swap, c(FRAC_PI_2) - a, a);
    let a = select(x.lt(c(0.0)), c(PI) - a, a);
    select(y.lt(c(0.0)), -a, a)
}

#[cfg(test)]
mod tests;
