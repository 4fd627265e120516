//! The constant table of the exact op set, the single source for Rust and WGSL.
//!
//! WGSL literals that are not exactly representable may round either way, and naga folds
//! constant expressions in f64, so every non-trivial f32 constant is written once here and
//! emitted into the shader prelude as an exact hex-float literal.

/// Lower clamp of `exp`: below it the result would leave the normal range and is 0.
pub const EXP_X_MIN: f32 = -87.3;
/// Upper clamp of `exp`: above it the result is +inf.
pub const EXP_X_MAX: f32 = 88.72;
/// log2(e).
pub const LOG2_E: f32 = std::f64::consts::LOG2_E as f32;
/// High part of ln 2 with 9 trailing zero bits, so `k * LN2_HI` is exact for |k| < 512.
pub const LN2_HI: f32 = f32::from_bits(0x3F31_7200);
/// ln 2 - LN2_HI.
pub const LN2_LO: f32 = (std::f64::consts::LN_2 - 0.693_145_751_953_125) as f32;
/// Taylor coefficients 1/n! of exp for n = 3..7 (|r| <= ln2/2: truncation below 0.1 ulp).
pub const EXP_P3: f32 = (1.0 / 6.0) as f32;
pub const EXP_P4: f32 = (1.0 / 24.0) as f32;
pub const EXP_P5: f32 = (1.0 / 120.0) as f32;
pub const EXP_P6: f32 = (1.0 / 720.0) as f32;
pub const EXP_P7: f32 = (1.0 / 5040.0) as f32;
/// 2^24, to scale subnormal arguments of `ln` into the normal range.
pub const TWO_P24: f32 = 16_777_216.0;
/// 2^16, to build an index above 2^24 from its two halves.
pub const TWO_P16: f32 = 65_536.0;
/// Bits of the largest mantissa kept unfolded by `ln` (sqrt 2 rounded down).
pub const SQRT2_BITS: u32 = 0x3FB5_04F3;
/// `ln(1 + f) = f + f^2 Q(f)` for the folded mantissa, `f` in [sqrt(1/2) - 1, sqrt(2) - 1]:
/// coefficients of `Q` (degree 8), a Chebyshev fit rounded to f32 (`tools/fit_polynomials.py`);
/// `ln` is then within 0.9 ulp on the mantissa range, with no division.
pub const LN_Q: [f32; 9] = [
    -4.9999997e-1,
    3.333333e-1,
    -2.500078e-1,
    2.0001234e-1,
    -1.6626646e-1,
    1.4204855e-1,
    -1.3127555e-1,
    1.2722673e-1,
    -7.673641e-2,
];
/// 2/pi, for the quadrant of `sincos`.
pub const TWO_OVER_PI: f32 = std::f64::consts::FRAC_2_PI as f32;
/// 2^31, where a float-to-i32 conversion saturates (the quadrant of `sincos`).
pub const I32_LIMIT: f32 = 2_147_483_648.0;
/// pi/2 in three parts with trailing zero bits (Cody-Waite reduction).
pub const PIO2_1: f32 = f32::from_bits(0x3FC9_0000);
pub const PIO2_2: f32 = f32::from_bits(0x39FD_A000);
pub const PIO2_3: f32 = (std::f64::consts::FRAC_PI_2 - 1.5703125 - 4.837_512_969_970_703e-4) as f32;
/// Taylor coefficients of sin (odd) and cos (even) on |r| <= pi/4.
pub const SIN_P3: f32 = (-1.0 / 6.0) as f32;
pub const SIN_P5: f32 = (1.0 / 120.0) as f32;
pub const SIN_P7: f32 = (-1.0 / 5040.0) as f32;
pub const SIN_P9: f32 = (1.0 / 362_880.0) as f32;
pub const COS_P4: f32 = (1.0 / 24.0) as f32;
pub const COS_P6: f32 = (-1.0 / 720.0) as f32;
pub const COS_P8: f32 = (1.0 / 40_320.0) as f32;
pub const COS_P10: f32 = (-1.0 / 3_628_800.0) as f32;
/// tan(pi/8), the reduction threshold of `atan2`.
pub const TAN_PI_8: f32 = 0.414_213_56;
/// Minimax coefficients of atan on |t| <= tan(pi/8) (Cephes atanf).
pub const ATAN_P3: f32 = -3.333_295e-1;
pub const ATAN_P5: f32 = 1.997_771_1e-1;
pub const ATAN_P7: f32 = -1.387_768_6e-1;
pub const ATAN_P9: f32 = 8.053_744_5e-2;
pub const FRAC_PI_4: f32 = std::f32::consts::FRAC_PI_4;
pub const FRAC_PI_2: f32 = std::f32::consts::FRAC_PI_2;
pub const PI: f32 = std::f32::consts::PI;
/// 2 pi.
pub const TAU: f32 = std::f32::consts::TAU;
/// Smallest normal f32 (the subnormal threshold of `ln`).
pub const F32_MIN_POSITIVE: f32 = f32::MIN_POSITIVE;
/// 2^-24, 2^-32, 2^-33, 2^-56, 2^-65: the scales of the tail mass of a Philox word
/// (`sampling::philox::tail_mass`).
pub const TWO_M24: f32 = 5.960_464_5e-8;
pub const TWO_M32: f32 = 2.328_306_4e-10;
pub const TWO_M33: f32 = 1.164_153_2e-10;
pub const TWO_M56: f32 = 1.387_778_8e-17;
pub const TWO_M65: f32 = 2.710_505_4e-20;

/// Every f32 constant that a shader may use, by its WGSL name.
pub const CONSTANTS: &[(&str, f32)] = &[
    ("EXP_X_MIN", EXP_X_MIN),
    ("EXP_X_MAX", EXP_X_MAX),
    ("LOG2_E", LOG2_E),
    ("LN2_HI", LN2_HI),
    ("LN2_LO", LN2_LO),
    ("EXP_P3", EXP_P3),
    ("EXP_P4", EXP_P4),
    ("EXP_P5", EXP_P5),
    ("EXP_P6", EXP_P6),
    ("EXP_P7", EXP_P7),
    ("TWO_P24", TWO_P24),
    ("TWO_P16", TWO_P16),
    ("LN_Q0", LN_Q[0]),
    ("LN_Q1", LN_Q[1]),
    ("LN_Q2", LN_Q[2]),
    ("LN_Q3", LN_Q[3]),
    ("LN_Q4", LN_Q[4]),
    ("LN_Q5", LN_Q[5]),
    ("LN_Q6", LN_Q[6]),
    ("LN_Q7", LN_Q[7]),
    ("LN_Q8", LN_Q[8]),
    ("TWO_OVER_PI", TWO_OVER_PI),
    ("PIO2_1", PIO2_1),
    ("PIO2_2", PIO2_2),
    ("PIO2_3", PIO2_3),
    ("SIN_P3", SIN_P3),
    ("SIN_P5", SIN_P5),
    ("SIN_P7", SIN_P7),
    ("SIN_P9", SIN_P9),
    ("COS_P4", COS_P4),
    ("COS_P6", COS_P6),
    ("COS_P8", COS_P8),
    ("COS_P10", COS_P10),
    ("TAN_PI_8", TAN_PI_8),
    ("ATAN_P3", ATAN_P3),
    ("ATAN_P5", ATAN_P5),
    ("ATAN_P7", ATAN_P7),
    ("ATAN_P9", ATAN_P9),
    ("FRAC_PI_4", FRAC_PI_4),
    ("FRAC_PI_2", FRAC_PI_2),
    ("PI", PI),
    ("TAU", TAU),
    ("TWO_M24", TWO_M24),
    ("TWO_M32", TWO_M32),
    ("TWO_M33", TWO_M33),
    ("TWO_M56", TWO_M56),
    ("TWO_M65", TWO_M65),
    ("F32_MIN_POSITIVE", F32_MIN_POSITIVE),
];

/// The u32 constants of the op set (bit tricks), by WGSL name.
pub const U32_CONSTANTS: &[(&str, u32)] = &[("SQRT2_BITS", SQRT2_BITS)];

/// Exact WGSL hex-float literal of a finite f32 (normal numbers and zero).
pub fn hex_f32(x: f32) -> String {
    let b = x.to_bits();
    let sign = if b >> 31 == 1 { "-" } else { "" };
    if x == 0.0 {
        return format!("{sign}0.0f");
    }
    let e = ((b >> 23) & 0xff) as i32;
    let m = b & 0x7f_ffff;
    assert!(
        e != 0 && e != 255,
        "hex_f32: constant {x} is not a normal number"
    );
    format!("{sign}0x1.{:06x}p{}f", m << 1, e - 127)
}

/// WGSL `const` declarations of every table entry, prepended to each shader.
pub fn wgsl_constants() -> String {
    let mut s = String::from("// Generated from src/exact/consts.rs: exact bit patterns.\n");
    for (name, v) in CONSTANTS {
        s.push_str(&format!("const {name}: f32 = {};\n", hex_f32(*v)));
    }
    for (name, v) in U32_CONSTANTS {
        s.push_str(&format!("const {name}: u32 = 0x{v:08x}u;\n"));
    }
    s
}
