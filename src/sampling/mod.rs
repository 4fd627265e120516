//! Counter-based sampling: Philox4x32-10 words, their inverse-CDF transforms and the Gaussian
//! copula of correlated inputs.

pub mod copula;
pub mod dist;
pub mod philox;
pub mod special;
