//! Deep penetration of a rigid sphere into a compressible (locking), linearly strain-hardening
//! target: the f64 reference model of `docs/penetration.md` (a reconstruction of the second
//! source paper, "Large Deformation, Deep Penetration Theory for a Compressible
//! Strain-Hardening Target Material").
//!
//! Role: the public entry point [`evaluate`], its inputs, options, outputs and validation
//! ([`InputError`]). The steps follow design §0 and §6 in order: locking state from the Hugoniot
//! ([`hugoniot`], §3), cavity-expansion coefficients `B1`, `B2`, `p_s` ([`cavity`], §4),
//! added mass, shallow and deep phases and the terminal depth `q_t` ([`depth`], §5).
//!
//! This is the oracle an f32 CPU/GPU twin kernel is checked against, so it is written formula
//! by formula; the places where f32 needs care are noted where they occur (the `j(zeta; mu)`
//! cancellation, `Li2` near 1, `log1p`/`expm1`).
//!
//! Units: SI throughout (m, kg/m^3, Pa, m/s). No I/O here; no panics on any input.

pub mod cavity;
pub mod curves;
pub mod depth;
pub mod hugoniot;
pub mod inputs;

use cavity::{Cavity, Strength};
use hugoniot::Hugoniot;
use std::f64::consts::PI;
use std::fmt;

/// How the locking strain `eps_l = 1 - rho/rho_l` is chosen (design §3, §4.6).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum LockingMode {
    /// Planar impedance match of the projectile on the target at first contact (default).
    #[default]
    Impedance,
    /// Target material at the nose moves with the rigid projectile: `u_p = V`.
    Rigid,
    /// The spherical locking shock of a wall moving at `V` obeys the Hugoniot:
    /// `V (1 - S lam^3) = C0 lam`, `u_p = lam^2 V`.
    Sphere,
    /// Incompressible target, `eps_l = 0` (Hill/Goodier limit: `B1 = 1`, `B2 = 3/2`).
    Incompressible,
    /// A locking strain given directly, in `[0, 1)`.
    Given(f64),
}

/// How the cavity pressure acts on the sphere (design §5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ForceModel {
    /// The cavity pressure for `a_dot = q_dot` acts uniformly on the wetted surface; closed form
    /// (§5.1, default).
    #[default]
    Projected,
    /// Each surface element sees the pressure of its own normal velocity (§5.3); the shallow
    /// phase is integrated numerically.
    Cosine,
}

/// Whether the `B1` (acceleration) term of the cavity pressure is kept (design §5.1, §9 item 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AddedMass {
    /// Keep it: it acts as an added mass `mu M` in the deep phase (default).
    #[default]
    Included,
    /// Drop it: `mu = 0`.
    Neglected,
}

/// The modelling choices of one evaluation (design §9: epistemic alternatives).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// Locking-strain choice.
    pub locking: LockingMode,
    /// Force model.
    pub force: ForceModel,
    /// Added mass on or off.
    pub added_mass: AddedMass,
}

/// How the projectile's inertia is specified; a mass is converted with `M = rho_p pi D^3/6`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProjectileMass {
    /// Density `rho_p` (kg/m^3).
    Density(f64),
    /// Mass `M` (kg).
    Mass(f64),
}

/// The rigid spherical projectile (design §1 assumption 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projectile {
    /// Diameter `D` (m).
    pub diameter: f64,
    /// Density or mass.
    pub mass: ProjectileMass,
    /// Hugoniot intercept `C0p` (m/s); used only by the impedance match.
    pub c0: f64,
    /// Hugoniot slope `Sp` (-); used only by the impedance match.
    pub s: f64,
}

impl Projectile {
    /// Steel density (kg/m^3) (`tests/data/penetration_cases.md` §0).
    pub const STEEL_DENSITY: f64 = 7850.0;
    /// Steel Hugoniot intercept (m/s) (304-type stainless, alpha-epsilon transition ignored).
    pub const STEEL_C0: f64 = 4570.0;
    /// Steel Hugoniot slope (-).
    pub const STEEL_S: f64 = 1.49;

    /// The default projectile: a steel sphere of diameter `diameter` (m).
    pub fn steel_sphere(diameter: f64) -> Self {
        Self {
            diameter,
            mass: ProjectileMass::Density(Self::STEEL_DENSITY),
            c0: Self::STEEL_C0,
            s: Self::STEEL_S,
        }
    }

    /// Density `rho_p` (kg/m^3), from the mass if that is what was given.
    pub fn density(&self) -> f64 {
        match self.mass {
            ProjectileMass::Density(rho_p) => rho_p,
            ProjectileMass::Mass(m) => 6.0 * m / (PI * self.diameter.powi(3)),
        }
    }
}

/// The semi-infinite target (design §1-2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// Initial density `rho` (kg/m^3).
    pub density: f64,
    /// Yield stress `Y` (Pa).
    pub yield_stress: f64,
    /// Young's modulus `E` (Pa); sets the default shear modulus.
    pub youngs_modulus: f64,
    /// Linear-hardening tangent modulus `Et` (Pa); 0 is perfectly plastic.
    pub tangent_modulus: f64,
    /// Shear modulus `G` of the locked material (Pa); `None` means `E/3` (nu = 1/2).
    pub shear_modulus: Option<f64>,
    /// Hugoniot intercept `C0` (m/s).
    pub c0: f64,
    /// Hugoniot slope `S` (-).
    pub s: f64,
}

impl Target {
    /// Al 2024-T3 (`tests/data/penetration_cases.md` §0: handbook density, LASL-type Hugoniot, static
    /// tensile yield, Et from a linear fit between yield and ultimate).
    pub const AL_2024_T3: Self = Self {
        density: 2785.0,
        yield_stress: 345.0e6,
        youngs_modulus: 73.1e9,
        tangent_modulus: 0.80e9,
        shear_modulus: None,
        c0: 5328.0,
        s: 1.338,
    };

    /// Al 6061-T6 (`tests/data/penetration_cases.md` §0, same basis as 2024-T3).
    pub const AL_6061_T6: Self = Self {
        density: 2703.0,
        yield_stress: 276.0e6,
        youngs_modulus: 68.9e9,
        tangent_modulus: 0.29e9,
        shear_modulus: None,
        c0: 5350.0,
        s: 1.34,
    };

    /// Shear modulus `G` (Pa): the given one, or `E/3`.
    pub fn shear_modulus(&self) -> f64 {
        self.shear_modulus.unwrap_or(self.youngs_modulus / 3.0)
    }
}

/// Everything one evaluation needs besides the options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    /// The sphere.
    pub projectile: Projectile,
    /// The target.
    pub target: Target,
    /// Normal impact speed `V` (m/s).
    pub velocity: f64,
}

/// Results of one evaluation (design §0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outputs {
    /// Particle velocity that fixed the locking state (m/s); `None` for the `Incompressible`
    /// and `Given` locking modes, which do not use the Hugoniot.
    pub u_p: Option<f64>,
    /// Locking strain `eps_l = 1 - rho/rho_l` (-).
    pub eps_l: f64,
    /// Locking density `rho_l` (kg/m^3).
    pub rho_l: f64,
    /// Acceleration coefficient `B1` of the cavity pressure (-).
    pub b1: f64,
    /// Velocity coefficient `B2` of the cavity pressure (-).
    pub b2: f64,
    /// Static cavity pressure `p_s` (Pa).
    pub p_s: f64,
    /// Added-mass ratio `mu` (-) of the chosen force model; 0 without added mass.
    pub mu: f64,
    /// Speed `v0` (m/s) at the end of the shallow phase, `q = D/2`; 0 if the sphere stops before.
    pub v0: f64,
    /// Terminal depth of the nose `q_t` (m).
    pub q_t: f64,
    /// `q_t/D` (-); independent of `D` in this model.
    pub q_t_over_d: f64,
    /// Whether the sphere stops within the shallow phase.
    pub shallow_stop: bool,
}

/// Why an evaluation was refused. Every message names the field, its value and what is allowed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputError {
    /// An input is NaN or infinite.
    NotFinite {
        /// Field path, e.g. `target.density`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An input that must be strictly positive is not.
    NotPositive {
        /// Field path.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An input that may be zero is negative.
    Negative {
        /// Field path.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// `LockingMode::Given(eps_l)` with `eps_l` outside `[0, 1)`.
    GivenLockingStrain {
        /// The given strain.
        value: f64,
    },
    /// The Hugoniot gives `eps_l >= 1`; possible only with a slope `S < 1` at high speed.
    LockingStrainTooLarge {
        /// The locking mode that produced it.
        mode: LockingMode,
        /// The resulting strain.
        value: f64,
    },
    /// A result is not finite: the inputs' magnitudes overflow or underflow f64 arithmetic.
    Unrepresentable {
        /// Output name.
        quantity: &'static str,
        /// The value obtained.
        value: f64,
    },
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NotFinite { field, value } => {
                write!(f, "{field}: {value}: must be a finite number")
            }
            Self::NotPositive { field, value } => write!(f, "{field}: {value}: must be > 0"),
            Self::Negative { field, value } => write!(f, "{field}: {value}: must be >= 0"),
            Self::GivenLockingStrain { value } => write!(
                f,
                "options.locking: Given({value}): eps_l must be a finite number in [0, 1)"
            ),
            Self::LockingStrainTooLarge { mode, value } => write!(
                f,
                "target.s: the {mode:?} locking state gives eps_l = {value}: must be < 1 \
                 (a Hugoniot slope S < 1 cannot lock at this speed)"
            ),
            Self::Unrepresentable { quantity, value } => write!(
                f,
                "{quantity}: {value}: not representable; the inputs' magnitudes overflow or \
                 underflow f64 arithmetic (check their units)"
            ),
        }
    }
}

impl std::error::Error for InputError {}

/// Evaluate the penetration model (design §0, steps in the order of §6).
///
/// # Errors
///
/// [`InputError`] when an input is not finite or out of range, when the locking strain is not
/// in `[0, 1)`, or when a result overflows.
pub fn evaluate(inputs: &Inputs, options: &Options) -> Result<Outputs, InputError> {
    validate(inputs, options)?;
    let Inputs {
        projectile,
        target,
        velocity: v,
    } = *inputs;
    let rho_p = projectile_density(&projectile)?;

    // §3: locking state (steps 1-2).
    let lock = locking(inputs, rho_p, options.locking)?;
    let rho_l = hugoniot::locking_density(target.density, lock.eps_l);

    // §4.5: cavity-pressure coefficients (steps 3-4).
    let strength = Strength {
        yield_stress: target.yield_stress,
        shear_modulus: target.shear_modulus(),
        tangent_modulus: target.tangent_modulus,
    };
    let cav = Cavity::new(lock.eps_l, &strength);

    // §5: added mass, shallow and deep phases (step 5).
    let mu = depth::added_mass_ratio(
        options.force,
        options.added_mass,
        cav.b1,
        target.density,
        rho_p,
    );
    let resistance = depth::Resistance {
        p_s: cav.p_s,
        k: target.density * cav.b2,
        rho_p,
        mu,
    };
    let pen = depth::penetrate(options.force, &resistance, v);

    let out = Outputs {
        u_p: lock.u_p,
        eps_l: lock.eps_l,
        rho_l,
        b1: cav.b1,
        b2: cav.b2,
        p_s: cav.p_s,
        mu,
        v0: pen.v0,
        q_t: pen.q_t_over_d * projectile.diameter,
        q_t_over_d: pen.q_t_over_d,
        shallow_stop: pen.shallow_stop,
    };
    check_finite(&out)?;
    Ok(out)
}

/// `rho_p` from the projectile's density or mass; a mass converts to a usable density unless
/// `D^3` overflows or underflows.
fn projectile_density(projectile: &Projectile) -> Result<f64, InputError> {
    let rho_p = projectile.density();
    if rho_p.is_finite() && rho_p > 0.0 {
        Ok(rho_p)
    } else {
        Err(InputError::Unrepresentable {
            quantity: "projectile density 6M/(pi D^3)",
            value: rho_p,
        })
    }
}

/// The locking state of design §3 for validated inputs, with `eps_l` checked to lie in `[0, 1)`.
fn locking(
    inputs: &Inputs,
    rho_p: f64,
    mode: LockingMode,
) -> Result<hugoniot::LockingState, InputError> {
    let Inputs {
        projectile: p,
        target: t,
        velocity: v,
    } = *inputs;
    let target = Hugoniot {
        density: t.density,
        c0: t.c0,
        s: t.s,
    };
    let projectile = Hugoniot {
        density: rho_p,
        c0: p.c0,
        s: p.s,
    };
    let lock = hugoniot::locking_state(mode, &target, &projectile, v);
    representable("u_p", lock.u_p.unwrap_or(0.0))?;
    if (0.0..1.0).contains(&lock.eps_l) {
        Ok(lock)
    } else {
        Err(InputError::LockingStrainTooLarge {
            mode,
            value: lock.eps_l,
        })
    }
}

/// Check every input field, in declaration order, and the locking option.
fn validate(inputs: &Inputs, options: &Options) -> Result<(), InputError> {
    let p = &inputs.projectile;
    let t = &inputs.target;
    positive("projectile.diameter", p.diameter)?;
    match p.mass {
        ProjectileMass::Density(rho_p) => positive("projectile.density", rho_p)?,
        ProjectileMass::Mass(m) => positive("projectile.mass", m)?,
    }
    positive("projectile.c0", p.c0)?;
    positive("projectile.s", p.s)?;
    positive("target.density", t.density)?;
    positive("target.yield_stress", t.yield_stress)?;
    positive("target.youngs_modulus", t.youngs_modulus)?;
    non_negative("target.tangent_modulus", t.tangent_modulus)?;
    if let Some(g) = t.shear_modulus {
        positive("target.shear_modulus", g)?;
    }
    positive("target.c0", t.c0)?;
    positive("target.s", t.s)?;
    positive("velocity", inputs.velocity)?;
    match options.locking {
        LockingMode::Given(eps_l) if !(0.0..1.0).contains(&eps_l) => {
            Err(InputError::GivenLockingStrain { value: eps_l })
        }
        _ => Ok(()),
    }
}

/// `value` must be finite and > 0.
fn positive(field: &'static str, value: f64) -> Result<(), InputError> {
    if !value.is_finite() {
        Err(InputError::NotFinite { field, value })
    } else if value <= 0.0 {
        Err(InputError::NotPositive { field, value })
    } else {
        Ok(())
    }
}

/// `value` must be finite and >= 0.
fn non_negative(field: &'static str, value: f64) -> Result<(), InputError> {
    if !value.is_finite() {
        Err(InputError::NotFinite { field, value })
    } else if value < 0.0 {
        Err(InputError::Negative { field, value })
    } else {
        Ok(())
    }
}

/// A result must be finite and >= 0; with valid inputs this fails only for magnitudes that
/// overflow or underflow f64.
fn representable(quantity: &'static str, value: f64) -> Result<(), InputError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(InputError::Unrepresentable { quantity, value })
    }
}

/// Every floating output must be finite.
fn check_finite(out: &Outputs) -> Result<(), InputError> {
    let fields = [
        ("rho_l", out.rho_l),
        ("p_s", out.p_s),
        ("mu", out.mu),
        ("v0", out.v0),
        ("q_t", out.q_t),
    ];
    fields
        .into_iter()
        .try_for_each(|(quantity, value)| representable(quantity, value))
}

#[cfg(test)]
mod tests;
