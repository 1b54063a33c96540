//! steerfeel: column EPS and steer-by-wire (HWA, RWA) steering models, and the experiment that
//! finds the HWA motor torque whose steering wheel motion matches the EPS.
//!
//! A short tour:
//!
//! * **Parameters** — [`Parameters::embedded`] is the documented default set
//!   (`params/paper.toml`); [`Parameters::from_file`] reads and validates a TOML file; every key
//!   has a unit, the paper's symbol and a default ([`FieldSpec`]).
//! * **Models** — [`Eps`] (Eqs. 3.1 to 3.5), [`Hwa`] (3.6 to 3.9) and [`Rwa`] (3.10 to 3.13), each
//!   a [`System`] that writes its derivatives; the worm drive contact is [`WormContact`]
//!   (Eqs. 3.16 to 3.28). Inputs are [`Signal`]s (pulse, step, ramp, sine, CSV table).
//! * **Integration** — [`Rk4`] (the paper's fixed step), [`Dopri5`] (explicit, error-controlled)
//!   and [`Rodas4`] (stiff, Rosenbrock, analytic [`Jacobian`]) step any system on a fixed-size
//!   `[f64; N]` state, stopping at input switch times; [`SolverConfig`] chooses one (default
//!   Dopri5 at rtol 1e-6, atol 1e-8: see [`SolverConfig`] for why); [`simulate`] records a
//!   [`Trajectory`] with any of them.
//! * **The experiment** — [`run_experiment`] runs the paper's stages a and b and returns the
//!   family (Table 1), the refined best amplitude, tau_HWA, s_EPS2HWA and the errors
//!   ([`ExperimentResult`]); [`metric`] has Eqs. 4.2 to 4.4 and the time constant.
//! * **Calibration** — [`calibrate`] fits parameters named by their TOML paths, inside bounds,
//!   to the paper's published results or to measured trajectories ([`CalibrationSpec`]).
//!
//! ```
//! use steerfeel::{simulate, Eps, Inputs, Parameters, Rk4, Sampling, Signal};
//! let p = Parameters::embedded();
//! let eps = Eps::new(p.eps, Inputs::motor(Signal::pulse(4.5, 0.125)));
//! let traj = simulate(&eps, &Rk4 { dt: 1e-5 }, Sampling { t_end: 0.2, interval: 1e-3 }).unwrap();
//! assert!(traj.row(200)[Eps::STEERING_WHEEL_ANGLE] > 0.0);
//! ```

mod error;
mod input;
mod io;
mod run;
mod study;

pub use error::{Error, Result};
pub use input::{Inputs, Signal, Table};
pub use io::{Parameters, EMBEDDED_NAME, EMBEDDED_TOML, SYSTEMS};
pub use run::{simulate, simulate_from, solver_from_name, solver_from_options, Trajectory};
pub use steerfeel_core::*;
pub use study::calibrate::{
    calibrate, CalibrationProgress, CalibrationResult, CalibrationSpec, FitSettings, FreeParameter, ParameterFit,
    Scale, TargetFit, TargetSpec,
};
pub use study::experiment::paper_figures;
pub use study::experiment::{
    hwa_trajectory, reference_trajectory, run_experiment, ExperimentConfig, ExperimentResult, Member, NoProgress,
    Progress, PAPER_AMPLITUDES,
};
pub use study::metric;
