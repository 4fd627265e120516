//! Study files (TOML) → a validated [`Study`]. Every problem is collected and reported at once,
//! each as `field.path = value: what is allowed`; a `Study` that exists is valid.
//!
//! The file is walked by hand rather than through serde derive so that unknown keys, wrong
//! types and out-of-range values in different fields all appear in one report, with the path
//! the user wrote.

use crate::engine::BackendChoice;
use crate::error::{F32_RANGE_RULE, InputError, InputProblem, within_f32};
use crate::model::dualspin::inputs::{self as ds, InputSpec};
use crate::sampling::dist::Distribution;

/// The embedded default study (a realistic dual-spin design), run when no file is given.
pub const DEFAULT_STUDY: &str = include_str!("../studies/dualspin_default.toml");

/// Largest number of samples of one run (2^40).
pub const MAX_SAMPLES: u64 = 1 << 40;

/// Which model a study runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ModelKind {
    /// Energy-sink time constant (Eqs. 5-8) of the dual-spin spacecraft.
    #[serde(rename = "dualspin")]
    DualSpin,
    /// Simulated coning: each sample a trajectory of the exact equations of motion, with T*.
    #[serde(rename = "dualspin-sim")]
    DualSpinSim,
    /// Linearized coning stability: the roots of the complex cubic (cheap, exact at small coning).
    #[serde(rename = "dualspin-linear")]
    DualSpinLinear,
    /// Terminal depth of a rigid sphere in a compressible strain-hardening target.
    #[serde(rename = "penetration")]
    Penetration,
}

impl ModelKind {
    /// The name used in study files.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::DualSpin => "dualspin",
            ModelKind::DualSpinSim => "dualspin-sim",
            ModelKind::DualSpinLinear => "dualspin-linear",
            ModelKind::Penetration => "penetration",
        }
    }
}

/// Model options and limit states of a penetration study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PenetrationSetup {
    pub options: crate::model::penetration::Options,
    pub limits: crate::kernels::penetration::LimitState,
}

/// One input of a study: its name, unit, and distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Name as in the study file (and the CSV column).
    pub name: &'static str,
    /// Unit, for reports ("1" for nondimensional).
    pub unit: &'static str,
    /// Its distribution.
    pub dist: Distribution,
}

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

/// A validated study.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    pub name: String,
    pub model: ModelKind,
    pub samples: u64,
    pub seed: u64,
    pub backend: BackendChoice,
    /// Input form of the dual-spin model (see `model::dualspin::inputs`).
    pub form: ds::Form,
    /// Inputs in slot order (slot = position).
    pub inputs: Vec<Input>,
    /// Limit states of the dual-spin model.
    pub limit_state: LimitState,
    /// Options and limit states of the penetration model (`model = "penetration"` only).
    pub penetration: Option<PenetrationSetup>,
    /// Integration options of the simulated model (`model = "dualspin-sim"` only).
    pub sim: Option<crate::model::dualspin::sim::SimOptions>,
    /// Write samples.csv.
    pub samples_csv: bool,
    /// Outputs (or inputs) that get statistics in summary.json, in this order.
    pub statistics: Vec<String>,
}

/// Outputs with statistics when `outputs.statistics` is not given.
pub const DEFAULT_STATISTICS: [&str; 9] = [
    "lambda",
    "Lambda",
    "T",
    "T_abs_min",
    "P",
    "dissipation",
    "decay_rate",
    "sigma_min",
    "k_min",
];

/// Overrides from the command line, applied before validation so messages name the flag.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    pub samples: Option<u64>,
    pub seed: Option<u64>,
    pub backend: Option<BackendChoice>,
}

struct Ctx {
    problems: Vec<InputProblem>,
}

impl Ctx {
    fn push(&mut self, field: impl Into<String>, value: impl std::fmt::Display, allowed: &str) {
        self.problems.push(InputProblem::new(field, value, allowed));
    }
}

fn type_name(v: &toml::Value) -> &'static str {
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

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(f) => Some(*f),
        _ => None,
    }
}

/// Parse and validate a study from TOML text. `source_name` names it in messages.
pub fn parse(text: &str, source_name: &str, ov: &Overrides) -> Result<Study, InputError> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        InputError::one(
            source_name,
            InputProblem::new("(syntax)", "", e.to_string().trim()),
        )
    })?;
    let mut cx = Ctx {
        problems: Vec::new(),
    };
    let known = [
        "name",
        "model",
        "samples",
        "seed",
        "backend",
        "inputs",
        "limit_state",
        "outputs",
        "options",
    ];
    for k in table.keys() {
        if !known.contains(&k.as_str()) {
            cx.push(
                k.as_str(),
                "(key)",
                &format!("unknown key; allowed: {}", known.join(", ")),
            );
        }
    }
    let name = match table.get("name") {
        None => "unnamed study".to_string(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(v) => {
            cx.push(
                "name",
                v,
                &format!("must be a string, not {}", type_name(v)),
            );
            String::new()
        }
    };
    let model = match table.get("model") {
        None => ModelKind::DualSpin,
        Some(toml::Value::String(s)) if s == "dualspin" => ModelKind::DualSpin,
        Some(toml::Value::String(s)) if s == "penetration" => ModelKind::Penetration,
        Some(toml::Value::String(s)) if s == "dualspin-sim" => ModelKind::DualSpinSim,
        Some(toml::Value::String(s)) if s == "dualspin-linear" => ModelKind::DualSpinLinear,
        Some(v) => {
            cx.push(
                "model",
                v,
                "unknown model; choose from: dualspin, dualspin-sim, dualspin-linear, penetration",
            );
            ModelKind::DualSpin
        }
    };
    let samples = match ov.samples {
        Some(n) if n == 0 || n > MAX_SAMPLES => {
            cx.push("--samples", n, &format!("must be in 1..={MAX_SAMPLES}"));
            1
        }
        Some(n) => n,
        None => int_field(
            &mut cx,
            &table,
            "samples",
            1,
            MAX_SAMPLES as i64,
            Some(100_000),
        ) as u64,
    };
    let seed = match ov.seed {
        Some(s) => s,
        None => int_field(&mut cx, &table, "seed", 0, i64::MAX, Some(1)) as u64,
    };
    // The file's value is checked even when --backend overrides it.
    let written = match table.get("backend") {
        None => BackendChoice::Auto,
        Some(toml::Value::String(s)) => s.parse().unwrap_or_else(|_| {
            cx.push("backend", s, "must be one of auto, cpu, gpu");
            BackendChoice::Auto
        }),
        Some(v) => {
            cx.push("backend", v, "must be one of auto, cpu, gpu");
            BackendChoice::Auto
        }
    };
    let backend = ov.backend.unwrap_or(written);
    let (form, inputs) = match table.get("inputs") {
        Some(toml::Value::Table(t)) if model == ModelKind::Penetration => {
            (ds::Form::Groups, parse_penetration_inputs(&mut cx, t))
        }
        Some(toml::Value::Table(t)) => parse_inputs(&mut cx, t),
        Some(v) => {
            cx.push("inputs", type_name(v), "must be a table of inputs");
            (ds::Form::Groups, Vec::new())
        }
        None => {
            cx.push("inputs", "(missing)", "a table [inputs] is required");
            (ds::Form::Groups, Vec::new())
        }
    };
    let (limit_state, penetration) = if model == ModelKind::Penetration {
        let setup = crate::model::penetration::setup::parse(
            table.get("options"),
            table.get("limit_state"),
            &mut cx.problems,
        );
        (
            LimitState {
                t_max: None,
                t0: None,
                allow_r_outside_unit: false,
            },
            Some(setup),
        )
    } else {
        if table.contains_key("options") && model != ModelKind::DualSpinSim {
            cx.push(
                "options",
                "(table)",
                "only penetration and dualspin-sim studies have [options]",
            );
        }
        (
            parse_limit_state(&mut cx, table.get("limit_state"), model),
            None,
        )
    };
    let sim =
        (model == ModelKind::DualSpinSim).then(|| parse_sim_options(&mut cx, table.get("options")));
    let (samples_csv, statistics) = parse_outputs(&mut cx, table.get("outputs"));
    let statistics = match penetration {
        Some(_) => resolve_penetration_statistics(&mut cx, &inputs, statistics),
        None => resolve_statistics(&mut cx, model, form, &inputs, &limit_state, statistics),
    };
    if cx.problems.is_empty() && !inputs.is_empty() && penetration.is_some() {
        crate::model::penetration::setup::check_nominal(
            &inputs,
            penetration.as_ref(),
            &mut cx.problems,
        );
    }
    if cx.problems.is_empty() && !inputs.is_empty() && penetration.is_none() {
        let r_rule = (!limit_state.allow_r_outside_unit).then_some(
            "must be in [0, 1] (set limit_state.allow_r_outside_unit = true to explore beyond)",
        );
        ds::check_nominal(form, &inputs, r_rule, &mut cx.problems);
    }
    if cx.problems.is_empty() {
        Ok(Study {
            name,
            model,
            samples,
            seed,
            backend,
            form,
            inputs,
            limit_state,
            penetration,
            sim,
            samples_csv,
            statistics,
        })
    } else {
        Err(InputError {
            source_name: source_name.to_string(),
            problems: cx.problems,
        })
    }
}

fn int_field(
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

fn parse_inputs(cx: &mut Ctx, t: &toml::Table) -> (ds::Form, Vec<Input>) {
    let form = ds::detect_form(t.keys().map(String::as_str));
    let specs = ds::specs(form);
    for k in t.keys() {
        if !specs.iter().any(|s| s.name == k) {
            let names: Vec<&str> = specs.iter().map(|s| s.name).collect();
            cx.push(
                format!("inputs.{k}"),
                "(key)",
                &format!(
                    "unknown input for the {} form; allowed: {}",
                    form.name(),
                    names.join(", ")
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

fn parse_penetration_inputs(cx: &mut Ctx, t: &toml::Table) -> Vec<Input> {
    use crate::model::penetration::inputs::{G_SLOT, SPECS};
    for k in t.keys() {
        if !SPECS.iter().any(|s| s.name == k) {
            let names: Vec<&str> = SPECS.iter().map(|s| s.name).collect();
            cx.push(
                format!("inputs.{k}"),
                "(key)",
                &format!("unknown input; allowed: {}", names.join(", ")),
            );
        }
    }
    let specs: Vec<&InputSpec> = SPECS.iter().collect();
    parse_input_values(cx, t, &specs, Some(G_SLOT))
}

/// Outputs with statistics of a penetration study when `outputs.statistics` is not given.
pub const DEFAULT_PENETRATION_STATISTICS: [&str; 7] =
    ["q_t", "q_t_over_D", "v0", "p_s", "eps_l", "mu", "u_p"];

fn resolve_penetration_statistics(
    cx: &mut Ctx,
    inputs: &[Input],
    asked: Option<Vec<String>>,
) -> Vec<String> {
    let names = penetration_column_names(inputs);
    match asked {
        None => DEFAULT_PENETRATION_STATISTICS
            .iter()
            .map(|s| s.to_string())
            .collect(),
        Some(list) => {
            for n in &list {
                if !names.contains(&n.as_str()) {
                    cx.push(
                        "outputs.statistics",
                        n,
                        &format!("unknown output; choose from {}", names.join(", ")),
                    );
                }
            }
            list
        }
    }
}

/// The float columns of a penetration record, by name (inputs first).
pub fn penetration_column_names(inputs: &[Input]) -> Vec<&'static str> {
    inputs
        .iter()
        .map(|i| i.name)
        .chain(crate::kernels::penetration::OUTPUT_NAMES)
        .collect()
}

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

fn parse_distribution(cx: &mut Ctx, field: &str, v: &toml::Value) -> Option<Distribution> {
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

/// `[options]` of a simulated study: `step_cap` (RK4 steps per case, default 2e5) and `xi0`
/// (initial transverse rate in units of Omega, default 0.01).
fn parse_sim_options(
    cx: &mut Ctx,
    v: Option<&toml::Value>,
) -> crate::model::dualspin::sim::SimOptions {
    let mut o = crate::model::dualspin::sim::SimOptions::default();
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

/// The `limit_state.criterion` of each dual-spin model.
fn criterion_of(model: ModelKind) -> &'static str {
    match model {
        ModelKind::DualSpinSim => "simulation",
        ModelKind::DualSpinLinear => "cubic",
        _ => "eq6",
    }
}

fn parse_limit_state(cx: &mut Ctx, v: Option<&toml::Value>, model: ModelKind) -> LimitState {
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

fn parse_outputs(cx: &mut Ctx, v: Option<&toml::Value>) -> (bool, Option<Vec<String>>) {
    let Some(v) = v else { return (true, None) };
    let toml::Value::Table(t) = v else {
        cx.push("outputs", type_name(v), "must be a table");
        return (true, None);
    };
    let mut csv = true;
    let mut stats = None;
    for (k, v) in t {
        match (k.as_str(), v) {
            ("samples_csv", toml::Value::Boolean(b)) => csv = *b,
            ("samples_csv", v) => cx.push("outputs.samples_csv", v, "must be true or false"),
            ("statistics", toml::Value::Array(a)) => {
                let names: Vec<String> = a
                    .iter()
                    .filter_map(|x| x.as_str().map(String::from))
                    .collect();
                if names.len() != a.len() {
                    cx.push(
                        "outputs.statistics",
                        v,
                        "must be an array of output names (strings)",
                    );
                }
                stats = Some(names);
            }
            ("statistics", v) => {
                cx.push("outputs.statistics", v, "must be an array of output names")
            }
            _ => cx.push(
                format!("outputs.{k}"),
                "(key)",
                "unknown key; allowed: samples_csv, statistics",
            ),
        }
    }
    (csv, stats)
}

/// The columns a form's records have, by name (inputs first).
pub fn column_names(form: ds::Form, inputs: &[Input], t0_set: bool) -> Vec<&'static str> {
    let mut v: Vec<&'static str> = inputs.iter().map(|i| i.name).collect();
    let first = if form.is_physical() { 0 } else { 8 };
    v.extend(
        crate::kernels::energy_sink::OUTPUT_NAMES[first..]
            .iter()
            .copied()
            .filter(|n| sink_output_meaningful(n, form, t0_set)),
    );
    v
}

/// Whether an energy-sink output means something in a study: `sigma_min` and `k_min` answer
/// "for |T| >= t0" and need `t0`; `k_min` is a stiffness (N m/rad) and needs the physical
/// form. The kernel computes them regardless; outputs and statistics leave them out.
pub fn sink_output_meaningful(name: &str, form: ds::Form, t0_set: bool) -> bool {
    match name {
        "sigma_min" => t0_set,
        "k_min" => t0_set && form.is_physical(),
        _ => true,
    }
}

/// Outputs with statistics of a simulated study, added to [`DEFAULT_STATISTICS`].
pub const DEFAULT_SIM_STATISTICS: [&str; 6] =
    ["T_fit", "T_37", "T_lin", "P_star", "T_over_Tfit", "steps"];

fn resolve_statistics(
    cx: &mut Ctx,
    model: ModelKind,
    form: ds::Form,
    inputs: &[Input],
    ls: &LimitState,
    asked: Option<Vec<String>>,
) -> Vec<String> {
    let mut names = column_names(form, inputs, ls.t0.is_some());
    let sim = model == ModelKind::DualSpinSim;
    if sim {
        names.extend(crate::run::SIM_COLUMNS);
    }
    let linear = model == ModelKind::DualSpinLinear;
    if linear {
        names.extend(crate::run::LINEAR_COLUMNS);
    }
    match asked {
        None => DEFAULT_STATISTICS
            .iter()
            .chain(if sim {
                &DEFAULT_SIM_STATISTICS[..]
            } else {
                &[]
            })
            .chain(if linear {
                &crate::run::LINEAR_COLUMNS[2..]
            } else {
                &[]
            })
            .filter(|n| sink_output_meaningful(n, form, ls.t0.is_some()))
            .map(|n| n.to_string())
            .collect(),
        Some(list) => {
            for n in &list {
                if !names.contains(&n.as_str()) {
                    cx.push(
                        "outputs.statistics",
                        n,
                        &format!("unknown output; choose from {}", names.join(", ")),
                    );
                }
            }
            list
        }
    }
}

impl Study {
    /// The study with every default filled in, as TOML (written next to the outputs).
    pub fn resolved_toml(&self) -> String {
        let body = toml::to_string(&self.resolved_table()).unwrap_or_default();
        // [inputs] is written in key order; the slots are the model's fixed order.
        let slots: Vec<&str> = self.inputs.iter().map(|i| i.name).collect();
        format!(
            "# Resolved study: every default filled in. Input slots (Philox words) are fixed by the\n# model, whatever the order in the file: {}.\n{body}",
            slots.join(", ")
        )
    }

    /// The resolved study without what cannot change a result: the name, the backend (CPU and
    /// GPU give the same bits) and `outputs.samples_csv`; the threads and the output folder are
    /// not in it at all. `study_hash` is taken of this text, so that equal hashes mean equal
    /// results.
    pub fn results_toml(&self) -> String {
        let mut root = self.resolved_table();
        root.remove("name");
        root.remove("backend");
        if let Some(toml::Value::Table(out)) = root.get_mut("outputs") {
            out.remove("samples_csv");
        }
        toml::to_string(&root).unwrap_or_default()
    }

    fn resolved_table(&self) -> toml::Table {
        let mut root = toml::Table::new();
        root.insert("name".into(), self.name.clone().into());
        root.insert("model".into(), self.model.name().into());
        root.insert("samples".into(), (self.samples as i64).into());
        root.insert("seed".into(), (self.seed as i64).into());
        let backend = match self.backend {
            BackendChoice::Auto => "auto",
            BackendChoice::Cpu => "cpu",
            BackendChoice::Gpu => "gpu",
        };
        root.insert("backend".into(), backend.into());
        let mut inputs = toml::Table::new();
        for i in &self.inputs {
            inputs.insert(i.name.into(), dist_value(&i.dist));
        }
        root.insert("inputs".into(), inputs.into());
        if let Some(p) = &self.penetration {
            let (ls, opts) = crate::model::penetration::setup::to_toml(p);
            root.insert("limit_state".into(), ls.into());
            root.insert("options".into(), opts.into());
        } else {
            root.insert(
                "limit_state".into(),
                self.dualspin_limit_state_toml().into(),
            );
        }
        if let Some(o) = &self.sim {
            let mut opts = toml::Table::new();
            opts.insert("step_cap".into(), (o.step_cap as i64).into());
            opts.insert("xi0".into(), o.xi0.into());
            root.insert("options".into(), opts.into());
        }
        let mut out = toml::Table::new();
        out.insert("samples_csv".into(), self.samples_csv.into());
        let stats: Vec<toml::Value> = self.statistics.iter().map(|s| s.clone().into()).collect();
        out.insert("statistics".into(), stats.into());
        root.insert("outputs".into(), out.into());
        root
    }

    fn dualspin_limit_state_toml(&self) -> toml::Table {
        let mut ls = toml::Table::new();
        let criterion = criterion_of(self.model);
        ls.insert("criterion".into(), criterion.into());
        if let Some(t) = self.limit_state.t_max {
            ls.insert("t_max".into(), t.into());
        }
        if let Some(t) = self.limit_state.t0 {
            ls.insert("t0".into(), t.into());
        }
        ls.insert(
            "allow_r_outside_unit".into(),
            self.limit_state.allow_r_outside_unit.into(),
        );
        ls
    }
}

fn dist_value(d: &Distribution) -> toml::Value {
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

#[cfg(test)]
mod tests;
