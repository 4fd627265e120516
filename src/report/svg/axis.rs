//! Axes: a validated range and scale, and the nice ticks of linear and log scales.

use std::fmt;

/// Upper limit on the number of labelled ticks per axis.
const MAX_TICKS: i64 = 10;

/// A bad axis range.
#[derive(Clone, Debug, PartialEq)]
pub enum PlotError {
    /// A linear axis needs finite `lo < hi` (with a finite span).
    Range { label: String, lo: f64, hi: f64 },
    /// A log axis needs finite `0 < lo < hi`.
    LogRange { label: String, lo: f64, hi: f64 },
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlotError::Range { label, lo, hi } => write!(
                f,
                "axis '{label}': range [{lo}, {hi}] is invalid: need finite lo < hi"
            ),
            PlotError::LogRange { label, lo, hi } => write!(
                f,
                "log axis '{label}': range [{lo}, {hi}] is invalid: need finite 0 < lo < hi"
            ),
        }
    }
}

impl std::error::Error for PlotError {}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scale {
    Linear,
    Log10,
}

/// One plot axis: label, range and scale.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub(super) label: String,
    pub(super) lo: f64,
    hi: f64,
    scale: Scale,
    /// Category names at 0, 1, ... in place of numeric ticks (a bar chart's axis).
    labels: Vec<String>,
}

impl Axis {
    /// A linear axis over `[lo, hi]`.
    ///
    /// # Errors
    /// [`PlotError::Range`] unless `lo < hi`, both finite and `hi - lo` finite.
    pub fn linear(label: &str, lo: f64, hi: f64) -> Result<Self, PlotError> {
        if !(lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite()) {
            return Err(PlotError::Range {
                label: label.to_owned(),
                lo,
                hi,
            });
        }
        Ok(Axis {
            label: label.to_owned(),
            lo,
            hi,
            scale: Scale::Linear,
            labels: Vec::new(),
        })
    }

    /// An axis of categories, `names[i]` at `i`, each with room of 1.
    ///
    /// # Errors
    /// [`PlotError::Range`] without a name.
    pub fn categories(label: &str, names: &[String]) -> Result<Self, PlotError> {
        let mut axis = Self::linear(label, -0.5, names.len() as f64 - 0.5)?;
        axis.labels = names.to_vec();
        Ok(axis)
    }

    /// A base-10 logarithmic axis over `[lo, hi]`.
    ///
    /// # Errors
    /// [`PlotError::LogRange`] unless `0 < lo < hi`, both finite.
    pub fn log10(label: &str, lo: f64, hi: f64) -> Result<Self, PlotError> {
        if !(lo > 0.0 && hi.is_finite() && lo < hi) {
            return Err(PlotError::LogRange {
                label: label.to_owned(),
                lo,
                hi,
            });
        }
        Ok(Axis {
            label: label.to_owned(),
            lo,
            hi,
            scale: Scale::Log10,
            labels: Vec::new(),
        })
    }

    /// Position of `v` along the axis, 0 at `lo` and 1 at `hi`; not finite where `v` cannot be
    /// shown (NaN, or `v <= 0` on a log axis).
    pub(super) fn frac(&self, v: f64) -> f64 {
        match self.scale {
            Scale::Linear => (v - self.lo) / (self.hi - self.lo),
            Scale::Log10 => (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10()),
        }
    }

    pub(super) fn ticks(&self) -> Vec<(f64, String)> {
        if !self.labels.is_empty() {
            return (0..self.labels.len())
                .map(|i| (i as f64, self.labels[i].clone()))
                .collect();
        }
        match self.scale {
            Scale::Linear => linear_ticks(self.lo, self.hi),
            Scale::Log10 => log_ticks(self.lo, self.hi),
        }
    }
}

/// Ticks at multiples of the smallest step `m * 10^e` (m in 1, 2, 2.5, 5) that gives at most
/// [`MAX_TICKS`] ticks. Each tick is `k * step` from an integer k, never a running sum, and its
/// label has exactly the decimals of the step.
fn linear_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let span = hi - lo;
    let e0 = (span / MAX_TICKS as f64).log10().floor() as i32;
    let big = lo.abs().max(hi.abs()) >= 1e6;
    for e in (e0 - 1)..=(e0 + 2) {
        for (m, m_decimals) in [(1.0, 0), (2.0, 0), (2.5, 1), (5.0, 0)] {
            let step = m * 10f64.powi(e);
            let k0 = (lo / step - 1e-9).ceil() as i64;
            let k1 = (hi / step + 1e-9).floor() as i64;
            if k1.saturating_sub(k0) >= MAX_TICKS {
                continue;
            }
            let decimals = (m_decimals - e).max(0) as usize;
            let sci = big || e < -4;
            return (k0..=k1)
                .map(|k| {
                    let v = k as f64 * step;
                    let fixed = format!("{v:.decimals$}");
                    let label = if sci {
                        format!("{:e}", fixed.parse::<f64>().unwrap_or(v))
                    } else {
                        fixed
                    };
                    (v, label)
                })
                .collect();
        }
    }
    vec![(lo, format!("{lo}")), (hi, format!("{hi}"))]
}

/// Ticks at decades (thinned to at most [`MAX_TICKS`]); ranges of two decades or less also
/// get 2 and 5 times each decade, and ranges without two such ticks fall back to linear ticks.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let d0 = (lo.log10() - 1e-9).ceil() as i32;
    let d1 = (hi.log10() + 1e-9).floor() as i32;
    let decades = i64::from(d1) - i64::from(d0) + 1;
    let mantissas: &[u32] = if (hi / lo).log10() <= 2.0 + 1e-9 {
        &[1, 2, 5]
    } else {
        &[1]
    };
    let stride = ((decades + MAX_TICKS - 1) / MAX_TICKS).max(1);
    let mut ticks = Vec::new();
    for d in (d0 - 1)..=d1 {
        if i64::from(d - d0).rem_euclid(stride) != 0 {
            continue;
        }
        for &m in mantissas {
            let v = f64::from(m) * 10f64.powi(d);
            if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                ticks.push((v, pow10_label(m, d)));
            }
        }
    }
    if ticks.len() < 2 {
        return linear_ticks(lo, hi);
    }
    ticks
}

/// `m * 10^d` as exact decimal text, or `me d` far from 1.
fn pow10_label(m: u32, d: i32) -> String {
    match d {
        0..=4 => format!("{m}{}", "0".repeat(d.unsigned_abs() as usize)),
        -3..=-1 => format!("0.{}{m}", "0".repeat(d.unsigned_abs() as usize - 1)),
        _ => format!("{m}e{d}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice() {
        let labels =
            |lo, hi| -> Vec<String> { linear_ticks(lo, hi).into_iter().map(|(_, l)| l).collect() };
        assert_eq!(
            labels(0.75, 2.0),
            ["0.8", "1.0", "1.2", "1.4", "1.6", "1.8", "2.0"],
            "alpha axis"
        );
        assert_eq!(
            labels(-4.0, 4.0),
            ["-4", "-3", "-2", "-1", "0", "1", "2", "3", "4"],
            "rho axis"
        );
        assert_eq!(
            labels(0.0, 1.0),
            ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"],
            "unit"
        );
        assert_eq!(
            labels(0.0, 20000.0),
            [
                "0", "2500", "5000", "7500", "10000", "12500", "15000", "17500", "20000"
            ],
            "tau axis"
        );
        assert_eq!(
            labels(0.0, 0.25),
            ["0.00", "0.05", "0.10", "0.15", "0.20", "0.25"],
            "decimals follow the step"
        );
        assert_eq!(
            labels(-3e-6, 3e-6)[0],
            "-3e-6",
            "tiny values in exponent form"
        );
        for (lo, hi) in [
            (0.75, 2.0),
            (-4.0, 4.0),
            (-7.3, 1e5),
            (1e-9, 3e-9),
            (3.0, 3.0 + 1e-6),
        ] {
            let t = linear_ticks(lo, hi);
            assert!(
                t.len() >= 2 && t.len() <= MAX_TICKS as usize,
                "{lo}..{hi}: {t:?}"
            );
            assert!(
                t.iter()
                    .all(|(v, _)| *v >= lo - 1e-9 * (hi - lo) && *v <= hi + 1e-9 * (hi - lo)),
                "{lo}..{hi}: ticks inside the range"
            );
        }
    }

    #[test]
    fn log_ticks_are_decades() {
        let labels =
            |lo, hi| -> Vec<String> { log_ticks(lo, hi).into_iter().map(|(_, l)| l).collect() };
        assert_eq!(labels(1.0, 1000.0), ["1", "10", "100", "1000"], "decades");
        assert_eq!(
            labels(0.01, 1.0),
            ["0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1"],
            "two decades"
        );
        assert_eq!(labels(1e-12, 1e12).len(), 9, "thinned to at most MAX_TICKS");
        assert_eq!(
            labels(3.0, 8.0),
            ["3", "4", "5", "6", "7", "8"],
            "falls back to linear"
        );
    }

    #[test]
    fn bad_ranges_are_errors() {
        let e = Axis::linear("ρ", 1.0, 1.0).expect_err("empty range");
        assert_eq!(
            e.to_string(),
            "axis 'ρ': range [1, 1] is invalid: need finite lo < hi",
            "message"
        );
        assert!(Axis::linear("x", 0.0, f64::NAN).is_err(), "NaN");
        assert!(
            Axis::linear("x", -f64::MAX, f64::MAX).is_err(),
            "span overflows"
        );
        assert!(Axis::log10("y", 0.0, 1.0).is_err(), "log needs lo > 0");
        assert!(Axis::log10("y", 1e-3, 1.0).is_ok(), "valid log axis");
    }
}
