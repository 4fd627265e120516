//! The top level of a study file: its keys, the command-line overrides, and the parts read by
//! the other modules tied into a [`Study`].

use super::problems::{Ctx, int_field, type_name};
use super::{
    LimitState, MAX_SAMPLES, ModelKind, Overrides, Study, check_dualspin_nominal, correlation,
    design, inputs, limit_state, method, nominal, outputs, penetration, sim_options, stopping,
};
use crate::engine::BackendChoice;
use crate::error::{InputError, InputProblem};
use crate::model::dualspin::inputs::Form;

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
        "correlation",
        "design",
        "replicates",
        "limit_state",
        "outputs",
        "options",
        "stopping",
        "method",
        "method_options",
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
    let correlation = if inputs.is_empty() {
        None
    } else {
        correlation::parse_correlation(&mut cx, table.get("correlation"), &inputs)
    };
    let before_limits = cx.problems.len();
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
    let limits_read = cx.problems.len() == before_limits;
    let stopping = stopping::parse_stopping(
        &mut cx,
        table.get("stopping"),
        &stopping::limit_state_ids(model, &limit_state, penetration.as_ref()),
        limits_read,
    );
    let (design, replicates) = design::parse_design(
        &mut cx,
        &table,
        samples,
        &inputs,
        table.contains_key("stopping"),
    );
    let limit_ids = stopping::limit_state_ids(model, &limit_state, penetration.as_ref());
    let method = method::parse_method(
        &mut cx,
        &table,
        &method::MethodContext {
            model,
            samples,
            limit_states: &limit_ids,
            dims: inputs.iter().filter(|i| !i.dist.is_fixed()).count(),
            replicates,
            has_stopping: table.contains_key("stopping"),
            design,
        },
    );
    let sim_options = (model == ModelKind::DualSpinSim)
        .then(|| sim_options::parse_sim_options(&mut cx, table.get("options")));
    let (written_csv, statistics) = outputs::parse_outputs(&mut cx, table.get("outputs"));
    let samples_csv = ov.samples_csv.unwrap_or(written_csv);
    let statistics = outputs::resolve_statistics(
        &mut cx,
        model,
        form,
        &inputs,
        &limit_state,
        &limit_ids,
        statistics,
    );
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
            correlation,
            design,
            replicates,
            stream: 0,
            limit_state,
            penetration,
            sim_options,
            stopping,
            method,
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
