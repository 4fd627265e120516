// exact.wgsl: the exact op set, twin of src/exact/mod.rs. The first part of every module, after
// the generated constant table (src/shaders.rs assembles it with philox.wgsl, dist.wgsl and
// common.wgsl: WGSL has no imports).
//
// Rules (a test enforces them): no fma, float division, sqrt, exp, log, sin, cos, pow,
// inverseSqrt, dot, mix or f16; every product that feeds an addition goes through mul(), whose
// XOR with the runtime zero P.zero is a contraction barrier no compiler can see through;
// constants come from the generated table (exact hex floats) above this file.
// Each kernel declares `struct Params` with a `zero: u32` field, bound as `P`.

fn mul(a: f32, b: f32) -> f32 {
    return bitcast<f32>(bitcast<u32>(a * b) ^ P.zero);
}

fn mad(a: f32, b: f32, c: f32) -> f32 {
    return mul(a, b) + c;
}

fn rcp(b: f32) -> f32 {
    let ab = abs(b);
    var y = bitcast<f32>(0x7EF311C3u - bitcast<u32>(ab));
    var e = mad(-ab, y, 1.0);
    y = mad(y, e, y);
    e = mad(-ab, y, 1.0);
    y = mad(y, e, y);
    e = mad(-ab, y, 1.0);
    y = mad(y, e, y);
    return select(y, -y, b < 0.0);
}

fn div(a: f32, b: f32) -> f32 {
    let y = rcp(b);
    let q = mul(a, y);
    let r = mad(-b, q, a);
    return mad(r, y, q);
}

fn f32_nan() -> f32 {
    return bitcast<f32>(0x7FC00000u ^ P.zero);
}

fn f32_inf() -> f32 {
    return bitcast<f32>(0x7F800000u ^ P.zero);
}

fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7FFFFFFFu) > 0x7F800000u;
}

// Neither infinite nor NaN, on the bits (GPU compilers may assume that no float is either).
fn finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7F800000u) != 0x7F800000u;
}

// Zero or an f32 normal number, on the bits (a GPU may flush subnormals in comparisons).
fn normal_or_zero(x: f32) -> bool {
    let b = bitcast<u32>(x);
    let e = b & 0x7F800000u;
    return e != 0x7F800000u && (e != 0u || (b & 0x7FFFFFFFu) == 0u);
}

// NaN as the one bit pattern 0x7fc00000: drivers disagree on the sign and payload of NaNs.
fn canonical(x: f32) -> f32 {
    return select(x, f32_nan(), is_nan(x));
}

fn sqrt_e(x: f32) -> f32 {
    var y = bitcast<f32>(0x5F3759DFu - (bitcast<u32>(x) >> 1u));
    let hx = 0.5 * x;
    // Three Newton steps, unrolled (constant loops count against lavapipe's loop budget).
    var t = mul(hx, y);
    var e = mad(-t, y, 1.5);
    y = mul(y, e);
    t = mul(hx, y);
    e = mad(-t, y, 1.5);
    y = mul(y, e);
    t = mul(hx, y);
    e = mad(-t, y, 1.5);
    y = mul(y, e);
    let s = mul(x, y);
    let h = 0.5 * y;
    let r = mad(-s, s, x);
    var root = mad(r, h, s);
    root = select(root, 0.0, x == 0.0);
    root = select(root, f32_inf(), x == f32_inf());
    return select(root, f32_nan(), x < 0.0);
}

fn pow2i(k: f32) -> f32 {
    return bitcast<f32>(u32(i32(k) + 127) << 23u);
}

fn exp_e(x: f32) -> f32 {
    let xc = clamp(x, EXP_X_MIN, EXP_X_MAX);
    let k = floor(mad(xc, LOG2_E, 0.5));
    var r = mad(-k, LN2_HI, xc);
    r = mad(-k, LN2_LO, r);
    var p = EXP_P7;
    p = mad(p, r, EXP_P6);
    p = mad(p, r, EXP_P5);
    p = mad(p, r, EXP_P4);
    p = mad(p, r, EXP_P3);
    p = mad(p, r, 0.5);
    p = mad(p, r, 1.0);
    p = mad(p, r, 1.0);
    let k1 = floor(0.5 * k);
    let k2 = k - k1;
    var y = mul(mul(p, pow2i(k1)), pow2i(k2));
    y = select(y, 0.0, x < EXP_X_MIN);
    y = select(y, f32_inf(), x > EXP_X_MAX);
    return select(y, f32_nan(), is_nan(x));
}

fn ln_e(x: f32) -> f32 {
    let tiny = x < F32_MIN_POSITIVE;
    let xs = select(x, mul(x, TWO_P24), tiny);
    let bits = bitcast<u32>(xs);
    var e = f32(i32(bits >> 23u) - 127);
    let m_bits = (bits & 0x007FFFFFu) | 0x3F800000u;
    let big = m_bits > SQRT2_BITS;
    let m = bitcast<f32>(select(m_bits, m_bits - 0x00800000u, big));
    e = e + select(0.0, 1.0, big);
    e = e - select(0.0, 24.0, tiny);
    let f = m - 1.0;
    var q = LN_Q8;
    q = mad(q, f, LN_Q7);
    q = mad(q, f, LN_Q6);
    q = mad(q, f, LN_Q5);
    q = mad(q, f, LN_Q4);
    q = mad(q, f, LN_Q3);
    q = mad(q, f, LN_Q2);
    q = mad(q, f, LN_Q1);
    q = mad(q, f, LN_Q0);
    let lnm = mad(mul(f, f), q, f);
    var y = mad(e, LN2_HI, mad(e, LN2_LO, lnm));
    y = select(y, -f32_inf(), x == 0.0);
    y = select(y, f32_inf(), x == f32_inf());
    return select(y, f32_nan(), x < 0.0 || is_nan(x));
}

fn sincos_e(x: f32) -> vec2<f32> {
    let k = floor(mad(x, TWO_OVER_PI, 0.5));
    var r = mad(-k, PIO2_1, x);
    r = mad(-k, PIO2_2, r);
    r = mad(-k, PIO2_3, r);
    let r2 = mul(r, r);
    var sp = SIN_P9;
    sp = mad(sp, r2, SIN_P7);
    sp = mad(sp, r2, SIN_P5);
    sp = mad(sp, r2, SIN_P3);
    let s = mad(mul(sp, r2), r, r);
    var cp = COS_P10;
    cp = mad(cp, r2, COS_P8);
    cp = mad(cp, r2, COS_P6);
    cp = mad(cp, r2, COS_P4);
    cp = mad(cp, r2, -0.5);
    let c = mad(cp, r2, 1.0);
    let q = i32(k) & 3;
    let sn = select(select(select(-c, -s, q == 2), c, q == 1), s, q == 0);
    let cs = select(select(select(s, -c, q == 2), -s, q == 1), c, q == 0);
    return vec2<f32>(sn, cs);
}

fn atan2_e(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    let ay = abs(y);
    let swap = ay > ax;
    let num = select(ay, ax, swap);
    let den = select(ax, ay, swap);
    let t = div(num, select(den, 1.0, den == 0.0));
    let shift = t > TAN_PI_8;
    let tr = select(t, div(t - 1.0, t + 1.0), shift);
    let t2 = mul(tr, tr);
    var p = ATAN_P9;
    p = mad(p, t2, ATAN_P7);
    p = mad(p, t2, ATAN_P5);
    p = mad(p, t2, ATAN_P3);
    var a = mad(mul(p, t2), tr, tr);
    a = select(a, a + FRAC_PI_4, shift);
    a = select(a, FRAC_PI_2 - a, swap);
    a = select(a, PI - a, x < 0.0);
    return select(a, -a, y < 0.0);
}
