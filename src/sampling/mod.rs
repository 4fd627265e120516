//! Counter-based sampling: Philox4x32-10 words, the designs that place the samples (Monte
//! Carlo, Latin hypercube, scrambled Sobol'), their inverse-CDF transforms and the Gaussian
//! copula of correlated inputs, and the Nataf transform to and from the standard space.

pub mod copula;
pub mod design;
pub mod dist;
pub mod nataf;
pub mod philox;
pub mod special;
