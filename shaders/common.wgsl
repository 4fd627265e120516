// common.wgsl: the inputs of a sample from its Philox words, twin of src/kernels/common.rs.

// Inputs of sample `index` (lo, hi words) into `x[0..n)`.
fn philox_words(key: vec2<u32>, index_lo: u32, index_hi: u32, block: u32, stream: u32) -> vec4<u32> {
    return philox4x32_10(vec4<u32>(index_lo, index_hi, block, stream), key);
}

// Input `d` of sample (index_lo, index_hi) from the words of its Philox block: the tail mass of
// its word, refined by the same word of the block in the refinement stream when needed.
fn draw_input(d: Dist, words: vec4<u32>, key: vec2<u32>, index_lo: u32, index_hi: u32, stream: u32) -> f32 {
    let k = d.slot % 4u;
    let w = words[k];
    var w2 = 0u;
    if needs_refine(w) {
        w2 = philox_words(key, index_lo, index_hi, d.slot / 4u, stream | REFINE_STREAM)[k];
    }
    return dist_sample(d, tail_mass(w, w2), is_upper(w));
}
