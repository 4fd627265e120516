//! Showcase curves of the penetration model (`tests/data/penetration_cases.md` §1): terminal depth `q_t/D`
//! of a steel sphere (D = 3.175 mm) against impact speed `V` on Al 2024-T3 and Al 6061-T6, for
//! the compressible default, the incompressible theory and the option variants, next to the
//! EMPIRICAL Cour-Palais and Charters-Summers fits (which are not this model).
//!
//! Role: [`curve_points`] evaluates the f64 reference model and returns the values;
//! `report::curves` formats them as a CSV table and an SVG chart. Speeds in m/s.

use super::depth::{charters_summers_p_over_d, cour_palais_p_over_d};
use super::{AddedMass, ForceModel, Inputs, LockingMode, Options, Projectile, Target, evaluate};

/// Sphere diameter of the showcase (m): 1/8 in; `q_t/D` does not depend on it, Cour-Palais does.
pub const SHOWCASE_DIAMETER: f64 = 3.175e-3;

/// The targets of the showcase (`tests/data/penetration_cases.md` §0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alloy {
    /// Al 2024-T3.
    Al2024T3,
    /// Al 6061-T6.
    Al6061T6,
}

impl Alloy {
    /// Both alloys, in table order.
    pub const ALL: [Alloy; 2] = [Alloy::Al2024T3, Alloy::Al6061T6];

    /// Display name.
    pub fn name(self) -> &'static str {
        match self {
            Alloy::Al2024T3 => "Al 2024-T3",
            Alloy::Al6061T6 => "Al 6061-T6",
        }
    }

    /// Material constants of the model.
    pub fn target(self) -> Target {
        match self {
            Alloy::Al2024T3 => Target::AL_2024_T3,
            Alloy::Al6061T6 => Target::AL_6061_T6,
        }
    }

    /// Brinell hardness (-), for the Cour-Palais fit only.
    pub fn brinell(self) -> f64 {
        match self {
            Alloy::Al2024T3 => 120.0,
            Alloy::Al6061T6 => 95.0,
        }
    }
}

/// A model variant of the curves: CSV column suffix, legend label, options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    /// Column suffix in the CSV.
    pub key: &'static str,
    /// Legend label.
    pub label: &'static str,
    /// Model options.
    pub options: Options,
}

const fn variant(
    key: &'static str,
    label: &'static str,
    locking: LockingMode,
    force: ForceModel,
    added_mass: AddedMass,
) -> Variant {
    Variant {
        key,
        label,
        options: Options {
            locking,
            force,
            added_mass,
        },
    }
}

/// The model variants, in column order: the default first, then the incompressible theory,
/// then one option changed at a time.
pub const VARIANTS: [Variant; 6] = [
    variant(
        "compressible",
        "compressible (default)",
        LockingMode::Impedance,
        ForceModel::Projected,
        AddedMass::Included,
    ),
    variant(
        "incompressible",
        "incompressible theory",
        LockingMode::Incompressible,
        ForceModel::Projected,
        AddedMass::Included,
    ),
    variant(
        "no_added_mass",
        "compr., no added mass",
        LockingMode::Impedance,
        ForceModel::Projected,
        AddedMass::Neglected,
    ),
    variant(
        "cosine",
        "compr., cosine force model",
        LockingMode::Impedance,
        ForceModel::Cosine,
        AddedMass::Included,
    ),
    variant(
        "lock_rigid",
        "compr., lock = rigid (u_p = V)",
        LockingMode::Rigid,
        ForceModel::Projected,
        AddedMass::Included,
    ),
    variant(
        "lock_sphere",
        "compr., lock = sphere",
        LockingMode::Sphere,
        ForceModel::Projected,
        AddedMass::Included,
    ),
];

/// One speed of one alloy: the default model's intermediate quantities, `q_t/D` of every
/// variant and the two empirical fits. A model that refuses the input gives NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurvePoint {
    /// The target.
    pub alloy: Alloy,
    /// Impact speed (m/s).
    pub v: f64,
    /// Impedance-match particle velocity (m/s).
    pub u_p: f64,
    /// Locking strain (-).
    pub eps_l: f64,
    /// Locking density (kg/m^3).
    pub rho_l: f64,
    /// `B1` (-).
    pub b1: f64,
    /// `B2` (-).
    pub b2: f64,
    /// Static cavity pressure (Pa).
    pub p_s: f64,
    /// `q_t/D` (-) of each of [`VARIANTS`].
    pub q_over_d: [f64; VARIANTS.len()],
    /// EMPIRICAL Cour-Palais `P/d` (-).
    pub cour_palais: f64,
    /// EMPIRICAL Charters-Summers `P/d` (-).
    pub charters_summers: f64,
}

/// The speeds of the tables of `tests/data/penetration_cases.md` §1 (m/s).
pub fn table_speeds() -> Vec<f64> {
    [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0]
        .iter()
        .map(|k| k * 1000.0)
        .collect()
}

/// Speeds for smooth curves: 0.5 to 10 km/s in steps of 50 m/s (m/s), each `500 + 50 i`.
pub fn plot_speeds() -> Vec<f64> {
    (0..=190).map(|i| 500.0 + 50.0 * f64::from(i)).collect()
}

/// Evaluate every variant and fit of `alloy` at `speeds` (m/s).
pub fn curve_points(alloy: Alloy, speeds: &[f64]) -> Vec<CurvePoint> {
    let target = alloy.target();
    let projectile = Projectile::steel_sphere(SHOWCASE_DIAMETER);
    let rho_p = Projectile::STEEL_DENSITY;
    speeds
        .iter()
        .map(|&v| {
            let inputs = Inputs {
                projectile,
                target,
                velocity: v,
            };
            let q_over_d = VARIANTS
                .map(|var| evaluate(&inputs, &var.options).map_or(f64::NAN, |o| o.q_t_over_d));
            let def = evaluate(&inputs, &VARIANTS[0].options).ok();
            let field = |f: fn(&super::Outputs) -> f64| def.as_ref().map_or(f64::NAN, f);
            CurvePoint {
                alloy,
                v,
                u_p: field(|o| o.u_p.unwrap_or(f64::NAN)),
                eps_l: field(|o| o.eps_l),
                rho_l: field(|o| o.rho_l),
                b1: field(|o| o.b1),
                b2: field(|o| o.b2),
                p_s: field(|o| o.p_s),
                q_over_d,
                cour_palais: cour_palais_p_over_d(
                    SHOWCASE_DIAMETER,
                    alloy.brinell(),
                    rho_p,
                    target.density,
                    target.youngs_modulus,
                    v,
                ),
                charters_summers: charters_summers_p_over_d(
                    rho_p,
                    target.density,
                    target.youngs_modulus,
                    v,
                ),
            }
        })
        .collect()
}
