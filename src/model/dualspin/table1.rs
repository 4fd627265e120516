//! The first paper's Table 1 ("Comparison of analytical predictions and numerical
//! integrations") as data: its two spacecraft configurations, the (sigma, eta) of each row and
//! the paper's ratios T/T* and P/P*.

use super::eom::Groups;

/// One row of Table 1.
pub struct Row {
    /// Spacecraft configuration (1 or 2).
    pub config: u8,
    pub alpha: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub sigma: f64,
    pub eta: f64,
    /// Whether eta is the optimal one (minimum |T|, Eq. 8) for this sigma.
    pub eta_optimal: bool,
    /// The paper's T/T*.
    pub t_ratio: f64,
    /// The paper's P/P*.
    pub p_ratio: f64,
}

/// Configuration 1's alpha: the source text is cut off after "alpha = 0.". 0.9 is what the golden
/// cases use, and with it the ratios agree with the paper's within 0.05.
pub const CFG1_ALPHA: f64 = 0.9;

/// Table 1 of the paper, as transcribed in `tests/data/table1_paper.csv`; rho = 0 and r = 0 on
/// every row (the paper's bushing is fixed to the platform), gamma = 0 (`docs/dualspin.md` §2).
pub const ROWS: [Row; 8] = [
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

/// The stiffest row (sigma = 30, eta = 37.5) needs 1.3e6 right-hand sides with RK4, above the
/// default budget.
pub const RHS_BUDGET: u64 = 4_000_000;

impl Row {
    /// The row's groups: rho = r = gamma = 0.
    pub fn groups(&self) -> Groups {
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
