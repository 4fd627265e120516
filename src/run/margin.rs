//! The margin of a limit state: one number per sample, negative where it fails, computed from
//! the sample's record, for the report's sensitivity and its samples nearest the boundary.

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
}
