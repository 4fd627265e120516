//! Statistics of a run: moments, quantiles and failure proportions.
//!
//! All reductions are done on the host in `f64`. Per-block partial results
//! ([`Moments`]) are merged in block-index order, and quantiles are taken
//! on the full, sorted sample column, so reported statistics never depend
//! on the thread count, the scheduling, or the backend (CPU or GPU) that
//! produced the samples.
//!
//! * [`moments`]: mergeable count / mean / standard deviation / extremes,
//!   with NaN and infinities counted apart;
//! * [`quantile`]: exact type-7 sample quantiles;
//! * [`rank`]: rank correlation (Spearman, PRCC) with Fisher-z intervals;
//! * [`replicates`]: the Student t interval over the replicates of a
//!   randomized design;
//! * [`proportion`]: Wilson and Clopper-Pearson intervals and the exact
//!   one-sided upper bound on a failure probability (their special
//!   functions are in [`crate::sampling::special`]).

pub mod moments;
pub mod proportion;
pub mod quantile;
pub mod rank;
pub mod replicates;

pub use moments::Moments;
pub use proportion::{
    Interval, ProportionSummary, SUMMARY_CONFIDENCE, TARGET_REL_HALF_WIDTH, clopper_pearson,
    summarize, upper_bound_one_sided, wilson,
};
pub use quantile::{QuantileStore, REPORT_QUANTILES, quantiles};
