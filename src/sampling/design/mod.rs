//! Sampling designs: how the point of each sample in the unit cube is made before the inverse
//! CDFs. Monte Carlo takes each input's Philox word as it is; a Latin hypercube visits each of
//! the `n` strata of every input once, in a keyed random order; a scrambled Sobol' sequence
//! takes its point from the sequence. Every design hands the transforms of `super::dist` the
//! same thing, a tail mass and a side, so the marginals, the copula and the tail refinement
//! are the same for all of them.
//!
//! A design is a table of `u32` words, built once on the host ([`table`]) and read by both
//! twins (WGSL: `shaders/design.wgsl`, storage binding 4): a header, then per input slot four
//! key words, then (Sobol') 32 direction numbers. Sample `i`'s point depends on the table and
//! `i` only, so blocks, shards and backends cut the index range anywhere without moving a point.

use crate::sampling::philox::{draw, key_of_seed};

/// Design codes shared with WGSL (`DESIGN_*` in the prelude).
pub const DESIGN_MC: u32 = 0;
pub const DESIGN_LHS: u32 = 1;
pub const DESIGN_SOBOL: u32 = 2;

/// Counter word 3 of the design's keys: the replicate's stream with bit 30 set (the inputs
/// draw from streams below 2^30, their refinements from those with bit 31 set).
pub const DESIGN_STREAM: u32 = 1 << 30;
/// Words of the table header: code, `n`, Feistel half width, `1/n` (f32 bits), slots.
pub const HEADER: usize = 8;
/// Key words per input slot.
pub const KEY_WORDS: usize = 4;
/// Direction numbers per Sobol' dimension: points have 32 bits, the refinement adds the rest.
pub const SOBOL_BITS: usize = 32;
/// Most samples of an `lhs` or `sobol` design: the sample index is one 32-bit word.
pub const MAX_DESIGN_SAMPLES: u64 = 1 << 31;

/// Dimensions with embedded direction numbers: dimension 1 (van der Corput) and the first 63
/// rows of Joe and Kuo's new-joe-kuo-6.21201 table (`joe_kuo_64.txt`, same columns).
pub const MAX_SOBOL_DIMS: usize = 64;
const JOE_KUO: &str = include_str!("joe_kuo_64.txt");

/// How a study places its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Design {
    /// Independent draws (Monte Carlo).
    #[default]
    Mc,
    /// Latin hypercube of the study's sample count.
    Lhs,
    /// Sobol' sequence with a nested uniform (Owen-type) scramble.
    Sobol,
}

impl Design {
    /// The name of the design in a study file and summary.json.
    pub fn name(self) -> &'static str {
        match self {
            Design::Mc => "mc",
            Design::Lhs => "lhs",
            Design::Sobol => "sobol",
        }
    }

    /// The design of a study-file name.
    pub fn parse(s: &str) -> Option<Self> {
        [Design::Mc, Design::Lhs, Design::Sobol]
            .into_iter()
            .find(|d| d.name() == s)
    }

    fn code(self) -> u32 {
        match self {
            Design::Mc => DESIGN_MC,
            Design::Lhs => DESIGN_LHS,
            Design::Sobol => DESIGN_SOBOL,
        }
    }
}

/// The table of `design` for `n` samples of a study with Philox key `key`, in replicate
/// `stream`. `dims[slot]` is the Sobol' dimension of each input slot (`None` for an input that
/// is not drawn: it takes no dimension, so the leading dimensions go to the dispersed inputs).
/// The keys of slot `s` are the words of counter `(s, 0, 0, stream | DESIGN_STREAM)`.
pub fn table(
    design: Design,
    n: u64,
    key: [u32; 2],
    stream: u32,
    dims: &[Option<usize>],
) -> Vec<u32> {
    let slots = dims.len();
    let mut t = vec![0u32; HEADER];
    t[0] = design.code();
    if design == Design::Mc {
        return t;
    }
    let n32 = u32::try_from(n).expect("invariant: the study bounds designed runs by 2^31");
    t[1] = n32;
    t[2] = feistel_half_bits(n32);
    t[3] = ((1.0 / n as f64) as f32).to_bits();
    t[4] = slots as u32;
    for s in 0..slots {
        t.extend(draw(key, s as u64, 0, stream | DESIGN_STREAM));
    }
    if design == Design::Sobol {
        for d in dims {
            t.extend(d.map_or([0; SOBOL_BITS], directions));
        }
    }
    t
}

/// [`table`] of a study seed.
pub fn table_of_seed(
    design: Design,
    n: u64,
    seed: u64,
    stream: u32,
    dims: &[Option<usize>],
) -> Vec<u32> {
    table(design, n, key_of_seed(seed), stream, dims)
}

/// Half the bit width of the Feistel domain of `n` strata: the smallest `h >= 1` with
/// `4^h >= n`, so the domain holds fewer than `4 n` values and a cycle walk takes fewer than
/// four rounds on average.
fn feistel_half_bits(n: u32) -> u32 {
    let bits = 32 - n.saturating_sub(1).leading_zeros();
    bits.div_ceil(2).max(1)
}

/// The 32 direction numbers of Sobol' dimension `dim` (0-based: 0 is van der Corput), from the
/// primitive polynomial and initial numbers `m` of its Joe-Kuo row: `v_k = m_k 2^(31-k)` for
/// `k < s`, then the recurrence of the polynomial's coefficients `a`.
pub fn directions(dim: usize) -> [u32; SOBOL_BITS] {
    let mut v = [0u32; SOBOL_BITS];
    if dim == 0 {
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (31 - k);
        }
        return v;
    }
    let row: Vec<u32> = JOE_KUO
        .lines()
        .nth(dim)
        .expect("invariant: the study bounds the dimensions by MAX_SOBOL_DIMS")
        .split_whitespace()
        .map(|x| x.parse().expect("invariant: the embedded table is numeric"))
        .collect();
    let (s, a, m) = (row[1] as usize, row[2], &row[3..]);
    for k in 0..SOBOL_BITS {
        v[k] = if k < s {
            m[k] << (31 - k)
        } else {
            let mut x = v[k - s] ^ (v[k - s] >> s);
            for l in 1..s {
                if (a >> (s - 1 - l)) & 1 != 0 {
                    x ^= v[k - l];
                }
            }
            x
        };
    }
    v
}

/// Point `i` of the plain (unscrambled) Sobol' sequence in one dimension, as a 32-bit binary
/// fraction: the XOR of the direction numbers at the set bits of the Gray code `i ^ (i >> 1)`
/// (the order of scipy's `Sobol`), over all 32 bits without a branch, so that lanes vectorize.
#[inline(always)]
pub fn sobol_unit(i: u32, v: &[u32]) -> u32 {
    let g = i ^ (i >> 1);
    let mut x = 0;
    for (k, vk) in v.iter().enumerate().take(SOBOL_BITS) {
        x ^= vk & 0u32.wrapping_sub((g >> k) & 1);
    }
    x
}

/// A nested uniform scramble of the binary fraction `x` under `seed` (Burley 2020: the
/// Laine-Karras permutation on the reversed bits). Each output bit depends on the bits above
/// it only, and the map is a bijection, so every elementary interval of a net keeps its count.
#[inline(always)]
pub fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut y = x.reverse_bits().wrapping_add(seed);
    y ^= y.wrapping_mul(0x6c50_b47c);
    y ^= y.wrapping_mul(0xb82f_1e52);
    y ^= y.wrapping_mul(0xc7af_e638);
    y ^= y.wrapping_mul(0x8d22_f6e6);
    y.reverse_bits()
}

/// The word of the tail-mass transforms (`super::philox::tail_mass`) whose cell is that of the
/// binary fraction `v`: the side bit, then the distance to the nearer end (`v` itself below
/// 1/2, its complement above).
#[inline(always)]
pub fn fold(v: u32) -> u32 {
    v ^ (0u32.wrapping_sub(v >> 31) >> 1)
}

/// A 32-bit mixing function (Wellons' lowbias32): the round function of the permutation.
#[inline(always)]
fn mix32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// A keyed permutation of `[0, 4^h)`: four rounds of a balanced Feistel network on `h`-bit
/// halves, round `r` keyed by `keys[r]`.
#[inline(always)]
fn feistel(x: u32, h: u32, keys: &[u32]) -> u32 {
    let mask = (1u32 << h) - 1;
    let (mut l, mut r) = (x >> h, x & mask);
    for &k in &keys[..KEY_WORDS] {
        let f = mix32(r ^ k) & mask;
        (l, r) = (r, l ^ f);
    }
    (l << h) | r
}

/// The stratum of sample `i < n` in one input: the keyed permutation of `[0, 4^h)` applied
/// until it lands in `[0, n)` (cycle walking), a bijection on `[0, n)`. An index past the
/// design (a padding lane) walks from `i mod n`: a walk from outside `[0, n)` need not end.
#[inline(always)]
pub fn stratum(i: u32, n: u32, h: u32, keys: &[u32]) -> u32 {
    let i = if i < n { i } else { i % n };
    let mut x = feistel(i, h, keys);
    while x >= n {
        x = feistel(x, h, keys);
    }
    x
}

/// An integer below 2^31 as f32, rounded once, through conversions that are exact.
#[inline(always)]
fn index_f32(s: u32) -> f32 {
    use crate::exact::consts::TWO_P16;
    ((s >> 16) as i32 as f32) * TWO_P16 + (s & 0xFFFF) as i32 as f32
}

/// The tail mass and side of stratum `s` of `n` (`1/n` = `inv_n`) with the jitter of tail
/// mass `t` and side `upper`. The stratum is counted from the nearer end of the unit interval
/// (`sp`), and the jitter from the stratum's outer edge, so that in the outermost strata the
/// jitter's fine tail resolves the input's. The middle stratum of an odd `n` folds in two like
/// the unit interval, and takes its side from the jitter. Both candidate positions are computed
/// and one selected, without a branch.
#[inline(always)]
pub fn stratify(s: u32, n: u32, inv_n: f32, t: f32, upper: bool) -> (f32, bool) {
    let m = n - 1 - s;
    let (lower, middle) = (s < m, s == m);
    let sp = index_f32(s.min(m));
    let (near, far) = (sp + t, (sp + 1.0) - t);
    let base = if middle || lower != upper { near } else { far };
    let tail = base * inv_n;
    let side = if middle { upper } else { !lower };
    (if tail > 0.5 { 0.5 } else { tail }, side)
}

/// The word that replaces Philox word `w` of input `slot` of sample `i` in `design` (a
/// [`table`]): a Sobol' point's [`fold`]; the word itself otherwise (the jitter of a Latin
/// hypercube).
#[inline(always)]
pub fn design_word(design: &[u32], i: u32, slot: u32, w: u32) -> u32 {
    if design[0] != DESIGN_SOBOL {
        return w;
    }
    let slots = design[4] as usize;
    let key = design[HEADER + KEY_WORDS * slot as usize];
    let v = HEADER + KEY_WORDS * slots + SOBOL_BITS * slot as usize;
    fold(owen_scramble(
        sobol_unit(i, &design[v..v + SOBOL_BITS]),
        key,
    ))
}

/// The tail mass and side of input `slot` of sample `i` from those of its word: the stratum's
/// in a Latin hypercube, unchanged otherwise.
#[inline(always)]
pub fn design_tail(design: &[u32], i: u32, slot: u32, t: f32, upper: bool) -> (f32, bool) {
    if design[0] != DESIGN_LHS {
        return (t, upper);
    }
    let k = HEADER + KEY_WORDS * slot as usize;
    let s = stratum(i, design[1], design[2], &design[k..k + KEY_WORDS]);
    stratify(s, design[1], f32::from_bits(design[3]), t, upper)
}

/// [`design_word`] of the `N` samples from `first` in place of their words `w` (lanes).
#[inline(always)]
pub fn design_words_lanes<const N: usize>(design: &[u32], first: u32, slot: u32, w: &mut [u32; N]) {
    if design[0] != DESIGN_SOBOL {
        return;
    }
    for (l, wl) in w.iter_mut().enumerate() {
        *wl = design_word(design, first.wrapping_add(l as u32), slot, *wl);
    }
}

/// [`design_tail`] of the `N` samples from `first` (lanes; `upper` as all-ones masks). The
/// cycle walks run side by side until every lane is in range, each lane's walk the same as
/// alone.
#[inline(always)]
pub fn design_tails_lanes<const N: usize>(
    design: &[u32],
    first: u32,
    slot: u32,
    t: &mut [f32; N],
    upper: &mut [u32; N],
) {
    if design[0] != DESIGN_LHS {
        return;
    }
    let (n, h, inv_n) = (design[1], design[2], f32::from_bits(design[3]));
    let k = HEADER + KEY_WORDS * slot as usize;
    let keys = &design[k..k + KEY_WORDS];
    let index = |l: usize| first.wrapping_add(l as u32);
    let mut x: [u32; N] = if u64::from(first) + N as u64 <= u64::from(n) {
        std::array::from_fn(|l| feistel(index(l), h, keys))
    } else {
        std::array::from_fn(|l| feistel(index(l) % n, h, keys))
    };
    while x.iter().fold(false, |any, &x| any | (x >= n)) {
        for xl in &mut x {
            let y = feistel(*xl, h, keys);
            *xl = if *xl >= n { y } else { *xl };
        }
    }
    for ((s, tl), ul) in x.iter().zip(t.iter_mut()).zip(upper.iter_mut()) {
        let (ts, us) = stratify(*s, n, inv_n, *tl, *ul != 0);
        (*tl, *ul) = (ts, if us { u32::MAX } else { 0 });
    }
}

#[cfg(test)]
mod tests;
