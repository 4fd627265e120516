//! `[options]` of a simulated (`dualspin-sim`) study.

use super::problems::{Ctx, number, type_name};
use crate::model::dualspin::sim::SimOptions;

/// `[options]` of a simulated study: `step_cap` (RK4 steps per case, default 2e5) and `xi0`
/// (initial transverse rate in units of Omega, default 0.01).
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
            ("step_cap", toml::Value::Integer(i)) if (1..=1_000_000_000).contains(i) => {
                o.step_cap = *i as u64
            }
            ("step_cap", v) => cx.push(field, v, "must be an integer in 1..=1000000000"),
            ("xi0", v) => match number(v) {
                Some(x) if x > 0.0 && x < 0.5 => o.xi0 = x,
                _ => cx.push(field, v, "must be a number in (0, 0.5) (small coning)"),
            },
            _ => cx.push(field, "(key)", "unknown key; allowed: step_cap, xi0"),
        }
    }
    o
}
