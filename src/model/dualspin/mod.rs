//! The dual-spin spacecraft with a flexible, dissipative bearing bushing (first seed paper).

pub mod charts;
pub mod energy_sink;
pub mod eom;
pub mod history;
pub mod inputs;
pub mod linear;
pub mod sim;
