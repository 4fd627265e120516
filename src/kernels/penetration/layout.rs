//! What the two twins of the penetration kernel share besides their code: the record (the inputs
//! in slot order, then [`OUTPUT_NAMES`], then one flag word of [`flags`]), the invalid-input
//! rules, the option codes of the uniform, the loop counts, and the f32 constants that the WGSL
//! module receives as exact hex floats ([`wgsl_constants`], [`module_source`]).

use crate::exact::hex_f32;

/// Input slots without the optional shear modulus.
pub const N_BASE_INPUTS: usize = 11;
/// Input slots with the optional shear modulus `G` (slot 11).
pub const MAX_INPUTS: usize = 12;
/// Input names in slot order; `G` is optional.
pub const INPUT_NAMES: [&str; MAX_INPUTS] = [
    "D", "rho_p", "rho", "Y", "E", "Et", "C0", "S", "C0p", "Sp", "V", "G",
];
/// Input units in slot order.
pub const INPUT_UNITS: [&str; MAX_INPUTS] = [
    "m", "kg/m^3", "kg/m^3", "Pa", "Pa", "Pa", "m/s", "-", "m/s", "-", "m/s", "Pa",
];

/// Output names, in record order after the inputs (the flag word follows them).
pub const OUTPUT_NAMES: [&str; 11] = [
    "u_p",
    "eps_l",
    "rho_l",
    "B1",
    "B2",
    "p_s",
    "mu",
    "v0",
    "q_t",
    "q_t_over_D",
    "shallow_stop",
];
/// Output units, in record order.
pub const OUTPUT_UNITS: [&str; 11] = [
    "m/s", "-", "kg/m^3", "-", "-", "Pa", "-", "m/s", "m", "-", "-",
];
/// Output words after the inputs: the 11 outputs and the flag word.
pub const N_OUTPUTS: usize = 12;

/// Flag bits of the last word of a record.
pub mod flags {
    /// Limit state: `q_t > h` (penetration deeper than the plate thickness; only with `h > 0`).
    pub const DEPTH_EXCEEDS_H: u32 = 1 << 0;
    /// Perforation proxy: `q_t > perforation_factor * h` (only with a factor > 0).
    pub const PERFORATION: u32 = 1 << 1;
    /// Spall proxy: `q_t > spall_factor * h` (only with a factor > 0).
    pub const SPALL: u32 = 1 << 2;
    /// Informational: the sphere stops within the shallow phase (`q_t < D/2`).
    pub const SHALLOW_STOP: u32 = 1 << 3;
    /// First invalid-input bit; rule `i` of [`super::INVALID_RULES`] is bit `INVALID_SHIFT + i`.
    pub const INVALID_SHIFT: u32 = 8;
    /// All invalid-input bits.
    pub const INVALID_MASK: u32 = ((1 << super::INVALID_RULES.len()) - 1) << INVALID_SHIFT;
}

/// The rules whose violation makes a sample meaningless (bit `flags::INVALID_SHIFT + i`); the
/// first twelve are the input slots (a finite value with the stated sign), as in the f64 model's
/// validation, and every failing slot sets its bit. Rule 12 is checked only when the slots pass,
/// rule 13 only when rules 0-12 pass, so no flag depends on arithmetic with NaN or inf.
pub const INVALID_RULES: [&str; 14] = [
    "D > 0",
    "rho_p > 0",
    "rho > 0",
    "Y > 0",
    "E > 0",
    "Et >= 0",
    "C0 > 0",
    "S > 0",
    "C0p > 0",
    "Sp > 0",
    "V > 0",
    "G > 0",
    "eps_l < 1 (the Hugoniot locking state; possible only with S < 1)",
    "results finite in f32 (input magnitudes overflow; check units)",
];
/// Bit index (after `INVALID_SHIFT`) of the locking-strain rule.
pub(super) const RULE_EPS: u32 = 12;
/// Bit index (after `INVALID_SHIFT`) of the finite-results rule.
pub(super) const RULE_FINITE: u32 = 13;

/// Locking-mode codes of the uniform.
pub const LOCK_IMPEDANCE: u32 = 0;
pub const LOCK_RIGID: u32 = 1;
pub const LOCK_SPHERE: u32 = 2;
pub const LOCK_INCOMPRESSIBLE: u32 = 3;
pub const LOCK_GIVEN: u32 = 4;
/// Force-model codes of the uniform.
pub const FORCE_PROJECTED: u32 = 0;
pub const FORCE_COSINE: u32 = 1;

/// RK4 steps over `zeta` in `[0, 1]` of the cosine shallow phase: a power of two, so that
/// `h = 1/N` and every `zeta = h * step` are exact. f32 rounding, not truncation (~1e-11),
/// dominates at this count.
pub const COSINE_RK4_STEPS: u32 = 256;
const _: () = assert!(
    consts::PEN_COSINE_H * COSINE_RK4_STEPS as f32 == 1.0,
    "PEN_COSINE_H must be 1/COSINE_RK4_STEPS"
);
/// Largest number of bisection halvings (the loop stops when the midpoint hits an end point,
/// after ~25 halvings unless the root is tiny).
pub const BISECTION_STEPS: u32 = 64;
/// Newton steps of the `sphere` locking cubic (quadratic convergence from `min(V/C0, 1)`).
pub const SPHERE_NEWTON_STEPS: u32 = 8;

/// Kernel-specific f32 constants, emitted into the WGSL module as exact hex floats by
/// [`wgsl_constants`] (the global table `exact::consts` is not touched).
pub mod consts {
    /// 1/8! and 1/9!, the top coefficients of `expm1` (1/3! .. 1/7! come from `exact::consts`).
    pub const PEN_INV_FACT8: f32 = (1.0 / 40_320.0) as f32;
    pub const PEN_INV_FACT9: f32 = (1.0 / 362_880.0) as f32;
    /// pi^2/6 = Li2(1).
    pub const PEN_PI2_6: f32 = (std::f64::consts::PI * std::f64::consts::PI / 6.0) as f32;
    /// 1/3, 2/3, 4/3, 4/9 and 1/6.
    pub const PEN_THIRD: f32 = (1.0 / 3.0) as f32;
    pub const PEN_TWO_THIRDS: f32 = (2.0 / 3.0) as f32;
    pub const PEN_FOUR_THIRDS: f32 = (4.0 / 3.0) as f32;
    pub const PEN_FOUR_NINTHS: f32 = (4.0 / 9.0) as f32;
    pub const PEN_SIXTH: f32 = (1.0 / 6.0) as f32;
    /// 2^-90, 2^90 and 2^-30: `cbrt` scales arguments below 2^-90 by 2^90 and its result
    /// by 2^-30 (exact).
    pub const PEN_TWO_M90: f32 = f32::from_bits(0x1280_0000);
    pub const PEN_TWO_P90: f32 = f32::from_bits(0x6C80_0000);
    pub const PEN_TWO_M30: f32 = f32::from_bits(0x3080_0000);
    /// Step `h = 1/COSINE_RK4_STEPS` of the cosine shallow phase (2^-8, exact).
    pub const PEN_COSINE_H: f32 = f32::from_bits(0x3B80_0000);

    /// Li2 power-series coefficients 1/n^2, n = 1..=20 (f32: the tail after 20 terms is below
    /// 1e-8 of Li2(x) for x <= 1/2).
    pub const PEN_LI2_C: [f32; 20] = {
        let mut c = [0.0f32; 20];
        let mut n = 0;
        while n < 20 {
            let k = (n + 1) as f64;
            c[n] = (1.0 / (k * k)) as f32;
            n += 1;
        }
        c
    };

    /// Coefficients `2/(4n^2 - 1)`, n = 1..=20, of the series of `j(1; mu)` in
    /// `x = mu/(1 + mu)` ([`super::super::j_one`]); after 20 terms the tail is below 1e-8 of `j` for
    /// `x <= 1/2`.
    pub const PEN_J1_C: [f32; 20] = {
        let mut c = [0.0f32; 20];
        let mut n = 0;
        while n < 20 {
            let k = (n + 1) as f64;
            c[n] = (2.0 / (4.0 * k * k - 1.0)) as f32;
            n += 1;
        }
        c
    };

    /// 16-point Gauss-Legendre rule on [0, 1], nodes in ascending order (computed in 50-digit
    /// arithmetic, rounded once to f64 here and once to f32).
    const GL_X64: [f64; 16] = [
        0.005_299_532_504_175_033,
        0.027_712_488_463_383_71,
        0.067_184_398_806_084_12,
        0.122_297_795_822_498_49,
        0.191_061_877_798_678_11,
        0.270_991_611_171_386_3,
        0.359_198_224_610_370_54,
        0.452_493_745_081_181_3,
        0.547_506_254_918_818_8,
        0.640_801_775_389_629_5,
        0.729_008_388_828_613_7,
        0.808_938_122_201_321_9,
        0.877_702_204_177_501_6,
        0.932_815_601_193_915_8,
        0.972_287_511_536_616_3,
        0.994_700_467_495_825,
    ];
    const GL_W64: [f64; 8] = [
        0.013_576_229_705_877_048,
        0.031_126_761_969_323_947,
        0.047_579_255_841_246_39,
        0.062_314_485_627_766_94,
        0.074_797_994_408_288_37,
        0.084_578_259_697_501_27,
        0.091_301_707_522_461_79,
        0.094_725_305_227_534_25,
    ];
    /// The Gauss-Legendre nodes on [0, 1] in f32.
    pub const PEN_GL_X: [f32; 16] = {
        let mut a = [0.0f32; 16];
        let mut i = 0;
        while i < 16 {
            a[i] = GL_X64[i] as f32;
            i += 1;
        }
        a
    };
    /// Weights of [`PEN_GL_X`] (symmetric: weight `k` belongs to nodes `k` and `15 - k`).
    pub const PEN_GL_W: [f32; 8] = {
        let mut a = [0.0f32; 8];
        let mut i = 0;
        while i < 8 {
            a[i] = GL_W64[i] as f32;
            i += 1;
        }
        a
    };

    /// Every constant by its WGSL name.
    pub fn table() -> Vec<(String, f32)> {
        let mut t: Vec<(String, f32)> = [
            ("PEN_INV_FACT8", PEN_INV_FACT8),
            ("PEN_INV_FACT9", PEN_INV_FACT9),
            ("PEN_PI2_6", PEN_PI2_6),
            ("PEN_THIRD", PEN_THIRD),
            ("PEN_TWO_THIRDS", PEN_TWO_THIRDS),
            ("PEN_FOUR_THIRDS", PEN_FOUR_THIRDS),
            ("PEN_FOUR_NINTHS", PEN_FOUR_NINTHS),
            ("PEN_SIXTH", PEN_SIXTH),
            ("PEN_TWO_M90", PEN_TWO_M90),
            ("PEN_TWO_P90", PEN_TWO_P90),
            ("PEN_TWO_M30", PEN_TWO_M30),
            ("PEN_COSINE_H", PEN_COSINE_H),
        ]
        .iter()
        .map(|(n, v)| ((*n).to_owned(), *v))
        .collect();
        for (i, c) in PEN_LI2_C.iter().enumerate() {
            t.push((format!("PEN_LI2_C{}", i + 1), *c));
        }
        for (i, c) in PEN_J1_C.iter().enumerate() {
            t.push((format!("PEN_J1_C{}", i + 1), *c));
        }
        for (i, x) in PEN_GL_X.iter().enumerate() {
            t.push((format!("PEN_GL_X{}", i + 1), *x));
        }
        for (i, w) in PEN_GL_W.iter().enumerate() {
            t.push((format!("PEN_GL_W{}", i + 1), *w));
        }
        t
    }
}

/// WGSL `const` declarations of this kernel's constants (exact hex floats).
pub fn wgsl_constants() -> String {
    let mut s =
        String::from("// Generated from src/kernels/penetration/layout.rs: exact bit patterns.\n");
    for (name, v) in consts::table() {
        s.push_str(&format!("const {name}: f32 = {};\n", hex_f32(v)));
    }
    s
}

/// The complete WGSL module of this kernel (as [`crate::kernels::Kernel::shader_source`]).
pub fn module_source() -> String {
    let mut kernel = wgsl_constants();
    kernel.push_str(include_str!("../../../shaders/penetration.wgsl"));
    crate::shaders::module(&kernel)
}
