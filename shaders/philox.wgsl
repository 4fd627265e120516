// philox.wgsl: Philox4x32-10 with 16-bit limbs (WGSL has no u64), twin of
// src/sampling/philox.rs.

fn mulhilo(a: u32, b: u32) -> vec2<u32> {
    let a0 = a & 0xFFFFu;
    let a1 = a >> 16u;
    let b0 = b & 0xFFFFu;
    let b1 = b >> 16u;
    let p00 = a0 * b0;
    let p01 = a0 * b1;
    let p10 = a1 * b0;
    let p11 = a1 * b1;
    let mid = (p00 >> 16u) + (p01 & 0xFFFFu) + (p10 & 0xFFFFu);
    return vec2<u32>(p11 + (p01 >> 16u) + (p10 >> 16u) + (mid >> 16u), a * b);
}

fn philox_round(c: vec4<u32>, k: vec2<u32>) -> vec4<u32> {
    let m0 = mulhilo(PHILOX_M0, c.x);
    let m1 = mulhilo(PHILOX_M1, c.z);
    return vec4<u32>(m1.x ^ c.y ^ k.x, m1.y, m0.x ^ c.w ^ k.y, m0.y);
}

fn philox4x32_10(ctr: vec4<u32>, key: vec2<u32>) -> vec4<u32> {
    let w = vec2<u32>(PHILOX_W0, PHILOX_W1);
    var c = philox_round(ctr, key);
    var k = key + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    c = philox_round(c, k);
    k = k + w;
    return philox_round(c, k);
}

fn needs_refine(w: u32) -> bool {
    return (w & 0x7FFFFFFFu) < REFINE_BELOW;
}

fn is_upper(w: u32) -> bool {
    return (w >> 31u) != 0u;
}

// The tail mass in (0, 1/2] of word w, refined by w2 when needs_refine(w).
fn tail_mass(w: u32, w2: u32) -> f32 {
    let m = w & 0x7FFFFFFFu;
    if m >= REFINE_BELOW {
        return mul(f32(m >> 8u), TWO_M24) + mul(f32(((m & 0xFFu) << 1u) | 1u), TWO_M33);
    }
    let low = mul(f32(w2 >> 8u), TWO_M56) + mul(f32(((w2 & 0xFFu) << 1u) | 1u), TWO_M65);
    return mul(f32(m), TWO_M32) + low;
}
