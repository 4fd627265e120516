//! Assembly of WGSL modules: the generated constant table, the prelude, then the kernel.

/// The prelude shared by every kernel.
pub const PRELUDE: &str = include_str!("../shaders/prelude.wgsl");

/// Constants (exact hex floats from `exact::consts` and `sampling::dist`) + prelude + `kernel`.
pub fn module(kernel: &str) -> String {
    let mut s = crate::exact::wgsl_constants();
    for (name, v) in crate::sampling::dist::wgsl_constants() {
        s.push_str(&format!("const {name}: f32 = {};\n", crate::exact::hex_f32(v)));
    }
    s.push_str(PRELUDE);
    s.push_str(kernel);
    s
}
