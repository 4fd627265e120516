//! The problems found in a study file, collected rather than returned one at a time, and the
//! readers of plain values that every table's reader shares.

use crate::error::InputProblem;

/// The problems found so far.
pub(super) struct Ctx {
    pub(super) problems: Vec<InputProblem>,
}

impl Ctx {
    pub(super) fn push(
        &mut self,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: &str,
    ) {
        self.problems.push(InputProblem::new(field, value, allowed));
    }
}

pub(super) fn type_name(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a float",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a datetime",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

pub(super) fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

pub(super) fn int_field(
    cx: &mut Ctx,
    t: &toml::Table,
    key: &str,
    lo: i64,
    hi: i64,
    default: Option<i64>,
) -> i64 {
    match t.get(key) {
        None => default.unwrap_or_else(|| {
            cx.push(key, "(missing)", "required");
            lo
        }),
        Some(toml::Value::Integer(i)) if (lo..=hi).contains(i) => *i,
        Some(toml::Value::Integer(i)) => {
            cx.push(key, i, &format!("must be an integer in {lo}..={hi}"));
            lo
        }
        Some(v) => {
            cx.push(key, v, &format!("must be an integer, not {}", type_name(v)));
            lo
        }
    }
}
