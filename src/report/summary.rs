//! The run summary (summary.json) and its short human-readable form.

use crate::engine::AdapterDescription;
use crate::model::dualspin::inputs::Form;
use crate::stats::replicates::ReplicateInterval;
use crate::stats::{Moments, ProportionSummary, QuantileStore, REPORT_QUANTILES, summarize};
use serde::Serialize;

/// A failure probability with its intervals and its precision.
#[derive(Debug, Clone, Serialize)]
pub struct ProportionReport {
    /// Stable machine id (`eq6_unstable`, `t_max`, `depth`, ...; see the README).
    pub id: String,
    /// What counts as a failure.
    pub limit_state: String,
    pub failures: u64,
    pub n: u64,
    pub p_hat: f64,
    /// Two-sided 95% Wilson score interval.
    pub wilson95: [f64; 2],
    /// Two-sided 95% Clopper-Pearson (exact) interval.
    pub clopper_pearson95: [f64; 2],
    /// One-sided 95% upper bound (Clopper-Pearson; about 3/n at zero failures).
    pub upper95: f64,
    /// Coefficient of variation of `p_hat` (null with no failure).
    pub cov: f64,
    /// Half-width of the Wilson interval over `p_hat` (null with no failure).
    pub rel_half_width95: f64,
    /// Samples a 10% relative half-width needs (normal approximation; null with n = 0).
    pub samples_for_10pct: Option<u64>,
    /// `p_hat`, or `upper95` when no failure was seen (then `samples_for_10pct` is a lower
    /// bound).
    pub samples_for_10pct_at: &'static str,
    /// The failure modes of a compound limit state; each failure counts under the first that
    /// applies, so their counts add up to `failures`. Empty for a simple one.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub parts: Vec<PartReport>,
}

/// How the samples were placed, and the intervals over the replicates of the design.
#[derive(Debug, Clone, Serialize)]
pub struct DesignReport {
    /// `mc`, `lhs` or `sobol`.
    pub design: String,
    pub replicates: u32,
    /// Replicates run to their end (an interrupted run may leave the last one short; its
    /// samples are in the pooled statistics, not in the intervals).
    pub replicates_done: u32,
    pub samples_per_replicate: u64,
    /// Whether the limit states' binomial intervals apply: only to independent samples (`mc`).
    pub binomial_intervals: bool,
    /// With two or more replicates done: each limit state's probability and each output's
    /// mean, per replicate, with the t interval of their mean.
    pub estimates: Vec<ReplicateEstimate>,
}

/// One estimate over the replicates.
#[derive(Debug, Clone, Serialize)]
pub struct ReplicateEstimate {
    /// `p(<limit state id>)` or `mean(<output>)`.
    pub estimate: String,
    /// The estimate of each replicate, in replicate order.
    pub values: Vec<f64>,
    #[serde(flatten)]
    pub interval: ReplicateInterval,
    /// Why the mean of this output need not exist (`RunSpec::heavy_tailed`), or that every
    /// replicate gave the same value (the interval then bounds nothing).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl DesignReport {
    /// The human lines: the design, then the interval of each limit state and of the mean of
    /// each `headline` output that has one (summary.json has them all).
    fn human(&self, headline: &[String]) -> String {
        if self.design == "mc" && self.replicates == 1 {
            return String::new();
        }
        let mut s = format!(
            "  design {}, {} of {} replicates of {} samples (statistics below pool them)\n",
            self.design, self.replicates_done, self.replicates, self.samples_per_replicate
        );
        if !self.binomial_intervals {
            s.push_str(
                "    binomial intervals omitted: the samples of a design are not independent; \
                 quote the t intervals over the replicates\n",
            );
        }
        let shown = |e: &&ReplicateEstimate| {
            e.estimate.starts_with("p(")
                || (e.note.is_none() && headline.iter().any(|h| e.estimate == format!("mean({h})")))
        };
        for e in self.estimates.iter().filter(shown) {
            let i = &e.interval;
            let at = |x: f64| to_resolution(x, i.half_width95);
            s.push_str(&format!(
                "    {} = {} +- {} (95% t interval over {} replicates [{}, {}]), replicate sd {}\n",
                e.estimate,
                at(i.mean),
                Sig2(i.half_width95),
                e.values.len(),
                at(i.interval95[0]),
                at(i.interval95[1]),
                Sig2(i.sd)
            ));
            if let Some(note) = &e.note {
                s.push_str(&format!("      {note}\n"));
            }
        }
        s
    }
}

/// `x` printed to two significant digits of `half` (an interval's half-width), so that the
/// ends of a narrow interval print apart; [`sig`] where `half` is not a positive number.
fn to_resolution(x: f64, half: f64) -> String {
    if !(half > 0.0 && half.is_finite() && x.is_finite()) {
        return sig(x);
    }
    let decimals = (1 - half.log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A spread printed with two significant digits (`{:.2}`: 3.3e-4, 0.0019, 17).
struct Sig2(f64);

impl std::fmt::Display for Sig2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        let mag = x.abs().log10().floor() as i32;
        if (-3..5).contains(&mag) {
            let decimals = (1 - mag).max(0) as usize;
            write!(f, "{x:.decimals$}")
        } else {
            write!(f, "{x:.1e}")
        }
    }
}

/// One failure mode of a compound limit state.
#[derive(Debug, Clone, Serialize)]
pub struct PartReport {
    pub id: String,
    pub description: String,
    pub failures: u64,
    /// `failures / n`, over the same valid samples as the limit state.
    pub p_hat: f64,
}

impl ProportionReport {
    /// The report without the binomial intervals and the precision read from them (null in
    /// summary.json), for samples that are not independent.
    pub fn without_binomial(mut self) -> Self {
        self.wilson95 = [f64::NAN; 2];
        self.clopper_pearson95 = [f64::NAN; 2];
        self.upper95 = f64::NAN;
        self.cov = f64::NAN;
        self.rel_half_width95 = f64::NAN;
        self.samples_for_10pct = None;
        self
    }

    /// The report of `failures` out of `n`, with the (id, description, count) of its parts.
    pub fn new(
        id: &str,
        limit_state: &str,
        failures: u64,
        n: u64,
        parts: &[(&str, &str, u64)],
    ) -> Self {
        let s: ProportionSummary = summarize(failures, n);
        Self {
            id: id.to_string(),
            limit_state: limit_state.to_string(),
            failures,
            n,
            p_hat: s.p_hat,
            wilson95: [s.wilson95.lo, s.wilson95.hi],
            clopper_pearson95: [s.clopper_pearson95.lo, s.clopper_pearson95.hi],
            upper95: s.upper95_one_sided,
            cov: s.cov,
            rel_half_width95: s.rel_half_width95,
            samples_for_10pct: s
                .samples_for_target
                .is_finite()
                .then_some(s.samples_for_target as u64),
            samples_for_10pct_at: if failures == 0 { "upper95" } else { "p_hat" },
            parts: parts
                .iter()
                .map(|&(id, description, k)| PartReport {
                    id: id.to_string(),
                    description: description.to_string(),
                    failures: k,
                    p_hat: summarize(k, n).p_hat,
                })
                .collect(),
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
    /// False for an output whose mean need not exist (its mean and sd change with the seed
    /// however many samples are taken): read its quantiles instead.
    pub moments_reliable: bool,
    /// Why the moments are unreliable.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moments_note: Option<String>,
    /// [value, sample index].
    pub min: Option<(f64, u64)>,
    pub max: Option<(f64, u64)>,
    /// [probability, value] at 0.00135, 0.025, 0.5, 0.975, 0.99865 (type 7, finite values).
    pub quantiles: Vec<(f64, f64)>,
}

impl OutputStats {
    /// Statistics from the merged moments and the values kept for the quantiles; `heavy_tail`
    /// says why the mean need not exist, if it need not.
    pub fn new(name: &str, m: &Moments, values: &QuantileStore, heavy_tail: Option<&str>) -> Self {
        let q = values.quantiles(&REPORT_QUANTILES);
        Self {
            name: name.to_string(),
            n: m.n(),
            nan: m.nan_count(),
            inf: m.inf_count(),
            mean: m.mean(),
            sd: m.sd(),
            moments_reliable: heavy_tail.is_none(),
            moments_note: heavy_tail.map(|r| format!("heavy-tailed, the mean need not exist: {r}")),
            min: m.min(),
            max: m.max(),
            quantiles: REPORT_QUANTILES.iter().copied().zip(q).collect(),
        }
    }
}

/// Why a run stopped where it did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum StopReason {
    /// Every `[stopping]` target held after a block.
    #[serde(rename = "target reached")]
    TargetReached,
    /// All `samples` were done (no `[stopping]`, or its targets never held).
    #[serde(rename = "sample ceiling")]
    SampleCeiling,
    /// A signal stopped it after a block.
    #[serde(rename = "interrupted")]
    Interrupted,
}

/// Why and where the run stopped, and, with a `[stopping]` table, its targets and what the
/// estimate they bound reached there.
#[derive(Debug, Clone, Serialize)]
pub struct StoppingReport {
    pub reason: StopReason,
    pub samples_done: u64,
    #[serde(flatten)]
    pub rule: Option<StopRule>,
}

/// A `[stopping]` table and the precision of its limit state where the run stopped (the
/// values of that limit state's report: `cov`, its Wilson half-width and `rel_half_width95`).
#[derive(Debug, Clone, Serialize)]
pub struct StopRule {
    pub limit_state: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_cov: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_half_width: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_rel_half_width: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_samples: Option<u64>,
    /// Null with no failure (infinite).
    pub cov: f64,
    pub half_width95: f64,
    /// Null with no failure (infinite).
    pub rel_half_width95: f64,
}

/// A shard's samples: global indexes `start..end` (replicate `r`'s sample `i` is
/// `r * samples + i`) of the study's `of`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SampleRange {
    pub start: u64,
    pub end: u64,
    pub of: u64,
}

/// Everything summary.json holds.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub study: String,
    /// FNV-1a of the part of the resolved study that decides the results
    /// ([`crate::study::Study::results_toml`]): equal hashes, equal results.
    pub study_hash: String,
    pub tool_version: String,
    /// When, how long and by which command line the run was made (`dispersion run` only).
    #[serde(flatten)]
    pub run: Option<RunRecord>,
    pub rng: String,
    /// How the blocks' moments are reduced (`stats::reduce::STATISTICS_CONTRACT`).
    pub statistics: String,
    pub design: DesignReport,
    pub model: String,
    /// Input form (dual-spin studies).
    pub form: Option<Form>,
    pub seed: u64,
    pub samples: u64,
    /// Samples evaluated (less than `samples` after an interrupt or an early stop).
    pub samples_done: u64,
    pub interrupted: bool,
    /// The samples a shard covers (`--shard`, `--range`); absent for the whole study.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<SampleRange>,
    /// Why the run stopped after `samples_done` samples.
    pub stopping: StoppingReport,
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

/// When and how a run was made: recorded beside its results, not part of them.
#[derive(Debug, Clone, Serialize)]
pub struct RunRecord {
    /// Start of the run, UTC, RFC 3339 (`2026-01-02T03:04:05Z`).
    pub started_utc: String,
    /// Wall time from the start to the summary, in seconds.
    pub wall_time_s: f64,
    /// The command line, argv as given (lossy UTF-8).
    pub command_line: Vec<String>,
}

/// The start of a run, to fill its [`RunRecord`] in when it is done.
pub struct RunClock {
    started: std::time::SystemTime,
    t0: std::time::Instant,
}

impl RunClock {
    /// Start the clock now.
    pub fn start() -> Self {
        Self {
            started: std::time::SystemTime::now(),
            t0: std::time::Instant::now(),
        }
    }

    /// The record of a run started at [`RunClock::start`] and done now, by this process.
    pub fn record(&self) -> RunRecord {
        RunRecord {
            started_utc: rfc3339_utc(self.started),
            wall_time_s: self.t0.elapsed().as_secs_f64(),
            command_line: std::env::args_os()
                .map(|a| a.to_string_lossy().into_owned())
                .collect(),
        }
    }
}

/// `t` as an RFC 3339 UTC timestamp to the second. Written here (days to civil date, H. Hinnant's
/// algorithm) because Cargo.lock has no date crate (`toml_datetime` parses and prints dates but
/// does not convert a `SystemTime`), and one function does not warrant a new dependency.
pub fn rfc3339_utc(t: std::time::SystemTime) -> String {
    let secs = t
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Days since 1970-01-01 to (year, month, day), in 400-year eras starting on 0000-03-01.
    let z = days + 719_468;
    let era = z / 146_097;
    let doe = z % 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + u64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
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

/// The decimal exponent of the resolution that the probabilities of `l` print at: two
/// significant digits of the Clopper-Pearson width (the wider interval), refined until the ends
/// of each interval differ from each other and from `p_hat` wherever their values do, and no
/// value below 1 prints as 1.
fn resolution(l: &ProportionReport) -> i32 {
    let width = l.clopper_pearson95[1] - l.clopper_pearson95[0];
    let mut exp = if width > 0.0 && width.is_finite() {
        width.log10().floor() as i32 - 1
    } else {
        -3
    };
    let groups: [&[f64]; 3] = [
        &[l.wilson95[0], l.p_hat, l.wilson95[1]],
        &[l.clopper_pearson95[0], l.p_hat, l.clopper_pearson95[1]],
        &[l.p_hat, l.upper95],
    ];
    let clear = |exp: i32| {
        groups.iter().all(|g| {
            let t: Vec<String> = g.iter().map(|&x| probability(x, exp)).collect();
            (0..g.len()).all(|i| {
                (g[i] == 1.0 || t[i].parse::<f64>() != Ok(1.0))
                    && (0..i).all(|j| g[i] == g[j] || t[i] != t[j])
            })
        })
    };
    while exp > -17 && !clear(exp) {
        exp -= 1;
    }
    exp
}

/// A probability printed to the resolution `10^exp`: 0 and 1 as such; from 1e-3 up in fixed
/// notation with at least two significant digits (so p near 1 reads as 0.99987, and 1 - p is
/// plain), below that in scientific notation with the digits down to the resolution, at least
/// two (2.9e-7).
fn probability(x: f64, exp: i32) -> String {
    if !(x > 0.0 && x < 1.0) {
        return format!("{x}");
    }
    let mag = x.log10().floor() as i32;
    if x >= 1e-3 {
        let decimals = (-exp).max(1 - mag).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        let digits = (mag - exp + 1).max(2) as usize;
        format!("{x:.*e}", digits - 1)
    }
}

/// A fraction as a percentage with two significant digits.
fn percent(x: f64) -> String {
    let v = 100.0 * x;
    if !(v > 0.0 && v.is_finite()) {
        return format!("{v}%");
    }
    let decimals = (1 - v.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}%")
}

impl ProportionReport {
    /// The human lines of this limit state: estimate and count, the intervals named, the
    /// precision and what a 10% relative half-width needs, and the parts.
    fn human(&self) -> String {
        if self.upper95.is_nan() {
            let exp = (self.p_hat.log10().floor() as i32 - 3).min(-4);
            return format!(
                "  P({}) = {} ({} of {}) [{}]\n",
                self.limit_state,
                probability(self.p_hat, exp),
                self.failures,
                self.n,
                self.id
            );
        }
        let exp = resolution(self);
        let p = |x: f64| probability(x, exp);
        let mut s = format!(
            "  P({}) = {} ({} of {}) [{}]\n    two-sided 95%: Wilson [{}, {}], Clopper-Pearson [{}, {}]; \
             one-sided 95% upper bound {}\n",
            self.limit_state,
            p(self.p_hat),
            self.failures,
            self.n,
            self.id,
            p(self.wilson95[0]),
            p(self.wilson95[1]),
            p(self.clopper_pearson95[0]),
            p(self.clopper_pearson95[1]),
            p(self.upper95),
        );
        let needed = self
            .samples_for_10pct
            .map_or_else(|| "-".to_string(), |n| n.to_string());
        if self.failures == 0 {
            s.push_str(&format!(
                "    no failure seen: quote the upper bound; a 10% relative half-width needs at \
                 least {needed} samples (more if p is below the bound)\n"
            ));
        } else {
            s.push_str(&format!(
                "    CoV of the estimate {}, relative half-width {}; a 10% relative half-width \
                 needs about {needed} samples\n",
                percent(self.cov),
                percent(self.rel_half_width95),
            ));
        }
        for part in &self.parts {
            s.push_str(&format!(
                "    part {}: {} ({}), p {}\n",
                part.id,
                part.failures,
                part.description,
                p(part.p_hat)
            ));
        }
        s
    }
}

impl StopRule {
    /// The human line: where the run stopped and why, and each target beside what it bounds.
    fn human(&self, reason: StopReason, done: u64) -> String {
        let why = match reason {
            StopReason::TargetReached => "target reached",
            StopReason::SampleCeiling => "sample ceiling (target not reached)",
            StopReason::Interrupted => "interrupted (target not reached)",
        };
        let shown = |x: f64, as_percent: bool| match (x.is_finite(), as_percent) {
            (false, _) => "-".to_string(),
            (true, true) => percent(x),
            (true, false) => sig(x),
        };
        let targets: Vec<String> = [
            ("CoV", self.target_cov, self.cov, true),
            (
                "half-width",
                self.target_half_width,
                self.half_width95,
                false,
            ),
            (
                "relative half-width",
                self.target_rel_half_width,
                self.rel_half_width95,
                true,
            ),
        ]
        .into_iter()
        .filter_map(|(name, target, x, pc)| {
            target.map(|t| format!("{name} {} (target {})", shown(x, pc), shown(t, pc)))
        })
        .collect();
        format!(
            "  stopping on {} after {done} samples: {why}; {}\n",
            self.limit_state,
            targets.join(", ")
        )
    }
}

/// The unit an output prints with (after a space), from the study's unit of time.
fn unit_of(name: &str, t_unit: &str) -> String {
    let unit = match name {
        "T" | "T_abs_min" | "P" | "T_fit" | "T_37" | "T_lin" | "P_lin" | "P_star" => {
            t_unit.to_string()
        }
        // A rate: the inverse of the unit of T (1/s, or Omega).
        "decay_rate" => t_unit
            .strip_prefix("1/")
            .map_or_else(|| format!("1/{t_unit}"), str::to_string),
        "q_t" => "m".to_string(),
        "v0" => "m/s".to_string(),
        "k_min" => "N m/rad".to_string(),
        _ => String::new(),
    };
    if unit.is_empty() {
        unit
    } else {
        format!(" {unit}")
    }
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
            "{}\n  model {} ({}), {} of {} samples{}, seed {}, backend {} ({})\n",
            self.study,
            self.model,
            self.form
                .and_then(|f| serde_json::to_value(f).ok())
                .and_then(|v| v.as_str().map(String::from))
                .unwrap_or_else(|| "-".into()),
            self.samples_done,
            self.samples * u64::from(self.design.replicates),
            if self.design.replicates > 1 {
                format!(
                    " ({} replicates of {})",
                    self.design.replicates, self.samples
                )
            } else {
                String::new()
            },
            self.seed,
            self.backend,
            self.adapter.name
        );
        if self.interrupted {
            s.push_str("  INTERRUPTED: the statistics cover the samples done\n");
        }
        if let Some(r) = &self.stopping.rule {
            s.push_str(&r.human(self.stopping.reason, self.stopping.samples_done));
        }
        s.push_str(&self.design.human(&self.headline));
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
            s.push_str(&l.human());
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
            let q = |i: usize| sig(o.quantiles.get(i).map_or(f64::NAN, |q| q.1));
            let unit = unit_of(&o.name, &self.t_unit);
            // The sample quantiles at 2.5% and 97.5%: where 95% of the samples fall, not a
            // confidence interval.
            s.push_str(&format!(
                "  {:<10} median {}{unit}, 2.5-97.5% quantiles [{}, {}]",
                o.name,
                q(2),
                q(1),
                q(3),
            ));
            if o.moments_reliable {
                s.push_str(&format!(", mean {}, sd {}\n", sig(o.mean), sig(o.sd)));
            } else {
                s.push_str("; heavy-tailed: no mean or sd\n");
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(k: u64, n: u64) -> ProportionReport {
        ProportionReport::new("x", "x fails", k, n, &[])
    }

    /// A summary of no samples with these outputs, all in the headline.
    fn summary_of(outputs: Vec<OutputStats>, t_unit: &str) -> Summary {
        Summary {
            study: "s".into(),
            study_hash: String::new(),
            tool_version: String::new(),
            run: None,
            rng: String::new(),
            statistics: String::new(),
            design: DesignReport {
                design: "mc".into(),
                replicates: 1,
                replicates_done: 1,
                samples_per_replicate: 0,
                binomial_intervals: true,
                estimates: Vec::new(),
            },
            model: "dualspin".into(),
            form: None,
            seed: 0,
            samples: 0,
            samples_done: 0,
            range: None,
            interrupted: false,
            stopping: StoppingReport {
                reason: StopReason::SampleCeiling,
                samples_done: 0,
                rule: None,
            },
            backend: "cpu".into(),
            adapter: AdapterDescription {
                name: String::new(),
                device_type: String::new(),
                backend: String::new(),
                driver: String::new(),
            },
            slots: Vec::new(),
            valid: 0,
            invalid: 0,
            invalid_rules: Vec::new(),
            unrealizable: 0,
            unrealizable_rules: Vec::new(),
            counts: Vec::new(),
            limit_states: Vec::new(),
            quantile_samples: 0,
            headline: outputs.iter().map(|o| o.name.clone()).collect(),
            outputs,
            t_unit: t_unit.into(),
        }
    }

    #[test]
    fn replicate_intervals_print_to_their_resolution() {
        assert_eq!(to_resolution(0.446_123_45, 5.6e-7), "0.44612345");
        assert_eq!(to_resolution(319_680.123, 0.56), "319680.12");
        assert_eq!(to_resolution(18.23, 8.4), "18.2");
        assert_eq!(to_resolution(0.5, f64::NAN), sig(0.5));
        let shown: Vec<String> = [3.3265e-4, 0.0019, 17.34, 6.7e-7, 2.0e6]
            .iter()
            .map(|&x| Sig2(x).to_string())
            .collect();
        assert_eq!(shown, ["3.3e-4", "0.0019", "17", "6.7e-7", "2.0e6"]);
    }

    #[test]
    fn interval_ends_never_collapse_in_print() {
        let cases = [
            (0, 10),
            (1, 10),
            (10, 10),
            (0, 1_000_000),
            (1, 1_000_000),
            (29, 100_000_000),
            (5_000, 10_000),
            (99_987, 100_000),
            (999_999, 1_000_000),
            (999_999_990, 1_000_000_000),
            (1_000_000, 1_000_000),
        ];
        for (k, n) in cases {
            let r = report(k, n);
            let exp = resolution(&r);
            let groups = [
                [r.wilson95[0], r.p_hat, r.wilson95[1]],
                [r.clopper_pearson95[0], r.p_hat, r.clopper_pearson95[1]],
            ];
            for g in groups {
                let t = g.map(|x| probability(x, exp));
                for i in 0..3 {
                    let back: f64 = t[i].parse().expect("a number");
                    assert!(
                        (back - g[i]).abs() <= 0.5 * 10f64.powi(exp) * (1.0 + 1e-9),
                        "{k}/{n}: {} printed {}",
                        g[i],
                        t[i]
                    );
                    assert!(g[i] == 1.0 || back != 1.0, "{k}/{n}: {} printed 1", g[i]);
                    for j in 0..i {
                        assert!(g[i] == g[j] || t[i] != t[j], "{k}/{n}: {t:?} collapse");
                    }
                }
            }
        }
        // The examples: a rare failure, and p near 1 with 1 - p readable.
        let rare = report(29, 100_000_000).human();
        assert!(
            rare.contains("= 2.9e-7 (29 of 100000000)"),
            "rare failure: {rare}"
        );
        assert!(
            rare.contains("Wilson [2.0e-7, 4.2e-7]"),
            "rare failure: {rare}"
        );
        let near_one = report(99_987, 100_000).human();
        assert!(
            near_one.contains("= 0.99987 (99987 of 100000)")
                && near_one.contains("Wilson [0.99978, 0.99992]"),
            "p near 1: {near_one}"
        );
    }

    #[test]
    fn each_bound_is_named_with_the_precision_and_the_samples_needed() {
        let r = report(100, 10_000);
        let h = r.human();
        for needle in [
            "two-sided 95%: Wilson [",
            "Clopper-Pearson [",
            "one-sided 95% upper bound 0.0",
            "CoV of the estimate 9.9%, relative half-width 20%",
            "a 10% relative half-width needs about 38031 samples",
        ] {
            assert!(h.contains(needle), "'{needle}' in {h}");
        }
        assert_eq!(r.samples_for_10pct, Some(38_031), "n for 10%");
        let json = serde_json::to_value(&r).expect("json");
        assert_eq!(json["samples_for_10pct_at"], "p_hat", "{json}");
        assert!(json["cov"].as_f64().is_some(), "{json}");
        assert!(
            json.get("parts").is_none(),
            "a simple limit state has no parts"
        );
        let none = report(0, 1000);
        let h = none.human();
        assert!(
            h.contains("no failure seen") && h.contains("needs at least 128040 samples"),
            "k = 0: {h}"
        );
        let json = serde_json::to_value(&none).expect("json");
        assert_eq!(json["samples_for_10pct_at"], "upper95", "{json}");
        assert!(json["cov"].is_null(), "no CoV without a failure: {json}");
    }

    #[test]
    fn a_compound_limit_state_reports_its_parts() {
        let r = ProportionReport::new(
            "t_max",
            "decays too slowly",
            30,
            1000,
            &[("eq6_unstable", "unstable", 10), ("t_ge_t_max", "slow", 20)],
        );
        let json = serde_json::to_value(&r).expect("json");
        assert_eq!(json["id"], "t_max", "{json}");
        assert_eq!(json["parts"][1]["id"], "t_ge_t_max", "{json}");
        assert_eq!(json["parts"][1]["failures"], 20, "{json}");
        assert_eq!(json["parts"][0]["p_hat"], 0.01, "{json}");
        let h = r.human();
        assert!(
            h.contains("[t_max]")
                && h.contains("part eq6_unstable: 10 (unstable), p 0.010")
                && h.contains("part t_ge_t_max: 20 (slow), p 0.020"),
            "{h}"
        );
    }

    #[test]
    fn heavy_tailed_outputs_print_no_moments_and_rates_print_theirs() {
        let mut m = Moments::new();
        for (i, x) in [0.5, 1.0, 2.0, 4.0].into_iter().enumerate() {
            m.push(i as u64, x);
        }
        let values = QuantileStore::default();
        let t = OutputStats::new("T", &m, &values, Some("1/lambda"));
        let rate = OutputStats::new("decay_rate", &m, &values, None);
        let json = serde_json::to_value(&t).expect("json");
        assert_eq!(json["moments_reliable"], false, "{json}");
        assert!(
            json["moments_note"]
                .as_str()
                .is_some_and(|s| s.contains("1/lambda")),
            "{json}"
        );
        let json = serde_json::to_value(&rate).expect("json");
        assert_eq!(json["moments_reliable"], true, "{json}");
        assert!(json.get("moments_note").is_none(), "{json}");
        let h = summary_of(vec![t, rate], "s").human();
        let line = |name: &str| {
            h.lines()
                .find(|l| l.trim_start().starts_with(name))
                .unwrap_or_default()
                .to_string()
        };
        assert!(
            line("T ").contains("heavy-tailed: no mean or sd") && !line("T ").contains("mean 1"),
            "{h}"
        );
        assert!(
            line("decay_rate").contains("1/s")
                && line("decay_rate").contains("mean 1.8750, sd 1.5478"),
            "{h}"
        );
        let groups = summary_of(
            vec![OutputStats::new("decay_rate", &m, &values, None)],
            "1/Omega",
        );
        assert!(groups.human().contains(" Omega, "), "{}", groups.human());
    }

    #[test]
    fn start_dates_are_rfc3339_utc() {
        use std::time::{Duration, UNIX_EPOCH};
        for (secs, want) in [
            (0, "1970-01-01T00:00:00Z"),
            (951_782_400, "2000-02-29T00:00:00Z"),
            (1_709_251_199, "2024-02-29T23:59:59Z"),
            (4_102_444_800, "2100-01-01T00:00:00Z"),
            (1_798_761_599, "2026-12-31T23:59:59Z"),
        ] {
            let t = UNIX_EPOCH + Duration::from_secs(secs);
            assert_eq!(rfc3339_utc(t), want, "{secs} s");
        }
    }
}
