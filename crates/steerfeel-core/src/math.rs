//! The floating-point functions the models and solvers need: std's with the `std` feature (host
//! builds: the numbers steerfeel has always printed, bit for bit), libm's without (no_std targets).

macro_rules! unary {
    ($($(#[$doc:meta])* $name:ident => $libm:ident;)*) => {
        $(
            $(#[$doc])*
            #[inline(always)]
            pub(crate) fn $name(x: f64) -> f64 {
                #[cfg(feature = "std")]
                {
                    std::primitive::f64::$name(x)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::$libm(x)
                }
            }
        )*
    };
}

unary! {
    /// sin(x).
    sin => sin;
    /// cos(x).
    cos => cos;
    /// tan(x).
    tan => tan;
    /// e^x.
    exp => exp;
    /// e^x - 1, accurate for small x.
    exp_m1 => expm1;
    /// The natural logarithm.
    ln => log;
    /// The square root.
    sqrt => sqrt;
    /// tanh(x).
    tanh => tanh;
    /// The largest integer <= x.
    floor => floor;
    /// The smallest integer >= x.
    ceil => ceil;
}

/// x^y.
#[inline(always)]
pub(crate) fn powf(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, y)
    }
}
