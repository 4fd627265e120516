//! A study whose `method` is not plain Monte Carlo: the study's inputs through the Nataf
//! transform, the method's points evaluated in batches by the study's kernel with every input
//! given (so either backend gives the same records, bit for bit), FORM's limit state on the
//! f64 model, and the summary.

use super::{LimitState, Margin, RunSpec};
use crate::engine::{Backend, BackendChoice};
use crate::error::GpuError;
use crate::kernels::Kernel;
use crate::methods::BATCH_POINTS;
use crate::methods::form::{FormResult, form};
use crate::methods::importance::{Importance, ImportanceSums};
use crate::methods::sobol::SobolPlan;
use crate::methods::subset::subset;
use crate::model::dualspin::energy_sink::{lambda, time_constant};
use crate::model::dualspin::inputs::{groups, rate};
use crate::report::method_summary::{
    FormReport, ImportanceReport, LimitStateRef, MethodSummary, SobolReport,
};
use crate::sampling::design::Design;
use crate::sampling::nataf::Nataf;
use crate::sampling::philox::key_of_seed;
use crate::study::{Method, ModelKind, Study};
use std::ops::Range;

/// Where a method run evaluates, and how it saves and resumes.
pub struct MethodRequest<'a> {
    pub choice: BackendChoice,
    pub threads: Option<usize>,
    pub adapter: Option<&'a str>,
    /// The batches of importance sampling to run: all of them, or a shard's.
    pub batches: Range<u64>,
    /// The saved state to continue from (importance sampling).
    pub resume: Option<MethodState>,
    /// Called after each batch of importance sampling with the state so far; it decides
    /// whether to save it.
    pub checkpoint: &'a mut dyn FnMut(&MethodState) -> anyhow::Result<()>,
}

/// What a method run saves between batches: importance sampling's sums of each batch before
/// the sample `next`, with the center they were drawn around (points are index-addressable,
/// so the samples from `next` on are the same whenever they are drawn, and the batches fold
/// in the same order: a resumed run ends with the same bits).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct MethodState {
    pub next: u64,
    pub center: Vec<f64>,
    pub batches: Vec<ImportanceSums>,
    /// The FORM step that found the center, if it did.
    pub form: Option<FormReport>,
    /// Model evaluations so far, FORM's included.
    pub evaluations: u64,
}

/// The study's model at given points: a batch kernel per call, its records read by name.
struct Points<'a> {
    study: &'a Study,
    spec: &'a RunSpec,
    nataf: Nataf,
    backend: Backend,
    note: Option<String>,
    evaluations: u64,
}

/// What a record says about one limit state.
#[derive(Debug, Clone, Copy)]
struct Outcome {
    valid: bool,
    failed: bool,
    margin: f64,
}

impl<'a> Points<'a> {
    fn open(study: &'a Study, spec: &'a RunSpec, req: &MethodRequest<'_>) -> anyhow::Result<Self> {
        let dists = study.inputs().iter().map(|i| i.dist).collect();
        let nataf = Nataf::new(dists, study.correlation().map(|c| c.copula()));
        let probe = batch_kernel(study, &nataf, &vec![0.0; nataf.dims()])?;
        let (backend, note) =
            Backend::open_on(req.choice, req.threads, req.adapter, &[probe.as_ref()], &[])?;
        Ok(Self {
            study,
            spec,
            nataf,
            backend,
            note,
            evaluations: 0,
        })
    }

    /// The records of the standard points `u` (row-major, `dims` a point).
    fn records(&mut self, u: &[f64]) -> Result<(Vec<u32>, usize), GpuError> {
        let kernel = batch_kernel(self.study, &self.nataf, u).map_err(|e| GpuError::Shader {
            kernel: "batch",
            message: e.to_string(),
        })?;
        let words = kernel.record_words();
        let rows = u.len() / self.nataf.dims();
        let mut out = vec![0u32; rows * words];
        self.backend
            .eval(kernel.as_ref(), 0, rows as u64, &mut out)?;
        self.evaluations += rows as u64;
        Ok((out, words))
    }

    /// A float column of a record by name, or a margin `g_<limit state>` as samples.csv has it.
    fn value(&self, rec: &[u32], name: &str) -> Option<f64> {
        let c = &self.spec.columns;
        let v = match c.floats.iter().find(|(_, n)| *n == name) {
            Some((w, _)) => f32::from_bits(rec[*w]),
            None => c
                .margins
                .iter()
                .find(|m| m.0 == name)?
                .1
                .at(|w| f32::from_bits(rec[w])),
        };
        Some(f64::from(v))
    }

    fn outcome(&self, rec: &[u32], ls: &LimitState) -> Outcome {
        let flags = *rec.last().expect("invariant: a record ends with its flags");
        let rules = self.spec.invalid_rules.len() as u32;
        let invalid = (flags >> self.spec.invalid_shift) & ((1u64 << rules) - 1) as u32;
        let valid = invalid == 0;
        // The margin in f64 from the record's f32 outputs (not rounded to f32 as samples.csv
        // prints it): subset simulation's thresholds see the model's resolution.
        let margin = match (valid, ls.margin) {
            (true, Some(m)) => m.of(|n| self.value(rec, n)).unwrap_or(f64::NAN),
            _ => f64::NAN,
        };
        Outcome {
            valid,
            failed: valid && flags & ls.bit != 0,
            margin,
        }
    }

    /// Each point's outcome for `ls`.
    fn outcomes(&mut self, u: &[f64], ls: &LimitState) -> Result<Vec<Outcome>, GpuError> {
        let (recs, words) = self.records(u)?;
        Ok(recs.chunks(words).map(|r| self.outcome(r, ls)).collect())
    }
}

/// The study's kernel with every input given, at the standard points `u` (rounded to f32
/// once, after the f64 transform).
fn batch_kernel(study: &Study, nataf: &Nataf, u: &[f64]) -> anyhow::Result<Box<dyn Kernel>> {
    let given: Vec<f32> = u
        .chunks(nataf.dims())
        .flat_map(|p| nataf.to_physical(p).into_iter().map(|x| x as f32))
        .collect();
    Ok(match study.model() {
        ModelKind::Penetration => Box::new(super::penetration::kernel(study)?.with_given(given)),
        _ => {
            let k = super::dualspin::kernel(study);
            Box::new(crate::kernels::energy_sink::EnergySinkKernel::batch(
                k.ec,
                study.inputs().len(),
                given,
            ))
        }
    })
}

/// The limit state's margin on the f64 model at inputs `x` (slot order): the names a margin
/// reads, computed from the paper's formulas (`model`), not the f32 kernel. NaN where the
/// model refuses the inputs.
fn margin_f64(study: &Study, margin: &Margin, x: &[f64]) -> f64 {
    match study.model() {
        ModelKind::Penetration => {
            let opts = study.penetration().map(|p| p.options).unwrap_or_default();
            let inputs = crate::model::penetration::inputs::model_inputs(x);
            match crate::model::penetration::evaluate(&inputs, &opts) {
                Ok(o) => margin
                    .of(|n| (n == "q_t").then_some(o.q_t))
                    .unwrap_or(f64::NAN),
                Err(_) => f64::NAN,
            }
        }
        _ => {
            let (g, omega) = (groups(study.form(), x), rate(study.form(), x));
            margin
                .of(|n| match n {
                    "alpha" => Some(g.alpha),
                    "rho" => Some(g.rho),
                    "beta1" => Some(g.beta1),
                    "lambda" => Some(lambda(&g)),
                    "T" => Some(time_constant(&g) / omega),
                    _ => None,
                })
                .unwrap_or(f64::NAN)
        }
    }
}

/// Run the study's method (not `mc`) and build its summary; the backend note, if any, second.
pub fn run_method(
    study: &Study,
    spec: &RunSpec,
    req: &mut MethodRequest<'_>,
) -> anyhow::Result<(MethodSummary, Option<String>)> {
    let setup = study.method();
    let ls = spec
        .limit_states
        .iter()
        .find(|l| l.id == setup.limit_state)
        .cloned()
        .ok_or_else(|| anyhow::anyhow!("limit state {} not in the model", setup.limit_state))?;
    let mut pts = Points::open(study, spec, req)?;
    let resume = req.resume.take();
    let key = key_of_seed(study.seed());
    let d = pts.nataf.dims();
    let names: Vec<String> = pts
        .nataf
        .slots()
        .iter()
        .map(|&s| study.inputs()[s].name.to_string())
        .collect();
    let mut summary = MethodSummary {
        study: study.name().to_string(),
        study_hash: crate::report::summary::fnv1a_hex(study.results_toml().as_bytes()),
        tool_version: env!("CARGO_PKG_VERSION").to_string(),
        model: study.model().name().to_string(),
        method: setup.method.name().to_string(),
        seed: study.seed(),
        backend: pts.backend.kind().to_string(),
        adapter: pts.backend.description(),
        standard_inputs: names,
        limit_state: None,
        evaluations: 0,
        form: None,
        importance: None,
        subset: None,
        sobol_indices: None,
    };
    let ls_ref = || LimitStateRef {
        id: ls.id.to_string(),
        prose: ls.prose.clone(),
        margin: ls.margin.map_or("(none)".into(), |m| m.describe()),
    };
    let mut form_evaluations = 0;
    let mut run_form = |pts: &Points<'_>, opts| -> anyhow::Result<FormReport> {
        let margin = ls
            .margin
            .ok_or_else(|| anyhow::anyhow!("limit state {} has no margin", ls.id))?;
        let mut g = |u: &[f64]| {
            Ok::<f64, std::convert::Infallible>(margin_f64(
                study,
                &margin,
                &pts.nataf.to_physical(u),
            ))
        };
        let result: FormResult = match form(d, &mut g, opts) {
            Ok(r) => r,
            Err(e) => match e {},
        };
        form_evaluations += result.evaluations;
        let x = pts.nataf.to_physical(&result.design_point);
        Ok(FormReport {
            design_point_inputs: study
                .inputs()
                .iter()
                .map(|i| i.name.to_string())
                .zip(x)
                .collect(),
            result,
        })
    };
    match &setup.method {
        Method::Mc => anyhow::bail!("invariant: plain Monte Carlo runs through run::run"),
        Method::Form(opts) => {
            summary.limit_state = Some(ls_ref());
            summary.form = Some(run_form(&pts, opts)?);
        }
        Method::Importance { form: opts, center } => {
            summary.limit_state = Some(ls_ref());
            let (center, from) = match center {
                Some(c) => (c.clone(), "given"),
                // FORM's design point, which the run saved with its sums: no FORM again.
                None if let Some(r) = &resume => {
                    summary.form = r.form.clone();
                    (r.center.clone(), "form")
                }
                None => {
                    let f = run_form(&pts, opts)?;
                    if !f.result.converged {
                        anyhow::bail!(
                            "importance sampling needs a design point, and FORM did not converge: {} \
                             (give method_options.center, or adjust max_iterations / tolerance)",
                            f.result.message.as_deref().unwrap_or("")
                        );
                    }
                    let c = f.result.design_point.clone();
                    summary.form = Some(f);
                    (c, "form")
                }
            };
            let is = Importance {
                center: center.clone(),
                key,
            };
            let (mut batch, mut batches) = match resume {
                Some(r) if r.center == center => {
                    // Every evaluation before the checkpoint (a resumed run runs no FORM).
                    pts.evaluations = r.evaluations;
                    (req.batches.start + r.batches.len() as u64, r.batches)
                }
                _ => (req.batches.start, Vec::new()),
            };
            let n = study.samples();
            while batch < req.batches.end {
                let first = batch * BATCH_POINTS as u64;
                let count = (n - first).min(BATCH_POINTS as u64);
                let mut u = vec![0.0; count as usize * d];
                let log_w: Vec<f64> = u
                    .chunks_mut(d)
                    .enumerate()
                    .map(|(j, p)| is.point(first + j as u64, p))
                    .collect();
                let mut sums = ImportanceSums::default();
                for (o, lw) in pts.outcomes(&u, &ls)?.iter().zip(log_w) {
                    sums.add(lw, o.failed, o.valid);
                }
                batches.push(sums);
                batch += 1;
                (req.checkpoint)(&MethodState {
                    next: first + count,
                    center: center.clone(),
                    batches: batches.clone(),
                    form: summary.form.clone(),
                    evaluations: pts.evaluations + form_evaluations,
                })?;
            }
            let sums = ImportanceSums::fold(&batches);
            let whole = req.batches == (0..n.div_ceil(BATCH_POINTS as u64));
            summary.importance = Some(ImportanceReport {
                center_from: from.to_string(),
                center,
                estimate: sums.estimate(),
                sums,
                // A shard keeps its batches' sums for the merge to fold.
                batches: if whole { Vec::new() } else { batches },
            });
        }
        Method::Subset(opts) => {
            summary.limit_state = Some(ls_ref());
            let mut g = |u: &[f64]| -> Result<Vec<f64>, GpuError> {
                Ok(pts.outcomes(u, &ls)?.iter().map(|o| o.margin).collect())
            };
            summary.subset = Some(subset(d, key, opts, &mut g)?);
        }
        Method::SobolIndices { bootstrap, outputs } => {
            let outputs = if outputs.is_empty() {
                default_outputs(study, spec)
            } else {
                outputs.clone()
            };
            let plan = SobolPlan::new(d, study.samples(), key, study.design() == Design::Sobol);
            let mut values: Vec<Vec<f64>> =
                vec![Vec::with_capacity(plan.points() as usize); outputs.len()];
            let mut first = 0;
            while first < plan.points() {
                let count = (plan.points() - first).min(BATCH_POINTS as u64);
                let mut u = vec![0.0; count as usize * d];
                for (j, p) in u.chunks_mut(d).enumerate() {
                    plan.point(first + j as u64, p);
                }
                let (recs, words) = pts.records(&u)?;
                for rec in recs.chunks(words) {
                    for (v, name) in values.iter_mut().zip(&outputs) {
                        v.push(pts.value(rec, name).unwrap_or(f64::NAN));
                    }
                }
                first += count;
            }
            summary.sobol_indices = Some(SobolReport {
                design: study.design().name().to_string(),
                rows: study.samples(),
                bootstrap: *bootstrap,
                outputs: outputs
                    .iter()
                    .zip(&values)
                    .map(|(name, v)| (name.clone(), plan.indices(v, *bootstrap)))
                    .collect(),
            });
        }
    }
    summary.evaluations = pts.evaluations + form_evaluations;
    Ok((summary, pts.note))
}

/// The outputs of a Sobol' study that names none: its statistics' outputs and every margin.
fn default_outputs(study: &Study, spec: &RunSpec) -> Vec<String> {
    let inputs: Vec<&str> = study.inputs().iter().map(|i| i.name).collect();
    let mut out: Vec<String> = study
        .statistics()
        .iter()
        .filter(|s| !inputs.contains(&s.as_str()))
        .cloned()
        .collect();
    out.extend(
        spec.limit_states
            .iter()
            .filter(|l| l.margin.is_some())
            .map(|l| format!("g_{}", l.id)),
    );
    out
}
