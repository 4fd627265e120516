//! Mergeable running moments of one output of a run.
//!
//! Each worker fills a [`Moments`] for its block of samples and the host
//! merges blocks in block-index order, so the result depends only on how
//! the samples were split into blocks, never on which thread or backend
//! produced them or when it finished.
//!
//! Non-finite values are never folded into the moments: a single NaN or
//! infinity would otherwise poison the mean and standard deviation of the
//! whole run. NaN and infinities are counted separately ([`Moments::nan_count`],
//! [`Moments::inf_count`]) and excluded from the mean, standard deviation,
//! minimum and maximum, which therefore describe the finite samples only.

use super::reduce::ColumnSums;

/// Running count, mean, sum of squared deviations, and extremes (with the
/// sample index where each occurred) of the finite values of one output.
///
/// Accumulation is Welford's update; merging is Chan et al.'s pairwise
/// formula. Both are plain `f64` arithmetic with a fixed operation order,
/// so the same pushes and merges in the same order give the same bits.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Moments {
    n: u64,
    mean: f64,
    m2: f64,
    min: Option<(f64, u64)>,
    max: Option<(f64, u64)>,
    nan_count: u64,
    inf_count: u64,
}

impl Moments {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the value `x` of sample `index`.
    ///
    /// NaN and `±inf` only bump [`nan_count`](Self::nan_count) or
    /// [`inf_count`](Self::inf_count). Samples may be pushed in any index
    /// order; the index only identifies where the extremes occurred.
    pub fn push(&mut self, index: u64, x: f64) {
        if x.is_nan() {
            self.nan_count += 1;
            return;
        }
        if x.is_infinite() {
            self.inf_count += 1;
            return;
        }
        self.n += 1;
        let delta = x - self.mean;
        self.mean += delta / self.n as f64;
        self.m2 += delta * (x - self.mean);
        self.min = Some(extreme(self.min, (x, index), |a, b| a < b));
        self.max = Some(extreme(self.max, (x, index), |a, b| a > b));
    }

    /// The moments of one block in a single call: `values[j]` is the value of sample
    /// `index_of(j)` (ascending in `j`). The sums run over the values shifted by the first
    /// finite one (so the sum of squares does not cancel), in eight fixed partial accumulators
    /// combined in a fixed order: deterministic for the block, and the loop vectorizes. The
    /// counts and extremes are exact whatever the order, so each is its own pass with few
    /// accumulators (all of them in one loop spilled on 16 AVX2 registers): the extreme is the
    /// first value equal to the block's smallest (largest) finite value, as pushes give.
    #[inline(always)]
    pub fn from_block<T: Copy + Into<f64>>(values: &[T], index_of: impl Fn(usize) -> u64) -> Self {
        let mut m = Self::new();
        let f = |x: &T| -> f64 { (*x).into() };
        let is_finite = |v: f64| v.abs() < f64::INFINITY;
        m.nan_count = values.iter().filter(|x| f(x).is_nan()).count() as u64;
        let finite = values.iter().filter(|x| is_finite(f(x))).count() as u64;
        m.inf_count = values.len() as u64 - m.nan_count - finite;
        if finite == 0 {
            return m;
        }
        let shift = values
            .iter()
            .map(f)
            .find(|&v| is_finite(v))
            .expect("invariant: some value is finite");
        let (mut s1, mut s2) = ([0.0f64; L], [0.0f64; L]);
        let (mut lo, mut hi) = ([f64::INFINITY; L], [f64::NEG_INFINITY; L]);
        let chunks = values.chunks_exact(L);
        let tail = chunks.remainder();
        // The tail padded with NaN, which adds nothing and is never an extreme.
        let last: [f64; L] = std::array::from_fn(|k| tail.get(k).map_or(f64::NAN, f));
        // A chunk of finite values (nearly all of them) takes a loop without a choice per lane,
        // which the compiler made a branch per lane.
        let visit = |x: &[f64; L], s1: &mut [f64; L], s2: &mut [f64; L]| {
            if x.iter().fold(true, |all, &v| all & is_finite(v)) {
                for k in 0..L {
                    let d = x[k] - shift;
                    s1[k] += d;
                    s2[k] += d * d;
                }
            } else {
                for k in 0..L {
                    let d = if is_finite(x[k]) { x[k] - shift } else { 0.0 };
                    s1[k] += d;
                    s2[k] += d * d;
                }
            }
        };
        let extremes = |x: &[f64; L], lo: &mut [f64; L], hi: &mut [f64; L]| {
            for k in 0..L {
                let ok = is_finite(x[k]);
                let (vlo, vhi) = if ok { (x[k], x[k]) } else { (lo[k], hi[k]) };
                lo[k] = if vlo < lo[k] { vlo } else { lo[k] };
                hi[k] = if vhi > hi[k] { vhi } else { hi[k] };
            }
        };
        for chunk in chunks.clone() {
            visit(&std::array::from_fn(|k| f(&chunk[k])), &mut s1, &mut s2);
        }
        visit(&last, &mut s1, &mut s2);
        for chunk in chunks {
            extremes(&std::array::from_fn(|k| f(&chunk[k])), &mut lo, &mut hi);
        }
        extremes(&last, &mut lo, &mut hi);
        // The first position holding `v`: a whole chunk compared at once (a loop that
        // vectorizes), then the position inside the first chunk that holds it.
        let first = |v: f64| {
            let j = values
                .chunks(SEARCH)
                .enumerate()
                .find(|(_, c)| c.iter().fold(false, |hit, x| hit | (f(x) == v)))
                .and_then(|(at, c)| c.iter().position(|x| f(x) == v).map(|k| at * SEARCH + k))
                .expect("invariant: the extreme is one of the values");
            (f(&values[j]), index_of(j))
        };
        m.n = finite;
        m.min = Some(first(lo.into_iter().fold(f64::INFINITY, f64::min)));
        m.max = Some(first(hi.into_iter().fold(f64::NEG_INFINITY, f64::max)));
        let (s1, s2): (f64, f64) = (s1.iter().sum(), s2.iter().sum());
        let nf = finite as f64;
        m.mean = shift + s1 / nf;
        m.m2 = (s2 - s1 * (s1 / nf)).max(0.0);
        m
    }

    /// The moments of a block from its [`ColumnSums`] (statistics version 2, the same bits on
    /// both backends), the block's first sample being `start`: the mean is the shift plus the mean
    /// deviation and the squared deviations are taken about it, in f64 from the f32 sums.
    pub fn from_sums(s: &ColumnSums, start: u64) -> Self {
        let mut m = Self {
            n: u64::from(s.n),
            nan_count: u64::from(s.nan),
            inf_count: u64::from(s.inf),
            ..Self::new()
        };
        if let Some((lo, hi)) = s.extremes() {
            let at = |(v, p): (f32, u32)| (f64::from(v), start + u64::from(p));
            let (s1, s2, nf) = (f64::from(s.s1), f64::from(s.s2), m.n as f64);
            m.mean = f64::from(s.shift) + s1 / nf;
            m.m2 = (s2 - s1 * (s1 / nf)).max(0.0);
            m.min = Some(at(lo));
            m.max = Some(at(hi));
        }
        m
    }

    /// Folds `other` into `self`, as if its samples had been pushed here.
    ///
    /// Merging into an empty accumulator copies `other` exactly, so a chain
    /// of merges starting from [`Moments::new`] gives the same bits as
    /// starting from the first block.
    pub fn merge(&mut self, other: &Moments) {
        self.nan_count += other.nan_count;
        self.inf_count += other.inf_count;
        if other.n == 0 {
            return;
        }
        if self.n == 0 {
            self.n = other.n;
            self.mean = other.mean;
            self.m2 = other.m2;
            self.min = other.min;
            self.max = other.max;
            return;
        }
        let (na, nb) = (self.n as f64, other.n as f64);
        let n = self.n + other.n;
        let nf = n as f64;
        let delta = other.mean - self.mean;
        self.mean += delta * (nb / nf);
        self.m2 += other.m2 + delta * delta * (na * (nb / nf));
        self.n = n;
        if let Some(m) = other.min {
            self.min = Some(extreme(self.min, m, |a, b| a < b));
        }
        if let Some(m) = other.max {
            self.max = Some(extreme(self.max, m, |a, b| a > b));
        }
    }

    /// Words of a saved accumulator (a checkpoint): [`Moments::to_words`].
    pub const WORDS: usize = 11;

    /// The accumulator as words, bit for bit (f64 as its bits, an absent extreme as a 0 flag),
    /// for a checkpoint that must resume to the same bits.
    pub fn to_words(&self) -> [u64; Self::WORDS] {
        let ext = |e: Option<(f64, u64)>| match e {
            Some((v, i)) => [1, v.to_bits(), i],
            None => [0, 0, 0],
        };
        let (lo, hi) = (ext(self.min), ext(self.max));
        [
            self.n,
            self.mean.to_bits(),
            self.m2.to_bits(),
            lo[0],
            lo[1],
            lo[2],
            hi[0],
            hi[1],
            hi[2],
            self.nan_count,
            self.inf_count,
        ]
    }

    /// The accumulator [`Moments::to_words`] saved.
    pub fn from_words(w: &[u64; Self::WORDS]) -> Self {
        let ext = |flag: u64, v: u64, i: u64| (flag != 0).then(|| (f64::from_bits(v), i));
        Self {
            n: w[0],
            mean: f64::from_bits(w[1]),
            m2: f64::from_bits(w[2]),
            min: ext(w[3], w[4], w[5]),
            max: ext(w[6], w[7], w[8]),
            nan_count: w[9],
            inf_count: w[10],
        }
    }

    /// Number of finite values pushed.
    pub fn n(&self) -> u64 {
        self.n
    }

    /// Number of NaN values pushed (excluded from every other statistic).
    pub fn nan_count(&self) -> u64 {
        self.nan_count
    }

    /// Number of `±inf` values pushed (excluded from every other statistic).
    pub fn inf_count(&self) -> u64 {
        self.inf_count
    }

    /// Mean of the finite values; NaN when there are none.
    pub fn mean(&self) -> f64 {
        if self.n == 0 { f64::NAN } else { self.mean }
    }

    /// Sample standard deviation (divisor `n - 1`) of the finite values;
    /// NaN when fewer than two.
    pub fn sd(&self) -> f64 {
        if self.n < 2 {
            f64::NAN
        } else {
            (self.m2 / (self.n - 1) as f64).sqrt()
        }
    }

    /// Smallest finite value and its sample index (smallest index on ties);
    /// `None` when there is no finite value.
    pub fn min(&self) -> Option<(f64, u64)> {
        self.min
    }

    /// Largest finite value and its sample index (smallest index on ties);
    /// `None` when there is no finite value.
    pub fn max(&self) -> Option<(f64, u64)> {
        self.max
    }
}

/// Width of the partial accumulators of [`Moments::from_block`].
const L: usize = 8;

/// Values compared at once in [`Moments::from_block`]'s search for an extreme's position.
const SEARCH: usize = 64;

/// The winner of `current` and `candidate` under the strict order
/// `better`; on equal values, the smaller sample index wins, so the result
/// does not depend on push or merge order.
fn extreme(
    current: Option<(f64, u64)>,
    candidate: (f64, u64),
    better: fn(f64, f64) -> bool,
) -> (f64, u64) {
    match current {
        None => candidate,
        Some(cur) => {
            if better(candidate.0, cur.0) || (candidate.0 == cur.0 && candidate.1 < cur.1) {
                candidate
            } else {
                cur
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_give_back_the_same_bits() {
        let mut m = Moments::new();
        for (i, x) in [0.1, f64::NAN, -3.5, f64::INFINITY, 2.25]
            .into_iter()
            .enumerate()
        {
            m.push(i as u64, x);
        }
        let back = Moments::from_words(&m.to_words());
        assert_eq!(back.to_words(), m.to_words(), "every field, bit for bit");
        assert_eq!(
            (back.min(), back.max()),
            (Some((-3.5, 2)), Some((2.25, 4))),
            "extremes"
        );
        assert_eq!(
            Moments::from_words(&Moments::new().to_words()),
            Moments::new(),
            "empty"
        );
    }

    /// Two-pass mean and sample sd, the reference for the running versions.
    fn two_pass(xs: &[f64]) -> (f64, f64) {
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let ss = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>();
        (mean, (ss / (n - 1.0)).sqrt())
    }

    fn assert_rel(got: f64, want: f64, tol: f64, what: &str) {
        assert!(
            (got - want).abs() <= tol * want.abs(),
            "{what}: got {got:e}, want {want:e}"
        );
    }

    /// Deterministic, irregular test data with a large offset (stresses
    /// cancellation in naive sum-of-squares formulas).
    fn data(len: u64) -> Vec<f64> {
        (0..len)
            .map(|i| 1e6 + ((i * 7919) % 1013) as f64 * 0.37 - (i % 17) as f64 * 1.1)
            .collect()
    }

    fn accumulate(xs: &[f64], first_index: u64) -> Moments {
        let mut m = Moments::new();
        for (i, &x) in (first_index..).zip(xs) {
            m.push(i, x);
        }
        m
    }

    #[test]
    fn known_data() {
        let m = accumulate(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0], 0);
        assert_eq!(m.n(), 8, "n");
        assert_eq!(m.mean(), 5.0, "mean");
        assert_rel(m.sd(), (32.0_f64 / 7.0).sqrt(), 1e-15, "sd");
        assert_eq!(m.min(), Some((2.0, 0)), "min");
        assert_eq!(m.max(), Some((9.0, 7)), "max");
    }

    #[test]
    fn matches_two_pass() {
        let xs = data(10_000);
        let (mean, sd) = two_pass(&xs);
        let m = accumulate(&xs, 0);
        assert_rel(m.mean(), mean, 1e-14, "mean");
        assert_rel(m.sd(), sd, 1e-12, "sd");
    }

    #[test]
    fn merged_blocks_match_single_pass() {
        let xs = data(10_007);
        let single = accumulate(&xs, 0);
        for block in [1_usize, 3, 64, 1000, 4096] {
            let mut merged = Moments::new();
            for (b, chunk) in xs.chunks(block).enumerate() {
                merged.merge(&accumulate(chunk, (b * block) as u64));
            }
            assert_eq!(merged.n(), single.n(), "n, block {block}");
            assert_rel(merged.mean(), single.mean(), 1e-12, "mean");
            assert_rel(merged.sd(), single.sd(), 1e-12, "sd");
            assert_eq!(merged.min(), single.min(), "min, block {block}");
            assert_eq!(merged.max(), single.max(), "max, block {block}");
        }
    }

    #[test]
    fn merge_is_deterministic() {
        let xs = data(5000);
        let blocks: Vec<Moments> = xs
            .chunks(333)
            .enumerate()
            .map(|(b, c)| accumulate(c, (b * 333) as u64))
            .collect();
        let run = || {
            let mut m = Moments::new();
            for b in &blocks {
                m.merge(b);
            }
            m
        };
        let (a, b) = (run(), run());
        assert_eq!(a.mean().to_bits(), b.mean().to_bits(), "mean bits");
        assert_eq!(a.sd().to_bits(), b.sd().to_bits(), "sd bits");
        // Merging into an empty accumulator is an exact copy.
        let mut copy = Moments::new();
        copy.merge(&blocks[0]);
        assert_eq!(copy, blocks[0], "copy");
        // Merging an empty accumulator changes nothing.
        let mut same = blocks[1].clone();
        same.merge(&Moments::new());
        assert_eq!(same, blocks[1], "identity");
    }

    #[test]
    fn from_block_matches_push() {
        let xs = data(3001);
        let idx: Vec<u64> = (100..).take(xs.len()).collect();
        let block = Moments::from_block(&xs, |j| idx[j]);
        let pushed = accumulate(&xs, 100);
        assert_eq!(block.n(), pushed.n(), "n");
        assert_rel(block.mean(), pushed.mean(), 1e-14, "mean");
        assert_rel(block.sd(), pushed.sd(), 1e-12, "sd");
        assert_eq!(block.min(), pushed.min(), "min");
        assert_eq!(block.max(), pushed.max(), "max");
        // Non-finite values and ties.
        let m = Moments::from_block(&[2.0, f64::NAN, 2.0, f64::INFINITY, 6.0], |j| 4 + j as u64);
        assert_eq!((m.n(), m.nan_count(), m.inf_count()), (3, 1, 1), "counts");
        assert_rel(m.mean(), 10.0 / 3.0, 1e-15, "mean");
        assert_eq!(m.min(), Some((2.0, 4)), "min tie");
        assert_eq!(m.max(), Some((6.0, 8)), "max");
        let empty = Moments::from_block(&[f64::NAN, f64::NAN], |j| 1 + j as u64);
        assert!(empty.mean().is_nan() && empty.min().is_none(), "all NaN");
        assert_eq!(empty.nan_count(), 2, "all NaN count");
    }

    /// Ties in different lanes and at different depths, signed zeros, non-finite values at
    /// every lane, and every tail length: the block form gives the pushes' counts, extremes
    /// and extreme positions exactly.
    #[test]
    fn from_block_extremes_and_counts_match_push_for_every_layout() {
        let pattern = [
            3.0,
            0.0,
            -0.0,
            f64::NAN,
            7.0,
            f64::NEG_INFINITY,
            -0.0,
            7.0,
            f64::INFINITY,
            0.0,
            7.0,
            -2.5,
            -2.5,
            f64::NAN,
        ];
        for len in 1..=3 * pattern.len() {
            for rot in [0, 5, 11] {
                let xs: Vec<f64> = (0..len)
                    .map(|i| pattern[(i + rot) % pattern.len()])
                    .collect();
                let idx: Vec<u64> = (0..len as u64).map(|i| 1000 + 3 * i).collect();
                let block = Moments::from_block(&xs, |j| idx[j]);
                let mut pushed = Moments::new();
                for (&i, &x) in idx.iter().zip(&xs) {
                    pushed.push(i, x);
                }
                let what = format!("len {len} rotation {rot}");
                assert_eq!(
                    (block.n(), block.nan_count(), block.inf_count()),
                    (pushed.n(), pushed.nan_count(), pushed.inf_count()),
                    "counts, {what}"
                );
                let bits = |e: Option<(f64, u64)>| e.map(|(v, i)| (v.to_bits(), i));
                assert_eq!(bits(block.min()), bits(pushed.min()), "min, {what}");
                assert_eq!(bits(block.max()), bits(pushed.max()), "max, {what}");
            }
        }
    }

    #[test]
    fn non_finite_values_are_counted_and_excluded() {
        let mut m = Moments::new();
        let xs = [
            1.0,
            f64::NAN,
            3.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -f64::NAN,
            5.0,
        ];
        for (i, &x) in (0..).zip(&xs) {
            m.push(i, x);
        }
        assert_eq!(m.n(), 3, "n");
        assert_eq!(m.nan_count(), 2, "nan_count");
        assert_eq!(m.inf_count(), 2, "inf_count");
        assert_eq!(m.mean(), 3.0, "mean");
        assert_eq!(m.sd(), 2.0, "sd");
        assert_eq!(m.min(), Some((1.0, 0)), "min");
        assert_eq!(m.max(), Some((5.0, 6)), "max");
        let mut other = Moments::new();
        other.push(10, f64::NAN);
        other.push(11, f64::INFINITY);
        m.merge(&other);
        assert_eq!(
            (m.n(), m.nan_count(), m.inf_count()),
            (3, 3, 3),
            "merged counts"
        );
    }

    #[test]
    fn empty_and_single() {
        let mut m = Moments::new();
        assert!(m.mean().is_nan() && m.sd().is_nan(), "empty");
        assert_eq!((m.min(), m.max()), (None, None), "empty extremes");
        m.push(42, f64::NAN);
        assert!(m.mean().is_nan(), "only NaN");
        m.push(7, -2.5);
        assert_eq!(m.mean(), -2.5, "single mean");
        assert!(m.sd().is_nan(), "single sd");
        assert_eq!(m.min(), Some((-2.5, 7)), "single min");
        assert_eq!(m.max(), Some((-2.5, 7)), "single max");
    }

    #[test]
    fn extremes_report_smallest_index_on_ties() {
        let mut m = Moments::new();
        for (i, x) in [(5, 1.0), (3, 1.0), (9, 4.0), (2, 4.0), (8, 1.0)] {
            m.push(i, x);
        }
        assert_eq!(m.min(), Some((1.0, 3)), "min tie");
        assert_eq!(m.max(), Some((4.0, 2)), "max tie");
        // Same through a merge, in either order.
        let mut a = Moments::new();
        a.push(20, 4.0);
        let mut b = Moments::new();
        b.push(10, 4.0);
        let mut ab = a.clone();
        ab.merge(&b);
        let mut ba = b.clone();
        ba.merge(&a);
        assert_eq!(ab.max(), Some((4.0, 10)), "merge tie ab");
        assert_eq!(ba.max(), Some((4.0, 10)), "merge tie ba");
    }
}
