//! Study files (TOML) → a validated [`Study`]. Every problem is collected and reported at once,
//! each as `field.path = value: what is allowed`; a `Study` that exists is valid.
//!
//! The file is walked by hand rather than through serde derive so that unknown keys, wrong
//! types and out-of-range values in different fields all appear in one report, with the path
//! the user wrote.

mod correlation;
mod design;
mod distributions;
pub mod inputs;
mod limit_state;
mod method;
mod nominal;
mod outputs;
mod parse;
mod penetration;
mod problems;
mod resolve;
mod sim_options;
mod stopping;

pub use correlation::Correlation;
pub use design::MAX_REPLICATES;
pub use distributions::parse_distribution_value;
pub use limit_state::LimitState;
pub use method::{Method, MethodSetup};
pub use nominal::check_dualspin_nominal;
pub use outputs::{DEFAULT_PENETRATION_STATISTICS, DEFAULT_SIM_STATISTICS, DEFAULT_STATISTICS};
pub use parse::parse;
pub use penetration::PenetrationSetup;
pub use stopping::Stopping;

use crate::engine::BackendChoice;
use crate::model::dualspin::inputs::Form;
use crate::model::dualspin::sim::SimOptions;
use crate::sampling::design::Design;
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
    correlation: Option<Correlation>,
    design: Design,
    replicates: u32,
    /// The replicate this study draws (Philox stream): 0 as parsed, `r` for [`Study::replicate`].
    stream: u32,
    limit_state: LimitState,
    penetration: Option<PenetrationSetup>,
    sim_options: Option<SimOptions>,
    stopping: Option<Stopping>,
    method: MethodSetup,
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
    /// The correlation of the inputs (`[correlation]`); `None` when they are drawn
    /// independently.
    pub fn correlation(&self) -> Option<&Correlation> {
        self.correlation.as_ref()
    }
    /// How the samples are placed (`design`).
    pub fn design(&self) -> Design {
        self.design
    }
    /// Independent randomizations of the design (`replicates`), each of `samples` samples.
    pub fn replicates(&self) -> u32 {
        self.replicates
    }
    /// Replicate `r` of the study: the same study drawing from Philox stream `r`, with its
    /// design keyed by that stream (an independent scramble or permutation).
    pub fn replicate(&self, r: u32) -> Study {
        Study {
            stream: r,
            ..self.clone()
        }
    }
    /// The Philox stream of the study's draws: its replicate.
    pub fn stream(&self) -> u32 {
        self.stream
    }
    /// The kernels' design table (`sampling::design::table`) of this replicate.
    pub fn design_table(&self) -> Vec<u32> {
        crate::sampling::design::table_of_seed(
            self.design,
            self.samples,
            self.seed,
            self.stream,
            &design::dims(&self.inputs),
        )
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
    pub fn sim_options(&self) -> Option<SimOptions> {
        self.sim_options
    }
    /// When the run may stop before `samples` (`[stopping]`); `samples` is then the ceiling.
    pub fn stopping(&self) -> Option<&Stopping> {
        self.stopping.as_ref()
    }
    /// How the study estimates (`method`, `[method_options]`): Monte Carlo unless another
    /// method is named.
    pub fn method(&self) -> &MethodSetup {
        &self.method
    }
    /// The ids of the limit states the summary reports, in its order.
    pub fn limit_state_ids(&self) -> Vec<&'static str> {
        stopping::limit_state_ids(self.model, &self.limit_state, self.penetration.as_ref())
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

#[cfg(test)]
mod tests;
