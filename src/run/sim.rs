//! The run spec of the simulated dual-spin model (`dualspin-sim`): each sample is a coning and
//! bending trajectory of the exact equations of motion.
//!
//! Per block: the energy-sink kernel draws the inputs and derives the groups (and Eq. 5, 6);
//! the host prepares each trajectory (grid, horizon from the linear cubic, start; f64, the same
//! for every backend); the coning kernel integrates them on the backend; the host reduces the
//! records to T*_fit, T*_37, P* and compares the three classifiers. A record is the
//! energy-sink record followed by the columns and flag bits of
//! `kernels::coning::sim_record`.

use super::{Evaluator, LimitState, Margin, RunSpec};
use crate::engine::Backend;
use crate::engine::trajectory::{GpuRunOptions, run_cpu, run_gpu};
use crate::error::GpuError;
use crate::kernels::coning::sim_record::{self, flags, status_code};
use crate::kernels::coning::{ConingCase, ConingKernel, Groups32, input};
use crate::kernels::energy_sink::{self as es, EnergySinkKernel};
use crate::kernels::{Kernel, TrajectoryKernel};
use crate::model::dualspin::sim::{SimOptions, Status};
use crate::report::samples_csv::FlagColumn;
use crate::study::Study;

/// Samples per block: trajectories are expensive, so blocks are small enough for a steady
/// progress display and a quick interrupt.
pub const SIM_BLOCK: u64 = 1024;

struct SimEval {
    sink: EnergySinkKernel,
    opts: SimOptions,
    t_max: f32,
    /// Slot of Omega (physical) or omega (groups): converts tau to the unit of T.
    omega_slot: usize,
}

impl SimEval {
    fn words(&self) -> usize {
        self.sink.record_words() + sim_record::COLUMNS.len() + 1
    }
}

impl Evaluator for SimEval {
    fn record_words(&self) -> usize {
        self.words()
    }
    fn kernels(&self) -> Vec<&dyn Kernel> {
        vec![&self.sink]
    }
    fn block_samples(&self) -> u64 {
        SIM_BLOCK
    }
    fn trajectories(&self) -> Vec<&dyn TrajectoryKernel> {
        vec![&ConingKernel]
    }
    fn eval(
        &self,
        backend: &mut Backend,
        start: u64,
        count: u64,
        out: &mut [u32],
    ) -> Result<(), GpuError> {
        let ew = self.sink.record_words();
        let n = self.sink.dists.len();
        let mut esr = vec![0u32; count as usize * ew];
        backend.eval(&self.sink, start, count, &mut esr)?;
        let (rows, cases) = trajectory_cases(&esr, ew, n, &self.opts);
        let inputs: Vec<u32> = cases.iter().flat_map(|c| c.input.to_words()).collect();
        let rw = TrajectoryKernel::record_words(&ConingKernel);
        let mut traj = vec![0u32; cases.len() * rw];
        debug_assert_eq!(
            inputs.len(),
            cases.len() * input::WORDS,
            "input words per case"
        );
        integrate(backend, &inputs, &mut traj)?;
        let w = self.words();
        let nan = f32::NAN.to_bits();
        for (o, e) in out.chunks_exact_mut(w).zip(esr.chunks_exact(ew)) {
            o[..ew].copy_from_slice(e);
            o[ew..w - 1].fill(nan);
            o[w - 1] = e[ew - 1]
                | if e[ew - 1] & es::flags::NO_BENDING_INERTIA != 0 {
                    flags::UNDETERMINED
                } else {
                    0
                };
        }
        for ((case, tr), &j) in cases.iter().zip(traj.chunks_exact(rw)).zip(&rows) {
            let o = &mut out[j * w..(j + 1) * w];
            let omega = f64::from(f32::from_bits(o[self.omega_slot]));
            let r = crate::kernels::coning::result_of(case, tr);
            let t = f64::from(f32::from_bits(
                o[n + es::OUTPUT_NAMES
                    .iter()
                    .position(|c| *c == "T_tau")
                    .unwrap_or(10)],
            ));
            let vals = [
                r.t_lin / omega,
                r.p_lin / omega,
                r.t_fit / omega,
                r.t_37 / omega,
                r.p_star / omega,
                t / r.t_fit,
                crate::kernels::coning::work_rhs(tr) as f64,
                f64::from(status_code(r.status)),
            ];
            for (k, v) in vals.iter().enumerate() {
                o[ew + k] = crate::exact::canonical(*v as f32).to_bits();
            }
            let eq6_stable = o[ew - 1] & es::flags::STABLE != 0;
            let lin_stable = r.t_lin > 0.0;
            let determined = matches!(r.status, Status::Ok | Status::Capped);
            let grows = r.status == Status::Diverged || (determined && r.t_fit < 0.0);
            let sim_stable = determined && r.t_fit > 0.0;
            let t_fit_unit = (r.t_fit / omega) as f32;
            let mut fl = o[w - 1];
            let set = |c: bool, b: u32| if c { b } else { 0 };
            fl |= set(grows, flags::SIM_GROWS)
                | set(!lin_stable, flags::LIN_UNSTABLE)
                | set(eq6_stable != lin_stable, flags::EQ6_VS_LIN)
                | set(determined && eq6_stable != sim_stable, flags::EQ6_VS_SIM)
                | set(determined && lin_stable != sim_stable, flags::LIN_VS_SIM)
                | set(
                    self.t_max > 0.0 && !(t_fit_unit > 0.0 && t_fit_unit < self.t_max),
                    flags::FAIL_T_STAR,
                )
                | set(r.status == Status::Undetermined, flags::UNDETERMINED)
                | set(r.status == Status::Capped, flags::CAPPED);
            o[w - 1] = fl;
        }
        Ok(())
    }
}

/// The trajectories of energy-sink records (`ew` words each, after `n` inputs): each sample
/// that has one, by index, and its case. Samples with invalid inputs, or without bending
/// inertia (the equations of motion mean nothing), have none and keep NaN results.
pub fn trajectory_cases(
    sink_records: &[u32],
    ew: usize,
    n: usize,
    opts: &SimOptions,
) -> (Vec<usize>, Vec<ConingCase>) {
    sink_records
        .chunks_exact(ew)
        .enumerate()
        .filter(|(_, rec)| {
            (rec[ew - 1] >> es::flags::INVALID_SHIFT) & 0xFFFF == 0
                && rec[ew - 1] & es::flags::NO_BENDING_INERTIA == 0
        })
        .map(|(j, rec)| {
            let f = |k: usize| f32::from_bits(rec[n + k]);
            let g = Groups32 {
                alpha: f(0),
                beta1: f(1),
                beta2: f(2),
                rho: f(3),
                sigma: f(4),
                eta: f(5),
                gamma: f(6),
                r: f(7),
            };
            (j, ConingCase::new(g, opts))
        })
        .unzip()
}

/// Integrate the trajectories of `inputs` (their cases' words) into `records` on `backend`.
pub fn integrate(
    backend: &mut Backend,
    inputs: &[u32],
    records: &mut [u32],
) -> Result<(), GpuError> {
    match backend {
        Backend::Cpu(c) => c.install(|| run_cpu(&ConingKernel, inputs, records, u32::MAX)),
        Backend::Gpu(ctx) => {
            run_gpu(
                ctx,
                &ConingKernel,
                inputs,
                records,
                GpuRunOptions::default(),
            )?;
        }
    }
    Ok(())
}

/// The spec of a dualspin-sim study.
pub fn spec(study: &Study) -> RunSpec {
    let mut base = super::dualspin::spec(study);
    let sink = super::dualspin::kernel(study);
    let omega = if study.form().is_physical() {
        "Omega"
    } else {
        "omega"
    };
    let omega_slot = study
        .inputs()
        .iter()
        .position(|x| x.name == omega)
        .expect("every dual-spin form has a spin rate");
    let unit = base.t_unit;
    let eval = SimEval {
        sink,
        opts: study.sim_options().unwrap_or_default(),
        t_max: study.limit_state().t_max.unwrap_or(0.0) as f32,
        omega_slot,
    };
    base.columns.integers = vec!["rhs", "status"];
    base.eval = Box::new(eval);
    base.columns.flags.retain(|f| f.name != "fail_t_max");
    base.columns.flags.splice(
        3..3,
        [
            FlagColumn::bit("sim_grows", flags::SIM_GROWS),
            FlagColumn::bit("lin_unstable", flags::LIN_UNSTABLE),
            FlagColumn::bit("fail_t_star", flags::FAIL_T_STAR),
        ],
    );
    let grows = "coning grows (simulated T* < 0 or diverged)";
    base.limit_states = vec![
        LimitState::simple("sim_grows", grows, flags::SIM_GROWS)
            .with_margin(Margin::Rate("T_fit", f64::INFINITY)),
    ];
    if let Some(t) = study.limit_state().t_max {
        // FAIL_T_STAR is not (0 < T*_fit < t_max): the coning grows, T* could not be measured
        // (NaN), or the decay is too slow.
        base.limit_states.push(
            LimitState::simple(
                "t_star_max",
                format!("simulated coning does not decay with T* < {t} {unit}"),
                flags::FAIL_T_STAR,
            )
            .with_margin(Margin::Rate("T_fit", t))
            .with_parts(&[
                ("sim_grows", grows.to_string(), flags::SIM_GROWS),
                (
                    "undetermined",
                    "T* not measurable (undetermined run)".to_string(),
                    flags::UNDETERMINED,
                ),
                (
                    "t_star_ge_t_max",
                    format!("decays, but T* >= {t} {unit}"),
                    0,
                ),
            ]),
        );
    }
    base.limit_states.push(
        LimitState::simple(
            "eq6_unstable",
            "unstable by Eq. 6 (energy sink)",
            es::flags::FAIL_UNSTABLE,
        )
        .with_margin(Margin::Eq6),
    );
    base.limit_states.push(
        LimitState::simple(
            "cubic_unstable",
            "unstable by the linear cubic",
            flags::LIN_UNSTABLE,
        )
        .with_margin(Margin::Below("Re_s", 0.0)),
    );
    base.counters = vec![
        ("stable (Eq. 6)", es::flags::STABLE),
        ("neutral (Eq. 6)", es::flags::NEUTRAL),
        ("capped", flags::CAPPED),
        ("undetermined", flags::UNDETERMINED),
        ("disagree: Eq. 6 vs cubic", flags::EQ6_VS_LIN),
        ("disagree: Eq. 6 vs simulation", flags::EQ6_VS_SIM),
        ("disagree: cubic vs simulation", flags::LIN_VS_SIM),
    ];
    base.headline = vec!["T", "T_fit", "T_lin", "T_over_Tfit"];
    base.heavy_tailed
        .extend(super::dualspin::CUBIC_HEAVY_TAILED);
    let measured_t =
        "the measured T*: ~ 1 / (decay rate), which crosses 0 at the stability boundary";
    base.heavy_tailed.extend([
        ("T_fit", measured_t),
        ("T_37", measured_t),
        ("P_star", "the measured period: ~ 1/|lambda|, like P"),
        (
            "T_over_Tfit",
            "T has a pole at lambda = 0 that the measured T*_fit need not share",
        ),
    ]);
    base
}
