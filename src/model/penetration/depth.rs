//! Terminal penetration depth of the rigid sphere, f64 reference (`docs/penetration.md` §5).
//!
//! Role: the added-mass ratio `mu`, the function `j(zeta; mu)` of the projected shallow phase,
//! the shallow phase (closed form for the "projected" force model, RK4 in `zeta = q/R` for the
//! "cosine" one) with its stop-in-shallow-phase root, the deep phase, `v0` and `q_t/D`. Also the
//! two EMPIRICAL fits (Cour-Palais, Charters-Summers) that `tests/data/penetration_cases.md` §1 compares
//! with.
//!
//! Units: SI (Pa, kg/m^3, m/s); depths are returned as `q_t/D`, which does not depend on `D`.
//! Pure arithmetic: no I/O and no validation here (`super::evaluate` checks the inputs).

use super::{AddedMass, ForceModel};

/// Below this `mu zeta`, `j(zeta; mu)` uses its series to `mu^2` (design §6 states the switch
/// for `zeta = 1`): the closed form loses about `log10(1/(mu zeta))` digits to cancellation, the
/// series' relative error is `~3 (mu zeta)^3`; both are ~1e-12 at the switch.
pub const J_SERIES_MU_ZETA_MAX: f64 = 1e-4;

/// RK4 steps over `zeta` in `[0, 1]` for the cosine shallow phase. The case file asks for at
/// least 2000; the integrand is smooth and non-stiff, so the error is ~1e-14.
pub const COSINE_RK4_STEPS: u32 = 2000;

/// Bisection halvings: enough to reach the spacing of f64 on `[0, 1]`; the loop also stops as
/// soon as the midpoint equals an end point.
const BISECTION_STEPS: u32 = 128;

/// What resists the sphere: the cavity pressure law and the projectile inertia (design §5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resistance {
    /// Static pressure `p_s` (Pa).
    pub p_s: f64,
    /// `K = rho B2` (kg/m^3).
    pub k: f64,
    /// Projectile density `rho_p` (kg/m^3).
    pub rho_p: f64,
    /// Added-mass ratio `mu` (-) of the force model; 0 without added mass.
    pub mu: f64,
}

/// How the sphere ends up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penetration {
    /// Speed at the end of the shallow phase, `q = R` (m/s); 0 if it stops before.
    pub v0: f64,
    /// Terminal depth over diameter `q_t/D` (-).
    pub q_t_over_d: f64,
    /// Whether the sphere stops within the shallow phase (`q_t < D/2`).
    pub shallow_stop: bool,
}

/// Added-mass ratio `mu = m_added/M` in the deep phase (design §0 step 5, §5.1, §5.3).
///
/// Projected: `rho B1 R A = mu M`, `mu = (3/4) B1 rho/rho_p`. Cosine: the added mass
/// `(2/3) pi R^3 rho B1`, `mu_c = B1 rho/(2 rho_p)`. 0 when the B1 term is dropped.
pub fn added_mass_ratio(
    force: ForceModel,
    added_mass: AddedMass,
    b1: f64,
    density: f64,
    rho_p: f64,
) -> f64 {
    match (added_mass, force) {
        (AddedMass::Neglected, _) => 0.0,
        (AddedMass::Included, ForceModel::Projected) => 0.75 * b1 * density / rho_p,
        (AddedMass::Included, ForceModel::Cosine) => 0.5 * b1 * density / rho_p,
    }
}

/// Terminal depth for the chosen force model at impact speed `v`.
pub fn penetrate(force: ForceModel, r: &Resistance, v: f64) -> Penetration {
    match force {
        ForceModel::Projected => projected(r, v),
        ForceModel::Cosine => cosine(r, v),
    }
}

/// Projected force model, fully closed form (design §5.1, §0 step 5).
///
/// With `L = ln(1 + K V^2/p_s)` and `E_R = (3K/(2 rho_p)) j(1; mu)`:
/// * `L > E_R`: `q_t/D = 1/2 + (rho_p (1+mu)/(3K)) (L - E_R)`,
///   `v0^2 = ((p_s + K V^2) e^(-E_R) - p_s)/K = (p_s/K) expm1(L - E_R)`;
/// * otherwise the sphere stops at `zeta* = 2 q_t/D` where `(3K/(2 rho_p)) j(zeta*; mu) = L`.
///
/// f32: use `log1p` for `L` (`K V^2/p_s` is 1e-3..1e3) and `expm1` for `v0`; `L - E_R`
/// cancels near the shallow-stop threshold, where `v0` is small anyway.
pub fn projected(r: &Resistance, v: f64) -> Penetration {
    let rate = 1.5 * r.k / r.rho_p;
    let l = (r.k * v * v / r.p_s).ln_1p();
    let e_r = rate * j_integral(1.0, r.mu);
    if l > e_r {
        let deep = l - e_r;
        Penetration {
            v0: (r.p_s / r.k * deep.exp_m1()).sqrt(),
            q_t_over_d: 0.5 + r.rho_p * (1.0 + r.mu) / (3.0 * r.k) * deep,
            shallow_stop: false,
        }
    } else {
        let target = l / rate;
        stopped_at(bisect(|zeta| j_integral(zeta, r.mu) - target, 1.0))
    }
}

/// `j(zeta; mu) = int_0^zeta s/(1 + mu s) dz` with `s = 2z - z^2`, the wetted-area integral
/// of the projected shallow phase (design §0 step 5, §5.1), for `zeta` in `[0, 1]`.
pub fn j_integral(zeta: f64, mu: f64) -> f64 {
    if mu * zeta < J_SERIES_MU_ZETA_MAX {
        j_series(zeta, mu)
    } else {
        j_closed(zeta, mu)
    }
}

/// Closed form (design §5.1)
/// `j = [zeta - (atanh(beta) - atanh((1-zeta) beta))/sqrt(mu(1+mu))]/mu`, `beta = sqrt(mu/(1+mu))`,
/// with the atanh difference folded into one call,
/// `atanh(beta) - atanh((1-zeta) beta) = atanh(zeta r/(1 + zeta mu))`, `r = sqrt(mu(1+mu))`,
/// which removes one of the two cancellations.
///
/// f32: the remaining `zeta - atanh(..)/r` still cancels by a factor `~1/(mu j)` (about 15 for
/// steel on aluminium), so expect 1e-6..1e-5 relative error in `j`.
fn j_closed(zeta: f64, mu: f64) -> f64 {
    let r = (mu * (1.0 + mu)).sqrt();
    let atanh_difference = (zeta * r / (1.0 + zeta * mu)).atanh();
    (zeta - atanh_difference / r) / mu
}

/// Series `j = I1 - mu I2 + mu^2 I3` with `I_n = int_0^zeta s^n dz` (design §6, small `mu zeta`):
/// `I1 = zeta^2 - zeta^3/3`, `I2 = 4 zeta^3/3 - zeta^4 + zeta^5/5`,
/// `I3 = 2 zeta^4 - 12 zeta^5/5 + zeta^6 - zeta^7/7`.
fn j_series(zeta: f64, mu: f64) -> f64 {
    let z = zeta;
    let z2 = z * z;
    let i1 = z2 * (1.0 - z / 3.0);
    let i2 = z2 * z * (4.0 / 3.0 + z * (-1.0 + z / 5.0));
    let i3 = z2 * z2 * (2.0 + z * (-12.0 / 5.0 + z * (1.0 - z / 7.0)));
    i1 - mu * (i2 - mu * i3)
}

/// Cosine (local normal velocity) force model (design §5.3).
///
/// Shallow phase: with `w = q_dot^2/V^2` and `c = 1 - zeta`, the linear ODE
/// `dw/dzeta = -(3/(2 rho_p)) [(p_s/V^2)(1-c^2) + (K/2)(1-c^4) w]/(1 + mu_c (1-c^3))`, `w(0) = 1`,
/// integrated by RK4 with [`COSINE_RK4_STEPS`] steps. If `w` reaches 0 first, the stop is
/// located inside that step by bisection on the step length. Deep phase:
/// `q_t/D = 1/2 + (2 rho_p (1+mu_c)/(3K)) ln(1 + K v0^2/(2 p_s))`.
///
/// f32 / GPU: `w` is normalised to `[0, 1]`; `zeta` is `h * step_index`, so chunking the
/// loop cannot change the result; 2000 steps x 4 stages is close to lavapipe's shared
/// 65 535-iteration loop budget, so a kernel must chunk it.
pub fn cosine(r: &Resistance, v: f64) -> Penetration {
    let ode = CosineShallow::new(r, v);
    let h = 1.0 / f64::from(COSINE_RK4_STEPS);
    let mut w = 1.0;
    for step in 0..COSINE_RK4_STEPS {
        let zeta = h * f64::from(step);
        let next = ode.rk4(zeta, w, h);
        if next <= 0.0 {
            // -w(zeta + dh) increases with dh through 0 within (0, h].
            let dh = h * bisect(|frac| -ode.rk4(zeta, w, h * frac), 1.0);
            return stopped_at(zeta + dh);
        }
        w = next;
    }
    let v0_sq = w * v * v;
    let deep = 2.0 * r.rho_p * (1.0 + r.mu) / (3.0 * r.k) * (r.k * v0_sq / (2.0 * r.p_s)).ln_1p();
    Penetration {
        v0: v0_sq.sqrt(),
        q_t_over_d: 0.5 + deep,
        shallow_stop: false,
    }
}

/// Right-hand side of the cosine shallow-phase ODE in normalised form (design §5.3).
struct CosineShallow {
    /// `(3/(2 rho_p)) p_s/V^2`.
    static_rate: f64,
    /// `(3/(2 rho_p)) K/2`.
    dynamic_rate: f64,
    /// `mu_c`.
    mu: f64,
}

impl CosineShallow {
    fn new(r: &Resistance, v: f64) -> Self {
        Self {
            static_rate: 1.5 * r.p_s / (r.rho_p * v * v),
            dynamic_rate: 0.75 * r.k / r.rho_p,
            mu: r.mu,
        }
    }

    /// `dw/dzeta`. The cap factors are written cancellation-free in `z` rather than `c = 1 - z`:
    /// `1-c^2 = z(2-z)`, `1-c^3 = z(3 - 3z + z^2)`, `1-c^4 = (1-c^2)(1+c^2)`.
    fn slope(&self, z: f64, w: f64) -> f64 {
        let c = 1.0 - z;
        let cap2 = z * (2.0 - z);
        let cap3 = z * (3.0 + z * (-3.0 + z));
        let cap4 = cap2 * (1.0 + c * c);
        -(self.static_rate * cap2 + self.dynamic_rate * cap4 * w) / (1.0 + self.mu * cap3)
    }

    /// One classical RK4 step of length `h` from `(z, w)`.
    fn rk4(&self, z: f64, w: f64, h: f64) -> f64 {
        let k1 = self.slope(z, w);
        let k2 = self.slope(z + 0.5 * h, w + 0.5 * h * k1);
        let k3 = self.slope(z + 0.5 * h, w + 0.5 * h * k2);
        let k4 = self.slope(z + h, w + h * k3);
        w + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    }
}

/// The sphere stops in the shallow phase at `zeta = q_t/R`.
fn stopped_at(zeta: f64) -> Penetration {
    Penetration {
        v0: 0.0,
        q_t_over_d: 0.5 * zeta,
        shallow_stop: true,
    }
}

/// Root in `[0, hi]` of a function that is `<= 0` at 0 and `>= 0` at `hi`, by bisection.
/// Bisection rather than Newton: the functions are monotone, `j'(0) = 0`, and a fixed,
/// branch-light loop ports to the f32 kernel unchanged.
fn bisect(f: impl Fn(f64) -> f64, hi: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, hi);
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// EMPIRICAL fit, not this model: Cour-Palais (NASA/JSC, Christiansen) for semi-infinite
/// aluminium, `P/d = 5.24 d^(1/18) BH^(-1/4) (rho_p/rho_t)^(1/2) (V/C)^(2/3)` with `d` in cm
/// and `C = sqrt(E/rho_t)` (`tests/data/penetration_cases.md` §1). For comparison bands only.
///
/// Arguments: diameter (m), Brinell hardness (-), densities (kg/m^3), target Young's modulus
/// (Pa), speed (m/s).
pub fn cour_palais_p_over_d(
    diameter: f64,
    brinell: f64,
    rho_p: f64,
    rho_t: f64,
    youngs_modulus: f64,
    v: f64,
) -> f64 {
    let d_cm = 100.0 * diameter;
    let c = (youngs_modulus / rho_t).sqrt();
    5.24 * d_cm.powf(1.0 / 18.0)
        * brinell.powf(-0.25)
        * (rho_p / rho_t).sqrt()
        * (v / c).powf(2.0 / 3.0)
}

/// EMPIRICAL fit, not this model: Charters-Summers,
/// `P/d = 2.28 (rho_p/rho_t)^(2/3) (V/c)^(2/3)` with `c = sqrt(E/rho_t)`
/// (`tests/data/penetration_cases.md` §1). For comparison bands only.
pub fn charters_summers_p_over_d(rho_p: f64, rho_t: f64, youngs_modulus: f64, v: f64) -> f64 {
    let c = (youngs_modulus / rho_t).sqrt();
    2.28 * (rho_p / rho_t * v / c).powf(2.0 / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    /// `int_0^zeta s/(1 + mu s) dz` by composite Simpson, independent of both j forms.
    fn j_simpson(zeta: f64, mu: f64) -> f64 {
        let n = 2000;
        let h = zeta / f64::from(n);
        let f = |z: f64| {
            let s = 2.0 * z - z * z;
            s / (1.0 + mu * s)
        };
        let inner: f64 = (1..n)
            .map(|i| {
                let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
                weight * f(h * f64::from(i))
            })
            .sum();
        h / 3.0 * (f(0.0) + inner + f(zeta))
    }

    #[test]
    fn j_unit_values() {
        // tests/data/penetration_cases.md §4.
        for (zeta, mu, want) in [
            (1.0, 0.1, 0.617532234508685),
            (0.5, 0.1, 0.197899373643172),
            (1.0, 0.0, 0.666666666666667),
            (1.0, 1e-5, 0.666661333379048),
            (0.3, 0.266082802548, 0.074153063420667),
        ] {
            let got = j_integral(zeta, mu);
            assert!(
                rel(got, want) < 1e-12,
                "j({zeta}; {mu}) = {got}, want {want}"
            );
        }
    }

    #[test]
    fn j_closed_form_equals_design_form_and_quadrature() {
        for mu in [
            1e-4_f64,
            3e-4,
            1e-3,
            0.05,
            0.121658825803,
            0.266082802548,
            2.0,
        ] {
            let beta = (mu / (1.0 + mu)).sqrt();
            for zeta in [0.01, 0.05, 0.3, 0.7, 1.0] {
                let design = (zeta
                    - (beta.atanh() - ((1.0 - zeta) * beta).atanh()) / (mu * (1.0 + mu)).sqrt())
                    / mu;
                let got = j_integral(zeta, mu);
                // The design's two-atanh form cancels worse, ~1e-16/(mu zeta)^1.5 relative.
                let design_tol = 1e-14 / (mu * zeta).powf(1.5);
                assert!(
                    rel(got, design) < design_tol,
                    "design form at ({zeta}, {mu})"
                );
                // Near the series switch the closed form is good to ~1e-16/(mu zeta) ~ 1e-12.
                assert!(
                    rel(got, j_simpson(zeta, mu)) < 3e-12,
                    "Simpson at ({zeta}, {mu})"
                );
            }
        }
    }

    #[test]
    fn j_series_joins_closed_form() {
        for zeta in [0.01, 0.2, 1.0] {
            let mu = J_SERIES_MU_ZETA_MAX / zeta;
            let (series, closed) = (j_series(zeta, mu), j_closed(zeta, mu));
            assert!(rel(series, closed) < 1e-11, "join at zeta = {zeta}");
        }
        // j(1; mu) = 2/3 - (8/15) mu + O(mu^2) (design §5.1).
        let mu = 1e-3;
        let slope = (2.0 / 3.0 - j_integral(1.0, mu)) / mu;
        assert!((slope - 8.0 / 15.0).abs() < 1e-3, "slope {slope}");
    }

    #[test]
    fn projected_shallow_root_solves_j_equation() {
        let r = Resistance {
            p_s: 1.951391747e9,
            k: 2785.0 * 1.5,
            rho_p: 7850.0,
            mu: 0.266082802548,
        };
        for v in [1.0, 100.0, 300.0] {
            let p = projected(&r, v);
            assert!(p.shallow_stop && p.v0 == 0.0, "stops at {v}");
            let zeta = 2.0 * p.q_t_over_d;
            let lhs = 1.5 * r.k / r.rho_p * j_integral(zeta, r.mu);
            let l = (r.k * v * v / r.p_s).ln_1p();
            assert!(rel(lhs, l) < 1e-12, "j-equation at {v}: {lhs} vs {l}");
        }
    }

    #[test]
    fn projected_continuous_at_shallow_threshold() {
        let r = Resistance {
            p_s: 7e8,
            k: 2900.0,
            rho_p: 7850.0,
            mu: 0.12,
        };
        // Speed at which L = E_R exactly: the sphere just reaches q = R.
        let e_r = 1.5 * r.k / r.rho_p * j_integral(1.0, r.mu);
        let v_star = (r.p_s / r.k * e_r.exp_m1()).sqrt();
        let below = projected(&r, v_star * (1.0 - 1e-9));
        let above = projected(&r, v_star * (1.0 + 1e-9));
        assert!(
            below.shallow_stop && !above.shallow_stop,
            "threshold {v_star}"
        );
        assert!((below.q_t_over_d - 0.5).abs() < 1e-6, "below {below:?}");
        assert!((above.q_t_over_d - 0.5).abs() < 1e-6, "above {above:?}");
    }

    #[test]
    fn cosine_converges_in_steps() {
        // Doubling the step count changes nothing at 1e-12: the default is converged.
        let r = Resistance {
            p_s: 698516217.629,
            k: 2785.0 * 1.03523282104,
            rho_p: 7850.0,
            mu: 0.0811058838689,
        };
        for v in [150.0, 5000.0] {
            let ode = CosineShallow::new(&r, v);
            let integrate = |n: u32| {
                let h = 1.0 / f64::from(n);
                (0..n).fold(1.0, |w, i| ode.rk4(h * f64::from(i), w, h))
            };
            let (coarse, fine) = (integrate(COSINE_RK4_STEPS), integrate(2 * COSINE_RK4_STEPS));
            assert!(
                (coarse - fine).abs() < 1e-12,
                "w(1) at {v}: {coarse} vs {fine}"
            );
        }
    }

    #[test]
    fn added_mass_ratios() {
        let (b1, rho, rho_p) = (0.457221679261, 2785.0, 7850.0);
        let projected =
            added_mass_ratio(ForceModel::Projected, AddedMass::Included, b1, rho, rho_p);
        assert!(rel(projected, 0.121658825803) < 1e-9, "G1 mu");
        let cosine = added_mass_ratio(ForceModel::Cosine, AddedMass::Included, b1, rho, rho_p);
        assert!(rel(cosine, 0.0811058838689) < 1e-9, "G6 mu");
        for force in [ForceModel::Projected, ForceModel::Cosine] {
            let none = added_mass_ratio(force, AddedMass::Neglected, b1, rho, rho_p);
            assert_eq!(none, 0.0, "no added mass");
        }
    }

    #[test]
    fn empirical_fits_at_showcase_point() {
        // tests/data/penetration_cases.md §1, 2024-T3 at 5 km/s: Cour-Palais 2.454, Charters-Summers 4.476.
        let cp = cour_palais_p_over_d(3.175e-3, 120.0, 7850.0, 2785.0, 73.1e9, 5000.0);
        assert!((cp - 2.454).abs() < 5e-4, "Cour-Palais {cp}");
        let cs = charters_summers_p_over_d(7850.0, 2785.0, 73.1e9, 5000.0);
        assert!((cs - 4.476).abs() < 5e-4, "Charters-Summers {cs}");
    }
}
