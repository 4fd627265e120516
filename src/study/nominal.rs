//! Checks of a nominal design (every input at its mean) that involve several inputs: the
//! rules no single input's check can state, and, for penetration, the f64 model itself.

use super::Input;
use super::penetration::PenetrationSetup;
use crate::error::{F32_RANGE_RULE, InputProblem, within_f32};
use crate::model::dualspin::inputs::{Form, derive};
use crate::model::penetration;

/// Check the nominal design (every input at its mean): the physical rules that involve several
/// inputs (derived A1, A2 > 0; axial at most twice transverse; r in [0, 1]) and, for the groups,
/// alpha > beta1 and gamma admissible.
///
/// `r_rule` is the message for an r outside [0, 1], naming the caller's way to allow it; `None`
/// allows any r.
pub fn check_dualspin_nominal(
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
        if !within_f32(v) {
            problems.push(InputProblem::new(
                format!("inputs (derived {name}{nominal})"),
                v,
                F32_RANGE_RULE,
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

/// Evaluate the nominal design (inputs at their means) with the f64 model: a design the model
/// rejects is bad input, reported with the model's message.
pub fn check_penetration_nominal(
    inputs: &[Input],
    setup: Option<&PenetrationSetup>,
    ps: &mut Vec<InputProblem>,
) {
    let Some(setup) = setup else { return };
    let x: Vec<f64> = inputs.iter().map(|i| i.dist.mean()).collect();
    if let Err(e) = penetration::evaluate(&penetration::inputs::model_inputs(&x), &setup.options) {
        ps.push(InputProblem::new(
            "inputs (nominal design)",
            "",
            e.to_string(),
        ));
    }
}
