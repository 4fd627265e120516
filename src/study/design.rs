//! `design` and `replicates` of a study: how its samples are placed (`sampling::design`) and
//! how many independent randomizations of the design it runs.

use super::Input;
use super::problems::{Ctx, int_field, type_name};
use crate::sampling::design::{Design, MAX_DESIGN_SAMPLES, MAX_SOBOL_DIMS};
use crate::sampling::dist::Distribution;

/// Most replicates of one run.
pub const MAX_REPLICATES: u32 = 1024;

/// The study's design and replicate count, checked against its sample count, its inputs and
/// whether it has a `[stopping]` rule.
pub(super) fn parse_design(
    cx: &mut Ctx,
    table: &toml::Table,
    samples: u64,
    inputs: &[Input],
    stopping: bool,
) -> (Design, u32) {
    let names = "mc, lhs, sobol";
    let design = match table.get("design") {
        None => Design::Mc,
        Some(toml::Value::String(s)) => Design::parse(s).unwrap_or_else(|| {
            cx.push(
                "design",
                s,
                &format!("unknown design; choose from: {names}"),
            );
            Design::Mc
        }),
        Some(v) => {
            cx.push(
                "design",
                v,
                &format!("must be a string, one of {names}, not {}", type_name(v)),
            );
            Design::Mc
        }
    };
    let replicates = int_field(
        cx,
        table,
        "replicates",
        1,
        i64::from(MAX_REPLICATES),
        Some(1),
    ) as u32;
    if design != Design::Mc && samples > MAX_DESIGN_SAMPLES {
        cx.push(
            "samples",
            samples,
            &format!(
                "design = \"{}\" allows at most {MAX_DESIGN_SAMPLES} (2^31) samples: a designed sample's index is one 32-bit word",
                design.name()
            ),
        );
    }
    let drawn = dims(inputs).iter().flatten().count();
    if design == Design::Sobol && drawn > MAX_SOBOL_DIMS {
        cx.push(
            "design",
            "sobol",
            &format!("has direction numbers for {MAX_SOBOL_DIMS} dispersed inputs; this study disperses {drawn}"),
        );
    }
    if stopping && (design != Design::Mc || replicates > 1) {
        cx.push(
            "stopping",
            "(table)",
            "needs design = \"mc\" and replicates = 1: the stopping test reads the binomial interval of one run of independent samples",
        );
    }
    (design, replicates)
}

/// The design dimension of each input slot: dispersed inputs take dimensions 0, 1, ... in slot
/// order, fixed inputs none.
pub fn dims(inputs: &[Input]) -> Vec<Option<usize>> {
    let mut next = 0;
    inputs
        .iter()
        .map(|i| {
            (!matches!(i.dist, Distribution::Fixed(_))).then(|| {
                next += 1;
                next - 1
            })
        })
        .collect()
}
