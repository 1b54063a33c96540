//! The `System` trait: a model gives its derivatives from its state and its inputs; integrators
//! step any system. The Jacobian has a finite-difference default, so a user's own system runs
//! under every solver (Rodas4 included) with `rhs` alone.

use crate::math;
use crate::ports::PortValues;

/// A first-order ODE system `dx/dt = f(t, x, u)` on a fixed-size state `[f64; N]`, with its
/// inputs `u` at explicit ports.
pub trait System<const N: usize> {
    /// The values at the system's input ports (e.g. [`crate::EpsPorts`]).
    type Input: PortValues;

    /// A short name for messages, e.g. `EPS`.
    fn name(&self) -> &'static str;

    /// Names of the state variables, in state order (e.g. `theta_sw`, `omega_sw`).
    fn state_names(&self) -> [&'static str; N];

    /// Writes `f(t, x, u)` into `dx`. Must not allocate; called several times per step.
    fn rhs(&self, t: f64, x: &[f64; N], u: &Self::Input, dx: &mut [f64; N]);

    /// Writes `J[i][j] = d f_i / d x_j` at `(t, x, u)` into `jac` (every entry), for the Rosenbrock
    /// solver. The default is a forward difference with steps `sqrt(eps) max(|x_j|, 1e-3)`; the
    /// steering models give it analytically.
    fn jacobian(&self, t: f64, x: &[f64; N], u: &Self::Input, jac: &mut [[f64; N]; N]) {
        let mut f0 = [0.0; N];
        self.rhs(t, x, u, &mut f0);
        let mut y = *x;
        let mut f1 = [0.0; N];
        let root_eps = math::sqrt(f64::EPSILON);
        for j in 0..N {
            let h = root_eps * x[j].abs().max(1e-3);
            y[j] = x[j] + h;
            self.rhs(t, &y, u, &mut f1);
            y[j] = x[j];
            for i in 0..N {
                jac[i][j] = (f1[i] - f0[i]) / h;
            }
        }
    }

    /// Writes the total time derivative of `f` along the inputs, `df/dt + df/du du/dt`, with
    /// `du` the inputs' slopes at `t`, for the Rosenbrock solver. The default is a forward
    /// difference in `t` and along `du`; the steering models give it exactly (they are linear in
    /// their inputs and do not depend on `t` otherwise).
    fn input_rate(&self, t: f64, x: &[f64; N], u: &Self::Input, du: &Self::Input, dfdt: &mut [f64; N]) {
        let h = 1e-8 * t.abs().max(1.0);
        let (mut f0, mut f1) = ([0.0; N], [0.0; N]);
        self.rhs(t, x, u, &mut f0);
        let shifted = Self::Input::from_fn(|p| u.get(p).unwrap_or(0.0) + h * du.get(p).unwrap_or(0.0));
        self.rhs(t + h, x, &shifted, &mut f1);
        for i in 0..N {
            dfdt[i] = (f1[i] - f0[i]) / h;
        }
    }
}

/// A system whose energy can be audited: stored energy and the powers in and out.
///
/// Energy balance: `d/dt stored_energy = input_power - dissipated_power + coupling_power`,
/// exactly, for the equations as implemented (tests integrate both sides).
pub trait EnergyAudit<const N: usize>: System<N> {
    /// Kinetic plus potential energy relative to the preloaded rest [J].
    fn stored_energy(&self, x: &[f64; N]) -> f64;
    /// Power delivered by the inputs at the ports [W].
    fn input_power(&self, x: &[f64; N], u: &Self::Input) -> f64;
    /// Power dissipated by dampers and friction (>= 0) [W].
    fn dissipated_power(&self, x: &[f64; N]) -> f64;
    /// Power of non-conservative coupling terms that are not dissipation (zero when r_p = C_f) [W].
    fn coupling_power(&self, _x: &[f64; N]) -> f64 {
        0.0
    }
}
