//! `dispersion table1`: the paper's Table 1 ("Comparison of analytical predictions and numerical
//! integrations", first source paper) reproduced with the f32 twin on the CPU: for each row, T of
//! Eq. 5 against T*_fit of the simulation and P of Eq. 27 against P*, next to the paper's ratios.
//!
//! The ratio is taken with T*_fit, not T*_37 (the paper's "diminish by 37%" reading): T*_37 depends
//! on the initial conditions by up to ±40% at small sigma and can measure a transient
//! (`docs/dualspin.md` §6). T*_37 is printed for comparison.

use super::simulate::{Outcome, simulate_cases, status_name};
use crate::cli::Table1Args;
use crate::engine::BackendChoice;
use crate::model::dualspin::eom::Groups;
use crate::model::dualspin::sim::{SimOptions, Status};
use std::fmt::Write as _;

/// One row of Table 1.
struct Row {
    /// Spacecraft configuration (1 or 2).
    config: u8,
    alpha: f64,
    beta1: f64,
    beta2: f64,
    sigma: f64,
    eta: f64,
    /// Whether eta is the optimal one (minimum |T|, Eq. 8) for this sigma.
    eta_optimal: bool,
    /// The paper's T/T*.
    t_ratio: f64,
    /// The paper's P/P*.
    p_ratio: f64,
}

/// Configuration 1's alpha: the source text is cut off after "alpha = 0.". 0.9 is what the golden
/// cases use, and with it the ratios agree with the paper's within 0.05.
const CFG1_ALPHA: f64 = 0.9;

/// Table 1 of the paper, as transcribed in `tests/data/table1_paper.csv`; rho = 0 and r = 0 on
/// every row (the paper's bushing is fixed to the platform), gamma = 0 (`docs/dualspin.md` §2).
const ROWS: [Row; 8] = [
    cfg1(0.3, 0.375, true, 0.78, 0.83),
    cfg1(3.0, 3.75, true, 0.99, 0.98),
    cfg1(30.0, 37.5, true, 0.96, 0.99),
    cfg1(3.0, 1.0, false, 0.93, 0.97),
    cfg1(3.0, 10.0, false, 1.00, 0.99),
    cfg2(0.15, 0.136, 1.06, 0.71),
    cfg2(1.5, 1.36, 1.06, 0.98),
    cfg2(15.0, 13.6, 0.98, 0.99),
];

const fn cfg1(sigma: f64, eta: f64, eta_optimal: bool, t_ratio: f64, p_ratio: f64) -> Row {
    Row {
        config: 1,
        alpha: CFG1_ALPHA,
        beta1: 0.8,
        beta2: 0.6,
        sigma,
        eta,
        eta_optimal,
        t_ratio,
        p_ratio,
    }
}

const fn cfg2(sigma: f64, eta: f64, t_ratio: f64, p_ratio: f64) -> Row {
    Row {
        config: 2,
        alpha: 1.2,
        beta1: 1.1,
        beta2: 0.8,
        sigma,
        eta,
        eta_optimal: true,
        t_ratio,
        p_ratio,
    }
}

/// The stiffest row (sigma = 30, eta = 37.5) needs 3.3e5 RK4 steps, above the default cap.
const STEP_CAP: u64 = 1_000_000;

impl Row {
    fn groups(&self) -> Groups {
        Groups {
            alpha: self.alpha,
            beta1: self.beta1,
            beta2: self.beta2,
            gamma: 0.0,
            rho: 0.0,
            r: 0.0,
            sigma: self.sigma,
            eta: self.eta,
        }
    }
}

/// `table1`: print the table (and write it with `--markdown`).
pub fn table1_command(a: &Table1Args) -> anyhow::Result<()> {
    let opts = SimOptions {
        step_cap: STEP_CAP,
        ..SimOptions::default()
    };
    let groups: Vec<Groups> = ROWS.iter().map(Row::groups).collect();
    let outcomes = simulate_cases(&groups, &opts, BackendChoice::Cpu)?;
    let md = render(&outcomes);
    print!("{md}");
    if let Some(p) = &a.markdown {
        super::output::write_atomic(p, md.as_bytes())?;
    }
    Ok(())
}

/// The larger of `m` and `|d|`, NaN if either is: an undetermined run must show, not vanish in
/// `f64::max`.
fn worse(m: f64, d: f64) -> f64 {
    if m.is_nan() || d.is_nan() {
        f64::NAN
    } else {
        m.max(d.abs())
    }
}

/// The Markdown table and its notes.
fn render(outcomes: &[Outcome]) -> String {
    let mut s = String::from(
        "| config | alpha | beta1 | beta2 | sigma | eta | T (Eq. 5) | T*_fit | T*_37 \
         | T/T*_fit ours | T/T* paper | diff | P/P* ours | P/P* paper | diff |\n\
         |---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let (mut worst_t, mut worst_p) = (0.0_f64, 0.0_f64);
    let mut not_ok = Vec::new();
    for (i, (row, o)) in ROWS.iter().zip(outcomes).enumerate() {
        let (dt, dp) = (o.t_ratio() - row.t_ratio, o.p_ratio() - row.p_ratio);
        (worst_t, worst_p) = (worse(worst_t, dt), worse(worst_p, dp));
        if o.sim.status != Status::Ok {
            not_ok.push(format!("row {}: {}", i + 1, status_name(o.sim.status)));
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {}{} | {:.2} | {:.2} | {:.2} | {:.3} | {:.2} | {:+.3} \
             | {:.3} | {:.2} | {:+.3} |",
            row.config,
            row.alpha,
            row.beta1,
            row.beta2,
            row.sigma,
            row.eta,
            if row.eta_optimal { "" } else { " (a)" },
            o.t_eq5,
            o.sim.t_fit,
            o.sim.t_37,
            o.t_ratio(),
            row.t_ratio,
            dt,
            o.p_ratio(),
            row.p_ratio,
            dp
        );
    }
    let _ = write!(
        s,
        "\n(a) Non-optimal eta for the given sigma, as in the paper.\n\n\
         * Configuration 1: alpha is missing from the source text (\"alpha = 0.\"); \
         alpha = {CFG1_ALPHA} is assumed.\n\
         * rho = 0, r = 0 and gamma = 0 on every row. The paper's rows are those of \
         tests/data/table1_paper.csv.\n\
         * Ours: the f32 twin (kernel `coning`) on the CPU, step cap {STEP_CAP}; T/T* uses \
         T*_fit (least squares over [0.4 tau_stop, tau_stop]), P/P* uses P* over the same window.\n\
         * Largest |ours - paper|: T/T* {worst_t:.3}, P/P* {worst_p:.3}.\n"
    );
    if !not_ok.is_empty() {
        let _ = writeln!(s, "* Runs not ok: {}.", not_ok.join(", "));
    }
    s
}
