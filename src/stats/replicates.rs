//! Intervals over independent replicates of a randomized design: the Student t interval of
//! the mean of the replicates' estimates, the error bar of randomized quasi-Monte Carlo and
//! Latin hypercube runs, whose samples are not independent within a replicate.

use crate::sampling::special::inv_reg_inc_beta;
use serde::Serialize;

/// The mean of `R` replicate estimates with its two-sided 95% Student t interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplicateInterval {
    pub mean: f64,
    /// Sample standard deviation of the estimates (spread of one replicate).
    pub sd: f64,
    /// `t_{0.975, R-1} sd / sqrt(R)`.
    pub half_width95: f64,
    pub interval95: [f64; 2],
}

/// The t interval of `values` (NaN with fewer than two).
pub fn t_interval(values: &[f64]) -> ReplicateInterval {
    let r = values.len() as f64;
    let mean = values.iter().sum::<f64>() / r;
    let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
    let sd = (ss / (r - 1.0)).sqrt();
    let half = if values.len() < 2 {
        f64::NAN
    } else {
        student_t_975(r - 1.0) * sd / r.sqrt()
    };
    ReplicateInterval {
        mean,
        sd,
        half_width95: half,
        interval95: [mean - half, mean + half],
    }
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom, from
/// `P(|T| > t) = I_{df/(df+t^2)}(df/2, 1/2)`.
pub fn student_t_975(df: f64) -> f64 {
    let x = inv_reg_inc_beta(df / 2.0, 0.5, 0.05);
    (df * (1.0 / x - 1.0)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_scipy() {
        // scipy.stats.t.ppf(0.975, df)
        for (df, t) in [
            (1.0, 12.706_204_736_174_694),
            (2.0, 4.302_652_729_749_462),
            (7.0, 2.364_624_251_592_784),
            (31.0, 2.039_513_446_396_408),
            (1000.0, 1.962_339_080_826_408_3),
        ] {
            let got = student_t_975(df);
            assert!((got - t).abs() < 1e-9 * t, "df {df}: {got} vs {t}");
        }
    }

    #[test]
    fn interval_of_known_values() {
        let r = t_interval(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(r.mean, 2.5, "mean");
        let sd = (5.0f64 / 3.0).sqrt();
        assert!((r.sd - sd).abs() < 1e-15, "sd {}", r.sd);
        let half = 3.182_446_305_283_708 * sd / 2.0;
        assert!((r.half_width95 - half).abs() < 1e-9, "{}", r.half_width95);
        assert_eq!(
            r.interval95,
            [2.5 - r.half_width95, 2.5 + r.half_width95],
            "interval"
        );
        assert!(
            t_interval(&[1.0]).half_width95.is_nan(),
            "one replicate has no spread"
        );
    }
}
