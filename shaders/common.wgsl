// common.wgsl: the inputs of a sample from its Philox words, twin of src/kernels/common.rs.

// Inputs of sample `index` (lo, hi words) into `x[0..n)`.
fn philox_words(key: vec2<u32>, index_lo: u32, index_hi: u32, block: u32, stream: u32) -> vec4<u32> {
    return philox4x32_10(vec4<u32>(index_lo, index_hi, block, stream), key);
}

// Input `d` of sample (index_lo, index_hi) from the words of its Philox block: the tail mass of
// its word (or of the design's word in its place), refined by the same word of the block in
// the refinement stream when needed, and put in its stratum by a Latin hypercube. For a
// correlated input (d.row != 0), the normal score that `correlated_input` mixes.
fn draw_input(d: Dist, words: vec4<u32>, key: vec2<u32>, index_lo: u32, index_hi: u32, stream: u32) -> f32 {
    let k = d.slot % 4u;
    let w = design_word(index_lo, d.slot, words[k]);
    var w2 = 0u;
    if needs_refine(w) {
        w2 = philox_words(key, index_lo, index_hi, d.slot / 4u, stream | REFINE_STREAM)[k];
    }
    let dt = design_tail(index_lo, d.slot, tail_mass(w, w2), is_upper(w));
    if d.row != 0u {
        return normal_quantile(dt.t, dt.upper);
    }
    return dist_sample(d, dt.t, dt.upper);
}

// Correlated input `d` from the normal scores `z` of its sample: row d.row - 1 of the Cholesky
// factor (records r0, r1 of the copula, after the input descriptors) mixes the scores in one
// mad chain of ascending k, and the marginal reads the mixed score.
fn correlated_input(d: Dist, z: array<f32, 16>, r0: Dist, r1: Dist) -> f32 {
    var zs = z;
    var l = array<vec4<f32>, 4>(r0.p[0], r0.p[1], r1.p[0], r1.p[1]);
    let j = d.row - 1u;
    var acc = mul(l[0].x, zs[0]);
    for (var k = 1u; k <= j; k++) {
        acc = mad(l[k / 4u][k % 4u], zs[k], acc);
    }
    return dist_score(d, acc);
}
