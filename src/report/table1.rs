//! Table 1 of the first paper beside ours (`dispersion table1`), as Markdown.

use super::status_name;
use crate::model::dualspin::outcome::Outcome;
use crate::model::dualspin::sim::Status;
use crate::model::dualspin::table1::{CFG1_ALPHA, RHS_BUDGET, ROWS};
use std::fmt::Write as _;

/// The larger of `m` and `|d|`, NaN if either is: an undetermined run must show, not vanish in
/// `f64::max`.
fn worse(m: f64, d: f64) -> f64 {
    if m.is_nan() || d.is_nan() {
        f64::NAN
    } else {
        m.max(d.abs())
    }
}

/// The Markdown table and its notes: each row of [`ROWS`] beside its outcome, in order.
pub fn table1_markdown(outcomes: &[Outcome]) -> String {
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
         * Ours: the f32 twin (kernel `coning`) on the CPU, step cap {RHS_BUDGET}; T/T* uses \
         T*_fit (least squares over [0.4 tau_stop, tau_stop]), P/P* uses P* over the same window.\n\
         * Largest |ours - paper|: T/T* {worst_t:.3}, P/P* {worst_p:.3}.\n"
    );
    if !not_ok.is_empty() {
        let _ = writeln!(s, "* Runs not ok: {}.", not_ok.join(", "));
    }
    s
}
