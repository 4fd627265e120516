//! The host side of the coning kernel, in f64 and the same for both backends: the precompute of
//! a trajectory's input ([`ConingCase::new`]) and the reduction of its finished record
//! ([`result_of`]).

use super::{Groups32, Input, Linear, Mat7, Trajectory, flags, integrator, rec, window_start};
use crate::model::dualspin::eom::Groups;
use crate::model::dualspin::propagator::{increment_matrix, steady_jacobian};
use crate::model::dualspin::sim::{
    self, Integrator, LAWSON_STRIDE, RHS_PER_STEP, SimOptions, SimResult, Status,
};

/// The host's side of [`Groups32`]: the rounding of the f64 groups and back.
impl Groups32 {
    /// Round f64 groups to f32 (once, to nearest).
    pub fn from_f64(g: &Groups) -> Self {
        g.map(|v| v as f32)
    }

    /// The same values in f64 (exact), for the host-side precompute.
    pub fn to_f64(&self) -> Groups {
        self.map(f64::from)
    }
}

/// Largest sample index a run may plan: `k - centre` must stay an exact f32 integer.
const MAX_SAMPLES: u64 = (1 << 24) - 1;

/// One trajectory as the host sees it: the kernel input plus the f64 grid that the results are
/// reported on. Built once per sample, identically for both backends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConingCase {
    /// What the kernel reads.
    pub input: Input,
    /// Initial transverse rate (Omega units).
    pub xi0: f64,
    /// Sample spacing (tau).
    pub dtau: f64,
    /// Integrator step (tau).
    pub h: f64,
    /// Integrator steps per sample.
    pub substeps: u64,
    /// Index of the last sample before the horizon, ignoring the step cap.
    pub last_sample: u64,
    /// `T_lin`, `P_lin` of the cubic (tau).
    pub t_lin: f64,
    pub p_lin: f64,
}

impl ConingCase {
    /// The precompute of one sample from its f32 groups: grid, step, horizon and budget
    /// (`sim::grid`, `opts.rhs_budget`), the quasi-static initial state (`sim::initial_state`),
    /// Lawson's matrices, all in f64 from the exact f32 values, then rounded once to f32. Never
    /// panics: non-finite groups give a degenerate plan (few samples) that the kernel flags.
    pub fn new(groups: Groups32, opts: &SimOptions) -> Self {
        let g = groups.to_f64();
        let grid = sim::grid(&g);
        // RK4 samples the grid, `grid.substeps` steps apart; Lawson takes one step per sample,
        // every `LAWSON_STRIDE` points of the grid.
        let (substeps, dtau, last_sample) = match opts.integrator {
            Integrator::Rk4 => (
                grid.substeps.clamp(1, u64::from(u32::MAX)),
                grid.dtau,
                grid.last_sample,
            ),
            Integrator::Lawson => (
                1,
                grid.dtau * LAWSON_STRIDE as f64,
                grid.last_sample / LAWSON_STRIDE,
            ),
        };
        let h = dtau / substeps as f64;
        let reachable = opts.rhs_budget / (RHS_PER_STEP * substeps);
        let k_last = last_sample.min(reachable).min(MAX_SAMPLES) as u32;
        let k1_pre = window_start(k_last);
        // Eqs. 25-26 at tau = 0: the quasi-static start of §6, with du1 = 0 (§7).
        let mut y = sim::initial_state(&g, opts.xi0);
        y[2] = 0.0;
        let (h2, h32) = ((0.5 * h) as f32, h as f32);
        let (code, linear) = match opts.integrator {
            Integrator::Rk4 => (integrator::RK4, Linear::zero()),
            Integrator::Lawson => (
                integrator::LAWSON,
                Linear::of(&g, f64::from(h32), f64::from(h2)),
            ),
        };
        let input = Input {
            groups,
            h2,
            h: h32,
            h6: (h / 6.0) as f32,
            substeps: substeps as u32,
            k_last,
            k1_pre,
            centre: (k1_pre + k_last) / 2,
            y0: opts.xi0.ln() as f32,
            y_init: y.map(|v| v as f32),
            integrator: code,
            linear,
        };
        Self {
            input,
            xi0: opts.xi0,
            dtau,
            h,
            substeps,
            last_sample,
            t_lin: grid.mode.t_lin,
            p_lin: grid.mode.p_lin,
        }
    }

    /// Whether the budget (or `MAX_SAMPLES`) cut the run short of the horizon.
    pub fn capped(&self) -> bool {
        u64::from(self.input.k_last) < self.last_sample
    }

    /// Most steps the kernel can take on this case: pass A plus the longest pass B.
    pub fn max_steps(&self) -> u64 {
        Self::max_steps_of(&self.input)
    }

    /// [`Self::max_steps`] from the input alone.
    pub fn max_steps_of(inp: &Input) -> u64 {
        (u64::from(inp.k_last) + u64::from(inp.k1_pre)) * u64::from(inp.substeps.max(1))
    }
}

impl Linear<f32> {
    /// RK4's: nothing.
    fn zero() -> Self {
        Self {
            lin: [[0.0; 7]; 7],
            inc: [[0.0; 7]; 7],
            half: [[0.0; 7]; 7],
        }
    }

    /// Lawson's matrices for steps `h` and `h2 = h/2` (the f32 values the kernel multiplies
    /// by): `L` rounded to f32 first, and the increments computed from that very `L`, so that
    /// the exact flow and the rest `N = f - L y` split the same right-hand side.
    fn of(g: &crate::model::dualspin::eom::Groups, h: f64, h2: f64) -> Self {
        let round = |m: &[[f64; 7]; 7]| -> Mat7<f32> { m.map(|r| r.map(|v| v as f32)) };
        let lin = round(&steady_jacobian(g));
        let l64 = lin.map(|r| r.map(f64::from));
        Self {
            lin,
            inc: round(&increment_matrix(&l64, h)),
            half: round(&increment_matrix(&l64, h2)),
        }
    }
}

// ---- Host: the reduction of a finished record (f64, shared by both backends) ----

/// The result of a finished record, in `sim.rs` terms. A record that is not `DONE` (a runner
/// fault) is reported as `Undetermined`.
pub fn result_of(case: &ConingCase, record: &[u32]) -> SimResult {
    let s = Trajectory::load(record);
    let done = (s.flags & flags::DONE) != 0;
    let diverged = (s.flags & flags::DIVERGED) != 0;
    let grew = (s.flags & flags::GREW) != 0;
    let m = if done && !diverged {
        measures(case, &s)
    } else {
        None
    };
    let status = match m {
        _ if done && diverged => Status::Diverged,
        None => Status::Undetermined,
        Some(_) if !grew && case.capped() => Status::Capped,
        Some(_) => Status::Ok,
    };
    let (t_37, t_fit, p_star) = m.unwrap_or((f64::NAN, f64::NAN, f64::NAN));
    let k_stop = u64::from(s.k_stop);
    SimResult {
        t_fit,
        t_37,
        p_star,
        status,
        steps: k_stop * case.substeps,
        tau_stop: k_stop as f64 * case.dtau,
        dtau: case.dtau,
        h: case.h,
        t_lin: case.t_lin,
        p_lin: case.p_lin,
        max_bending: f64::from(s.maxb2).sqrt(),
    }
}

/// Steps the kernel actually took on this record (both passes).
pub fn work_steps(record: &[u32]) -> u64 {
    u64::from(record[rec::STEPS])
}

/// Right-hand sides the kernel evaluated on this record (both passes).
pub fn work_rhs(record: &[u32]) -> u64 {
    RHS_PER_STEP * work_steps(record)
}

/// `sim.rs`'s fit window starts at the first sample with `k dtau >= FIT_FROM tau_stop` (f64).
const FIT_FROM: f64 = 0.4;

/// `(T*_37, T*_fit, P*)`, or `None` when the window holds fewer than three samples or a fit is not
/// finite (`sim::measure`).
fn measures(case: &ConingCase, s: &Trajectory) -> Option<(f64, f64, f64)> {
    let k_stop = f64::from(s.k_stop);
    let mut sums: [f64; 4] =
        std::array::from_fn(|i| f64::from(s.sums[i][0]) + f64::from(s.sums[i][1]));
    // The kernel sums from k1 = ceil(2 k_stop / 5). sim.rs compares rounded f64 times, and when
    // 5 divides k_stop its window can start one sample later: drop sample k1 then, subtracting
    // the very f32 terms the kernel added.
    let mut k1 = f64::from(s.k1);
    if k1 * case.dtau < FIT_FROM * (k_stop * case.dtau) {
        let j = (i64::from(s.k1) - i64::from(case.input.centre)) as f32;
        sums[0] -= f64::from(s.lw_first);
        sums[1] -= f64::from(j * s.lw_first);
        sums[2] -= f64::from(s.phi_first);
        sums[3] -= f64::from(j * s.phi_first);
        k1 += 1.0;
    }
    let n = k_stop - k1 + 1.0;
    if n < 3.0 {
        return None;
    }
    let jbar = 0.5 * (k1 + k_stop) - f64::from(case.input.centre);
    let sxx = n * (n * n - 1.0) / 12.0;
    let sxy_lw = sums[1] - jbar * sums[0];
    let sxy_phi = sums[3] - jbar * sums[2];
    let t_fit = -case.dtau * sxx / sxy_lw;
    let p_star = std::f64::consts::TAU * case.dtau * sxx / sxy_phi.abs();
    if !(t_fit.is_finite() && p_star.is_finite()) {
        return None;
    }
    let t_37 = if (s.flags & flags::CROSSED) != 0 {
        let (lw0, lw1) = (f64::from(s.lw_c0), f64::from(s.lw_c1));
        let (target, sign) = if lw1 <= -1.0 {
            (-1.0, 1.0)
        } else {
            (1.0, -1.0)
        };
        let frac = (target - lw0) / (lw1 - lw0);
        sign * (f64::from(s.k_cross - 1) + frac) * case.dtau
    } else {
        f64::NAN
    };
    Some((t_37, t_fit, p_star))
}
