//! Simulation of coning decay or growth and the measurement of T* and P*, f64 reference.
//!
//! Role: the measurement protocol of `docs/dualspin.md` §6 (quasi-static start from Eqs. 25-26,
//! sample grid, horizon, stop on growth, T*_37, T*_fit and P*) on top of a fixed-step RK4 in tau
//! with the step rule and step cap of §7. The integrator keeps the platform rate as the deviation
//! `du1 = u1 - rho` (§7) so that the f32 twin, which needs it to resolve the slow drift of u1, can
//! mirror this loop exactly; the reduction [`measure`] works on host-side f64 samples and is shared.
//!
//! Units: nondimensional (`J = 1`, `Omega = 1`); times in units of tau, rates in units of Omega.
//! No I/O, no threads, no validation of the groups (the study does that).

use super::energy_sink::{cap_lambda, lambda, period};
use super::eom::{Dynamics, ExactModel, Groups, State};
use super::linear::{self, LinearMode};
use std::f64::consts::{E, TAU};

/// Samples per shortest period of the grid (§6).
const SAMPLES_PER_PERIOD: f64 = 64.0;
/// Horizon in units of `|T_lin|` (§6).
const HORIZON_T: f64 = 2.5;
/// Horizon margin in units of the shortest period (§6).
const HORIZON_P: f64 = 10.0;
/// Absolute horizon cap, in tau (§6).
const TAU_MAX: f64 = 20_000.0;
/// The fit window starts at this fraction of `tau_stop` (§6): it excludes the transients.
const FIT_FROM: f64 = 0.4;

/// Right-hand sides per step of either integrator (four stages).
pub const RHS_PER_STEP: u64 = 4;

/// How the f32 kernel integrates a trajectory (§7, §7b). The f64 reference of this module is
/// always RK4 at the stiff step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Lawson's integrating-factor RK4: the steady-spin linearization advanced exactly, RK4 on
    /// the rest, one step per sample every [`LAWSON_STRIDE`] points of the grid, whatever the
    /// stiffness.
    #[default]
    Lawson,
    /// Classical RK4 at `h <= 1/s_bound` (the stiff bending root sets the step).
    Rk4,
}

/// Points of the grid (64 per shortest period) per Lawson step and sample: the nonlinear rest,
/// of the order of the amplitude squared, is integrated at this step to within the protocol's
/// resolution of a decaying run (docs/dualspin.md §7b, which gives the growing runs' error).
pub const LAWSON_STRIDE: u64 = 4;

impl Integrator {
    /// The name studies and the command line use.
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Lawson => "lawson",
            Integrator::Rk4 => "rk4",
        }
    }

    /// The integrator named `s`.
    pub fn parse(s: &str) -> Option<Self> {
        [Integrator::Lawson, Integrator::Rk4]
            .into_iter()
            .find(|i| i.name() == s)
    }
}

/// Options of one simulated case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Initial transverse rate `xi0 = omega_t / Omega` (§6; 0.01 by default).
    pub xi0: f64,
    /// Most right-hand-side evaluations per case (8e5 by default). A case that would need more
    /// is `Capped`.
    pub rhs_budget: u64,
    /// How the f32 kernel integrates (the f64 reference here is RK4 whatever it says).
    pub integrator: Integrator,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            xi0: 0.01,
            rhs_budget: 800_000,
            integrator: Integrator::Lawson,
        }
    }
}

/// How a case ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Reached the horizon or stopped on growth; all measures are valid (T37 may still be NaN).
    Ok,
    /// Hit the step cap first: T*_fit and P* come from the partial window, T37 may be NaN.
    Capped,
    /// Fewer than three samples in the fit window, or a fit without a finite result.
    Undetermined,
    /// The state became non-finite; the measures are NaN.
    Diverged,
}

/// The sample grid and step of one case (§6, §7), shared with the f32 twin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The dominant root of the linearized system (§3b), which sets the horizon.
    pub mode: LinearMode,
    /// Sample spacing `min(P, P_lin, 2 pi)/64` (tau).
    pub dtau: f64,
    /// RK4 steps per sample, `ceil(dtau s_bound)`, so that `h <= 1/s_bound`.
    pub substeps: u64,
    /// RK4 step `dtau / substeps` (tau).
    pub h: f64,
    /// Index of the last sample before the horizon `min(2.5|T_lin| + 10 min(P, P_lin), 20000)`.
    pub last_sample: u64,
}

/// T*_37, T*_fit and P* of one run (§6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measures {
    /// First time ln|w| crosses ln xi0 -/+ 1, negative for growth, NaN if never (tau).
    pub t_37: f64,
    /// `-1/slope` of ln|w| over `[0.4 tau_stop, tau_stop]` (tau).
    pub t_fit: f64,
    /// `2 pi/|slope|` of the unwrapped `atan2(u3, u2)` over the same window (tau).
    pub p_star: f64,
}

/// The outcome of one simulated case.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimResult {
    /// T*_fit (tau); positive for decay, negative for growth.
    pub t_fit: f64,
    /// T*_37 (tau); report it only next to `t_fit` (§6).
    pub t_37: f64,
    /// P*, the C-frame period of coning (tau).
    pub p_star: f64,
    /// How the run ended.
    pub status: Status,
    /// RK4 steps taken.
    pub steps: u64,
    /// Time of the last sample (tau).
    pub tau_stop: f64,
    /// Sample spacing (tau).
    pub dtau: f64,
    /// RK4 step (tau).
    pub h: f64,
    /// `T_lin` of the cubic (§3b) (tau).
    pub t_lin: f64,
    /// `P_lin` of the cubic (§3b) (tau).
    pub p_lin: f64,
    /// Largest bending `sqrt(th2² + th3²)` over the samples (rad).
    pub max_bending: f64,
}

/// The grid, step and horizon of §6-§7 (the step cap is applied by the caller).
pub fn grid(g: &Groups) -> Grid {
    let mode = linear::dominant_mode(g);
    let p_min = period(g).min(mode.p_lin);
    let dtau = p_min.min(TAU) / SAMPLES_PER_PERIOD;
    let substeps = ((dtau * linear::s_bound(g)).ceil() as u64).max(1);
    let tau_end = (HORIZON_T * mode.t_lin.abs() + HORIZON_P * p_min).min(TAU_MAX);
    Grid {
        mode,
        dtau,
        substeps,
        h: dtau / substeps as f64,
        last_sample: (tau_end / dtau).floor() as u64,
    }
}

/// The quasi-static start of §6: coning `u = (rho, xi0, 0)` and the paper's steady forced bending,
/// Eqs. 25-26 at tau = 0, as printed and as the golden values use it.
///
/// Printed Eq. 25b (`th3 = v sin - u cos`) does not solve Eq. 24b; the rotating forced solution is
/// `th3 = -u cos - v sin`, which has `th3' = -v lam` at tau = 0. The printed sign excites a bending
/// transient: T*_fit barely moves (< 2e-3) but T*_37 does (G01: 10.66 here, 8.68 with `-v lam`).
pub fn initial_state(g: &Groups, xi0: f64) -> State {
    let lam = lambda(g);
    let den = g.sigma * g.sigma + g.eta * g.eta * lam * lam;
    let u = xi0 * cap_lambda(g) * g.sigma / den;
    let v = xi0 * cap_lambda(g) * g.eta * lam / den;
    [-v, -u, g.rho, xi0, 0.0, u * lam, v * lam]
}

/// One classical RK4 step of `y' = f(y)`.
pub fn rk4_step<const N: usize>(y: &mut [f64; N], h: f64, f: impl Fn(&[f64; N]) -> [f64; N]) {
    let stage = |y: &[f64; N], k: &[f64; N], c: f64| -> [f64; N] {
        std::array::from_fn(|i| y[i] + c * k[i])
    };
    let k1 = f(y);
    let k2 = f(&stage(y, &k1, 0.5 * h));
    let k3 = f(&stage(y, &k2, 0.5 * h));
    let k4 = f(&stage(y, &k3, h));
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

/// Simulates one case with the exact model of §3.
pub fn simulate(g: &Groups, opts: &SimOptions) -> SimResult {
    simulate_with(&ExactModel::new(g), g, opts)
}

/// Simulates one case with any right-hand side (the exact model or the §3a variant).
///
/// The integrated state is `(th2, th3, du1, u2, u3, u4, u5)` with `u1 = rho + du1` (§7).
pub fn simulate_with<D: Dynamics>(model: &D, g: &Groups, opts: &SimOptions) -> SimResult {
    let grid = grid(g);
    let rhs = |y: &State| {
        let mut x = *y;
        x[2] = g.rho + y[2];
        model.rhs(&x)
    };
    let mut y = initial_state(g, opts.xi0);
    y[2] = 0.0;
    let reachable = opts.rhs_budget / (RHS_PER_STEP * grid.substeps);
    let last = grid.last_sample.min(reachable);
    let grow_limit = E * E * opts.xi0;
    let mut samples = vec![[y[3], y[4]]];
    let mut max_bending = bending(&y);
    let mut grew = false;
    let mut finite = true;
    while (samples.len() as u64) <= last && !grew && finite {
        for _ in 0..grid.substeps {
            rk4_step(&mut y, grid.h, rhs);
        }
        finite = y.iter().all(|v| v.is_finite());
        samples.push([y[3], y[4]]);
        max_bending = max_bending.max(bending(&y));
        grew = y[3].hypot(y[4]) >= grow_limit;
    }
    let k_stop = samples.len() - 1;
    let measures = if finite {
        measure(&samples, grid.dtau, opts.xi0)
    } else {
        None
    };
    let status = match measures {
        _ if !finite => Status::Diverged,
        None => Status::Undetermined,
        Some(_) if !grew && last < grid.last_sample => Status::Capped,
        Some(_) => Status::Ok,
    };
    let m = measures.unwrap_or(Measures {
        t_37: f64::NAN,
        t_fit: f64::NAN,
        p_star: f64::NAN,
    });
    SimResult {
        t_fit: m.t_fit,
        t_37: m.t_37,
        p_star: m.p_star,
        status,
        steps: k_stop as u64 * grid.substeps,
        tau_stop: k_stop as f64 * grid.dtau,
        dtau: grid.dtau,
        h: grid.h,
        t_lin: grid.mode.t_lin,
        p_lin: grid.mode.p_lin,
        max_bending,
    }
}

/// The bending angle `sqrt(th2² + th3²)` (rad).
fn bending(y: &State) -> f64 {
    y[0].hypot(y[1])
}

/// The reduction of §6 from samples `(u2, u3)` at `k dtau`, `k = 0..`, the last one at `tau_stop`.
/// `None` when the fit window holds fewer than three samples or a fit is not finite.
///
/// Host-side f64 with centred sums, so that f32 samples from the twin reduce the same way.
pub fn measure(samples: &[[f64; 2]], dtau: f64, xi0: f64) -> Option<Measures> {
    let y0 = xi0.ln();
    let log_w: Vec<f64> = samples.iter().map(|w| w[0].hypot(w[1]).ln() - y0).collect();
    let phase = unwrapped_phase(samples);
    let tau_stop = (samples.len() - 1) as f64 * dtau;
    let fit_from = FIT_FROM * tau_stop;
    let first = (0..samples.len()).find(|&k| k as f64 * dtau >= fit_from)?;
    if samples.len() - first < 3 {
        return None;
    }
    let t_fit = -1.0 / ls_slope(&log_w[first..], first, dtau);
    let p_star = TAU / ls_slope(&phase[first..], first, dtau).abs();
    (t_fit.is_finite() && p_star.is_finite()).then(|| Measures {
        t_37: crossing_time(&log_w, dtau),
        t_fit,
        p_star,
    })
}

/// T*_37: the first time `ln(|w|/xi0)` reaches -1 (decay, positive) or +1 (growth, negative),
/// interpolated linearly between samples; NaN if neither is reached (§6).
fn crossing_time(log_w: &[f64], dtau: f64) -> f64 {
    for k in 1..log_w.len() {
        let (target, sign) = if log_w[k] <= -1.0 {
            (-1.0, 1.0)
        } else if log_w[k] >= 1.0 {
            (1.0, -1.0)
        } else {
            continue;
        };
        let frac = (target - log_w[k - 1]) / (log_w[k] - log_w[k - 1]);
        return sign * ((k - 1) as f64 + frac) * dtau;
    }
    f64::NAN
}

/// `atan2(u3, u2)` made continuous by taking each increment into `[-pi, pi]`.
fn unwrapped_phase(samples: &[[f64; 2]]) -> Vec<f64> {
    let mut out = Vec::with_capacity(samples.len());
    let mut prev_raw = samples[0][1].atan2(samples[0][0]);
    let mut acc = prev_raw;
    for w in samples {
        let raw = w[1].atan2(w[0]);
        let d = raw - prev_raw;
        acc += d - TAU * (d / TAU).round();
        prev_raw = raw;
        out.push(acc);
    }
    out
}

/// Least-squares slope of `v[j]` against `tau = (first + j) dtau`, with centred sums (§6).
fn ls_slope(v: &[f64], first: usize, dtau: f64) -> f64 {
    let n = v.len() as f64;
    let tau = |j: usize| (first + j) as f64 * dtau;
    let t_mean = (0..v.len()).map(tau).sum::<f64>() / n;
    let v_mean = v.iter().sum::<f64>() / n;
    let (sxy, sxx) = v
        .iter()
        .enumerate()
        .fold((0.0, 0.0), |(sxy, sxx), (j, &vj)| {
            let dt = tau(j) - t_mean;
            (sxy + dt * (vj - v_mean), sxx + dt * dt)
        });
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::super::energy_sink::time_constant;
    use super::super::eom::BendingLinearModel;
    use super::super::golden::CASES;
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// T*_37, T*_fit and P* of `got` against `want`, each within its relative tolerance.
    fn assert_measures(label: &str, got: &SimResult, want: [f64; 3], tol: [f64; 3]) {
        let got = [got.t_37, got.t_fit, got.p_star];
        for (((name, g), w), t) in ["T37", "Tfit", "P"].iter().zip(got).zip(want).zip(tol) {
            assert!(rel(g, w) < t, "{label}: {name} {g} vs {w}");
        }
    }

    /// `(sigma, eta, T/T*, P/P*)` of the paper's Table 1, configuration 1 (alpha = 0.9, gamma = 0).
    const TABLE1_CFG1: [[f64; 4]; 5] = [
        [0.3, 0.375, 0.78, 0.83],
        [3.0, 3.75, 0.99, 0.98],
        [30.0, 37.5, 0.96, 0.99],
        [3.0, 1.0, 0.93, 0.97],
        [3.0, 10.0, 1.00, 0.99],
    ];

    /// The same for configuration 2 (alpha = 1.2, beta1 = 1.1, beta2 = 0.8).
    const TABLE1_CFG2: [[f64; 4]; 3] = [
        [0.15, 0.136, 1.06, 0.71],
        [1.5, 1.36, 1.06, 0.98],
        [15.0, 13.6, 0.98, 0.99],
    ];

    fn table1_groups(alpha: f64, beta1: f64, beta2: f64, row: &[f64; 4]) -> Groups {
        Groups {
            alpha,
            beta1,
            beta2,
            gamma: 0.0,
            rho: 0.0,
            r: 0.0,
            sigma: row[0],
            eta: row[1],
        }
    }

    #[test]
    fn golden_grid_and_steps_match() {
        for c in CASES.iter() {
            let r = simulate(&c.groups, &SimOptions::default());
            assert_eq!(r.status, Status::Ok, "{}", c.id);
            assert_eq!(r.steps, c.rk4_steps, "{}: steps", c.id);
            assert!(
                rel(r.h, c.rk4_h) < 1e-14,
                "{}: h {} vs {}",
                c.id,
                r.h,
                c.rk4_h
            );
            assert!(rel(r.dtau, c.dtau) < 1e-14, "{}: dtau", c.id);
            assert!(rel(r.tau_stop, c.tau_stop) < 1e-14, "{}: tau_stop", c.id);
            assert!(
                rel(r.max_bending, c.max_bending) < 1e-5,
                "{}: max bending",
                c.id
            );
        }
    }

    #[test]
    fn golden_rk4_f64_check_is_reproduced() {
        for c in CASES.iter() {
            let r = simulate(&c.groups, &SimOptions::default());
            assert_measures(&c.id, &r, c.rk4, [1e-9; 3]);
        }
    }

    #[test]
    fn golden_reference_is_within_rel_tol() {
        for c in CASES.iter() {
            let r = simulate(&c.groups, &SimOptions::default());
            assert_measures(&c.id, &r, c.reference, c.rel_tol);
        }
    }

    #[test]
    fn golden_analytic_block() {
        for c in CASES.iter() {
            let t = time_constant(&c.groups);
            assert!(rel(t, c.t_eq5) < 1e-9, "{}: T (Eq. 5)", c.id);
            assert!(
                rel(period(&c.groups), c.p_eq27) < 1e-9,
                "{}: P (Eq. 27)",
                c.id
            );
        }
    }

    #[test]
    fn table1_ratios_match_the_paper() {
        let opts = SimOptions {
            rhs_budget: 4000000,
            ..SimOptions::default()
        };
        let cfg1 = TABLE1_CFG1
            .iter()
            .map(|row| table1_groups(0.9, 0.8, 0.6, row));
        let cfg2 = TABLE1_CFG2
            .iter()
            .map(|row| table1_groups(1.2, 1.1, 0.8, row));
        let rows = TABLE1_CFG1.iter().chain(&TABLE1_CFG2);
        for (g, row) in cfg1.chain(cfg2).zip(rows) {
            let r = simulate(&g, &opts);
            assert_eq!(r.status, Status::Ok, "{g:?}");
            let t_ratio = time_constant(&g) / r.t_fit;
            let p_ratio = period(&g) / r.p_star;
            assert!(
                (t_ratio - row[2]).abs() < 0.05,
                "{g:?}: T/T* {t_ratio} vs {}",
                row[2]
            );
            assert!(
                (p_ratio - row[3]).abs() < 0.05,
                "{g:?}: P/P* {p_ratio} vs {}",
                row[3]
            );
        }
    }

    #[test]
    fn both_models_give_the_same_measures() {
        let g = CASES[1].groups;
        let opts = SimOptions::default();
        let exact = simulate(&g, &opts);
        let lin = simulate_with(&BendingLinearModel { groups: g }, &g, &opts);
        let want = [exact.t_37, exact.t_fit, exact.p_star];
        assert_measures("bending-linear vs exact", &lin, want, [7e-4; 3]);
    }

    #[test]
    fn rigid_limit_cones_at_lambda_without_decay() {
        let g = Groups {
            sigma: 1e3,
            eta: 1e2,
            ..CASES[1].groups
        };
        let opts = SimOptions {
            rhs_budget: 200000,
            ..SimOptions::default()
        };
        let r = simulate(&g, &opts);
        let lam = lambda(&g);
        assert_eq!(
            r.status,
            Status::Capped,
            "the horizon is far beyond the cap"
        );
        assert!(
            r.t_fit.abs() > 1e4,
            "T*_fit = {}: no decay expected",
            r.t_fit
        );
        assert!(r.t_37.is_nan(), "T37 = {}: never reached", r.t_37);
        assert!(
            rel(r.p_star, TAU / lam.abs()) < 1e-3,
            "P* = {} vs 2 pi/lambda",
            r.p_star
        );
    }

    #[test]
    fn capped_case_still_fits_t_lin() {
        let c = &CASES[7];
        let opts = SimOptions {
            rhs_budget: 60000,
            ..SimOptions::default()
        };
        let r = simulate(&c.groups, &opts);
        assert_eq!(r.status, Status::Capped, "{}", c.id);
        assert!(
            4 * r.steps <= opts.rhs_budget,
            "{} steps over the cap",
            r.steps
        );
        assert!(
            rel(r.t_fit, c.t_lin) < 1.5e-3,
            "Tfit {} vs T_lin {}",
            r.t_fit,
            c.t_lin
        );
    }

    #[test]
    fn cap_below_one_sample_is_undetermined() {
        let opts = SimOptions {
            rhs_budget: 4,
            ..SimOptions::default()
        };
        let r = simulate(&CASES[1].groups, &opts);
        assert_eq!(
            r.status,
            Status::Undetermined,
            "no sample fits under the cap"
        );
        assert_eq!(r.steps, 0, "no step taken");
        assert!(
            r.t_fit.is_nan() && r.p_star.is_nan(),
            "measures must be NaN"
        );
    }

    #[test]
    fn huge_coning_diverges() {
        let opts = SimOptions {
            xi0: 1e3,
            ..SimOptions::default()
        };
        let r = simulate(&CASES[1].groups, &opts);
        assert_eq!(r.status, Status::Diverged, "{r:?}");
        assert!(r.t_fit.is_nan(), "measures must be NaN");
    }

    /// An exact spiral `xi0 e^{-tau/T} e^{2 pi i tau/P}` must give T*_fit = T*_37 = T and P* = P.
    #[test]
    fn measure_recovers_an_exact_spiral() {
        let (xi0, dtau) = (0.01, 0.05);
        for (t, p) in [(20.0, 7.0), (-15.0, -9.0)] {
            let samples: Vec<[f64; 2]> = (0..=1000)
                .map(|k| {
                    let tau = k as f64 * dtau;
                    let (s, c) = (TAU * tau / p).sin_cos();
                    let m = xi0 * (-tau / t).exp();
                    [m * c, m * s]
                })
                .collect();
            let m = measure(&samples, dtau, xi0).expect("1001 samples");
            assert!(rel(m.t_fit, t) < 1e-10, "Tfit {} vs {t}", m.t_fit);
            assert!(rel(m.t_37, t) < 1e-10, "T37 {} vs {t}", m.t_37);
            assert!(rel(m.p_star, p.abs()) < 1e-10, "P* {} vs {p}", m.p_star);
        }
    }

    #[test]
    fn measure_needs_three_samples_in_the_window() {
        assert!(
            measure(&[[0.01, 0.0], [0.009, 0.001]], 0.1, 0.01).is_none(),
            "2 samples"
        );
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |n: u32| {
            let mut y = [1.0];
            for _ in 0..n {
                rk4_step(&mut y, 1.0 / n as f64, |y| [-y[0]]);
            }
            (y[0] - (-1.0_f64).exp()).abs()
        };
        let order = (err(10) / err(20)).log2();
        assert!((order - 4.0).abs() < 0.1, "observed order {order}");
    }

    #[test]
    fn initial_state_is_eqs_25_26_as_printed() {
        let (g, xi0) = (CASES[8].groups, 0.01);
        let x = initial_state(&g, xi0);
        let lam = lambda(&g);
        let den = g.sigma * g.sigma + g.eta * g.eta * lam * lam;
        let u = xi0 * cap_lambda(&g) * g.sigma / den;
        let v = xi0 * cap_lambda(&g) * g.eta * lam / den;
        assert_eq!(
            x,
            [-v, -u, g.rho, xi0, 0.0, u * lam, v * lam],
            "Eqs. 25-26 at tau = 0"
        );
        // Eq. 24a holds at tau = 0: eta th2' + sigma th2 = xi0 Lambda sin 0.
        assert!((g.eta * x[5] + g.sigma * x[0]).abs() < 1e-15, "Eq. 24a");
    }

    #[test]
    #[ignore = "timing only: prints the cost of one RK4 step"]
    fn time_per_step() {
        let c = &CASES[7];
        let start = std::time::Instant::now();
        let r = simulate(&c.groups, &SimOptions::default());
        let us = start.elapsed().as_secs_f64() * 1e6 / r.steps as f64;
        println!("{}: {} steps, {us:.2} us per RK4 step", c.id, r.steps);
    }
}
