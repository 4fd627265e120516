//! The margin of a limit state: one number per sample, negative where it fails, computed from
//! the sample's record (f64 from its f32 outputs, on the host, so both backends give the same
//! bits): an output of samples.csv and the statistics (`g_<limit state>`), the report's
//! sensitivity and its samples nearest the boundary, and what FORM and subset simulation follow.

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

/// A margin with the record words it reads: evaluated per sample without a lookup by name,
/// in the operations of [`Margin::of`] (f64), rounded once to f32.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginWords {
    margin: Margin,
    words: [usize; 4],
}

impl MarginWords {
    /// The margin of the record whose word `w` holds the f32 `value(w)`.
    #[inline(always)]
    pub fn at(&self, value: impl Fn(usize) -> f32) -> f32 {
        let v = |i: usize| f64::from(value(self.words[i]));
        (match self.margin {
            Margin::Below(_, at) => at - v(0),
            Margin::Rate(_, at) => 1.0 / v(0) - 1.0 / at,
            Margin::Eq6 => (v(0) * v(1) + v(2)) * v(3),
        }) as f32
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
            let want = m.of(value).expect("a margin") as f32;
            assert_eq!(words.at(|w| record[w]).to_bits(), want.to_bits(), "{m:?}");
        }
        assert_eq!(
            Margin::Below("q_t", 0.1).words(word_of),
            None,
            "q_t missing"
        );
    }
}
