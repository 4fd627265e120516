//! Input forms of the dual-spin model: the paper's physical SI quantities (platform inertias
//! A1, A2 or system inertias I, J, then B1, B2, mA, mB, a, b, k, c, s, Omega, r) or the
//! nondimensional groups (alpha, beta1, beta2, rho, sigma, eta, r, omega, gamma). The order of
//! each list is the slot order of the sampler.
//!
//! Validation of fixed values happens here (f64); the kernel flags sampled values that break
//! the same rules, per sample (`kernels::energy_sink::INVALID_RULES`).

use crate::error::InputProblem;
use crate::study::Input;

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

    /// The kernel's form code.
    pub fn code(self) -> u32 {
        use crate::kernels::energy_sink as k;
        match self {
            Form::Groups => k::FORM_GROUPS,
            Form::PhysicalA => k::FORM_PHYSICAL_A,
            Form::PhysicalIJ => k::FORM_PHYSICAL_IJ,
        }
    }

    /// Whether T and P are reported in seconds (physical) or in units of 1/Omega.
    pub fn is_physical(self) -> bool {
        self != Form::Groups
    }
}

/// One input of a form.
pub struct InputSpec {
    pub name: &'static str,
    pub unit: &'static str,
    pub default: Option<f64>,
    /// Check of a fixed value: `Err(what is allowed)`.
    pub check: fn(f64) -> Result<(), &'static str>,
}

/// Rule: strictly positive.
pub fn positive(x: f64) -> Result<(), &'static str> {
    if x > 0.0 { Ok(()) } else { Err("must be > 0") }
}
/// Rule: non-negative.
pub fn nonneg(x: f64) -> Result<(), &'static str> {
    if x >= 0.0 {
        Ok(())
    } else {
        Err("must be >= 0")
    }
}
fn any(_: f64) -> Result<(), &'static str> {
    Ok(())
}
fn beta2_rule(x: f64) -> Result<(), &'static str> {
    if x > 0.0 && x < 1.0 {
        Ok(())
    } else {
        Err("must be in (0, 1)")
    }
}

/// An input without a default.
pub const fn spec(
    name: &'static str,
    unit: &'static str,
    check: fn(f64) -> Result<(), &'static str>,
) -> InputSpec {
    InputSpec {
        name,
        unit,
        default: None,
        check,
    }
}

const GROUPS: [InputSpec; 9] = [
    spec("alpha", "1", positive),
    spec("beta1", "1", positive),
    spec("beta2", "1", beta2_rule),
    spec("rho", "1", any),
    spec("sigma", "1", nonneg),
    spec("eta", "1", nonneg),
    spec("r", "1", any),
    InputSpec {
        name: "omega",
        unit: "rad/s",
        default: Some(1.0),
        check: positive,
    },
    InputSpec {
        name: "gamma",
        unit: "1",
        default: Some(0.0),
        check: nonneg,
    },
];

const TAIL: [InputSpec; 11] = [
    spec("B1", "kg m^2", positive),
    spec("B2", "kg m^2", positive),
    spec("mA", "kg", positive),
    spec("mB", "kg", positive),
    spec("a", "m", nonneg),
    spec("b", "m", nonneg),
    spec("k", "N m/rad", nonneg),
    spec("c", "N m s/rad", nonneg),
    spec("s", "rad/s", any),
    spec("Omega", "rad/s", positive),
    spec("r", "1", any),
];

/// The inputs of a form, in slot order.
pub fn specs(form: Form) -> Vec<&'static InputSpec> {
    static A: [InputSpec; 2] = [
        spec("A1", "kg m^2", positive),
        spec("A2", "kg m^2", positive),
    ];
    static IJ: [InputSpec; 2] = [spec("I", "kg m^2", positive), spec("J", "kg m^2", positive)];
    match form {
        Form::Groups => GROUPS.iter().collect(),
        Form::PhysicalA => A.iter().chain(TAIL.iter()).collect(),
        Form::PhysicalIJ => IJ.iter().chain(TAIL.iter()).collect(),
    }
}

/// The form implied by the names given: I/J → physical (I, J), A1/A2 or other SI names →
/// physical (A1, A2), otherwise the groups.
pub fn detect_form<'a>(mut names: impl Iterator<Item = &'a str>) -> Form {
    let names: Vec<&str> = names.by_ref().collect();
    if names.iter().any(|n| *n == "I" || *n == "J") {
        Form::PhysicalIJ
    } else if names
        .iter()
        .any(|n| TAIL[..10].iter().any(|s| s.name == *n) || *n == "A1" || *n == "A2")
    {
        Form::PhysicalA
    } else {
        Form::Groups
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
    let (a1, a2, j) = if form == Form::PhysicalIJ {
        (x[0] - b1, x[1] - b2 - mab2, x[1])
    } else {
        (x[0], x[1], x[1] + b2 + mab2)
    };
    PhysicalDerived {
        a1,
        a2,
        j,
        alpha: (a1 + b1) / j,
        beta1: b1 / j,
        beta2: (b2 + m * b * (a + b)) / j,
        rho: s / om,
        sigma: k / (j * om * om),
        eta: c / (j * om),
        gamma: m * a * b / j,
    }
}

/// Check the nominal design (every input at its mean): the physical rules that involve several
/// inputs (derived A1, A2 > 0; axial at most twice transverse; r in [0, 1]) and, for the groups,
/// alpha > beta1 and gamma admissible.
///
/// `r_rule` is the message for an r outside [0, 1], naming the caller's way to allow it; `None`
/// allows any r.
pub fn check_nominal(
    form: Form,
    inputs: &[Input],
    r_rule: Option<&str>,
    problems: &mut Vec<InputProblem>,
) {
    let x: Vec<f64> = inputs.iter().map(|i| i.dist.mean()).collect();
    let dispersed = |i: usize| !inputs[i].dist.is_fixed();
    let what = |i: usize| if dispersed(i) { "mean of " } else { "" };
    let r_slot = if form == Form::Groups { 6 } else { 12 };
    if let Some(rule) = r_rule.filter(|_| !(0.0..=1.0).contains(&x[r_slot])) {
        problems.push(InputProblem::new(
            format!("inputs.r ({}value)", what(r_slot)),
            x[r_slot],
            rule,
        ));
    }
    if form == Form::Groups {
        if !(x[0] > x[1]) {
            problems.push(InputProblem::new(
                format!("inputs.alpha ({}value)", what(0)),
                x[0],
                format!("must exceed beta1 = {}", x[1]),
            ));
        }
        let gmax = x[2] * (1.0 - x[2]);
        if !(x[8] < gmax) {
            problems.push(InputProblem::new(
                "inputs.gamma",
                x[8],
                format!("must be below beta2 (1 - beta2) = {gmax} (positive bending inertia)"),
            ));
        }
        return;
    }
    let d = derive(form, &x);
    let nominal = if inputs.iter().all(|i| i.dist.is_fixed()) {
        ""
    } else {
        " of the nominal design"
    };
    for (name, v) in [
        ("alpha = (A1 + B1) / J", d.alpha),
        ("beta1 = B1 / J", d.beta1),
        ("beta2 = (B2 + M b (a+b)) / J", d.beta2),
        ("rho = s / Omega", d.rho),
        ("sigma = k / (J Omega^2)", d.sigma),
        ("eta = c / (J Omega)", d.eta),
        ("gamma = M a b / J", d.gamma),
        ("J Omega^2", d.j * x[11] * x[11]),
    ] {
        if !crate::error::within_f32(v) {
            problems.push(InputProblem::new(
                format!("inputs (derived {name}{nominal})"),
                v,
                crate::error::F32_RANGE_RULE,
            ));
        }
    }
    if form == Form::PhysicalIJ {
        for (name, v, rule) in [
            ("A1 = I - B1", d.a1, "must be > 0: I is too small for B1"),
            (
                "A2 = J - B2 - M (a+b)^2",
                d.a2,
                "must be > 0: J is inconsistent with B2, mA, mB, a, b",
            ),
        ] {
            if !(v > 0.0) {
                problems.push(InputProblem::new(
                    format!("inputs.I/J (derived {name})"),
                    v,
                    rule,
                ));
            }
        }
    }
    if d.a1 > 0.0 && d.a2 > 0.0 && !(d.a1 <= 2.0 * d.a2) {
        problems.push(InputProblem::new(
            "inputs (platform A1)",
            d.a1,
            format!("an axisymmetric body's axial inertia is at most twice its transverse one: A1 <= 2 A2 = {}", 2.0 * d.a2),
        ));
    }
    if !(x[2] <= 2.0 * x[3]) {
        problems.push(InputProblem::new(
            "inputs.B1",
            x[2],
            format!("an axisymmetric body's axial inertia is at most twice its transverse one: B1 <= 2 B2 = {}", 2.0 * x[3]),
        ));
    }
}
