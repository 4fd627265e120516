//! Binomial proportion estimates for a failure count `k` out of `n` trials.
//!
//! A dispersion run reports how often a criterion failed; a bare ratio says
//! nothing about how much to trust it, so every failure fraction comes with
//! interval estimates:
//!
//! * [`wilson`]: the Wilson score interval, well centred and cheap, good for
//!   display;
//! * [`clopper_pearson`]: the exact (conservative) interval, whose coverage is
//!   guaranteed to be at least the nominal confidence, for sign-off;
//! * [`upper_bound_one_sided`]: the exact one-sided upper bound, the number to
//!   quote when no (or few) failures were seen ("rule of three": about `3/n`
//!   at 95 % when `k = 0`);
//! * [`cov`] and [`samples_for_relative_half_width`]: how precise the estimate
//!   is relative to itself, and how many samples a target precision needs (what
//!   sizes the next run).
//!
//! The normal and Beta quantiles behind them live in
//! [`crate::sampling::special`], beside the distributions that share them.
//!
//! Conventions shared by all functions: `n = 0` (no trial) gives the vacuous
//! interval `[0, 1]`; `k > n` or a confidence outside the open interval
//! `(0, 1)` is invalid input and gives NaN bounds instead of panicking.

use crate::sampling::special::{beta_quantile, normal_quantile};

/// A two-sided interval `[lo, hi]` on a proportion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower bound, in `[0, 1]` (NaN for invalid input).
    pub lo: f64,
    /// Upper bound, in `[0, 1]` (NaN for invalid input).
    pub hi: f64,
}

impl Interval {
    /// Half the width: over `p_hat` the summary's `rel_half_width95`, and what `[stopping]
    /// target_half_width` bounds (one expression for both, so they agree to the bit).
    pub fn half_width(&self) -> f64 {
        0.5 * (self.hi - self.lo)
    }

    /// The vacuous interval, returned when there is no trial at all.
    const FULL: Interval = Interval { lo: 0.0, hi: 1.0 };
    /// Returned for invalid input (`k > n`, confidence outside `(0, 1)`).
    const INVALID: Interval = Interval {
        lo: f64::NAN,
        hi: f64::NAN,
    };
}

/// Confidence level used by [`summarize`].
pub const SUMMARY_CONFIDENCE: f64 = 0.95;

/// Everything a report needs about one failure count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionSummary {
    /// Number of failures `k`.
    pub failures: u64,
    /// Number of trials `n`.
    pub n: u64,
    /// Point estimate `k / n`; NaN when `n = 0`.
    pub p_hat: f64,
    /// Two-sided 95 % Wilson score interval.
    pub wilson95: Interval,
    /// Two-sided 95 % Clopper-Pearson (exact) interval.
    pub clopper_pearson95: Interval,
    /// One-sided 95 % exact upper bound.
    pub upper95_one_sided: f64,
    /// Coefficient of variation of `p_hat` ([`cov`]); infinite at `k = 0`.
    pub cov: f64,
    /// Half-width of the Wilson interval over `p_hat`; infinite at `k = 0`.
    pub rel_half_width95: f64,
    /// Samples a 95 % relative half-width of [`TARGET_REL_HALF_WIDTH`] needs
    /// ([`samples_for_relative_half_width`]), at `p_hat`, or at the one-sided
    /// bound when `k = 0` (then a lower bound: a smaller `p` needs more).
    pub samples_for_target: f64,
}

/// The relative half-width the summary sizes a run for (10 %).
pub const TARGET_REL_HALF_WIDTH: f64 = 0.1;

/// Summarizes `k` failures out of `n` trials at [`SUMMARY_CONFIDENCE`].
///
/// With `n = 0` nothing is known: `p_hat` is NaN, both intervals are
/// `[0, 1]` and the one-sided bound is 1. With `k > n` (invalid) the
/// intervals and bound are NaN.
pub fn summarize(k: u64, n: u64) -> ProportionSummary {
    let p_hat = if n == 0 {
        f64::NAN
    } else {
        k as f64 / n as f64
    };
    let wilson95 = wilson(k, n, SUMMARY_CONFIDENCE);
    let upper95_one_sided = upper_bound_one_sided(k, n, SUMMARY_CONFIDENCE);
    ProportionSummary {
        failures: k,
        n,
        p_hat,
        wilson95,
        clopper_pearson95: clopper_pearson(k, n, SUMMARY_CONFIDENCE),
        upper95_one_sided,
        cov: cov(k, n),
        rel_half_width95: wilson95.half_width() / p_hat,
        samples_for_target: samples_for_relative_half_width(
            if k == 0 { upper95_one_sided } else { p_hat },
            TARGET_REL_HALF_WIDTH,
            SUMMARY_CONFIDENCE,
        ),
    }
}

/// Coefficient of variation of the estimate `p_hat = k / n`: its standard
/// deviation over `p`, `sqrt((1 - p) / (n p))` at `p = p_hat`. It depends
/// mostly on the failure count (about `1 / sqrt(k)` for small `p`), which is
/// why a rare failure needs many samples. Infinite at `k = 0` (no relative
/// precision at all), NaN at `n = 0` or `k > n`.
pub fn cov(k: u64, n: u64) -> f64 {
    if n == 0 || k > n {
        return f64::NAN;
    }
    let (k, n) = (k as f64, n as f64);
    ((n - k) / (n * k)).sqrt()
}

/// Samples whose two-sided interval at `confidence` has a half-width of `rel`
/// times `p` (normal approximation: `z^2 (1 - p) / (rel^2 p)`, rounded up).
/// NaN for `p` outside `(0, 1]`, `rel <= 0` or an invalid confidence.
pub fn samples_for_relative_half_width(p: f64, rel: f64, confidence: f64) -> f64 {
    if !(p > 0.0 && p <= 1.0 && rel > 0.0 && valid_confidence(confidence)) {
        return f64::NAN;
    }
    let z = -normal_quantile(0.5 * (1.0 - confidence));
    (z * z * (1.0 - p) / (rel * rel * p)).ceil()
}

/// Whether `confidence` is a usable level, strictly between 0 and 1.
fn valid_confidence(confidence: f64) -> bool {
    confidence > 0.0 && confidence < 1.0
}

/// Two-sided Wilson score interval for `k` failures in `n` trials.
///
/// Unlike the Wald interval it never leaves `[0, 1]` and stays sensible at
/// `k = 0` and `k = n`. The lower bound is computed from the product of the
/// two roots of the score quadratic, and the upper bound as the complement
/// of the lower bound for `n - k`, so neither end suffers cancellation and
/// the interval is symmetric under `k -> n - k` (up to one rounding).
pub fn wilson(k: u64, n: u64, confidence: f64) -> Interval {
    if k > n || !valid_confidence(confidence) {
        return Interval::INVALID;
    }
    if n == 0 {
        return Interval::FULL;
    }
    let z = -normal_quantile(0.5 * (1.0 - confidence));
    Interval {
        lo: wilson_lower(k, n, z),
        hi: 1.0 - wilson_lower(n - k, n, z),
    }
}

/// Lower Wilson bound, as `product of roots / upper root`: both terms are
/// free of cancellation, and `k = 0` gives exactly 0.
fn wilson_lower(k: u64, n: u64, z: f64) -> f64 {
    let (k, n) = (k as f64, n as f64);
    let z2 = z * z;
    let denom = n + z2;
    let centre = (k + 0.5 * z2) / denom;
    let half = z / denom * (k * (n - k) / n + 0.25 * z2).sqrt();
    ((k / n) * k / (denom * (centre + half))).clamp(0.0, 1.0)
}

/// Exact two-sided Clopper-Pearson interval for `k` failures in `n` trials.
///
/// Its coverage is at least `confidence` for every true proportion, which is
/// why it is the interval to sign off on. `lo = 0` exactly when `k = 0` and
/// `hi = 1` exactly when `k = n`.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> Interval {
    if k > n || !valid_confidence(confidence) {
        return Interval::INVALID;
    }
    if n == 0 {
        return Interval::FULL;
    }
    let tail = 0.5 * (1.0 - confidence);
    let (kf, nf) = (k as f64, n as f64);
    let lo = if k == 0 {
        0.0
    } else {
        beta_quantile(kf, nf - kf + 1.0, tail, 1.0 - tail)
    };
    let hi = if k == n {
        1.0
    } else {
        beta_quantile(kf + 1.0, nf - kf, 1.0 - tail, tail)
    };
    Interval { lo, hi }
}

/// Exact one-sided Clopper-Pearson upper bound on the failure probability.
///
/// The smallest `p` for which seeing at most `k` failures has probability
/// at most `1 - confidence`. At `k = 0` it equals `1 - (1 - confidence)^(1/n)`
/// (about `3/n` at 95 %). Returns 1 when `k = n` or `n = 0`, NaN for invalid
/// input.
pub fn upper_bound_one_sided(k: u64, n: u64, confidence: f64) -> f64 {
    if k > n || !valid_confidence(confidence) {
        return f64::NAN;
    }
    if k == n {
        return 1.0;
    }
    let (kf, nf) = (k as f64, n as f64);
    beta_quantile(kf + 1.0, nf - kf, confidence, 1.0 - confidence)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::special::tests::{SplitMix64, assert_rel};

    // Reference values below were computed with mpmath at 40 digits (binomial
    // sums solved by bisection for the Clopper-Pearson and one-sided bounds).

    #[test]
    fn wilson_matches_reference() {
        let cases = [
            (0, 10, 0.0, 0.277_532_799_862_889_26),
            (1, 10, 0.017_876_213_095_072_903, 0.404_150_026_795_238_5),
            (5, 100, 0.021_543_679_154_367_97, 0.111_750_469_231_919_14),
            (50, 100, 0.403_831_530_365_995_6, 0.596_168_469_634_004_4),
            (999, 1000, 0.994_357_441_402_042_1, 0.999_823_453_629_374),
            (10, 10, 0.722_467_200_137_110_7, 1.0),
        ];
        for (k, n, lo, hi) in cases {
            let w = wilson(k, n, 0.95);
            if lo == 0.0 {
                assert_eq!(w.lo, 0.0, "wilson({k},{n}).lo");
            } else {
                assert_rel(w.lo, lo, 1e-12, &format!("wilson({k},{n}).lo"));
            }
            assert_rel(w.hi, hi, 1e-12, &format!("wilson({k},{n}).hi"));
        }
    }

    #[test]
    fn clopper_pearson_matches_reference() {
        let cases = [
            (0, 10, 0.95, 0.0, 0.308_497_107_818_760_83),
            (
                1,
                10,
                0.95,
                0.002_528_578_544_461_784_3,
                0.445_016_117_028_195_43,
            ),
            (
                5,
                100,
                0.95,
                0.016_431_879_182_052_158,
                0.112_834_911_105_462_76,
            ),
            (
                50,
                100,
                0.95,
                0.398_321_129_503_300_95,
                0.601_678_870_496_699,
            ),
            (
                999,
                1000,
                0.95,
                0.994_441_075_720_173_4,
                0.999_974_682_512_508_8,
            ),
            (
                3,
                1_000_000,
                0.95,
                6.186_725_501_906_399e-7,
                8.767_247_788_145_223e-6,
            ),
            (
                1,
                1_000_000_000,
                0.95,
                2.531_780_798_396_938e-11,
                5.571_643_378_203_115e-9,
            ),
            (
                7,
                23,
                0.90,
                0.152_479_687_429_677_2,
                0.496_435_083_714_062_75,
            ),
        ];
        for (k, n, conf, lo, hi) in cases {
            let cp = clopper_pearson(k, n, conf);
            if lo == 0.0 {
                assert_eq!(cp.lo, 0.0, "cp({k},{n}).lo");
            } else {
                assert_rel(cp.lo, lo, 1e-12, &format!("cp({k},{n}).lo"));
            }
            assert_rel(cp.hi, hi, 1e-12, &format!("cp({k},{n}).hi"));
        }
        assert_eq!(clopper_pearson(10, 10, 0.95).hi, 1.0, "k = n");
    }

    #[test]
    fn one_sided_upper_matches_reference() {
        let cases = [
            (0, 1000, 0.002_991_249_545_095_296_2),
            (3, 1_000_000, 7.753_638_098_840_06e-6),
            (2, 50, 0.120_614_155_422_044_14),
        ];
        for (k, n, want) in cases {
            assert_rel(
                upper_bound_one_sided(k, n, 0.95),
                want,
                1e-12,
                &format!("upper({k},{n})"),
            );
        }
        // k = 0 has the closed form 1 - (1 - conf)^(1/n).
        for n in [1, 7, 30, 1000, 123_456_789] {
            let closed = -(0.05_f64.ln() / n as f64).exp_m1();
            assert_rel(
                upper_bound_one_sided(0, n, 0.95),
                closed,
                1e-12,
                &format!("rule of three at n = {n}"),
            );
        }
        assert_eq!(upper_bound_one_sided(5, 5, 0.95), 1.0, "k = n");
        assert_eq!(upper_bound_one_sided(0, 0, 0.95), 1.0, "n = 0");
    }

    #[test]
    fn degenerate_and_invalid_inputs() {
        let s = summarize(0, 0);
        assert!(s.p_hat.is_nan(), "p_hat at n = 0");
        assert_eq!(s.wilson95, Interval { lo: 0.0, hi: 1.0 }, "wilson n = 0");
        assert_eq!(
            s.clopper_pearson95,
            Interval { lo: 0.0, hi: 1.0 },
            "cp n = 0"
        );
        assert_eq!(s.upper95_one_sided, 1.0, "upper n = 0");
        for conf in [0.0, 1.0, -0.5, 2.0, f64::NAN] {
            assert!(wilson(1, 10, conf).lo.is_nan(), "wilson conf {conf}");
            assert!(clopper_pearson(1, 10, conf).hi.is_nan(), "cp conf {conf}");
            assert!(
                upper_bound_one_sided(1, 10, conf).is_nan(),
                "upper conf {conf}"
            );
        }
        let bad = summarize(11, 10);
        assert!(bad.wilson95.lo.is_nan(), "wilson k > n");
        assert!(bad.clopper_pearson95.hi.is_nan(), "cp k > n");
        assert!(bad.upper95_one_sided.is_nan(), "upper k > n");
    }

    #[test]
    fn summary_fields_agree_with_functions() {
        let s = summarize(5, 100);
        assert_eq!(s.failures, 5, "failures");
        assert_eq!(s.n, 100, "n");
        assert_eq!(s.p_hat, 0.05, "p_hat");
        assert_eq!(s.wilson95, wilson(5, 100, 0.95), "wilson");
        assert_eq!(s.clopper_pearson95, clopper_pearson(5, 100, 0.95), "cp");
        assert_eq!(
            s.upper95_one_sided,
            upper_bound_one_sided(5, 100, 0.95),
            "upper"
        );
    }

    #[test]
    fn precision_and_sample_size() {
        // 100 failures in 1e4: CoV = sqrt(0.99 / 100), about 1 / sqrt(k).
        assert_rel(cov(100, 10_000), 0.099_498_743_710_662, 1e-12, "cov");
        assert!(cov(0, 10).is_infinite() && cov(1, 0).is_nan(), "cov edges");
        assert!(cov(11, 10).is_nan(), "cov k > n");
        // z^2 (1 - p) / (0.01 p) at p = 0.01: 1.959964^2 * 99 * 100 = 38030.4, rounded up.
        assert_eq!(
            samples_for_relative_half_width(0.01, 0.1, 0.95),
            38_031.0,
            "n for 10%"
        );
        assert!(
            samples_for_relative_half_width(0.0, 0.1, 0.95).is_nan(),
            "p = 0 has no relative precision"
        );
        let s = summarize(100, 10_000);
        assert_eq!(s.cov, cov(100, 10_000), "summary cov");
        let w = wilson(100, 10_000, 0.95);
        assert_rel(
            s.rel_half_width95,
            (w.hi - w.lo) / 0.02,
            1e-15,
            "rel half-width",
        );
        // The Wilson half-width agrees with the normal approximation z * CoV at 100 failures.
        assert_rel(s.rel_half_width95, 1.96 * s.cov, 0.01, "half-width vs CoV");
        assert_eq!(
            s.samples_for_target,
            samples_for_relative_half_width(0.01, TARGET_REL_HALF_WIDTH, 0.95),
            "target at p_hat"
        );
        // No failure: sized at the one-sided bound (about 3 / n), i.e. about 128 n.
        let z = summarize(0, 1000);
        assert!(
            z.cov.is_infinite() && z.rel_half_width95.is_infinite(),
            "k = 0"
        );
        assert_eq!(
            z.samples_for_target,
            samples_for_relative_half_width(z.upper95_one_sided, 0.1, 0.95),
            "target at the bound"
        );
        assert!(
            (120_000.0..130_000.0).contains(&z.samples_for_target),
            "{}",
            z.samples_for_target
        );
    }

    #[test]
    fn intervals_are_ordered_and_monotonic() {
        for n in [1_u64, 2, 7, 50, 333] {
            let mut prev_cp = Interval { lo: -1.0, hi: -1.0 };
            let mut prev_w = prev_cp;
            let mut prev_up = -1.0;
            for k in 0..=n {
                let p_hat = k as f64 / n as f64;
                let cp = clopper_pearson(k, n, 0.95);
                let w = wilson(k, n, 0.95);
                let up = upper_bound_one_sided(k, n, 0.95);
                for (name, iv) in [("cp", cp), ("wilson", w)] {
                    assert!(
                        0.0 <= iv.lo && iv.lo <= p_hat && p_hat <= iv.hi && iv.hi <= 1.0,
                        "{name}({k},{n}) = {iv:?}"
                    );
                }
                // The one-sided bound is tighter than the two-sided one.
                assert!(p_hat <= up && up <= cp.hi, "upper({k},{n}) = {up}");
                // CP is the conservative one: it contains Wilson's centre.
                let z2 = 1.959_963_984_540_054_f64.powi(2);
                let centre = (k as f64 + 0.5 * z2) / (n as f64 + z2);
                assert!(cp.lo <= centre && centre <= cp.hi, "centre in cp({k},{n})");
                assert!(cp.lo > prev_cp.lo || k == 0, "cp.lo monotonic ({k},{n})");
                assert!(cp.hi > prev_cp.hi || k == n, "cp.hi monotonic ({k},{n})");
                assert!(w.lo > prev_w.lo || k == 0, "wilson.lo monotonic ({k},{n})");
                assert!(w.hi > prev_w.hi || k == n, "wilson.hi monotonic ({k},{n})");
                assert!(up > prev_up, "upper monotonic ({k},{n})");
                prev_cp = cp;
                prev_w = w;
                prev_up = up;
            }
        }
    }

    #[test]
    fn wilson_is_symmetric() {
        for (k, n) in [(0, 10), (3, 17), (500, 1000), (1, 1_000_000)] {
            let a = wilson(k, n, 0.9);
            let b = wilson(n - k, n, 0.9);
            assert!(
                (a.lo - (1.0 - b.hi)).abs() <= f64::EPSILON,
                "symmetry ({k},{n})"
            );
        }
    }

    #[test]
    fn clopper_pearson_covers_simulated_bernoulli() {
        const N: u64 = 200;
        const P: f64 = 0.1;
        const REPS: u32 = 2000;
        let mut rng = SplitMix64(0x5eed_cafe_f00d_0001);
        let (mut cp_hits, mut wilson_hits) = (0_u32, 0_u32);
        for _ in 0..REPS {
            let k = (0..N).filter(|_| rng.uniform() < P).count() as u64;
            let cp = clopper_pearson(k, N, 0.95);
            let w = wilson(k, N, 0.95);
            cp_hits += u32::from(cp.lo <= P && P <= cp.hi);
            wilson_hits += u32::from(w.lo <= P && P <= w.hi);
        }
        let reps = f64::from(REPS);
        let sigma = (0.95 * 0.05 / reps).sqrt();
        let cp_cov = f64::from(cp_hits) / reps;
        let wilson_cov = f64::from(wilson_hits) / reps;
        assert!(cp_cov >= 0.95 - 3.0 * sigma, "CP coverage {cp_cov}");
        // Wilson is only approximately nominal; check it loosely.
        assert!(
            wilson_cov >= 0.93 - 3.0 * sigma,
            "Wilson coverage {wilson_cov}"
        );
    }
}
