//! The `[options]` and `[limit_state]` tables of a penetration study, both ways. Messages name the field, the value and what is allowed.

use crate::error::{F32_RANGE_RULE, InputProblem, within_f32};
use crate::kernels::penetration::setup::LimitState;
use crate::model::penetration::{AddedMass, ForceModel, LockingMode, Options};

/// Model options and limit states of a penetration study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PenetrationSetup {
    pub options: crate::model::penetration::Options,
    pub limits: crate::kernels::penetration::setup::LimitState,
}

fn problem(
    ps: &mut Vec<InputProblem>,
    field: impl Into<String>,
    v: impl std::fmt::Display,
    allowed: &str,
) {
    ps.push(InputProblem::new(field, v, allowed));
}

fn num(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// Parse `[options]` and `[limit_state]` (both optional; defaults: impedance locking, projected
/// force, added mass on, no limit state).
pub fn parse(
    options: Option<&toml::Value>,
    limit: Option<&toml::Value>,
    ps: &mut Vec<InputProblem>,
) -> PenetrationSetup {
    let mut o = Options::default();
    let mut eps_l = None;
    // Present but rejected: reported once, not again as missing.
    let mut eps_l_written = false;
    let mut locking_given = false;
    if let Some(v) = options {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let f = format!("options.{k}");
                    match (k.as_str(), v) {
                        ("locking", toml::Value::String(s)) => match s.as_str() {
                            "impedance" => o.locking = LockingMode::Impedance,
                            "rigid" => o.locking = LockingMode::Rigid,
                            "sphere" => o.locking = LockingMode::Sphere,
                            "incompressible" => o.locking = LockingMode::Incompressible,
                            "given" => locking_given = true,
                            _ => problem(
                                ps,
                                f,
                                s,
                                "choose from impedance, rigid, sphere, incompressible, given",
                            ),
                        },
                        ("force", toml::Value::String(s)) => match s.as_str() {
                            "projected" => o.force = ForceModel::Projected,
                            "cosine" => o.force = ForceModel::Cosine,
                            _ => problem(ps, f, s, "choose from projected, cosine"),
                        },
                        ("added_mass", toml::Value::Boolean(b)) => {
                            o.added_mass = if *b {
                                AddedMass::Included
                            } else {
                                AddedMass::Neglected
                            }
                        }
                        ("eps_l", v) => {
                            eps_l_written = true;
                            match num(v) {
                                Some(x) if (0.0..1.0).contains(&x) => eps_l = Some(x),
                                _ => problem(ps, f, v, "must be a number in [0, 1)"),
                            }
                        }
                        ("locking" | "force", v) => problem(ps, f, v, "must be a string"),
                        ("added_mass", v) => problem(ps, f, v, "must be true or false"),
                        _ => problem(
                            ps,
                            f,
                            "(key)",
                            "unknown key; allowed: locking, eps_l, force, added_mass",
                        ),
                    }
                }
            }
            _ => problem(ps, "options", v, "must be a table"),
        }
    }
    match (locking_given, eps_l) {
        (true, Some(e)) => o.locking = LockingMode::Given(e),
        (true, None) if !eps_l_written => problem(
            ps,
            "options.eps_l",
            "(missing)",
            "required with locking = \"given\"",
        ),
        (false, Some(e)) => problem(ps, "options.eps_l", e, "only used with locking = \"given\""),
        (_, None) => {}
    }
    let mut l = LimitState::default();
    let mut h_rejected = false;
    if let Some(v) = limit {
        match v {
            toml::Value::Table(t) => {
                for (k, v) in t {
                    let f = format!("limit_state.{k}");
                    let slot = match k.as_str() {
                        "h" => &mut l.h,
                        "perforation_factor" => &mut l.perforation_factor,
                        "spall_factor" => &mut l.spall_factor,
                        _ => {
                            problem(
                                ps,
                                f,
                                "(key)",
                                "unknown key; allowed: h, perforation_factor, spall_factor",
                            );
                            continue;
                        }
                    };
                    match num(v) {
                        Some(x) if x.is_finite() && x >= 0.0 && within_f32(x) => *slot = x,
                        Some(x) if x.is_finite() && x >= 0.0 => {
                            h_rejected |= k == "h";
                            problem(ps, f, format!("{x:e}"), F32_RANGE_RULE);
                        }
                        _ => {
                            h_rejected |= k == "h";
                            problem(ps, f, v, "must be a finite number >= 0 (m for h; 0 = off)");
                        }
                    }
                }
            }
            _ => problem(ps, "limit_state", v, "must be a table"),
        }
    }
    // The kernel compares q_t with `factor * h` as an f32.
    for (name, factor) in [
        ("perforation_factor", l.perforation_factor),
        ("spall_factor", l.spall_factor),
    ] {
        if !within_f32(factor * l.h) {
            problem(
                ps,
                format!("limit_state.{name} * limit_state.h"),
                format!("{:e}", factor * l.h),
                F32_RANGE_RULE,
            );
        }
    }
    if !h_rejected && l.h == 0.0 && (l.perforation_factor > 0.0 || l.spall_factor > 0.0) {
        problem(
            ps,
            "limit_state.h",
            0,
            "must be > 0 when a perforation or spall factor is set",
        );
    }
    PenetrationSetup {
        options: o,
        limits: l,
    }
}

/// The resolved `[limit_state]` and `[options]` tables.
pub fn to_toml(p: &PenetrationSetup) -> (toml::Table, toml::Table) {
    let mut ls = toml::Table::new();
    ls.insert("h".into(), p.limits.h.into());
    ls.insert(
        "perforation_factor".into(),
        p.limits.perforation_factor.into(),
    );
    ls.insert("spall_factor".into(), p.limits.spall_factor.into());
    let mut o = toml::Table::new();
    let locking = match p.options.locking {
        LockingMode::Impedance => "impedance",
        LockingMode::Rigid => "rigid",
        LockingMode::Sphere => "sphere",
        LockingMode::Incompressible => "incompressible",
        LockingMode::Given(e) => {
            o.insert("eps_l".into(), e.into());
            "given"
        }
    };
    o.insert("locking".into(), locking.into());
    let force = if p.options.force == ForceModel::Cosine {
        "cosine"
    } else {
        "projected"
    };
    o.insert("force".into(), force.into());
    o.insert(
        "added_mass".into(),
        (p.options.added_mass == AddedMass::Included).into(),
    );
    (ls, o)
}
