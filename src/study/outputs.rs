//! `[outputs]` of a study: samples.csv on or off, and which outputs get statistics, checked
//! against the columns of the study's records.

use super::{Ctx, Input, LimitState, ModelKind, type_name};
use crate::model::dualspin::inputs::Form;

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

/// Outputs with statistics of a penetration study when `outputs.statistics` is not given.
pub const DEFAULT_PENETRATION_STATISTICS: [&str; 7] =
    ["q_t", "q_t_over_D", "v0", "p_s", "eps_l", "mu", "u_p"];

pub(super) fn resolve_penetration_statistics(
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

pub(super) fn parse_outputs(cx: &mut Ctx, v: Option<&toml::Value>) -> (bool, Option<Vec<String>>) {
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
pub fn column_names(form: Form, inputs: &[Input], t0_set: bool) -> Vec<&'static str> {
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
pub fn sink_output_meaningful(name: &str, form: Form, t0_set: bool) -> bool {
    match name {
        "sigma_min" => t0_set,
        "k_min" => t0_set && form.is_physical(),
        _ => true,
    }
}

/// Outputs with statistics of a simulated study, added to [`DEFAULT_STATISTICS`].
pub const DEFAULT_SIM_STATISTICS: [&str; 6] =
    ["T_fit", "T_37", "T_lin", "P_star", "T_over_Tfit", "steps"];

pub(super) fn resolve_statistics(
    cx: &mut Ctx,
    model: ModelKind,
    form: Form,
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
