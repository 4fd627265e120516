//! Counter-based sampling: Philox4x32-10 words and their inverse-CDF transforms.

pub mod dist;
pub mod philox;
pub mod special;
