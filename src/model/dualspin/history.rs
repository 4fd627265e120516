//! The time history of one coning run, recorded with the f64 reference simulation.
//!
//! Role: the samples that `sim::simulate` reduces to T*_37, T*_fit and P*, kept for plotting and
//! for export: the same grid, step, horizon, step cap, quasi-static start, RK4 on
//! `(th2, th3, du1, u2, u3, u4, u5)` and stop on growth as `sim.rs` (§6-§7 of
//! `docs/dualspin.md`), built from its public pieces so that [`record`] and `sim::simulate`
//! see the same samples bit for bit (the tests check it through `sim::measure`). The f32 twin
//! keeps no history (its record is a fixed 45 words), which is why the history is f64.
//!
//! Units: nondimensional (`J = 1`, `Omega = 1`); times in units of tau, rates in units of Omega.
//! No I/O and no validation here.

use super::eom::{Dynamics, ExactModel, Groups, State};
use super::sim::{self, SimOptions};
use std::f64::consts::E;

/// One sample of the protocol grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// `k dtau` (tau).
    pub tau: f64,
    /// Transverse rates `(u2, u3) = (omega2, omega3)`, the platform's inertial angular velocity
    /// on c2 and c3 (Omega).
    pub omega: [f64; 2],
    /// Bending angles `(th2, th3)` (rad).
    pub theta: [f64; 2],
}

impl Sample {
    /// `|omega_t| = sqrt(u2² + u3²)` (Omega).
    pub fn omega_t(&self) -> f64 {
        self.omega[0].hypot(self.omega[1])
    }
}

/// The samples of one run, from `tau = 0` to `tau_stop`.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// Sample spacing (tau).
    pub dtau: f64,
    /// Samples `k = 0..=k_stop`; the run stopped early if the state became non-finite.
    pub samples: Vec<Sample>,
}

impl History {
    /// Time of the last sample (tau).
    pub fn tau_stop(&self) -> f64 {
        self.samples.last().map_or(0.0, |s| s.tau)
    }

    /// The first sample of the fit window `[0.4 tau_stop, tau_stop]`, the rule of `sim::measure`.
    pub fn fit_start(&self) -> usize {
        let from = 0.4 * self.tau_stop();
        self.samples
            .iter()
            .position(|s| s.tau >= from)
            .unwrap_or(self.samples.len())
    }

    /// The `(u2, u3)` samples in the form `sim::measure` reduces.
    pub fn rates(&self) -> Vec<[f64; 2]> {
        self.samples.iter().map(|s| s.omega).collect()
    }
}

/// Runs the exact model of §3 by the protocol of `sim::simulate` and keeps every sample.
pub fn record(g: &Groups, opts: &SimOptions) -> History {
    let model = ExactModel::new(g);
    let grid = sim::grid(g);
    let rhs = |y: &State| {
        let mut x = *y;
        x[2] = g.rho + y[2];
        model.rhs(&x)
    };
    let mut y = sim::initial_state(g, opts.xi0);
    y[2] = 0.0;
    let last = grid
        .last_sample
        .min(opts.rhs_budget / (sim::RHS_PER_STEP * grid.substeps));
    let grow_limit = E * E * opts.xi0;
    let sample = |k: usize, y: &State| Sample {
        tau: k as f64 * grid.dtau,
        omega: [y[3], y[4]],
        theta: [y[0], y[1]],
    };
    let mut samples = vec![sample(0, &y)];
    let mut grew = false;
    let mut finite = true;
    while (samples.len() as u64) <= last && !grew && finite {
        for _ in 0..grid.substeps {
            sim::rk4_step(&mut y, grid.h, rhs);
        }
        finite = y.iter().all(|v| v.is_finite());
        samples.push(sample(samples.len(), &y));
        grew = y[3].hypot(y[4]) >= grow_limit;
    }
    History {
        dtau: grid.dtau,
        samples,
    }
}

#[cfg(test)]
mod tests {
    use super::super::golden::CASES;
    use super::*;

    #[test]
    fn history_is_the_reference_run() {
        // G01 and G02 decay to the horizon, G07 stops on growth, G11 is fast and unstable.
        for c in [&CASES[0], &CASES[1], &CASES[6], &CASES[10]] {
            let opts = SimOptions::default();
            let h = record(&c.groups, &opts);
            let r = sim::simulate(&c.groups, &opts);
            assert_eq!(h.tau_stop(), r.tau_stop, "{}: tau_stop", c.id);
            assert_eq!(h.dtau, r.dtau, "{}: dtau", c.id);
            let m = sim::measure(&h.rates(), h.dtau, opts.xi0).expect("a finite run");
            assert_eq!(m.t_fit, r.t_fit, "{}: T*_fit from the same samples", c.id);
            assert_eq!(m.t_37, r.t_37, "{}: T*_37", c.id);
            assert_eq!(m.p_star, r.p_star, "{}: P*", c.id);
            let max_bending = h
                .samples
                .iter()
                .map(|s| s.theta[0].hypot(s.theta[1]))
                .fold(0.0, f64::max);
            assert_eq!(max_bending, r.max_bending, "{}: bending angles", c.id);
        }
    }

    #[test]
    fn rhs_budget_shortens_the_history() {
        let c = &CASES[1];
        let opts = SimOptions {
            rhs_budget: 4000,
            ..SimOptions::default()
        };
        let h = record(&c.groups, &opts);
        let r = sim::simulate(&c.groups, &opts);
        assert_eq!(h.tau_stop(), r.tau_stop, "capped tau_stop");
        assert!(
            h.samples.len() as u64 * 3 <= 1000 + 3,
            "{} samples at 3 steps per sample",
            h.samples.len()
        );
    }

    #[test]
    fn fit_start_follows_measure() {
        let h = History {
            dtau: 0.5,
            samples: (0..=10)
                .map(|k| Sample {
                    tau: f64::from(k) * 0.5,
                    omega: [1.0, 0.0],
                    theta: [0.0, 0.0],
                })
                .collect(),
        };
        assert_eq!(h.fit_start(), 4, "first tau >= 0.4 * 5 = 2");
    }
}
