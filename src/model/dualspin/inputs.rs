//! Input forms of the dual-spin model: the paper's physical SI quantities (platform inertias
//! A1, A2 or system inertias I, J, then B1, B2, mA, mB, a, b, k, c, s, Omega, r) or the
//! nondimensional groups (alpha, beta1, beta2, rho, sigma, eta, r, omega, gamma), and the f64
//! groups of a physical design. The names, units and rules of each form's study inputs are
//! `study::inputs`.

use super::eom::Groups;

/// Which set of inputs a study or CSV gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Form {
    /// alpha, beta1, beta2, rho, sigma, eta, r, omega (default 1), gamma (default 0).
    #[serde(rename = "groups")]
    Groups,
    /// A1, A2, B1, B2, mA, mB, a, b, k, c, s, Omega, r (SI).
    #[serde(rename = "physical_A")]
    PhysicalA,
    /// I, J, B1, B2, mA, mB, a, b, k, c, s, Omega, r (SI); A1, A2 derived by Eq. 22.
    #[serde(rename = "physical_IJ")]
    PhysicalIJ,
}

impl Form {
    /// Name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Form::Groups => "nondimensional (groups)",
            Form::PhysicalA => "physical (A1, A2)",
            Form::PhysicalIJ => "physical (I, J)",
        }
    }

    /// Whether T and P are reported in seconds (physical) or in units of 1/Omega.
    pub fn is_physical(self) -> bool {
        self != Form::Groups
    }
}

/// f64 groups of a physical design (Eqs. 1, 2, 3, 22, gamma = M a b / J): used to check the
/// nominal design and by the f64 references of the tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalDerived {
    pub a1: f64,
    pub a2: f64,
    pub j: f64,
    pub alpha: f64,
    pub beta1: f64,
    pub beta2: f64,
    pub rho: f64,
    pub sigma: f64,
    pub eta: f64,
    pub gamma: f64,
}

/// Derive the groups from the 13 physical values of `form` (slot order).
pub fn derive(form: Form, x: &[f64]) -> PhysicalDerived {
    let (b1, b2, ma, mb, a, b, k, c, s, om) =
        (x[2], x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11]);
    let m = ma * mb / (ma + mb);
    let mab2 = m * (a + b) * (a + b);
    // Eq. 22 in the I, J form: A1 = I - B1, A2 = J - B2 - M (a + b)^2; otherwise
    // J = A2 + B2 + M (a + b)^2.
    let (a1, a2, j) = if form == Form::PhysicalIJ {
        (x[0] - b1, x[1] - b2 - mab2, x[1])
    } else {
        (x[0], x[1], x[1] + b2 + mab2)
    };
    PhysicalDerived {
        a1,
        a2,
        j,
        // Eqs. 1-3: the groups, inertias over J and rates over Omega.
        alpha: (a1 + b1) / j,
        beta1: b1 / j,
        beta2: (b2 + m * b * (a + b)) / j,
        rho: s / om,
        sigma: k / (j * om * om),
        eta: c / (j * om),
        // Not the paper's: the hinge-point group the full model needs (docs/dualspin.md §2).
        gamma: m * a * b / j,
    }
}

/// The model groups of one row of slot-ordered values (Eqs. 1-3, 22 for the physical forms).
pub fn groups(form: Form, x: &[f64]) -> Groups {
    if form == Form::Groups {
        return Groups {
            alpha: x[0],
            beta1: x[1],
            beta2: x[2],
            gamma: x[8],
            rho: x[3],
            r: x[6],
            sigma: x[4],
            eta: x[5],
        };
    }
    let d = derive(form, x);
    Groups {
        alpha: d.alpha,
        beta1: d.beta1,
        beta2: d.beta2,
        gamma: d.gamma,
        rho: d.rho,
        r: x[12],
        sigma: d.sigma,
        eta: d.eta,
    }
}

/// The rate T and P are divided by in one row of slot-ordered values: omega of the groups
/// form, Omega (rad/s) of the physical ones.
pub fn rate(form: Form, x: &[f64]) -> f64 {
    if form == Form::Groups { x[7] } else { x[11] }
}
