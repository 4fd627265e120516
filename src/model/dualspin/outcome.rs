//! One simulated case: the f32 twin's measures beside the energy-sink predictions.

use super::eom::Groups;
use super::sim::SimResult;

/// One simulated case: the twin's measures and the energy-sink predictions, all in tau.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The groups as given (the twin integrates them rounded to f32).
    pub groups: Groups,
    /// Eq. 5 T (tau).
    pub t_eq5: f64,
    /// Eq. 27 P (tau).
    pub p_eq27: f64,
    /// The twin's result (tau).
    pub sim: SimResult,
}

impl Outcome {
    /// `T/T*_fit`, the ratio of the paper's Table 1 (`docs/dualspin.md` §6: T*_37 can measure
    /// a transient, T*_fit cannot).
    pub fn t_ratio(&self) -> f64 {
        self.t_eq5 / self.sim.t_fit
    }

    /// `P/P*`.
    pub fn p_ratio(&self) -> f64 {
        self.p_eq27 / self.sim.p_star
    }
}
