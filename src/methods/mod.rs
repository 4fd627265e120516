//! The study methods beyond plain Monte Carlo, over a limit-state function of the standard
//! space (`sampling::nataf`): FORM and SORM ([`form`]), importance sampling around a design
//! point ([`importance`]), subset simulation ([`subset`]) and Sobol' indices ([`sobol`]).
//!
//! Each method takes the model as a closure, so the same code serves the f64 model (FORM) and
//! batches evaluated on a backend (the others). Their randomness is counter-based
//! ([`draws`]): a method's result is a pure function of the study, whatever evaluates it.

pub mod draws;
pub mod form;
pub mod importance;
pub mod sobol;
pub mod subset;

/// Points evaluated together: one backend batch (a few MB of inputs and records).
pub const BATCH_POINTS: usize = 1 << 16;

/// Euclidean norm.
fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
