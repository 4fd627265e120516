//! Sobol' indices by the pick-freeze design: matrices `A` and `B` of `N` points each and, for
//! every coordinate `i`, `AB_i` (`A` with column `i` from `B`): `(2 + d) N` evaluations. First
//! order by Saltelli et al. (2010), `S_i = mean(f(B) (f(AB_i) - f(A))) / V`, total by Jansen
//! (1999), `ST_i = mean((f(A) - f(AB_i))^2) / (2 V)`, `V` the variance of `f(A)` and `f(B)`
//! together; 95% intervals by a bootstrap over the rows.
//!
//! `A` and `B` are the two halves of one `2d`-dimensional design: the scrambled Sobol'
//! sequence of `sampling::design` (its directions and nested scramble) or Philox draws, each
//! coordinate a standard normal score, so the study's marginals and copula apply through
//! `sampling::nataf`.

use super::draws::{SOBOL_STREAM, normals, uniform};
use crate::sampling::design::{SOBOL_BITS, directions, owen_scramble, sobol_unit};
use crate::sampling::philox::draw;
use crate::sampling::special::normal_quantile;
use serde::{Deserialize, Serialize};

/// One estimate of the indices: the variance, the first-order and the total indices.
type Estimate = (f64, Vec<f64>, Vec<f64>);

/// The design of a Sobol'-index study.
#[derive(Debug, Clone)]
pub struct SobolPlan {
    d: usize,
    n: u64,
    key: [u32; 2],
    /// Direction numbers and scramble key of each of the `2d` coordinates (quasi-random);
    /// empty for Philox draws.
    sobol: Vec<([u32; SOBOL_BITS], u32)>,
}

/// One index with its bootstrap interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IndexEstimate {
    pub value: f64,
    pub ci95: [f64; 2],
}

/// The indices of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SobolIndices {
    /// Rows whose `f(A)`, `f(B)` and every `f(AB_i)` are finite: the ones used.
    pub rows: u64,
    pub variance: f64,
    pub first: Vec<IndexEstimate>,
    pub total: Vec<IndexEstimate>,
}

impl SobolPlan {
    /// `n` rows over `d` coordinates; `quasi`: the scrambled Sobol' design (`2d` at most
    /// `sampling::design::MAX_SOBOL_DIMS`, `n` below 2^32), else Philox draws.
    pub fn new(d: usize, n: u64, key: [u32; 2], quasi: bool) -> Self {
        let sobol = if quasi {
            (0..2 * d)
                .map(|c| (directions(c), draw(key, c as u64, 0, SOBOL_STREAM)[0]))
                .collect()
        } else {
            Vec::new()
        };
        Self { d, n, key, sobol }
    }

    /// Points to evaluate: `A`, then `B`, then each `AB_i`, `n` rows each.
    pub fn points(&self) -> u64 {
        (2 + self.d as u64) * self.n
    }

    /// Point `k` of [`SobolPlan::points`] into `u` (`d` coordinates).
    pub fn point(&self, k: u64, u: &mut [f64]) {
        let (m, j) = (k / self.n, k % self.n);
        match m {
            0 => self.half(j, 0, u),
            1 => self.half(j, 1, u),
            _ => {
                let i = (m - 2) as usize;
                self.half(j, 0, u);
                let mut b = vec![0.0; self.d];
                self.half(j, 1, &mut b);
                u[i] = b[i];
            }
        }
    }

    /// Row `j` of `A` (`half` 0) or `B` (1).
    fn half(&self, j: u64, half: usize, u: &mut [f64]) {
        if self.sobol.is_empty() {
            let base = (half * self.d.div_ceil(2)) as u32;
            normals(self.key, j, SOBOL_STREAM, base, u);
            return;
        }
        for (a, x) in u.iter_mut().enumerate() {
            let (dirs, key) = &self.sobol[half * self.d + a];
            let w = owen_scramble(sobol_unit(j as u32, dirs), *key);
            *x = normal_quantile((f64::from(w) + 0.5) / 4_294_967_296.0);
        }
    }

    /// The indices of an output whose value at point `k` is `f[k]`, with `bootstrap`
    /// resamples of the rows for the intervals.
    pub fn indices(&self, f: &[f64], bootstrap: u32) -> SobolIndices {
        let (n, d) = (self.n as usize, self.d);
        let col = |m: usize, j: usize| f[m * n + j];
        let rows: Vec<usize> = (0..n)
            .filter(|&j| (0..2 + d).all(|m| col(m, j).is_finite()))
            .collect();
        let estimate = |pick: &dyn Fn(usize) -> usize| -> Estimate {
            let r = rows.len();
            let (mut s1, mut s2) = (0.0, 0.0);
            for k in 0..r {
                let j = rows[pick(k)];
                for x in [col(0, j), col(1, j)] {
                    s1 += x;
                    s2 += x * x;
                }
            }
            let mean = s1 / (2 * r) as f64;
            let var = s2 / (2 * r) as f64 - mean * mean;
            let (mut first, mut total) = (vec![0.0; d], vec![0.0; d]);
            for k in 0..r {
                let j = rows[pick(k)];
                let (fa, fb) = (col(0, j), col(1, j));
                for i in 0..d {
                    let fab = col(2 + i, j);
                    first[i] += fb * (fab - fa);
                    total[i] += (fa - fab) * (fa - fab);
                }
            }
            let scale = r as f64 * var;
            first.iter_mut().for_each(|x| *x /= scale);
            total.iter_mut().for_each(|x| *x /= 2.0 * scale);
            (var, first, total)
        };
        let (variance, first, total) = estimate(&|k| k);
        let r = rows.len() as u64;
        let replicates: Vec<Estimate> = (0..bootstrap)
            .map(|b| {
                estimate(&|k| {
                    let w = draw(self.key, k as u64, b, SOBOL_STREAM | 2);
                    (uniform(w[0], w[1]) * r as f64) as usize
                })
            })
            .collect();
        let interval = |value: f64, pick: &dyn Fn(&Estimate) -> f64| {
            let mut v: Vec<f64> = replicates.iter().map(pick).collect();
            v.sort_by(f64::total_cmp);
            let at = |q: f64| {
                v.get(((v.len() as f64 - 1.0) * q).round() as usize)
                    .copied()
            };
            IndexEstimate {
                value,
                ci95: [at(0.025).unwrap_or(f64::NAN), at(0.975).unwrap_or(f64::NAN)],
            }
        };
        SobolIndices {
            rows: r,
            variance,
            first: (0..d).map(|i| interval(first[i], &|e| e.1[i])).collect(),
            total: (0..d).map(|i| interval(total[i], &|e| e.2[i])).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evaluate(plan: &SobolPlan, d: usize, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
        let mut u = vec![0.0; d];
        (0..plan.points())
            .map(|k| {
                plan.point(k, &mut u);
                f(&u)
            })
            .collect()
    }

    #[test]
    fn an_additive_model_has_its_variance_shares_and_they_sum_to_one() {
        // f = u0 + 2 u1 + 3 u2: S_i = T_i = c_i^2 / 14.
        for quasi in [true, false] {
            let plan = SobolPlan::new(3, 4096, [5, 6], quasi);
            let f = evaluate(&plan, 3, |u| u[0] + 2.0 * u[1] + 3.0 * u[2]);
            let s = plan.indices(&f, 200);
            let sum: f64 = s.first.iter().map(|e| e.value).sum();
            for (i, c) in [1.0, 4.0, 9.0].iter().enumerate() {
                let want = c / 14.0;
                for e in [s.first[i], s.total[i]] {
                    // Within twice the half-width (about 4 standard errors) of the interval.
                    let w = e.ci95[1] - e.ci95[0];
                    assert!(
                        e.ci95[0] - w / 2.0 <= want && want <= e.ci95[1] + w / 2.0,
                        "quasi {quasi} {i}: {e:?} {want}"
                    );
                    assert!(w < 0.1, "quasi {quasi} {i}: a useful interval {e:?}");
                }
            }
            assert!((sum - 1.0).abs() < 0.05, "quasi {quasi}: sum {sum}");
        }
    }

    #[test]
    fn an_interaction_shows_in_the_total_index_only() {
        // f = u0 + u1 u2: V = 2, S0 = 1/2, S1 = S2 = 0, T1 = T2 = 1/2.
        let plan = SobolPlan::new(3, 8192, [1, 9], true);
        let f = evaluate(&plan, 3, |u| u[0] + u[1] * u[2]);
        let s = plan.indices(&f, 200);
        for (e, want) in [
            (s.first[0], 0.5),
            (s.first[1], 0.0),
            (s.total[1], 0.5),
            (s.total[2], 0.5),
        ] {
            assert!(e.ci95[0] <= want && want <= e.ci95[1], "{e:?} {want}");
        }
    }

    #[test]
    fn rows_with_a_non_finite_value_are_left_out() {
        let plan = SobolPlan::new(2, 64, [2, 3], false);
        let mut f = evaluate(&plan, 2, |u| u[0] + u[1]);
        f[5] = f64::NAN; // row 5 of A
        f[64 * 3 + 7] = f64::INFINITY; // row 7 of AB_1
        assert_eq!(plan.indices(&f, 10).rows, 62, "two rows dropped");
    }
}
