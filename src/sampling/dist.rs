//! Input distributions: the validated host-side specification ([`Distribution`], f64), its
//! kernel form ([`Descriptor`], f32 constants precomputed once on the host) and the inverse-CDF
//! transform [`sample`] of one uniform word, written in the exact op set.
//!
//! The WGSL twin of [`sample`] and [`inv_norm_cdf`] is in `shaders/prelude.wgsl`. Every
//! distribution consumes exactly one 32-bit word of its parameter's slot, so adding a parameter
//! never changes the draws of the others.

use crate::exact::{Lanes, Real, div, ln, mad, mul, select, sqrt};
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

/// The kernel form of a distribution: kind code and eight f32 constants (meaning per kind in
/// [`Distribution::descriptor`]). Layout matches `struct Dist` in WGSL (48 bytes).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct Descriptor {
    /// One of the `KIND_*` codes.
    pub kind: u32,
    /// Parameter slot: Philox dim block `slot / 4`, word `slot % 4`.
    pub slot: u32,
    /// Padding to 16 bytes.
    pub pad: [u32; 2],
    /// Precomputed f32 constants.
    pub p: [f32; 8],
}
const _: () = assert!(
    std::mem::size_of::<Descriptor>() == 48,
    "Descriptor must match WGSL"
);

/// Wichura's AS 241 PPND7 (single-precision) rational approximations of the inverse normal
/// CDF, about 1e-7 relative: central region |p - 1/2| <= 0.425 in r = 0.180625 - q^2 ...
const PPND7_A: [f32; 4] = [3.387_132_7, 50.434_27, 159.291_13, 59.109_375];
const PPND7_B: [f32; 3] = [17.895_17, 78.757_76, 67.187_56];
/// ... intermediate tail, r = sqrt(-ln p') - 1.6 for r <= 5 ...
const PPND7_C: [f32; 4] = [1.423_437_2, 2.756_815_4, 1.306_728_5, 0.170_238_21];
const PPND7_D: [f32; 2] = [0.737_001_6, 0.120_211_33];
/// ... and the far tail, r = sqrt(-ln p') - 5.
const PPND7_E: [f32; 4] = [6.657_905, 3.081_226_4, 0.428_480_54, 0.017_316_107];
const PPND7_F: [f32; 2] = [0.241_978_94, 0.012_258_203];
/// Central-region bound on |q| and its r offset.
const PPND7_SPLIT1: f32 = 0.425;
const PPND7_CONST1: f32 = 0.180_625;
/// Offset of the intermediate tail variable (1.6 is not exact in binary: emitted as hex).
const PPND7_SPLIT2: f32 = 1.6;
/// Probability clamp of the truncated normal, keeping `ln` finite.
pub const P_MIN: f32 = 1.0e-30;
/// Largest f32 below 1.
pub const P_MAX: f32 = 0.999_999_94;

/// The constants of this module for the WGSL prelude.
pub fn wgsl_constants() -> Vec<(String, f32)> {
    let mut v = Vec::new();
    for (name, arr) in [
        ("PPND7_A", &PPND7_A[..]),
        ("PPND7_B", &PPND7_B[..]),
        ("PPND7_C", &PPND7_C[..]),
        ("PPND7_D", &PPND7_D[..]),
        ("PPND7_E", &PPND7_E[..]),
        ("PPND7_F", &PPND7_F[..]),
    ] {
        for (i, c) in arr.iter().enumerate() {
            v.push((format!("{name}{i}"), *c));
        }
    }
    v.push(("PPND7_SPLIT1".into(), PPND7_SPLIT1));
    v.push(("PPND7_CONST1".into(), PPND7_CONST1));
    v.push(("PPND7_SPLIT2".into(), PPND7_SPLIT2));
    v.push(("P_MIN".into(), P_MIN));
    v.push(("P_MAX".into(), P_MAX));
    v
}

/// Inverse standard normal CDF of p in (0, 1), branch-free: the numerators and denominators of
/// all three of Wichura's branches are evaluated, one pair is selected and divided once, exactly
/// as the WGSL twin does.
#[inline(always)]
pub fn inv_norm_cdf<R: Real>(p: R) -> R {
    let c = R::splat;
    let one = c(1.0);
    let q = p - c(0.5);
    let rc = c(PPND7_CONST1) - mul(q, q);
    let central = q.abs().le(c(PPND7_SPLIT1));
    let neg = q.lt(c(0.0));
    let pl = select(neg, p, one - p);
    let r = sqrt(-ln(pl));
    let near = r.le(c(5.0));
    let r1 = r - c(PPND7_SPLIT2);
    let r2 = r - c(5.0);
    let num = select(
        central,
        mul(q, horner(&PPND7_A, rc)),
        select(near, horner(&PPND7_C, r1), horner(&PPND7_E, r2)),
    );
    let den = select(
        central,
        mad(horner(&PPND7_B, rc), rc, one),
        select(
            near,
            mad(horner(&PPND7_D, r1), r1, one),
            mad(horner(&PPND7_F, r2), r2, one),
        ),
    );
    let v = div(num, den);
    select(central | !neg, v, -v)
}

/// Horner's rule for the coefficients `k` (lowest first). Constants are splatted where used: a
/// lane array of each would cost stores.
#[inline(always)]
fn horner<R: Real>(k: &[f32], x: R) -> R {
    let mut p = R::splat(k[k.len() - 1]);
    for &ki in k[..k.len() - 1].iter().rev() {
        p = mad(p, x, R::splat(ki));
    }
    p
}

/// Transform uniform `u` in (0, 1) by descriptor `d`. Identical op sequence in WGSL.
#[inline(always)]
pub fn sample<R: Real>(d: &Descriptor, u: R) -> R {
    let p = &d.p;
    let c = R::splat;
    match d.kind {
        KIND_FIXED => c(p[0]),
        KIND_UNIFORM => mad(u, c(p[1]), c(p[0])),
        KIND_NORMAL => mad(c(p[1]), inv_norm_cdf(u), c(p[0])),
        KIND_LOGNORMAL => crate::exact::exp(mad(c(p[1]), inv_norm_cdf(u), c(p[0]))),
        KIND_TRUNCNORMAL => truncated_normal(p, u),
        KIND_TRIANGULAR => triangular(p, u),
        _ => c(f32::NAN),
    }
}

/// [`sample`] of `N` uniforms with one descriptor, evaluated as [`Lanes`].
#[inline(always)]
pub fn sample_lanes<const N: usize>(d: &Descriptor, u: &[f32; N], x: &mut [f32; N]) {
    *x = sample(d, Lanes(*u)).0;
}

/// p = [mean, sd, cdf_lo, cdf_width, reflect (0/1), min, max]; `reflect` samples the mirrored
/// interval so that upper-tail truncation keeps full f32 resolution.
#[inline(always)]
fn truncated_normal<R: Real>(p: &[f32; 8], u: R) -> R {
    let c = R::splat;
    let q = mad(u, c(p[3]), c(p[2])).clamp(P_MIN, P_MAX);
    let z = inv_norm_cdf(q);
    // A study constant: the same choice for every lane.
    let z = if p[4] != 0.0 { -z } else { z };
    mad(c(p[1]), z, c(p[0])).clamp(p[5], p[6])
}

/// p = [min, max, (max-min)(mode-min), (max-min)(max-mode), F(mode)].
#[inline(always)]
fn triangular<R: Real>(p: &[f32; 8], u: R) -> R {
    let c = R::splat;
    let left = u.lt(c(p[4]));
    let s = sqrt(mul(
        select(left, u, c(1.0) - u),
        select(left, c(p[2]), c(p[3])),
    ));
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

    /// The kernel descriptor for parameter `slot`: constants computed in f64, rounded once.
    pub fn descriptor(&self, slot: u32) -> Descriptor {
        let mut p = [0.0f64; 8];
        let kind = match *self {
            Distribution::Fixed(v) => {
                p[0] = v;
                KIND_FIXED
            }
            Distribution::Uniform { min, max } => {
                p[0] = min;
                p[1] = max - min;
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
                p[..7].copy_from_slice(&[
                    mean,
                    sd,
                    flo,
                    fhi - flo,
                    f64::from(u8::from(reflect)),
                    min.max(-f64::from(f32::MAX)),
                    max.min(f64::from(f32::MAX)),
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
            pad: [0; 2],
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
    0.5 * crate::stats::proportion::erfc(-x / std::f64::consts::SQRT_2)
}

#[cfg(test)]
#[path = "dist_tests.rs"]
mod tests;
