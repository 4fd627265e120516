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

/// Constants (exact hex floats from `exact::consts` and `sampling::dist`) + prelude + `kernel`.
pub fn module(kernel: &str) -> String {
    let mut s = crate::exact::wgsl_constants();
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

/// Every kernel module of the project, assembled exactly as its kernel assembles it (for the
/// static checks; each `shaders/<name>.wgsl` must appear here).
pub fn all_modules() -> Vec<(&'static str, String)> {
    let mut pen = crate::kernels::penetration::wgsl_constants();
    pen.push_str(include_str!("../shaders/penetration.wgsl"));
    vec![
        (
            "energy_sink",
            dualspin_module(include_str!("../shaders/energy_sink.wgsl")),
        ),
        ("penetration", module(&pen)),
        ("cubic", crate::kernels::cubic::module_source()),
        (
            "coning",
            crate::kernels::TrajectoryKernel::shader_source(&crate::kernels::coning::ConingKernel),
        ),
    ]
}
