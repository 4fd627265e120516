// coning.wgsl: one coning trajectory per invocation: the exact dual-spin model (design/dualspin.md
// §3) in f32, fixed-step Lawson RK4 (§7b) or classical RK4, and the measurement protocol of §6 at every grid sample. Twin of
// src/kernels/coning/mod.rs: the same functions in the same order, the same operations in each.
// The record layouts (IN_*, R_*) and flag bits (F_*) are generated from
// src/kernels/coning/layout.rs.
//
// Each dispatch takes at most P.budget steps per trajectory (lavapipe's loop limiter allows
// ~65k loop iterations per invocation; this kernel has one loop, the step loop), keeping the whole
// progress in the record, so the results do not depend on how the run is cut into dispatches.

struct Params {
    zero: u32,
    count: u32,
    budget: u32,
    pad0: u32,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> inputs: array<u32>;
@group(0) @binding(2) var<storage, read_write> records: array<u32>;
@group(0) @binding(3) var<storage, read_write> pending: atomic<u32>;

// An opaque copy of a sum (XOR with the runtime zero), so that no compiler can simplify the
// compensated sums algebraically; the Rust twin is the identity.
fn fence(x: f32) -> f32 {
    return bitcast<f32>(bitcast<u32>(x) ^ P.zero);
}

fn canon(x: f32) -> u32 {
    let b = bitcast<u32>(x);
    return select(b, 0x7FC00000u, (b & 0x7FFFFFFFu) > 0x7F800000u);
}

fn add3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.x + b.x, a.y + b.y, a.z + b.z);
}

fn scale3(s: f32, a: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(mul(s, a.x), mul(s, a.y), mul(s, a.z));
}

fn mad3(s: f32, a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(mad(s, a.x, b.x), mad(s, a.y, b.y), mad(s, a.z, b.z));
}

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return mad(a.z, b.z, mad(a.y, b.y, mul(a.x, b.x)));
}

fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        mul(a.y, b.z) - mul(a.z, b.y),
        mul(a.z, b.x) - mul(a.x, b.z),
        mul(a.x, b.y) - mul(a.y, b.x),
    );
}

// Eqs. 2-4: the paper's groups, plus gamma = M a b / J (§2).
struct Groups32 {
    alpha: f32,
    beta1: f32,
    beta2: f32,
    gamma: f32,
    rho: f32,
    r: f32,
    sigma: f32,
    eta: f32,
}

// The realization of §2: a = b = 1/2, M = 4 gamma (exact products; gamma = 0 gives M = 0).
struct Model {
    a1: f32,
    a2: f32,
    b2: f32,
    db: f32,
    m: f32,
    a: f32,
    b: f32,
    r: f32,
    rr: f32,
    sigma: f32,
    eta: f32,
    rho: f32,
}

fn model(g: Groups32) -> Model {
    // §2, with M a² = M b² = gamma: A2 = 1 - beta2 - 2 gamma, B2 = beta2 - 2 gamma.
    let g2 = 2.0 * g.gamma;
    let b2 = g.beta2 - g2;
    var md: Model;
    md.a1 = g.alpha - g.beta1;
    md.a2 = (1.0 - g.beta2) - g2;
    md.b2 = b2;
    md.db = g.beta1 - b2;
    md.m = 4.0 * g.gamma;
    md.a = 0.5;
    md.b = 0.5;
    md.r = g.r;
    md.rr = 1.0 - g.r;
    md.sigma = g.sigma;
    md.eta = g.eta;
    md.rho = g.rho;
    return md;
}

// Eq. 17: IA v, the platform's central inertia.
fn inertia_a(md: Model, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(mul(md.a1, v.x), mul(md.a2, v.y), mul(md.a2, v.z));
}

// §3 step 5: IB v = B2 v + (B1 - B2)(v . d1) d1, the rotor's central inertia.
fn inertia_b(md: Model, v: vec3<f32>, d1: vec3<f32>) -> vec3<f32> {
    return mad3(mul(md.db, dot3(v, d1)), d1, scale3(md.b2, v));
}

// The upper triangle of the symmetric mass matrix.
struct Sym5 {
    m00: f32, m01: f32, m02: f32, m03: f32, m04: f32,
    m11: f32, m12: f32, m13: f32, m14: f32,
    m22: f32, m23: f32, m24: f32,
    m33: f32, m34: f32,
    m44: f32,
}

// Gaussian elimination without pivoting: the loops of the Rust twin unrolled, in their order
// (k, then rows i > k, then columns j > k; back substitution k = 4..0, j increasing).
fn solve5(a: Sym5, f: array<f32, 5>) -> array<f32, 5> {
    let m00 = a.m00;
    let m01 = a.m01;
    let m02 = a.m02;
    let m03 = a.m03;
    let m04 = a.m04;
    let m10 = a.m01;
    var m11 = a.m11;
    var m12 = a.m12;
    var m13 = a.m13;
    var m14 = a.m14;
    let m20 = a.m02;
    var m21 = a.m12;
    var m22 = a.m22;
    var m23 = a.m23;
    var m24 = a.m24;
    let m30 = a.m03;
    var m31 = a.m13;
    var m32 = a.m23;
    var m33 = a.m33;
    var m34 = a.m34;
    let m40 = a.m04;
    var m41 = a.m14;
    var m42 = a.m24;
    var m43 = a.m34;
    var m44 = a.m44;
    let f0 = f[0];
    var f1 = f[1];
    var f2 = f[2];
    var f3 = f[3];
    var f4 = f[4];
    let inv0 = rcp(m00);
    let l10 = mul(m10, inv0);
    m11 = m11 - mul(l10, m01);
    m12 = m12 - mul(l10, m02);
    m13 = m13 - mul(l10, m03);
    m14 = m14 - mul(l10, m04);
    f1 = f1 - mul(l10, f0);
    let l20 = mul(m20, inv0);
    m21 = m21 - mul(l20, m01);
    m22 = m22 - mul(l20, m02);
    m23 = m23 - mul(l20, m03);
    m24 = m24 - mul(l20, m04);
    f2 = f2 - mul(l20, f0);
    let l30 = mul(m30, inv0);
    m31 = m31 - mul(l30, m01);
    m32 = m32 - mul(l30, m02);
    m33 = m33 - mul(l30, m03);
    m34 = m34 - mul(l30, m04);
    f3 = f3 - mul(l30, f0);
    let l40 = mul(m40, inv0);
    m41 = m41 - mul(l40, m01);
    m42 = m42 - mul(l40, m02);
    m43 = m43 - mul(l40, m03);
    m44 = m44 - mul(l40, m04);
    f4 = f4 - mul(l40, f0);
    let inv1 = rcp(m11);
    let l21 = mul(m21, inv1);
    m22 = m22 - mul(l21, m12);
    m23 = m23 - mul(l21, m13);
    m24 = m24 - mul(l21, m14);
    f2 = f2 - mul(l21, f1);
    let l31 = mul(m31, inv1);
    m32 = m32 - mul(l31, m12);
    m33 = m33 - mul(l31, m13);
    m34 = m34 - mul(l31, m14);
    f3 = f3 - mul(l31, f1);
    let l41 = mul(m41, inv1);
    m42 = m42 - mul(l41, m12);
    m43 = m43 - mul(l41, m13);
    m44 = m44 - mul(l41, m14);
    f4 = f4 - mul(l41, f1);
    let inv2 = rcp(m22);
    let l32 = mul(m32, inv2);
    m33 = m33 - mul(l32, m23);
    m34 = m34 - mul(l32, m24);
    f3 = f3 - mul(l32, f2);
    let l42 = mul(m42, inv2);
    m43 = m43 - mul(l42, m23);
    m44 = m44 - mul(l42, m24);
    f4 = f4 - mul(l42, f2);
    let inv3 = rcp(m33);
    let l43 = mul(m43, inv3);
    m44 = m44 - mul(l43, m34);
    f4 = f4 - mul(l43, f3);
    let inv4 = rcp(m44);
    let s4 = f4;
    let u4 = mul(s4, inv4);
    var s3 = f3;
    s3 = s3 - mul(m34, u4);
    let u3 = mul(s3, inv3);
    var s2 = f2;
    s2 = s2 - mul(m23, u3);
    s2 = s2 - mul(m24, u4);
    let u2 = mul(s2, inv2);
    var s1 = f1;
    s1 = s1 - mul(m12, u2);
    s1 = s1 - mul(m13, u3);
    s1 = s1 - mul(m14, u4);
    let u1 = mul(s1, inv1);
    var s0 = f0;
    s0 = s0 - mul(m01, u1);
    s0 = s0 - mul(m02, u2);
    s0 = s0 - mul(m03, u3);
    s0 = s0 - mul(m04, u4);
    let u0 = mul(s0, inv0);
    return array<f32, 5>(u0, u1, u2, u3, u4);
}

fn rhs(md: Model, x: array<f32, 7>) -> array<f32, 7> {
    // §7: the state holds du1 = u1 - rho.
    let u1 = md.rho + x[2];
    let u2 = x[3];
    let u3 = x[4];
    let u4 = x[5];
    let u5 = x[6];
    let sc2 = sincos_e(x[0]);
    let sc3 = sincos_e(x[1]);
    let s2 = sc2.x;
    let c2 = sc2.y;
    let s3 = sc3.x;
    let c3 = sc3.y;
    // Step 1: bushing axes and angular velocities.
    let d1 = vec3<f32>(mul(c2, c3), s3, -mul(s2, c3));
    let d3 = vec3<f32>(s2, 0.0, c2);
    let wa = vec3<f32>(u1, u2, u3);
    let wc = vec3<f32>(u1 + md.r, u2, u3);
    let wd = vec3<f32>(mad(u5, s2, wc.x), wc.y + u4, mad(u5, c2, wc.z));
    let wb = mad3(md.rr, d1, wd);
    // Step 3: partial velocities of the reduced mass.
    let bd1 = scale3(md.b, d1);
    let v0 = vec3<f32>(0.0, -bd1.z, bd1.y);
    let v3 = vec3<f32>(bd1.z, 0.0, -bd1.x);
    let v1 = vec3<f32>(v3.x, 0.0, v3.z - md.a);
    let v2 = vec3<f32>(-bd1.y, md.a + bd1.x, 0.0);
    let v4 = scale3(md.b, cross3(d3, d1));
    // Step 4: the accelerations with every u' = 0.
    let al_a = vec3<f32>(0.0, -mul(md.r, u3), mul(md.r, u2));
    let al_d = mad3(u4, vec3<f32>(-wc.z, 0.0, wc.x), scale3(u5, cross3(wd, d3)));
    let al_b = mad3(md.rr, cross3(wd, d1), al_d);
    let acc_a = vec3<f32>(-mad(u3, u3, mul(u2, u2)), mul(wc.x, u2), mul(wc.x, u3));
    let acc_b = add3(cross3(al_d, d1), cross3(wd, cross3(wd, d1)));
    let acc = mad3(md.a, acc_a, scale3(md.b, acc_b));
    // Step 5: inertia torques.
    let t_a = add3(inertia_a(md, al_a), cross3(wa, inertia_a(md, wa)));
    let t_b = add3(inertia_b(md, al_b, d1), cross3(wb, inertia_b(md, wb, d1)));
    // Step 6: IB applied to the rotor partials c1, c2, c3 and d3.
    let g0 = vec3<f32>(mad(mul(md.db, d1.x), d1.x, md.b2), mul(mul(md.db, d1.x), d1.y), mul(mul(md.db, d1.x), d1.z));
    let g1 = vec3<f32>(mul(mul(md.db, d1.y), d1.x), mad(mul(md.db, d1.y), d1.y, md.b2), mul(mul(md.db, d1.y), d1.z));
    let g2 = vec3<f32>(mul(mul(md.db, d1.z), d1.x), mul(mul(md.db, d1.z), d1.y), mad(mul(md.db, d1.z), d1.z, md.b2));
    let g4 = inertia_b(md, d3, d1);
    let m = md.m;
    var mm: Sym5;
    mm.m00 = mad(m, dot3(v0, v0), md.a1 + g0.x);
    mm.m01 = mad(m, dot3(v0, v1), g1.x);
    mm.m02 = mad(m, dot3(v0, v2), g2.x);
    mm.m03 = mad(m, dot3(v0, v3), g1.x);
    mm.m04 = mad(m, dot3(v0, v4), g4.x);
    mm.m11 = mad(m, dot3(v1, v1), md.a2 + g1.y);
    mm.m12 = mad(m, dot3(v1, v2), g2.y);
    mm.m13 = mad(m, dot3(v1, v3), g1.y);
    mm.m14 = mad(m, dot3(v1, v4), g4.y);
    mm.m22 = mad(m, dot3(v2, v2), md.a2 + g2.z);
    mm.m23 = mad(m, dot3(v2, v3), g1.z);
    mm.m24 = mad(m, dot3(v2, v4), g4.z);
    mm.m33 = mad(m, dot3(v3, v3), g1.y);
    mm.m34 = mad(m, dot3(v3, v4), g4.y);
    mm.m44 = mad(m, dot3(v4, v4), dot3(d3, g4));
    let f = array<f32, 5>(
        -mad(m, dot3(v0, acc), t_a.x + t_b.x),
        -mad(m, dot3(v1, acc), t_a.y + t_b.y),
        -mad(m, dot3(v2, acc), t_a.z + t_b.z),
        // Eq. 21: the bushing's restoring and damping moment in the bending rows.
        -mad(md.sigma, x[0], mul(md.eta, u4)) - mad(m, dot3(v3, acc), t_b.y),
        -mad(md.sigma, x[1], mul(md.eta, u5)) - mad(m, dot3(v4, acc), dot3(d3, t_b)),
    );
    // Step 7.
    let du = solve5(mm, f);
    return array<f32, 7>(u4, u5, du[0], du[1], du[2], du[3], du[4]);
}

fn axpy7(a: f32, x: array<f32, 7>, y: array<f32, 7>) -> array<f32, 7> {
    return array<f32, 7>(
        mad(a, x[0], y[0]),
        mad(a, x[1], y[1]),
        mad(a, x[2], y[2]),
        mad(a, x[3], y[3]),
        mad(a, x[4], y[4]),
        mad(a, x[5], y[5]),
        mad(a, x[6], y[6]),
    );
}

// y + d with Kahan compensation c: returns (y, c).
fn kahan(y: f32, d: f32, c: f32) -> vec2<f32> {
    let e = fence(d + c);
    let t = fence(y + e);
    return vec2<f32>(t, fence(e - fence(t - y)));
}

struct Step {
    y: array<f32, 7>,
    c: array<f32, 7>,
}

// One component of the RK4 update: h/6 (((k1 + 2 k2) + 2 k3) + k4), added with compensation.
fn rk4_comb(h6: f32, k1: f32, k2: f32, k3: f32, k4: f32, y: f32, c: f32) -> vec2<f32> {
    let d = mul(h6, mad(2.0, k3, mad(2.0, k2, k1)) + k4);
    return kahan(y, d, c);
}

fn rk4_step(md: Model, y: array<f32, 7>, c: array<f32, 7>, h2: f32, h: f32, h6: f32) -> Step {
    let k1 = rhs(md, y);
    let k2 = rhs(md, axpy7(h2, k1, y));
    let k3 = rhs(md, axpy7(h2, k2, y));
    let k4 = rhs(md, axpy7(h, k3, y));
    let r0 = rk4_comb(h6, k1[0], k2[0], k3[0], k4[0], y[0], c[0]);
    let r1 = rk4_comb(h6, k1[1], k2[1], k3[1], k4[1], y[1], c[1]);
    let r2 = rk4_comb(h6, k1[2], k2[2], k3[2], k4[2], y[2], c[2]);
    let r3 = rk4_comb(h6, k1[3], k2[3], k3[3], k4[3], y[3], c[3]);
    let r4 = rk4_comb(h6, k1[4], k2[4], k3[4], k4[4], y[4], c[4]);
    let r5 = rk4_comb(h6, k1[5], k2[5], k3[5], k4[5], y[5], c[5]);
    let r6 = rk4_comb(h6, k1[6], k2[6], k3[6], k4[6], y[6], c[6]);
    var st: Step;
    st.y = array<f32, 7>(r0.x, r1.x, r2.x, r3.x, r4.x, r5.x, r6.x);
    st.c = array<f32, 7>(r0.y, r1.y, r2.y, r3.y, r4.y, r5.y, r6.y);
    return st;
}

// (lw, raw phase, tiny) of a sample; w is scaled by a power of two first.
struct Obs {
    lw: f32,
    raw: f32,
    tiny: bool,
}

fn observe(u2: f32, u3: f32, y0: f32) -> Obs {
    let a2 = abs(u2);
    let a3 = abs(u3);
    let big = select(a2, a3, a3 > a2);
    let eb = clamp(bitcast<u32>(big) >> 23u, 1u, 253u);
    let scale = bitcast<f32>((254u - eb) << 23u);
    let x2 = mul(u2, scale);
    let x3 = mul(u3, scale);
    let r2 = mad(x2, x2, mul(x3, x3));
    let e = f32(i32(eb) - 127);
    var t = mad(e, LN2_HI, -y0);
    t = mad(e, LN2_LO, t);
    var o: Obs;
    o.lw = mad(0.5, ln_e(r2), t);
    o.raw = atan2_e(x3, x2);
    o.tiny = eb < 27u;
    return o;
}

struct Input {
    groups: Groups32,
    h2: f32,
    h: f32,
    h6: f32,
    substeps: u32,
    k_last: u32,
    k1_pre: u32,
    centre: u32,
    y0: f32,
    y_init: array<f32, 7>,
    integrator: u32,
}

struct Trajectory {
    flags: u32,
    k: u32,
    sub: u32,
    y: array<f32, 7>,
    c: array<f32, 7>,
    prev_raw: f32,
    turns: i32,
    lw_prev: f32,
    maxb2: f32,
    k_stop: u32,
    k1: u32,
    kb_end: u32,
    k_cross: u32,
    lw_c0: f32,
    lw_c1: f32,
    lw_first: f32,
    phi_first: f32,
    sums: array<vec2<f32>, 4>,
    y_stop: array<f32, 7>,
    steps: u32,
}

fn unwrap(s: ptr<function, Trajectory>, raw: f32) -> f32 {
    let d = raw - (*s).prev_raw;
    (*s).turns = (*s).turns - select(0, 1, d >= PI) + select(0, 1, d <= -PI);
    (*s).prev_raw = raw;
    return mad(TAU, f32((*s).turns), raw);
}

fn dd_add(hl: vec2<f32>, x: f32) -> vec2<f32> {
    let s = fence(hl.x + x);
    let bb = fence(s - hl.x);
    let err = fence(hl.x - fence(s - bb)) + fence(x - bb);
    let t = fence(hl.y + err);
    let hi = fence(s + t);
    return vec2<f32>(hi, t - fence(hi - s));
}

fn accumulate(s: ptr<function, Trajectory>, k: u32, centre: u32, lw: f32, phi: f32) {
    if k == (*s).k1 {
        (*s).lw_first = lw;
        (*s).phi_first = phi;
    }
    let j = f32(i32(k) - i32(centre));
    (*s).sums[0] = dd_add((*s).sums[0], lw);
    (*s).sums[1] = dd_add((*s).sums[1], mul(j, lw));
    (*s).sums[2] = dd_add((*s).sums[2], phi);
    (*s).sums[3] = dd_add((*s).sums[3], mul(j, phi));
}

fn inf32(i: u32) -> f32 {
    return bitcast<f32>(inputs[i]);
}

// Lawson's integrating-factor RK4 (design/dualspin.md §7b): the linear part L of the right-hand
// side at the steady spin is advanced exactly, through the increment matrices
// A = phi1(hL) L and B = phi1(hL/2) L of the input (e^{hL} = I + h A, e^{hL/2} = I + h/2 B),
// and RK4 runs on the rest N(y) = f(y) - L y. Matrices are read from the input record, row by
// row, in straight-line code (no loop the driver's loop limiter would count).

// Row of 7 of the matrix at input word m, times x: a chain of mads from the first column.
fn row7(m: u32, x: array<f32, 7>) -> f32 {
    var acc = mul(inf32(m), x[0]);
    acc = mad(inf32(m + 1u), x[1], acc);
    acc = mad(inf32(m + 2u), x[2], acc);
    acc = mad(inf32(m + 3u), x[3], acc);
    acc = mad(inf32(m + 4u), x[4], acc);
    acc = mad(inf32(m + 5u), x[5], acc);
    acc = mad(inf32(m + 6u), x[6], acc);
    return acc;
}

fn matvec7(m: u32, x: array<f32, 7>) -> array<f32, 7> {
    return array<f32, 7>(
        row7(m, x),
        row7(m + 7u, x),
        row7(m + 14u, x),
        row7(m + 21u, x),
        row7(m + 28u, x),
        row7(m + 35u, x),
        row7(m + 42u, x),
    );
}

fn add7(a: array<f32, 7>, b: array<f32, 7>) -> array<f32, 7> {
    return array<f32, 7>(a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3], a[4] + b[4], a[5] + b[5], a[6] + b[6]);
}

// N(x) = f(x) - L x.
fn nonlinear(md: Model, lin: u32, x: array<f32, 7>) -> array<f32, 7> {
    let f = rhs(md, x);
    let l = matvec7(lin, x);
    return array<f32, 7>(f[0] - l[0], f[1] - l[1], f[2] - l[2], f[3] - l[3], f[4] - l[4], f[5] - l[5], f[6] - l[6]);
}

// One component of the update h A y + h/6 (((k1 + h A k1) + 2 (s + h/2 B s)) + k4), s = k2 + k3,
// added with compensation.
fn lawson_comb(h2: f32, h: f32, h6: f32, ay: f32, k1: f32, ak1: f32, s: f32, bs: f32, k4: f32, y: f32, c: f32) -> vec2<f32> {
    let t1 = mad(h, ak1, k1);
    let t2 = mad(h2, bs, s);
    let d = mad(h, ay, mul(h6, mad(2.0, t2, t1) + k4));
    return kahan(y, d, c);
}

fn lawson_step(md: Model, b: u32, y: array<f32, 7>, c: array<f32, 7>, h2: f32, h: f32, h6: f32) -> Step {
    let lin = b + IN_LIN;
    let inc = b + IN_INC;
    let half = b + IN_HALF;
    let ay = matvec7(inc, y);
    let k1 = nonlinear(md, lin, y);
    let z = axpy7(h2, k1, y);
    let k2 = nonlinear(md, lin, axpy7(h2, matvec7(half, z), z));
    let k3 = nonlinear(md, lin, axpy7(h2, add7(matvec7(half, y), k2), y));
    let k4 = nonlinear(md, lin, axpy7(h, add7(ay, axpy7(h2, matvec7(half, k3), k3)), y));
    let s = add7(k2, k3);
    let ak1 = matvec7(inc, k1);
    let bs = matvec7(half, s);
    let r0 = lawson_comb(h2, h, h6, ay[0], k1[0], ak1[0], s[0], bs[0], k4[0], y[0], c[0]);
    let r1 = lawson_comb(h2, h, h6, ay[1], k1[1], ak1[1], s[1], bs[1], k4[1], y[1], c[1]);
    let r2 = lawson_comb(h2, h, h6, ay[2], k1[2], ak1[2], s[2], bs[2], k4[2], y[2], c[2]);
    let r3 = lawson_comb(h2, h, h6, ay[3], k1[3], ak1[3], s[3], bs[3], k4[3], y[3], c[3]);
    let r4 = lawson_comb(h2, h, h6, ay[4], k1[4], ak1[4], s[4], bs[4], k4[4], y[4], c[4]);
    let r5 = lawson_comb(h2, h, h6, ay[5], k1[5], ak1[5], s[5], bs[5], k4[5], y[5], c[5]);
    let r6 = lawson_comb(h2, h, h6, ay[6], k1[6], ak1[6], s[6], bs[6], k4[6], y[6], c[6]);
    var st: Step;
    st.y = array<f32, 7>(r0.x, r1.x, r2.x, r3.x, r4.x, r5.x, r6.x);
    st.c = array<f32, 7>(r0.y, r1.y, r2.y, r3.y, r4.y, r5.y, r6.y);
    return st;
}

fn load_input(idx: u32) -> Input {
    let b = idx * IN_WORDS;
    var inp: Input;
    inp.groups.alpha = inf32(b + IN_GROUPS);
    inp.groups.beta1 = inf32(b + IN_GROUPS + 1u);
    inp.groups.beta2 = inf32(b + IN_GROUPS + 2u);
    inp.groups.gamma = inf32(b + IN_GROUPS + 3u);
    inp.groups.rho = inf32(b + IN_GROUPS + 4u);
    inp.groups.r = inf32(b + IN_GROUPS + 5u);
    inp.groups.sigma = inf32(b + IN_GROUPS + 6u);
    inp.groups.eta = inf32(b + IN_GROUPS + 7u);
    inp.h2 = inf32(b + IN_H2);
    inp.h = inf32(b + IN_H);
    inp.h6 = inf32(b + IN_H6);
    inp.substeps = inputs[b + IN_SUBSTEPS];
    inp.k_last = inputs[b + IN_K_LAST];
    inp.k1_pre = inputs[b + IN_K1_PRE];
    inp.centre = inputs[b + IN_CENTRE];
    inp.y0 = inf32(b + IN_Y0);
    inp.y_init = array<f32, 7>(
        inf32(b + IN_Y_INIT),
        inf32(b + IN_Y_INIT + 1u),
        inf32(b + IN_Y_INIT + 2u),
        inf32(b + IN_Y_INIT + 3u),
        inf32(b + IN_Y_INIT + 4u),
        inf32(b + IN_Y_INIT + 5u),
        inf32(b + IN_Y_INIT + 6u),
    );
    inp.integrator = inputs[b + IN_INTEGRATOR];
    return inp;
}

fn recf32(i: u32) -> f32 {
    return bitcast<f32>(records[i]);
}

fn load_trajectory(idx: u32) -> Trajectory {
    let b = idx * R_WORDS;
    var s: Trajectory;
    s.flags = records[b + R_FLAGS];
    s.k = records[b + R_K];
    s.sub = records[b + R_SUB];
    s.y = array<f32, 7>(
        recf32(b + R_Y),
        recf32(b + R_Y + 1u),
        recf32(b + R_Y + 2u),
        recf32(b + R_Y + 3u),
        recf32(b + R_Y + 4u),
        recf32(b + R_Y + 5u),
        recf32(b + R_Y + 6u),
    );
    s.c = array<f32, 7>(
        recf32(b + R_C),
        recf32(b + R_C + 1u),
        recf32(b + R_C + 2u),
        recf32(b + R_C + 3u),
        recf32(b + R_C + 4u),
        recf32(b + R_C + 5u),
        recf32(b + R_C + 6u),
    );
    s.prev_raw = recf32(b + R_PREV_RAW);
    s.turns = bitcast<i32>(records[b + R_TURNS]);
    s.lw_prev = recf32(b + R_LW_PREV);
    s.maxb2 = recf32(b + R_MAXB2);
    s.k_stop = records[b + R_K_STOP];
    s.k1 = records[b + R_K1];
    s.kb_end = records[b + R_KB_END];
    s.k_cross = records[b + R_K_CROSS];
    s.lw_c0 = recf32(b + R_LW_C0);
    s.lw_c1 = recf32(b + R_LW_C1);
    s.lw_first = recf32(b + R_LW_FIRST);
    s.phi_first = recf32(b + R_PHI_FIRST);
    s.sums = array<vec2<f32>, 4>(
        vec2<f32>(recf32(b + R_SUMS), recf32(b + R_SUMS + 1u)),
        vec2<f32>(recf32(b + R_SUMS + 2u), recf32(b + R_SUMS + 3u)),
        vec2<f32>(recf32(b + R_SUMS + 4u), recf32(b + R_SUMS + 5u)),
        vec2<f32>(recf32(b + R_SUMS + 6u), recf32(b + R_SUMS + 7u)),
    );
    s.y_stop = array<f32, 7>(
        recf32(b + R_Y_STOP),
        recf32(b + R_Y_STOP + 1u),
        recf32(b + R_Y_STOP + 2u),
        recf32(b + R_Y_STOP + 3u),
        recf32(b + R_Y_STOP + 4u),
        recf32(b + R_Y_STOP + 5u),
        recf32(b + R_Y_STOP + 6u),
    );
    s.steps = records[b + R_STEPS];
    return s;
}

fn store_trajectory(idx: u32, s: Trajectory) {
    let b = idx * R_WORDS;
    records[b + R_FLAGS] = s.flags;
    records[b + R_K] = s.k;
    records[b + R_SUB] = s.sub;
    records[b + R_Y] = canon(s.y[0]);
    records[b + R_C] = canon(s.c[0]);
    records[b + R_Y_STOP] = canon(s.y_stop[0]);
    records[b + R_Y + 1u] = canon(s.y[1]);
    records[b + R_C + 1u] = canon(s.c[1]);
    records[b + R_Y_STOP + 1u] = canon(s.y_stop[1]);
    records[b + R_Y + 2u] = canon(s.y[2]);
    records[b + R_C + 2u] = canon(s.c[2]);
    records[b + R_Y_STOP + 2u] = canon(s.y_stop[2]);
    records[b + R_Y + 3u] = canon(s.y[3]);
    records[b + R_C + 3u] = canon(s.c[3]);
    records[b + R_Y_STOP + 3u] = canon(s.y_stop[3]);
    records[b + R_Y + 4u] = canon(s.y[4]);
    records[b + R_C + 4u] = canon(s.c[4]);
    records[b + R_Y_STOP + 4u] = canon(s.y_stop[4]);
    records[b + R_Y + 5u] = canon(s.y[5]);
    records[b + R_C + 5u] = canon(s.c[5]);
    records[b + R_Y_STOP + 5u] = canon(s.y_stop[5]);
    records[b + R_Y + 6u] = canon(s.y[6]);
    records[b + R_C + 6u] = canon(s.c[6]);
    records[b + R_Y_STOP + 6u] = canon(s.y_stop[6]);
    records[b + R_PREV_RAW] = canon(s.prev_raw);
    records[b + R_TURNS] = bitcast<u32>(s.turns);
    records[b + R_LW_PREV] = canon(s.lw_prev);
    records[b + R_MAXB2] = canon(s.maxb2);
    records[b + R_K_STOP] = s.k_stop;
    records[b + R_K1] = s.k1;
    records[b + R_KB_END] = s.kb_end;
    records[b + R_K_CROSS] = s.k_cross;
    records[b + R_LW_C0] = canon(s.lw_c0);
    records[b + R_LW_C1] = canon(s.lw_c1);
    records[b + R_LW_FIRST] = canon(s.lw_first);
    records[b + R_PHI_FIRST] = canon(s.phi_first);
    records[b + R_SUMS] = canon(s.sums[0].x);
    records[b + R_SUMS + 1u] = canon(s.sums[0].y);
    records[b + R_SUMS + 2u] = canon(s.sums[1].x);
    records[b + R_SUMS + 3u] = canon(s.sums[1].y);
    records[b + R_SUMS + 4u] = canon(s.sums[2].x);
    records[b + R_SUMS + 5u] = canon(s.sums[2].y);
    records[b + R_SUMS + 6u] = canon(s.sums[3].x);
    records[b + R_SUMS + 7u] = canon(s.sums[3].y);
    records[b + R_STEPS] = s.steps;
}

fn bend2(y: array<f32, 7>) -> f32 {
    return mad(y[1], y[1], mul(y[0], y[0]));
}

fn begin(inp: Input, s: ptr<function, Trajectory>) -> vec2<f32> {
    // Eqs. 25-26 at tau = 0, as the host rounded them.
    (*s).y = inp.y_init;
    (*s).c = array<f32, 7>(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    (*s).k = 0u;
    (*s).sub = 0u;
    let o = observe((*s).y[3], (*s).y[4], inp.y0);
    (*s).prev_raw = o.raw;
    (*s).turns = 0;
    return vec2<f32>(o.lw, o.raw);
}

fn window_start(k: u32) -> u32 {
    return (2u * k + 4u) / 5u;
}

fn stop(inp: Input, s: ptr<function, Trajectory>) {
    (*s).k_stop = (*s).k;
    (*s).y_stop = (*s).y;
    (*s).flags = (*s).flags | F_STOPPED;
    let k1 = window_start((*s).k);
    if k1 < inp.k1_pre {
        (*s).k1 = k1;
        (*s).kb_end = min(inp.k1_pre - 1u, (*s).k);
        (*s).flags = (*s).flags | F_RESTARTED;
        begin(inp, s);
    } else {
        (*s).flags = (*s).flags | F_DONE;
    }
}

fn init(inp: Input, s: ptr<function, Trajectory>) {
    (*s).flags = F_INIT;
    (*s).k1 = inp.k1_pre;
    let o = begin(inp, s);
    (*s).lw_prev = o.x;
    (*s).maxb2 = bend2((*s).y);
    if inp.k1_pre == 0u {
        accumulate(s, 0u, inp.centre, o.x, o.y);
    }
    if inp.k_last == 0u {
        stop(inp, s);
    }
}

fn sample_a(inp: Input, s: ptr<function, Trajectory>) {
    let y = (*s).y;
    if !(finite(y[0]) && finite(y[1]) && finite(y[2]) && finite(y[3]) && finite(y[4])
        && finite(y[5]) && finite(y[6])) {
        (*s).k_stop = (*s).k;
        (*s).y_stop = y;
        (*s).flags = (*s).flags | F_DIVERGED | F_STOPPED | F_DONE;
        return;
    }
    let o = observe(y[3], y[4], inp.y0);
    let phi = unwrap(s, o.raw);
    let b2 = bend2(y);
    (*s).maxb2 = select((*s).maxb2, b2, b2 > (*s).maxb2);
    if o.tiny {
        (*s).flags = (*s).flags | F_TINY;
    }
    if ((*s).flags & F_CROSSED) == 0u && (o.lw <= -1.0 || o.lw >= 1.0) {
        (*s).flags = (*s).flags | F_CROSSED;
        (*s).k_cross = (*s).k;
        (*s).lw_c0 = (*s).lw_prev;
        (*s).lw_c1 = o.lw;
    }
    (*s).lw_prev = o.lw;
    if (*s).k >= inp.k1_pre {
        accumulate(s, (*s).k, inp.centre, o.lw, phi);
    }
    let grew = o.lw >= 2.0;
    if grew {
        (*s).flags = (*s).flags | F_GREW;
    }
    if grew || (*s).k >= inp.k_last {
        stop(inp, s);
    }
}

fn sample_b(inp: Input, s: ptr<function, Trajectory>) {
    let o = observe((*s).y[3], (*s).y[4], inp.y0);
    let phi = unwrap(s, o.raw);
    if (*s).k >= (*s).k1 {
        accumulate(s, (*s).k, inp.centre, o.lw, phi);
    }
    if (*s).k >= (*s).kb_end {
        (*s).flags = (*s).flags | F_DONE;
    }
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let idx = gid.x + gid.y * nwg.x * 64u;
    if idx >= P.count {
        return;
    }
    var s = load_trajectory(idx);
    if (s.flags & F_DONE) != 0u {
        return;
    }
    let inp = load_input(idx);
    let md = model(inp.groups);
    if (s.flags & F_INIT) == 0u {
        init(inp, &s);
    }
    for (var i = 0u; i < P.budget; i++) {
        if (s.flags & F_DONE) != 0u {
            break;
        }
        var st: Step;
        if inp.integrator == LAWSON {
            st = lawson_step(md, idx * IN_WORDS, s.y, s.c, inp.h2, inp.h, inp.h6);
        } else {
            st = rk4_step(md, s.y, s.c, inp.h2, inp.h, inp.h6);
        }
        s.y = st.y;
        s.c = st.c;
        s.steps = s.steps + 1u;
        s.sub = s.sub + 1u;
        if s.sub >= inp.substeps {
            s.sub = 0u;
            s.k = s.k + 1u;
            if (s.flags & F_STOPPED) == 0u {
                sample_a(inp, &s);
            } else {
                sample_b(inp, &s);
            }
        }
    }
    store_trajectory(idx, s);
    if (s.flags & F_DONE) == 0u {
        atomicStore(&pending, 1u);
    }
}
