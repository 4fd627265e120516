// design.wgsl: the sampling designs (Monte Carlo, Latin hypercube, scrambled Sobol'), twin of
// src/sampling/design/mod.rs. The design's table is storage binding 4 of the closed-form
// kernels: a header, four key words per input slot, then 32 direction numbers per slot.

@group(0) @binding(4) var<storage, read> design_table: array<u32>;

struct DesignTail {
    t: f32,
    upper: bool,
}

// Point i of the plain Sobol' sequence whose direction numbers start at design_table[v]: the
// XOR of those at the set bits of the Gray code, over all 32 bits (no divergent loop).
fn sobol_unit(i: u32, v: u32) -> u32 {
    let g = i ^ (i >> 1u);
    var x = 0u;
    for (var k = 0u; k < DESIGN_SOBOL_BITS; k++) {
        x = x ^ (design_table[v + k] & (0u - ((g >> k) & 1u)));
    }
    return x;
}

// Nested uniform scramble: the Laine-Karras permutation on the reversed bits.
fn owen_scramble(x: u32, seed: u32) -> u32 {
    var y = reverseBits(x) + seed;
    y = y ^ (y * 0x6c50b47cu);
    y = y ^ (y * 0xb82f1e52u);
    y = y ^ (y * 0xc7afe638u);
    y = y ^ (y * 0x8d22f6e6u);
    return reverseBits(y);
}

// The side bit and the distance to the nearer end of the binary fraction v.
fn fold(v: u32) -> u32 {
    return v ^ ((0u - (v >> 31u)) >> 1u);
}

fn mix32(x0: u32) -> u32 {
    var x = x0 ^ (x0 >> 16u);
    x = x * 0x7feb352du;
    x = x ^ (x >> 15u);
    x = x * 0x846ca68bu;
    return x ^ (x >> 16u);
}

// Four Feistel rounds on h-bit halves, keyed by design_table[k..k + 4].
fn feistel(x: u32, h: u32, k: u32) -> u32 {
    let mask = (1u << h) - 1u;
    var l = x >> h;
    var r = x & mask;
    for (var round = 0u; round < DESIGN_KEY_WORDS; round++) {
        let f = mix32(r ^ design_table[k + round]) & mask;
        let next = l ^ f;
        l = r;
        r = next;
    }
    return (l << h) | r;
}

// The stratum of sample i < n: the permutation cycle-walked into [0, n) (from i mod n past
// the design).
fn stratum(i: u32, n: u32, h: u32, k: u32) -> u32 {
    var x = feistel(select(i % n, i, i < n), h, k);
    while x >= n {
        x = feistel(x, h, k);
    }
    return x;
}

fn index_f32(s: u32) -> f32 {
    return mul(f32(s >> 16u), TWO_P16) + f32(s & 0xFFFFu);
}

// Stratum s of n with the jitter (t, upper), from the nearer end of the unit interval.
fn stratify(s: u32, n: u32, inv_n: f32, t: f32, upper: bool) -> DesignTail {
    let m = n - 1u - s;
    let lower = s < m;
    let middle = s == m;
    let sp = index_f32(min(s, m));
    let near = sp + t;
    let far = (sp + 1.0) - t;
    let tail = mul(select(far, near, middle || lower != upper), inv_n);
    var side = !lower;
    if middle {
        side = upper;
    }
    return DesignTail(select(tail, 0.5, tail > 0.5), side);
}

// The word that replaces Philox word w of input `slot` of sample i.
fn design_word(i: u32, slot: u32, w: u32) -> u32 {
    if design_table[0] != DESIGN_SOBOL {
        return w;
    }
    let slots = design_table[4];
    let key = design_table[DESIGN_HEADER + DESIGN_KEY_WORDS * slot];
    let v = DESIGN_HEADER + DESIGN_KEY_WORDS * slots + DESIGN_SOBOL_BITS * slot;
    return fold(owen_scramble(sobol_unit(i, v), key));
}

// The tail mass and side of input `slot` of sample i from those of its word.
fn design_tail(i: u32, slot: u32, t: f32, upper: bool) -> DesignTail {
    if design_table[0] != DESIGN_LHS {
        return DesignTail(t, upper);
    }
    let k = DESIGN_HEADER + DESIGN_KEY_WORDS * slot;
    let n = design_table[1];
    let s = stratum(i, n, design_table[2], k);
    return stratify(s, n, bitcast<f32>(design_table[3]), t, upper);
}
