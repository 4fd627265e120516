//! Study inputs of the penetration model: names, units and rules in slot order (the kernel's
//! order, `kernels::penetration::INPUT_NAMES`). G is optional (slot 11; default E/3).

use crate::model::dualspin::inputs::{InputSpec, nonneg, positive, spec};

/// The inputs in slot order; C0p and Sp default to the steel of the cases file.
pub static SPECS: [InputSpec; 12] = [
    spec("D", "m", positive),
    spec("rho_p", "kg/m^3", positive),
    spec("rho", "kg/m^3", positive),
    spec("Y", "Pa", positive),
    spec("E", "Pa", positive),
    spec("Et", "Pa", nonneg),
    spec("C0", "m/s", positive),
    spec("S", "1", positive),
    InputSpec {
        name: "C0p",
        unit: "m/s",
        default: Some(super::Projectile::STEEL_C0),
        check: positive,
    },
    InputSpec {
        name: "Sp",
        unit: "1",
        default: Some(super::Projectile::STEEL_S),
        check: positive,
    },
    spec("V", "m/s", positive),
    spec("G", "Pa", positive),
];

/// Slot of the optional shear modulus.
pub const G_SLOT: usize = 11;

/// The f64 model's inputs from slot-ordered values (11 or 12).
pub fn model_inputs(x: &[f64]) -> super::Inputs {
    super::Inputs {
        projectile: super::Projectile {
            diameter: x[0],
            mass: super::ProjectileMass::Density(x[1]),
            c0: x[8],
            s: x[9],
        },
        target: super::Target {
            density: x[2],
            yield_stress: x[3],
            youngs_modulus: x[4],
            tangent_modulus: x[5],
            shear_modulus: x.get(G_SLOT).copied(),
            c0: x[6],
            s: x[7],
        },
        velocity: x[10],
    }
}
