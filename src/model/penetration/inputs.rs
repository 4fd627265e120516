//! The f64 model's inputs from the slot-ordered values of a study or cases file (the kernel's
//! order, `kernels::penetration::INPUT_NAMES`). G is optional (slot 11; default E/3).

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
