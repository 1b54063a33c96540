//! The solver choice: [`SolverConfig`] (RK4, Dopri5, Rodas4) and the [`Integrator`] trait that
//! [`crate::simulate`] and the experiment are generic over.

use std::fmt;

use crate::adaptive::Tolerances;
use crate::dopri5::Dopri5;
use crate::error::{Error, Result};
use crate::rk4::{Rk4, Sampling};
use crate::rosenbrock::Rodas4;
use crate::system::{Jacobian, System};

/// Anything that integrates `S` from `x0` at t = 0 over a [`Sampling`], reporting every sample.
pub trait Integrator<S: System<N>, const N: usize> {
    /// Integrates, calling `observe(k, t, x)` at sample `k`; returns the state at `t_end`.
    fn solve<F: FnMut(usize, f64, &[f64; N])>(
        &self,
        system: &S,
        x0: [f64; N],
        sampling: Sampling,
        observe: F,
    ) -> Result<[f64; N]>;
}

/// Implements [`Integrator`] for a solver type with an inherent `integrate` of the same shape;
/// `$bound` is what the solver needs of the system (`System` or `Jacobian`).
macro_rules! integrator_via_integrate {
    ($solver:ty, $bound:ident) => {
        impl<S: $bound<N>, const N: usize> Integrator<S, N> for $solver {
            fn solve<F: FnMut(usize, f64, &[f64; N])>(
                &self,
                system: &S,
                x0: [f64; N],
                sampling: Sampling,
                observe: F,
            ) -> Result<[f64; N]> {
                self.integrate(system, x0, sampling, observe)
            }
        }
    };
}

integrator_via_integrate!(Rk4, System);
integrator_via_integrate!(Dopri5, System);
integrator_via_integrate!(Rodas4, Jacobian);

/// Which solver integrates the models, with its settings.
///
/// The default is [`SolverConfig::DEFAULT`]: Dopri5 at rtol 1e-6, atol 1e-8, the fastest setting
/// measured that meets the default accuracy, which is:
///
/// * the performance issue's: the final steering wheel angle of a 5 s EPS run under the 4.5 N m
///   pulse within 1e-6 (relative) of RK4 at dt = 1e-6 s. Measured on the three parameter sets
///   that come with steerfeel: 5.6e-8 on the default, 1.7e-7 on `params/literature.toml`, 8.3e-7
///   on `params/in-range.toml` (the thinnest margin; at 1e-7 / 1e-9 it is 5.4e-8);
/// * `steerfeel paper` printing the digits it prints with RK4 at the paper's 1e-5 s: every figure
///   within 0.1 of its last printed digit of RK4 at 1e-6 s on the default set
///   (`cargo run --release -p steerfeel --example paper_digits`).
///
/// Tighter settings cost time where it counts: the default set's HWA has a lightly damped mode
/// (about -4 +- 2150i rad/s) that the solver follows to its tolerance, 29 000 steps per 5.5 s run
/// at 1e-6 and 45 000 at 1e-7, so the whole paper run takes 80 ms against 120 ms. RK4 at dt = 1e-4
/// s meets the accuracy on these sets as fast, but only by luck of their stiffness (it has no
/// error control); Rodas4 takes 3 to 4 times as long (the stiff modes must be followed for
/// accuracy, so an implicit step buys no larger steps). See the README's Performance section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolverConfig {
    /// The paper's fixed-step classical RK4.
    Rk4(Rk4),
    /// Dormand-Prince 5(4), explicit, error-controlled.
    Dopri5(Dopri5),
    /// Rodas4, a stiff (Rosenbrock) 4th-order solver with the analytic Jacobian.
    Rodas4(Rodas4),
}

/// The solver names accepted by [`SolverConfig::from_name`] (and `--solver`).
pub const SOLVER_NAMES: [&str; 3] = ["rk4", "dopri5", "rodas4"];

impl SolverConfig {
    /// The default relative tolerance of the adaptive solvers.
    pub const DEFAULT_RTOL: f64 = 1e-6;
    /// The default absolute tolerance of the adaptive solvers (rad, m, rad/s, m/s).
    pub const DEFAULT_ATOL: f64 = 1e-8;
    /// The default solver.
    pub const DEFAULT: SolverConfig = SolverConfig::Dopri5(Dopri5 {
        tol: Tolerances {
            rtol: Self::DEFAULT_RTOL,
            atol: Self::DEFAULT_ATOL,
        },
    });

    /// Builds a solver by name (`rk4`, `dopri5`, `rodas4`): `dt` is used by RK4 only, the
    /// tolerances by the adaptive solvers only.
    pub fn from_name(name: &str, dt: f64, rtol: f64, atol: f64) -> Result<Self> {
        match name {
            "rk4" => Ok(Self::Rk4(Rk4::new(dt)?)),
            "dopri5" => Ok(Self::Dopri5(Dopri5::new(rtol, atol)?)),
            "rodas4" => Ok(Self::Rodas4(Rodas4::new(rtol, atol)?)),
            other => Err(Error::InvalidSetting {
                name: "solver".into(),
                value: other.into(),
                expected: format!("one of {}", SOLVER_NAMES.join(", ")),
            }),
        }
    }

    /// Builds a solver from optional settings, by the rule of the command line and of fit specs:
    /// a `name` selects the solver; without one, `dt` alone selects RK4 and nothing selects
    /// [`SolverConfig::DEFAULT`]; unset values take their defaults (RK4's dt 1e-5 s,
    /// [`SolverConfig::DEFAULT_RTOL`], [`SolverConfig::DEFAULT_ATOL`]). A step given to an adaptive
    /// solver, or tolerances to RK4, are [`Error::InvalidSetting`]s named `{key_prefix}dt`,
    /// `{key_prefix}rtol` or `{key_prefix}atol` (`--` on the command line, `settings.` in a spec).
    pub fn from_options(
        name: Option<&str>,
        dt: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
        key_prefix: &str,
    ) -> Result<Self> {
        let name = match (name, dt) {
            (Some(name), _) => name,
            (None, Some(_)) => "rk4",
            (None, None) => Self::DEFAULT.name(),
        };
        let mismatch = |key: &str, value: f64, expected: String| {
            Err(Error::InvalidSetting {
                name: format!("{key_prefix}{key}"),
                value: value.to_string(),
                expected,
            })
        };
        if name == "rk4" {
            if let Some((key, value)) = rtol.map(|r| ("rtol", r)).or(atol.map(|a| ("atol", a))) {
                return mismatch(key, value, "no rtol/atol with the rk4 solver (it takes dt)".into());
            }
        } else if let Some(dt) = dt {
            return mismatch(
                "dt",
                dt,
                format!("no dt with the {name} solver (it takes rtol/atol; dt is rk4's step)"),
            );
        }
        Self::from_name(
            name,
            dt.unwrap_or(1e-5),
            rtol.unwrap_or(Self::DEFAULT_RTOL),
            atol.unwrap_or(Self::DEFAULT_ATOL),
        )
    }

    /// The solver's name as [`SolverConfig::from_name`] takes it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rk4(_) => "rk4",
            Self::Dopri5(_) => "dopri5",
            Self::Rodas4(_) => "rodas4",
        }
    }

    /// The fixed step of RK4, if this is RK4.
    pub fn dt(&self) -> Option<f64> {
        match self {
            Self::Rk4(r) => Some(r.dt),
            _ => None,
        }
    }

    /// The tolerances of an adaptive solver.
    pub fn tolerances(&self) -> Option<Tolerances> {
        match self {
            Self::Rk4(_) => None,
            Self::Dopri5(s) => Some(s.tol),
            Self::Rodas4(s) => Some(s.tol),
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Rk4(r) => Rk4::new(r.dt).map(|_| ()),
            Self::Dopri5(s) => s.tol.validate(),
            Self::Rodas4(s) => s.tol.validate(),
        }
    }
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl fmt::Display for SolverConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Rk4(r) => write!(f, "RK4 dt = {} s", r.dt),
            Self::Dopri5(s) => write!(f, "Dopri5 rtol = {:e}, atol = {:e}", s.tol.rtol, s.tol.atol),
            Self::Rodas4(s) => write!(f, "Rodas4 rtol = {:e}, atol = {:e}", s.tol.rtol, s.tol.atol),
        }
    }
}

impl From<Rk4> for SolverConfig {
    fn from(r: Rk4) -> Self {
        Self::Rk4(r)
    }
}

impl<S: Jacobian<N>, const N: usize> Integrator<S, N> for SolverConfig {
    fn solve<F: FnMut(usize, f64, &[f64; N])>(
        &self,
        system: &S,
        x0: [f64; N],
        sampling: Sampling,
        observe: F,
    ) -> Result<[f64; N]> {
        match self {
            Self::Rk4(s) => s.integrate(system, x0, sampling, observe),
            Self::Dopri5(s) => s.integrate(system, x0, sampling, observe),
            Self::Rodas4(s) => s.integrate(system, x0, sampling, observe),
        }
    }
}
