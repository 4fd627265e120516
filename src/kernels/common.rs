//! What every kernel shares: the study constants common to all kernels and the sampling of a
//! sample's inputs from its Philox words and the study's design. Twin of `shaders/common.wgsl`
//! (`philox_words`, `draw_input`, `correlated_input`) and of the sampling loops of the
//! kernels' shaders.

use crate::exact::{LaneMask, Lanes, Real, mad, mul};
use crate::sampling::copula::MAX_SCORES;
use crate::sampling::design::{
    HEADER, design_tail, design_tails_lanes, design_word, design_words_lanes,
};
use crate::sampling::dist::{Descriptor, KIND_GIVEN, normal_quantile, sample, sample_score};
use crate::sampling::philox::{
    REFINE_STREAM, coarse_tail_mass, draw, is_upper, needs_refine, tail_mass,
};

/// Constants of every kernel: the Philox key of the study seed, the stream and the design.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KernelParams {
    /// Philox key: the study seed's low and high words.
    pub key: [u32; 2],
    /// Philox stream (counter word 3): the replicate of a study, 0 without replicates.
    pub stream: u32,
    /// The design's table (`sampling::design::table`), storage binding 4 on the GPU.
    pub design: std::sync::Arc<[u32]>,
}

impl KernelParams {
    /// Monte Carlo draws of `stream` under `key`.
    pub fn new(key: [u32; 2], stream: u32) -> Self {
        Self {
            key,
            stream,
            design: vec![0; HEADER].into(),
        }
    }

    /// These parameters with the design of `table`.
    pub fn with_design(mut self, table: Vec<u32>) -> Self {
        self.design = table.into();
        self
    }
}

/// The draw of correlated input `d` (`d.row = 1 + j`) from the normal scores `z` of its
/// sample: row `j` of the Cholesky factor in `copula` (`sampling::copula::Copula::records`)
/// mixes the scores of rows `0..=j` in one `mad` chain of ascending `k`, the same in the WGSL
/// twin, and the marginal reads the mixed score.
#[inline(always)]
pub fn correlated_input<R: Real>(d: &Descriptor, z: &[R; MAX_SCORES], copula: &[Descriptor]) -> R {
    let j = d.row as usize - 1;
    let l = |k: usize| R::splat(copula[2 * j + k / 8].p[k % 8]);
    let mut acc = mul(l(0), z[0]);
    for (k, zk) in z.iter().enumerate().take(j + 1).skip(1) {
        acc = mad(l(k), *zk, acc);
    }
    sample_score(d, acc)
}

/// Draw the inputs of sample `index`: input `p` takes word `slot % 4` of Philox block
/// `slot / 4`, or the design's word in its place (`sampling::design::design_word`). One Philox
/// call serves four consecutive slots; a word with too few tail bits takes the same word of
/// the block in [`REFINE_STREAM`], and a Latin hypercube then puts the tail mass in its
/// stratum (`design_tail`). Inputs of kind `KIND_GIVEN` are read
/// from `given` (row `index`) instead. A correlated input's word gives its normal score, and
/// once every word is drawn the scores are mixed ([`correlated_input`]) by the factor in
/// `copula` (empty when no input is correlated).
#[inline(always)]
pub fn sample_inputs(
    kp: &KernelParams,
    dists: &[Descriptor],
    copula: &[Descriptor],
    given: &[f32],
    index: u64,
    x: &mut [f32],
) {
    let mut block = u32::MAX;
    let mut words = [0u32; 4];
    let mut z = [0.0f32; MAX_SCORES];
    let n = dists.len();
    for (xi, d) in x.iter_mut().zip(dists) {
        if d.kind == KIND_GIVEN {
            *xi = given[index as usize * n + d.slot as usize];
            continue;
        }
        let b = d.slot / 4;
        if b != block {
            words = draw(kp.key, index, b, kp.stream);
            block = b;
        }
        let k = (d.slot % 4) as usize;
        let w = design_word(&kp.design, index as u32, d.slot, words[k]);
        let w2 = if needs_refine(w) {
            draw(kp.key, index, b, kp.stream | REFINE_STREAM)[k]
        } else {
            0
        };
        let (t, upper) = design_tail(
            &kp.design,
            index as u32,
            d.slot,
            tail_mass(w, w2),
            is_upper(w),
        );
        if d.row == 0 {
            *xi = sample(d, t, upper);
        } else {
            z[d.row as usize - 1] = normal_quantile(t, upper);
        }
    }
    for (xi, d) in x.iter_mut().zip(dists).filter(|(_, d)| d.row != 0) {
        *xi = correlated_input(d, &z, copula);
    }
}

/// [`sample_inputs`] for `L` consecutive samples from `first`, input-major: `x[p][l]` is
/// input `p` of sample `first + l`. The same scalar transforms in the same order, arranged so
/// the compiler can vectorize across samples; the rare refinements are drawn lane by lane.
#[inline(always)]
pub fn sample_inputs_lanes<const L: usize>(
    kp: &KernelParams,
    dists: &[Descriptor],
    copula: &[Descriptor],
    given: &[f32],
    first: u64,
    x: &mut [[f32; L]],
) {
    let n = dists.len();
    // Word-major (one array per Philox output word), so that the vectorized draws store and
    // the transforms load whole vectors.
    let mut words = [[0u32; L]; 4];
    let mut block = u32::MAX;
    let mut z = [Lanes([0.0f32; L]); MAX_SCORES];
    for (xp, d) in x.iter_mut().zip(dists) {
        if d.kind == KIND_GIVEN {
            for (l, v) in xp.iter_mut().enumerate() {
                *v = given[(first as usize + l) * n + d.slot as usize];
            }
            continue;
        }
        let b = d.slot / 4;
        if b != block {
            #[allow(
                clippy::needless_range_loop,
                reason = "the lane also numbers the sample, and one draw fills four arrays"
            )]
            for l in 0..L {
                let w = draw(kp.key, first + l as u64, b, kp.stream);
                for (k, wk) in w.into_iter().enumerate() {
                    words[k][l] = wk;
                }
            }
            block = b;
        }
        let k = (d.slot % 4) as usize;
        let mut w = words[k];
        design_words_lanes(&kp.design, first as u32, d.slot, &mut w);
        let mut t = w.map(coarse_tail_mass);
        // A vectorized test first: most blocks have no lane to refine.
        if w.iter().fold(false, |any, &w| any | needs_refine(w)) {
            for (l, tl) in t.iter_mut().enumerate() {
                if needs_refine(w[l]) {
                    let w2 = draw(kp.key, first + l as u64, b, kp.stream | REFINE_STREAM)[k];
                    *tl = tail_mass(w[l], w2);
                }
            }
        }
        let mut upper = w.map(|w| if is_upper(w) { u32::MAX } else { 0 });
        design_tails_lanes(&kp.design, first as u32, d.slot, &mut t, &mut upper);
        if d.row == 0 {
            crate::sampling::dist::sample_lanes(d, &t, &upper, xp);
        } else {
            z[d.row as usize - 1] = normal_quantile(Lanes(t), LaneMask(upper));
        }
    }
    for (xp, d) in x.iter_mut().zip(dists).filter(|(_, d)| d.row != 0) {
        *xp = correlated_input(d, &z, copula).0;
    }
}
