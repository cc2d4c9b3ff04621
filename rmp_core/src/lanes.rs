//! Scalars of the equations of motion: `f64` for one env, or [`Lanes<L>`] for `L` envs
//! at once, lane `i` being env `i`.
//!
//! The model ([`crate::model::derivative_of`]) and the RKMK4 step are written once,
//! generic over [`Real`]. A [`Lanes`] operation is the same IEEE operation applied to
//! every lane (no fused multiply-add, no reordering: Rust never contracts floating-point
//! expressions), and nalgebra's fixed-size products run the same loop for every scalar
//! type, so lane `i` of a [`Lanes`] computation is bit for bit the `f64` computation of
//! env `i`. Branches on a value (the Taylor-series switch of `exp` and `dexp⁻¹`) and the
//! transcendental functions go lane by lane through [`Real::lane`], with the same `f64`
//! code and the same libm as the scalar path.

use nalgebra::{ClosedAddAssign, ClosedDivAssign, ClosedMulAssign, ClosedSubAssign, Scalar};
use num_traits::{One, Zero};
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real scalar of the generic model: `f64`, or `L` independent `f64` lanes.
pub trait Real:
    Scalar
    + Copy
    + Zero
    + One
    + ClosedAddAssign
    + ClosedSubAssign
    + ClosedMulAssign
    + ClosedDivAssign
    + Neg<Output = Self>
{
    /// Number of lanes.
    const LANES: usize;
    /// Every lane equal to `x`.
    fn splat(x: f64) -> Self;
    /// Lane `i`.
    fn lane(self, i: usize) -> f64;
    /// Set lane `i` to `x`.
    fn set_lane(&mut self, i: usize, x: f64);
    /// Whether `f` holds for some lane.
    #[inline(always)]
    fn any_lane(self, f: impl Fn(f64) -> bool) -> bool {
        (0..Self::LANES).any(|i| f(self.lane(i)))
    }
    /// Apply `f` to every lane.
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = self;
        for i in 0..Self::LANES {
            r.set_lane(i, f(self.lane(i)));
        }
        r
    }
    /// Apply `f` to every pair of lanes.
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = self;
        for i in 0..Self::LANES {
            r.set_lane(i, f(self.lane(i), other.lane(i)));
        }
        r
    }
}

impl Real for f64 {
    const LANES: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn set_lane(&mut self, _: usize, x: f64) {
        *self = x;
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }
}

/// `L` independent `f64`s with element-wise arithmetic, which LLVM compiles to SIMD
/// instructions: SSE2 on the x86-64 baseline (two instructions per `Lanes<4>` operation),
/// one AVX2 instruction in the batch's run-time-selected AVX2 kernel
/// ([`crate::env::Kernel`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                Self(std::array::from_fn(|i| self.0[i] $op rhs.0[i]))
            }
        }
        impl<const L: usize> $tra for Lanes<L> {
            #[inline(always)]
            fn $fa(&mut self, rhs: Self) {
                for i in 0..L {
                    self.0[i] = self.0[i] $op rhs.0[i];
                }
            }
        }
    };
}
lane_op!(Add, add, AddAssign, add_assign, +);
lane_op!(Sub, sub, SubAssign, sub_assign, -);
lane_op!(Mul, mul, MulAssign, mul_assign, *);
lane_op!(Div, div, DivAssign, div_assign, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|x| -x))
    }
}

impl<const L: usize> Zero for Lanes<L> {
    #[inline(always)]
    fn zero() -> Self {
        Self([0.0; L])
    }
    #[inline(always)]
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl<const L: usize> One for Lanes<L> {
    #[inline(always)]
    fn one() -> Self {
        Self([1.0; L])
    }
}

impl<const L: usize> Real for Lanes<L> {
    const LANES: usize = L;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; L])
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        self.0[i]
    }
    #[inline(always)]
    fn set_lane(&mut self, i: usize, x: f64) {
        self.0[i] = x;
    }
}
