//! Statistical tests of every distribution (moments, Kolmogorov-Smirnov against the exact CDF
//! at 10^6 draws) and its edges.

use super::*;
use crate::sampling::philox::{draw, u01};

const N: usize = 1_000_000;

fn draws(d: &Distribution) -> Vec<f64> {
    let desc = d.descriptor(0);
    (0..N as u64)
        .map(|i| f64::from(sample(&desc, u01(draw([11, 12], i, 0, 0)[0]))))
        .collect()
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
    let (lo, hi) = (u01(0), u01(u32::MAX));
    let tn = Distribution::TruncatedNormal {
        mean: 10.0,
        sd: 2.0,
        min: 9.0,
        max: 12.0,
    }
    .descriptor(0);
    for u in [lo, hi] {
        let v = sample(&tn, u);
        assert!(
            (9.0..=12.0).contains(&v),
            "truncated normal stays in bounds at u = {u}: {v}"
        );
    }
    let n = Distribution::Normal { mean: 0.0, sd: 1.0 }.descriptor(0);
    let (zl, zh) = (sample(&n, lo), sample(&n, hi));
    // Phi^-1(2^-24) = -5.2946...: the most extreme normal the 24-bit uniform map can give.
    assert!(
        (zl + 5.2946).abs() < 1e-3 && zh == -zl,
        "normal extremes ±5.2946: {zl}, {zh}"
    );
    let tri = Distribution::Triangular {
        min: 0.0,
        mode: 0.0,
        max: 1.0,
    }
    .descriptor(0);
    assert!(
        sample(&tri, lo) >= 0.0 && sample(&tri, hi) <= 1.0,
        "triangular with mode at min"
    );
    let fixed = Distribution::Fixed(3.25).descriptor(0);
    assert_eq!(sample(&fixed, 0.5), 3.25, "fixed value");
    let ln = Distribution::LogNormal {
        mu: 0.0,
        sigma: 2.0,
    }
    .descriptor(0);
    assert!(
        sample(&ln, lo) > 0.0,
        "lognormal positive at the lowest draw"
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
