//! Dormand-Prince 5(4) (Hairer's DOPRI5) on `[f64; N]`: explicit, error-controlled, FSAL, with
//! its fourth-order dense output for the samples.
//!
//! Explicit, so stable only while `h |lambda|` stays inside its stability region (about 3.3):
//! on the stiff worm/shaft modes (~1.4e4 rad/s) the step is capped near 2e-4 s whatever the
//! tolerance. See [`crate::Rodas4`] for the stiff alternative.

use crate::error::CoreError;
use crate::solver::adaptive::{adaptive_solver, AdaptiveStepper, Derivative, Method, Point, Tolerances};

adaptive_solver!(
    /// The Dormand-Prince 5(4) solver's settings.
    Dopri5,
    Dopri5Stepper
);

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The stages of the last step (kept for the dense output).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stages<const N: usize> {
    k3: [f64; N],
    k4: [f64; N],
    k5: [f64; N],
    k6: [f64; N],
    k7: [f64; N],
}

impl<const N: usize> Default for Stages<N> {
    fn default() -> Self {
        Self {
            k3: [0.0; N],
            k4: [0.0; N],
            k5: [0.0; N],
            k6: [0.0; N],
            k7: [0.0; N],
        }
    }
}

impl<const N: usize> Method<N> for Stages<N> {
    const Q: f64 = 5.0;
    const BETA: f64 = 0.08;
    const GROW: f64 = 10.0;

    #[inline(always)]
    fn attempt(&mut self, f: &impl Derivative<N>, from: &Point<N>, h: f64, x1: &mut [f64; N]) -> Option<[f64; N]> {
        let (t, x, k1) = (from.t, &from.x, &from.f);
        let mut y = [0.0; N];
        let mut k2 = [0.0; N];
        for i in 0..N {
            y[i] = x[i] + h * A21 * k1[i];
        }
        f.at(t + C2 * h, &y, &mut k2);
        for i in 0..N {
            y[i] = x[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        f.at(t + C3 * h, &y, &mut self.k3);
        for i in 0..N {
            y[i] = x[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * self.k3[i]);
        }
        f.at(t + C4 * h, &y, &mut self.k4);
        for i in 0..N {
            y[i] = x[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * self.k3[i] + A54 * self.k4[i]);
        }
        f.at((t + C5 * h).min(f.t_cap()), &y, &mut self.k5);
        for i in 0..N {
            y[i] = x[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * self.k3[i] + A64 * self.k4[i] + A65 * self.k5[i]);
        }
        f.at((t + h).min(f.t_cap()), &y, &mut self.k6);
        for i in 0..N {
            x1[i] =
                x[i] + h * (A71 * k1[i] + A73 * self.k3[i] + A74 * self.k4[i] + A75 * self.k5[i] + A76 * self.k6[i]);
        }
        f.at((t + h).min(f.t_cap()), x1, &mut self.k7);
        let mut e = [0.0; N];
        for i in 0..N {
            e[i] = h
                * (E1 * k1[i]
                    + E3 * self.k3[i]
                    + E4 * self.k4[i]
                    + E5 * self.k5[i]
                    + E6 * self.k6[i]
                    + E7 * self.k7[i]);
        }
        Some(e)
    }

    #[inline(always)]
    fn accept(&mut self, _f: &impl Derivative<N>, _t1: f64, _x1: &[f64; N]) -> [f64; N] {
        self.k7 // FSAL: the last stage is f(t1, x1)
    }

    fn dense(&self, theta: f64, h: f64, from: &Point<N>, to: &Point<N>, out: &mut [f64; N]) {
        let (x0, f0, x1, f1) = (&from.x, &from.f, &to.x, &to.f);
        // Hairer's CONTD5: y0 + th (r2 + th1 (r3 + th (r4 + th1 r5))), r5 = h sum D_i k_i (the
        // stages of the last accepted step are still held: only computed when a sample needs it).
        let th1 = 1.0 - theta;
        for i in 0..N {
            let r5 =
                h * (D1 * f0[i] + D3 * self.k3[i] + D4 * self.k4[i] + D5 * self.k5[i] + D6 * self.k6[i] + D7 * f1[i]);
            let r2 = x1[i] - x0[i];
            let r3 = h * f0[i] - r2;
            let r4 = r2 - h * f1[i] - r3;
            out[i] = x0[i] + theta * (r2 + th1 * (r3 + theta * (r4 + th1 * r5)));
        }
    }
}
