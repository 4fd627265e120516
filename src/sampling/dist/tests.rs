//! Statistical tests of every distribution (moments, Kolmogorov-Smirnov against the exact CDF
//! at 10^6 draws) and its edges.

use super::*;
use crate::sampling::philox::{REFINE_STREAM, draw, is_upper, needs_refine, tail_mass};

const N: usize = 1_000_000;

fn draws(d: &Distribution) -> Vec<f64> {
    let desc = d.descriptor(0);
    (0..N as u64)
        .map(|i| f64::from(sample_word(&desc, i)))
        .collect()
}

/// The draw of sample `i` from word 0 of its block, refined as the kernels refine it.
fn sample_word(desc: &Descriptor, i: u64) -> f32 {
    let w = draw([11, 12], i, 0, 0)[0];
    let w2 = if needs_refine(w) {
        draw([11, 12], i, 0, REFINE_STREAM)[0]
    } else {
        0
    };
    sample(desc, tail_mass(w, w2), is_upper(w))
}

/// Kolmogorov-Smirnov statistic of `x` against `d`'s exact CDF.
fn ks(x: &mut [f64], d: &Distribution) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len() as f64;
    x.iter().enumerate().fold(0.0, |m: f64, (i, &v)| {
        let f = d.cdf(v);
        m.max((f - i as f64 / n).abs())
            .max(((i + 1) as f64 / n - f).abs())
    })
}

/// Critical KS value at significance 1e-4 for N draws, plus the f32 resolution of the draws.
fn ks_limit() -> f64 {
    2.2 / (N as f64).sqrt() + 1e-6
}

fn check(d: Distribution, sd: f64) {
    let mut x = draws(&d);
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let tol = 5.0 * sd / n.sqrt() + 1e-6 * d.mean().abs();
    assert!(
        (mean - d.mean()).abs() <= tol,
        "{d:?}: mean {mean} vs {}",
        d.mean()
    );
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    assert!(
        (var.sqrt() - sd).abs() <= 0.01 * sd + 1e-9,
        "{d:?}: sd {} vs {sd}",
        var.sqrt()
    );
    let k = ks(&mut x, &d);
    assert!(k < ks_limit(), "{d:?}: KS {k} >= {}", ks_limit());
}

#[test]
fn uniform() {
    check(
        Distribution::Uniform {
            min: -2.0,
            max: 3.0,
        },
        5.0 / 12f64.sqrt(),
    );
}

#[test]
fn normal() {
    check(Distribution::Normal { mean: 1.5, sd: 0.7 }, 0.7);
}

#[test]
fn lognormal() {
    let (mu, s) = (0.3f64, 0.5f64);
    let sd = ((s * s).exp() - 1.0).sqrt() * (mu + 0.5 * s * s).exp();
    check(Distribution::LogNormal { mu, sigma: s }, sd);
}

#[test]
fn truncated_normal_both_sides_and_upper_tail() {
    // Standard normal on [-1, 2]: sd from the truncated-normal variance formula.
    let (a, b) = (-1.0f64, 2.0f64);
    let z = normal_cdf(b) - normal_cdf(a);
    let m = (normal_pdf(a) - normal_pdf(b)) / z;
    let var = 1.0 + (a * normal_pdf(a) - b * normal_pdf(b)) / z - m * m;
    check(
        Distribution::TruncatedNormal {
            mean: 0.0,
            sd: 1.0,
            min: a,
            max: b,
        },
        var.sqrt(),
    );
    // Far upper tail (reflected sampling): all draws above min, KS still tight.
    let tail = Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        min: 5.0,
        max: f64::INFINITY,
    };
    let mut x = draws(&tail);
    assert!(x.iter().all(|&v| v >= 5.0), "upper-tail draws respect min");
    assert!(ks(&mut x, &tail) < ks_limit(), "upper-tail KS");
}

#[test]
fn triangular() {
    let (a, c, b) = (1.0f64, 2.0f64, 5.0f64);
    let var = (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0;
    check(
        Distribution::Triangular {
            min: a,
            mode: c,
            max: b,
        },
        var.sqrt(),
    );
}

#[test]
fn edges_of_the_unit_interval() {
    // The smallest tail mass (2^-65) and the largest (1/2), on either side.
    let ends = [
        (tail_mass(0, 0), false),
        (tail_mass(0, 0), true),
        (0.5, false),
        (0.5, true),
    ];
    let tn = Distribution::TruncatedNormal {
        mean: 10.0,
        sd: 2.0,
        min: 9.0,
        max: 12.0,
    }
    .descriptor(0);
    for (t, upper) in ends {
        let v = sample(&tn, t, upper);
        assert!(
            (9.0..=12.0).contains(&v),
            "truncated normal stays in bounds at t = {t:e}, upper {upper}: {v}"
        );
    }
    let n = Distribution::Normal { mean: 0.0, sd: 1.0 }.descriptor(0);
    let lo = tail_mass(0, 0);
    let (zl, zh) = (sample(&n, lo, false), sample(&n, lo, true));
    // Phi^-1(2^-65) = -9.15529...: the most extreme normal a draw can give, on both sides.
    assert!(
        (zl + 9.15529).abs() < 1e-4 && zh == -zl,
        "normal extremes ±9.15529: {zl}, {zh}"
    );
    assert_eq!(sample(&n, 0.5, false), 0.0, "the median");
    let u = Distribution::Uniform { min: 2.0, max: 6.0 }.descriptor(0);
    assert_eq!(sample(&u, lo, false), 2.0, "uniform at its lower end");
    assert_eq!(sample(&u, lo, true), 6.0, "uniform at its upper end");
    assert!(
        sample(&u, 0.25, true) == 5.0 && sample(&u, 0.25, false) == 3.0,
        "quartiles"
    );
    let tri = Distribution::Triangular {
        min: 0.0,
        mode: 0.0,
        max: 1.0,
    }
    .descriptor(0);
    for (t, upper) in ends {
        let v = sample(&tri, t, upper);
        assert!((0.0..=1.0).contains(&v), "triangular with mode at min: {v}");
    }
    // 1 - u = 2^-65 resolves at the upper end: max - sqrt(2^-65), not max.
    let tri0 = Distribution::Triangular {
        min: -1.0,
        mode: -1.0,
        max: 0.0,
    }
    .descriptor(0);
    let top = sample(&tri0, lo, true);
    assert!(
        top < 0.0 && (f64::from(top) + 2f64.powf(-32.5)).abs() < 1e-15,
        "the upper tail of the triangular is resolved: {top:e}"
    );
    let fixed = Distribution::Fixed(3.25).descriptor(0);
    assert_eq!(sample(&fixed, 0.5, false), 3.25, "fixed value");
    let ln = Distribution::LogNormal {
        mu: 0.0,
        sigma: 2.0,
    }
    .descriptor(0);
    assert!(
        sample(&ln, lo, false) > 0.0,
        "lognormal positive at the lowest draw"
    );
}

/// A truncated normal's tails from the tail mass: beyond 5 sd on the lower side of an
/// interval that holds the mean, and 7 sd into an upper truncation, the f64 quantile of the
/// same probability to 1e-5.
#[test]
fn truncated_normal_tails() {
    let inside = Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        min: -20.0,
        max: 20.0,
    };
    let d = inside.descriptor(0);
    for t in [1e-8f32, 1e-12, 1e-15] {
        for upper in [false, true] {
            let z = f64::from(sample(&d, t, upper));
            let p = if upper { normal_cdf(-z) } else { normal_cdf(z) };
            assert!(
                ((p - f64::from(t)) / f64::from(t)).abs() < 1e-5,
                "t {t:e} upper {upper}: z {z}, tail {p:e}"
            );
        }
    }
    let above = Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        min: 7.0,
        max: f64::INFINITY,
    };
    // Sampled mirrored: the far end is the lower draws, the truncation point the upper ones.
    let d = above.descriptor(0);
    let z = f64::from(sample(&d, 1e-12, false));
    let want = normal_cdf(-7.0) * 1e-12;
    assert_eq!(sample(&d, 1e-12, true), 7.0, "the truncation point");
    assert!(
        ((normal_cdf(-z) - want) / want).abs() < 1e-4,
        "7 sd truncation, upper tail 1e-12: z {z}"
    );
}

/// Both tails, down to the truncated normal's clamp: relative error of z against the f64
/// inverse of `normal_cdf` (bisection), across the central/tail/far-tail switches.
#[test]
fn inverse_normal_cdf_tails() {
    let inverse = |p: f64| {
        let (mut lo, mut hi) = (-40.0f64, 40.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if normal_cdf(mid) < p {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let mut ps: Vec<f32> = (2..=24).map(|k| (2.0f32).powi(-k)).collect();
    ps.extend((10..=30).map(|k| 10f32.powi(-k)));
    // Either side of the central/tail (p' = 1.687e-3) and tail/far-tail (3.6e-9) switches.
    ps.extend([1.7e-3, 1.68e-3, 1.69e-3, 3.5e-9, 3.7e-9, 0.075, 0.3]);
    let mut worst = 0.0f64;
    for &p in &ps {
        let want = inverse(f64::from(p));
        for (q, w) in [(p, want), (1.0 - p, -want)] {
            if q == 1.0 || (q != p && f64::from(q) != 1.0 - f64::from(p)) {
                continue; // 1 - p not exact in f32
            }
            let z = f64::from(inv_norm_cdf(q));
            let e = ((z - w) / w).abs();
            worst = worst.max(e);
            assert!(
                e < 3e-7,
                "inv_norm_cdf({q:e}) = {z}, want {w}: relative error {e:.2e}"
            );
        }
    }
    eprintln!("inverse normal CDF tails: worst relative error {worst:.2e}");
    assert!(worst > 0.0, "the comparison ran");
}

#[test]
fn inverse_normal_cdf_accuracy() {
    for i in 1..2000 {
        let p = i as f64 / 2000.0;
        let z = f64::from(inv_norm_cdf(p as f32));
        let err = (normal_cdf(z) - p).abs();
        assert!(
            err < 2e-7 + 1e-6 * p,
            "Phi(inv(p)) = p at p = {p}: z = {z}, error {err}"
        );
    }
}

/// The normal tail against the f64 one, on a fine grid of f32 arguments from 0 to the 2^-65
/// tail mass (x = 9.155) and beyond, where it stays at 2^-65: within the 4e-7 relative that
/// `normal_tail` documents, and never outside [2^-65, 1/2].
#[test]
fn normal_tail_accuracy_down_to_2_to_the_minus_65() {
    let lo = f64::from(tail_mass(0, 0));
    let mut worst = (0.0f64, 0.0f32);
    for i in 0..=200_000 {
        let x = i as f32 * 5e-5;
        let q = normal_tail(x);
        assert!((TWO_M65..=0.5).contains(&q), "Q({x}) = {q:e} in range");
        let want = normal_cdf(-f64::from(x));
        if want < lo {
            assert_eq!(q, TWO_M65, "Q({x}) below the smallest tail mass");
            continue;
        }
        let e = (f64::from(q) / want - 1.0).abs();
        if e > worst.0 {
            worst = (e, x);
        }
    }
    eprintln!(
        "normal tail: worst relative error {:.2e} at x = {}",
        worst.0, worst.1
    );
    assert!(
        worst.0 < 4e-7,
        "worst relative error {:.2e} at x = {}",
        worst.0,
        worst.1
    );
    assert_eq!(normal_tail(0.0), 0.5, "the median");
    assert_eq!(normal_tail(20.0f32), TWO_M65, "far beyond the clamp");
}

/// A normal score taken back by the tail function: the same draw, bit for bit, for a normal
/// or lognormal marginal (they read the score itself); for the others the same side and a
/// tail mass within the two functions' accuracy, `4e-7 + 3e-7 z^2` relative (the inverse
/// CDF's 3e-7 relative in `z` moves `Q(z)` by about `z^2` times that).
#[test]
fn sample_score_inverts_the_normal_score() {
    let normal = Distribution::Normal { mean: 1.0, sd: 2.0 }.descriptor(0);
    let lognormal = Distribution::LogNormal {
        mu: 0.5,
        sigma: 0.3,
    }
    .descriptor(0);
    let mut worst = 0.0f64;
    for k in 0..=65 {
        let t = tail_mass(0, 0).max(0.5 * 2f32.powi(-k));
        for upper in [false, true] {
            let z = normal_quantile(t, upper);
            for d in [&normal, &lognormal] {
                assert_eq!(
                    sample_score(d, z).to_bits(),
                    sample(d, t, upper).to_bits(),
                    "kind {} at t {t:e}",
                    d.kind
                );
            }
            assert!(z == 0.0 || (z > 0.0) == upper, "side of t {t:e}");
            let back = f64::from(normal_tail(z.abs()));
            let e = (back / f64::from(t) - 1.0).abs();
            worst = worst.max(e);
            let z = f64::from(z);
            assert!(
                e <= 4e-7 + 3e-7 * z * z,
                "t {t:e} upper {upper}: z {z}, back {back:e}"
            );
        }
    }
    eprintln!("tail mass through the score and back: worst relative error {worst:.2e}");
}
