//! The isoprobabilistic (Nataf) transform between a study's inputs and independent standard
//! normals `u`, in f64, for the methods that work in the standard space (FORM, importance
//! sampling, subset simulation, Sobol' indices). The coordinates of `u` are the dispersed
//! inputs in slot order; the correlated ones are mixed by the copula's Cholesky factor exactly
//! as the kernels mix their draws' normal scores (`kernels::common`), so `u` is the vector of
//! those scores: `y = L u`, `x_i = F_i^-1(Phi(y_i))`.

use super::copula::Copula;
use super::dist::Distribution;

/// The transform of one study's inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Nataf {
    /// Every input slot's distribution (fixed ones included).
    dists: Vec<Distribution>,
    /// The slots of the standard coordinates: the dispersed inputs, ascending.
    dims: Vec<usize>,
    /// Lower Cholesky factor over `dims` (`d x d`, row-major): the copula's rows for its inputs,
    /// the identity elsewhere.
    chol: Vec<f64>,
}

impl Nataf {
    /// The transform of inputs `dists` (slot order) correlated by `copula`.
    pub fn new(dists: Vec<Distribution>, copula: Option<&Copula>) -> Self {
        let dims: Vec<usize> = (0..dists.len()).filter(|&s| !dists[s].is_fixed()).collect();
        let d = dims.len();
        let mut chol = vec![0.0; d * d];
        for a in 0..d {
            chol[a * d + a] = 1.0;
        }
        if let Some(c) = copula {
            let pos = |slot: usize| dims.iter().position(|&s| s == slot);
            for (j, &sj) in c.inputs().iter().enumerate() {
                for (k, &sk) in c.inputs().iter().enumerate().take(j + 1) {
                    if let (Some(a), Some(b)) = (pos(sj), pos(sk)) {
                        chol[a * d + b] = c.factor(j, k);
                    }
                }
            }
        }
        Self { dists, dims, chol }
    }

    /// Number of standard coordinates (dispersed inputs).
    pub fn dims(&self) -> usize {
        self.dims.len()
    }

    /// The slot of each standard coordinate.
    pub fn slots(&self) -> &[usize] {
        &self.dims
    }

    /// The inputs (every slot) at standard point `u`.
    pub fn to_physical(&self, u: &[f64]) -> Vec<f64> {
        let d = self.dims.len();
        let mut x: Vec<f64> = self.dists.iter().map(Distribution::mean).collect();
        for (a, &slot) in self.dims.iter().enumerate() {
            let y: f64 = (0..=a).map(|b| self.chol[a * d + b] * u[b]).sum();
            x[slot] = self.dists[slot].at_score(y);
        }
        x
    }

    /// The standard point of inputs `x` (every slot): scores `y`, then `u = L^-1 y`.
    pub fn to_standard(&self, x: &[f64]) -> Vec<f64> {
        let d = self.dims.len();
        let mut u = vec![0.0; d];
        for (a, &slot) in self.dims.iter().enumerate() {
            let y = self.dists[slot].score_of(x[slot]);
            let s: f64 = (0..a).map(|b| self.chol[a * d + b] * u[b]).sum();
            u[a] = (y - s) / self.chol[a * d + a];
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::copula::Copula;

    fn sample_dists() -> Vec<Distribution> {
        vec![
            Distribution::Normal { mean: 2.0, sd: 0.5 },
            Distribution::Fixed(7.0),
            Distribution::Uniform { min: 1.0, max: 3.0 },
            Distribution::LogNormal {
                mu: 0.1,
                sigma: 0.3,
            },
            Distribution::TruncatedNormal {
                mean: 1.0,
                sd: 2.0,
                min: 0.0,
                max: 4.0,
            },
            Distribution::Triangular {
                min: -1.0,
                mode: 0.5,
                max: 2.0,
            },
        ]
    }

    #[test]
    fn scores_map_to_the_quantiles_of_the_marginals() {
        // Phi(1) = 0.841344746068543 (scipy.stats.norm.cdf): each marginal's quantile there.
        let p = 0.841_344_746_068_543_f64;
        let d = sample_dists();
        assert!((d[0].at_score(1.0) - 2.5).abs() < 1e-14, "normal");
        assert!(
            (d[2].at_score(1.0) - (1.0 + 2.0 * p)).abs() < 1e-14,
            "uniform"
        );
        assert!(
            (d[3].at_score(1.0) - 0.4f64.exp()).abs() < 1e-14,
            "lognormal"
        );
        // Triangular(-1, 0.5, 2): F(x) = 1 - (2 - x)^2 / 4.5 above the mode.
        let tri = 2.0 - ((1.0 - p) * 4.5).sqrt();
        assert!((d[5].at_score(1.0) - tri).abs() < 1e-13, "triangular");
        for dist in &d[2..] {
            for y in [-8.0, -5.0, -3.0, -0.4, 0.0, 0.7, 2.5, 5.0, 8.0] {
                let x = dist.at_score(y);
                let phi = 0.5 * (1.0 + libm_erf(y));
                assert!((dist.cdf(x) - phi).abs() < 1e-12, "{dist:?} {y}");
                // Beyond 5 sd a bounded value sits within a few ulps of its end.
                if y.abs() <= 5.0 {
                    let back = dist.score_of(x);
                    assert!((back - y).abs() < 1e-7, "{dist:?}: {y} back as {back}");
                }
            }
        }
    }

    /// erf(y / sqrt 2) through the project's erfc (checked against tables in `special`).
    fn libm_erf(y: f64) -> f64 {
        1.0 - crate::sampling::special::erfc(y / std::f64::consts::SQRT_2)
    }

    #[test]
    fn the_transform_round_trips_and_mixes_correlated_scores() {
        let d = sample_dists();
        // Slots 0 and 3 correlated at 0.6 (Pearson of the scores).
        let c = Copula::new(vec![0, 3], &[1.0, 0.6, 0.6, 1.0]).expect("positive definite");
        let t = Nataf::new(d, Some(&c));
        assert_eq!(
            t.slots(),
            &[0, 2, 3, 4, 5],
            "the fixed slot takes no coordinate"
        );
        let u = [0.3, -1.2, 0.8, 2.0, -0.5];
        let x = t.to_physical(&u);
        assert_eq!(x[1], 7.0, "the fixed value");
        assert!((x[0] - 2.15).abs() < 1e-14, "slot 0 reads u0 alone");
        // Slot 3's score is 0.6 u0 + 0.8 u2 = 0.82.
        assert!(
            (x[3] - (0.1f64 + 0.3 * 0.82).exp()).abs() < 1e-14,
            "{}",
            x[3]
        );
        let back = t.to_standard(&x);
        for (a, b) in back.iter().zip(&u) {
            assert!((a - b).abs() < 1e-9, "{back:?} against {u:?}");
        }
    }
}
