//! Assembly of WGSL modules: the generated constant table, the prelude, then the kernel.

/// The prelude shared by every kernel, in order: the op set and the sampling of inputs (each
/// file is the twin of the Rust file of its stem).
pub const PRELUDE: [&str; 5] = [
    include_str!("../shaders/exact.wgsl"),
    include_str!("../shaders/philox.wgsl"),
    include_str!("../shaders/design.wgsl"),
    include_str!("../shaders/dist.wgsl"),
    include_str!("../shaders/common.wgsl"),
];

/// The integer constants of the sampling (Philox and the designs) in the generated table, by
/// WGSL name (`sampling` sits above `exact`, so its constants join the table here).
pub const PHILOX_CONSTANTS: [(&str, u32); 11] = [
    ("PHILOX_M0", crate::sampling::philox::M0),
    ("PHILOX_M1", crate::sampling::philox::M1),
    ("PHILOX_W0", crate::sampling::philox::W0),
    ("PHILOX_W1", crate::sampling::philox::W1),
    ("REFINE_STREAM", crate::sampling::philox::REFINE_STREAM),
    ("REFINE_BELOW", crate::sampling::philox::REFINE_BELOW),
    ("DESIGN_LHS", crate::sampling::design::DESIGN_LHS),
    ("DESIGN_SOBOL", crate::sampling::design::DESIGN_SOBOL),
    ("DESIGN_HEADER", crate::sampling::design::HEADER as u32),
    (
        "DESIGN_KEY_WORDS",
        crate::sampling::design::KEY_WORDS as u32,
    ),
    (
        "DESIGN_SOBOL_BITS",
        crate::sampling::design::SOBOL_BITS as u32,
    ),
];

/// Constants (exact hex floats from `exact::consts`, Philox's words and `sampling::dist`'s
/// floats) + prelude + `kernel`.
pub fn module(kernel: &str) -> String {
    let mut s = crate::exact::wgsl_constants();
    for (name, v) in PHILOX_CONSTANTS {
        s.push_str(&format!("const {name}: u32 = 0x{v:08x}u;\n"));
    }
    for (name, v) in crate::sampling::dist::wgsl_constants() {
        s.push_str(&format!(
            "const {name}: f32 = {};\n",
            crate::exact::hex_f32(v)
        ));
    }
    for part in PRELUDE {
        s.push_str(part);
    }
    s.push_str(kernel);
    s
}

/// The device reduction's module: the constant table, the op set and `reduce.wgsl` (it samples
/// nothing, so it takes no more of the prelude).
pub fn reduction() -> String {
    use crate::model::margin::{KIND_BELOW, KIND_RATE, RATE_CUTOFF};
    let mut s = crate::exact::wgsl_constants();
    s.push_str(&format!(
        "const KIND_BELOW: u32 = {KIND_BELOW}u;\nconst KIND_RATE: u32 = {KIND_RATE}u;\nconst RATE_CUTOFF_BITS: u32 = 0x{:08x}u;\n",
        RATE_CUTOFF.to_bits()
    ));
    s.push_str(PRELUDE[0]);
    s.push_str(include_str!("../shaders/reduce.wgsl"));
    s
}
