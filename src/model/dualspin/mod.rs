//! The dual-spin spacecraft with a flexible, dissipative bearing bushing (the first source paper, "Effects of Flexibility in the Bearing Assemblies of Dual-Spin Spacecraft").

pub mod charts;
pub mod energy_sink;
pub mod eom;
pub mod history;
pub mod inputs;
pub mod linear;
pub mod outcome;
pub mod propagator;
pub mod sim;
pub mod table1;

#[cfg(test)]
use eom::Groups;
#[cfg(test)]
#[path = "../../../tests/common/golden.rs"]
mod golden;
