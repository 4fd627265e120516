//! Dynamic spherical cavity expansion in the locking, linearly hardening target, f64 reference
//! (`docs/penetration.md` §4).
//!
//! Role: the coefficients of the cavity-wall pressure `p = p_s + rho (B1 a a_ddot + B2 a_dot^2)`
//! (§4.5): the geometric ratio `lam = a/k = eps_l^(1/3)`, `B1`, `B2`, the elastic-plastic
//! boundary `x_b`, the static pressure `p_s` on both branches (plastic shell only, or with a
//! locked-elastic zone), and the dilogarithm `Li2` that the linear-hardening term needs.
//!
//! Units: SI (Pa); `lam`, `B1`, `B2`, `x_b`, strains dimensionless. Pure arithmetic: no I/O and
//! no validation here (`super::evaluate` checks the inputs).

use std::f64::consts::PI;

/// `Li2(1) = pi^2/6`.
pub const LI2_ONE: f64 = PI * PI / 6.0;

/// Number of terms of the `Li2` power series on `[0, 1/2]`: the tail after 52 terms is below
/// `2^-53/53^2`, far under half an ulp. An f32 twin needs about 24.
const LI2_SERIES_TERMS: u32 = 52;

/// Strength parameters of the target that enter `p_s` (design §1 assumption 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Strength {
    /// Yield stress Y (Pa).
    pub yield_stress: f64,
    /// Shear modulus G of the locked material (Pa).
    pub shear_modulus: f64,
    /// Linear-hardening tangent modulus Et (Pa) (slope of true stress vs log strain).
    pub tangent_modulus: f64,
}

/// The cavity-expansion coefficients for one locking strain (design §4.5, §0 steps 3-4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cavity {
    /// `lam = a/k = eps_l^(1/3)`: cavity over locking-shock radius (-).
    pub lam: f64,
    /// Acceleration coefficient `B1` (-).
    pub b1: f64,
    /// Velocity coefficient `B2` (-).
    pub b2: f64,
    /// Elastic-plastic boundary `x_b = (a/b)^3` (-).
    pub x_b: f64,
    /// Static pressure `p_s` (Pa).
    pub p_s: f64,
}

impl Cavity {
    /// All coefficients for locking strain `eps_l` in `[0, 1)`.
    pub fn new(eps_l: f64, strength: &Strength) -> Self {
        let lam = lambda(eps_l);
        let x_b = elastic_plastic_boundary(strength);
        Self {
            lam,
            b1: b1(lam),
            b2: b2(lam),
            x_b,
            p_s: static_pressure(eps_l, x_b, strength),
        }
    }
}

/// `lam = eps_l^(1/3)` (§0 step 3; §4.1: `a^3 = eps_l k^3` from mass conservation of the swept shell).
pub fn lambda(eps_l: f64) -> f64 {
    eps_l.cbrt()
}

/// `B1 = (1 - lam)/(1 - lam^3) = 1/(1 + lam + lam^2)` (§0 step 3, §4.5); 1 when incompressible,
/// 1/3 at full compaction.
pub fn b1(lam: f64) -> f64 {
    1.0 / (1.0 + lam + lam * lam)
}

/// `B2 = (3/2) B1 + lam/2` (§0 step 3, §4.5); `lam/2` is the momentum flux through the locking shock.
/// 3/2 when incompressible, 1 at full compaction.
pub fn b2(lam: f64) -> f64 {
    1.5 * b1(lam) + 0.5 * lam
}

/// `x_b = 1 - exp(-Y/(2G))` (§0 step 4; §4.4: yield at `eps_e = Y/(3G)`), written `-expm1` because
/// `Y/(2G) ~ 0.007` (the f32 twin needs an `expm1` too, or a short series).
pub fn elastic_plastic_boundary(strength: &Strength) -> f64 {
    -(-strength.yield_stress / (2.0 * strength.shear_modulus)).exp_m1()
}

/// Static pressure `p_s` (§4.5, §0 step 4) for locking strain `eps_l`, with `x_b` from
/// [`elastic_plastic_boundary`].
///
/// * `eps_l >= x_b` (the whole locked shell is plastic, the practical case):
///   `p_s = (2Y/3) ln(1/eps_l) + (4Et/9) [pi^2/6 - Li2(eps_l)]`;
/// * `eps_l < x_b` (a locked-elastic zone `b < r < k` exists):
///   `p_s = (4G/3) [Li2(x_b) - Li2(eps_l)] + (2Y/3) ln(1/x_b) + (4Et/9) [pi^2/6 - Li2(x_b)]`.
///
/// The branches agree at `eps_l = x_b`; `eps_l = 0` is the exact incompressible limit (§4.6).
///
/// f32: `Li2(x_b) - Li2(eps_l)` cancels when `eps_l` is close to `x_b` (both ~0.007); the term
/// is then small against the others, so the absolute error stays ~1 ulp of `p_s`.
pub fn static_pressure(eps_l: f64, x_b: f64, strength: &Strength) -> f64 {
    let Strength {
        yield_stress: y,
        shear_modulus: g,
        tangent_modulus: et,
    } = *strength;
    if eps_l >= x_b {
        plastic_shell(eps_l, y, et)
    } else {
        4.0 * g / 3.0 * (li2(x_b) - li2(eps_l)) + plastic_shell(x_b, y, et)
    }
}

/// Strength integral `(2/3) int_x^1 sigma_e dx'/x'` over a plastic shell from `x` to the wall:
/// `(2Y/3) ln(1/x) + (4Et/9) [pi^2/6 - Li2(x)]` (§4.5).
fn plastic_shell(x: f64, y: f64, et: f64) -> f64 {
    2.0 * y / 3.0 * -x.ln() + 4.0 * et / 9.0 * (LI2_ONE - li2(x))
}

/// Dilogarithm `Li2(x) = sum_{n>=1} x^n/n^2 = int_0^x -ln(1-t)/t dt` for `x` in `[0, 1]`
/// (§4.5: the integral of the linear-hardening term). Outside `[0, 1]` the value is meaningless.
///
/// Power series (Horner, fixed term count) on `[0, 1/2]`; above, the reflection
/// `Li2(x) = pi^2/6 - ln(x) ln(1-x) - Li2(1-x)`.
///
/// f32: near `x = 1` the reflection needs `1 - x`, which is exact for `x >= 1/2`
/// (Sterbenz) and `ln(1-x)` is then well conditioned; `pi^2/6 - Li2(eps_l)` in `p_s` loses
/// nothing since `Li2(eps_l) <= Li2(1/2) ~ 0.58` in practice.
pub fn li2(x: f64) -> f64 {
    if x <= 0.5 {
        li2_series(x)
    } else {
        let y = 1.0 - x;
        // ln(x) ln(1-x) -> 0 as x -> 1; spell the limit out to avoid 0 * (-inf).
        let log_product = if y > 0.0 { x.ln() * y.ln() } else { 0.0 };
        LI2_ONE - log_product - li2_series(y)
    }
}

/// `sum_{n=1}^{N} x^n/n^2` by Horner's rule from the smallest term up.
fn li2_series(x: f64) -> f64 {
    let mut acc = 0.0;
    for n in (1..=LI2_SERIES_TERMS).rev() {
        let n = f64::from(n);
        acc = acc * x + 1.0 / (n * n);
    }
    acc * x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Al 2024-T3 and 6061-T6 of `tests/data/penetration_cases.md` §0, G = E/3.
    const AL_2024: Strength = Strength {
        yield_stress: 345.0e6,
        shear_modulus: 73.1e9 / 3.0,
        tangent_modulus: 0.80e9,
    };
    const AL_6061: Strength = Strength {
        yield_stress: 276.0e6,
        shear_modulus: 68.9e9 / 3.0,
        tangent_modulus: 0.29e9,
    };

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// Hill/Goodier asymptote `(2Y/3)[1 + ln(2G/Y)] + (2 pi^2/27) Et` (§4.6), written here from
    /// the textbook form, independently of `static_pressure`.
    fn hill_goodier(s: &Strength) -> f64 {
        let y = s.yield_stress;
        2.0 * y / 3.0 * (1.0 + (2.0 * s.shear_modulus / y).ln())
            + 2.0 * PI * PI / 27.0 * s.tangent_modulus
    }

    #[test]
    fn li2_unit_values() {
        // tests/data/penetration_cases.md §4.
        for (x, want) in [
            (0.25, 0.267652639082733),
            (0.5, 0.582240526465012),
            (0.9, 1.29971472300496),
            (0.341239907553, 0.375857480162857),
        ] {
            let got = li2(x);
            assert!(rel(got, want) < 1e-12, "Li2({x}) = {got}, want {want}");
        }
    }

    #[test]
    fn li2_end_points_and_branch_join() {
        assert_eq!(li2(0.0), 0.0, "Li2(0)");
        assert!(rel(li2(1.0), LI2_ONE) < 1e-15, "Li2(1) = {}", li2(1.0));
        // Euler's reflection at x = 1/2 is a fixed point: Li2(1/2) = pi^2/12 - ln(2)^2/2.
        let exact = PI * PI / 12.0 - 0.5 * 2f64.ln().powi(2);
        assert!(rel(li2(0.5), exact) < 1e-15, "Li2(1/2) = {}", li2(0.5));
        let below = li2(0.5 - 1e-12);
        let above = li2(0.5 + 1e-12);
        assert!(
            (above - below - 4e-12 * 2f64.ln()).abs() < 1e-15,
            "branch join"
        );
        // Li2(x) + Li2(1-x) = pi^2/6 - ln x ln(1-x), checked through the series only.
        let x: f64 = 0.999_999;
        let want = LI2_ONE - x.ln() * (1.0 - x).ln() - li2_series(1.0 - x);
        assert!(rel(li2(x), want) < 1e-15, "near 1: {}", li2(x));
    }

    #[test]
    fn incompressible_unit_values_and_hill_goodier() {
        // tests/data/penetration_cases.md §4: p_s, x_b, b/a and the asymptote, both alloys.
        for (s, p_s, x_b, b_over_a, asymptote) in [
            (
                AL_2024,
                1951391747.36,
                0.0070543438422,
                5.21412124001,
                1953497493.73,
            ),
            (
                AL_6061,
                1336593108.25,
                0.00599069208803,
                5.50606077335,
                1337090093.08,
            ),
        ] {
            let c = Cavity::new(0.0, &s);
            assert!(rel(c.p_s, p_s) < 1e-9, "p_s = {}", c.p_s);
            assert!(rel(c.x_b, x_b) < 1e-9, "x_b = {}", c.x_b);
            let ba = c.x_b.cbrt().recip();
            assert!(rel(ba, b_over_a) < 1e-9, "b/a = {ba}");
            assert!(rel(hill_goodier(&s), asymptote) < 1e-9, "asymptote");
            // The exact eps -> 0 limit differs from Hill/Goodier by O(Y/G) (design §4.6:
            // 0.11 % for 2024-T3).
            let y_over_g = s.yield_stress / s.shear_modulus;
            assert!(
                rel(c.p_s, asymptote) < y_over_g,
                "incompressible p_s vs Hill/Goodier"
            );
            assert_eq!((c.lam, c.b1, c.b2), (0.0, 1.0, 1.5), "B1 = 1, B2 = 3/2");
        }
        let rel_2024 = rel(Cavity::new(0.0, &AL_2024).p_s, hill_goodier(&AL_2024));
        assert!((rel_2024 - 0.0011).abs() < 0.0001, "0.11 %: {rel_2024}");
    }

    #[test]
    fn incompressible_without_hardening() {
        // Design §4.6: for Et = 0 the exact limit gives 1.3690 GPa vs Hill's 1.3686 GPa.
        let s = Strength {
            tangent_modulus: 0.0,
            ..AL_2024
        };
        let p_s = Cavity::new(0.0, &s).p_s;
        assert!((p_s / 1e9 - 1.3690).abs() < 5e-5, "p_s = {p_s}");
        assert!((hill_goodier(&s) / 1e9 - 1.3686).abs() < 5e-5, "Hill");
    }

    #[test]
    fn static_pressure_continuous_at_boundary() {
        for s in [AL_2024, AL_6061] {
            let x_b = elastic_plastic_boundary(&s);
            let below = static_pressure(x_b * (1.0 - 1e-12), x_b, &s);
            let at = static_pressure(x_b, x_b, &s);
            let above = static_pressure(x_b * (1.0 + 1e-12), x_b, &s);
            assert!(rel(below, at) < 1e-9, "below: {below} vs {at}");
            assert!(rel(above, at) < 1e-9, "above: {above} vs {at}");
        }
    }

    #[test]
    fn coefficients_match_design_forms_and_limits() {
        for eps in [1e-6, 0.003, 0.19, 0.341239907553, 0.9] {
            let lam = lambda(eps);
            let via_cubes = (1.0 - lam) / (1.0 - lam.powi(3));
            assert!(rel(b1(lam), via_cubes) < 1e-12, "B1 forms at {eps}");
            let b2_closed = (3.0 + lam + lam * lam + lam.powi(3)) / (2.0 * (1.0 + lam + lam * lam));
            assert!(rel(b2(lam), b2_closed) < 1e-14, "B2 forms at {eps}");
            let b2_cubes = (1.5 - lam - 0.5 * lam.powi(4)) / (1.0 - lam.powi(3));
            assert!(
                rel(b2(lam), b2_cubes) < 1e-12,
                "B2 difference form at {eps}"
            );
        }
        // Full compaction (lam -> 1): snow-plough limit B1 = 1/3, B2 = 1 (design §4.6).
        assert!(rel(b1(1.0), 1.0 / 3.0) < 1e-15, "B1(1)");
        assert!(rel(b2(1.0), 1.0) < 1e-15, "B2(1)");
    }

    #[test]
    fn typical_numbers_of_design_table() {
        // Design §4.6: 2024-T3 at 2 and 5 km/s (impedance eps from tests/data/penetration_cases.md §4).
        for (eps, b1_want, b2_want, p_s_want) in [
            (0.191203429586, 0.524110892747, 1.07421679284, 893838274.125),
            (0.341239907553, 0.457221679261, 1.03523282104, 698516217.629),
        ] {
            let c = Cavity::new(eps, &AL_2024);
            assert!(rel(c.b1, b1_want) < 1e-9, "B1 = {}", c.b1);
            assert!(rel(c.b2, b2_want) < 1e-9, "B2 = {}", c.b2);
            assert!(rel(c.p_s, p_s_want) < 1e-9, "p_s = {}", c.p_s);
        }
    }
}
