//! `[outputs]` of a study: samples.csv on or off, and which outputs get statistics, checked
//! against the columns of the study's records.

use super::problems::{Ctx, type_name};
use super::{Input, LimitState, ModelKind, Study};
use crate::kernels::coning::sim_record;
use crate::kernels::{cubic, energy_sink as es, penetration};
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

/// Outputs with statistics of a simulated study, added to [`DEFAULT_STATISTICS`].
pub const DEFAULT_SIM_STATISTICS: [&str; 6] =
    ["T_fit", "T_37", "T_lin", "P_star", "T_over_Tfit", "rhs"];

/// `outputs.statistics` as asked, each name checked against the study's record, or the
/// model's defaults.
pub(super) fn resolve_statistics(
    cx: &mut Ctx,
    model: ModelKind,
    form: Form,
    inputs: &[Input],
    ls: &LimitState,
    limit_ids: &[&str],
    asked: Option<Vec<String>>,
) -> Vec<String> {
    let t0_set = ls.t0.is_some();
    let margins = limit_ids.iter().map(|id| format!("g_{id}"));
    let Some(list) = asked else {
        let mut names = default_statistics(model, form, t0_set);
        names.extend(margins);
        return names;
    };
    let margins: Vec<String> = margins.collect();
    let names: Vec<&str> = record_columns(model, form, inputs, t0_set)
        .into_iter()
        .map(|(_, name)| name)
        .chain(margins.iter().map(String::as_str))
        .collect();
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

fn default_statistics(model: ModelKind, form: Form, t0_set: bool) -> Vec<String> {
    let mut names: Vec<&str> = match model {
        ModelKind::Penetration => DEFAULT_PENETRATION_STATISTICS.to_vec(),
        _ => DEFAULT_STATISTICS.to_vec(),
    };
    match model {
        ModelKind::DualSpinSim => names.extend(DEFAULT_SIM_STATISTICS),
        ModelKind::DualSpinLinear => names.extend(cubic::COLUMNS[2..].iter().map(|&(_, n)| n)),
        _ => {}
    }
    names
        .into_iter()
        .filter(|n| model == ModelKind::Penetration || es::output_meaningful(n, form, t0_set))
        .map(String::from)
        .collect()
}

impl Study {
    /// The float columns of the study's records, as (record word, name): the inputs, then the
    /// outputs as each kernel lays them out. samples.csv has these columns, and
    /// `outputs.statistics` chooses among them.
    pub fn record_columns(&self) -> Vec<(usize, &'static str)> {
        record_columns(
            self.model,
            self.form,
            &self.inputs,
            self.limit_state.t0.is_some(),
        )
    }
}

fn record_columns(
    model: ModelKind,
    form: Form,
    inputs: &[Input],
    t0_set: bool,
) -> Vec<(usize, &'static str)> {
    let n = inputs.len();
    let after_inputs = |(j, name)| (n + j, name);
    let mut columns: Vec<(usize, &'static str)> =
        inputs.iter().map(|i| i.name).enumerate().collect();
    match model {
        ModelKind::Penetration => columns.extend(
            penetration::layout::OUTPUT_NAMES
                .into_iter()
                .enumerate()
                .map(after_inputs),
        ),
        _ => columns.extend(es::output_columns(form, t0_set).map(after_inputs)),
    }
    match model {
        // The simulated columns follow the whole energy-sink record.
        ModelKind::DualSpinSim => columns.extend(
            sim_record::COLUMNS
                .into_iter()
                .enumerate()
                .map(|(k, name)| (n + es::N_OUTPUTS + k, name)),
        ),
        ModelKind::DualSpinLinear => columns.extend(cubic::COLUMNS.map(after_inputs)),
        _ => {}
    }
    columns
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
