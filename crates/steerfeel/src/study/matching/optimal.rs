//! The `optimal` strategy: the offline optimum, a piecewise-linear HWA torque T_em'(t) that
//! minimises the momentary relative error of Eq. 4.2 over [0, 5 tau_HWA] by least squares, with
//! a penalty on the torque rate. It knows the whole reference (non-causal): the lower bound that
//! shows how far the real-time strategies are from the best any torque can do.
//!
//! # The problem
//!
//! The torque is piecewise linear between knots `t_j` with values `u_j` ([`KnotGrid`]); the
//! unknowns are the `u_j`. With `theta_k(u)` the HWA steering wheel angle at the error samples
//! and `y_k` the EPS's, the cost is
//!
//! `F(u) = (1/n) sum_k ((theta_k(u) - y_k) / y_k)^2 + rho (tau / A^2) int (dT_em'/dt)^2 dt`
//!
//! (the first term Eq. 4.2 squared without the 100 %, over every sample of [0, 5 tau_HWA] where
//! `y_k != 0`; the second the torque rate, made dimensionless by the excitation duration tau and
//! the reference's peak A, with weight `rho` = [`OptimalConfig::rate_weight`]).
//!
//! # Gauss-Newton on the HWA linearised along its trajectory
//!
//! The HWA is nearly linear in its motor torque (its nonlinearities, the worm's friction and
//! flank contact, change slowly with the torque), so `theta(u + du) ~ theta(u) + S du` with `S`
//! the sensitivity of the angle samples to the knots. `S` comes from the HWA's equations
//! (3.6 to 3.9) linearised along the simulated trajectory: on each interval of a grid of half the
//! error sample interval, `dx' = A dx + b du` with `A` the model's analytic Jacobian (the mean of
//! its values at the interval's ends) and `b` the motor torque's column; the torque being linear
//! over the interval, the exact transition of this linear system is one matrix exponential (the
//! core's [`expm`]) of the augmented 10 x 10 system `[x, u, du]` ([`interval_transition`]),
//! which handles the stiff modes (the shaft and the mesh near 1 kHz, the friction's steep slope
//! at rest) at any step. All knots' sensitivities are propagated together; the normal equations
//! are summed sample by sample, so `S` is never stored. Each step solves them (a tiny Levenberg term keeps them
//! positive definite), and the new torque is judged by a real simulation of the nonlinear HWA;
//! a step that does not lower `F` is halved. The iteration stops when `F` falls by less than
//! [`OptimalConfig::relative_improvement`], at the latest after [`OptimalConfig::max_iterations`].

use steerfeel_core::{expm, Hwa, HwaPorts, Sampling, SolverConfig, System};

use crate::error::{Error, Result};
use crate::input::{Inputs, Signal, Table};
use crate::run::simulate;

/// Most knots of the optimal torque (263 on the default set; its dense solve is cubic in them:
/// 600 take about a second an iteration).
pub const MAX_KNOTS: usize = 600;

/// How the optimum is searched.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptimalConfig {
    /// Knot spacing over the excitation window and [`Self::fine_margin`] after it [s].
    /// Default 2.5 ms: fine enough to shape the first milliseconds, where Eq. 4.2 divides by
    /// an angle of microradians, and a divisor of the paper's 125 ms so the pulse's falling edge
    /// lies on a knot.
    pub fine_spacing: f64,
    /// How long after the excitation window the fine spacing lasts [s]. Default 25 ms (the
    /// response to the falling edge).
    pub fine_margin: f64,
    /// Knot spacing from there to [`Self::middle_until`] [s]. Default 10 ms: about ten knots per
    /// period of the EPS's rack and torsion modes (8 to 13 Hz), which ring after the pulse.
    pub middle_spacing: f64,
    /// End of the middle spacing, in units of tau_HWA. Default 1.5 (the ringing has died out).
    pub middle_until_tau_hwa: f64,
    /// Knot spacing for the rest of [0, 5 tau_HWA], where the angle decays slowly [s]. Default 50 ms.
    pub coarse_spacing: f64,
    /// The torque rate penalty's weight rho (dimensionless, see the module doc). Default 1e-7,
    /// chosen by its effect on the default set and the five differing ones of the tests: at
    /// 1e-9 the fit is 0.006 % / 0.003 % on the default set, but on the heavier HWAs it kicks
    /// the motor at t = 0 with up to 3 times the emulation's peak torque; at 1e-7 the peak
    /// |dT/dt| is the other strategies' on the default set (the first value from rest, 4.5 N m
    /// over one period) and within 1.45 times the emulation's on the others, at 0.04 % / 0.014 %
    /// on the default set; at 1e-6 the window error doubles again.
    pub rate_weight: f64,
    /// Most Gauss-Newton steps. Default 4.
    pub max_iterations: usize,
    /// The iteration stops when a step lowers the cost by less than this fraction. Default 0.01.
    pub relative_improvement: f64,
}

impl Default for OptimalConfig {
    fn default() -> Self {
        Self {
            fine_spacing: 2.5e-3,
            fine_margin: 25e-3,
            middle_spacing: 10e-3,
            middle_until_tau_hwa: 1.5,
            coarse_spacing: 50e-3,
            rate_weight: 1e-7,
            max_iterations: 4,
            relative_improvement: 0.01,
        }
    }
}

/// The knots of the piecewise-linear torque, each on the linearisation grid.
#[derive(Debug, Clone, PartialEq)]
pub struct KnotGrid {
    /// The grid step h_g (half the error sample interval) [s].
    pub grid_step: f64,
    /// Each knot's index on the grid (t_j = index h_g), from 0, increasing.
    pub indices: Vec<usize>,
}

impl KnotGrid {
    /// Knots from t = 0 to at least `window_end`: `config.fine_spacing` over
    /// [0, `excitation` + `config.fine_margin`], `config.middle_spacing` to
    /// `config.middle_until_tau_hwa` tau_HWA, `config.coarse_spacing` after; each spacing rounded
    /// to a whole number of grid steps (at least one).
    pub fn new(config: &OptimalConfig, grid_step: f64, excitation: f64, tau_hwa: f64, window_end: f64) -> Self {
        let steps = |spacing: f64| ((spacing / grid_step).round() as usize).max(1);
        let (fine, middle, coarse) = (
            steps(config.fine_spacing),
            steps(config.middle_spacing),
            steps(config.coarse_spacing),
        );
        let fine_end = excitation + config.fine_margin;
        let middle_end = config.middle_until_tau_hwa * tau_hwa;
        let last = (window_end / grid_step).ceil() as usize;
        let mut indices = vec![0usize];
        let mut m = 0usize;
        while m < last {
            let t = m as f64 * grid_step;
            m += if t < fine_end - 1e-12 {
                fine
            } else if t < middle_end {
                middle
            } else {
                coarse
            };
            indices.push(m);
        }
        Self { grid_step, indices }
    }

    /// The knot times [s].
    pub fn times(&self) -> Vec<f64> {
        self.indices.iter().map(|&m| m as f64 * self.grid_step).collect()
    }

    /// Number of knots.
    pub fn len(&self) -> usize {
        self.indices.len()
    }

    /// Whether there is no knot (never, for a grid built by [`KnotGrid::new`]).
    pub fn is_empty(&self) -> bool {
        self.indices.is_empty()
    }

    /// The knots whose hat functions are non-zero at grid point `n`, with their values there:
    /// `(j, 1 - w), (j + 1, w)` for `m_j <= n < m_(j+1)`, the last knot alone (held) beyond.
    fn basis_at(&self, n: usize) -> [(usize, f64); 2] {
        let k = self.indices.partition_point(|&m| m <= n);
        let j = k - 1; // indices[0] = 0 <= n
        if j + 1 >= self.indices.len() {
            return [(j, 1.0), (j, 0.0)];
        }
        let (a, b) = (self.indices[j], self.indices[j + 1]);
        let w = (n - a) as f64 / (b - a) as f64;
        [(j, 1.0 - w), (j + 1, w)]
    }
}

/// The optimum found, and how the search went.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimalTorque {
    /// The knots.
    pub knots: KnotGrid,
    /// The torque at each knot [N m].
    pub values: Vec<f64>,
    /// The cost F before the first step and after each accepted one.
    pub cost_history: Vec<f64>,
}

impl OptimalTorque {
    /// The torque as a piecewise-linear table (t [s], T_em' [N m]).
    pub fn table(&self) -> Result<Table> {
        Table::new(self.knots.times(), self.values.clone(), "optimal torque")
    }
}

/// What the optimum is fitted to.
#[derive(Debug, Clone, Copy)]
pub struct Target<'a> {
    /// The EPS steering wheel angle at the error samples, from t = 0 [rad].
    pub eps_angle: &'a [f64],
    /// The error sample interval [s].
    pub sample_interval: f64,
    /// The excitation duration tau [s].
    pub excitation: f64,
    /// tau_HWA [s].
    pub tau_hwa: f64,
    /// The reference torque, the first guess and the scale of the rate penalty.
    pub reference: &'a Signal,
}

/// The HWA under a knot torque: its state at every grid point.
struct Run {
    states: Vec<[f64; 8]>,
    cost: f64,
    /// The relative residuals `(theta_k - y_k) / y_k` at the error samples (0 where `y_k = 0`).
    residuals: Vec<f64>,
}

/// The grid points per error sample.
const GRID_PER_SAMPLE: usize = 2;

/// Searches the optimal torque for `target` on the HWA `hwa`, every trial simulated with `solver`.
pub fn optimal_torque(
    hwa: &Hwa,
    target: &Target<'_>,
    solver: SolverConfig,
    config: &OptimalConfig,
) -> Result<OptimalTorque> {
    let n_samples = target.eps_angle.len();
    if n_samples < 2 {
        return Err(Error::InvalidSetting {
            name: "window".into(),
            value: n_samples.to_string(),
            expected: "at least two error samples".into(),
        });
    }
    let grid_step = target.sample_interval / GRID_PER_SAMPLE as f64;
    let window_end = (n_samples - 1) as f64 * target.sample_interval;
    let knots = KnotGrid::new(config, grid_step, target.excitation, target.tau_hwa, window_end);
    let times = knots.times();
    // The normal equations are dense in the knots (a solve is cubic in their count): a window
    // far longer than a steering HWA's (263 knots on the default set) fails this strategy alone.
    if times.len() > MAX_KNOTS {
        return Err(Error::Optimizer(format!(
            "the optimal torque over [0, {} s] needs {} knots, more than the {MAX_KNOTS} its dense \
             least-squares solve takes in reasonable time (tau_HWA = {} s)",
            steerfeel_core::Num(window_end),
            times.len(),
            steerfeel_core::Num(target.tau_hwa)
        )));
    }
    let mut values: Vec<f64> = times.iter().map(|&t| target.reference.value(t)).collect();
    let peak = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let scale = if peak > 0.0 { peak } else { 1.0 };
    let penalty = Penalty::new(&knots, config.rate_weight * target.excitation / (scale * scale));
    let eval = |values: &[f64]| -> Result<Run> {
        let table = Table::new(times.clone(), values.to_vec(), "optimal torque")?;
        run(hwa, &table, target, grid_step, solver).map(|mut r| {
            r.cost += penalty.value(values);
            r
        })
    };
    let mut current = eval(&values)?;
    let mut history = vec![current.cost];
    for _ in 0..config.max_iterations {
        let (mut normal, mut gradient) = normal_equations(hwa, &knots, &current, target.eps_angle);
        penalty.add(&values, &mut normal, &mut gradient);
        let step = solve_levenberg(&normal, &gradient)?;
        let mut accepted = None;
        let mut fraction = 1.0;
        for _ in 0..3 {
            let trial: Vec<f64> = values.iter().zip(&step).map(|(u, d)| u - fraction * d).collect();
            let r = eval(&trial)?;
            if r.cost < current.cost {
                accepted = Some((trial, r));
                break;
            }
            fraction *= 0.5;
        }
        let Some((trial, r)) = accepted else { break };
        let improvement = (current.cost - r.cost) / current.cost;
        values = trial;
        current = r;
        history.push(current.cost);
        if improvement < config.relative_improvement {
            break;
        }
    }
    Ok(OptimalTorque {
        knots,
        values,
        cost_history: history,
    })
}

/// Simulates the HWA under `table` with its state at every grid point, and the fit's cost.
fn run(hwa: &Hwa, table: &Table, target: &Target<'_>, grid_step: f64, solver: SolverConfig) -> Result<Run> {
    let n_samples = target.eps_angle.len();
    let sampling = Sampling {
        t_end: (n_samples - 1) as f64 * target.sample_interval,
        interval: grid_step,
    };
    let traj = simulate(hwa, &Inputs::motor(Signal::Table(table.clone())), solver, sampling)?;
    let states: Vec<[f64; 8]> = (0..traj.len())
        .map(|k| {
            let mut x = [0.0; 8];
            x.copy_from_slice(traj.row(k));
            x
        })
        .collect();
    let mut residuals = vec![0.0; n_samples];
    let mut sum = 0.0;
    let mut count = 0usize;
    for (k, (&y, r)) in target.eps_angle.iter().zip(&mut residuals).enumerate() {
        let Some(x) = states.get(k * GRID_PER_SAMPLE) else {
            break;
        };
        if y != 0.0 {
            *r = (x[Hwa::STEERING_WHEEL_ANGLE] - y) / y; // Eq. 4.2 without the 100 %
            sum += *r * *r;
            count += 1;
        }
    }
    if count == 0 || states.len() < (n_samples - 1) * GRID_PER_SAMPLE + 1 {
        return Err(Error::TimeConstant {
            reason: "the EPS reference stays at 0 over [0, 5 tau_HWA]: its relative error is undefined".into(),
        });
    }
    Ok(Run {
        states,
        cost: sum / count as f64,
        residuals,
    })
}

/// The rate penalty `c sum_j (u_(j+1) - u_j)^2 / (t_(j+1) - t_j)` (c = rho tau / A^2), the
/// integral of the squared slope of the piecewise-linear torque.
struct Penalty {
    /// `c / (t_(j+1) - t_j)` per interval.
    weights: Vec<f64>,
}

impl Penalty {
    fn new(knots: &KnotGrid, c: f64) -> Self {
        Self {
            weights: knots
                .indices
                .windows(2)
                .map(|w| c / ((w[1] - w[0]) as f64 * knots.grid_step))
                .collect(),
        }
    }

    fn value(&self, u: &[f64]) -> f64 {
        self.weights
            .iter()
            .enumerate()
            .map(|(j, w)| w * (u[j + 1] - u[j]).powi(2))
            .sum()
    }

    /// Adds the penalty's Gauss-Newton terms (half its Hessian and half its gradient, as the
    /// normal equations of the residuals carry them) into `normal` and `gradient`.
    fn add(&self, u: &[f64], normal: &mut [Vec<f64>], gradient: &mut [f64]) {
        for (j, &w) in self.weights.iter().enumerate() {
            let d = u[j + 1] - u[j];
            normal[j][j] += w;
            normal[j + 1][j + 1] += w;
            normal[j][j + 1] -= w;
            normal[j + 1][j] -= w;
            gradient[j] -= w * d;
            gradient[j + 1] += w * d;
        }
    }
}

/// The exact transition over one grid interval of `dx' = A dx + b du`, `du` linear from `u0` to
/// `u1`: `dx1 = phi dx0 + g0 u0 + g1 u1`. From `e^(M h)`, `M = [[A, b, 0], [0, 0, 1/h], [0, 0, 0]]`
/// on `[x, u, u1 - u0]`: its top blocks `[phi, G1, G2]` give `g0 = G1 - G2`, `g1 = G2`.
fn interval_transition(a: &[[f64; 8]; 8], b: &[f64; 8], h: f64) -> ([[f64; 8]; 8], [f64; 8], [f64; 8]) {
    let mut m = [[0.0; 10]; 10];
    for i in 0..8 {
        for j in 0..8 {
            m[i][j] = a[i][j] * h;
        }
        m[i][8] = b[i] * h;
    }
    m[8][9] = 1.0;
    let e = expm(&m);
    let mut phi = [[0.0; 8]; 8];
    let (mut g0, mut g1) = ([0.0; 8], [0.0; 8]);
    for i in 0..8 {
        phi[i].copy_from_slice(&e[i][..8]);
        g0[i] = e[i][8] - e[i][9];
        g1[i] = e[i][9];
    }
    (phi, g0, g1)
}

/// The Gauss-Newton normal equations `(S^T W S / n) du = S^T W r / n` of the fit at `run`
/// (W = diag(1 / y_k^2) folded into the relative residuals), the sensitivities `S` propagated
/// along the trajectory and summed sample by sample.
fn normal_equations(hwa: &Hwa, knots: &KnotGrid, run: &Run, eps_angle: &[f64]) -> (Vec<Vec<f64>>, Vec<f64>) {
    let k_count = knots.len();
    let h = knots.grid_step;
    let none = HwaPorts {
        motor_torque: 0.0,
        driver_torque: 0.0,
    };
    let unit = HwaPorts {
        motor_torque: 1.0,
        driver_torque: 0.0,
    };
    // The motor torque's column b: the model's response to a unit input rate, exactly (the
    // model is linear in its inputs, Eq. 3.9).
    let mut b = [0.0; 8];
    hwa.input_rate(0.0, &run.states[0], &none, &unit, &mut b);
    let jac = |x: &[f64; 8]| {
        let mut j = [[0.0; 8]; 8];
        hwa.jacobian(0.0, x, &none, &mut j);
        j
    };
    let mut sens = vec![[0.0f64; 8]; k_count];
    let mut normal = vec![vec![0.0; k_count]; k_count];
    let mut gradient = vec![0.0; k_count];
    let used = eps_angle.iter().filter(|&&y| y != 0.0).count().max(1) as f64;
    let mut row = vec![0.0; k_count];
    let mut jac_prev = jac(&run.states[0]);
    for n in 0..run.states.len() - 1 {
        let jac_next = jac(&run.states[n + 1]);
        let mut a = [[0.0; 8]; 8];
        for i in 0..8 {
            for j in 0..8 {
                a[i][j] = 0.5 * (jac_prev[i][j] + jac_next[i][j]);
            }
        }
        jac_prev = jac_next;
        let (phi, g0, g1) = interval_transition(&a, &b, h);
        let from = knots.basis_at(n);
        let to = knots.basis_at(n + 1);
        // Knots beyond the one active at n + 1 have had no effect yet.
        let active = to[1].0.max(to[0].0) + 1;
        for s in &mut sens[..active] {
            let old = *s;
            for i in 0..8 {
                s[i] = phi[i].iter().zip(&old).map(|(p, o)| p * o).sum();
            }
        }
        for (j, w) in from {
            if w != 0.0 {
                for i in 0..8 {
                    sens[j][i] += g0[i] * w;
                }
            }
        }
        for (j, w) in to {
            if w != 0.0 {
                for i in 0..8 {
                    sens[j][i] += g1[i] * w;
                }
            }
        }
        if (n + 1) % GRID_PER_SAMPLE == 0 {
            let k = (n + 1) / GRID_PER_SAMPLE;
            let y = eps_angle[k];
            if y != 0.0 {
                for (rj, s) in row[..active].iter_mut().zip(&sens[..active]) {
                    *rj = s[Hwa::STEERING_WHEEL_ANGLE] / y;
                }
                let r = run.residuals[k];
                for i in 0..active {
                    let ri = row[i] / used;
                    if ri == 0.0 {
                        continue;
                    }
                    gradient[i] += ri * r;
                    for (nij, rj) in normal[i][..=i].iter_mut().zip(&row[..=i]) {
                        *nij += ri * rj;
                    }
                }
            }
        }
    }
    // The lower triangle was summed; mirror it.
    for i in 1..k_count {
        let (upper, lower) = normal.split_at_mut(i);
        for (j, row) in upper.iter_mut().enumerate() {
            row[i] = lower[0][j];
        }
    }
    (normal, gradient)
}

/// Solves `(N + mu diag(N)) d = g` by Cholesky, `mu` = 1e-9 (a Levenberg term that keeps a knot
/// the angle hardly sees from an unbounded step; far below the terms the fit is made of).
fn solve_levenberg(normal: &[Vec<f64>], gradient: &[f64]) -> Result<Vec<f64>> {
    let n = gradient.len();
    let mut l = normal.to_vec();
    let floor = (0..n).map(|i| normal[i][i]).fold(0.0, f64::max) * 1e-15;
    for (i, row) in l.iter_mut().enumerate() {
        row[i] += 1e-9 * row[i] + floor;
    }
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    for j in 0..n {
        let d = l[j][j] - dot(&l[j][..j], &l[j][..j]);
        if d.is_nan() || d <= 0.0 {
            return Err(Error::Optimizer(format!(
                "the optimal torque's normal equations are not positive definite at knot {j}"
            )));
        }
        let d = d.sqrt();
        l[j][j] = d;
        let (upper, lower) = l.split_at_mut(j + 1);
        let lj = &upper[j];
        for row in lower.iter_mut() {
            row[j] = (row[j] - dot(&row[..j], &lj[..j])) / d;
        }
    }
    let mut z = gradient.to_vec();
    for i in 0..n {
        z[i] = (z[i] - dot(&l[i][..i], &z[..i])) / l[i][i];
    }
    for i in (0..n).rev() {
        let later: f64 = (i + 1..n).map(|k| l[k][i] * z[k]).sum();
        z[i] = (z[i] - later) / l[i][i];
    }
    Ok(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use steerfeel_core::{rk4_step, Rk4Stage};

    #[test]
    fn the_transition_of_a_damped_oscillator_is_exact() {
        // x'' = -w^2 x - 2 z w x' + u, u ramping 0 -> 1 over h: compare with a fine RK4.
        let (w, z, h) = (2.0 * std::f64::consts::PI * 50.0, 0.1, 1e-3);
        let mut a = [[0.0; 8]; 8];
        a[0][1] = 1.0;
        a[1][0] = -w * w;
        a[1][1] = -2.0 * z * w;
        let mut b = [0.0; 8];
        b[1] = 1.0;
        let (phi, g0, g1) = interval_transition(&a, &b, h);
        let x0 = [1e-3, 0.2];
        let want_x = |u0: f64, u1: f64| {
            let mut x = x0;
            let steps = 10_000;
            let dt = h / steps as f64;
            let f = |t: f64, x: &[f64; 2]| [x[1], -w * w * x[0] - 2.0 * z * w * x[1] + u0 + (u1 - u0) * t / h];
            for s in 0..steps {
                let t = s as f64 * dt;
                rk4_step(&mut x, dt, |y, stage| match stage {
                    Rk4Stage::Start => f(t, y),
                    Rk4Stage::Middle => f(t + dt / 2.0, y),
                    Rk4Stage::End => f(t + dt, y),
                });
            }
            x
        };
        let (u0, u1) = (3.0, -1.0);
        let want = want_x(u0, u1);
        for i in 0..2 {
            let got = phi[i][0] * x0[0] + phi[i][1] * x0[1] + g0[i] * u0 + g1[i] * u1;
            // RK4 at 1e-7 s on a 50 Hz mode: its error is ~1e-20 relative; the series 1e-16.
            assert!(
                (got - want[i]).abs() <= 1e-10 * want[i].abs().max(1e-3),
                "{i}: {got} vs {}",
                want[i]
            );
        }
    }

    #[test]
    fn knots_are_fine_in_the_window_and_coarser_after() {
        let c = OptimalConfig::default();
        let g = KnotGrid::new(&c, 5e-4, 0.125, 0.9828, 4.914);
        let t = g.times();
        assert_eq!(t[0], 0.0);
        assert!(*t.last().unwrap() >= 4.914);
        // 2.5 ms up to 150 ms (the pulse's end, 125 ms, on a knot), 10 ms to 1.47 s, 50 ms after.
        assert!(t.iter().any(|&x| (x - 0.125).abs() < 1e-12));
        assert!((t[1] - 2.5e-3).abs() < 1e-12);
        let spacing_at = |x: f64| {
            let j = t.iter().position(|&v| v > x).unwrap();
            t[j] - t[j - 1]
        };
        assert!((spacing_at(0.5) - 0.01).abs() < 1e-12);
        assert!((spacing_at(3.0) - 0.05).abs() < 1e-12);
    }
}
