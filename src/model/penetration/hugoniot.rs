//! Locking state of the target from linear shock Hugoniots, f64 reference
//! (`docs/penetration.md` §3).
//!
//! Role: the particle velocity `u_p` that fixes the locking state (planar impedance match of the
//! projectile on the target, the rigid `u_p = V` reading, or the spherical locking shock of a wall
//! moving at `V`), the locking strain `eps_l = 1 - rho/rho_l = u_p/(C0 + S u_p)` and the locking
//! density `rho_l = rho/(1 - eps_l)`.
//!
//! Units: SI (kg/m^3, m/s). Pure arithmetic: no I/O and no validation here; the caller
//! (`super::evaluate`) checks the inputs and the range of the resulting `eps_l`.

use super::LockingMode;

/// A linear shock Hugoniot `U_s = C0 + S u_p` of a material initially at rest (design §3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hugoniot {
    /// Initial density (kg/m^3).
    pub density: f64,
    /// Intercept C0 of the shock-speed line (m/s).
    pub c0: f64,
    /// Slope S of the shock-speed line (-).
    pub s: f64,
}

/// The locking state chosen by a [`LockingMode`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LockingState {
    /// Particle velocity that fixed the state (m/s); `None` when the mode does not use the
    /// Hugoniot (`Incompressible`, `Given`).
    pub u_p: Option<f64>,
    /// Locking strain `eps_l = 1 - rho/rho_l` (-).
    pub eps_l: f64,
}

/// The locking state of the target for `mode` at impact speed `v` (design §3; §0 steps 1-2).
pub fn locking_state(
    mode: LockingMode,
    target: &Hugoniot,
    projectile: &Hugoniot,
    v: f64,
) -> LockingState {
    let from_u_p = |u_p: f64| LockingState {
        u_p: Some(u_p),
        eps_l: locking_strain(u_p, target),
    };
    match mode {
        LockingMode::Impedance => from_u_p(impedance_match(target, projectile, v)),
        LockingMode::Rigid => from_u_p(v),
        LockingMode::Sphere => from_u_p(sphere_particle_velocity(target, v)),
        LockingMode::Incompressible => LockingState {
            u_p: None,
            eps_l: 0.0,
        },
        LockingMode::Given(eps_l) => LockingState { u_p: None, eps_l },
    }
}

/// Interface particle velocity of the planar impedance match (design §3, §0 step 1).
///
/// Continuity of pressure and velocity, `rho (C0 + S u) u = rho_p (C0p + Sp (V - u)) (V - u)`,
/// is `a u^2 + b u - c = 0`; its root in `(0, V)` is `u = 2c / (b + sqrt(b^2 + 4ac))`, which
/// has no cancellation for either sign of `a` and reduces to `c/b` at `a = 0`.
///
/// f32: `b^2` and `4ac` reach ~1e17 (fine for the range) and partly cancel when `a < 0`
/// (steel on aluminium: `b^2 + 4ac ~ b^2/2`), costing about one bit.
pub fn impedance_match(target: &Hugoniot, projectile: &Hugoniot, v: f64) -> f64 {
    let a = target.density * target.s - projectile.density * projectile.s;
    let b = target.density * target.c0
        + projectile.density * projectile.c0
        + 2.0 * projectile.density * projectile.s * v;
    let c = projectile.density * projectile.c0 * v + projectile.density * projectile.s * v * v;
    // The discriminant is >= 0 in exact arithmetic (the interface equation always has a root
    // in (0, V)); the clamp only guards against rounding.
    let disc = (b * b + 4.0 * a * c).max(0.0);
    2.0 * c / (b + disc.sqrt())
}

/// Particle velocity behind a spherical locking shock driven by a wall at speed `v`
/// (design §3, option `sphere`).
///
/// The shock speed is `V/lam` and `u_p = lam^2 V`, so the Hugoniot gives
/// `lam^3 + p lam - 1/S = 0` with `p = C0/(S V) > 0`. Its single real root in the
/// cancellation-free hyperbolic form is `lam = 2 sqrt(p/3) sinh(asinh((3/(2 p S)) sqrt(3/p))/3)`
/// (Cardano's sum of cube roots cancels badly at low `V`, where `lam ~ V/C0`).
pub fn sphere_particle_velocity(target: &Hugoniot, v: f64) -> f64 {
    let p = target.c0 / (target.s * v);
    let arg = 3.0 / (2.0 * p * target.s) * (3.0 / p).sqrt();
    let lam = 2.0 * (p / 3.0).sqrt() * (arg.asinh() / 3.0).sinh();
    lam * lam * v
}

/// Locking strain `eps_l = u_p/U_s = u_p/(C0 + S u_p)` from mass conservation across the
/// shock (design §3, §0 step 2).
pub fn locking_strain(u_p: f64, target: &Hugoniot) -> f64 {
    u_p / (target.c0 + target.s * u_p)
}

/// Locking density `rho_l = rho/(1 - eps_l)` (design §3).
pub fn locking_density(density: f64, eps_l: f64) -> f64 {
    density / (1.0 - eps_l)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Target and projectile Hugoniots of `tests/data/penetration_cases.md` §0.
    const AL_2024: Hugoniot = Hugoniot {
        density: 2785.0,
        c0: 5328.0,
        s: 1.338,
    };
    const AL_6061: Hugoniot = Hugoniot {
        density: 2703.0,
        c0: 5350.0,
        s: 1.34,
    };
    const STEEL: Hugoniot = Hugoniot {
        density: 7850.0,
        c0: 4570.0,
        s: 1.49,
    };

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn impedance_match_unit_values() {
        // tests/data/penetration_cases.md §4, unit-level values.
        let u = impedance_match(&AL_2024, &STEEL, 5000.0);
        assert!(rel(u, 3345.7047392) < 1e-9, "2024-T3 at 5 km/s: {u}");
        let u = impedance_match(&AL_6061, &STEEL, 3000.0);
        assert!(rel(u, 2047.37133444) < 1e-9, "6061-T6 at 3 km/s: {u}");
    }

    #[test]
    fn impedance_match_satisfies_interface_conditions() {
        // Equal pressures on both sides, for a < 0 (steel on Al), a > 0 and a = 0.
        let heavy = Hugoniot {
            density: 19_000.0,
            c0: 4000.0,
            s: 1.5,
        };
        let balanced = Hugoniot {
            density: 2785.0 * 1.338 / 1.49,
            c0: 4570.0,
            s: 1.49,
        };
        for target in [AL_2024, heavy, balanced] {
            for v in [10.0, 1000.0, 7000.0] {
                let u = impedance_match(&target, &STEEL, v);
                let p_t = target.density * (target.c0 + target.s * u) * u;
                let p_p = STEEL.density * (STEEL.c0 + STEEL.s * (v - u)) * (v - u);
                assert!(u > 0.0 && u < v, "root outside (0, V): {u}");
                assert!(rel(p_t, p_p) < 1e-12, "pressures {p_t} vs {p_p}");
            }
        }
    }

    #[test]
    fn sphere_unit_value_and_shock_relation() {
        let u = sphere_particle_velocity(&AL_2024, 5000.0);
        assert!(rel(u, 1970.5365204) < 1e-9, "sphere 2024-T3 at 5 km/s: {u}");
        // V (1 - S lam^3) = C0 lam, with lam = sqrt(u/V), down to low speed.
        for v in [1e-3, 1.0, 300.0, 5000.0, 20_000.0] {
            let u = sphere_particle_velocity(&AL_2024, v);
            let lam = (u / v).sqrt();
            let lhs = v * (1.0 - AL_2024.s * lam.powi(3));
            assert!(rel(lhs, AL_2024.c0 * lam) < 1e-12, "V = {v}: {lhs}");
        }
    }

    #[test]
    fn locking_modes() {
        let rigid = locking_state(LockingMode::Rigid, &AL_6061, &STEEL, 3000.0);
        assert_eq!(rigid.u_p, Some(3000.0), "rigid: u_p = V");
        assert!(
            rel(rigid.eps_l, 0.320170757737) < 1e-9,
            "G5 eps_l: {}",
            rigid.eps_l
        );
        let imp = locking_state(LockingMode::Impedance, &AL_2024, &STEEL, 5000.0);
        assert!(
            rel(imp.eps_l, 0.341239907553) < 1e-9,
            "G1 eps_l: {}",
            imp.eps_l
        );
        let given = locking_state(LockingMode::Given(0.003), &AL_2024, &STEEL, 1.0);
        assert_eq!(given.eps_l, 0.003, "given strain passes through");
        assert_eq!(given.u_p, None, "given: no particle velocity");
        let inc = locking_state(LockingMode::Incompressible, &AL_2024, &STEEL, 1.0);
        assert_eq!(inc.eps_l, 0.0, "incompressible: eps_l = 0");
        // Showcase example of §3: rho_l = 4228 kg/m^3.
        let rho_l = locking_density(AL_2024.density, imp.eps_l);
        assert!((rho_l - 4228.0).abs() < 0.5, "rho_l = {rho_l}");
    }
}
