//! The run spec of the dual-spin energy-sink model.

use super::{LimitState, Margin, RunSpec};
use crate::kernels::common::KernelParams;
use crate::kernels::energy_sink::{
    EnergySinkConsts, EnergySinkKernel, INVALID_RULES, UNREALIZABLE_RULES, flags,
};
use crate::report::samples_csv::{FlagColumn, SampleColumns};
use crate::sampling::philox::key_of_seed;
use crate::study::Study;

/// The energy-sink kernel of a study (the linear and simulated models draw through it too).
pub fn kernel(study: &Study) -> EnergySinkKernel {
    let dists = study
        .inputs()
        .iter()
        .enumerate()
        .map(|(i, x)| x.dist.descriptor(i as u32))
        .collect();
    let k = EnergySinkKernel::new(
        KernelParams::new(key_of_seed(study.seed()), study.stream())
            .with_design(study.design_table()),
        EnergySinkConsts {
            form: study.form().code(),
            t0: study.limit_state().t0.unwrap_or(0.0) as f32,
            t_max: study.limit_state().t_max.unwrap_or(0.0) as f32,
            allow_r: u32::from(study.limit_state().allow_r_outside_unit),
        },
        dists,
    );
    match study.correlation() {
        Some(c) => k.with_copula(c.copula()),
        None => k,
    }
}

const EQ5_POLE: &str =
    "Eq. 5 divides by Lambda^2 eta (alpha rho + beta1) lambda, which crosses 0: |T| ~ 1/|lambda|";

/// Heavy-tailed outputs of the energy-sink model (see [`RunSpec::heavy_tailed`]).
const HEAVY_TAILED: [(&str, &str); 4] = [
    ("T_tau", EQ5_POLE),
    ("T", EQ5_POLE),
    (
        "T_abs_min",
        "Eq. 8 divides by Lambda^2 |alpha rho + beta1|, 0 where Lambda = 0",
    ),
    ("P", "Eq. 27 is 2 pi / |lambda|, and lambda crosses 0"),
];

/// Heavy-tailed outputs of the linear cubic, in the linear and simulated studies.
pub(super) const CUBIC_HEAVY_TAILED: [(&str, &str); 2] = [
    (
        "T_lin",
        "-1 / Re s, and Re s crosses 0 at the stability boundary",
    ),
    ("P_lin", "2 pi / |Im s|, and Im s may approach 0"),
];

/// The spec of a dual-spin study.
pub fn spec(study: &Study) -> RunSpec {
    // Groups give T = T_tau / omega: seconds once omega (rad/s) is anything but its default 1.
    let omega_set = study
        .inputs()
        .iter()
        .any(|x| x.name == "omega" && x.dist != crate::sampling::dist::Distribution::Fixed(1.0));
    let unit = if study.form().is_physical() || omega_set {
        "s"
    } else {
        "1/Omega"
    };
    // FAIL_UNSTABLE includes the neutral samples (Eq. 6 exactly 0, counted apart).
    let eq6 = "unstable (Eq. 6 not satisfied)";
    let mut limit_states = vec![
        LimitState::simple("eq6_unstable", eq6, flags::FAIL_UNSTABLE).with_margin(Margin::Eq6),
    ];
    if let Some(t) = study.limit_state().t_max {
        // FAIL_T_MAX is not (0 < T < t_max): Eq. 6 fails (T <= 0 or infinite), or the coning
        // decays too slowly.
        limit_states.push(
            LimitState::simple(
                "t_max",
                format!("coning does not decay with T < {t} {unit}"),
                flags::FAIL_T_MAX,
            )
            .with_margin(Margin::Rate("T", t))
            .with_parts(&[
                ("eq6_unstable", eq6.to_string(), flags::FAIL_UNSTABLE),
                ("t_ge_t_max", format!("stable, but T >= {t} {unit}"), 0),
            ]),
        );
    }
    RunSpec {
        eval: Box::new(super::KernelEval(Box::new(kernel(study)))),
        columns: SampleColumns {
            floats: study.record_columns(),
            margins: Vec::new(),
            integers: Vec::new(),
            flags: vec![
                FlagColumn::bit("stable", flags::STABLE),
                FlagColumn::bit("neutral", flags::NEUTRAL),
                FlagColumn::bit("fail_unstable", flags::FAIL_UNSTABLE),
                FlagColumn::bit("fail_t_max", flags::FAIL_T_MAX),
                FlagColumn {
                    name: "invalid",
                    shift: flags::INVALID_SHIFT,
                    mask: 0xFFFF,
                },
                FlagColumn {
                    name: "unrealizable",
                    shift: flags::UNREALIZABLE_SHIFT,
                    mask: 0xFF,
                },
            ],
        },
        limit_states,
        counters: vec![("stable", flags::STABLE), ("neutral", flags::NEUTRAL)],
        invalid_shift: flags::INVALID_SHIFT,
        invalid_rules: INVALID_RULES.to_vec(),
        flagged_shift: flags::UNREALIZABLE_SHIFT,
        flagged_rules: UNREALIZABLE_RULES.to_vec(),
        t_unit: unit,
        headline: {
            let mut h = vec!["lambda", "T", "decay_rate", "T_abs_min", "P"];
            if study.limit_state().t0.is_some() {
                h.push("sigma_min");
                if study.form().is_physical() {
                    h.push("k_min");
                }
            }
            h
        },
        heavy_tailed: HEAVY_TAILED.to_vec(),
    }
}
