//! The run spec of the penetration model.

use super::{LimitState, RunSpec};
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
    let mut limit_states = Vec::new();
    if limits.h > 0.0 {
        limit_states.push(LimitState::simple(
            "depth",
            format!(
                "q_t > h = {} m (penetration deeper than the plate)",
                limits.h
            ),
            flags::DEPTH_EXCEEDS_H,
        ));
    }
    if limits.perforation_factor > 0.0 {
        limit_states.push(LimitState::simple(
            "perforation",
            format!("q_t > {} h (perforation proxy)", limits.perforation_factor),
            flags::PERFORATION,
        ));
    }
    if limits.spall_factor > 0.0 {
        limit_states.push(LimitState::simple(
            "spall",
            format!("q_t > {} h (spall proxy)", limits.spall_factor),
            flags::SPALL,
        ));
    }
    Ok(RunSpec {
        eval: Box::new(super::KernelEval(Box::new(kernel(study)?))),
        columns: SampleColumns {
            floats: study.record_columns(),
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
