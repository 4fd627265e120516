//! `[stopping]` of a study: stop at the first block where the estimate of one limit state is
//! precise enough, with `samples` as the ceiling. Blocks are the model's (never the backend's
//! or the threads'), so the same study stops at the same sample everywhere.

use super::penetration::PenetrationSetup;
use super::problems::{Ctx, number, type_name};
use super::{LimitState, MAX_SAMPLES, ModelKind};
use crate::stats::ProportionSummary;

/// When a run may stop before its `samples`: every target given holds for the limit state
/// `limit_state`, and at least `min_samples` samples are done.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopping {
    limit_state: &'static str,
    target_cov: Option<f64>,
    target_half_width: Option<f64>,
    target_rel_half_width: Option<f64>,
    min_samples: Option<u64>,
}

impl Stopping {
    /// Id of the limit state whose estimate decides (as summary.json names it).
    pub fn limit_state(&self) -> &'static str {
        self.limit_state
    }
    /// Largest coefficient of variation of `p_hat` that stops the run.
    pub fn target_cov(&self) -> Option<f64> {
        self.target_cov
    }
    /// Largest half-width of the two-sided 95% Wilson interval that stops the run.
    pub fn target_half_width(&self) -> Option<f64> {
        self.target_half_width
    }
    /// Largest Wilson half-width over `p_hat` that stops the run.
    pub fn target_rel_half_width(&self) -> Option<f64> {
        self.target_rel_half_width
    }
    /// No stop before this many samples.
    pub fn min_samples(&self) -> Option<u64> {
        self.min_samples
    }

    /// Whether the run stops after `done` samples whose limit state reads `s`. `s` is what the
    /// summary reports (`stats::summarize` of the same counts), so a stop matches summary.json.
    /// Without a failure CoV and relative half-width are infinite (or NaN without a valid
    /// sample) and never meet their targets.
    pub fn holds(&self, s: &ProportionSummary, done: u64) -> bool {
        let met = |target: Option<f64>, x: f64| target.is_none_or(|t| x <= t);
        done >= self.min_samples.unwrap_or(0)
            && met(self.target_cov, s.cov)
            && met(self.target_half_width, s.wilson95.half_width())
            && met(self.target_rel_half_width, s.rel_half_width95)
    }

    /// The resolved table: the limit state always (also when it was the default), the targets
    /// and `min_samples` as given.
    pub(super) fn to_toml(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("limit_state".into(), self.limit_state.into());
        for (key, v) in [
            ("target_cov", self.target_cov),
            ("target_half_width", self.target_half_width),
            ("target_rel_half_width", self.target_rel_half_width),
        ] {
            if let Some(x) = v {
                t.insert(key.into(), x.into());
            }
        }
        if let Some(n) = self.min_samples {
            t.insert("min_samples".into(), (n as i64).into());
        }
        t
    }
}

/// The ids of the limit states a study's summary reports, in its order. `run`'s specs build
/// those limit states; tests/stopping.rs checks that both name the same ids.
pub(super) fn limit_state_ids(
    model: ModelKind,
    ls: &LimitState,
    penetration: Option<&PenetrationSetup>,
) -> Vec<&'static str> {
    let t_max = ls.t_max.is_some();
    let mut ids = Vec::new();
    let mut push = |on: bool, id| {
        if on {
            ids.push(id)
        }
    };
    match model {
        ModelKind::DualSpin => {
            push(true, "eq6_unstable");
            push(t_max, "t_max");
        }
        ModelKind::DualSpinLinear => {
            push(true, "cubic_unstable");
            push(t_max, "t_lin_max");
            push(true, "eq6_unstable");
        }
        ModelKind::DualSpinSim => {
            push(true, "sim_grows");
            push(t_max, "t_star_max");
            push(true, "eq6_unstable");
            push(true, "cubic_unstable");
        }
        ModelKind::Penetration => {
            let l = penetration.map(|p| p.limits).unwrap_or_default();
            push(l.h > 0.0, "depth");
            push(l.perforation_factor > 0.0, "perforation");
            push(l.spall_factor > 0.0, "spall");
        }
    }
    ids
}

const KEYS: &str = "limit_state, target_cov, target_half_width, target_rel_half_width, min_samples";

/// Parse `[stopping]` (optional) against the limit states `ids` of the study; `ids_known` is
/// false when the tables that decide them had problems (already reported), so that an id is
/// not also called unknown.
pub(super) fn parse_stopping(
    cx: &mut Ctx,
    v: Option<&toml::Value>,
    ids: &[&'static str],
    ids_known: bool,
) -> Option<Stopping> {
    let v = v?;
    let toml::Value::Table(t) = v else {
        cx.push("stopping", type_name(v), "must be a table");
        return None;
    };
    let before = cx.problems.len();
    let mut s = Stopping {
        limit_state: "",
        target_cov: None,
        target_half_width: None,
        target_rel_half_width: None,
        min_samples: None,
    };
    let choose = || format!("choose from {}", ids.join(", "));
    let mut named = None;
    for (k, v) in t {
        let field = format!("stopping.{k}");
        // Targets are fractions; the Wilson half-width never exceeds 1/2, so a target at or
        // above it would hold before the first sample.
        let (slot, hi, allowed) = match k.as_str() {
            "limit_state" => {
                match v {
                    toml::Value::String(id) => named = Some((id.clone(), v.clone())),
                    _ => cx.push(field, v, &format!("must be a string; {}", choose())),
                }
                continue;
            }
            "min_samples" => {
                match v {
                    toml::Value::Integer(n) if (1..=MAX_SAMPLES as i64).contains(n) => {
                        s.min_samples = Some(*n as u64)
                    }
                    _ => cx.push(
                        field,
                        v,
                        &format!("must be an integer in 1..={MAX_SAMPLES}"),
                    ),
                }
                continue;
            }
            "target_cov" => (&mut s.target_cov, 1.0, "must be in (0, 1)"),
            "target_half_width" => (&mut s.target_half_width, 0.5, "must be in (0, 0.5)"),
            "target_rel_half_width" => (&mut s.target_rel_half_width, 1.0, "must be in (0, 1)"),
            _ => {
                cx.push(field, "(key)", &format!("unknown key; allowed: {KEYS}"));
                continue;
            }
        };
        match number(v) {
            Some(x) if x > 0.0 && x < hi => *slot = Some(x),
            Some(x) => cx.push(field, x, allowed),
            None => cx.push(field, v, &format!("must be a number, not {}", type_name(v))),
        }
    }
    let written_target = ["target_cov", "target_half_width", "target_rel_half_width"]
        .iter()
        .any(|k| t.contains_key(*k));
    if !written_target {
        cx.push(
            "stopping",
            "(table)",
            "give at least one of target_cov, target_half_width, target_rel_half_width",
        );
    }
    if ids_known {
        match (named, ids) {
            (_, []) => cx.push(
                "stopping",
                "(table)",
                "the study has no limit state to stop on",
            ),
            (Some((id, v)), _) => match ids.iter().find(|i| **i == id) {
                Some(i) => s.limit_state = i,
                None => cx.push(
                    "stopping.limit_state",
                    v,
                    &format!("not a limit state of this study; {}", choose()),
                ),
            },
            (None, [only]) => s.limit_state = only,
            (None, _) => cx.push(
                "stopping.limit_state",
                "(missing)",
                &format!(
                    "required when the study has more than one limit state; {}",
                    choose()
                ),
            ),
        }
    }
    (cx.problems.len() == before && !s.limit_state.is_empty()).then_some(s)
}
