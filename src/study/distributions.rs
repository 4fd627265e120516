//! Distribution tables of a study file, `{ dist = ..., ... }` or a plain number, both ways:
//! read and checked, and written back in the resolved study.

use super::problems::{Ctx, number, type_name};
use crate::error::{F32_RANGE_RULE, InputProblem, within_f32};
use crate::sampling::dist::Distribution;

fn finite(cx: &mut Ctx, field: &str, key: &str, t: &toml::Table) -> Option<f64> {
    let f = format!("{field}.{key}");
    match t.get(key) {
        None => {
            cx.push(f, "(missing)", "required");
            None
        }
        Some(v) => match number(v) {
            Some(x) if within_f32(x) => Some(x),
            Some(x) if x.is_finite() => {
                cx.push(f, x, F32_RANGE_RULE);
                None
            }
            Some(x) => {
                cx.push(f, x, "must be finite");
                None
            }
            None => {
                cx.push(f, v, &format!("must be a number, not {}", type_name(v)));
                None
            }
        },
    }
}

/// A bound that may be absent (infinite).
fn bound(cx: &mut Ctx, field: &str, key: &str, t: &toml::Table, absent: f64) -> Option<f64> {
    if t.contains_key(key) {
        finite(cx, field, key, t)
    } else {
        Some(absent)
    }
}

/// A number or a `{ dist = ..., ... }` table.
pub fn parse_distribution_value(
    v: &toml::Value,
    field: &str,
) -> Result<Distribution, Vec<InputProblem>> {
    let mut cx = Ctx {
        problems: Vec::new(),
    };
    match parse_distribution(&mut cx, field, v) {
        Some(d) if cx.problems.is_empty() => Ok(d),
        _ => Err(cx.problems),
    }
}

pub(super) fn parse_distribution(
    cx: &mut Ctx,
    field: &str,
    v: &toml::Value,
) -> Option<Distribution> {
    if let Some(x) = number(v) {
        if within_f32(x) {
            return Some(Distribution::Fixed(x));
        }
        let rule = if x.is_finite() {
            F32_RANGE_RULE
        } else {
            "must be finite"
        };
        cx.push(field, x, rule);
        return None;
    }
    let toml::Value::Table(t) = v else {
        cx.push(
            field,
            v,
            &format!(
                "must be a number or a distribution table, not {}",
                type_name(v)
            ),
        );
        return None;
    };
    let kind = match t.get("dist") {
        Some(toml::Value::String(s)) => s.as_str(),
        Some(v) => {
            cx.push(format!("{field}.dist"), v, "must be a string");
            return None;
        }
        None => {
            cx.push(format!("{field}.dist"), "(missing)", DIST_KINDS);
            return None;
        }
    };
    let allowed: &[&str] = match kind {
        "fixed" => &["value"],
        "uniform" => &["min", "max"],
        "normal" => &["mean", "sd"],
        "lognormal" => &["mu", "sigma", "mean", "sd"],
        "truncated_normal" => &["mean", "sd", "min", "max"],
        "triangular" => &["min", "mode", "max"],
        other => {
            cx.push(format!("{field}.dist"), other, DIST_KINDS);
            return None;
        }
    };
    for k in t.keys().filter(|k| *k != "dist") {
        if !allowed.contains(&k.as_str()) {
            cx.push(
                format!("{field}.{k}"),
                "(key)",
                &format!(
                    "unknown key for dist = \"{kind}\"; allowed: {}",
                    allowed.join(", ")
                ),
            );
        }
    }
    let n0 = cx.problems.len();
    let d = match kind {
        "fixed" => Distribution::Fixed(finite(cx, field, "value", t)?),
        "uniform" => {
            let (min, max) = (finite(cx, field, "min", t)?, finite(cx, field, "max", t)?);
            if !(min < max) {
                cx.push(
                    format!("{field}.max"),
                    max,
                    &format!("must be greater than min = {min}"),
                );
            }
            Distribution::Uniform { min, max }
        }
        "normal" => {
            let (mean, sd) = (finite(cx, field, "mean", t)?, finite(cx, field, "sd", t)?);
            nonneg_sd(cx, field, "sd", sd);
            Distribution::Normal { mean, sd }
        }
        "lognormal" => {
            if t.contains_key("mu") || t.contains_key("sigma") {
                let (mu, sigma) = (finite(cx, field, "mu", t)?, finite(cx, field, "sigma", t)?);
                nonneg_sd(cx, field, "sigma", sigma);
                Distribution::LogNormal { mu, sigma }
            } else {
                let (mean, sd) = (finite(cx, field, "mean", t)?, finite(cx, field, "sd", t)?);
                if !(mean > 0.0) {
                    cx.push(format!("{field}.mean"), mean, "must be > 0 for a lognormal");
                }
                nonneg_sd(cx, field, "sd", sd);
                let s2 = (1.0 + (sd / mean).powi(2)).ln();
                Distribution::LogNormal {
                    mu: mean.ln() - 0.5 * s2,
                    sigma: s2.sqrt(),
                }
            }
        }
        "truncated_normal" => {
            let (mean, sd) = (finite(cx, field, "mean", t)?, finite(cx, field, "sd", t)?);
            let min = bound(cx, field, "min", t, f64::NEG_INFINITY)?;
            let max = bound(cx, field, "max", t, f64::INFINITY)?;
            if !t.contains_key("min") && !t.contains_key("max") {
                cx.push(
                    format!("{field}.min"),
                    "(missing)",
                    "a truncated normal needs min and/or max (without either, use dist = \"normal\")",
                );
            } else if !(sd > 0.0) {
                cx.push(
                    format!("{field}.sd"),
                    sd,
                    "must be > 0 for a truncated normal",
                );
            } else if !(min < max) {
                cx.push(
                    format!("{field}.min"),
                    min,
                    &format!("must be less than max = {max}"),
                );
            } else {
                let (a, b) = ((min - mean) / sd, (max - mean) / sd);
                let mass =
                    crate::sampling::dist::normal_cdf(b) - crate::sampling::dist::normal_cdf(a);
                if a.min(-b) > 30.0 || !(mass > 0.0) {
                    cx.push(
                        format!("{field}.min"),
                        min,
                        "the interval [min, max] holds no probability of Normal(mean, sd) (more than 30 sd away)",
                    );
                }
            }
            Distribution::TruncatedNormal { mean, sd, min, max }
        }
        _ => {
            let min = finite(cx, field, "min", t)?;
            let mode = finite(cx, field, "mode", t)?;
            let max = finite(cx, field, "max", t)?;
            if !(min <= mode && mode <= max && min < max) {
                cx.push(
                    format!("{field}.mode"),
                    mode,
                    &format!(
                        "must satisfy min <= mode <= max with min < max (min = {min}, max = {max})"
                    ),
                );
            }
            Distribution::Triangular { min, mode, max }
        }
    };
    // Finite parameters can still give infinite f32 samples (a lognormal with a large mu).
    if cx.problems.len() == n0 && !within_f32(d.mean()) {
        cx.push(
            field,
            d.mean(),
            &format!("the mean of this distribution {F32_RANGE_RULE}"),
        );
    }
    (cx.problems.len() == n0).then_some(d)
}

const DIST_KINDS: &str =
    "dist must be one of fixed, uniform, normal, lognormal, truncated_normal, triangular";

fn nonneg_sd(cx: &mut Ctx, field: &str, key: &str, sd: f64) {
    if sd < 0.0 {
        cx.push(format!("{field}.{key}"), sd, "must be >= 0");
    }
}

pub(super) fn dist_value(d: &Distribution) -> toml::Value {
    let mut t = toml::Table::new();
    let mut put = |k: &str, v: f64| {
        t.insert(k.into(), v.into());
    };
    let kind = match *d {
        Distribution::Fixed(v) => return v.into(),
        Distribution::Uniform { min, max } => {
            put("min", min);
            put("max", max);
            "uniform"
        }
        Distribution::Normal { mean, sd } => {
            put("mean", mean);
            put("sd", sd);
            "normal"
        }
        Distribution::LogNormal { mu, sigma } => {
            put("mu", mu);
            put("sigma", sigma);
            "lognormal"
        }
        Distribution::TruncatedNormal { mean, sd, min, max } => {
            put("mean", mean);
            put("sd", sd);
            if min.is_finite() {
                put("min", min);
            }
            if max.is_finite() {
                put("max", max);
            }
            "truncated_normal"
        }
        Distribution::Triangular { min, mode, max } => {
            put("min", min);
            put("mode", mode);
            put("max", max);
            "triangular"
        }
    };
    t.insert("dist".into(), kind.into());
    t.into()
}
