//! Philox4x32-10 (Salmon et al., Random123), the counter-based generator of every sampled input.
//!
//! A draw is a pure function of `(key, counter)`, so sample `i` gets the same numbers whatever
//! thread, block or GPU invocation computes it. The WGSL twin (`shaders/philox.wgsl`) has no
//! 64-bit integers and multiplies by 16-bit halves; here `u64` multiplication gives the same
//! bits. Counter layout (contract [`RNG_CONTRACT`]): `(i_lo, i_hi, dim_block, stream)`, and
//! the four output words of a call feed parameter slots `4 dim_block .. 4 dim_block + 3`.

/// Round multiplier of the first lane pair.
pub const M0: u32 = 0xD251_1F53;
/// Round multiplier of the second lane pair.
pub const M1: u32 = 0xCD9E_8D57;
/// Weyl increment of key word 0 (golden ratio).
pub const W0: u32 = 0x9E37_79B9;
/// Weyl increment of key word 1 (sqrt 3 - 1).
pub const W1: u32 = 0xBB67_AE85;

/// Version string of the sampling contract, written into every output: the generator, the
/// counter layout and the transforms of `super::dist`. v3 builds each uniform from a sign bit
/// and 31 bits of tail mass, refined by a word of the [`REFINE_STREAM`] when its leading 16
/// bits are zero, so each tail resolves probabilities down to 2^-65 (v2: 24 bits, both tails
/// cut at 6e-8); v2 changed the inverse normal CDF (v1: Wichura's PPND7).
pub const RNG_CONTRACT: &str = "philox4x32-10/v3";

/// Counter word 3 of the refinement words: the sample's stream with its top bit set, a stream
/// no study draws its inputs from.
pub const REFINE_STREAM: u32 = 1 << 31;
/// A word whose 31 tail bits are below this is refined (probability 2^-16): above it, the tail
/// mass already has at least 16 significant bits.
pub const REFINE_BELOW: u32 = 1 << 15;

#[inline(always)]
fn mulhilo(a: u32, b: u32) -> (u32, u32) {
    let p = u64::from(a) * u64::from(b);
    ((p >> 32) as u32, p as u32)
}

/// Ten Philox rounds of `ctr` under `key`.
#[inline(always)]
pub fn philox4x32_10(ctr: [u32; 4], key: [u32; 2]) -> [u32; 4] {
    let mut c = ctr;
    let mut k = key;
    for round in 0..10 {
        if round > 0 {
            k[0] = k[0].wrapping_add(W0);
            k[1] = k[1].wrapping_add(W1);
        }
        let (hi0, lo0) = mulhilo(M0, c[0]);
        let (hi1, lo1) = mulhilo(M1, c[2]);
        c = [hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0];
    }
    c
}

/// The key of a study seed: its low and high 32-bit halves.
pub fn key_of_seed(seed: u64) -> [u32; 2] {
    [seed as u32, (seed >> 32) as u32]
}

/// The four words of parameter block `dim_block` of sample `index` in `stream`.
#[inline(always)]
pub fn draw(key: [u32; 2], index: u64, dim_block: u32, stream: u32) -> [u32; 4] {
    philox4x32_10([index as u32, (index >> 32) as u32, dim_block, stream], key)
}

/// Whether the tail mass of word `w` takes a refinement word.
#[inline(always)]
pub fn needs_refine(w: u32) -> bool {
    (w & 0x7FFF_FFFF) < REFINE_BELOW
}

/// Whether word `w` draws from the upper tail: `u = 1 - t` rather than `u = t`.
#[inline(always)]
pub fn is_upper(w: u32) -> bool {
    w >> 31 != 0
}

/// The tail mass `t` in (0, 1/2] of word `w` (its low 31 bits `m`): `(m + 1/2) 2^-32`, or, when
/// [`needs_refine`], `(m 2^32 + w2 + 1/2) 2^-64` with the refinement word `w2` (ignored
/// otherwise). Sums of exact products of integers below 2^24 and powers of two, rounded in
/// the same order by the WGSL twin (`tail_mass` in `shaders/philox.wgsl`).
#[inline(always)]
pub fn tail_mass(w: u32, w2: u32) -> f32 {
    use crate::exact::consts::{TWO_M32, TWO_M56, TWO_M65};
    if !needs_refine(w) {
        return coarse_tail_mass(w);
    }
    let low = small_int(w2 >> 8) * TWO_M56 + small_int(((w2 & 0xFF) << 1) | 1) * TWO_M65;
    small_int(w & 0x7FFF_FFFF) * TWO_M32 + low
}

/// [`tail_mass`] of a word that needs no refinement, without a branch, so that lanes of words
/// vectorize (the rare refined lanes are patched after).
#[inline(always)]
pub fn coarse_tail_mass(w: u32) -> f32 {
    use crate::exact::consts::{TWO_M24, TWO_M33};
    let m = w & 0x7FFF_FFFF;
    small_int(m >> 8) * TWO_M24 + small_int(((m & 0xFF) << 1) | 1) * TWO_M33
}

/// An integer below 2^24, exactly, through the signed conversion that every vector unit has.
#[inline(always)]
fn small_int(v: u32) -> f32 {
    v as i32 as f32
}

/// A sequential Philox stream for host-side work (bootstrap resampling, tests) that plugs into
/// the `rand` ecosystem: it walks the counter `(n_lo, n_hi, 0, stream)` and hands out the words
/// of each block in order.
#[derive(Debug, Clone)]
pub struct PhiloxStream {
    key: [u32; 2],
    stream: u32,
    next_block: u64,
    buf: [u32; 4],
    used: usize,
}

impl PhiloxStream {
    /// A stream of `seed`; distinct `stream` numbers give independent sequences.
    pub fn new(seed: u64, stream: u32) -> Self {
        Self {
            key: key_of_seed(seed),
            stream,
            next_block: 0,
            buf: [0; 4],
            used: 4,
        }
    }
}

impl rand_core::TryRng for PhiloxStream {
    type Error = core::convert::Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        if self.used == 4 {
            self.buf = draw(self.key, self.next_block, 0, self.stream);
            self.next_block += 1;
            self.used = 0;
        }
        self.used += 1;
        Ok(self.buf[self.used - 1])
    }

    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        rand_core::utils::next_u64_via_u32(self)
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        for chunk in dst.chunks_mut(4) {
            let w = self.try_next_u32()?.to_le_bytes();
            chunk.copy_from_slice(&w[..chunk.len()]);
        }
        Ok(())
    }
}

impl rand_core::SeedableRng for PhiloxStream {
    type Seed = [u8; 8];

    fn from_seed(seed: Self::Seed) -> Self {
        Self::new(u64::from_le_bytes(seed), 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::Rng;

    #[test]
    fn random123_known_answers() {
        assert_eq!(
            philox4x32_10([0; 4], [0; 2]),
            [0x6627_e8d5, 0xe169_c58d, 0xbc57_ac4c, 0x9b00_dbd8],
            "zero counter, zero key"
        );
        assert_eq!(
            philox4x32_10([u32::MAX; 4], [u32::MAX; 2]),
            [0x408f_276d, 0x41c8_3b0e, 0xa20b_c7c6, 0x6d54_51fd],
            "all-ones counter and key"
        );
        assert_eq!(
            philox4x32_10(
                [0x243f_6a88, 0x85a3_08d3, 0x1319_8a2e, 0x0370_7344],
                [0xa409_3822, 0x299f_31d0]
            ),
            [0xd16c_fe09, 0x94fd_cceb, 0x5001_e420, 0x2412_6ea1],
            "pi digits"
        );
    }

    #[test]
    fn tail_mass_is_the_cell_midpoint() {
        use crate::exact::consts::{TWO_M24, TWO_M32, TWO_M33, TWO_M56, TWO_M65};
        assert_eq!(
            tail_mass(REFINE_BELOW, 0),
            (32768.5 * 2f64.powi(-32)) as f32,
            "at the split"
        );
        assert_eq!(tail_mass(0x7FFF_FFFF, 0), 0.5, "largest, rounded to 1/2");
        assert_eq!(
            tail_mass(0, 0),
            2f32.powi(-65),
            "smallest: the refined floor"
        );
        assert_eq!(
            tail_mass(0x8000_0000, u32::MAX),
            tail_mass(0, u32::MAX),
            "the sign bit is not tail"
        );
        // Refined: (m 2^32 + w2 + 1/2) 2^-64 to f32 rounding (two roundings at most).
        for (m, w2) in [
            (1u32, 0u32),
            (REFINE_BELOW - 1, u32::MAX),
            (123, 0xDEAD_BEEF),
            (0, 1),
        ] {
            let exact = (f64::from(m) * 2f64.powi(32) + f64::from(w2) + 0.5) * 2f64.powi(-64);
            let t = f64::from(tail_mass(m, w2));
            assert!(
                (t - exact).abs() <= exact * 2f64.powi(-23),
                "m {m} w2 {w2}: {t:e} vs {exact:e}"
            );
        }
        // Unrefined: exact to f32 rounding, and at least 16 significant bits of resolution.
        for m in [REFINE_BELOW, 1 << 20, (1 << 23) + 77, 0x7FFF_FF00] {
            let exact = (f64::from(m) + 0.5) * 2f64.powi(-32);
            let t = f64::from(tail_mass(m, 0));
            assert!(
                (t - exact).abs() <= exact * 2f64.powi(-24),
                "m {m}: {t:e} vs {exact:e}"
            );
            assert!(
                tail_mass(m + 1, 0) > tail_mass(m, 0) || m >= 1 << 23,
                "m {m} resolved"
            );
        }
        for (c, k) in [
            (TWO_M24, -24),
            (TWO_M32, -32),
            (TWO_M33, -33),
            (TWO_M56, -56),
            (TWO_M65, -65),
        ] {
            assert_eq!(c, 2f32.powi(k), "2^{k}");
        }
        assert!(
            needs_refine(REFINE_BELOW - 1) && !needs_refine(REFINE_BELOW),
            "split"
        );
        assert!(
            needs_refine(0x8000_0000) && is_upper(0x8000_0000) && !is_upper(0x7FFF_FFFF),
            "sign"
        );
    }

    #[test]
    fn stream_implements_rand_traits() {
        let mut s = PhiloxStream::new(7, 3);
        let first: Vec<u32> = (0..6).map(|_| s.next_u32()).collect();
        let b0 = draw(key_of_seed(7), 0, 0, 3);
        let b1 = draw(key_of_seed(7), 1, 0, 3);
        assert_eq!(
            first,
            [b0[0], b0[1], b0[2], b0[3], b1[0], b1[1]],
            "words in block order"
        );
        let mut bytes = [0u8; 6];
        PhiloxStream::new(7, 3).fill_bytes(&mut bytes);
        assert_eq!(
            bytes[..4],
            b0[0].to_le_bytes(),
            "fill_bytes uses the same words"
        );
        let x: f64 = rand::RngExt::random(&mut PhiloxStream::new(1, 0));
        assert!((0.0..1.0).contains(&x), "usable by rand's distributions");
    }
}
