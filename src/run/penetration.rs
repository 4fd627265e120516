//! The run spec of the penetration model.

use super::{LimitState, Margin, RunSpec};
use crate::error::{InputError, InputProblem};
use crate::kernels::common::KernelParams;
use crate::kernels::penetration::layout::{INVALID_RULES, flags};
use crate::kernels::penetration::setup::PenetrationKernel;
use crate::report::samples_csv::{FlagColumn, SampleColumns};
use crate::sampling::philox::key_of_seed;
use crate::study::Study;

/// The penetration kernel of a study.
pub fn kernel(study: &Study) -> Result<PenetrationKernel, InputError> {
    let setup = study.penetration().ok_or_else(|| {
        InputError::one(
            "study",
            InputProblem::new("model", "penetration", "needs [options] and [limit_state]"),
        )
    })?;
    let dists = study
        .inputs()
        .iter()
        .enumerate()
        .map(|(i, x)| x.dist.descriptor(i as u32))
        .collect();
    PenetrationKernel::new(
        KernelParams::new(key_of_seed(study.seed()), study.stream())
            .with_design(study.design_table()),
        dists,
        &setup.options,
        &setup.limits,
    )
    .map(|k| match study.correlation() {
        Some(c) => k.with_copula(c.copula()),
        None => k,
    })
    .map_err(|e| {
        InputError::one(
            "study",
            InputProblem::new("penetration setup", "", e.to_string()),
        )
    })
}

/// The spec of a penetration study.
pub fn spec(study: &Study) -> Result<RunSpec, InputError> {
    let limits = study.penetration().map(|p| p.limits).unwrap_or_default();
    let l = &limits;
    // (on, id, what fails, flag, the depth q_t must exceed)
    let all = [
        (
            l.h > 0.0,
            "depth",
            format!("q_t > h = {} m (penetration deeper than the plate)", l.h),
            flags::DEPTH_EXCEEDS_H,
            l.h,
        ),
        (
            l.perforation_factor > 0.0,
            "perforation",
            format!("q_t > {} h (perforation proxy)", l.perforation_factor),
            flags::PERFORATION,
            l.perforation_factor * l.h,
        ),
        (
            l.spall_factor > 0.0,
            "spall",
            format!("q_t > {} h (spall proxy)", l.spall_factor),
            flags::SPALL,
            l.spall_factor * l.h,
        ),
    ];
    let limit_states = all
        .into_iter()
        .filter(|c| c.0)
        .map(|(_, id, prose, bit, depth)| {
            LimitState::simple(id, prose, bit).with_margin(Margin::Below("q_t", depth))
        })
        .collect();
    Ok(RunSpec {
        eval: Box::new(super::KernelEval(Box::new(kernel(study)?))),
        columns: SampleColumns {
            floats: study.record_columns(),
            margins: Vec::new(),
            integers: vec!["shallow_stop"],
            flags: vec![
                FlagColumn::bit("fail_depth", flags::DEPTH_EXCEEDS_H),
                FlagColumn::bit("fail_perforation", flags::PERFORATION),
                FlagColumn::bit("fail_spall", flags::SPALL),
                FlagColumn::bit("shallow_stop_flag", flags::SHALLOW_STOP),
                FlagColumn {
                    name: "invalid",
                    shift: flags::INVALID_SHIFT,
                    mask: 0xFFFF,
                },
            ],
        },
        limit_states,
        counters: vec![("shallow_stop", flags::SHALLOW_STOP)],
        invalid_shift: flags::INVALID_SHIFT,
        invalid_rules: INVALID_RULES.to_vec(),
        flagged_shift: 0,
        flagged_rules: Vec::new(),
        t_unit: "",
        headline: vec!["q_t", "q_t_over_D", "v0"],
        // Every output is a bounded function of positive inputs.
        heavy_tailed: Vec::new(),
    })
}
