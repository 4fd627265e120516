//! A study's penetration kernel: the constants of its uniform ([`PenetrationConsts`], from the
//! model options and the [`LimitState`]), the input distributions of its storage binding, and
//! the [`Kernel`](crate::kernels::Kernel) that the engine's backends run (on the CPU, the twin).

use super::layout::{
    FORCE_COSINE, FORCE_PROJECTED, INPUT_NAMES, LOCK_GIVEN, LOCK_IMPEDANCE, LOCK_INCOMPRESSIBLE,
    LOCK_RIGID, LOCK_SPHERE, MAX_INPUTS, N_BASE_INPUTS, N_OUTPUTS, OUTPUT_NAMES, module_source,
};
use super::{eval, eval_lanes};
use crate::kernels::common::KernelParams;
use crate::model::penetration::{AddedMass, ForceModel, LockingMode, Options};
use crate::sampling::copula::Copula;
use crate::sampling::dist::Descriptor;
use std::fmt;

/// Limit-state thresholds of a study (SI, m); 0 switches a limit state off.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LimitState {
    /// Plate thickness `h` (m): flag bit 0 is `q_t > h`.
    pub h: f64,
    /// Perforation proxy factor `f` (-): flag bit 1 is `q_t > f h` (e.g. 1/1.8).
    pub perforation_factor: f64,
    /// Spall proxy factor `f` (-): flag bit 2 is `q_t > f h` (e.g. 1/3).
    pub spall_factor: f64,
}

/// Study constants of this kernel beyond the common ones (f32 bits in the uniform).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PenetrationConsts {
    /// One of the `LOCK_*` codes.
    pub locking: u32,
    /// Locking strain of `LOCK_GIVEN` (-), in [0, 1); 0 otherwise.
    pub eps_given: f32,
    /// One of the `FORCE_*` codes.
    pub force: u32,
    /// 1 keeps the added mass (the B1 term), 0 drops it.
    pub added_mass: u32,
    /// Threshold of flag bit 0 (m); 0 = off.
    pub h: f32,
    /// Threshold of flag bit 1, `perforation_factor * h` rounded once from f64 (m); 0 = off.
    pub h_perforation: f32,
    /// Threshold of flag bit 2, `spall_factor * h` rounded once from f64 (m); 0 = off.
    pub h_spall: f32,
}

/// A kernel set-up the kernel cannot run with; each message names the field and the value.
#[derive(Debug, Clone, PartialEq)]
pub enum SetupError {
    /// Not 11 (or 12, with `G`) input distributions.
    InputCount {
        /// Number of descriptors given.
        got: usize,
    },
    /// `LockingMode::Given(eps_l)` outside [0, 1).
    GivenLockingStrain {
        /// The value.
        value: f64,
    },
    /// A limit-state field that is not a finite number >= 0.
    LimitState {
        /// `limit_state.h`, `limit_state.perforation_factor` or `limit_state.spall_factor`.
        field: &'static str,
        /// The value.
        value: f64,
    },
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::InputCount { got } => write!(
                f,
                "inputs: {got} distributions: the penetration kernel takes 11 \
                 (D, rho_p, rho, Y, E, Et, C0, S, C0p, Sp, V) or 12 (with G)"
            ),
            Self::GivenLockingStrain { value } => {
                write!(
                    f,
                    "options.eps_l: {value}: must be a finite number in [0, 1)"
                )
            }
            Self::LimitState { field, value } => {
                write!(
                    f,
                    "{field}: {value}: must be a finite number >= 0 (0 = off)"
                )
            }
        }
    }
}

impl std::error::Error for SetupError {}

impl PenetrationConsts {
    /// The kernel constants of the model options and limit state.
    ///
    /// # Errors
    /// [`SetupError`] for a given locking strain outside [0, 1) or a limit-state field that is
    /// negative or not finite.
    pub fn new(options: &Options, limits: &LimitState) -> Result<Self, SetupError> {
        let (locking, eps_given) = match options.locking {
            LockingMode::Impedance => (LOCK_IMPEDANCE, 0.0),
            LockingMode::Rigid => (LOCK_RIGID, 0.0),
            LockingMode::Sphere => (LOCK_SPHERE, 0.0),
            LockingMode::Incompressible => (LOCK_INCOMPRESSIBLE, 0.0),
            LockingMode::Given(e) => {
                // The f32 value must be < 1 too.
                if !((0.0..1.0).contains(&e) && (e as f32) < 1.0) {
                    return Err(SetupError::GivenLockingStrain { value: e });
                }
                (LOCK_GIVEN, e as f32)
            }
        };
        for (field, value) in [
            ("limit_state.h", limits.h),
            ("limit_state.perforation_factor", limits.perforation_factor),
            ("limit_state.spall_factor", limits.spall_factor),
        ] {
            if !(value.is_finite() && value >= 0.0 && (value as f32).is_finite()) {
                return Err(SetupError::LimitState { field, value });
            }
        }
        let (h_perf, h_spall) = (
            limits.perforation_factor * limits.h,
            limits.spall_factor * limits.h,
        );
        if !(h_perf as f32).is_finite() || !(h_spall as f32).is_finite() {
            return Err(SetupError::LimitState {
                field: "limit_state.h",
                value: limits.h,
            });
        }
        Ok(Self {
            locking,
            eps_given,
            force: match options.force {
                ForceModel::Projected => FORCE_PROJECTED,
                ForceModel::Cosine => FORCE_COSINE,
            },
            added_mass: u32::from(options.added_mass == AddedMass::Included),
            h: limits.h as f32,
            h_perforation: h_perf as f32,
            h_spall: h_spall as f32,
        })
    }
}

/// The penetration kernel of one study: constants and input distributions.
#[derive(Debug, Clone)]
pub struct PenetrationKernel {
    /// Philox key and stream.
    pub kp: KernelParams,
    /// Model options and thresholds.
    pub pc: PenetrationConsts,
    /// One descriptor per input slot, in slot order (11, or 12 with `G`).
    pub dists: Vec<Descriptor>,
    /// The copula's records (`sampling::copula::Copula::records`); empty without one.
    pub copula: Vec<Descriptor>,
    /// Given cases (row-major, `dists.len()` values a row) for batch evaluation.
    pub given: Vec<f32>,
    bytes: Vec<u8>,
}

impl PenetrationKernel {
    /// A kernel over `dists` (slot order `D, rho_p, rho, Y, E, Et, C0, S, C0p, Sp, V[, G]`).
    ///
    /// # Errors
    /// [`SetupError`] for a wrong number of distributions, a given locking strain outside
    /// [0, 1) or a bad limit-state field.
    pub fn new(
        kp: KernelParams,
        dists: Vec<Descriptor>,
        options: &Options,
        limits: &LimitState,
    ) -> Result<Self, SetupError> {
        if dists.len() != N_BASE_INPUTS && dists.len() != MAX_INPUTS {
            return Err(SetupError::InputCount { got: dists.len() });
        }
        let pc = PenetrationConsts::new(options, limits)?;
        let bytes = bytemuck::cast_slice(&dists).to_vec();
        Ok(Self {
            kp,
            pc,
            dists,
            copula: Vec::new(),
            given: Vec::new(),
            bytes,
        })
    }

    /// The kernel with every input of row `i` of `given` (`dists.len()` values a row) used as
    /// is, in place of the draws (batch evaluation at chosen points).
    pub fn with_given(mut self, given: Vec<f32>) -> Self {
        for (slot, d) in self.dists.iter_mut().enumerate() {
            *d = Descriptor {
                kind: crate::sampling::dist::KIND_GIVEN,
                slot: slot as u32,
                row: 0,
                pad: 0,
                p: [0.0; 8],
            };
        }
        self.copula.clear();
        self.bytes = bytemuck::cast_slice(&self.dists).to_vec();
        self.given = given;
        self
    }

    /// The kernel with its inputs correlated by `copula`: the storage binding carries the
    /// copula's records after the input descriptors.
    pub fn with_copula(mut self, copula: &Copula) -> Self {
        copula.mark(&mut self.dists);
        self.copula = copula.records();
        self.bytes = bytemuck::cast_slice(&[&self.dists[..], &self.copula[..]].concat()).to_vec();
        self
    }

    /// Names of the record's words: inputs, outputs, `flags`.
    pub fn column_names(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = INPUT_NAMES[..self.dists.len()].to_vec();
        v.extend_from_slice(&OUTPUT_NAMES);
        v.push("flags");
        v
    }
}

impl crate::kernels::Kernel for PenetrationKernel {
    fn name(&self) -> &'static str {
        "penetration"
    }
    fn shader_source(&self) -> String {
        module_source()
    }
    fn record_words(&self) -> usize {
        self.dists.len() + N_OUTPUTS
    }
    fn uniform(&self, base: u64, count: u32) -> [u32; 16] {
        [
            self.kp.key[0],
            self.kp.key[1],
            0,
            self.dists.len() as u32,
            base as u32,
            (base >> 32) as u32,
            count,
            self.record_words() as u32,
            self.kp.stream,
            self.pc.locking,
            self.pc.force,
            self.pc.added_mass,
            self.pc.eps_given.to_bits(),
            self.pc.h.to_bits(),
            self.pc.h_perforation.to_bits(),
            self.pc.h_spall.to_bits(),
        ]
    }
    fn storage(&self) -> &[u8] {
        &self.bytes
    }
    fn design(&self) -> &[u32] {
        &self.kp.design
    }
    fn given(&self) -> &[f32] {
        &self.given
    }
    fn samples(&self) -> u64 {
        if self.given.is_empty() {
            u64::MAX
        } else {
            (self.given.len() / self.dists.len()) as u64
        }
    }
    fn eval_cpu(&self, index: u64, out: &mut [u32]) {
        crate::lanes::LaneBlock::one(self, index, out);
    }
    fn eval_cpu_columns(&self, first: u64, cols: &mut [u32]) {
        crate::lanes::with_simd(self, first, cols);
    }
}

impl crate::lanes::LaneBlock for PenetrationKernel {
    #[inline(always)]
    fn words(&self) -> usize {
        self.dists.len().min(MAX_INPUTS) + N_OUTPUTS
    }
    #[inline(always)]
    fn one(&self, index: u64, rec: &mut [u32]) {
        eval(
            &self.kp,
            &self.pc,
            &self.dists,
            &self.copula,
            &self.given,
            index,
            rec,
        );
    }
    #[inline(always)]
    fn lanes<const L: usize>(&self, base: u64, cols: crate::lanes::LaneColumns<'_, L>) {
        eval_lanes(
            &self.kp,
            &self.pc,
            &self.dists,
            &self.copula,
            &self.given,
            base,
            cols,
        );
    }
}
