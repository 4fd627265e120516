//! Importance sampling in the standard space: point `j` is `u_j = c + z_j`, `z_j` standard
//! normal from counter `(j, IMPORTANCE_STREAM)` ([`super::draws`]), with the likelihood ratio
//! `w_j = phi(u_j) / phi(u_j - c) = exp(-c.z_j - |c|^2/2)`, computed as one exponential of a
//! sum (no ratio of densities that underflow). The estimate `P = mean(1[fail] w)` is exact in
//! expectation for any center `c`; near the design point its variance is small.
//!
//! Points are index-addressable, so any range of them can be evaluated apart (a shard, a
//! backend's batch) and the sums merged in index order.

use super::dot;
use super::draws::{IMPORTANCE_STREAM, normals};
use serde::{Deserialize, Serialize};

/// Importance sampling of one study: where and how many.
#[derive(Debug, Clone, PartialEq)]
pub struct Importance {
    /// The center `c` of the sampling density (the design point).
    pub center: Vec<f64>,
    pub key: [u32; 2],
}

/// The running sums of importance sampling over samples in index order.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ImportanceSums {
    pub samples: u64,
    pub failures: u64,
    /// Samples whose inputs the model rejects (counted as not failing).
    pub invalid: u64,
    /// Sum of `1[fail] w` and of its square.
    pub sum_w: f64,
    pub sum_w2: f64,
}

/// The estimate of importance sampling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImportanceEstimate {
    pub probability: f64,
    pub std_error: f64,
    pub cov: f64,
    /// `P -/+ 1.96 std_error`, the lower end at least 0.
    pub ci95: [f64; 2],
    /// Kish's effective sample size of the failing samples' weights, `(sum w)^2 / sum w^2`:
    /// how many equally weighted failures the estimate is worth.
    pub ess: f64,
}

impl Importance {
    /// Point `index` into `u`; returns its log-weight.
    pub fn point(&self, index: u64, u: &mut [f64]) -> f64 {
        normals(self.key, index, IMPORTANCE_STREAM, 0, u);
        let log_w = -dot(&self.center, u) - 0.5 * dot(&self.center, &self.center);
        u.iter_mut().zip(&self.center).for_each(|(x, c)| *x += c);
        log_w
    }
}

impl ImportanceSums {
    /// Add one sample: its log-weight, whether it fails and whether it is valid.
    pub fn add(&mut self, log_w: f64, failed: bool, valid: bool) {
        self.samples += 1;
        if !valid {
            self.invalid += 1;
        } else if failed {
            let w = log_w.exp();
            self.failures += 1;
            self.sum_w += w;
            self.sum_w2 += w * w;
        }
    }

    /// Merge the sums of the samples that follow.
    pub fn merge(&mut self, o: &ImportanceSums) {
        self.samples += o.samples;
        self.failures += o.failures;
        self.invalid += o.invalid;
        self.sum_w += o.sum_w;
        self.sum_w2 += o.sum_w2;
    }

    /// The sums of consecutive parts (batches, in index order), folded from zero in that
    /// order: a run split anywhere between parts folds to the same bits.
    pub fn fold<'a>(parts: impl IntoIterator<Item = &'a ImportanceSums>) -> Self {
        let mut all = Self::default();
        parts.into_iter().for_each(|p| all.merge(p));
        all
    }

    /// The estimate, its standard error (sample variance of `1[fail] w` over `n`) and interval.
    pub fn estimate(&self) -> ImportanceEstimate {
        let n = self.samples as f64;
        let p = self.sum_w / n;
        let var = if self.samples > 1 {
            ((self.sum_w2 - n * p * p) / (n - 1.0)).max(0.0)
        } else {
            f64::NAN
        };
        let se = (var / n).sqrt();
        ImportanceEstimate {
            probability: p,
            std_error: se,
            cov: se / p,
            ci95: [(p - 1.96 * se).max(0.0), p + 1.96 * se],
            ess: if self.sum_w2 > 0.0 {
                self.sum_w * self.sum_w / self.sum_w2
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_shifted_density_estimates_a_far_normal_tail() {
        // P(Z >= 5) = 2.866515718791939e-7 (scipy.stats.norm.sf(5)), from 20 000 samples.
        let is = Importance {
            center: vec![5.0, 0.0],
            key: [1, 2],
        };
        let mut sums = ImportanceSums::default();
        let mut u = [0.0; 2];
        for j in 0..20_000 {
            let lw = is.point(j, &mut u);
            sums.add(lw, u[0] >= 5.0, true);
        }
        let e = sums.estimate();
        let exact = 2.866_515_718_791_939e-7;
        // Within 4 standard errors (a fixed stream: the check must not fail 1 seed in 20).
        assert!((e.probability - exact).abs() < 4.0 * e.std_error, "{e:?}");
        assert!(
            e.cov < 0.02,
            "near the design point the CoV is small: {}",
            e.cov
        );
        // Half the samples fail, each with weight about 2P.
        assert!(
            (sums.failures as f64 / 20_000.0 - 0.5).abs() < 0.02,
            "{}",
            sums.failures
        );
    }

    #[test]
    fn sums_merge_in_order_to_the_whole() {
        let is = Importance {
            center: vec![1.0],
            key: [3, 4],
        };
        let (mut whole, mut a, mut b) = Default::default();
        let mut u = [0.0];
        for j in 0..1000u64 {
            let lw = is.point(j, &mut u);
            let part: &mut ImportanceSums = if j < 400 { &mut a } else { &mut b };
            part.add(lw, u[0] > 1.5, j % 97 != 0);
            ImportanceSums::add(&mut whole, lw, u[0] > 1.5, j % 97 != 0);
        }
        a.merge(&b);
        assert_eq!(a.samples, whole.samples, "count");
        assert!((a.sum_w - whole.sum_w).abs() <= 1e-12 * whole.sum_w, "sums");
        assert_eq!(whole.invalid, 11, "every 97th sample is invalid");
    }
}
