//! Study files (TOML) → a validated [`Study`]. Every problem is collected and reported at once,
//! each as `field.path = value: what is allowed`; a `Study` that exists is valid.
//!
//! The file is walked by hand rather than through serde derive so that unknown keys, wrong
//! types and out-of-range values in different fields all appear in one report, with the path
//! the user wrote.

mod distributions;
pub mod inputs;
mod limit_state;
mod nominal;
mod outputs;
mod penetration;
mod resolve;
mod sim_options;

pub use distributions::parse_distribution_value;
pub use limit_state::LimitState;
pub use nominal::check_dualspin_nominal;
pub use outputs::{DEFAULT_PENETRATION_STATISTICS, DEFAULT_SIM_STATISTICS, DEFAULT_STATISTICS};
pub use penetration::PenetrationSetup;

use crate::engine::BackendChoice;
use crate::error::{InputError, InputProblem};
use crate::model::dualspin::inputs::Form;
use crate::model::dualspin::sim::SimOptions;
use crate::sampling::dist::Distribution;

/// The embedded default study (a realistic dual-spin design), run when no file is given.
pub const DEFAULT_STUDY: &str = include_str!("../../studies/dualspin_default.toml");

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

/// A validated study: made only by [`parse`], with the command-line [`Overrides`] applied
/// there, and read through its accessors, so that a `Study` that exists is valid.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    name: String,
    model: ModelKind,
    samples: u64,
    seed: u64,
    backend: BackendChoice,
    form: Form,
    inputs: Vec<Input>,
    limit_state: LimitState,
    penetration: Option<PenetrationSetup>,
    sim: Option<SimOptions>,
    samples_csv: bool,
    statistics: Vec<String>,
}

impl Study {
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn model(&self) -> ModelKind {
        self.model
    }
    pub fn samples(&self) -> u64 {
        self.samples
    }
    pub fn seed(&self) -> u64 {
        self.seed
    }
    pub fn backend(&self) -> BackendChoice {
        self.backend
    }
    /// Input form of the dual-spin model (see `model::dualspin::inputs`).
    pub fn form(&self) -> Form {
        self.form
    }
    /// Inputs in slot order (slot = position).
    pub fn inputs(&self) -> &[Input] {
        &self.inputs
    }
    /// Limit states of the dual-spin model.
    pub fn limit_state(&self) -> &LimitState {
        &self.limit_state
    }
    /// Options and limit states of the penetration model (`model = "penetration"` only).
    pub fn penetration(&self) -> Option<&PenetrationSetup> {
        self.penetration.as_ref()
    }
    /// Integration options of the simulated model (`model = "dualspin-sim"` only).
    pub fn sim(&self) -> Option<SimOptions> {
        self.sim
    }
    /// Write samples.csv.
    pub fn samples_csv(&self) -> bool {
        self.samples_csv
    }
    /// Outputs (or inputs) that get statistics in summary.json, in this order.
    pub fn statistics(&self) -> &[String] {
        &self.statistics
    }
}

/// Overrides from the command line, applied before validation so messages name the flag.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    pub samples: Option<u64>,
    pub seed: Option<u64>,
    pub backend: Option<BackendChoice>,
    pub samples_csv: Option<bool>,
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
            (Form::Groups, inputs::parse_penetration_inputs(&mut cx, t))
        }
        Some(toml::Value::Table(t)) => inputs::parse_inputs(&mut cx, t),
        Some(v) => {
            cx.push("inputs", type_name(v), "must be a table of inputs");
            (Form::Groups, Vec::new())
        }
        None => {
            cx.push("inputs", "(missing)", "a table [inputs] is required");
            (Form::Groups, Vec::new())
        }
    };
    let (limit_state, penetration) = if model == ModelKind::Penetration {
        let setup = penetration::parse(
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
            limit_state::parse_limit_state(&mut cx, table.get("limit_state"), model),
            None,
        )
    };
    let sim = (model == ModelKind::DualSpinSim)
        .then(|| sim_options::parse_sim_options(&mut cx, table.get("options")));
    let (written_csv, statistics) = outputs::parse_outputs(&mut cx, table.get("outputs"));
    let samples_csv = ov.samples_csv.unwrap_or(written_csv);
    let statistics =
        outputs::resolve_statistics(&mut cx, model, form, &inputs, &limit_state, statistics);
    if cx.problems.is_empty() && !inputs.is_empty() && penetration.is_some() {
        nominal::check_penetration_nominal(&inputs, penetration.as_ref(), &mut cx.problems);
    }
    if cx.problems.is_empty() && !inputs.is_empty() && penetration.is_none() {
        let r_rule = (!limit_state.allow_r_outside_unit).then_some(
            "must be in [0, 1] (set limit_state.allow_r_outside_unit = true to explore beyond)",
        );
        check_dualspin_nominal(form, &inputs, r_rule, &mut cx.problems);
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

#[cfg(test)]
mod tests;
