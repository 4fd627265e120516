//! The reduction of one statistics column over a block of samples, defined once for both
//! backends: `shaders/reduce.wgsl` runs these f32 operations in this fixed tree on the device,
//! where the records lie, and the host runs them on its own records, so a GPU run that reads
//! back only the block sums and a CPU run give the same bits (statistics version 2).
//!
//! A block is split in tiles of [`TILE`] samples. In a tile, lane `l` of [`LANES`] sums the
//! deviations of its samples `l, l + LANES, ...` in order, and the lanes are added by a halving
//! tree; the tiles of a block are re-centred on the block's shift and added by the same tree.
//! A deviation is from the tile's first finite value (so the sum of squares does not cancel).
//! Every intermediate is flushed (a subnormal becomes +0: a GPU may flush them), and products
//! go through [`mul`] (a contraction barrier on the device). The extremes are exact, on order
//! keys. Accuracy: each sum carries at most about 21 roundings of 2^-24 relative (8 rows, 8 lane
//! levels, 5 tile levels), a few 1e-6 of the spread, well under the sampling error of a block.

use crate::exact::mul;

/// The statistics contract recorded in every summary (v1: f64 moments of 2048-sample
/// sub-blocks merged by Chan's formula, on the host only).
pub const STATISTICS_CONTRACT: &str = "tiles-2048-f32-tree/v2";

/// Samples per tile (a workgroup on the device, a statistics task on the host).
pub const TILE: usize = 2048;
/// Lanes of a tile (the workgroup size).
pub const LANES: usize = 256;
/// Most tiles in a block (a 65 536-sample block).
pub const BLOCK_TILES: usize = 32;
/// Words of [`ColumnSums::to_words`].
pub const COLUMN_WORDS: usize = 10;

/// +0 for a subnormal or zero, the value otherwise (on the bits: a GPU may flush in compares).
#[inline(always)]
pub fn flush(x: f32) -> f32 {
    if x.to_bits() & 0x7F80_0000 == 0 {
        0.0
    } else {
        x
    }
}

/// A u32 whose unsigned order is the order of the f32 `bits` (-0 before +0).
#[inline(always)]
pub fn order_key(bits: u32) -> u32 {
    if bits & 0x8000_0000 != 0 {
        !bits
    } else {
        bits | 0x8000_0000
    }
}

/// The f32 of an [`order_key`].
pub fn from_key(key: u32) -> f32 {
    f32::from_bits(if key & 0x8000_0000 != 0 {
        key & 0x7FFF_FFFF
    } else {
        !key
    })
}

/// The sums of one column over a tile or a block: counts of the valid samples' finite, NaN and
/// infinite values, the shift and the sums of the deviations from it and of their squares, and
/// the extremes as (order key, position in the block), the first position on ties.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSums {
    pub n: u32,
    pub nan: u32,
    pub inf: u32,
    pub shift: f32,
    pub s1: f32,
    pub s2: f32,
    pub min: (u32, u32),
    pub max: (u32, u32),
}

impl ColumnSums {
    /// No value: the extremes are sentinels no finite value's key equals.
    pub const EMPTY: Self = Self {
        n: 0,
        nan: 0,
        inf: 0,
        shift: 0.0,
        s1: 0.0,
        s2: 0.0,
        min: (u32::MAX, u32::MAX),
        max: (0, u32::MAX),
    };

    /// The sums as the words the device writes.
    pub fn to_words(&self) -> [u32; COLUMN_WORDS] {
        [
            self.n,
            self.nan,
            self.inf,
            self.shift.to_bits(),
            self.s1.to_bits(),
            self.s2.to_bits(),
            self.min.0,
            self.min.1,
            self.max.0,
            self.max.1,
        ]
    }

    /// The sums [`Self::to_words`] wrote.
    pub fn from_words(w: &[u32]) -> Self {
        Self {
            n: w[0],
            nan: w[1],
            inf: w[2],
            shift: f32::from_bits(w[3]),
            s1: f32::from_bits(w[4]),
            s2: f32::from_bits(w[5]),
            min: (w[6], w[7]),
            max: (w[8], w[9]),
        }
    }

    /// The smallest and largest finite value and their positions, if any.
    pub fn extremes(&self) -> Option<((f32, u32), (f32, u32))> {
        (self.n > 0).then(|| {
            (
                (from_key(self.min.0), self.min.1),
                (from_key(self.max.0), self.max.1),
            )
        })
    }
}

/// Adds the upper half of `a` to the lower half until one value is left (the device's tree).
#[inline(always)]
fn halve<const N: usize>(a: &mut [f32; N]) -> f32 {
    let mut h = N / 2;
    while h > 0 {
        for l in 0..h {
            a[l] = flush(a[l] + a[l + h]);
        }
        h /= 2;
    }
    a[0]
}

/// How many of the positions `0..len` satisfy `pred` (a loop that vectorizes).
#[inline(always)]
fn count(len: usize, pred: impl Fn(usize) -> bool) -> u32 {
    (0..len).filter(|&p| pred(p)).count() as u32
}

/// The sums of one column over a tile: `x[p]` is the value of the tile's sample `p` (at most
/// [`TILE`] of them), counted where `valid[p]`; `base` is the tile's first position in its block.
/// Each count and extreme is its own pass (loops that vectorize; the order cannot matter).
#[inline(always)]
pub fn tile(x: &[f32], valid: &[bool], base: u32) -> ColumnSums {
    debug_assert!(
        x.len() <= TILE && valid.len() == x.len(),
        "a tile's values and flags"
    );
    let bits: &[u32] = bytemuck::cast_slice(x);
    let special = |b: u32| b & 0x7F80_0000 == 0x7F80_0000;
    let counted = |p: usize| valid[p] && !special(bits[p]);
    let mut s = ColumnSums::EMPTY;
    s.n = count(x.len(), counted);
    s.nan = count(x.len(), |p| {
        valid[p] && special(bits[p]) && bits[p] & 0x007F_FFFF != 0
    });
    s.inf = count(x.len(), |p| {
        valid[p] && special(bits[p]) && bits[p] & 0x007F_FFFF == 0
    });
    if s.n == 0 {
        return s;
    }
    let key = |p: usize| order_key(bits[p]);
    let lo = (0..x.len())
        .map(|p| if counted(p) { key(p) } else { u32::MAX })
        .fold(u32::MAX, u32::min);
    let hi = (0..x.len())
        .map(|p| if counted(p) { key(p) } else { 0 })
        .fold(0, u32::max);
    let at = |k: u32| {
        let p = (0..x.len()).position(|p| counted(p) && key(p) == k);
        base + p.expect("invariant: the extreme is one of the values") as u32
    };
    s.min = (lo, at(lo));
    s.max = (hi, at(hi));
    let first = (0..x.len()).position(counted).expect("invariant: n > 0");
    let c = flush(x[first]);
    let (mut a1, mut a2) = ([0.0f32; LANES], [0.0f32; LANES]);
    for (row, (xs, ok)) in x.chunks(LANES).zip(valid.chunks(LANES)).enumerate() {
        debug_assert!(row < TILE / LANES, "at most {} rows", TILE / LANES);
        for l in 0..xs.len() {
            let v = xs[l];
            let d = if ok[l] && !special(v.to_bits()) {
                flush(flush(v) - c)
            } else {
                0.0
            };
            a1[l] = flush(a1[l] + d);
            a2[l] = flush(a2[l] + flush(mul(d, d)));
        }
    }
    s.shift = c;
    s.s1 = halve(&mut a1);
    s.s2 = halve(&mut a2);
    s
}

/// The sums of a block from those of its tiles, in order (at most [`BLOCK_TILES`]): each tile's
/// sums re-centred on the shift of the first tile with a value, `S1 + n d` and
/// `S2 + d (2 S1 + n d)` with `d` the difference of the shifts, then the halving tree.
pub fn combine(tiles: &[ColumnSums]) -> ColumnSums {
    assert!(
        tiles.len() <= BLOCK_TILES,
        "{} tiles in a block",
        tiles.len()
    );
    let mut s = ColumnSums::EMPTY;
    for t in tiles {
        s.nan += t.nan;
        s.inf += t.inf;
    }
    let Some(lead) = tiles.iter().find(|t| t.n > 0) else {
        return s;
    };
    let c = lead.shift;
    let (mut a1, mut a2) = ([0.0f32; BLOCK_TILES], [0.0f32; BLOCK_TILES]);
    for (i, t) in tiles.iter().enumerate().filter(|(_, t)| t.n > 0) {
        let d = flush(t.shift - c);
        let nd = flush(mul(t.n as f32, d));
        a1[i] = flush(t.s1 + nd);
        a2[i] = flush(t.s2 + flush(mul(d, flush(flush(t.s1 + t.s1) + nd))));
        s.n += t.n;
        if t.min.0 < s.min.0 {
            s.min = t.min;
        }
        if t.max.0 > s.max.0 {
            s.max = t.max;
        }
    }
    s.shift = c;
    s.s1 = halve(&mut a1);
    s.s2 = halve(&mut a2);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An f64 reference of the mean and the sum of squared deviations.
    fn reference(x: &[f32]) -> (f64, f64) {
        let v: Vec<f64> = x.iter().map(|&v| f64::from(v)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        (mean, v.iter().map(|y| (y - mean).powi(2)).sum())
    }

    fn block_of(x: &[f32], valid: &[bool]) -> ColumnSums {
        let tiles: Vec<ColumnSums> = x
            .chunks(TILE)
            .zip(valid.chunks(TILE))
            .enumerate()
            .map(|(t, (xs, vs))| tile(xs, vs, (t * TILE) as u32))
            .collect();
        combine(&tiles)
    }

    #[test]
    fn order_keys_sort_as_the_floats_and_round_trip() {
        let xs = [f32::MIN, -1.5, -1e-40, -0.0, 0.0, 1e-40, 1.0, f32::MAX];
        for w in xs.windows(2) {
            assert!(
                order_key(w[0].to_bits()) < order_key(w[1].to_bits()),
                "{w:?}"
            );
        }
        for x in xs {
            assert_eq!(from_key(order_key(x.to_bits())).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn a_block_of_sums_gives_the_mean_and_spread_of_an_f64_reference() {
        // 40 000 values around 1000 (|mean| >> sd: the shift keeps the squares from cancelling).
        let x: Vec<f32> = (0..40_000u32)
            .map(|i| 1000.0 + ((i.wrapping_mul(2_654_435_761) >> 8) as f32 / 16_777_216.0 - 0.5))
            .collect();
        let valid = vec![true; x.len()];
        let s = block_of(&x, &valid);
        let (mean, m2) = reference(&x);
        let n = f64::from(s.n);
        let got_mean = f64::from(s.shift) + f64::from(s.s1) / n;
        let got_m2 = f64::from(s.s2) - f64::from(s.s1) * (f64::from(s.s1) / n);
        assert_eq!(s.n, 40_000, "every value counted");
        let sd = (m2 / n).sqrt();
        assert!(
            (got_mean - mean).abs() < 1e-5 * sd,
            "mean {got_mean} vs {mean}"
        );
        assert!((got_m2 / m2 - 1.0).abs() < 1e-5, "m2 {got_m2} vs {m2}");
    }

    #[test]
    fn invalid_and_non_finite_values_are_counted_apart_and_extremes_take_the_first_position() {
        let mut x: Vec<f32> = (0..5000).map(|i| (i % 7) as f32).collect();
        let mut valid = vec![true; x.len()];
        x[3] = f32::NAN;
        x[2500] = f32::INFINITY;
        x[4000] = -100.0;
        valid[4000] = false;
        x[0] = f32::NEG_INFINITY;
        valid[1] = false;
        let s = block_of(&x, &valid);
        assert_eq!((s.nan, s.inf), (1, 2), "NaN and infinities");
        assert_eq!(s.n, 5000 - 3 - 2, "finite valid values");
        let ((lo, lo_at), (hi, hi_at)) = s.extremes().expect("values");
        // The first finite valid value 0 is at position 7 (0, 1 and 3 are out); 6 first at 6.
        assert_eq!((lo, lo_at, hi, hi_at), (0.0, 7, 6.0, 6), "extremes");
        assert_eq!(
            s.shift, 2.0,
            "the shift is the first finite valid value (position 2)"
        );
    }

    #[test]
    fn subnormals_count_as_values_but_add_as_zero() {
        let x = [1e-40f32, 3.0, -2e-39];
        let s = tile(&x, &[true; 3], 0);
        assert_eq!(s.n, 3);
        assert_eq!(s.shift, 0.0, "a subnormal shift is flushed");
        assert_eq!((s.s1, s.s2), (3.0, 9.0), "the subnormals add nothing");
        assert_eq!(s.extremes().map(|e| (e.0.1, e.1.1)), Some((2, 1)));
    }

    #[test]
    fn an_empty_block_has_no_extremes_and_zero_sums() {
        let s = block_of(&[f32::NAN; 10], &[true; 10]);
        assert_eq!((s.n, s.nan, s.s1, s.s2), (0, 10, 0.0, 0.0));
        assert_eq!(s.extremes(), None);
        let w = s.to_words();
        assert_eq!(ColumnSums::from_words(&w), s, "words round trip");
    }
}
