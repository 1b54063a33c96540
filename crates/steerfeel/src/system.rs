//! The `System` trait: a model gives its derivatives; integrators step any system.

/// A first-order ODE system `dx/dt = f(t, x)` on a fixed-size state `[f64; N]`.
pub trait System<const N: usize> {
    /// Names of the state variables, in state order (e.g. `theta_sw`, `omega_sw`).
    fn state_names(&self) -> [&'static str; N];

    /// Writes `f(t, state)` into `dstate`. Must not allocate; called four times per RK4 step.
    fn rhs(&self, t: f64, state: &[f64; N], dstate: &mut [f64; N]);

    /// Times where an input jumps or kinks, sorted ascending; integrators stop on each so every
    /// step sees one smooth piece. Right-continuous inputs: a stage exactly at the end of a piece
    /// is evaluated just below the switch time.
    fn switch_times(&self) -> Vec<f64>;
}

/// A system that also gives the analytic Jacobian `df/dx` of its right-hand side, for the
/// Rosenbrock (linearly implicit) solver.
pub trait Jacobian<const N: usize>: System<N> {
    /// Writes `J[i][j] = d f_i / d x_j` at `(t, state)` into `jac` (every entry is written).
    fn jacobian(&self, t: f64, state: &[f64; N], jac: &mut [[f64; N]; N]);

    /// Writes `df/dt` at `(t, state)` (the inputs' slopes). The default is a forward difference;
    /// the models give it exactly (zero for the paper's pulses).
    fn time_derivative(&self, t: f64, state: &[f64; N], dfdt: &mut [f64; N]) {
        let dt = 1e-8 * t.abs().max(1.0);
        let (mut f0, mut f1) = ([0.0; N], [0.0; N]);
        self.rhs(t, state, &mut f0);
        self.rhs(t + dt, state, &mut f1);
        for i in 0..N {
            dfdt[i] = (f1[i] - f0[i]) / dt;
        }
    }
}

/// A system whose energy can be audited: stored energy and the powers in and out.
///
/// Energy balance: `d/dt stored_energy = input_power - dissipated_power`, exactly, for the
/// equations as implemented (tests integrate both sides).
pub trait EnergyAudit<const N: usize>: System<N> {
    /// Kinetic plus potential energy relative to the preloaded rest [J].
    fn stored_energy(&self, state: &[f64; N]) -> f64;
    /// Power delivered by the external inputs (T_em, T_dr, F_r) at time `t` [W].
    fn input_power(&self, t: f64, state: &[f64; N]) -> f64;
    /// Power dissipated by dampers and friction (>= 0) [W].
    fn dissipated_power(&self, state: &[f64; N]) -> f64;
    /// Power of non-conservative coupling terms that are not dissipation (zero when r_p = C_f) [W].
    fn coupling_power(&self, _state: &[f64; N]) -> f64 {
        0.0
    }
}
