//! The inputs of a study file: each model's names, units, defaults and rules of fixed values,
//! in slot order (the sampler's), and the `[inputs]` table read against them.
//!
//! Fixed values are validated here (f64); the kernels flag sampled values that break the same
//! rules, per sample (`kernels::energy_sink::INVALID_RULES`).

use super::Input;
use super::distributions::parse_distribution;
use super::problems::Ctx;
use crate::model::dualspin::inputs::Form;
use crate::model::penetration::Projectile;
use crate::sampling::dist::Distribution;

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

/// The inputs of the penetration model in slot order (`model::penetration::inputs`); C0p and Sp default to the steel of the cases file.
pub static PENETRATION_SPECS: [InputSpec; 12] = [
    spec("D", "m", positive),
    spec("rho_p", "kg/m^3", positive),
    spec("rho", "kg/m^3", positive),
    spec("Y", "Pa", positive),
    spec("E", "Pa", positive),
    spec("Et", "Pa", nonneg),
    spec("C0", "m/s", positive),
    spec("S", "1", positive),
    InputSpec {
        name: "C0p",
        unit: "m/s",
        default: Some(Projectile::STEEL_C0),
        check: positive,
    },
    InputSpec {
        name: "Sp",
        unit: "1",
        default: Some(Projectile::STEEL_S),
        check: positive,
    },
    spec("V", "m/s", positive),
    spec("G", "Pa", positive),
];

/// The rule of an unknown key of `[inputs]`: `allowed`, and for `correlation` where the short
/// form of the table goes (TOML puts a key written after `[inputs]` into it).
fn unknown_input(k: &str, allowed: String) -> String {
    if k == "correlation" {
        format!(
            "{allowed}; the array form `correlation = [...]` must come before the first table (or write a [correlation] table)"
        )
    } else {
        allowed
    }
}

pub(super) fn parse_inputs(cx: &mut Ctx, t: &toml::Table) -> (Form, Vec<Input>) {
    let form = detect_form(t.keys().map(String::as_str));
    let specs = specs(form);
    for k in t.keys() {
        if !specs.iter().any(|s| s.name == k) {
            let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
            cx.push(
                format!("inputs.{k}"),
                "(key)",
                &unknown_input(
                    k,
                    format!(
                        "unknown input for the {} form; allowed: {}",
                        form.name(),
                        names.join(", ")
                    ),
                ),
            );
        }
    }
    let inputs = parse_input_values(cx, t, &specs, None);
    (form, inputs)
}

/// The inputs of `specs` in slot order: a value or distribution each, defaults filled in, fixed
/// values checked. An absent input at `optional_from` ends the list (optional trailing slots).
fn parse_input_values(
    cx: &mut Ctx,
    t: &toml::Table,
    specs: &[&InputSpec],
    optional_from: Option<usize>,
) -> Vec<Input> {
    let mut inputs = Vec::new();
    for (slot, s) in specs.iter().enumerate() {
        let field = format!("inputs.{}", s.name);
        let dist = match (t.get(s.name), s.default) {
            (None, _) if Some(slot) == optional_from => break,
            (None, Some(d)) => Distribution::Fixed(d),
            (None, None) => {
                cx.push(field, "(missing)", &format!("required ({})", s.unit));
                continue;
            }
            (Some(v), _) => match parse_distribution(cx, &field, v) {
                Some(d) => d,
                None => continue,
            },
        };
        if let Distribution::Fixed(x) = dist
            && let Err(allowed) = (s.check)(x)
        {
            cx.push(field, x, allowed);
        }
        inputs.push(Input {
            name: s.name,
            unit: s.unit,
            dist,
        });
    }
    inputs
}

pub(super) fn parse_penetration_inputs(cx: &mut Ctx, t: &toml::Table) -> Vec<Input> {
    for k in t.keys() {
        if !PENETRATION_SPECS.iter().any(|s| s.name == k) {
            let names: Vec<&str> = PENETRATION_SPECS.iter().map(|s| s.name).collect();
            cx.push(
                format!("inputs.{k}"),
                "(key)",
                &unknown_input(k, format!("unknown input; allowed: {}", names.join(", "))),
            );
        }
    }
    let specs: Vec<&InputSpec> = PENETRATION_SPECS.iter().collect();
    parse_input_values(
        cx,
        t,
        &specs,
        Some(crate::model::penetration::inputs::G_SLOT),
    )
}
