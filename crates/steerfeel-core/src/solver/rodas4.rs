//! Rodas4 (Hairer and Wanner), a stiffly accurate, L-stable 4th-order Rosenbrock method with an
//! embedded 3rd-order error estimate, on `[f64; N]` with the system's Jacobian (analytic for the
//! steering models, a finite difference for any other [`System`]).
//!
//! Each step evaluates `J = df/dx` (and `df/dt` along the inputs) once, factors
//! `I / (h gamma) - J` by dense LU with partial pivoting and solves six stages with it. Samples
//! come from the cubic Hermite interpolant of the step's end values and derivatives.

use crate::error::CoreError;
use crate::linalg::{lu_factor, lu_solve};
use crate::solver::adaptive::{adaptive_solver, AdaptiveStepper, Derivative, Method, Point, Tolerances};

adaptive_solver!(
    /// The Rodas4 solver's settings.
    Rodas4,
    Rodas4Stepper
);

// Hairer's RODAS coefficients (METH = 1), in the transformed form
// (I/(h gamma) - J) k_i = f(t + c_i h, x + sum a_ij k_j) + sum (c_ij / h) k_j + h d_i f_t.
const GAMMA: f64 = 0.25;
const C2: f64 = 0.386;
const C3: f64 = 0.21;
const C4: f64 = 0.63;
const D1: f64 = 0.25;
const D2: f64 = -0.1043;
const D3: f64 = 0.1035;
const D4: f64 = -0.0362;
const A21: f64 = 1.544;
const A31: f64 = 0.9466785280815826;
const A32: f64 = 0.2557011698983284;
const A41: f64 = 3.314825187068521;
const A42: f64 = 2.896124015972201;
const A43: f64 = 0.9986419139977817;
const A51: f64 = 1.221224509226641;
const A52: f64 = 6.019134481288629;
const A53: f64 = 12.53708332932087;
const A54: f64 = -0.687886036105895;
const C21: f64 = -5.6688;
const C31: f64 = -2.430093356833875;
const C32: f64 = -0.2063599157091915;
const C41: f64 = -0.1073529058151375;
const C42: f64 = -9.594562251023355;
const C43: f64 = -20.47028614809616;
const C51: f64 = 7.496443313967647;
const C52: f64 = -10.24680431464352;
const C53: f64 = -33.99990352819905;
const C54: f64 = 11.7089089320616;
const C61: f64 = 8.083246795921522;
const C62: f64 = -7.981132988064893;
const C63: f64 = -31.52159432874371;
const C64: f64 = 16.31930543123136;
const C65: f64 = -6.058818238834054;

/// The Jacobian, its LU pivots and df/dt of the step in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stages<const N: usize> {
    jac: [[f64; N]; N],
    piv: [usize; N],
    dfdt: [f64; N],
}

impl<const N: usize> Default for Stages<N> {
    fn default() -> Self {
        Self {
            jac: [[0.0; N]; N],
            piv: [0; N],
            dfdt: [0.0; N],
        }
    }
}

impl<const N: usize> Method<N> for Stages<N> {
    const Q: f64 = 4.0;
    const BETA: f64 = 0.0;
    const GROW: f64 = 6.0;

    #[inline(always)]
    fn attempt(&mut self, f: &impl Derivative<N>, from: &Point<N>, h: f64, x1: &mut [f64; N]) -> Option<[f64; N]> {
        let (t, x, f0) = (from.t, &from.x, &from.f);
        f.linearise(t, x, &mut self.jac, &mut self.dfdt);
        let fac = 1.0 / (h * GAMMA);
        for i in 0..N {
            for j in 0..N {
                self.jac[i][j] = -self.jac[i][j];
            }
            self.jac[i][i] += fac;
        }
        if !lu_factor(&mut self.jac, &mut self.piv) {
            return None;
        }
        let (lu, piv, ft) = (&self.jac, &self.piv, &self.dfdt);
        let inv_h = 1.0 / h;
        let mut y = [0.0; N];
        let mut dy = [0.0; N];
        let (mut k1, mut k2, mut k3, mut k4, mut k5, mut k6) =
            ([0.0; N], [0.0; N], [0.0; N], [0.0; N], [0.0; N], [0.0; N]);
        for i in 0..N {
            k1[i] = f0[i] + h * D1 * ft[i];
        }
        lu_solve(lu, piv, &mut k1);
        for i in 0..N {
            y[i] = x[i] + A21 * k1[i];
        }
        f.at(t + C2 * h, &y, &mut dy);
        for i in 0..N {
            k2[i] = dy[i] + inv_h * C21 * k1[i] + h * D2 * ft[i];
        }
        lu_solve(lu, piv, &mut k2);
        for i in 0..N {
            y[i] = x[i] + A31 * k1[i] + A32 * k2[i];
        }
        f.at(t + C3 * h, &y, &mut dy);
        for i in 0..N {
            k3[i] = dy[i] + inv_h * (C31 * k1[i] + C32 * k2[i]) + h * D3 * ft[i];
        }
        lu_solve(lu, piv, &mut k3);
        for i in 0..N {
            y[i] = x[i] + A41 * k1[i] + A42 * k2[i] + A43 * k3[i];
        }
        f.at(t + C4 * h, &y, &mut dy);
        for i in 0..N {
            k4[i] = dy[i] + inv_h * (C41 * k1[i] + C42 * k2[i] + C43 * k3[i]) + h * D4 * ft[i];
        }
        lu_solve(lu, piv, &mut k4);
        for i in 0..N {
            y[i] = x[i] + A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i];
        }
        let t1 = (t + h).min(f.t_cap());
        f.at(t1, &y, &mut dy);
        for i in 0..N {
            k5[i] = dy[i] + inv_h * (C51 * k1[i] + C52 * k2[i] + C53 * k3[i] + C54 * k4[i]);
        }
        lu_solve(lu, piv, &mut k5);
        for i in 0..N {
            y[i] += k5[i];
        }
        f.at(t1, &y, &mut dy);
        for i in 0..N {
            k6[i] = dy[i] + inv_h * (C61 * k1[i] + C62 * k2[i] + C63 * k3[i] + C64 * k4[i] + C65 * k5[i]);
        }
        lu_solve(lu, piv, &mut k6);
        for i in 0..N {
            x1[i] = y[i] + k6[i];
        }
        // The embedded (3rd-order) solution is y; their difference k6 is the error estimate.
        Some(k6)
    }

    #[inline(always)]
    fn accept(&mut self, f: &impl Derivative<N>, t1: f64, x1: &[f64; N]) -> [f64; N] {
        let mut f1 = [0.0; N];
        f.at(t1, x1, &mut f1);
        f1
    }

    fn dense(&self, theta: f64, h: f64, from: &Point<N>, to: &Point<N>, out: &mut [f64; N]) {
        let (x0, f0, x1, f1) = (&from.x, &from.f, &to.x, &to.f);
        // Cubic Hermite interpolation of (x0, f0) and (x1, f1).
        let t2 = theta * theta;
        let t3 = t2 * theta;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + theta;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = t3 - t2;
        for i in 0..N {
            out[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
        }
    }
}
