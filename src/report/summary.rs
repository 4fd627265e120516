//! The run summary (summary.json) and its short human-readable form.

use crate::engine::AdapterDescription;
use crate::model::dualspin::inputs::Form;
use crate::stats::{Moments, ProportionSummary, QuantileStore, REPORT_QUANTILES, summarize};
use serde::Serialize;

/// A failure probability with its intervals.
#[derive(Debug, Clone, Serialize)]
pub struct ProportionReport {
    /// What counts as a failure.
    pub limit_state: String,
    pub failures: u64,
    pub n: u64,
    pub p_hat: f64,
    pub wilson95: [f64; 2],
    pub clopper_pearson95: [f64; 2],
    /// One-sided 95% upper bound (Clopper-Pearson; about 3/n at zero failures).
    pub upper95: f64,
}

impl ProportionReport {
    /// The report of `failures` out of `n`.
    pub fn new(limit_state: &str, failures: u64, n: u64) -> Self {
        let s: ProportionSummary = summarize(failures, n);
        Self {
            limit_state: limit_state.to_string(),
            failures,
            n,
            p_hat: s.p_hat,
            wilson95: [s.wilson95.lo, s.wilson95.hi],
            clopper_pearson95: [s.clopper_pearson95.lo, s.clopper_pearson95.hi],
            upper95: s.upper95_one_sided,
        }
    }
}

/// Statistics of one output over the valid samples.
#[derive(Debug, Clone, Serialize)]
pub struct OutputStats {
    pub name: String,
    /// Finite values.
    pub n: u64,
    pub nan: u64,
    /// Infinite values (e.g. T of neutral samples), excluded from mean and sd.
    pub inf: u64,
    pub mean: f64,
    pub sd: f64,
    /// [value, sample index].
    pub min: Option<(f64, u64)>,
    pub max: Option<(f64, u64)>,
    /// [probability, value] at 0.00135, 0.025, 0.5, 0.975, 0.99865 (type 7, finite values).
    pub quantiles: Vec<(f64, f64)>,
}

impl OutputStats {
    /// Statistics from the merged moments and the values kept for the quantiles.
    pub fn new(name: &str, m: &Moments, values: &QuantileStore) -> Self {
        let q = values.quantiles(&REPORT_QUANTILES);
        Self {
            name: name.to_string(),
            n: m.n(),
            nan: m.nan_count(),
            inf: m.inf_count(),
            mean: m.mean(),
            sd: m.sd(),
            min: m.min(),
            max: m.max(),
            quantiles: REPORT_QUANTILES.iter().copied().zip(q).collect(),
        }
    }
}

/// Everything summary.json holds.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub study: String,
    /// FNV-1a of the resolved study text.
    pub study_hash: String,
    pub tool_version: String,
    pub rng: String,
    pub model: String,
    /// Input form (dual-spin studies).
    pub form: Option<Form>,
    pub seed: u64,
    pub samples: u64,
    /// Samples evaluated (less than `samples` after an interrupt).
    pub samples_done: u64,
    pub interrupted: bool,
    pub backend: String,
    pub adapter: AdapterDescription,
    /// Input name of each Philox slot, in slot order.
    pub slots: Vec<String>,
    pub valid: u64,
    /// Samples whose sampled inputs break a model rule; excluded from the statistics.
    pub invalid: u64,
    pub invalid_rules: Vec<(String, u64)>,
    /// Samples whose groups no real pair of axisymmetric bodies can produce (computed, flagged).
    pub unrealizable: u64,
    pub unrealizable_rules: Vec<(String, u64)>,
    /// Counted properties of the valid samples (stable, neutral; shallow_stop).
    pub counts: Vec<(String, u64)>,
    pub limit_states: Vec<ProportionReport>,
    /// Valid samples the quantiles are computed from (the first ones, up to a cap).
    pub quantile_samples: u64,
    pub outputs: Vec<OutputStats>,
    /// Unit of T, P and |T|min (dual-spin).
    pub t_unit: String,
    /// Outputs shown in the human summary.
    #[serde(skip)]
    pub headline: Vec<String>,
}

/// FNV-1a 64-bit hash as hex (stable across platforms and versions).
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        format!("{x:.4}")
    } else {
        format!("{x:.4e}")
    }
}

impl Summary {
    /// The pretty JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }

    /// A short human summary for the terminal.
    pub fn human(&self) -> String {
        let mut s = format!(
            "{}\n  model {} ({}), {} of {} samples, seed {}, backend {} ({})\n",
            self.study,
            self.model,
            self.form
                .and_then(|f| serde_json::to_value(f).ok())
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_else(|| "-".into()),
            self.samples_done,
            self.samples,
            self.seed,
            self.backend,
            self.adapter.name
        );
        if self.interrupted {
            s.push_str("  INTERRUPTED: the statistics cover the samples done\n");
        }
        if self.invalid > 0 {
            s.push_str(&format!("  {} samples invalid (excluded):", self.invalid));
            for (r, c) in &self.invalid_rules {
                s.push_str(&format!(" [{r}: {c}]"));
            }
            s.push('\n');
        }
        if self.unrealizable > 0 {
            s.push_str(&format!(
                "  {} samples with unrealizable groups (kept, flagged):",
                self.unrealizable
            ));
            for (r, c) in &self.unrealizable_rules {
                s.push_str(&format!(" [{r}: {c}]"));
            }
            s.push('\n');
        }
        for l in &self.limit_states {
            s.push_str(&format!(
                "  P({}) = {} ({} of {}); 95% Wilson [{}, {}], Clopper-Pearson [{}, {}], upper {}\n",
                l.limit_state,
                sig(l.p_hat),
                l.failures,
                l.n,
                sig(l.wilson95[0]),
                sig(l.wilson95[1]),
                sig(l.clopper_pearson95[0]),
                sig(l.clopper_pearson95[1]),
                sig(l.upper95)
            ));
        }
        if !self.counts.is_empty() {
            let c: Vec<String> = self
                .counts
                .iter()
                .map(|(n, c)| format!("{n}: {c}"))
                .collect();
            s.push_str(&format!("  counts of valid samples: {}\n", c.join(", ")));
        }
        if self.quantile_samples < self.valid {
            s.push_str(&format!(
                "  (quantiles below are those of the first {} valid samples)\n",
                self.quantile_samples
            ));
        }
        for o in self
            .outputs
            .iter()
            .filter(|o| self.headline.contains(&o.name))
        {
            let med = o.quantiles.get(2).map_or(f64::NAN, |q| q.1);
            let unit = match o.name.as_str() {
                "T" | "T_abs_min" | "P" | "T_fit" | "T_37" | "T_lin" | "P_lin" | "P_star" => {
                    format!(" {}", self.t_unit)
                }
                "q_t" => " m".to_string(),
                "v0" => " m/s".to_string(),
                "k_min" => " N m/rad".to_string(),
                _ => String::new(),
            };
            // The sample quantiles at 2.5% and 97.5%: where 95% of the samples fall, not a
            // confidence interval.
            s.push_str(&format!(
                "  {:<10} median {}{unit}, 2.5-97.5% quantiles [{}, {}]\n",
                o.name,
                sig(med),
                sig(o.quantiles.get(1).map_or(f64::NAN, |q| q.1)),
                sig(o.quantiles.get(3).map_or(f64::NAN, |q| q.1)),
            ));
        }
        s
    }
}
