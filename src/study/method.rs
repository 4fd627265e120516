//! `method` and `[method_options]` of a study: plain Monte Carlo (the default), or one of the
//! standard-space methods of `crate::methods` on a closed-form model.

use super::ModelKind;
use super::problems::{Ctx, number, type_name};
use crate::methods::form::FormOptions;
use crate::methods::subset::SubsetOptions;

/// How a study estimates its probabilities.
#[derive(Debug, Clone, PartialEq)]
pub enum Method {
    /// Plain Monte Carlo over the study's design.
    Mc,
    /// FORM, with SORM where `sorm`.
    Form(FormOptions),
    /// Importance sampling around the design point: FORM's (run first), or `center` as given
    /// (standard coordinates of the dispersed inputs, in slot order).
    Importance {
        form: FormOptions,
        center: Option<Vec<f64>>,
    },
    /// Subset simulation.
    Subset(SubsetOptions),
    /// Sobol' indices of `outputs` (output names or `g_<limit state>` margins).
    SobolIndices {
        bootstrap: u32,
        outputs: Vec<String>,
    },
}

/// The method of a study and the limit state it estimates.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodSetup {
    pub method: Method,
    /// The limit state (summary id) of FORM, importance sampling and subset simulation.
    pub limit_state: &'static str,
}

impl Method {
    /// The name in a study file and summary.json.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Mc => "mc",
            Method::Form(_) => "form",
            Method::Importance { .. } => "importance",
            Method::Subset(_) => "subset",
            Method::SobolIndices { .. } => "sobol-indices",
        }
    }
}

const NAMES: &str = "mc, form, importance, subset, sobol-indices";

/// The keys of `[method_options]` each method reads.
fn keys_of(method: &str) -> &'static [&'static str] {
    match method {
        "form" => &["limit_state", "max_iterations", "tolerance", "step", "sorm"],
        "importance" => &[
            "limit_state",
            "max_iterations",
            "tolerance",
            "step",
            "center",
        ],
        "subset" => &[
            "limit_state",
            "level_samples",
            "p0",
            "proposal_sd",
            "max_levels",
        ],
        "sobol-indices" => &["bootstrap", "outputs"],
        _ => &[],
    }
}

/// What the method of a study needs from the rest of it.
pub(super) struct MethodContext<'a> {
    pub model: ModelKind,
    pub samples: u64,
    pub limit_states: &'a [&'static str],
    /// Standard coordinates: the dispersed inputs.
    pub dims: usize,
    pub replicates: u32,
    pub has_stopping: bool,
    pub design: crate::sampling::design::Design,
}

pub(super) fn parse_method(
    cx: &mut Ctx,
    table: &toml::Table,
    mx: &MethodContext<'_>,
) -> MethodSetup {
    let default_ls = mx.limit_states.first().copied().unwrap_or("");
    let mut setup = MethodSetup {
        method: Method::Mc,
        limit_state: default_ls,
    };
    let name = match table.get("method") {
        None => "mc",
        Some(toml::Value::String(s)) if s == "mc" || !keys_of(s).is_empty() => s.as_str(),
        Some(v) => {
            cx.push("method", v, &format!("must be one of {NAMES}"));
            return setup;
        }
    };
    let options = match table.get("method_options") {
        None => toml::Table::new(),
        Some(toml::Value::Table(t)) => t.clone(),
        Some(v) => {
            cx.push("method_options", type_name(v), "must be a table");
            toml::Table::new()
        }
    };
    if name == "mc" {
        if !options.is_empty() {
            cx.push(
                "method_options",
                "(table)",
                "only the methods form, importance, subset and sobol-indices take options",
            );
        }
        return setup;
    }
    if !matches!(mx.model, ModelKind::DualSpin | ModelKind::Penetration) {
        cx.push(
            "method",
            name,
            &format!(
                "needs a closed-form model (dualspin or penetration), not {}; use method = \"mc\"",
                mx.model.name()
            ),
        );
    }
    if mx.dims == 0 {
        cx.push("method", name, "needs at least one dispersed input");
    }
    if mx.replicates > 1 {
        cx.push(
            "replicates",
            mx.replicates,
            &format!("must be 1 with method = \"{name}\" (the method gives its own interval)"),
        );
    }
    if mx.has_stopping {
        cx.push(
            "stopping",
            "(table)",
            &format!("applies to method = \"mc\" only, not \"{name}\""),
        );
    }
    let sobol_design = crate::sampling::design::Design::Sobol;
    if mx.design != crate::sampling::design::Design::Mc
        && !(name == "sobol-indices" && mx.design == sobol_design)
    {
        cx.push(
            "design",
            mx.design.name(),
            &format!(
                "method = \"{name}\" draws its own points: use design = \"mc\"{}",
                if name == "sobol-indices" {
                    " or \"sobol\""
                } else {
                    ""
                }
            ),
        );
    }
    let allowed = keys_of(name);
    for k in options.keys() {
        if !allowed.contains(&k.as_str()) {
            cx.push(
                format!("method_options.{k}"),
                "(key)",
                &format!(
                    "unknown key for method = \"{name}\"; allowed: {}",
                    allowed.join(", ")
                ),
            );
        }
    }
    let field = |k: &str| options.get(k).map(|v| (format!("method_options.{k}"), v));
    if let Some((f, v)) = field("limit_state") {
        match v
            .as_str()
            .and_then(|s| mx.limit_states.iter().find(|id| **id == s))
        {
            Some(id) => setup.limit_state = id,
            None => cx.push(
                f,
                v,
                &format!(
                    "must be one of the study's limit states: {}",
                    mx.limit_states.join(", ")
                ),
            ),
        }
    }
    let real =
        |cx: &mut Ctx, k: &str, ok: &dyn Fn(f64) -> bool, allowed: &str, default: f64| match field(
            k,
        ) {
            None => default,
            Some((f, v)) => match number(v) {
                Some(x) if ok(x) => x,
                _ => {
                    cx.push(f, v, allowed);
                    default
                }
            },
        };
    let form_defaults = FormOptions::default();
    let form = FormOptions {
        max_iterations: real(
            cx,
            "max_iterations",
            &|x| x.fract() == 0.0 && (1.0..=10_000.0).contains(&x),
            "must be an integer in 1..=10000",
            form_defaults.max_iterations.into(),
        ) as u32,
        tolerance: real(
            cx,
            "tolerance",
            &|x| x > 0.0 && x < 1e-2,
            "must be a number in (0, 0.01)",
            form_defaults.tolerance,
        ),
        step: real(
            cx,
            "step",
            &|x| x > 0.0 && x <= 0.1,
            "must be a number in (0, 0.1] (standard deviations)",
            form_defaults.step,
        ),
        sorm: match field("sorm") {
            None => false,
            Some((_, toml::Value::Boolean(b))) => *b,
            Some((f, v)) => {
                cx.push(f, v, "must be true or false");
                false
            }
        },
    };
    setup.method = match name {
        "form" => Method::Form(form),
        "importance" => {
            let center = field("center").and_then(|(f, v)| {
                let xs: Option<Vec<f64>> = v.as_array().and_then(|a| a.iter().map(number).collect());
                match xs {
                    Some(xs) if xs.len() == mx.dims && xs.iter().all(|x| x.is_finite()) => Some(xs),
                    _ => {
                        cx.push(f, v, &format!("must be an array of {} finite numbers: the standard coordinates of the dispersed inputs, in slot order", mx.dims));
                        None
                    }
                }
            });
            Method::Importance { form, center }
        }
        "subset" => {
            let p0 = real(
                cx,
                "p0",
                &|x| x > 0.0 && x <= 0.5 && (1.0 / x - (1.0 / x).round()).abs() < 1e-9,
                "must be in (0, 0.5] with 1/p0 an integer (0.1, 0.2, 0.25, 0.5)",
                0.1,
            );
            let n = real(
                cx,
                "level_samples",
                &|x| x.fract() == 0.0 && (10.0..=1e9).contains(&x),
                "must be an integer in 10..=1000000000",
                mx.samples as f64,
            ) as u64;
            let ns = (1.0 / p0).round() as u64;
            if !n.is_multiple_of(ns) || n < 2 * ns {
                cx.push(
                    if options.contains_key("level_samples") {
                        "method_options.level_samples"
                    } else {
                        "samples"
                    },
                    n,
                    &format!("must be a multiple of 1/p0 = {ns}, at least {}", 2 * ns),
                );
            }
            Method::Subset(SubsetOptions {
                level_samples: n,
                p0,
                proposal_sd: real(
                    cx,
                    "proposal_sd",
                    &|x| x > 0.0 && x <= 10.0,
                    "must be a number in (0, 10]",
                    1.0,
                ),
                max_levels: real(
                    cx,
                    "max_levels",
                    &|x| x.fract() == 0.0 && (1.0..=100.0).contains(&x),
                    "must be an integer in 1..=100",
                    30.0,
                ) as u32,
            })
        }
        _ => {
            let bootstrap = real(
                cx,
                "bootstrap",
                &|x| x.fract() == 0.0 && (10.0..=100_000.0).contains(&x),
                "must be an integer in 10..=100000",
                200.0,
            ) as u32;
            let outputs = match field("outputs") {
                None => Vec::new(),
                Some((f, v)) => {
                    match v.as_array().and_then(|a| {
                        a.iter()
                            .map(|x| x.as_str().map(String::from))
                            .collect::<Option<Vec<_>>>()
                    }) {
                        Some(o) if !o.is_empty() => o,
                        _ => {
                            cx.push(f, v, "must be a non-empty array of output names or g_<limit state> margins");
                            Vec::new()
                        }
                    }
                }
            };
            if mx.samples > u64::from(u32::MAX) {
                cx.push(
                    "samples",
                    mx.samples,
                    "must be at most 4294967295 rows for sobol-indices",
                );
            }
            Method::SobolIndices { bootstrap, outputs }
        }
    };
    setup
}

impl MethodSetup {
    /// The method's name and its resolved options (every default filled in).
    pub(super) fn to_toml(&self) -> (&'static str, toml::Table) {
        let mut t = toml::Table::new();
        let form = |t: &mut toml::Table, f: &FormOptions| {
            t.insert("max_iterations".into(), i64::from(f.max_iterations).into());
            t.insert("tolerance".into(), f.tolerance.into());
            t.insert("step".into(), f.step.into());
        };
        match &self.method {
            Method::Mc => {}
            Method::Form(f) => {
                form(&mut t, f);
                t.insert("sorm".into(), f.sorm.into());
            }
            Method::Importance { form: f, center } => {
                form(&mut t, f);
                if let Some(c) = center {
                    t.insert(
                        "center".into(),
                        c.iter()
                            .map(|&x| toml::Value::from(x))
                            .collect::<Vec<_>>()
                            .into(),
                    );
                }
            }
            Method::Subset(o) => {
                t.insert("level_samples".into(), (o.level_samples as i64).into());
                t.insert("p0".into(), o.p0.into());
                t.insert("proposal_sd".into(), o.proposal_sd.into());
                t.insert("max_levels".into(), i64::from(o.max_levels).into());
            }
            Method::SobolIndices { bootstrap, outputs } => {
                t.insert("bootstrap".into(), i64::from(*bootstrap).into());
                if !outputs.is_empty() {
                    t.insert(
                        "outputs".into(),
                        outputs
                            .iter()
                            .map(|o| toml::Value::from(o.as_str()))
                            .collect::<Vec<_>>()
                            .into(),
                    );
                }
            }
        }
        if !matches!(self.method, Method::SobolIndices { .. }) {
            t.insert("limit_state".into(), self.limit_state.into());
        }
        (self.method.name(), t)
    }
}
