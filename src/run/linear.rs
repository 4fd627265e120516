//! The run spec of the linearized model (`dualspin-linear`): the roots of the complex cubic of
//! dualspin.md section 3b per sample (kernel `cubic`), the exact small-coning stability, with
//! the energy-sink results alongside. Cheap enough for very large studies.

use super::{Evaluator, LimitState, Margin, RunSpec};
use crate::engine::Backend;
use crate::error::GpuError;
use crate::kernels::Kernel;
use crate::kernels::cubic::{CubicKernel, flags, rec};
use crate::kernels::energy_sink as es;
use crate::report::samples_csv::FlagColumn;
use crate::study::Study;

struct LinearEval {
    kernel: CubicKernel,
    t_max: f32,
}

impl Evaluator for LinearEval {
    fn record_words(&self) -> usize {
        self.kernel.record_words()
    }
    fn kernels(&self) -> Vec<&dyn Kernel> {
        vec![&self.kernel]
    }
    fn eval(
        &self,
        backend: &mut Backend,
        start: u64,
        count: u64,
        out: &mut [u32],
    ) -> Result<(), GpuError> {
        backend.eval(&self.kernel, start, count, out)?;
        let w = self.kernel.record_words();
        let n = self.kernel.sink.dists.len();
        for r in out.chunks_exact_mut(w) {
            r[w - 1] = self.host_flags(r[n + rec::SINK_FLAGS], r[w - 1], r[n + rec::T_LIN]);
        }
        Ok(())
    }
    fn closed_form(&self) -> Option<&dyn Kernel> {
        Some(&self.kernel)
    }
    fn finish_columns(&self, cols: &mut [u32]) {
        let w = self.kernel.record_words();
        let n = self.kernel.sink.dists.len();
        let rows = cols.len() / w;
        let (head, flags) = cols.split_at_mut((w - 1) * rows);
        let sink = &head[(n + rec::SINK_FLAGS) * rows..][..rows];
        let t_lin = &head[(n + rec::T_LIN) * rows..][..rows];
        for ((f, &s), &t) in flags.iter_mut().zip(sink).zip(t_lin) {
            *f = self.host_flags(s, *f, t);
        }
    }
}

impl LinearEval {
    /// The cubic flag word `fl` with the host's bits, from the energy-sink flag word `sink`
    /// and the bits of `T_lin`.
    #[inline(always)]
    fn host_flags(&self, sink: u32, fl: u32, t_lin: u32) -> u32 {
        let t_lin = f32::from_bits(t_lin);
        let set = |c: bool, b: u32| if c { b } else { 0 };
        fl | set(
            fl & (flags::STABLE | flags::DEGENERATE) == 0,
            flags::LIN_UNSTABLE,
        ) | set(sink & es::flags::FAIL_UNSTABLE != 0, flags::EQ6_UNSTABLE)
            | set(sink & es::flags::NEUTRAL != 0, flags::EQ6_NEUTRAL)
            | set(
                self.t_max > 0.0 && !(t_lin > 0.0 && t_lin < self.t_max),
                flags::FAIL_T_LIN,
            )
    }
}

/// The spec of a dualspin-linear study.
pub fn spec(study: &Study) -> RunSpec {
    let mut base = super::dualspin::spec(study);
    let sink = super::dualspin::kernel(study);
    let kernel = CubicKernel { sink };
    let unit = base.t_unit;
    base.eval = Box::new(LinearEval {
        kernel,
        t_max: study.limit_state().t_max.unwrap_or(0.0) as f32,
    });
    base.columns.flags = vec![
        FlagColumn::bit("lin_stable", flags::STABLE),
        FlagColumn::bit("lin_unstable", flags::LIN_UNSTABLE),
        FlagColumn::bit("eq6_unstable", flags::EQ6_UNSTABLE),
        FlagColumn::bit("disagree_eq6", flags::DISAGREES_EQ6),
        FlagColumn::bit("degenerate", flags::DEGENERATE),
        FlagColumn::bit("fail_t_lin", flags::FAIL_T_LIN),
        FlagColumn {
            name: "invalid",
            shift: es::flags::INVALID_SHIFT,
            mask: 0xFFFF,
        },
        FlagColumn {
            name: "unrealizable",
            shift: es::flags::UNREALIZABLE_SHIFT,
            mask: 0xFF,
        },
    ];
    let lin_unstable = "unstable by the linear cubic (Re s >= 0)";
    base.limit_states = vec![
        LimitState::simple("cubic_unstable", lin_unstable, flags::LIN_UNSTABLE)
            .with_margin(Margin::Below("Re_s", 0.0)),
    ];
    if let Some(t) = study.limit_state().t_max {
        // FAIL_T_LIN is not (0 < T_lin < t_max): T_lin <= 0 or infinite (unstable), NaN
        // (degenerate cubic), or too slow a decay.
        base.limit_states.push(
            LimitState::simple(
                "t_lin_max",
                format!("linear coning does not decay with T_lin < {t} {unit}"),
                flags::FAIL_T_LIN,
            )
            .with_margin(Margin::Rate("T_lin", t))
            .with_parts(&[
                (
                    "cubic_unstable",
                    lin_unstable.to_string(),
                    flags::LIN_UNSTABLE,
                ),
                (
                    "cubic_degenerate",
                    "degenerate cubic (no T_lin)".to_string(),
                    flags::DEGENERATE,
                ),
                (
                    "t_lin_ge_t_max",
                    format!("stable, but T_lin >= {t} {unit}"),
                    0,
                ),
            ]),
        );
    }
    base.limit_states.push(
        LimitState::simple(
            "eq6_unstable",
            "unstable by Eq. 6 (energy sink)",
            flags::EQ6_UNSTABLE,
        )
        .with_margin(Margin::Eq6),
    );
    base.counters = vec![
        ("stable (cubic)", flags::STABLE),
        ("degenerate cubic", flags::DEGENERATE),
        ("neutral (Eq. 6)", flags::EQ6_NEUTRAL),
        ("disagree: Eq. 6 vs cubic", flags::DISAGREES_EQ6),
    ];
    base.headline = vec!["T", "T_lin", "P_lin"];
    base.heavy_tailed
        .extend(super::dualspin::CUBIC_HEAVY_TAILED);
    base
}
