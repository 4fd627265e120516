//! `[limit_state]` of a dual-spin study: which criterion, `t_max`, `t0`, the r rule.

use super::ModelKind;
use super::problems::{Ctx, number, type_name};

/// The limit states of the dual-spin model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct LimitState {
    /// Coning must decay with T < t_max (unit of T: seconds for physical inputs, 1/Omega for
    /// groups); `None` = only the Eq. 6 criterion.
    pub t_max: Option<f64>,
    /// Required stabilizing time constant for sigma_min and k_min (unit of T).
    pub t0: Option<f64>,
    /// Accept r outside [0, 1].
    pub allow_r_outside_unit: bool,
}

/// The `limit_state.criterion` of each dual-spin model.
pub(super) fn criterion_of(model: ModelKind) -> &'static str {
    match model {
        ModelKind::DualSpinSim => "simulation",
        ModelKind::DualSpinLinear => "cubic",
        _ => "eq6",
    }
}

pub(super) fn parse_limit_state(
    cx: &mut Ctx,
    v: Option<&toml::Value>,
    model: ModelKind,
) -> LimitState {
    let criterion = criterion_of(model);
    let mut ls = LimitState {
        t_max: None,
        t0: None,
        allow_r_outside_unit: false,
    };
    let Some(v) = v else { return ls };
    let toml::Value::Table(t) = v else {
        cx.push("limit_state", type_name(v), "must be a table");
        return ls;
    };
    for (k, v) in t {
        let field = format!("limit_state.{k}");
        match k.as_str() {
            "t_max" | "t0" => match number(v) {
                Some(x) if x > 0.0 && x.is_finite() => {
                    if k == "t_max" {
                        ls.t_max = Some(x);
                    } else {
                        ls.t0 = Some(x);
                    }
                }
                Some(x) => cx.push(field, x, "must be a finite number > 0 (unit of T)"),
                None => cx.push(field, v, &format!("must be a number, not {}", type_name(v))),
            },
            "criterion" => {
                if v.as_str() != Some(criterion) {
                    cx.push(
                        field,
                        v,
                        &format!(
                            "must be \"{criterion}\" (the criterion of model {})",
                            model.name()
                        ),
                    );
                }
            }
            "allow_r_outside_unit" => match v {
                toml::Value::Boolean(b) => ls.allow_r_outside_unit = *b,
                _ => cx.push(field, v, "must be true or false"),
            },
            _ => cx.push(
                field,
                "(key)",
                "unknown key; allowed: criterion, t_max, t0, allow_r_outside_unit",
            ),
        }
    }
    ls
}

impl LimitState {
    /// The resolved table, with the criterion of `model`.
    pub(super) fn to_toml(self, model: ModelKind) -> toml::Table {
        let mut ls = toml::Table::new();
        let criterion = criterion_of(model);
        ls.insert("criterion".into(), criterion.into());
        if let Some(t) = self.t_max {
            ls.insert("t_max".into(), t.into());
        }
        if let Some(t) = self.t0 {
            ls.insert("t0".into(), t.into());
        }
        ls.insert(
            "allow_r_outside_unit".into(),
            self.allow_r_outside_unit.into(),
        );
        ls
    }
}
