//! Assembly of WGSL modules: the generated constant table, the prelude, then the kernel.

/// The prelude shared by every kernel.
pub const PRELUDE: &str = include_str!("../shaders/prelude.wgsl");

/// The dual-spin groups and energy-sink functions shared by the `energy_sink` and `cubic`
/// kernels (WGSL has no imports, so modules are assembled from parts).
pub const DUALSPIN_GROUPS: &str = include_str!("../shaders/dualspin_groups.wgsl");

/// A dual-spin kernel module: constants, prelude, the shared groups functions, `kernel`.
pub fn dualspin_module(kernel: &str) -> String {
    let mut s = String::from(DUALSPIN_GROUPS);
    s.push_str(kernel);
    module(&s)
}

/// The Philox constants of the generated table, by WGSL name (`sampling` sits above `exact`,
/// so its constants join the table here).
pub const PHILOX_CONSTANTS: [(&str, u32); 4] = [
    ("PHILOX_M0", crate::sampling::philox::M0),
    ("PHILOX_M1", crate::sampling::philox::M1),
    ("PHILOX_W0", crate::sampling::philox::W0),
    ("PHILOX_W1", crate::sampling::philox::W1),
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
    s.push_str(PRELUDE);
    s.push_str(kernel);
    s
}
