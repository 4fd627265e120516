//! Scalars and lane vectors of the op set. The functions of [`crate::exact`] are written once
//! over [`Real`]: `f32` is the scalar twin of one WGSL invocation, and [`Lanes`] evaluates `N`
//! samples at once on the CPU. Every lane of a `Lanes` operation is the same IEEE-754 operation
//! as the scalar one, so both give the same bits.
//!
//! Why lanes of 64 and not a loop over samples: one sample's chain of dependent operations is
//! latency-bound, and a vectorized loop over samples still runs one chain (one 16-wide register)
//! at a time. A `Lanes<64>` operation is four independent 16-wide operations issued back to
//! back, which keeps the vector units busy (measured for the v1 inverse normal CDF: 2.5 ns a value
//! instead of 5.3 ns on this machine's AVX-512). Comparisons give all-ones/zero `u32` masks and
//! selects are bit blends, which vectorize; `bool` arrays do not.

#![allow(
    clippy::needless_range_loop,
    reason = "lane loops are written as the indexed form that was measured to vectorize"
)]

use std::ops::{Add, BitAnd, BitOr, Mul, Neg, Not, Sub};

/// A comparison result: `bool` for a scalar, a `u32` mask per lane for [`Lanes`].
pub trait Mask: Copy + BitOr<Output = Self> + BitAnd<Output = Self> + Not<Output = Self> {
    /// Every lane `b`.
    fn splat(b: bool) -> Self;
    /// Whether every lane is true (loops that run until every lane is done).
    fn all(self) -> bool;
}

impl Mask for bool {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        b
    }
    #[inline(always)]
    fn all(self) -> bool {
        self
    }
}

/// What the op set needs of a number: `+ - *`, comparisons, selects, and lane-wise scalar
/// functions for the bit-level steps (seeds, exponent extraction).
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    type Mask: Mask;
    /// Flag words: a `u32` for a scalar, one per lane for [`Lanes`].
    type Bits: Copy + BitOr<Output = Self::Bits>;
    /// `1 << shift` where `m`, else 0.
    fn bit(m: Self::Mask, shift: u32) -> Self::Bits;
    /// Every lane `v`.
    fn splat(v: f32) -> Self;
    /// `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// `self <= o`.
    fn le(self, o: Self) -> Self::Mask;
    /// `self == o`.
    fn eq(self, o: Self) -> Self::Mask;
    /// `t` where `m`, else `f`.
    fn select(m: Self::Mask, t: Self, f: Self) -> Self;
    /// `f` applied lane by lane (bit-level steps written once, as scalar code).
    fn map(self, f: impl Fn(f32) -> f32) -> Self;
    /// The value of lane `i` (the scalar itself for `f32`).
    fn lane(self, i: usize) -> f32;
    /// `self` with each lane `i` where `m` replaced by `f(i)`: rare per-sample work (a
    /// bisection) done by the scalar twin, and only where it is needed.
    fn patch(self, m: Self::Mask, f: impl Fn(usize) -> f32) -> Self;
    /// `f` of each lane's bits: tests written on the IEEE-754 encoding, which no flush of
    /// subnormals on a GPU can change.
    fn test_bits(self, f: impl Fn(u32) -> bool) -> Self::Mask;
    /// NaN lanes.
    #[inline(always)]
    fn is_nan(self) -> Self::Mask {
        !self.eq(self)
    }
    /// `self > o`.
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        o.lt(self)
    }
    /// `self >= o`.
    #[inline(always)]
    fn ge(self, o: Self) -> Self::Mask {
        o.le(self)
    }
    /// `|self|`.
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f32::abs)
    }
    /// Largest integer `<= self`.
    #[inline(always)]
    fn floor(self) -> Self {
        self.map(f32::floor)
    }
    /// `self` limited to `[lo, hi]` (NaN stays NaN).
    #[inline(always)]
    fn clamp(self, lo: f32, hi: f32) -> Self {
        self.map(|v| v.clamp(lo, hi))
    }
}

impl Real for f32 {
    type Mask = bool;
    type Bits = u32;
    #[inline(always)]
    fn bit(m: bool, shift: u32) -> u32 {
        if m { 1 << shift } else { 0 }
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        v
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline(always)]
    fn eq(self, o: Self) -> bool {
        self == o
    }
    #[inline(always)]
    fn select(m: bool, t: Self, f: Self) -> Self {
        if m { t } else { f }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f32) -> f32) -> Self {
        f(self)
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f32 {
        self
    }
    #[inline(always)]
    fn test_bits(self, f: impl Fn(u32) -> bool) -> bool {
        f(self.to_bits())
    }
    #[inline(always)]
    fn patch(self, m: bool, f: impl Fn(usize) -> f32) -> Self {
        if m { f(0) } else { self }
    }
}

/// `N` samples' values of one quantity, evaluated together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const N: usize>(pub [f32; N]);

/// One comparison result per lane, all ones (true) or zero; also a flag word per lane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneMask<const N: usize>(pub [u32; N]);

impl<const N: usize> Lanes<N> {
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i], o.0[i]);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn test(self, o: Self, f: impl Fn(f32, f32) -> bool) -> LaneMask<N> {
        let mut r = [0u32; N];
        for i in 0..N {
            r[i] = if f(self.0[i], o.0[i]) { u32::MAX } else { 0 };
        }
        LaneMask(r)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);

impl<const N: usize> Neg for Lanes<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}

impl<const N: usize> LaneMask<N> {
    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(u32, u32) -> u32) -> Self {
        let mut r = [0u32; N];
        for i in 0..N {
            r[i] = f(self.0[i], o.0[i]);
        }
        LaneMask(r)
    }
}

impl<const N: usize> BitOr for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        self.zip(o, |a, b| a | b)
    }
}

impl<const N: usize> BitAnd for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        self.zip(o, |a, b| a & b)
    }
}

impl<const N: usize> Not for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        self.zip(self, |a, _| !a)
    }
}

impl<const N: usize> Mask for LaneMask<N> {
    #[inline(always)]
    fn splat(b: bool) -> Self {
        LaneMask([if b { u32::MAX } else { 0 }; N])
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0.iter().all(|&m| m != 0)
    }
}

impl<const N: usize> Real for Lanes<N> {
    type Mask = LaneMask<N>;
    type Bits = LaneMask<N>;
    #[inline(always)]
    fn bit(m: LaneMask<N>, shift: u32) -> LaneMask<N> {
        m.zip(m, |a, _| a & (1 << shift))
    }
    #[inline(always)]
    fn splat(v: f32) -> Self {
        Lanes([v; N])
    }
    #[inline(always)]
    fn lt(self, o: Self) -> LaneMask<N> {
        self.test(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> LaneMask<N> {
        self.test(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> LaneMask<N> {
        self.test(o, |a, b| a == b)
    }
    #[inline(always)]
    fn select(m: LaneMask<N>, t: Self, f: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f32::from_bits((t.0[i].to_bits() & m.0[i]) | (f.0[i].to_bits() & !m.0[i]));
        }
        Lanes(r)
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f32) -> f32) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i]);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f32 {
        self.0[i]
    }
    #[inline(always)]
    fn test_bits(self, f: impl Fn(u32) -> bool) -> LaneMask<N> {
        self.test(self, |a, _| f(a.to_bits()))
    }
    #[inline(always)]
    fn patch(self, m: LaneMask<N>, f: impl Fn(usize) -> f32) -> Self {
        let mut r = self.0;
        for i in 0..N {
            if m.0[i] != 0 {
                r[i] = f(i);
            }
        }
        Lanes(r)
    }
}
