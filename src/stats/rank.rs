//! Rank correlation for the sensitivity of outputs to inputs: ranks with ties at their mean,
//! Spearman's coefficient, partial rank correlation (PRCC) and Fisher-z intervals. Own code: a
//! few lines over sorts, where a statistics crate would bring a matrix library for one inverse.

/// Ranks from 1, ties at the mean of their ranks; NaN is not allowed (the caller filters it).
pub fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_unstable_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut r = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && x[order[j]] == x[order[i]] {
            j += 1;
        }
        // Ranks i+1 ..= j share their mean.
        let mean = (i + 1 + j) as f64 / 2.0;
        for &k in &order[i..j] {
            r[k] = mean;
        }
        i = j;
    }
    r
}

/// Pearson's correlation of `x` and `y` (0 where either is constant).
pub fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (dx, dy) = (a - mx, b - my);
        sxy += dx * dy;
        sxx += dx * dx;
        syy += dy * dy;
    }
    if sxx > 0.0 && syy > 0.0 {
        sxy / (sxx * syy).sqrt()
    } else {
        0.0
    }
}

/// Pearson's correlation matrix of `cols` (the inputs' ranks, shared by every output).
pub fn correlation_matrix(cols: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let k = cols.len();
    let mut c = vec![vec![0.0; k]; k];
    for i in 0..k {
        c[i][i] = 1.0;
        for j in 0..i {
            c[i][j] = pearson(&cols[i], &cols[j]);
            c[j][i] = c[i][j];
        }
    }
    c
}

/// The partial correlations of each input with an output, each controlling for all the other
/// inputs, from the inputs' correlation matrix `cxx` and their correlations `cxy` with the
/// output: with `P` the inverse of the whole matrix, `-P[i][y] / sqrt(P[i][i] P[y][y])`.
/// `None` where the matrix is singular (a variable that is a function of the others).
pub fn partial_correlations(cxx: &[Vec<f64>], cxy: &[f64]) -> Option<Vec<f64>> {
    let k = cxx.len() + 1;
    let mut c: Vec<Vec<f64>> = cxx
        .iter()
        .zip(cxy)
        .map(|(row, &r)| row.iter().copied().chain([r]).collect())
        .collect();
    c.push(cxy.iter().copied().chain([1.0]).collect());
    let p = inverse(c)?;
    let last = k - 1;
    Some(
        (0..last)
            .map(|i| -p[i][last] / (p[i][i] * p[last][last]).sqrt())
            .collect(),
    )
}

/// The inverse of a symmetric positive definite matrix, by Gauss-Jordan elimination with
/// partial pivoting; `None` when a pivot vanishes.
fn inverse(mut a: Vec<Vec<f64>>) -> Option<Vec<Vec<f64>>> {
    let k = a.len();
    let mut inv: Vec<Vec<f64>> = (0..k)
        .map(|i| (0..k).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    for col in 0..k {
        let pivot = (col..k).max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let d = a[col][col];
        for j in 0..k {
            a[col][j] /= d;
            inv[col][j] /= d;
        }
        for row in 0..k {
            let f = a[row][col];
            if row != col && f != 0.0 {
                for j in 0..k {
                    a[row][j] -= f * a[col][j];
                    inv[row][j] -= f * inv[col][j];
                }
            }
        }
    }
    Some(inv)
}

/// The 95% interval of a correlation `r` of `n` pairs, partial on `controlled` variables, from
/// Fisher's z: `tanh(atanh r ± 1.96 / sqrt(n - 3 - controlled))`.
pub fn fisher_interval(r: f64, n: usize, controlled: usize) -> Option<(f64, f64)> {
    const Z95: f64 = 1.959_963_984_540_054;
    let dof = n.checked_sub(3 + controlled).filter(|&d| d > 0)? as f64;
    let z = r.clamp(-1.0 + 1e-15, 1.0 - 1e-15).atanh();
    let h = Z95 / dof.sqrt();
    Some(((z - h).tanh(), (z + h).tanh()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_share_their_mean_rank_and_spearman_is_pearson_of_ranks() {
        let y = [5.0, 6.0, 7.0, 8.0, 7.0];
        assert_eq!(ranks(&y), vec![1.0, 2.0, 3.5, 5.0, 3.5], "by hand");
        let x = ranks(&[10.0, 20.0, 30.0, 40.0, 50.0]);
        // By hand: sum dx dy = 8, sum dx^2 = 10, sum dy^2 = 9.5.
        let r = pearson(&x, &ranks(&y));
        assert!((r - 8.0 / 95f64.sqrt()).abs() < 1e-15, "{r}");
        assert!((r - 0.820_782_681_668_123_3).abs() < 1e-15, "{r}");
        assert_eq!(pearson(&x, &[1.0; 5]), 0.0, "a constant");
    }

    #[test]
    fn partial_correlation_matches_the_three_variable_formula() {
        // x1 drives y, x2 is correlated with x1 and drives y a little.
        let n = 500;
        let u = |i: usize, k: u64| {
            let h = (i as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15)
                ^ k.wrapping_mul(0xbf58_476d_1ce4_e5b9);
            (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let x1: Vec<f64> = (0..n).map(|i| u(i, 1)).collect();
        let x2: Vec<f64> = (0..n).map(|i| 0.6 * x1[i] + u(i, 2)).collect();
        let y: Vec<f64> = (0..n)
            .map(|i| x1[i] + 0.3 * x2[i] + 0.5 * u(i, 3))
            .collect();
        let xs = [x1.clone(), x2.clone()];
        let of = |xs: &[Vec<f64>]| {
            let cxy: Vec<f64> = xs.iter().map(|x| pearson(x, &y)).collect();
            partial_correlations(&correlation_matrix(xs), &cxy)
        };
        let p = of(&xs).expect("regular");
        // r_1y.2 = (r_1y - r_12 r_2y) / sqrt((1 - r_12^2)(1 - r_2y^2)), and the same for x2.
        let (r12, r1y, r2y) = (pearson(&x1, &x2), pearson(&x1, &y), pearson(&x2, &y));
        let part = |a: f64, b: f64, c: f64| (a - b * c) / ((1.0 - b * b) * (1.0 - c * c)).sqrt();
        assert!((p[0] - part(r1y, r12, r2y)).abs() < 1e-12, "x1: {p:?}");
        assert!((p[1] - part(r2y, r12, r1y)).abs() < 1e-12, "x2: {p:?}");
        assert!(p[0] > p[1] && p[1] > 0.0, "x1 dominates: {p:?}");
        assert_eq!(of(&[x1.clone(), x1]), None, "an input twice is singular");
    }

    #[test]
    fn fisher_interval_is_tanh_of_z_plus_minus_196_se() {
        // r = 0.5, n = 103: se = 0.1; tanh(atanh(0.5) -+ 0.196) by a calculator.
        let (lo, hi) = fisher_interval(0.5, 103, 0).expect("enough pairs");
        assert!((lo - 0.339_307_522_483_253_5).abs() < 1e-12, "{lo}");
        assert!((hi - 0.632_338_150_487_625_6).abs() < 1e-12, "{hi}");
        let (l2, h2) = fisher_interval(0.5, 113, 10).expect("enough pairs");
        assert!(
            (l2 - lo).abs() < 1e-15 && (h2 - hi).abs() < 1e-15,
            "ten controlled"
        );
        assert_eq!(fisher_interval(0.5, 3, 0), None, "too few pairs");
    }
}
