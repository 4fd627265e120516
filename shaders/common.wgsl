// common.wgsl: the inputs of a sample from its Philox words, twin of src/kernels/common.rs.

// Inputs of sample `index` (lo, hi words) into `x[0..n)`.
fn philox_words(key: vec2<u32>, index_lo: u32, index_hi: u32, block: u32, stream: u32) -> vec4<u32> {
    return philox4x32_10(vec4<u32>(index_lo, index_hi, block, stream), key);
}
