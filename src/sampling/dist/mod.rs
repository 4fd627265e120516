//! Input distributions: the validated host-side specification ([`Distribution`], f64), its
//! kernel form ([`Descriptor`], f32 constants precomputed once on the host) and the inverse-CDF
//! transform [`sample`] of one draw's tail mass, written in the exact op set.
//!
//! The WGSL twin of [`sample`], [`inv_norm_cdf`], [`normal_tail`] and [`sample_score`] is in
//! `shaders/dist.wgsl`. Every distribution consumes exactly one 32-bit word of its parameter's
//! slot, so adding a parameter never changes the draws of the others.

use super::special::normal_quantile as quantile_f64;
use crate::exact::consts::TWO_M65;
use crate::exact::{LaneMask, Lanes, Real, exp, horner, ln, mad, mul, rcp, select, sqrt};
use bytemuck::{Pod, Zeroable};

/// A distribution of one input, as written in a study (f64, validated).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Distribution {
    /// A constant.
    Fixed(f64),
    /// Uniform on [min, max].
    Uniform { min: f64, max: f64 },
    /// Normal(mean, sd).
    Normal { mean: f64, sd: f64 },
    /// exp(Normal(mu, sigma)): mu and sigma of ln X.
    LogNormal { mu: f64, sigma: f64 },
    /// Normal(mean, sd) restricted to [min, max] (either side may be infinite).
    TruncatedNormal {
        mean: f64,
        sd: f64,
        min: f64,
        max: f64,
    },
    /// Triangular on [min, max] with the given mode.
    Triangular { min: f64, mode: f64, max: f64 },
}

/// Kind codes shared with WGSL (`DIST_*` in the prelude).
pub const KIND_FIXED: u32 = 0;
pub const KIND_UNIFORM: u32 = 1;
pub const KIND_NORMAL: u32 = 2;
pub const KIND_LOGNORMAL: u32 = 3;
pub const KIND_TRUNCNORMAL: u32 = 4;
pub const KIND_TRIANGULAR: u32 = 5;
/// Not a distribution: the value is read from the kernel's table of given cases (batch
/// evaluation), at `given[index * n_inputs + slot]`.
pub const KIND_GIVEN: u32 = 6;
/// Not a distribution: a record of the copula's Cholesky factor, after the input descriptors
/// in the storage binding (`super::copula::Copula::records`).
pub const KIND_COPULA: u32 = 7;

/// The kernel form of a distribution: kind code and eight f32 constants (meaning per kind in
/// [`Distribution::descriptor`]). Layout matches `struct Dist` in WGSL (48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Descriptor {
    /// One of the `KIND_*` codes.
    pub kind: u32,
    /// Parameter slot: Philox dim block `slot / 4`, word `slot % 4`.
    pub slot: u32,
    /// 0 for an input drawn alone; `1 + j` for a correlated input, whose normal score is row
    /// `j` of the copula ([`super::copula`]).
    pub row: u32,
    /// Padding to 16 bytes.
    pub pad: u32,
    /// Precomputed f32 constants.
    pub p: [f32; 8],
}
const _: () = assert!(
    std::mem::size_of::<Descriptor>() == 48,
    "Descriptor must match WGSL"
);

/// `g(w)` for `w` in [0, 5), in powers of `w - 5/2`.
const NORM_CENTRAL: [f32; 11] = [
    2.1233134e0,
    3.4880203e-1,
    -5.9076226e-3,
    -1.7716539e-3,
    3.0866303e-4,
    -7.0140636e-6,
    -4.841439e-6,
    6.581996e-7,
    2.2605223e-8,
    -1.2358828e-8,
    6.60711e-10,
];
/// `g` for `s` in [sqrt(5), 17/4), in powers of `s - 13/4`.
const NORM_TAIL: [f32; 10] = [
    4.361273e0,
    1.4216509e0,
    7.6007666e-3,
    -5.306523e-3,
    3.4821506e-3,
    -2.3793445e-3,
    1.4662475e-3,
    -5.219501e-4,
    -1.0887353e-4,
    1.21784375e-4,
];
/// `g` for `s` in [17/4, 8.3], in powers of `s - 25/4`.
const NORM_FAR_TAIL: [f32; 9] = [
    8.644075e0,
    1.4274534e0,
    -7.038737e-4,
    -3.4716108e-5,
    2.2379501e-5,
    -5.364049e-6,
    1.1053959e-6,
    -2.7325544e-7,
    4.5213728e-8,
];
/// Branch bounds and expansion points (exact in binary).
const NORM_W_SPLIT: f32 = 5.0;
const NORM_W_MID: f32 = 2.5;
const NORM_S_SPLIT: f32 = 4.25;
const NORM_S_TAIL_MID: f32 = 3.25;
const NORM_S_FAR_MID: f32 = 6.25;
/// `P(s) = Q(x) e^(x^2/2) / t` of [`normal_tail`], `t = 4/(4 + x)`, `s = x/(4 + x)` in
/// [0, 19/27] (x in [0, 9.5]), in powers of `s - 3/8` (`tools/fit_polynomials.py`).
const NORM_Q: [f32; 11] = [
    0.233_653_02,
    -0.420_168_58,
    0.550_619_7,
    -0.500_665_37,
    0.262_927_9,
    -0.003_242_113,
    -0.093_022_17,
    0.028_303_998,
    0.036_055_166,
    -0.013_919_559,
    -0.016_515_337,
];
const NORM_Q_MID: f32 = 0.375;
/// Largest argument of [`normal_tail`]: Q(9.5) = 1.0e-21 is below the smallest tail mass 2^-65.
const NORM_Q_X_MAX: f32 = 9.5;
/// Probability clamp of the truncated normal, keeping `ln` finite.
pub const P_MIN: f32 = 1.0e-30;
/// Largest f32 below 1.
pub const P_MAX: f32 = 0.999_999_94;

/// The constants of this module for the WGSL prelude.
pub fn wgsl_constants() -> Vec<(String, f32)> {
    let mut v = Vec::new();
    for (name, arr) in [
        ("NORM_CENTRAL", &NORM_CENTRAL[..]),
        ("NORM_TAIL", &NORM_TAIL[..]),
        ("NORM_FAR_TAIL", &NORM_FAR_TAIL[..]),
        ("NORM_Q", &NORM_Q[..]),
    ] {
        for (i, c) in arr.iter().enumerate() {
            v.push((format!("{name}{i}"), *c));
        }
    }
    for (name, c) in [
        ("NORM_W_SPLIT", NORM_W_SPLIT),
        ("NORM_W_MID", NORM_W_MID),
        ("NORM_S_SPLIT", NORM_S_SPLIT),
        ("NORM_S_TAIL_MID", NORM_S_TAIL_MID),
        ("NORM_S_FAR_MID", NORM_S_FAR_MID),
        ("NORM_Q_MID", NORM_Q_MID),
        ("NORM_Q_X_MAX", NORM_Q_X_MAX),
    ] {
        v.push((name.into(), c));
    }
    v.push(("P_MIN".into(), P_MIN));
    v.push(("P_MAX".into(), P_MAX));
    v
}

/// Inverse standard normal CDF of p in (0, 1), in Giles' variable
/// `w = -ln(1 - x^2) = -ln(4 p' (1 - p'))`, `x = 1 - 2 p'`, `p' = min(p, 1 - p)`: `z = x g(w)`
/// with `g = sqrt(2) erfinv(x)/x` smooth in `w`, so one logarithm and one polynomial serve 99.7%
/// of the draws (`w < 5`), with no division. The tails use `s = sqrt(w)`: `s < 17/4` holds every
/// tail mass down to 3.6e-9, the far tail the rarer ones (the tail mass of a draw reaches
/// 2^-65) and truncated normals, down to `p' = 1e-30`.
///
/// The polynomials are this project's Chebyshev fits of an f64 `erfinv`
/// (`tools/fit_polynomials.py`), rounded to f32; evaluated by Horner's rule in f32, `g` is within
/// 1.5e-7 relative. Lanes evaluate a tail only when one of them needs it
/// ([`crate::select_lazy`]), as the WGSL twin's `if` does.
#[inline(always)]
pub fn inv_norm_cdf<R: Real>(p: R) -> R {
    let c = R::splat;
    let neg = p.lt(c(0.5));
    let pl = select(neg, p, c(1.0) - p);
    let w = -ln(mul(c(4.0) * pl, c(1.0) - pl));
    let x = c(1.0) - mul(c(2.0), pl);
    let g = crate::select_lazy!(
        w.lt(c(NORM_W_SPLIT)),
        horner(&NORM_CENTRAL, w - c(NORM_W_MID)),
        {
            let s = sqrt(w);
            crate::select_lazy!(
                s.lt(c(NORM_S_SPLIT)),
                horner(&NORM_TAIL, s - c(NORM_S_TAIL_MID)),
                horner(&NORM_FAR_TAIL, s - c(NORM_S_FAR_MID)),
            )
        },
    );
    let z = mul(x, g);
    select(neg, -z, z)
}

/// The standard normal quantile of the probability `t` below (`upper` false) or above (`upper`
/// true) it, `t` in (0, 1): the upper quantile is the negated lower one, so a small upper
/// probability keeps all its digits instead of being rounded as `1 - t`.
#[inline(always)]
pub fn normal_quantile<R: Real>(t: R, upper: R::Mask) -> R {
    let z = inv_norm_cdf(t);
    select(upper, -z, z)
}

/// The standard normal tail `Q(x) = Phi(-x)` of `x >= 0` as a tail mass, in [2^-65, 1/2] (the
/// range of `philox::tail_mass`): the inverse of [`normal_quantile`], which takes a correlated
/// input's mixed normal score back to the tail mass its marginal reads. `Q = e^(-x^2/2) t P(s)`
/// with `t = 4/(4 + x)` and `s = x/(4 + x)`, smooth on the whole half-line, and `e^(-x^2/2)` as
/// `e^(-xh^2/2) e^(-xl (x + xh)/2)`, `xh` the leading 12 bits of `x`: `xh^2` is exact, so the
/// exponent up to 45 carries no rounding into the tail. Within 4e-7 relative of the f64 tail
/// down to 2^-65 (`tests.rs`).
#[inline(always)]
pub fn normal_tail<R: Real>(x: R) -> R {
    let c = R::splat;
    let x = x.clamp(0.0, NORM_Q_X_MAX);
    let xh = x.map(|v| f32::from_bits(v.to_bits() & 0xFFFF_F000));
    let xl = x - xh;
    let r = rcp(c(4.0) + x);
    let p = horner(&NORM_Q, mul(x, r) - c(NORM_Q_MID));
    let e = mul(exp(c(-0.5) * mul(xh, xh)), exp(-mul(c(0.5) * xl, x + xh)));
    mul(e, mul(c(4.0) * r, p)).clamp(TWO_M65, 0.5)
}

/// The draw of a correlated input from its mixed normal score `z` (`kernels::common`): a normal
/// or lognormal marginal takes `z` itself, any other the tail mass `Q(|z|)` on the side
/// `z > 0` through [`sample`], so every marginal stays the study's. Identical op sequence in
/// WGSL (`dist_score`).
#[inline(always)]
pub fn sample_score<R: Real>(d: &Descriptor, z: R) -> R {
    let p = &d.p;
    let c = R::splat;
    match d.kind {
        KIND_NORMAL => mad(c(p[1]), z, c(p[0])),
        KIND_LOGNORMAL => exp(mad(c(p[1]), z, c(p[0]))),
        _ => sample(d, normal_tail(z.abs()), z.gt(c(0.0))),
    }
}

/// Transform the uniform `u = t` (`upper` false) or `u = 1 - t` (`upper` true), `t` in
/// (0, 1/2] the tail mass of `sampling::philox::tail_mass`, by descriptor `d`. Each transform
/// reads a tail from `t` directly, so both ends keep the resolution of `t`. Identical op
/// sequence in WGSL.
#[inline(always)]
pub fn sample<R: Real>(d: &Descriptor, t: R, upper: R::Mask) -> R {
    let p = &d.p;
    let c = R::splat;
    match d.kind {
        KIND_FIXED => c(p[0]),
        KIND_UNIFORM => select(upper, c(p[2]) - mul(t, c(p[1])), mad(t, c(p[1]), c(p[0]))),
        KIND_NORMAL => mad(c(p[1]), normal_quantile(t, upper), c(p[0])),
        KIND_LOGNORMAL => exp(mad(c(p[1]), normal_quantile(t, upper), c(p[0]))),
        KIND_TRUNCNORMAL => truncated_normal(p, t, upper),
        KIND_TRIANGULAR => triangular(p, t, upper),
        _ => c(f32::NAN),
    }
}

/// [`sample`] of `N` draws with one descriptor, evaluated as [`Lanes`]: tail masses `t` and
/// the upper-tail masks `upper` (all ones or zero).
#[inline(always)]
pub fn sample_lanes<const N: usize>(
    d: &Descriptor,
    t: &[f32; N],
    upper: &[u32; N],
    x: &mut [f32; N],
) {
    *x = sample(d, Lanes(*t), LaneMask(*upper)).0;
}

/// p = [mean, sd, cdf_lo, cdf_width, reflect (0/1), min, max, sf_hi]. The interval is
/// mirrored (`reflect`) so that its lower end is below the mean; then a draw is the quantile
/// of `cdf_lo + t cdf_width` (lower) or of the upper probability `sf_hi + t cdf_width`
/// (upper), both small numbers when the interval holds the mean. When it lies wholly below
/// (`sf_hi < 0` marks it), every probability in it is small and `u` is used directly.
#[inline(always)]
fn truncated_normal<R: Real>(p: &[f32; 8], t: R, upper: R::Mask) -> R {
    let c = R::splat;
    // Study constants: the same choice for every lane.
    let z = if p[7] >= 0.0 {
        let q = select(upper, mad(t, c(p[3]), c(p[7])), mad(t, c(p[3]), c(p[2])));
        normal_quantile(q.clamp(P_MIN, P_MAX), upper)
    } else {
        let u = select(upper, c(1.0) - t, t);
        inv_norm_cdf(mad(u, c(p[3]), c(p[2])).clamp(P_MIN, P_MAX))
    };
    let z = if p[4] != 0.0 { -z } else { z };
    mad(c(p[1]), z, c(p[0])).clamp(p[5], p[6])
}

/// p = [min, max, (max-min)(mode-min), (max-min)(max-mode), F(mode)]: `u` and `1 - u` from the
/// tail mass, so that each end is reached through a small number.
#[inline(always)]
fn triangular<R: Real>(p: &[f32; 8], t: R, upper: R::Mask) -> R {
    let c = R::splat;
    let u = select(upper, c(1.0) - t, t);
    let v = select(upper, t, c(1.0) - t);
    let left = u.lt(c(p[4]));
    let s = sqrt(mul(select(left, u, v), select(left, c(p[2]), c(p[3]))));
    select(left, c(p[0]) + s, c(p[1]) - s)
}

impl Distribution {
    /// Whether the value never varies.
    pub fn is_fixed(&self) -> bool {
        matches!(self, Distribution::Fixed(_))
    }

    /// Exact mean of the distribution (f64), for checks and reports.
    pub fn mean(&self) -> f64 {
        match *self {
            Distribution::Fixed(v) => v,
            Distribution::Uniform { min, max } => 0.5 * (min + max),
            Distribution::Normal { mean, .. } => mean,
            Distribution::LogNormal { mu, sigma } => (mu + 0.5 * sigma * sigma).exp(),
            Distribution::TruncatedNormal { mean, sd, min, max } => {
                let (a, b) = ((min - mean) / sd, (max - mean) / sd);
                let z = normal_cdf(b) - normal_cdf(a);
                mean + sd * (normal_pdf(a) - normal_pdf(b)) / z
            }
            Distribution::Triangular { min, mode, max } => (min + mode + max) / 3.0,
        }
    }

    /// Exact CDF (f64), used by the statistical tests of the sampler.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Distribution::Fixed(v) => f64::from(u8::from(x >= v)),
            Distribution::Uniform { min, max } => ((x - min) / (max - min)).clamp(0.0, 1.0),
            Distribution::Normal { mean, sd } => normal_cdf((x - mean) / sd),
            Distribution::LogNormal { mu, sigma } => {
                if x <= 0.0 {
                    0.0
                } else {
                    normal_cdf((x.ln() - mu) / sigma)
                }
            }
            Distribution::TruncatedNormal { mean, sd, min, max } => {
                if x < min {
                    return 0.0;
                }
                if x >= max {
                    return 1.0;
                }
                let fa = normal_cdf((min - mean) / sd);
                let fb = normal_cdf((max - mean) / sd);
                (normal_cdf((x - mean) / sd) - fa) / (fb - fa)
            }
            Distribution::Triangular { min, mode, max } => {
                if x <= min {
                    0.0
                } else if x >= max {
                    1.0
                } else if x <= mode {
                    (x - min).powi(2) / ((max - min) * (mode - min))
                } else {
                    1.0 - (max - x).powi(2) / ((max - min) * (max - mode))
                }
            }
        }
    }

    /// The value at standard normal score `y`, `F^-1(Phi(y))` (f64): the marginal half of the
    /// Nataf transform (`super::nataf`). Each side is reached through its own small tail mass
    /// `Q(|y|)`, so a score of 8 keeps its digits instead of rounding `Phi(8)` to 1.
    pub fn at_score(&self, y: f64) -> f64 {
        let (t, upper) = (normal_cdf(-y.abs()), y > 0.0);
        match *self {
            Distribution::Fixed(v) => v,
            Distribution::Uniform { min, max } if upper => max - t * (max - min),
            Distribution::Uniform { min, max } => min + t * (max - min),
            Distribution::Normal { mean, sd } => mean + sd * y,
            Distribution::LogNormal { mu, sigma } => (mu + sigma * y).exp(),
            Distribution::TruncatedNormal { mean, sd, min, max } => {
                let (a, b) = ((min - mean) / sd, (max - mean) / sd);
                let width = normal_cdf(b) - normal_cdf(a);
                let z = if upper {
                    -quantile_f64(normal_cdf(-b) + t * width)
                } else {
                    quantile_f64(normal_cdf(a) + t * width)
                };
                (mean + sd * z).clamp(min, max)
            }
            Distribution::Triangular { min, mode, max } => {
                let fm = (mode - min) / (max - min);
                let (u, v) = if upper { (1.0 - t, t) } else { (t, 1.0 - t) };
                if u < fm {
                    min + (u * (max - min) * (mode - min)).sqrt()
                } else {
                    max - (v * (max - min) * (max - mode)).sqrt()
                }
            }
        }
    }

    /// The standard normal score of the value `x`, `Phi^-1(F(x))` (f64): the inverse of
    /// [`Distribution::at_score`], through the smaller of `F(x)` and `1 - F(x)`. A fixed input
    /// has score 0.
    pub fn score_of(&self, x: f64) -> f64 {
        let from_tails = |lower: f64, upper: f64| {
            if lower < upper {
                quantile_f64(lower)
            } else {
                -quantile_f64(upper)
            }
        };
        match *self {
            Distribution::Fixed(_) => 0.0,
            Distribution::Uniform { min, max } => {
                from_tails((x - min) / (max - min), (max - x) / (max - min))
            }
            Distribution::Normal { mean, sd } => (x - mean) / sd,
            Distribution::LogNormal { mu, sigma } => (x.ln() - mu) / sigma,
            Distribution::TruncatedNormal { mean, sd, min, max } => {
                let (a, b, z) = ((min - mean) / sd, (max - mean) / sd, (x - mean) / sd);
                let width = normal_cdf(b) - normal_cdf(a);
                from_tails(
                    (normal_cdf(z) - normal_cdf(a)) / width,
                    (normal_cdf(-z) - normal_cdf(-b)) / width,
                )
            }
            Distribution::Triangular { min, mode, max } => {
                let left = if x <= mode {
                    (x - min).powi(2) / ((max - min) * (mode - min))
                } else {
                    1.0 - (max - x).powi(2) / ((max - min) * (max - mode))
                };
                let right = if x >= mode {
                    (max - x).powi(2) / ((max - min) * (max - mode))
                } else {
                    1.0 - left
                };
                from_tails(left, right)
            }
        }
    }

    /// The kernel descriptor for parameter `slot`: constants computed in f64, rounded once.
    pub fn descriptor(&self, slot: u32) -> Descriptor {
        let mut p = [0.0f64; 8];
        let kind = match *self {
            Distribution::Fixed(v) => {
                p[0] = v;
                KIND_FIXED
            }
            Distribution::Uniform { min, max } => {
                p[..3].copy_from_slice(&[min, max - min, max]);
                KIND_UNIFORM
            }
            Distribution::Normal { mean, sd } => {
                p[0] = mean;
                p[1] = sd;
                KIND_NORMAL
            }
            Distribution::LogNormal { mu, sigma } => {
                p[0] = mu;
                p[1] = sigma;
                KIND_LOGNORMAL
            }
            Distribution::TruncatedNormal { mean, sd, min, max } => {
                let (a, b) = ((min - mean) / sd, (max - mean) / sd);
                // Sample the side whose tail probabilities are small numbers, not near 1.
                let reflect = a > 0.0;
                let (lo, hi) = if reflect { (-b, -a) } else { (a, b) };
                let (flo, fhi) = (normal_cdf(lo), normal_cdf(hi));
                // Above the mean, the upper probability of `hi` without cancellation.
                let sf_hi = if hi > 0.0 { normal_cdf(-hi) } else { -1.0 };
                p.copy_from_slice(&[
                    mean,
                    sd,
                    flo,
                    fhi - flo,
                    f64::from(u8::from(reflect)),
                    min.max(-f64::from(f32::MAX)),
                    max.min(f64::from(f32::MAX)),
                    sf_hi,
                ]);
                KIND_TRUNCNORMAL
            }
            Distribution::Triangular { min, mode, max } => {
                p[..5].copy_from_slice(&[
                    min,
                    max,
                    (max - min) * (mode - min),
                    (max - min) * (max - mode),
                    (mode - min) / (max - min),
                ]);
                KIND_TRIANGULAR
            }
        };
        Descriptor {
            kind,
            slot,
            row: 0,
            pad: 0,
            p: p.map(|x| x as f32),
        }
    }
}

/// Standard normal density (f64).
pub fn normal_pdf(x: f64) -> f64 {
    (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal CDF (f64, to ~1e-15 relative in both tails).
pub fn normal_cdf(x: f64) -> f64 {
    if x.is_infinite() {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 * super::special::erfc(-x / std::f64::consts::SQRT_2)
}

#[cfg(test)]
mod tests;
