//! Standard normal draws of the methods from Philox counters: point `index` of a method's
//! `stream`, coordinate `a` from words `2 (a % 2)` and `2 (a % 2) + 1` of parameter block
//! `base + a / 2`. The streams sit above the study's draws (below 2^30, `sampling::design`
//! and the refinements use bits 30 and 31), one per method and level.

use crate::sampling::philox::draw;
use crate::sampling::special::normal_quantile;

/// First stream of the methods' draws (bit 29).
pub const METHOD_STREAM: u32 = 1 << 29;
/// Importance sampling: one stream.
pub const IMPORTANCE_STREAM: u32 = METHOD_STREAM;
/// Sobol' indices: the A and B matrices and the bootstrap.
pub const SOBOL_STREAM: u32 = METHOD_STREAM | 1;
/// Subset simulation: level `l` draws from `SUBSET_STREAM + l`.
pub const SUBSET_STREAM: u32 = METHOD_STREAM | 1 << 16;

/// A uniform in (0, 1) from 52 bits of two words, `(2k + 1) 2^-53`: exact in f64, and so is
/// `1 - u`, which keeps the normal quantile's two halves symmetric.
pub fn uniform(w0: u32, w1: u32) -> f64 {
    let k = (u64::from(w0) << 20) | u64::from(w1 >> 12);
    (2 * k + 1) as f64 * (f64::EPSILON * 0.5)
}

/// A standard normal from two words (|z| below 8.3).
pub fn normal(w0: u32, w1: u32) -> f64 {
    normal_quantile(uniform(w0, w1))
}

/// `out.len()` standard normals of point `index` in `stream`, from parameter block `base`.
pub fn normals(key: [u32; 2], index: u64, stream: u32, base: u32, out: &mut [f64]) {
    for (b, pair) in out.chunks_mut(2).enumerate() {
        let w = draw(key, index, base + b as u32, stream);
        pair[0] = normal(w[0], w[1]);
        if let Some(z) = pair.get_mut(1) {
            *z = normal(w[2], w[3]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniforms_are_open_and_symmetric() {
        assert_eq!(uniform(0, 0), 2f64.powi(-53), "smallest");
        assert_eq!(uniform(u32::MAX, u32::MAX), 1.0 - 2f64.powi(-53), "largest");
        assert_eq!(normal(0, 0), -normal(u32::MAX, u32::MAX), "mirror");
        assert!(normal(0, 0) < -8.0, "the far tail: {}", normal(0, 0));
    }

    #[test]
    fn normals_have_unit_moments() {
        let n = 20_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        let mut z = [0.0; 3];
        for i in 0..n {
            normals([7, 9], i, IMPORTANCE_STREAM, 0, &mut z);
            s1 += z.iter().sum::<f64>();
            s2 += z.iter().map(|x| x * x).sum::<f64>();
        }
        let m = 3.0 * n as f64;
        // Standard errors: 1/sqrt(m) = 0.004 for the mean, sqrt(2/m) = 0.006 for the variance.
        assert!((s1 / m).abs() < 0.02, "mean {}", s1 / m);
        assert!((s2 / m - 1.0).abs() < 0.03, "variance {}", s2 / m);
    }
}
