//! Exact sample quantiles of one output over all samples of a run.
//!
//! The definition is Hyndman and Fan's type 7 (linear interpolation between
//! order statistics, the default of numpy, R and Excel), so reported
//! quantiles can be checked against those tools directly.

use std::sync::Arc;

/// Quantile levels printed in reports: the median, the central 95 % range,
/// and the two-sided 3-sigma range of a normal distribution.
pub const REPORT_QUANTILES: [f64; 5] = [0.00135, 0.025, 0.5, 0.975, 0.99865];

/// Type-7 sample quantiles of `values` at each level in `probs`, by selection (the reference
/// form; a run's f32 values go through [`QuantileStore`]).
///
/// NaN values are excluded (a diverged sample must not shift the
/// quantiles of the rest); infinities are kept as ordinary ordered values.
/// Returns NaN for every level when no non-NaN value remains, and NaN for
/// a level outside `[0, 1]`. `values` is reordered in place (NaN moved to
/// the end, then partially ordered by selection) to avoid a copy of a
/// potentially large column.
pub fn quantiles(values: &mut [f64], probs: &[f64]) -> Vec<f64> {
    let mut len = 0;
    for i in 0..values.len() {
        if !values[i].is_nan() {
            values.swap(len, i);
            len += 1;
        }
    }
    let v = &mut values[..len];
    type7(len, probs, |ranks, out| order_stats(v, ranks, None, out))
}

/// The type-7 quantiles at `probs` of `len` values whose order statistics x(j) and x(j+1)
/// (absent at the top) `stats_of` gives for ascending, distinct ranks j.
fn type7(
    len: usize,
    probs: &[f64],
    stats_of: impl FnOnce(&[usize], &mut [(f64, Option<f64>)]),
) -> Vec<f64> {
    let mut levels: Vec<(usize, f64, usize)> = Vec::new();
    let mut out = vec![f64::NAN; probs.len()];
    for (k, &p) in probs.iter().enumerate() {
        if len > 0 && (0.0..=1.0).contains(&p) {
            let h = (len - 1) as f64 * p;
            let j = h.floor();
            levels.push((j as usize, h - j, k));
        }
    }
    let mut ranks: Vec<usize> = levels.iter().map(|l| l.0).collect();
    ranks.sort_unstable();
    ranks.dedup();
    let mut stats = vec![(f64::NAN, None); ranks.len()];
    stats_of(&ranks, &mut stats);
    for (j, g, k) in levels {
        let (lo, hi) = stats[ranks.binary_search(&j).unwrap_or(0)];
        out[k] = interpolate(lo, hi, g);
    }
    out
}

/// The values of one output kept for its quantiles, up to a capacity, in the chunks they
/// arrived in: the run's statistics tasks hand over their sub-blocks' values, and joining
/// them into one column would be a serial copy of the whole store. Chunks are shared, so the
/// run store's writer thread can write them without a copy.
#[derive(Default)]
pub struct QuantileStore {
    chunks: Vec<Arc<Vec<f32>>>,
    len: usize,
}

/// A chunk of a [`QuantileStore`] from its value `.1` on.
pub type ChunkTail = (Arc<Vec<f32>>, usize);

impl QuantileStore {
    /// Values kept (NaN included).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Nothing kept yet.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Append `chunk`, cut to the room left under `cap` values.
    pub fn push(&mut self, mut chunk: Vec<f32>, cap: usize) {
        chunk.truncate(cap.saturating_sub(self.len));
        if !chunk.is_empty() {
            self.len += chunk.len();
            self.chunks.push(Arc::new(chunk));
        }
    }

    /// The values kept, in the order they came.
    pub fn values(&self) -> impl Iterator<Item = f32> + '_ {
        self.chunks.iter().flat_map(|c| c.iter()).copied()
    }

    /// The last `n` values kept, in order, as the chunks that hold them.
    pub fn tail(&self, n: usize) -> Vec<ChunkTail> {
        let mut from = self.chunks.len();
        let mut skip = 0;
        let mut have = 0;
        while have < n && from > 0 {
            from -= 1;
            have += self.chunks[from].len();
        }
        if have > n {
            skip = have - n;
        }
        self.chunks[from..]
            .iter()
            .enumerate()
            .map(|(i, c)| (Arc::clone(c), if i == 0 { skip } else { 0 }))
            .collect()
    }

    /// A store holding `values` (as a checkpoint saved them).
    pub fn from_values(values: Vec<f32>) -> Self {
        let mut store = Self::default();
        store.push(values, usize::MAX);
        store
    }

    /// [`quantiles`] of the values kept (the same definition and results), from a histogram
    /// of the chunks' keys and a second pass that gathers the few buckets the wanted ranks
    /// fall in ([`radix_order_stats`]).
    pub fn quantiles(&self, probs: &[f64]) -> Vec<f64> {
        let chunks: Vec<&[f32]> = self.chunks.iter().map(|c| c.as_slice()).collect();
        let hist = key_histogram(&chunks);
        let len = hist.iter().map(|&c| c as usize).sum();
        type7(len, probs, |ranks, out| {
            radix_order_stats(&chunks, &hist, len, ranks, out)
        })
    }
}

/// The order statistics x(j) and x(j+1) of `v` for each rank j of `ranks` (ascending, distinct)
/// into `out`; `above` is the smallest value beyond `v` (x(j+1) of its last element). Selection
/// (linear time) rather than a full sort, middle rank first, so each further selection only
/// partitions the part on its side.
fn order_stats(v: &mut [f64], ranks: &[usize], above: Option<f64>, out: &mut [(f64, Option<f64>)]) {
    if ranks.is_empty() {
        return;
    }
    let mid = ranks.len() / 2;
    let j = ranks[mid];
    v.select_nth_unstable_by(j, f64::total_cmp);
    let lo = v[j];
    let next = v[j + 1..].iter().copied().min_by(f64::total_cmp);
    out[mid] = (lo, next.or(above));
    let (left, right) = v.split_at_mut(j);
    let (lower, upper) = out.split_at_mut(mid);
    order_stats(left, &ranks[..mid], Some(lo), lower);
    let shifted: Vec<usize> = ranks[mid + 1..].iter().map(|r| r - (j + 1)).collect();
    order_stats(&mut right[1..], &shifted, above, &mut upper[1..]);
}

/// Top bits of a key that pick its bucket in [`radix_order_stats`].
const BUCKET_BITS: u32 = 16;

/// The `u32` whose unsigned order is `f32::total_cmp`'s: negative values have every bit
/// flipped, the others the sign bit set.
fn order_key(x: f32) -> u32 {
    let b = x.to_bits();
    if b & 0x8000_0000 != 0 {
        !b
    } else {
        b | 0x8000_0000
    }
}

/// The inverse of [`order_key`].
fn from_order_key(k: u32) -> f32 {
    f32::from_bits(if k & 0x8000_0000 != 0 {
        k & 0x7FFF_FFFF
    } else {
        !k
    })
}

/// How many of the non-NaN values of `chunks` have each value of the top [`BUCKET_BITS`] bits
/// of their [`order_key`].
fn key_histogram(chunks: &[&[f32]]) -> Vec<u32> {
    let shift = 32 - BUCKET_BITS;
    let mut hist = vec![0u32; 1 << BUCKET_BITS];
    for chunk in chunks {
        for &x in *chunk {
            hist[(order_key(x) >> shift) as usize] += u32::from(!x.is_nan());
        }
    }
    hist
}

/// [`order_stats`] for the `len` non-NaN f32 values of `chunks`, whose [`key_histogram`] is
/// `hist`, in one more pass instead of partitions: the histogram locates the bucket of each wanted
/// rank, the pass gathers those buckets' keys, and selection within each (small) bucket gives
/// the value. The same order statistics, so the same quantiles, as selection by `total_cmp`.
fn radix_order_stats(
    chunks: &[&[f32]],
    hist: &[u32],
    len: usize,
    ranks: &[usize],
    out: &mut [(f64, Option<f64>)],
) {
    let shift = 32 - BUCKET_BITS;
    // The wanted ranks (x(j) and x(j+1)), ascending, each with its bucket and the bucket's
    // first rank.
    let mut wanted: Vec<usize> = ranks
        .iter()
        .flat_map(|&j| [j, j + 1])
        .filter(|&r| r < len)
        .collect();
    wanted.dedup();
    let mut located = Vec::with_capacity(wanted.len());
    let (mut bucket, mut below) = (0usize, 0usize);
    for &r in &wanted {
        while below + hist[bucket] as usize <= r {
            below += hist[bucket] as usize;
            bucket += 1;
        }
        located.push((bucket, below));
    }
    let mut slot = vec![u32::MAX; 1 << BUCKET_BITS];
    let mut members: Vec<Vec<u32>> = Vec::new();
    for &(b, _) in &located {
        if slot[b] == u32::MAX {
            slot[b] = members.len() as u32;
            members.push(Vec::with_capacity(hist[b] as usize));
        }
    }
    for chunk in chunks {
        for &x in *chunk {
            let k = order_key(x);
            let s = slot[(k >> shift) as usize];
            if s != u32::MAX && !x.is_nan() {
                members[s as usize].push(k);
            }
        }
    }
    // Selection reorders a bucket but not its contents, so neighbouring ranks can share it.
    let mut values = Vec::with_capacity(wanted.len());
    for (&r, &(b, below)) in wanted.iter().zip(&located) {
        let m = &mut members[slot[b] as usize];
        let (_, k, _) = m.select_nth_unstable(r - below);
        values.push(f64::from(from_order_key(*k)));
    }
    let value = |r: usize| values[wanted.binary_search(&r).expect("invariant: a wanted rank")];
    for (o, &j) in out.iter_mut().zip(ranks) {
        *o = (value(j), (j + 1 < len).then(|| value(j + 1)));
    }
}

/// Type-7 interpolation between the order statistics `lo` = x(j) and `hi` = x(j+1) (absent
/// at the top) with fraction `g`.
fn interpolate(lo: f64, hi: Option<f64>, g: f64) -> f64 {
    let Some(hi) = hi else { return lo };
    if g == 0.0 || lo == hi {
        return lo;
    }
    let d = hi - lo;
    if d.is_finite() {
        lo + g * d
    } else {
        // An infinite end (or overflow of the difference): this form gives
        // the infinity, or NaN for -inf..inf where no value is meaningful.
        (1.0 - g) * lo + g * hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tail_gives_the_last_values_across_chunks() {
        let mut q = QuantileStore::default();
        q.push(vec![1.0, 2.0, 3.0], 100);
        q.push(vec![4.0], 100);
        q.push(vec![5.0, 6.0], 100);
        let tail = |n| {
            q.tail(n)
                .iter()
                .flat_map(|(c, from)| c[*from..].to_vec())
                .collect::<Vec<f32>>()
        };
        assert_eq!(tail(3), vec![4.0, 5.0, 6.0], "across two chunks");
        assert_eq!(tail(4), vec![3.0, 4.0, 5.0, 6.0], "into the first");
        assert_eq!(tail(0), Vec::<f32>::new(), "nothing");
        assert_eq!(tail(9), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "all there is");
        let back = QuantileStore::from_values(q.values().collect());
        assert_eq!(
            back.values().collect::<Vec<_>>(),
            tail(6),
            "from_values keeps the order"
        );
    }

    #[test]
    fn one_to_ten() {
        let mut v: Vec<f64> = (1..=10).rev().map(f64::from).collect();
        let q = quantiles(&mut v, &[0.0, 0.25, 0.5, 0.75, 0.9, 1.0]);
        assert_eq!(q, vec![1.0, 3.25, 5.5, 7.75, 9.1, 10.0], "1..=10");
    }

    #[test]
    fn report_levels() {
        // 0..=1000: h = 1000 p exactly, so the quantile is 1000 p (up to
        // the rounding of p itself).
        let mut v: Vec<f64> = (0..=1000).map(f64::from).collect();
        let q = quantiles(&mut v, &REPORT_QUANTILES);
        for (got, p) in q.iter().zip(REPORT_QUANTILES) {
            assert!((got - 1000.0 * p).abs() < 1e-9, "level {p}: {got}");
        }
    }

    #[test]
    fn selection_matches_full_sort() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut v: Vec<f64> = (0..1001)
            .map(|i| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                // Many ties, and some NaN.
                if i % 97 == 0 {
                    f64::NAN
                } else {
                    (state % 50) as f64
                }
            })
            .collect();
        let mut sorted: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
        sorted.sort_by(f64::total_cmp);
        // Unordered levels, duplicates, and adjacent ranks.
        let probs = [0.9, 0.1, 0.5, 0.5, 0.0, 1.0, 0.333, 0.334, 0.99865, 0.00135];
        let got = quantiles(&mut v, &probs);
        for (&p, &q) in probs.iter().zip(&got) {
            let h = (sorted.len() - 1) as f64 * p;
            let j = h.floor() as usize;
            let want = if j + 1 < sorted.len() {
                sorted[j] + (h - h.floor()) * (sorted[j + 1] - sorted[j])
            } else {
                sorted[j]
            };
            assert_eq!(q, want, "level {p}");
        }
    }

    #[test]
    fn nan_is_excluded() {
        let mut v = vec![f64::NAN, 4.0, -f64::NAN, 1.0, 3.0, f64::NAN, 2.0];
        let q = quantiles(&mut v, &[0.0, 0.5, 1.0, 1.0 / 3.0]);
        assert_eq!(q[..3], [1.0, 2.5, 4.0], "NaN excluded");
        assert!((q[3] - 2.0).abs() < 1e-15, "p = 1/3: {}", q[3]);
    }

    #[test]
    fn edge_cases() {
        let mut one = vec![7.5];
        assert_eq!(
            quantiles(&mut one, &[0.0, 0.3, 1.0]),
            vec![7.5; 3],
            "one value"
        );
        let mut nans = vec![f64::NAN; 4];
        assert!(
            quantiles(&mut nans, &[0.0, 0.5]).iter().all(|q| q.is_nan()),
            "all NaN"
        );
        let mut empty: Vec<f64> = Vec::new();
        assert!(quantiles(&mut empty, &[0.5])[0].is_nan(), "empty");
        let mut v = vec![1.0, 2.0];
        let q = quantiles(&mut v, &[-0.1, 1.1, f64::NAN]);
        assert!(q.iter().all(|q| q.is_nan()), "levels outside [0, 1]");
        assert!(quantiles(&mut v, &[]).is_empty(), "no level");
    }

    #[test]
    fn radix_selection_matches_total_cmp_selection() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let specials = [
            0.0,
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            -1e-40,
        ];
        let cases: Vec<Vec<f32>> = vec![
            // Concentrated values (one binade: few buckets hold everything), with ties.
            (0..20_000)
                .map(|_| 1.0 + (next() % 3000) as f32 * 1e-6)
                .collect(),
            // Every sign and magnitude, specials mixed in.
            (0..5_000)
                .map(|i| {
                    if i % 50 == 0 {
                        specials[i / 50 % specials.len()]
                    } else {
                        f32::from_bits(next() as u32 & 0xFF7F_FFFF)
                    }
                })
                .collect(),
            vec![3.5; 1000],
            vec![2.0],
            vec![-0.0, 0.0],
        ];
        let probs = [0.00135, 0.025, 0.5, 0.975, 0.99865, 0.0, 1.0, 0.3];
        for (c, v) in cases.iter().enumerate() {
            let v: Vec<f32> = v.iter().copied().filter(|x| !x.is_nan()).collect();
            // The reference: selection by total_cmp on the values widened to f64 (which keeps
            // their order, signed zeros included).
            let mut a: Vec<f64> = v.iter().map(|&x| f64::from(x)).collect();
            let mut ranks: Vec<usize> = probs
                .iter()
                .map(|p| ((v.len() - 1) as f64 * p).floor() as usize)
                .collect();
            ranks.sort_unstable();
            ranks.dedup();
            let mut want = vec![(f64::NAN, None); ranks.len()];
            order_stats(&mut a, &ranks, None, &mut want);
            // The same values in uneven chunks, with NaN mixed in: of both signs, and signaling
            // ones whose keys share a bucket with the infinities. Built as bits, since moving
            // a signaling NaN through a float may quiet it.
            let nans = [0x7FC0_0000u32, 0xFFC0_0000, 0x7F80_0001, 0xFF80_0001];
            let mut store = QuantileStore::default();
            for (i, part) in v.chunks(777).enumerate() {
                let mut bits: Vec<u32> = part.iter().map(|x| x.to_bits()).collect();
                bits.insert(i % (bits.len() + 1), nans[i % nans.len()]);
                bits.push(nans[(i + 2) % nans.len()]);
                store.push(bytemuck::cast_vec(bits), usize::MAX);
            }
            let chunks: Vec<&[f32]> = store.chunks.iter().map(|c| c.as_slice()).collect();
            let hist = key_histogram(&chunks);
            let mut got = vec![(f64::NAN, None); ranks.len()];
            radix_order_stats(&chunks, &hist, v.len(), &ranks, &mut got);
            for ((w, g), r) in want.iter().zip(&got).zip(&ranks) {
                assert_eq!(w.0.to_bits(), g.0.to_bits(), "case {c}, rank {r}: x(j)");
                assert_eq!(
                    w.1.map(f64::to_bits),
                    g.1.map(f64::to_bits),
                    "case {c}, rank {r}: x(j+1)"
                );
            }
            let mut reference: Vec<f64> = v.iter().map(|&x| f64::from(x)).collect();
            let q = quantiles(&mut reference, &probs);
            let bits = |q: &[f64]| q.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&store.quantiles(&probs)),
                bits(&q),
                "case {c}: quantiles"
            );
        }
    }

    #[test]
    fn store_keeps_up_to_its_capacity() {
        let mut store = QuantileStore::default();
        store.push(vec![1.0, 2.0, 3.0], 5);
        store.push(vec![4.0, 5.0, 6.0], 5);
        store.push(vec![7.0], 5);
        assert_eq!(store.len(), 5, "cut at the capacity");
        assert_eq!(
            store.quantiles(&[0.0, 1.0]),
            vec![1.0, 5.0],
            "the first five values"
        );
        let empty = QuantileStore::default();
        assert!(
            empty.is_empty() && empty.quantiles(&[0.5])[0].is_nan(),
            "empty store"
        );
    }

    #[test]
    fn infinities_are_ordered_values() {
        let mut v = vec![f64::INFINITY, 1.0, f64::NEG_INFINITY, 2.0];
        let q = quantiles(&mut v, &[0.0, 0.2, 0.5, 0.9, 1.0]);
        assert_eq!(
            q,
            vec![
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                1.5,
                f64::INFINITY,
                f64::INFINITY
            ],
            "infinite ends"
        );
        let mut both = vec![f64::NEG_INFINITY, f64::INFINITY];
        assert!(quantiles(&mut both, &[0.5])[0].is_nan(), "-inf..inf");
        let mut huge = vec![-f64::MAX, f64::MAX];
        assert_eq!(quantiles(&mut huge, &[0.5])[0], 0.0, "no overflow");
    }
}
