//! Exact sample quantiles of one output over all samples of a run.
//!
//! The definition is Hyndman and Fan's type 7 (linear interpolation between
//! order statistics, the default of numpy, R and Excel), so reported
//! quantiles can be checked against those tools directly.

/// Quantile levels printed in reports: the median, the central 95 % range,
/// and the two-sided 3-sigma range of a normal distribution.
pub const REPORT_QUANTILES: [f64; 5] = [0.00135, 0.025, 0.5, 0.975, 0.99865];

/// A value type the quantiles can be taken of (the run stores f32, tests use f64).
pub trait Sample: Copy + Into<f64> {
    fn total_cmp(&self, other: &Self) -> std::cmp::Ordering;
    fn is_nan(self) -> bool;
}

impl Sample for f32 {
    fn total_cmp(&self, other: &Self) -> std::cmp::Ordering {
        f32::total_cmp(self, other)
    }
    fn is_nan(self) -> bool {
        f32::is_nan(self)
    }
}

impl Sample for f64 {
    fn total_cmp(&self, other: &Self) -> std::cmp::Ordering {
        f64::total_cmp(self, other)
    }
    fn is_nan(self) -> bool {
        f64::is_nan(self)
    }
}

/// Type-7 sample quantiles of `values` at each level in `probs`.
///
/// NaN values are excluded (a diverged sample must not shift the
/// quantiles of the rest); infinities are kept as ordinary ordered values.
/// Returns NaN for every level when no non-NaN value remains, and NaN for
/// a level outside `[0, 1]`. `values` is reordered in place (NaN moved to
/// the end, then partially ordered by selection) to avoid a copy of a
/// potentially large column.
pub fn quantiles<T: Sample>(values: &mut [T], probs: &[f64]) -> Vec<f64> {
    let mut len = 0;
    for i in 0..values.len() {
        if !values[i].is_nan() {
            values.swap(len, i);
            len += 1;
        }
    }
    let v = &mut values[..len];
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
    order_stats(v, &ranks, None, &mut stats);
    for (j, g, k) in levels {
        let (lo, hi) = stats[ranks.binary_search(&j).unwrap_or(0)];
        out[k] = interpolate(lo, hi, g);
    }
    out
}

/// The order statistics x(j) and x(j+1) of `v` for each rank j of `ranks` (ascending, distinct)
/// into `out`; `above` is the smallest value beyond `v` (x(j+1) of its last element). Selection
/// (linear time) rather than a full sort, middle rank first, so each further selection only
/// partitions the part on its side.
fn order_stats<T: Sample>(
    v: &mut [T],
    ranks: &[usize],
    above: Option<f64>,
    out: &mut [(f64, Option<f64>)],
) {
    if ranks.is_empty() {
        return;
    }
    let mid = ranks.len() / 2;
    let j = ranks[mid];
    v.select_nth_unstable_by(j, T::total_cmp);
    let lo: f64 = v[j].into();
    let next = v[j + 1..]
        .iter()
        .copied()
        .min_by(T::total_cmp)
        .map(Into::into);
    out[mid] = (lo, next.or(above));
    let (left, right) = v.split_at_mut(j);
    let (lower, upper) = out.split_at_mut(mid);
    order_stats(left, &ranks[..mid], Some(lo), lower);
    let shifted: Vec<usize> = ranks[mid + 1..].iter().map(|r| r - (j + 1)).collect();
    order_stats(&mut right[1..], &shifted, above, &mut upper[1..]);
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
