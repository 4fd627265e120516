//! The physical models, in f64 where they serve as references and for host-side set-up.

pub mod dualspin;
pub mod margin;
pub mod penetration;
