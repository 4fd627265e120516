//! Special functions in plain `f64`: the normal CDF's `erfc`, the normal
//! quantile, and the regularized incomplete beta function with its inverse
//! (the Beta quantile), each accurate to about `1e-14` relative.
//!
//! They sit in `sampling` because the distributions' CDFs and quantiles use
//! them, and the proportion intervals of `stats` (above) are Beta and normal
//! quantiles. `+ - * /` and `sqrt` are correctly rounded, so identical on
//! every platform; `exp`, `ln`, `ln_1p` and `powf` are the platform libm's,
//! which may differ in the last bits, so the interval bounds in summary.json
//! and the truncated normal's descriptor constants (rounded once to `f32`) are
//! identical only between platforms whose libm agrees.
//!
//! Hand-written rather than `statrs`: its `inv_beta_reg` (0.18) is off by up
//! to `1.6e-3` relative at the Clopper-Pearson arguments of `n = 1e6` (ours
//! agree with scipy to `1e-11`), and differs in the last bits at every
//! interval of the shipped studies.

use std::f64::consts::{FRAC_2_SQRT_PI, PI, SQRT_2};

/// Complementary error function `erfc(x) = 1 - erf(x)`, to a few `1e-15`
/// relative for all `x`, including the far tail where `1 - erf` would be 0.
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        f64::NAN
    } else if x < 0.0 {
        2.0 - erfc(-x)
    } else if x > ERFC_UNDERFLOW {
        0.0
    } else if x < ERFC_SERIES_MAX {
        1.0 - erf_series(x)
    } else {
        erfc_continued_fraction(x)
    }
}

/// Below this `erfc` is `1 - erf` (erfc > 0.08 there, so at most about
/// 3.5 bits are lost); above it, the continued fraction converges fast.
const ERFC_SERIES_MAX: f64 = 1.25;

/// Above this `erfc` is below the smallest subnormal `f64`.
const ERFC_UNDERFLOW: f64 = 27.3;

/// Guards the Lentz continued fraction of `erfc` against division by zero.
const TINY: f64 = 1e-300;

/// `erf(x)` for `0 <= x < ERFC_SERIES_MAX` from the series
/// `2/sqrt(pi) exp(-x^2) sum 2^n x^(2n+1) / (1*3*...*(2n+1))`,
/// whose terms are all positive (no cancellation).
fn erf_series(x: f64) -> f64 {
    let x2 = x * x;
    let mut term = x;
    let mut sum = x;
    let mut odd = 1.0;
    for _ in 0..100 {
        odd += 2.0;
        term *= 2.0 * x2 / odd;
        sum += term;
        if term <= sum * f64::EPSILON {
            break;
        }
    }
    FRAC_2_SQRT_PI * exp_neg_square(x) * sum
}

/// `erfc(x)` for `x >= ERFC_SERIES_MAX`, as the upper incomplete gamma
/// function `Q(1/2, x^2)`, by its continued fraction (modified Lentz).
fn erfc_continued_fraction(x: f64) -> f64 {
    const A: f64 = 0.5;
    let z = x * x;
    let mut b = z + 1.0 - A;
    let mut c = 1.0 / TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..1000 {
        let i = f64::from(i);
        let an = -i * (i - A);
        b += 2.0;
        d = an * d + b;
        if d.abs() < TINY {
            d = TINY;
        }
        c = b + an / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() <= f64::EPSILON {
            break;
        }
    }
    // Q(1/2, z) = exp(-z) z^(1/2) h / Gamma(1/2), and Gamma(1/2) = sqrt(pi).
    exp_neg_square(x) * (x * h * (0.5 * FRAC_2_SQRT_PI))
}

/// `exp(-x^2)` without the rounding error of forming `x^2`: `x` is split as
/// `hi + lo` with `hi` short enough that `hi^2` is exact.
fn exp_neg_square(x: f64) -> f64 {
    let hi = (x * 4096.0).trunc() / 4096.0;
    let lo = x - hi;
    (-hi * hi).exp() * (-lo * (x + hi)).exp()
}

/// Inverse standard normal CDF: the `z` with `Phi(z) = p`.
///
/// Acklam's rational approximation (relative error about `1e-9`) refined by
/// one Halley step on [`erfc`], which brings it to a few `1e-15`. Computed
/// on the lower half only and mirrored (`1 - p` is exact for `p >= 0.5`), so
/// `normal_quantile(p) == -normal_quantile(1 - p)` exactly for `p >= 0.5`.
/// Gives `-inf` at 0, `+inf` at 1 and NaN outside `[0, 1]`.
pub fn normal_quantile(p: f64) -> f64 {
    if !(0.0..=1.0).contains(&p) {
        f64::NAN
    } else if p > 0.5 {
        -normal_quantile_lower(1.0 - p)
    } else {
        normal_quantile_lower(p)
    }
}

/// [`normal_quantile`] for `0 <= p <= 0.5`.
fn normal_quantile_lower(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const P_LOW: f64 = 0.02425;
    if p == 0.0 {
        return f64::NEG_INFINITY;
    }
    let x = if p < P_LOW {
        let q = (-2.0 * p.ln()).sqrt();
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    };
    // One Halley step: e = Phi(x) - p, u = e / phi(x). x <= 0 here, so
    // Phi(x) = erfc(-x / sqrt 2) / 2 is evaluated in its accurate tail.
    let density = exp_neg_square(x / SQRT_2) / (2.0 * PI).sqrt();
    if density > 0.0 {
        let e = 0.5 * erfc(-x / SQRT_2) - p;
        let u = e / density;
        let refined = x - u / (1.0 + 0.5 * x * u);
        if refined.is_finite() {
            return refined;
        }
    }
    x
}

/// `ln(2 pi)`.
const LN_2PI: f64 = 1.837_877_066_409_345_5;

/// From this argument on, the Stirling series below is accurate to `1e-16`.
const STIRLING_MIN: f64 = 10.0;

/// Stirling correction `ln Gamma(x) - [(x - 1/2) ln x - x + ln(2 pi)/2]`,
/// for `x >= STIRLING_MIN`. Kept separate because differences of these
/// small terms are what make `ln B(a, b)` accurate for large `a`, `b`.
fn stirling_delta(x: f64) -> f64 {
    let r = 1.0 / x;
    let r2 = r * r;
    r * (1.0 / 12.0
        + r2 * (-1.0 / 360.0
            + r2 * (1.0 / 1260.0
                + r2 * (-1.0 / 1680.0
                    + r2 * (1.0 / 1188.0
                        + r2 * (-691.0 / 360_360.0
                            + r2 * (1.0 / 156.0 + r2 * (-3617.0 / 122_400.0))))))))
}

/// `ln Gamma(x)` for `x > 0`: Stirling series, shifted up to
/// `STIRLING_MIN` by the recurrence for small `x`.
fn ln_gamma(x: f64) -> f64 {
    let mut y = x;
    let mut product = 1.0;
    while y < STIRLING_MIN {
        product *= y;
        y += 1.0;
    }
    (y - 0.5) * y.ln() - y + 0.5 * LN_2PI + stirling_delta(y) - product.ln()
}

/// `ln(x^a y^b / B(a, b))` where `y = 1 - x` is passed alongside `x` so
/// that whichever of the two is small is used as given.
///
/// When `a` or `b` is large, `ln B(a, b)` is a small difference of huge
/// `ln Gamma` values; the branches below cancel the large parts
/// analytically (Stirling form), so the result stays accurate to about
/// `1e-14` absolute even for `a + b` around `1e9`.
fn ln_power_term(a: f64, b: f64, x: f64, y: f64) -> f64 {
    let lx = if x <= 0.5 { x.ln() } else { (-y).ln_1p() };
    let ly = if y <= 0.5 { y.ln() } else { (-x).ln_1p() };
    if a >= STIRLING_MIN && b >= STIRLING_MIN {
        // x^a y^b / B = exp(a ln(x/x0) + b ln(y/y0)) sqrt(ab / (2 pi s))
        //               * exp(delta(s) - delta(a) - delta(b)),
        // with x0 = a/s, y0 = b/s, and x/x0 - 1 = (xb - ya)/a.
        let s = a + b;
        let d = x * b - y * a;
        let tx = if (d / a).abs() < 0.5 {
            (d / a).ln_1p()
        } else {
            lx - (a / s).ln()
        };
        let ty = if (d / b).abs() < 0.5 {
            (-d / b).ln_1p()
        } else {
            ly - (b / s).ln()
        };
        a * tx + b * ty + 0.5 * ((a / s).ln() + b.ln() - LN_2PI) + stirling_delta(s)
            - stirling_delta(a)
            - stirling_delta(b)
    } else if b >= STIRLING_MIN {
        ln_power_term_one_large(a, b, lx, ly)
    } else if a >= STIRLING_MIN {
        ln_power_term_one_large(b, a, ly, lx)
    } else {
        a * lx + b * ly + ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b)
    }
}

/// [`ln_power_term`] for small `a` and large `b` (given `ln x`, `ln y`):
/// `ln Gamma(a + b) - ln Gamma(b)` is taken from the Stirling form, where
/// it reduces to `(b - 1/2) ln(1 + a/b) + a ln(a + b) - a` plus corrections.
fn ln_power_term_one_large(a: f64, b: f64, lx: f64, ly: f64) -> f64 {
    let s = a + b;
    a * (lx + s.ln()) + b * ly + (b - 0.5) * (a / b).ln_1p() - a - ln_gamma(a) + stirling_delta(s)
        - stirling_delta(b)
}

/// Continued fraction for `I_x(a, b) / (x^a y^b / B(a, b))`, in the form of
/// `BFRAC` from DiDonato and Morris (ACM TOMS 708), evaluated by forward
/// recurrence with rescaling. It is given `lambda = a - (a + b) x >= 0`,
/// computed by the caller without cancellation, so that unlike the
/// Numerical Recipes form it stays accurate when `a` is huge, `b` small and
/// `x` close to 1 (small failure counts out of many trials). It converges in
/// about `sqrt(max(a, b))` terms, and terminates early for integer `b`.
fn beta_continued_fraction(a: f64, b: f64, x: f64, y: f64, lambda: f64) -> f64 {
    const MAX_TERMS: u32 = 1_000_000;
    let c = lambda + 1.0;
    let c0 = b / a;
    let c1 = 1.0 / a + 1.0;
    let yp1 = y + 1.0;
    let mut p = 1.0;
    let mut s = a + 1.0;
    let (mut an, mut bn) = (0.0, 1.0);
    let (mut anp1, mut bnp1) = (1.0, c / c1);
    let mut r = c1 / c;
    for n in 1..=MAX_TERMS {
        let n = f64::from(n);
        let t = n / a;
        let w = n * (b - n) * x;
        let e = a / s;
        let alpha = p * (p + c0) * e * e * (w * x);
        let e = (t + 1.0) / (c1 + t + t);
        let beta = n + w / s + e * (c + n * yp1);
        p = t + 1.0;
        s += 2.0;
        let next_a = alpha * an + beta * anp1;
        an = anp1;
        anp1 = next_a;
        let next_b = alpha * bn + beta * bnp1;
        bn = bnp1;
        bnp1 = next_b;
        let r0 = r;
        r = anp1 / bnp1;
        if (r - r0).abs() <= f64::EPSILON * r {
            break;
        }
        an /= bnp1;
        bn /= bnp1;
        anp1 = r;
        bnp1 = 1.0;
    }
    r
}

/// `(I_x(a, b), 1 - I_x(a, b), x^a (1-x)^b / B(a, b))` for `0 < x < 1`.
///
/// The continued fraction always evaluates the tail on the near side of
/// the mean `a / (a + b)`, which is then accurate to about `1e-15`
/// relative; the other value is its complement (about `1e-16` absolute).
/// The third value gives the density for Newton steps.
fn inc_beta_parts(a: f64, b: f64, x: f64) -> (f64, f64, f64) {
    let y = 1.0 - x;
    let power = ln_power_term(a, b, x, y).exp();
    // a - (a + b) x, in whichever of its two forms does not cancel.
    let lambda = if a > b {
        (a + b) * y - b
    } else {
        a - (a + b) * x
    };
    if lambda >= 0.0 {
        let p = power * beta_continued_fraction(a, b, x, y, lambda);
        (p, 1.0 - p, power)
    } else {
        let q = power * beta_continued_fraction(b, a, y, x, -lambda);
        (1.0 - q, q, power)
    }
}

/// Regularized incomplete beta function `I_x(a, b)`, the CDF of the
/// Beta(a, b) distribution, and hence the binomial tail:
/// `P(X >= k) = I_p(k, n - k + 1)` for `X ~ Binomial(n, p)`.
///
/// Returns 0 for `x <= 0`, 1 for `x >= 1`, NaN unless `a` and `b` are
/// positive and finite.
pub fn reg_inc_beta(a: f64, b: f64, x: f64) -> f64 {
    if !valid_shape(a, b) || x.is_nan() {
        f64::NAN
    } else if x <= 0.0 {
        0.0
    } else if x >= 1.0 {
        1.0
    } else {
        inc_beta_parts(a, b, x).0
    }
}

/// Whether `a` and `b` are usable Beta shape parameters.
fn valid_shape(a: f64, b: f64) -> bool {
    a > 0.0 && b > 0.0 && a.is_finite() && b.is_finite()
}

/// Relative step size at which the Newton iteration of
/// [`inv_reg_inc_beta`] stops (quadratic convergence: the accepted point is
/// then accurate to the rounding noise of `I_x`).
const INVERSE_TOLERANCE: f64 = 1e-14;

/// Inverse of [`reg_inc_beta`] in `x`: the `p`-quantile of Beta(a, b).
///
/// Newton's method from the Numerical Recipes starting guess, kept inside a
/// shrinking bracket: a step that would leave the bracket (or meets a zero
/// or infinite density) is replaced by the Newton step from the best point
/// so far, or else by a bisection, geometric when the bracket spans orders
/// of magnitude. For `p > 0.5` the equation is
/// solved on the upper tail `1 - I_x = 1 - p` (exact), which keeps tiny
/// upper-tail probabilities accurate. For shapes `a, b >= 1` (all that the
/// binomial bounds use) the result is within `1e-13` relative of the root
/// for any `p` down to `1e-300`; with a shape below 1, extreme tails give
/// subnormal or slightly less accurate results. Returns 0 at `p = 0`, 1 at
/// `p = 1`, NaN for invalid parameters or `p` outside `[0, 1]`.
pub fn inv_reg_inc_beta(a: f64, b: f64, p: f64) -> f64 {
    beta_quantile(a, b, p, 1.0 - p)
}

/// The `x` with `I_x(a, b) = p` and `1 - I_x(a, b) = q`, where the caller
/// passes both `p` and `q = 1 - p`, each as accurately as it knows it: the
/// equation is solved on the smaller of the two, so an upper tail such as
/// `(1 - confidence) / 2` is used as given rather than through the rounded
/// `1 - tail`.
pub fn beta_quantile(a: f64, b: f64, p: f64, q: f64) -> f64 {
    const MAX_STEPS: u32 = 2000;
    if !valid_shape(a, b) || !(0.0..=1.0).contains(&p) || !(0.0..=1.0).contains(&q) {
        return f64::NAN;
    }
    if p == 0.0 {
        return 0.0;
    }
    if q == 0.0 {
        return 1.0;
    }
    let upper = q < p;
    let target = if upper { q } else { p };
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut x = beta_quantile_guess(a, b, p);
    if !(x > 0.0 && x < 1.0) {
        x = 0.5;
    }
    // Smallest |g| seen so far, and the Newton step target from there: when
    // the step from the current point overshoots the bracket (as it always
    // does from the wrong side of a convex g), the step from the best point
    // usually does not.
    let mut best = (f64::INFINITY, f64::NAN);
    for _ in 0..MAX_STEPS {
        let (ip, iq, power) = inc_beta_parts(a, b, x);
        // g(x) increases with x and vanishes at the root.
        let g = if upper { target - iq } else { ip - target };
        if g == 0.0 {
            return x;
        }
        if g < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - g / (power / (x * (1.0 - x)));
        if g.abs() < best.0 {
            best = (g.abs(), newton);
        }
        let inside = |t: f64| t > lo && t < hi;
        let next = if inside(newton) {
            newton
        } else if inside(best.1) {
            best.1
        } else if lo > 0.0 && hi > 4.0 * lo {
            (lo * hi).sqrt()
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= inverse_tolerance(x) || hi - lo <= inverse_tolerance(hi) {
            return next;
        }
        x = next;
    }
    x
}

/// Absolute step below which [`inv_reg_inc_beta`] stops at `x`:
/// `INVERSE_TOLERANCE` relative to the smaller of `x` and `1 - x`, but no
/// finer than the spacing of floats near 1, which `x` cannot beat.
fn inverse_tolerance(x: f64) -> f64 {
    let floor = if x > 0.5 { f64::EPSILON } else { 0.0 };
    INVERSE_TOLERANCE * x.min(1.0 - x) + floor
}

/// Starting point for [`inv_reg_inc_beta`] (Numerical Recipes `invbetai`):
/// a normal approximation for `a, b >= 1`, the power-law tails otherwise.
/// It only needs to be roughly right; the bracketed Newton does the rest.
fn beta_quantile_guess(a: f64, b: f64, p: f64) -> f64 {
    if a >= 1.0 && b >= 1.0 {
        let pp = if p < 0.5 { p } else { 1.0 - p };
        let t = (-2.0 * pp.ln()).sqrt();
        let mut z = (2.30753 + t * 0.27061) / (1.0 + t * (0.99229 + t * 0.04481)) - t;
        if p < 0.5 {
            z = -z;
        }
        let al = (z * z - 3.0) / 6.0;
        let h = 2.0 / (1.0 / (2.0 * a - 1.0) + 1.0 / (2.0 * b - 1.0));
        let w = z * (al + h).sqrt() / h
            - (1.0 / (2.0 * b - 1.0) - 1.0 / (2.0 * a - 1.0)) * (al + 5.0 / 6.0 - 2.0 / (3.0 * h));
        a / (a + b * (2.0 * w).exp())
    } else {
        let s = a + b;
        let t = (a * (a / s).ln()).exp() / a;
        let u = (b * (b / s).ln()).exp() / b;
        let w = t + u;
        if p < t / w {
            (a * w * p).powf(1.0 / a)
        } else {
            1.0 - (b * w * (1.0 - p)).powf(1.0 / b)
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Asserts `|got - want| <= tol * |want|`.
    pub(crate) fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
        let err = (got - want).abs();
        assert!(
            err <= tol * want.abs(),
            "{what}: got {got:e}, want {want:e}, rel err {:e}",
            err / want.abs()
        );
    }

    /// splitmix64, enough for reproducible Bernoulli draws in tests.
    pub(crate) struct SplitMix64(pub(crate) u64);

    impl SplitMix64 {
        fn next_u64(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }

        pub(crate) fn uniform(&mut self) -> f64 {
            (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }
    }

    // Reference values below were computed with mpmath at 40 digits, from
    // the exact f64 inputs.

    #[test]
    fn ln_gamma_matches_reference() {
        let cases = [
            (0.5, 0.572_364_942_924_700_1),
            (1.0, 0.0),
            (1.5, -0.120_782_237_635_245_22),
            (3.7, 1.428_072_326_665_388),
            (10.0, 12.801_827_480_081_469),
            (100.5, 361.435_540_467_777_6),
            (1e6, 12_815_504.569_147_611),
            (1e-5, 11.512_919_692_895_826),
        ];
        for (x, want) in cases {
            let got = ln_gamma(x);
            assert!(
                (got - want).abs() <= 1e-14 * want.abs().max(1.0),
                "ln_gamma({x}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn erfc_matches_reference() {
        let cases = [
            (0.0, 1.0),
            (0.01, 0.988_716_584_444_150_3),
            (0.5, 0.479_500_122_186_953_5),
            (1.0, 0.157_299_207_050_285_13),
            (1.2, 0.089_686_021_770_364_62),
            (1.3, 0.065_992_055_059_347_56),
            (3.0, 2.209_049_699_858_544e-5),
            (6.0, 2.151_973_671_249_891_3e-17),
            (10.0, 2.088_487_583_762_545e-45),
            (-1.0, 1.842_700_792_949_714_8),
        ];
        for (x, want) in cases {
            assert_rel(erfc(x), want, 2e-15, &format!("erfc({x})"));
        }
        // Deep tail, in the subnormal range: only a few digits are left.
        assert_rel(erfc(27.0), 5.237_05e-319, 1e-3, "erfc(27)");
        assert_eq!(erfc(27.3), 0.0, "erfc(27.3) underflows");
        assert!(erfc(27.2) > 0.0, "erfc(27.2) is subnormal");
        assert_eq!(erfc(1e200), 0.0, "erfc(1e200)");
        assert_eq!(erfc(f64::INFINITY), 0.0, "erfc(inf)");
        assert_eq!(erfc(f64::NEG_INFINITY), 2.0, "erfc(-inf)");
        assert!(erfc(f64::NAN).is_nan(), "erfc(NaN)");
    }

    #[test]
    fn normal_quantile_matches_reference() {
        let cases = [
            (0.00135, -2.999_976_992_703_393),
            (0.025, -1.959_963_984_540_054_3),
            (1e-10, -6.361_340_902_404_057),
            (0.975, 1.959_963_984_540_053_8),
            (0.999_999, 4.753_424_308_817_087),
        ];
        for (p, want) in cases {
            assert_rel(normal_quantile(p), want, 1e-14, &format!("z({p})"));
        }
        assert_eq!(normal_quantile(0.5), 0.0, "median");
        assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY, "p = 0");
        assert_eq!(normal_quantile(1.0), f64::INFINITY, "p = 1");
        assert!(normal_quantile(-0.1).is_nan(), "p < 0");
        assert!(normal_quantile(1.1).is_nan(), "p > 1");
        assert!(normal_quantile(f64::NAN).is_nan(), "p NaN");
        let tiny = normal_quantile(1e-300);
        assert!(tiny.is_finite() && tiny < -37.0, "p = 1e-300 gives {tiny}");
        for p in [0.999, 0.9, 0.7, 0.55] {
            assert_eq!(
                normal_quantile(p),
                -normal_quantile(1.0 - p),
                "symmetry at {p}"
            );
        }
    }

    #[test]
    fn reg_inc_beta_matches_reference() {
        let cases = [
            (2.0, 3.0, 0.4, 0.5248),
            (0.5, 0.5, 0.2, 0.295_167_235_300_866_5),
            (10.0, 20.0, 0.3, 0.364_004_081_071_944_26),
            (100.0, 200.0, 0.35, 0.732_571_464_957_544_3),
            (1.0, 1.0, 0.7, 0.7),
            (5.0, 0.5, 0.9, 0.316_642_915_020_012_24),
            (1000.0, 2000.0, 0.34, 0.781_215_091_160_641_9),
            (4.0, 999_997.0, 7e-6, 0.918_235_313_565_389_2),
            (3.0, 9.5, 0.1, 0.099_988_023_453_732_21),
        ];
        for (a, b, x, want) in cases {
            assert_rel(
                reg_inc_beta(a, b, x),
                want,
                1e-13,
                &format!("I({a},{b},{x})"),
            );
        }
        assert_eq!(reg_inc_beta(2.0, 3.0, 0.0), 0.0, "x = 0");
        assert_eq!(reg_inc_beta(2.0, 3.0, -1.0), 0.0, "x < 0");
        assert_eq!(reg_inc_beta(2.0, 3.0, 1.0), 1.0, "x = 1");
        assert!(reg_inc_beta(0.0, 3.0, 0.5).is_nan(), "a = 0");
        assert!(reg_inc_beta(2.0, f64::INFINITY, 0.5).is_nan(), "b = inf");
        assert!(reg_inc_beta(2.0, 3.0, f64::NAN).is_nan(), "x NaN");
    }

    /// Asserts that the root of `I_x(a, b) = p` lies within `1e-13`
    /// relative of `x` (plus two ulps of 1 near 1, where `x` cannot be
    /// finer), by the sign of `I - p` on either side.
    fn assert_root(a: f64, b: f64, p: f64, x: f64) {
        assert!(x > 0.0 && x <= 1.0, "inv({a},{b},{p}) = {x}");
        let tol = 1e-13 * x.min(1.0 - x) + if x > 0.5 { 2.0 * f64::EPSILON } else { 0.0 };
        let excess = |x: f64| {
            let (ip, iq, _) = inc_beta_parts(a, b, x);
            if p > 0.5 { (1.0 - p) - iq } else { ip - p }
        };
        assert!(excess(x - tol) <= 0.0, "inv({a},{b},{p}) = {x} too large");
        assert!(
            x + tol >= 1.0 || excess(x + tol) >= 0.0,
            "inv({a},{b},{p}) = {x} too small"
        );
    }

    #[test]
    fn inverse_round_trips() {
        let shapes = [
            (0.5, 0.5),
            (1.0, 1.0),
            (2.0, 3.0),
            (0.3, 7.0),
            (30.0, 0.7),
            (1.0, 1e6),
            (4.0, 999_997.0),
            (500.0, 501.0),
            (1e5, 3e5),
            (2.0, 1e9),
        ];
        let probs = [1e-12, 1e-6, 0.025, 0.3, 0.5, 0.8, 0.975, 1.0 - 1e-6];
        for (a, b) in shapes {
            for p in probs {
                assert_root(a, b, p, inv_reg_inc_beta(a, b, p));
            }
        }
        assert_eq!(inv_reg_inc_beta(2.0, 3.0, 0.0), 0.0, "p = 0");
        assert_eq!(inv_reg_inc_beta(2.0, 3.0, 1.0), 1.0, "p = 1");
        assert!(inv_reg_inc_beta(2.0, 3.0, 1.5).is_nan(), "p > 1");
        assert!(inv_reg_inc_beta(-2.0, 3.0, 0.5).is_nan(), "a < 0");
    }

    #[test]
    fn inverse_is_accurate_on_random_shapes() {
        let mut rng = SplitMix64(7);
        for _ in 0..3000 {
            let a = 10_f64.powf(9.0 * rng.uniform());
            let b = 10_f64.powf(9.0 * rng.uniform());
            let tail = 10_f64.powf(-300.0 * rng.uniform() * rng.uniform());
            let p = if rng.uniform() < 0.5 {
                tail
            } else {
                1.0 - tail
            };
            if p > 0.0 && p < 1.0 {
                assert_root(a, b, p, inv_reg_inc_beta(a, b, p));
            }
        }
    }
}
