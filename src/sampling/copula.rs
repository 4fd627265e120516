//! The Gaussian copula of correlated inputs. Each correlated input's own Philox word gives its
//! normal score `z_i` (`dist::normal_quantile` of its tail mass and side); the scores are mixed
//! as `z' = L z` by the lower Cholesky factor `L` of their correlation matrix, and each input's
//! marginal reads its mixed score (`dist::sample_score`), so every marginal stays the study's
//! and the normal scores have the correlation matrix asked for.
//!
//! The factor is computed here in f64 and reaches the kernels rounded to f32, as records of the
//! storage binding after the input descriptors ([`Copula::records`]); the mixing itself is
//! `kernels::common::correlated_input` and its WGSL twin.

use super::dist::{Descriptor, KIND_COPULA};

/// Most correlated inputs of a study: one row of the factor is two records of eight floats.
pub const MAX_SCORES: usize = 16;

/// Pearson correlation of the normal scores that gives the Spearman rank correlation `rho_s`
/// of a Gaussian copula: `2 sin(pi rho_s / 6)`.
pub fn pearson_of_spearman(rho_s: f64) -> f64 {
    2.0 * (std::f64::consts::PI * rho_s / 6.0).sin()
}

/// Spearman rank correlation of a Gaussian copula whose normal scores have Pearson
/// correlation `rho`: `(6 / pi) asin(rho / 2)`.
pub fn spearman_of_pearson(rho: f64) -> f64 {
    6.0 / std::f64::consts::PI * (rho / 2.0).asin()
}

/// The lower Cholesky factor of the symmetric `m x m` matrix `a` (row-major), or `None` when a
/// pivot is not positive (the matrix is not positive definite).
pub fn cholesky(a: &[f64], m: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; m * m];
    for j in 0..m {
        let pivot = a[j * m + j] - (0..j).map(|k| l[j * m + k] * l[j * m + k]).sum::<f64>();
        if !(pivot > 0.0) {
            return None;
        }
        let d = pivot.sqrt();
        l[j * m + j] = d;
        for i in j + 1..m {
            let s = a[i * m + j] - (0..j).map(|k| l[i * m + k] * l[j * m + k]).sum::<f64>();
            l[i * m + j] = s / d;
        }
    }
    Some(l)
}

/// The eigenvalues of the symmetric `m x m` matrix `a` (row-major) and its eigenvectors
/// (column `i` of the returned row-major matrix belongs to value `i`), by cyclic Jacobi
/// rotations (f64, for the small matrices of a copula and of SORM's curvatures, where a
/// linear-algebra crate would be a large dependency for one call).
pub fn symmetric_eigen(a: &[f64], m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = a.to_vec();
    let mut v = vec![0.0; m * m];
    for i in 0..m {
        v[i * m + i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..m)
            .flat_map(|i| (0..m).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * m + j] * a[i * m + j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..m {
            for q in p + 1..m {
                let apq = a[p * m + q];
                if apq == 0.0 {
                    continue;
                }
                // The rotation that zeroes a[p][q] (Golub and Van Loan, Algorithm 8.4.1).
                let tau = (a[q * m + q] - a[p * m + p]) / (2.0 * apq);
                let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                for k in 0..m {
                    let (akp, akq) = (a[k * m + p], a[k * m + q]);
                    a[k * m + p] = c * akp - s * akq;
                    a[k * m + q] = s * akp + c * akq;
                }
                for k in 0..m {
                    let (apk, aqk) = (a[p * m + k], a[q * m + k]);
                    a[p * m + k] = c * apk - s * aqk;
                    a[q * m + k] = s * apk + c * aqk;
                }
                for k in 0..m {
                    let (vkp, vkq) = (v[k * m + p], v[k * m + q]);
                    v[k * m + p] = c * vkp - s * vkq;
                    v[k * m + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..m).map(|i| a[i * m + i]).collect(), v)
}

/// The smallest eigenvalue of the symmetric `m x m` matrix `a` (row-major) and its unit
/// eigenvector (the matrices here have at most [`MAX_SCORES`] rows): what a matrix that is
/// not positive definite is reported by.
pub fn smallest_eigen(a: &[f64], m: usize) -> (f64, Vec<f64>) {
    let (values, v) = symmetric_eigen(a, m);
    let i = (0..m)
        .min_by(|&i, &j| values[i].total_cmp(&values[j]))
        .expect("invariant: a matrix has a row");
    (values[i], (0..m).map(|k| v[k * m + i]).collect())
}

/// The normal-score correlation of some of a study's inputs, ready for the kernels.
#[derive(Debug, Clone, PartialEq)]
pub struct Copula {
    /// Slots of the correlated inputs, ascending: score row `j` is input `inputs[j]`.
    inputs: Vec<usize>,
    /// Lower Cholesky factor of their correlation matrix, row-major, `m x m`.
    chol: Vec<f64>,
}

/// A correlation matrix that is not positive definite: its smallest eigenvalue and the unit
/// eigenvector (over the copula's inputs) that shows which inputs break it.
#[derive(Debug, Clone, PartialEq)]
pub struct NotPositiveDefinite {
    pub eigenvalue: f64,
    pub vector: Vec<f64>,
}

impl Copula {
    /// The copula of the inputs at `inputs` (ascending slots, at most [`MAX_SCORES`]) with the
    /// symmetric, unit-diagonal correlation matrix `corr` (row-major, in the order of
    /// `inputs`).
    ///
    /// # Errors
    /// [`NotPositiveDefinite`] when `corr` has no Cholesky factor.
    pub fn new(inputs: Vec<usize>, corr: &[f64]) -> Result<Self, NotPositiveDefinite> {
        let m = inputs.len();
        assert!(
            m <= MAX_SCORES && corr.len() == m * m,
            "invariant: a copula of at most {MAX_SCORES} inputs and its m x m matrix"
        );
        match cholesky(corr, m) {
            Some(chol) => Ok(Self { inputs, chol }),
            None => {
                let (eigenvalue, vector) = smallest_eigen(corr, m);
                Err(NotPositiveDefinite { eigenvalue, vector })
            }
        }
    }

    /// Slots of the correlated inputs, ascending.
    pub fn inputs(&self) -> &[usize] {
        &self.inputs
    }

    /// Entry `(j, k)` of the lower Cholesky factor (f64; zero above the diagonal).
    pub fn factor(&self, j: usize, k: usize) -> f64 {
        self.chol[j * self.inputs.len() + k]
    }

    /// Mark the correlated inputs' descriptors with their score rows (`Descriptor::row`).
    pub fn mark(&self, dists: &mut [Descriptor]) {
        for (j, &slot) in self.inputs.iter().enumerate() {
            dists[slot].row = j as u32 + 1;
        }
    }

    /// The factor as the kernels read it: row `j` in records `2j` and `2j + 1`, entry `k` at
    /// `p[k % 8]` of record `2j + k / 8`, rounded once to f32, zero above the diagonal.
    pub fn records(&self) -> Vec<Descriptor> {
        let m = self.inputs.len();
        let mut out = Vec::with_capacity(2 * m);
        for j in 0..m {
            for half in 0..2 {
                let mut p = [0.0f32; 8];
                for (k, pk) in p.iter_mut().enumerate() {
                    let col = 8 * half + k;
                    if col <= j {
                        *pk = self.chol[j * m + col] as f32;
                    }
                }
                out.push(Descriptor {
                    kind: KIND_COPULA,
                    slot: j as u32,
                    row: 0,
                    pad: 0,
                    p,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    #[test]
    fn cholesky_reproduces_the_matrix() {
        let a = [1.0, -0.8, 0.3, -0.8, 1.0, 0.1, 0.3, 0.1, 1.0];
        let l = cholesky(&a, 3).expect("positive definite");
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| l[i * 3 + k] * l[j * 3 + k]).sum();
                assert!((s - a[i * 3 + j]).abs() < 1e-15, "L L^T [{i}][{j}] = {s}");
            }
        }
        assert_eq!(l[1], 0.0, "lower triangular");
    }

    #[test]
    fn a_matrix_that_is_not_positive_definite_is_named_by_its_eigenvalue() {
        // Three inputs each correlated at -0.9 with the others: eigenvalues 1.9, 1.9, -0.8.
        let a = [1.0, -0.9, -0.9, -0.9, 1.0, -0.9, -0.9, -0.9, 1.0];
        let e = Copula::new(vec![0, 3, 5], &a).expect_err("not positive definite");
        assert!((e.eigenvalue + 0.8).abs() < 1e-12, "{e:?}");
        let s = 1.0 / 3f64.sqrt();
        assert!(
            e.vector.iter().all(|v| (v.abs() - s).abs() < 1e-9),
            "the eigenvector of -0.8 is (1, 1, 1)/sqrt 3: {:?}",
            e.vector
        );
        let (l, v) = smallest_eigen(&[2.0, 1.0, 1.0, 2.0], 2);
        assert!(
            (l - 1.0).abs() < 1e-15 && (v[0] + v[1]).abs() < 1e-15,
            "{l} {v:?}"
        );
    }

    #[test]
    fn eigenvalues_of_known_matrices() {
        let sorted = |a: Vec<f64>, m| {
            let mut e = symmetric_eigen(&a, m).0;
            e.sort_by(f64::total_cmp);
            e
        };
        // [[2, 1], [1, 2]]: 1 and 3.
        let e = sorted(vec![2.0, 1.0, 1.0, 2.0], 2);
        assert!(
            (e[0] - 1.0).abs() < 1e-14 && (e[1] - 3.0).abs() < 1e-14,
            "{e:?}"
        );
        // The second-difference matrix [[2,-1,0],[-1,2,-1],[0,-1,2]]: 2 - sqrt 2, 2, 2 + sqrt 2.
        let e = sorted(vec![2.0, -1.0, 0.0, -1.0, 2.0, -1.0, 0.0, -1.0, 2.0], 3);
        let r = 2f64.sqrt();
        for (x, want) in e.iter().zip([2.0 - r, 2.0, 2.0 + r]) {
            assert!((x - want).abs() < 1e-13, "{e:?}");
        }
        assert!(symmetric_eigen(&[], 0).0.is_empty(), "empty");
    }

    #[test]
    fn records_hold_the_rows_of_the_factor() {
        let a = [1.0, 0.5, 0.5, 1.0];
        let c = Copula::new(vec![2, 7], &a).expect("positive definite");
        let r = c.records();
        assert_eq!(r.len(), 4, "two records a row");
        assert_eq!(r[0].p, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], "row 0");
        assert_eq!(r[2].p[..2], [0.5, (0.75f64.sqrt()) as f32], "row 1");
        assert!(r.iter().all(|d| d.kind == KIND_COPULA), "kind");
        let mut dists = [Descriptor::zeroed(); 8];
        c.mark(&mut dists);
        assert_eq!(
            (dists[2].row, dists[7].row, dists[0].row),
            (1, 2, 0),
            "rows"
        );
    }

    #[test]
    fn spearman_and_pearson_convert_both_ways() {
        for r in [-0.99, -0.8, 0.0, 0.3, 0.95] {
            assert!((spearman_of_pearson(pearson_of_spearman(r)) - r).abs() < 1e-14);
        }
        assert!((pearson_of_spearman(-0.8) + 0.813_473_286_151_6).abs() < 1e-12);
    }
}
