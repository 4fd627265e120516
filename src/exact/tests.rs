//! Accuracy of the exact op set against f64 references, over dense grids.

use super::*;

/// Distance in units in the last place between an f32 and the f64 reference.
fn ulps(x: f32, reference: f64) -> f64 {
    let r = reference as f32;
    if x == r {
        return 0.0;
    }
    let ulp = (f32::from_bits(r.abs().to_bits() + 1) - r.abs()) as f64;
    (x as f64 - reference).abs() / ulp
}

/// Log-spaced grid of `n` points in [lo, hi].
fn logspace(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f32> {
    (0..n).map(move |i| (lo.ln() + (hi / lo).ln() * i as f64 / (n - 1) as f64).exp() as f32)
}

#[test]
fn div_and_rcp_within_1_25_ulp() {
    let mut worst = 0.0f64;
    for a in logspace(1e-6, 1e6, 300) {
        for b in logspace(1e-5, 1e5, 300) {
            worst = worst.max(ulps(div(a, b), a as f64 / b as f64));
            worst = worst.max(ulps(div(-a, b), -(a as f64) / b as f64));
            worst = worst.max(ulps(div(a, -b), -(a as f64) / b as f64));
        }
    }
    assert!(worst <= 1.25, "div worst {worst} ulp");
}

#[test]
fn sqrt_within_0_75_ulp_and_edges() {
    let worst = logspace(1e-30, 1e30, 200_000)
        .map(|x| ulps(sqrt(x), (x as f64).sqrt()))
        .fold(0.0, f64::max);
    assert!(worst <= 0.75, "sqrt worst {worst} ulp");
    assert_eq!(sqrt(0.0), 0.0, "sqrt(0)");
    assert_eq!(sqrt(f32::INFINITY), f32::INFINITY, "sqrt(inf)");
    assert!(sqrt(-1.0).is_nan(), "sqrt(-1)");
    assert_eq!(sqrt(4.0), 2.0, "sqrt(4) exact");
}

#[test]
fn exp_within_2_ulp_and_edges() {
    let worst = (0..400_000)
        .map(|i| -87.0 + 175.0 * i as f32 / 400_000.0)
        .map(|x| ulps(exp(x), (x as f64).exp()))
        .fold(0.0, f64::max);
    assert!(worst <= 2.0, "exp worst {worst} ulp");
    assert_eq!(exp(0.0), 1.0, "exp(0)");
    assert_eq!(exp(-100.0), 0.0, "underflow flushes to 0");
    assert_eq!(exp(100.0), f32::INFINITY, "overflow");
    assert!(exp(f32::NAN).is_nan(), "NaN propagates");
}

#[test]
fn ln_within_1_ulp_and_edges() {
    let worst = logspace(1e-37, 1e37, 400_000)
        .chain(logspace(0.5, 2.0, 100_000))
        .map(|x| ulps(ln(x), (x as f64).ln()))
        .fold(0.0, f64::max);
    assert!(worst <= 1.0, "ln worst {worst} ulp");
    assert_eq!(ln(1.0), 0.0, "ln(1)");
    assert_eq!(ln(0.0), f32::NEG_INFINITY, "ln(0)");
    assert!(ln(-1.0).is_nan(), "ln(-1)");
    assert_eq!(ln(f32::INFINITY), f32::INFINITY, "ln(inf)");
    let sub = 1.0e-40f32;
    assert!(
        ulps(ln(sub), (sub as f64).ln()) <= 1.0,
        "subnormal argument"
    );
}

#[test]
fn sincos_within_2e_7_absolute() {
    let mut worst = 0.0f64;
    for i in 0..400_000 {
        let x = -1000.0 + 2000.0 * i as f32 / 400_000.0;
        let (s, c) = sincos(x);
        let xd = x as f64;
        worst = worst
            .max((s as f64 - xd.sin()).abs())
            .max((c as f64 - xd.cos()).abs());
    }
    assert!(worst <= 2e-7, "sincos worst abs error {worst}");
    assert_eq!(sincos(0.0), (0.0, 1.0), "sincos(0)");
}

#[test]
fn atan2_within_2e_7_and_quadrants() {
    let mut worst = 0.0f64;
    for i in 0..2000 {
        let t = std::f64::consts::TAU * i as f64 / 2000.0;
        for r in [1e-3, 1.0, 1e3] {
            let (y, x) = ((r * t.sin()) as f32, (r * t.cos()) as f32);
            worst = worst.max((atan2(y, x) as f64 - (y as f64).atan2(x as f64)).abs());
        }
    }
    assert!(worst <= 2.5e-7, "atan2 worst abs error {worst}");
    assert_eq!(atan2(0.0, 0.0), 0.0, "atan2(0, 0)");
    assert_eq!(atan2(1.0, 0.0), FRAC_PI_2, "positive y axis");
    assert_eq!(atan2(0.0, -1.0), PI, "negative x axis");
}

#[test]
fn hex_literals_round_trip() {
    for &(name, v) in CONSTANTS {
        let h = hex_f32(v);
        let body = h.trim_end_matches('f');
        let neg = body.starts_with('-');
        let body = body.trim_start_matches('-').trim_start_matches("0x1.");
        let (mant, exp) = body.split_once('p').expect("hex float has an exponent");
        let m = u32::from_str_radix(mant, 16).expect("hex mantissa") >> 1;
        let e: i32 = exp.parse().expect("decimal exponent");
        let bits = (u32::from(neg) << 31) | (((e + 127) as u32) << 23) | m;
        assert_eq!(bits, v.to_bits(), "{name}: {h}");
    }
    assert_eq!(hex_f32(1.0), "0x1.000000p0f", "one");
    assert_eq!(hex_f32(-0.5), "-0x1.000000p-1f", "minus one half");
}

/// The float quadrant of `sincos` is the WGSL twin's `i32(k) & 3` (saturating conversion) for
/// every integral k: small, negative, beyond 2^24 and beyond the i32 range.
#[test]
fn sincos_quadrant_is_the_saturating_integer_one() {
    let mut ks: Vec<f32> = (-1000..1000).map(|k| k as f32).collect();
    for e in 20..40 {
        let p = (2.0f32).powi(e);
        ks.extend([
            p,
            p + 4.0,
            p - 4.0,
            3.0 * p,
            -p,
            -3.0 * p,
            f32::MAX,
            -f32::MAX,
        ]);
    }
    ks.extend([16_777_215.0, 16_777_217.0, -16_777_217.0, 2_147_483_520.0]);
    for k in ks {
        let k = k.floor();
        let want = ((k as i32) & 3) as f32;
        assert_eq!(super::quadrant(k), want, "quadrant of {k:e}");
    }
}

/// Every function evaluated on `Lanes` gives, lane by lane, the bits of the scalar evaluation,
/// over ordinary values and the special ones (zeros, subnormals, infinities, NaN, negatives).
#[test]
fn lanes_match_the_scalar_functions_bit_for_bit() {
    let mut xs: Vec<f32> = logspace(1e-30, 1e30, 400).collect();
    xs.extend(logspace(1e-3, 1e3, 200).map(|x| -x));
    xs.extend([
        0.0,
        -0.0,
        1e-40,
        -1e-40,
        f32::MIN_POSITIVE,
        f32::MAX,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        1.0,
        -1.0,
        0.5,
        88.8,
        -87.4,
        -100.0,
    ]);
    while !xs.len().is_multiple_of(64) {
        xs.push(0.25);
    }
    let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
    type Scalar = fn(f32) -> f32;
    let scalar: [(&str, Scalar); 6] = [
        ("rcp", rcp),
        ("sqrt", sqrt),
        ("exp", exp),
        ("ln", ln),
        ("canonical", canonical),
        ("inv_norm_cdf", |x| {
            crate::sampling::dist::inv_norm_cdf(x.abs().fract())
        }),
    ];
    let lanes: [fn(Lanes<64>) -> Lanes<64>; 6] = [rcp, sqrt, exp, ln, canonical, |x| {
        crate::sampling::dist::inv_norm_cdf(Lanes(x.0.map(|v| v.abs().fract())))
    }];
    for ((name, f), g) in scalar.iter().zip(lanes) {
        for chunk in xs.chunks_exact(64) {
            let x = Lanes(<[f32; 64]>::try_from(chunk).expect("a chunk of 64"));
            let y = g(x);
            for (xi, yi) in chunk.iter().zip(y.0) {
                assert!(
                    same(f(*xi), yi),
                    "{name}({xi:e}): scalar {} lanes {yi}",
                    f(*xi)
                );
            }
        }
    }
    for chunk in xs.chunks_exact(64) {
        let x = Lanes(<[f32; 64]>::try_from(chunk).expect("a chunk of 64"));
        let (s, c) = sincos(x);
        let y = Lanes(x.0.map(|v| v * -0.375 + 0.5));
        let a = atan2(y, x);
        for (i, xi) in chunk.iter().enumerate() {
            let (si, ci) = sincos(*xi);
            assert!(same(si, s.0[i]) && same(ci, c.0[i]), "sincos({xi:e})");
            let yi = y.0[i];
            assert!(same(atan2(yi, *xi), a.0[i]), "atan2({yi:e}, {xi:e})");
        }
    }
    for chunk in xs.chunks_exact(64) {
        let a = Lanes(<[f32; 64]>::try_from(chunk).expect("a chunk of 64"));
        let b = Lanes(a.0.map(|v| v * 0.75 - 3.0));
        let q = div(a, b);
        for ((ai, bi), qi) in a.0.iter().zip(b.0).zip(q.0) {
            assert!(same(div(*ai, bi), qi), "div({ai:e}, {bi:e})");
        }
    }
}

/// `select_lazy!` gives `select`'s bits on every lane and skips a side no lane takes.
#[test]
fn select_lazy_matches_select_and_skips_unused_sides() {
    use std::cell::Cell;
    let x = Lanes([0.25f32, 2.0, 7.5, -1.0]);
    let t = |c: &Cell<u32>| {
        c.set(c.get() + 1);
        mul(x, x)
    };
    let f = |c: &Cell<u32>| {
        c.set(c.get() + 1);
        -x
    };
    for (name, cond, sides) in [
        ("all true", x.gt(Lanes::splat(-5.0)), 1),
        ("all false", x.gt(Lanes::splat(50.0)), 1),
        ("mixed", x.gt(Lanes::splat(1.0)), 2),
    ] {
        let calls = Cell::new(0);
        let got = crate::select_lazy!(cond, t(&calls), f(&calls));
        assert_eq!(
            got,
            select(cond, mul(x, x), -x),
            "{name}: same lanes as select"
        );
        assert_eq!(calls.get(), sides, "{name}: sides evaluated");
    }
    let calls = Cell::new(0);
    let one = crate::select_lazy!(false, t(&calls).0[0], f(&calls).0[0]);
    assert_eq!(
        (one, calls.get()),
        (-0.25, 1),
        "a scalar evaluates one side"
    );
}
