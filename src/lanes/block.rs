//! The blocks of `L` samples that a lane kernel evaluates together (`L` is the instruction
//! set's `BLOCK`, [`super::Isa::shape`]), and the driver that runs a kernel's blocks over a
//! range of columns.

use super::{SimdTask, simd};

/// Most input slots of a lane kernel (the dual-spin physical form).
pub const MAX_LANE_INPUTS: usize = 13;

/// The column-major destination of one block of `L` samples: word `w` of lane `l` is
/// `cols[w * stride + l]`; with a scratch array for the block's sampled inputs.
pub struct LaneColumns<'a, const L: usize> {
    cols: &'a mut [u32],
    stride: usize,
    inputs: &'a mut [[f32; L]; MAX_LANE_INPUTS],
}

impl<const L: usize> LaneColumns<'_, L> {
    /// Scratch for the sampled inputs, shared by the blocks of one call (a fresh zeroed array
    /// per block was a `memset` call every block). A kernel samples its `n` inputs
    /// into slots `..n` of every block; the slots above stay zero for the whole call.
    #[inline(always)]
    pub fn inputs<const N: usize>(&mut self) -> &mut [[f32; L]; N] {
        const {
            assert!(
                N <= MAX_LANE_INPUTS,
                "a lane kernel has at most MAX_LANE_INPUTS inputs"
            )
        };
        self.inputs
            .first_chunk_mut::<N>()
            .expect("invariant: N <= MAX_LANE_INPUTS, asserted at compile time")
    }

    /// The `L` words `w` of the block.
    #[inline(always)]
    pub fn column(&mut self, w: usize) -> &mut [u32; L] {
        let at = w * self.stride;
        (&mut self.cols[at..at + L])
            .try_into()
            .expect("invariant: a lane column holds L words")
    }

    /// Words `from..from + N` of every lane, from one array per lane: a transpose whose stores
    /// run along the columns.
    #[inline(always)]
    pub fn put_lanes<const N: usize>(&mut self, from: usize, lanes: &[[u32; N]; L]) {
        for w in 0..N {
            let col = self.column(from + w);
            for (c, lane) in col.iter_mut().zip(lanes) {
                *c = lane[w];
            }
        }
    }
}

/// A CPU fast path over blocks of `L` consecutive samples, compiled for several vector
/// widths. The methods must be `#[inline(always)]` so that they are compiled inside the
/// target-feature functions of [`simd`].
pub trait LaneBlock {
    /// Words per record.
    fn words(&self) -> usize;
    /// The record of sample `index` (the scalar twin; it serves a partial last block).
    fn one(&self, index: u64, rec: &mut [u32]);
    /// The records of the `L` samples from `base`, into columns.
    fn lanes<const L: usize>(&self, base: u64, cols: LaneColumns<'_, L>);
}

/// Records of consecutive samples from `first` by `k`, column-major (`cols[w * n + j]` is word
/// `w` of sample `first + j`), compiled for the widest vector unit this CPU has. The operations
/// are the same IEEE-754 operations at any width (Rust never fuses or reassociates), so every
/// path gives the same bits.
pub fn with_simd<K: LaneBlock>(k: &K, first: u64, cols: &mut [u32]) {
    struct Block<'a, K>(&'a K, u64, &'a mut [u32]);
    impl<K: LaneBlock> SimdTask for Block<'_, K> {
        type Output = ();
        #[inline(always)]
        fn run<const L: usize, const SET: usize>(self) {
            let Block(k, first, cols) = self;
            let words = k.words();
            let n = cols.len() / words;
            let full = n - n % L;
            let mut inputs = [[0.0f32; L]; MAX_LANE_INPUTS];
            for at in (0..full).step_by(L) {
                let block = LaneColumns {
                    cols: &mut cols[at..],
                    stride: n,
                    inputs: &mut inputs,
                };
                k.lanes(first + at as u64, block);
            }
            scalar(k, first, full, cols);
        }
        fn fallback(self) {
            let Block(k, first, cols) = self;
            scalar(k, first, 0, cols);
        }
    }
    /// Samples `from..` of the columns by the scalar twin.
    fn scalar<K: LaneBlock>(k: &K, first: u64, from: usize, cols: &mut [u32]) {
        let words = k.words();
        let n = cols.len() / words;
        if from < n {
            let mut rec = vec![0u32; words];
            for j in from..n {
                k.one(first + j as u64, &mut rec);
                for (w, &v) in rec.iter().enumerate() {
                    cols[w * n + j] = v;
                }
            }
        }
    }
    simd(Block(k, first, cols));
}
