//! Error types of the library. Bad input (exit code 2) is kept apart from failures while
//! running (exit code 1), and every message names the field, the value and what is allowed.

use std::fmt;

/// One problem with an input: `field: value: what is allowed`.
#[derive(Debug, Clone, PartialEq)]
pub struct InputProblem {
    /// Dotted path of the field (`inputs.A1.sd`, `samples`, `cases.csv line 3 column B1`).
    pub field: String,
    /// The offending value as written.
    pub value: String,
    /// What is allowed.
    pub allowed: String,
}

impl fmt::Display for InputProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // A problem without a single offending value (a syntax error) reads "field: rule".
        if self.value.is_empty() {
            write!(f, "{}: {}", self.field, self.allowed)
        } else {
            write!(f, "{} = {}: {}", self.field, self.value, self.allowed)
        }
    }
}

impl InputProblem {
    /// A problem with `field`.
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// All problems found in one input, reported together.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct InputError {
    /// What was being read (a file name or "command line").
    pub source_name: String,
    /// Every problem found.
    pub problems: Vec<InputProblem>,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.problems.len();
        write!(
            f,
            "invalid {} ({} problem{}):",
            self.source_name,
            n,
            if n == 1 { "" } else { "s" }
        )?;
        for p in &self.problems {
            write!(f, "\n  {p}")?;
        }
        Ok(())
    }
}

/// What a number fed to the f32 kernels may be: outside it, it would become infinite or
/// subnormal.
pub const F32_RANGE_RULE: &str = "must be 0 or within the f32 normal range of the kernels, \
     1.1754944e-38 <= |x| <= 3.4028235e38 (check the units)";

/// Whether `x` is zero or stays a normal number as an f32: subnormal values lose their
/// precision and underflow in the groups, infinite ones are no input.
pub fn within_f32(x: f64) -> bool {
    x == 0.0 || (x.abs() >= f64::from(f32::MIN_POSITIVE) && x.abs() <= f64::from(f32::MAX))
}

impl InputError {
    /// An error with one problem.
    pub fn one(source_name: impl Into<String>, p: InputProblem) -> Self {
        Self {
            source_name: source_name.into(),
            problems: vec![p],
        }
    }
}

/// GPU availability and execution failures.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter allowed by the policy.
    #[error("no GPU adapter ({policy}); adapters seen: {seen}")]
    NoAdapter { seen: String, policy: &'static str },
    /// No adapter is the one `--adapter` names.
    #[error("no GPU adapter matches --adapter {pick} (index or part of a name); adapters: {seen}")]
    AdapterNotFound { pick: String, seen: String },
    /// Device creation or a device operation failed.
    #[error("GPU device error: {0}")]
    Device(String),
    /// A shader did not compile or validate.
    #[error("shader '{kernel}' failed to build: {message}")]
    Shader {
        kernel: &'static str,
        message: String,
    },
    /// The self-test found a record that differs from the CPU twin.
    #[error(
        "self-test failed on '{adapter}': kernel '{kernel}' sample {sample} word {word}: gpu {gpu:#010x} != cpu {cpu:#010x}"
    )]
    SelfTest {
        adapter: String,
        kernel: &'static str,
        sample: u64,
        word: usize,
        gpu: u32,
        cpu: u32,
    },
}
