//! summary.json of a study whose `method` is not plain Monte Carlo: what the method found,
//! with the evaluations it took, and its human text.

use crate::engine::AdapterDescription;
use crate::methods::form::FormResult;
use crate::methods::importance::{ImportanceEstimate, ImportanceSums};
use crate::methods::sobol::SobolIndices;
use crate::methods::subset::SubsetResult;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Everything summary.json of a method run holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MethodSummary {
    pub study: String,
    /// As in a Monte Carlo summary: equal hashes, equal results.
    pub study_hash: String,
    pub tool_version: String,
    pub model: String,
    pub method: String,
    pub seed: u64,
    pub backend: String,
    pub adapter: AdapterDescription,
    /// The dispersed inputs, in slot order: the coordinates of the standard space.
    pub standard_inputs: Vec<String>,
    /// The limit state estimated (FORM, importance sampling, subset simulation).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit_state: Option<LimitStateRef>,
    /// Model evaluations, all steps together (FORM's finite differences included).
    pub evaluations: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub form: Option<FormReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub importance: Option<ImportanceReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub subset: Option<SubsetResult>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sobol_indices: Option<SobolReport>,
}

/// The limit state a method estimates, with its margin in words.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LimitStateRef {
    pub id: String,
    pub prose: String,
    pub margin: String,
}

/// FORM's result with the design point in the study's units.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FormReport {
    #[serde(flatten)]
    pub result: FormResult,
    /// Every input at the design point, in slot order.
    pub design_point_inputs: Vec<(String, f64)>,
}

/// Importance sampling: the center used, the sums and the estimate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ImportanceReport {
    /// `"form"` (FORM's design point) or `"given"` (`method_options.center`).
    pub center_from: String,
    pub center: Vec<f64>,
    pub sums: ImportanceSums,
    #[serde(flatten)]
    pub estimate: ImportanceEstimate,
    /// A shard's sums batch by batch (the whole run's batches, folded in order, are `sums`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub batches: Vec<ImportanceSums>,
}

/// Sobol' indices of each output asked, over the standard inputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SobolReport {
    /// `"sobol"` (scrambled Sobol' design) or `"mc"`.
    pub design: String,
    pub rows: u64,
    pub bootstrap: u32,
    pub outputs: Vec<(String, SobolIndices)>,
}

impl MethodSummary {
    /// summary.json's text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("invariant: the summary serializes") + "\n"
    }

    /// The terminal text of the run.
    pub fn human(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: method {} on {} ({} evaluations, {})",
            self.study, self.method, self.model, self.evaluations, self.backend
        );
        if let Some(ls) = &self.limit_state {
            let _ = writeln!(
                s,
                "  limit state {}: {} (margin {})",
                ls.id, ls.prose, ls.margin
            );
        }
        if let Some(f) = &self.form {
            let r = &f.result;
            if r.converged {
                let _ = writeln!(
                    s,
                    "  FORM: beta = {:.6}, P_FORM = {:.4e} ({} iterations)",
                    r.beta, r.p_form, r.iterations
                );
            } else {
                let _ = writeln!(
                    s,
                    "  FORM did not converge: {}",
                    r.message.as_deref().unwrap_or("")
                );
            }
            for ((name, a), u) in self
                .standard_inputs
                .iter()
                .zip(&r.importance)
                .zip(&r.design_point)
            {
                let x = f
                    .design_point_inputs
                    .iter()
                    .find(|(n, _)| n == name)
                    .map_or(f64::NAN, |(_, x)| *x);
                let _ = writeln!(
                    s,
                    "    {name:>10}: alpha^2 = {a:.4}, u* = {u:+.4}, x* = {x:.6e}"
                );
            }
            if let Some(so) = &r.sorm {
                let show =
                    |p: Option<f64>| p.map_or("not applicable".to_string(), |p| format!("{p:.4e}"));
                let _ = writeln!(
                    s,
                    "  SORM: Breitung {}, Hohenbichler-Rackwitz {}",
                    show(so.p_breitung),
                    show(so.p_hohenbichler)
                );
            }
        }
        if let Some(i) = &self.importance {
            let e = &i.estimate;
            let _ = writeln!(
                s,
                "  importance sampling: P = {:.4e} (CoV {:.3}, 95% [{:.4e}, {:.4e}]), {} samples, {} failures, ESS {:.0}",
                e.probability, e.cov, e.ci95[0], e.ci95[1], i.sums.samples, i.sums.failures, e.ess
            );
        }
        if let Some(r) = &self.subset {
            let _ = writeln!(
                s,
                "  subset simulation: P = {:.4e} (CoV {:.3}; {:.3} with the levels fully correlated; 95% [{:.4e}, {:.4e}]), {} levels{}",
                r.probability,
                r.cov,
                r.cov_correlated_levels,
                r.ci95[0],
                r.ci95[1],
                r.levels.len(),
                if r.converged {
                    ""
                } else {
                    ", NOT converged (an upper bound)"
                }
            );
            for (l, lv) in r.levels.iter().enumerate() {
                let _ = writeln!(
                    s,
                    "    level {l}: threshold {:.4e}, p {:.4}, acceptance {:.3}, gamma {:.2}",
                    lv.threshold, lv.probability, lv.acceptance, lv.gamma
                );
            }
        }
        if let Some(so) = &self.sobol_indices {
            let _ = writeln!(
                s,
                "  Sobol' indices ({} design, {} rows, first order S and total T):",
                so.design, so.rows
            );
            for (name, ix) in &so.outputs {
                let _ = writeln!(s, "    {name} ({} rows used):", ix.rows);
                for ((input, f), t) in self.standard_inputs.iter().zip(&ix.first).zip(&ix.total) {
                    let _ = writeln!(
                        s,
                        "      {input:>10}: S = {:.4} [{:.4}, {:.4}], T = {:.4} [{:.4}, {:.4}]",
                        f.value, f.ci95[0], f.ci95[1], t.value, t.ci95[0], t.ci95[1]
                    );
                }
            }
        }
        s
    }
}
