//! [`Real`]: the floating-point operations the fixed-step RK4 and the ECU form need, for `f32` and `f64`.

use core::ops::{Add, Div, Mul, Neg, Sub};

/// A floating-point number type the fixed-step RK4 ([`crate::rk4_step`]) and the ECU form run in
/// (`f32`, `f64`, or a caller's own, e.g. one that counts operations): the four operations,
/// comparisons, conversion from the `f64` data and `exp`.
pub trait Real:
    Copy
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The value nearest `x` (rounded to nearest for `f32`).
    fn from_f64(x: f64) -> Self;
    /// The value as `f64` (exact).
    fn to_f64(self) -> f64;
    /// e^x (std's with the `std` feature, libm's without).
    fn exp(self) -> Self;

    /// Zero.
    #[inline(always)]
    fn zero() -> Self {
        Self::from_f64(0.0)
    }

    /// |x|.
    #[inline(always)]
    fn abs(self) -> Self {
        if self < Self::zero() {
            -self
        } else {
            self
        }
    }

    /// The larger of `self` and `other`.
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }

    /// `self` with the sign of `sign` (a negative zero counts as negative where the type has one).
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        let m = self.abs();
        if sign < Self::zero() {
            -m
        } else {
            m
        }
    }

    /// tanh(x) with one `exp`: `sgn(x) (1 - e) / (1 + e)`, `e = e^(-2 |x|)`. Accurate to a few
    /// units of the last place in absolute terms (the friction law needs the force, not the
    /// relative accuracy of tiny tanh values), and exactly +-1 for large |x|.
    #[inline(always)]
    fn tanh(self) -> Self {
        let two = Self::from_f64(2.0);
        let one = Self::from_f64(1.0);
        let e = (-(two * self.abs())).exp();
        let t = (one - e) / (one + e);
        if self < Self::zero() {
            -t
        } else {
            t
        }
    }
}

/// `f64` with the host's own operations (`f64::abs`, `max`, `copysign`, and std's or libm's
/// `tanh`), so the rows generic over [`Real`] are, in `f64`, the host models' numbers bit for bit.
impl Real for f64 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        crate::math::tanh(self)
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn exp(self) -> Self {
        crate::math::exp(self)
    }
}

impl Real for f32 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        #[cfg(feature = "std")]
        {
            std::primitive::f32::exp(self)
        }
        #[cfg(not(feature = "std"))]
        {
            libm::expf(self)
        }
    }
}
