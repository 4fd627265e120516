//! f64 reference of the energy-sink formulas (Eqs. 4, 2c, 5, 6, 8, 27, 29, sigma_min), written
//! directly from the paper, independently of the f32 kernel. The tests compare the kernel
//! against it and against the golden values; the chart and report code use it on the host. The
//! formulas read only the paper's groups of [`Groups`], not `gamma`.

use super::eom::Groups;

/// Eq. 4: `lambda = rho (alpha - 1) + beta1 - r`, the coning rate in C of the rigid spacecraft
/// and the bushing's excitation frequency, in units of Omega.
pub fn lambda(g: &Groups) -> f64 {
    g.rho * (g.alpha - 1.0) + g.beta1 - g.r
}

/// Eq. 2c: `Lambda = rho (alpha beta2 - beta1) + beta1 (beta2 - 1)`, the bending excitation.
pub fn cap_lambda(g: &Groups) -> f64 {
    g.rho * (g.alpha * g.beta2 - g.beta1) + g.beta1 * (g.beta2 - 1.0)
}

/// Eq. 5: T in units of 1/Omega; infinite (signed by Eq. 6, + when neutral) when the decay
/// rate vanishes.
pub fn time_constant(g: &Groups) -> f64 {
    let l = lambda(g);
    let cl = cap_lambda(g);
    let den = cl * cl * g.eta * (g.alpha * g.rho + g.beta1) * l;
    if den == 0.0 {
        return if eq6_product(g) < 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        };
    }
    (g.sigma * g.sigma + l * l * g.eta * g.eta) / den
}

/// Eq. 6: (alpha rho + beta1) lambda; stable when > 0.
pub fn eq6_product(g: &Groups) -> f64 {
    (g.alpha * g.rho + g.beta1) * lambda(g)
}

/// Eq. 8: |T|min over eta, in units of 1/Omega.
pub fn t_abs_min(g: &Groups) -> f64 {
    let cl = cap_lambda(g);
    let den = cl * cl * (g.alpha * g.rho + g.beta1).abs();
    if den == 0.0 {
        f64::INFINITY
    } else {
        2.0 * g.sigma / den
    }
}

/// Eq. 27: bending period P in units of 1/Omega.
pub fn period(g: &Groups) -> f64 {
    let l = lambda(g);
    if l == 0.0 {
        f64::INFINITY
    } else {
        std::f64::consts::TAU / l.abs()
    }
}

/// Eq. 29 divided by J Omega^3 xi^2.
pub fn dissipation_coefficient(g: &Groups) -> f64 {
    let l = lambda(g);
    let cl = cap_lambda(g);
    let num = g.eta * l * l * cl * cl;
    if num == 0.0 {
        0.0
    } else {
        num / (g.sigma * g.sigma + g.eta * g.eta * l * l)
    }
}

/// The sigma_min guideline: the stiffness below which a destabilizing |T| < T0 is possible.
pub fn sigma_min(g: &Groups, t0: f64) -> f64 {
    let cl = cap_lambda(g);
    0.5 * cl * cl * (t0 * (g.alpha * g.rho + g.beta1)).abs()
}

/// The damping that minimizes |T| (the "optimal" eta of Table 1): sigma / |lambda|.
pub fn eta_optimal(g: &Groups) -> f64 {
    g.sigma / lambda(g).abs()
}
