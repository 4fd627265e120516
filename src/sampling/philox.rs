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
/// counter layout and the transforms of `super::dist`. v2 changed the inverse normal CDF (v1:
/// Wichura's PPND7 rational functions), so normal, lognormal and truncated normal draws differ
/// from v1's in the last bits.
pub const RNG_CONTRACT: &str = "philox4x32-10/v2";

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

/// Exact map of a word to (0, 1): the top 24 bits made odd, times 2^-24. Never 0 or 1.
#[inline(always)]
pub fn u01(w: u32) -> f32 {
    ((w >> 8) | 1) as f32 * crate::exact::consts::TWO_M24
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
    fn u01_is_open_interval_and_exact() {
        assert_eq!(u01(0), 2f32.powi(-24), "smallest value");
        assert_eq!(u01(u32::MAX), 1.0 - 2f32.powi(-24), "largest value");
        assert!(u01(u32::MAX) < 1.0, "never 1");
        assert_eq!(
            u01(0x8000_0000),
            0.5 + 2f32.powi(-24),
            "midpoint is odd-shifted"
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
