//! The margin of a limit state: one number per sample, negative where it fails, computed from
//! the sample's record (in f32 twin operations, so the host and a device reduction give the same
//! bits; in f64 where a method follows it): an output of samples.csv and the statistics
//! (`g_<limit state>`), the report's sensitivity and its samples nearest the boundary, and what
//! FORM and subset simulation follow.

use crate::exact::{div, mad, mul};
use crate::stats::reduce::flush;

/// How a limit state's margin reads from a record's outputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Margin {
    /// `at - x` of output `x`: failure where it exceeds `at` (a depth).
    Below(&'static str, f64),
    /// `1/x - 1/at` of a time constant `x` (a decay rate): failure where `x` is negative,
    /// infinite or at least `at`; `at` infinite: where it is negative.
    Rate(&'static str, f64),
    /// Eq. 6's `(alpha rho + beta1) lambda`: failure where it is not positive.
    Eq6,
}

impl Margin {
    /// The margin in words, with its unit's hint.
    pub fn describe(&self) -> String {
        match *self {
            Margin::Below(x, at) => format!("{at} - {x}"),
            Margin::Rate(x, at) if at.is_infinite() => format!("1/{x}"),
            Margin::Rate(x, at) => format!("1/{x} - 1/{at}"),
            Margin::Eq6 => "(alpha rho + beta1) lambda".into(),
        }
    }

    /// The output and value where a sample crosses into failure, where one output decides it
    /// (the report draws it as the limit line).
    pub fn boundary(&self) -> Option<(&'static str, f64)> {
        match *self {
            Margin::Below(x, at) => Some((x, at)),
            Margin::Rate(x, at) => at.is_finite().then_some((x, at)),
            Margin::Eq6 => None,
        }
    }

    /// The margin resolved to the record words `word_of` gives each output it reads (`None`:
    /// one is not in the record).
    pub fn words(&self, word_of: impl Fn(&str) -> Option<usize>) -> Option<MarginWords> {
        let mut words = [0; 4];
        let names: &[&str] = match self {
            Margin::Below(x, _) | Margin::Rate(x, _) => &[x],
            Margin::Eq6 => &["alpha", "rho", "beta1", "lambda"],
        };
        for (w, name) in words.iter_mut().zip(names) {
            *w = word_of(name)?;
        }
        Some(MarginWords {
            margin: *self,
            words,
        })
    }

    /// The margin of a record whose outputs `value` reads by name (`None`: a column it needs is
    /// not in the record).
    pub fn of(&self, value: impl Fn(&str) -> Option<f64>) -> Option<f64> {
        Some(match *self {
            Margin::Below(x, at) => at - value(x)?,
            Margin::Rate(x, at) => 1.0 / value(x)? - 1.0 / at,
            Margin::Eq6 => {
                let (alpha, rho, beta1) = (value("alpha")?, value("rho")?, value("beta1")?);
                (alpha * rho + beta1) * value("lambda")?
            }
        })
    }
}

/// A margin with the record words it reads: evaluated per sample without a lookup by name, in
/// f32 operations that the device reduction repeats bit for bit (`shaders/reduce.wgsl`): the
/// margin column of samples.csv and of the statistics. [`Margin::of`] is the f64 form (FORM,
/// subset simulation); the two agree to a few f32 ulps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginWords {
    margin: Margin,
    words: [usize; 4],
}

/// A time constant at least this large has the rate 0 in a [`Margin::Rate`] margin (beyond it
/// the reciprocal's Newton steps meet subnormals, which a GPU may flush): |1/x| < 5.5e-20.
pub const RATE_CUTOFF: f32 = 18_446_744_073_709_551_616.0;

/// The kinds of margin a device column descriptor names ([`MarginWords::descriptor`]; 0 is a
/// record word).
pub const KIND_BELOW: u32 = 1;
pub const KIND_RATE: u32 = 2;
pub const KIND_EQ6: u32 = 3;

/// `1/x` as the margin takes it: +inf at 0, 0 from [`RATE_CUTOFF`] on (infinities included),
/// NaN for NaN; `x` is flushed.
#[inline(always)]
fn rate(x: f32) -> f32 {
    if x.is_nan() {
        f32::NAN
    } else if x == 0.0 {
        f32::INFINITY
    } else if x.abs() >= RATE_CUTOFF {
        0.0
    } else {
        div(1.0, x)
    }
}

impl MarginWords {
    /// The margin of the record whose word `w` holds the f32 `value(w)`: every input and
    /// intermediate flushed (subnormals to +0), products through the contraction barrier.
    #[inline(always)]
    pub fn at(&self, value: impl Fn(usize) -> f32) -> f32 {
        let v = |i: usize| flush(value(self.words[i]));
        match self.margin {
            Margin::Below(_, at) => flush(at as f32 - v(0)),
            Margin::Rate(_, at) => flush(rate(v(0)) - (1.0 / at) as f32),
            Margin::Eq6 => flush(mul(flush(mad(v(0), v(1), v(2))), v(3))),
        }
    }

    /// The device's column descriptor: kind, the four record words, the constant's bits, two
    /// zero words.
    pub fn descriptor(&self) -> [u32; 8] {
        let (kind, c) = match self.margin {
            Margin::Below(_, at) => (KIND_BELOW, at as f32),
            Margin::Rate(_, at) => (KIND_RATE, (1.0 / at) as f32),
            Margin::Eq6 => (KIND_EQ6, 0.0),
        };
        let w = self.words.map(|w| w as u32);
        [kind, w[0], w[1], w[2], w[3], c.to_bits(), 0, 0]
    }
}

#[cfg(test)]
mod tests {
    use super::Margin;

    #[test]
    fn margins_are_negative_exactly_where_the_limit_state_fails() {
        let one = |name: &'static str, x: f64| move |n: &str| (n == name).then_some(x);
        let depth = Margin::Below("q_t", 0.02);
        let m = depth.of(one("q_t", 0.015)).expect("a margin");
        assert!((m - 0.005).abs() < 1e-15, "5 mm short of h: {m}");
        assert!(
            depth.of(one("q_t", 0.03)).is_some_and(|m| m < 0.0),
            "past h"
        );
        let t = Margin::Rate("T", 60.0);
        // 1/40 - 1/60 = 1/120.
        let m = t.of(one("T", 40.0)).expect("a margin");
        assert!((m - 1.0 / 120.0).abs() < 1e-15, "decays in time: {m}");
        for (bad, why) in [
            (90.0, "too slow"),
            (-5.0, "grows"),
            (f64::INFINITY, "neutral"),
        ] {
            assert!(t.of(one("T", bad)).is_some_and(|m| m < 0.0), "{why}");
        }
        let grows = Margin::Rate("T_fit", f64::INFINITY);
        assert!(
            grows.of(one("T_fit", -3.0)).is_some_and(|m| m < 0.0),
            "T* < 0 grows"
        );
        assert_eq!(grows.boundary(), None, "no limit line");
        assert_eq!(t.boundary(), Some(("T", 60.0)), "the line at t_max");
        // alpha = 1.2, rho = 0.5, beta1 = 0.9, lambda = -0.1: (0.6 + 0.9) (-0.1) = -0.15.
        let eq6 = |n: &str| match n {
            "alpha" => Some(1.2),
            "rho" => Some(0.5),
            "beta1" => Some(0.9),
            "lambda" => Some(-0.1),
            _ => None,
        };
        let m = Margin::Eq6.of(eq6).expect("all four columns");
        assert!((m + 0.15).abs() < 1e-15, "Eq. 6 unstable: {m}");
        assert_eq!(Margin::Eq6.of(one("alpha", 1.0)), None, "a column missing");
    }

    #[test]
    fn resolved_margins_compute_what_the_named_ones_do() {
        let names = ["lambda", "beta1", "T", "rho", "alpha"];
        let record = [-0.1f32, 0.9, 40.0, 0.5, 1.2];
        let word_of = |n: &str| names.iter().position(|x| *x == n);
        let value = |n: &str| word_of(n).map(|w| f64::from(record[w]));
        for m in [
            Margin::Eq6,
            Margin::Rate("T", 60.0),
            Margin::Below("T", 50.0),
        ] {
            let words = m.words(word_of).expect("every column there");
            let want = m.of(value).expect("a margin");
            let got = f64::from(words.at(|w| record[w]));
            assert!(
                (got - want).abs() <= 4.0 * f64::from(f32::EPSILON) * want.abs(),
                "{m:?}: f32 {got} vs f64 {want}"
            );
        }
        assert_eq!(
            Margin::Below("q_t", 0.1).words(word_of),
            None,
            "q_t missing"
        );
    }

    #[test]
    fn a_rate_margin_is_defined_at_zero_infinity_nan_and_past_the_cutoff() {
        let t = Margin::Rate("T", 60.0).words(|_| Some(0)).expect("words");
        let at = |x: f32| t.at(|_| x);
        let r = (1.0f64 / 60.0) as f32;
        assert_eq!(at(0.0), f32::INFINITY, "1/0");
        assert_eq!(at(1e-40), f32::INFINITY, "a subnormal T is flushed to 0");
        assert_eq!(at(f32::INFINITY), -r, "neutral: rate 0");
        assert_eq!(at(-1e20), -r, "past the cutoff: rate 0");
        assert!(at(f32::NAN).is_nan(), "NaN");
        assert!((at(40.0) - (1.0 / 40.0 - r)).abs() < 1e-8, "decays in 40 s");
        let d = Margin::Below("q_t", 0.02)
            .words(|_| Some(0))
            .expect("words");
        assert_eq!(d.at(|_| 0.02).to_bits(), 0, "on the boundary: +0");
        assert_eq!(d.descriptor()[..2], [super::KIND_BELOW, 0], "descriptor");
    }
}
