use super::*;
use crate::sampling::philox::{is_upper, tail_mass};

/// `scipy.stats.qmc.Sobol(64, scramble=False, bits=32)`: point `i` times 2^32 in dimensions
/// 0, 1, 2, 5, 12, 13, 40 and 63 (scipy 1.17, `random` and `fast_forward`).
const SCIPY_DIMS: [usize; 8] = [0, 1, 2, 5, 12, 13, 40, 63];
const SCIPY_POINTS: [(u32, [u32; 8]); 8] = [
    (1, [2147483648; 8]),
    (
        2,
        [
            3221225472, 1073741824, 1073741824, 3221225472, 1073741824, 1073741824, 1073741824,
            3221225472,
        ],
    ),
    (
        3,
        [
            1073741824, 3221225472, 3221225472, 1073741824, 3221225472, 3221225472, 3221225472,
            1073741824,
        ],
    ),
    (
        5,
        [
            3758096384, 3758096384, 536870912, 2684354560, 3758096384, 536870912, 1610612736,
            2684354560,
        ],
    ),
    (
        100,
        [
            1778384896, 1107296256, 3321888768, 3187671040, 2046820352, 3657433088, 3053453312,
            2785017856,
        ],
    ),
    (
        1000,
        [
            943718400, 415236096, 2227175424, 3896508416, 692060160, 1648361472, 3921674240,
            1916796928,
        ],
    ),
    (
        4095,
        [
            1048576, 4042260480, 1435500544, 338690048, 1584398336, 2232418304, 862978048,
            2377121792,
        ],
    ),
    (
        123456789,
        [
            4191448864, 3403469216, 27513184, 3656567136, 1570447136, 3096593248, 218441632,
            1087637792,
        ],
    ),
];

#[test]
fn plain_sobol_points_equal_scipy() {
    for (i, want) in SCIPY_POINTS {
        for (d, w) in SCIPY_DIMS.iter().zip(want) {
            assert_eq!(
                sobol_unit(i, &directions(*d)),
                w,
                "point {i}, dimension {d}"
            );
        }
    }
    assert_eq!(sobol_unit(0, &directions(7)), 0, "point 0 is the origin");
}

/// The binary fraction `v` as the unit-interval value its folded word draws: `u = t` below
/// 1/2, `1 - t` above (f64, exact for the unrefined cells).
fn unit_of_word(w: u32) -> f64 {
    let t = f64::from(tail_mass(w, 0));
    if is_upper(w) { 1.0 - t } else { t }
}

#[test]
fn folded_word_draws_the_cell_of_the_fraction() {
    for v in [
        1u32 << 20,
        0x7FFF_FFFF,
        0x8000_0000,
        0xC000_1234,
        u32::MAX - (1 << 20),
    ] {
        let u = (f64::from(v) + 0.5) * 2f64.powi(-32);
        let got = unit_of_word(fold(v));
        assert!((got - u).abs() <= 2f64.powi(-25), "v {v:#x}: {got} vs {u}");
        assert_eq!(is_upper(fold(v)), v >= 1 << 31, "side of {v:#x}");
    }
}

/// Scrambled points of the first `2^m` indices in dimensions `a` and `b`.
fn scrambled(m: u32, a: usize, b: usize, seeds: [u32; 2]) -> Vec<(u32, u32)> {
    let (va, vb) = (directions(a), directions(b));
    (0..1u32 << m)
        .map(|i| {
            (
                owen_scramble(sobol_unit(i, &va), seeds[0]),
                owen_scramble(sobol_unit(i, &vb), seeds[1]),
            )
        })
        .collect()
}

/// The leading `bits` bits of `x`.
fn top(x: u32, bits: u32) -> usize {
    (u64::from(x) >> (32 - bits)) as usize
}

#[test]
fn scrambled_sobol_fills_every_elementary_interval_exactly() {
    let m = 12;
    for seeds in [[0x1234_5678, 0x9abc_def0], [7, 11]] {
        let pts = scrambled(m, 0, 1, seeds);
        // Dimensions 0 and 1 form a (0, m, 2)-net: every box of 2^a by 2^(m-a) cells holds one.
        for a in 0..=m {
            let mut seen = vec![0u8; 1 << m];
            for &(x, y) in &pts {
                let cell = (top(x, a) << (m - a)) | top(y, m - a);
                seen[cell] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "seeds {seeds:?}, split {a}");
        }
        // Every dimension alone: each interval of length 2^-m holds one point.
        for d in [2, 5, 13, 63] {
            let v = directions(d);
            let mut seen = vec![0u8; 1 << m];
            for i in 0..1u32 << m {
                seen[(owen_scramble(sobol_unit(i, &v), seeds[1]) >> (32 - m)) as usize] += 1;
            }
            assert!(seen.iter().all(|&c| c == 1), "dimension {d}");
        }
    }
    let a = scrambled(4, 0, 1, [1, 2]);
    let b = scrambled(4, 0, 1, [3, 4]);
    assert_ne!(a, b, "seeds change the points");
}

#[test]
fn strata_are_a_permutation_for_any_count() {
    for n in [1u32, 2, 3, 7, 64, 1000, 4097, 65_537] {
        let h = feistel_half_bits(n);
        assert!(
            1u64 << (2 * h) >= u64::from(n) && (n <= 4 || 1u64 << (2 * h) < 4 * u64::from(n)),
            "n {n}: domain 4^{h}"
        );
        for keys in [[1, 2, 3, 4], [0xdead_beef, 0x0bad_f00d, 5, 0xffff_ffff]] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let s = stratum(i, n, h, &keys);
                assert!(!seen[s as usize], "n {n}: stratum {s} twice");
                seen[s as usize] = true;
            }
            for i in (n..n.saturating_add(64)).chain([u32::MAX]) {
                assert!(
                    stratum(i, n, h, &keys) < n,
                    "n {n}: padding index {i} ends in range"
                );
            }
        }
    }
    let keys = [0x9e37_79b9, 0x7f4a_7c15, 0xf39c_c060, 0x5ced_1df1];
    let moved = (0..1000).filter(|&i| stratum(i, 1000, feistel_half_bits(1000), &keys) != i);
    let moved = moved.count();
    assert!(
        moved > 990,
        "the permutation shuffles: {moved} of 1000 moved"
    );
}

#[test]
fn stratified_draws_lie_in_their_stratum() {
    for n in [1u32, 2, 3, 5, 1000, 1 << 20] {
        let inv_n = (1.0 / f64::from(n)) as f32;
        let strata = [0, n / 3, n / 2, n.saturating_sub(1) / 2, n - 1];
        for s in strata {
            for (t, upper) in [
                (2f32.powi(-60), false),
                (2f32.powi(-60), true),
                (0.25, false),
                (0.5, true),
                (0.37, true),
            ] {
                let (tail, side) = stratify(s, n, inv_n, t, upper);
                assert!(tail > 0.0 && tail <= 0.5, "n {n} s {s}: tail {tail}");
                let u = if side {
                    1.0 - f64::from(tail)
                } else {
                    f64::from(tail)
                };
                let (lo, hi) = (f64::from(s) / f64::from(n), f64::from(s + 1) / f64::from(n));
                let slack = 2f64.powi(-23) * hi;
                assert!(
                    u >= lo - slack && u <= hi + slack,
                    "n {n} s {s} t {t} {upper}: u {u} not in [{lo}, {hi}]"
                );
            }
        }
    }
    // The outermost strata keep the jitter's fine tail: the input reaches far beyond 1/n.
    let (tail, side) = stratify(0, 1000, 1e-3, 2f32.powi(-60), false);
    assert!(!side && f64::from(tail) < 1e-20, "lower end: {tail:e}");
    let (tail, side) = stratify(999, 1000, 1e-3, 2f32.powi(-60), true);
    assert!(side && f64::from(tail) < 1e-20, "upper end: {tail:e}");
}

#[test]
fn table_layout_and_replicates() {
    let dims = [Some(0), None, Some(1)];
    let mc = table(Design::Mc, 100, [1, 2], 0, &dims);
    assert_eq!(mc, vec![0; HEADER], "Monte Carlo carries only its code");
    let lhs = table(Design::Lhs, 100, [1, 2], 0, &dims);
    assert_eq!(lhs.len(), HEADER + KEY_WORDS * 3, "header and keys");
    assert_eq!(
        &lhs[..5],
        &[DESIGN_LHS, 100, 4, (0.01f32).to_bits(), 3],
        "header"
    );
    let sobol = table(Design::Sobol, 100, [1, 2], 0, &dims);
    assert_eq!(
        sobol.len(),
        HEADER + (KEY_WORDS + SOBOL_BITS) * 3,
        "header, keys and directions"
    );
    let v = |slot: usize| &sobol[HEADER + KEY_WORDS * 3 + SOBOL_BITS * slot..][..SOBOL_BITS];
    assert_eq!(v(0), directions(0), "slot 0 is dimension 0");
    assert!(
        v(1).iter().all(|&x| x == 0),
        "a fixed input takes no dimension"
    );
    assert_eq!(
        v(2),
        directions(1),
        "the next dispersed input takes dimension 1"
    );
    let other = table(Design::Sobol, 100, [1, 2], 1, &dims);
    assert_ne!(
        sobol[HEADER..HEADER + 4],
        other[HEADER..HEADER + 4],
        "replicates scramble anew"
    );
    // Point 0 of a plain sequence is a finite draw: its word refines away from the end.
    let plain = fold(0);
    assert!(crate::sampling::philox::needs_refine(plain) && tail_mass(plain, 0) > 0.0);
}

#[test]
fn design_names_round_trip() {
    for d in [Design::Mc, Design::Lhs, Design::Sobol] {
        assert_eq!(Design::parse(d.name()), Some(d), "{}", d.name());
    }
    assert_eq!(Design::parse("qmc"), None, "unknown name");
}
