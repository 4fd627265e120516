//! Subset simulation (Au and Beck 2001): `P(g <= 0)` as a product of conditional
//! probabilities `p0` of nested levels `g <= b_1`, `g <= b_2`, ..., each level's `N` samples
//! grown from the `N p0` best of the last by component-wise (modified) Metropolis chains in the
//! standard space. Every draw of chain `c` at level `l`, step `s`, coordinate `a` comes from
//! counter `(c, s << 12 | a, SUBSET_STREAM + l)`, so the run is a pure function of the study,
//! and the chains of a level step together: one batch of model evaluations a step, on either
//! backend.
//!
//! The CoV is Au and Beck's: `delta_l^2 = (1 - p_l) / (N p_l) (1 + gamma_l)`, `gamma_l` from
//! the correlation of the level indicator along the chains, summed over the levels (the levels
//! taken as uncorrelated, as in their paper), with their fully correlated bound beside it.

use super::draws::{SUBSET_STREAM, normal, normals, uniform};
use crate::sampling::philox::draw;
use serde::{Deserialize, Serialize};

/// How subset simulation runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SubsetOptions {
    /// Samples a level, `N`; `N p0` and `1 / p0` integers.
    pub level_samples: u64,
    /// Conditional probability of each intermediate level.
    pub p0: f64,
    /// Standard deviation of the component proposals.
    pub proposal_sd: f64,
    /// Most levels before the run gives up (the estimate is then an upper bound).
    pub max_levels: u32,
}

/// One level of a subset simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubsetLevel {
    /// The threshold `b` of the next level (0 at the last).
    pub threshold: f64,
    /// The fraction of this level's samples below it.
    pub probability: f64,
    /// Fraction of the chains' steps that moved (0 at level 0, drawn directly).
    pub acceptance: f64,
    /// Au and Beck's correlation factor `gamma` of the level.
    pub gamma: f64,
    pub cov: f64,
}

/// What subset simulation found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SubsetResult {
    /// The last level reached the failure domain (`b <= 0`); when false the estimate is the
    /// upper bound of the levels done.
    pub converged: bool,
    pub levels: Vec<SubsetLevel>,
    pub probability: f64,
    /// Au and Beck's CoV with the levels taken as uncorrelated, `sqrt(sum delta_l^2)`: the
    /// lower end of their bounds, and the one the interval uses.
    pub cov: f64,
    /// Their upper bound, the levels fully correlated: `sum delta_l`. Where the chains mix
    /// slowly over many levels (a far tail of one input) the spread of independent runs
    /// approaches it.
    pub cov_correlated_levels: f64,
    /// `P (1 -/+ 1.96 CoV)`, the lower end at least 0; not converged, `[0, bound]` with the
    /// bound `P(g <= b)` of the last threshold reached.
    pub ci95: [f64; 2],
    /// Samples a level, `N`.
    pub level_samples: u64,
    pub evaluations: u64,
}

/// A batch of points' margins: `u` row-major, `d` a point; an invalid sample's margin is NaN.
pub type Margins<'a, E> = &'a mut dyn FnMut(&[f64]) -> Result<Vec<f64>, E>;

/// Subset simulation over `d` standard coordinates with Philox key `key`.
pub fn subset<E>(
    d: usize,
    key: [u32; 2],
    opts: &SubsetOptions,
    g: Margins<'_, E>,
) -> Result<SubsetResult, E> {
    let n = opts.level_samples as usize;
    let nc = (n as f64 * opts.p0).round() as usize;
    let ns = n / nc;
    // Level 0: N independent points (N chains of one state).
    let mut u = vec![0.0; n * d];
    for (j, row) in u.chunks_mut(d).enumerate() {
        normals(key, j as u64, SUBSET_STREAM, 0, row);
    }
    let mut gs = eval_all(g, &u, d)?;
    let mut evaluations = n as u64;
    let (mut levels, mut acceptance, mut chains) = (Vec::new(), 0.0, n);
    // An invalid sample never leads a chain: its margin sorts as +inf.
    let key_of = |x: f64| if x.is_nan() { f64::INFINITY } else { x };
    let converged = loop {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| key_of(gs[a]).total_cmp(&key_of(gs[b])).then(a.cmp(&b)));
        let failing = gs.iter().filter(|&&x| x <= 0.0).count();
        let last = failing >= nc || levels.len() as u32 + 1 >= opts.max_levels;
        let threshold = if last {
            0.0
        } else {
            0.5 * (key_of(gs[order[nc - 1]]) + key_of(gs[order[nc]]))
        };
        let below: Vec<bool> = gs.iter().map(|&x| x <= threshold).collect();
        let p = below.iter().filter(|&&b| b).count() as f64 / n as f64;
        let gamma = chain_gamma(&below, chains, p);
        levels.push(SubsetLevel {
            threshold,
            probability: p,
            acceptance,
            gamma,
            cov: ((1.0 - p) / (n as f64 * p) * (1.0 + gamma)).sqrt(),
        });
        if last {
            break failing >= nc;
        }
        // The next level: chain c starts from the c-th best sample; states chain-major.
        let level = levels.len() as u32;
        let mut next_u = vec![0.0; n * d];
        let mut next_g = vec![0.0; n];
        for (c, &j) in order[..nc].iter().enumerate() {
            next_u[c * ns * d..(c * ns + 1) * d].copy_from_slice(&u[j * d..(j + 1) * d]);
            next_g[c * ns] = gs[j];
        }
        let mut moved = 0u64;
        let mut cand = vec![0.0; nc * d];
        for s in 1..ns {
            let changed: Vec<bool> = (0..nc)
                .map(|c| {
                    let from = &next_u[(c * ns + s - 1) * d..(c * ns + s) * d];
                    let draws = Draws {
                        key,
                        level,
                        chain: c as u64,
                        step: s as u32,
                    };
                    draws.propose(opts.proposal_sd, from, &mut cand[c * d..(c + 1) * d])
                })
                .collect();
            let rows: Vec<f64> = (0..nc)
                .filter(|&c| changed[c])
                .flat_map(|c| cand[c * d..(c + 1) * d].iter().copied())
                .collect();
            let values = eval_all(g, &rows, d)?;
            evaluations += values.len() as u64;
            let mut values = values.into_iter();
            for c in 0..nc {
                let (prev, here) = (c * ns + s - 1, c * ns + s);
                match changed[c].then(|| values.next()).flatten() {
                    Some(v) if v <= threshold => {
                        next_u[here * d..(here + 1) * d].copy_from_slice(&cand[c * d..(c + 1) * d]);
                        next_g[here] = v;
                        moved += 1;
                    }
                    _ => {
                        next_u.copy_within(prev * d..(prev + 1) * d, here * d);
                        next_g[here] = next_g[prev];
                    }
                }
            }
        }
        acceptance = moved as f64 / (nc * (ns - 1)).max(1) as f64;
        (u, gs, chains) = (next_u, next_g, nc);
    };
    let probability: f64 = levels.iter().map(|l| l.probability).product();
    let cov = levels.iter().map(|l| l.cov * l.cov).sum::<f64>().sqrt();
    let cov_correlated_levels = levels.iter().map(|l| l.cov).sum::<f64>();
    // Short of the failure domain, P(g <= 0) is at most P(g <= b) of the last threshold.
    let bound: f64 = levels[..levels.len() - 1]
        .iter()
        .map(|l| l.probability)
        .product();
    Ok(SubsetResult {
        converged,
        probability,
        cov,
        cov_correlated_levels,
        ci95: if converged {
            [
                probability * (1.0 - 1.96 * cov).max(0.0),
                probability * (1.0 + 1.96 * cov),
            ]
        } else {
            [0.0, bound]
        },
        level_samples: opts.level_samples,
        evaluations,
        levels,
    })
}

/// The margins of the points `u` (`d` a point), a backend batch at a time.
fn eval_all<E>(g: Margins<'_, E>, u: &[f64], d: usize) -> Result<Vec<f64>, E> {
    let mut out = Vec::with_capacity(u.len() / d.max(1));
    for batch in u.chunks(super::BATCH_POINTS * d.max(1)) {
        out.extend(g(batch)?);
    }
    Ok(out)
}

/// The draws of one step of one chain.
struct Draws {
    key: [u32; 2],
    level: u32,
    chain: u64,
    step: u32,
}

impl Draws {
    /// The modified Metropolis candidate from `from` into `to`: each coordinate `x` proposes
    /// `x + sd e` and keeps it with probability `min(1, phi(x') / phi(x))`. Whether any moved.
    fn propose(&self, sd: f64, from: &[f64], to: &mut [f64]) -> bool {
        let mut changed = false;
        for (a, (x, y)) in from.iter().zip(to.iter_mut()).enumerate() {
            let w = draw(
                self.key,
                self.chain,
                self.step << 12 | a as u32,
                SUBSET_STREAM + self.level,
            );
            let xi = x + sd * normal(w[0], w[1]);
            let keep = uniform(w[2], w[3]) < (0.5 * (x * x - xi * xi)).exp();
            *y = if keep { xi } else { *x };
            changed |= keep;
        }
        changed
    }
}

/// Au and Beck's `gamma = 2 sum_k (1 - k/ns) rho(k)` of the indicator `below` over `chains`
/// chains of equal length, stored chain-major, with level probability `p`.
fn chain_gamma(below: &[bool], chains: usize, p: f64) -> f64 {
    let ns = below.len() / chains;
    let r0 = p * (1.0 - p);
    if ns < 2 || r0 <= 0.0 {
        return 0.0;
    }
    let n = below.len() as f64;
    (1..ns)
        .map(|k| {
            let pairs: usize = (0..chains)
                .map(|c| {
                    let ch = &below[c * ns..(c + 1) * ns];
                    (0..ns - k).filter(|&i| ch[i] && ch[i + k]).count()
                })
                .sum();
            let rk = pairs as f64 / (n - (k * chains) as f64) - p * p;
            2.0 * (1.0 - k as f64 / ns as f64) * rk / r0
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    fn run(d: usize, seed: u64, n: u64, g: impl Fn(&[f64]) -> f64) -> SubsetResult {
        let opts = SubsetOptions {
            level_samples: n,
            p0: 0.1,
            proposal_sd: 1.0,
            max_levels: 30,
        };
        let mut f = |u: &[f64]| Ok::<Vec<f64>, Infallible>(u.chunks(d).map(&g).collect());
        let key = crate::sampling::philox::key_of_seed(seed);
        match subset(d, key, &opts, &mut f) {
            Ok(r) => r,
            Err(e) => match e {},
        }
    }

    #[test]
    fn a_far_normal_tail_within_its_interval() {
        // P(Z >= 4) = 3.167124183311992e-5 (scipy.stats.norm.sf(4)): 5 levels.
        let r = run(2, 11, 4000, |u| 4.0 - u[0]);
        let exact = 3.167_124_183_311_992e-5;
        assert!(r.converged, "{r:?}");
        assert!(
            r.ci95[0] <= exact && exact <= r.ci95[1],
            "{exact} outside {:?}",
            r.ci95
        );
        assert_eq!(r.levels.len(), 5, "{:?}", r.levels);
        assert!(
            r.levels
                .iter()
                .skip(1)
                .all(|l| l.acceptance > 0.2 && l.acceptance < 0.9),
            "{:?}",
            r.levels
        );
        assert!(
            r.levels[0].gamma == 0.0 && r.levels[1].gamma > 0.0,
            "chains correlate"
        );
    }

    #[test]
    fn gamma_of_fully_correlated_chains() {
        // Two chains of four, each constant: rho(k) = 1, gamma = 2 (3/4 + 2/4 + 1/4) = 3.
        let below = [true, true, true, true, false, false, false, false];
        assert!(
            (chain_gamma(&below, 2, 0.5) - 3.0).abs() < 1e-12,
            "{}",
            chain_gamma(&below, 2, 0.5)
        );
        assert_eq!(chain_gamma(&below, 8, 0.5), 0.0, "independent samples");
    }

    #[test]
    fn the_same_seed_gives_the_same_bits() {
        let a = run(3, 5, 1000, |u| 3.0 - u[0] - 0.5 * u[2]);
        let b = run(3, 5, 1000, |u| 3.0 - u[0] - 0.5 * u[2]);
        assert_eq!(
            a.probability.to_bits(),
            b.probability.to_bits(),
            "deterministic"
        );
        assert_ne!(
            run(3, 6, 1000, |u| 3.0 - u[0] - 0.5 * u[2]).probability,
            a.probability,
            "seeded"
        );
    }
}
