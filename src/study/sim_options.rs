//! `[options]` of a simulated (`dualspin-sim`) study.

use super::problems::{Ctx, number, type_name};
use crate::model::dualspin::sim::{Integrator, SimOptions};

/// `[options]` of a simulated study: `integrator` (`lawson`, the default, or `rk4`),
/// `rhs_budget` (right-hand sides per case, default 8e5) and `xi0` (initial transverse rate in
/// units of Omega, default 0.01).
pub(super) fn parse_sim_options(cx: &mut Ctx, v: Option<&toml::Value>) -> SimOptions {
    let mut o = SimOptions::default();
    let Some(v) = v else { return o };
    let toml::Value::Table(t) = v else {
        cx.push("options", type_name(v), "must be a table");
        return o;
    };
    for (k, v) in t {
        let field = format!("options.{k}");
        match (k.as_str(), v) {
            ("rhs_budget", toml::Value::Integer(i)) if (4..=4_000_000_000).contains(i) => {
                o.rhs_budget = *i as u64
            }
            ("rhs_budget", v) => cx.push(field, v, "must be an integer in 4..=4000000000"),
            ("integrator", v) => match v.as_str().and_then(Integrator::parse) {
                Some(i) => o.integrator = i,
                None => cx.push(field, v, "must be \"lawson\" or \"rk4\""),
            },
            ("step_cap", v) => cx.push(
                field,
                v,
                "is now options.rhs_budget, in right-hand sides (4 per step): rhs_budget = 4 x step_cap",
            ),
            ("xi0", v) => match number(v) {
                Some(x) if x > 0.0 && x < 0.5 => o.xi0 = x,
                _ => cx.push(field, v, "must be a number in (0, 0.5) (small coning)"),
            },
            _ => cx.push(
                field,
                "(key)",
                "unknown key; allowed: integrator, rhs_budget, xi0",
            ),
        }
    }
    o
}
