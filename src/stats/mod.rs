//! Statistics of a run: moments, quantiles and failure proportions.
//!
//! A run's blocks are reduced by one definition on either backend ([`reduce`]: fixed f32
//! trees, exact counts and extremes), the blocks' [`Moments`] are merged in f64 in block-index
//! order, and quantiles are taken on the kept sample column, so reported statistics never
//! depend on the thread count, the scheduling, or the backend (CPU or GPU) that produced or
//! reduced the samples.
//!
//! * [`moments`]: mergeable count / mean / standard deviation / extremes,
//!   with NaN and infinities counted apart;
//! * [`quantile`]: exact type-7 sample quantiles;
//! * [`reduce`]: the block reduction of a column, twin of the device's;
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
pub mod reduce;
pub mod replicates;

pub use moments::Moments;
pub use proportion::{
    Interval, ProportionSummary, SUMMARY_CONFIDENCE, TARGET_REL_HALF_WIDTH, clopper_pearson,
    summarize, upper_bound_one_sided, wilson,
};
pub use quantile::{QuantileStore, REPORT_QUANTILES, quantiles};
