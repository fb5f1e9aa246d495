//! The two scalar types a network can use: `f64` (default) and `f32`.

use std::fmt::Debug;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use serde::Serialize;
use serde::de::DeserializeOwned;

mod private {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// A network's scalar: `f64` (the default everywhere) or `f32` (FANN's `floatfann` precision).
/// Sealed: implemented for exactly these two.
pub trait Float:
    Copy
    + Debug
    + Default
    + PartialEq
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Sum
    + Serialize
    + DeserializeOwned
    + faer::traits::ComplexField
    + private::Sealed
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// The nearest value to `v` (round to nearest, as a C cast).
    fn from_f64(v: f64) -> Self;
    /// Exact widening (or identity).
    fn to_f64(self) -> f64;
    /// Hyperbolic tangent (libm).
    fn tanh(self) -> Self;
    /// Neither NaN nor infinite.
    fn is_finite(self) -> bool;
    /// The larger (NaN-ignoring, as the std method).
    fn max(self, o: Self) -> Self;
    /// The smaller (NaN-ignoring, as the std method).
    fn min(self, o: Self) -> Self;
    /// `v ← tanh(s·v)` over a slice by the vectorising kernel (see `fast.rs`).
    fn tanh_scaled_in_place(s: Self, v: &mut [Self]);
}

macro_rules! float_impl {
    ($t:ty, $kernel:path) => {
        impl Float for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline(always)]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                <$t>::tanh(self)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn max(self, o: Self) -> Self {
                <$t>::max(self, o)
            }
            #[inline(always)]
            fn min(self, o: Self) -> Self {
                <$t>::min(self, o)
            }
            #[inline]
            fn tanh_scaled_in_place(s: Self, v: &mut [Self]) {
                $kernel(s, v)
            }
        }
    };
}

float_impl!(f64, crate::fast::tanh_scaled_in_place);
float_impl!(f32, crate::fast::tanh_scaled_in_place_f32);
