//! steerfeel: column EPS and steer-by-wire (HWA, RWA) steering models, and the experiment of
//! "Driving torque for a steer-by-wire system hand wheel actuator based on the reference driving
//! torque from an electric power steering system" that finds the HWA motor torque whose steering
//! wheel motion matches the EPS.
//!
//! The models, their parameters and the steppers live in the `no_std` crate `steerfeel-core`,
//! re-exported here whole; this crate adds what allocates or touches files.
//!
//! A short tour:
//!
//! * **Parameters** — [`Parameters::embedded`] is the documented default set
//!   (`params/paper.toml`); [`Parameters::from_file`] reads and validates a TOML file; every key
//!   has a unit, the paper's symbol and a default ([`FieldSpec`]).
//! * **Models** — [`Eps`] (Eqs. 3.1 to 3.5), [`Hwa`] (3.6 to 3.9) and [`Rwa`] (3.10 to 3.13), each
//!   a [`System`] whose right-hand side takes its inputs at explicit ports
//!   ([`EpsPorts`], [`HwaPorts`], [`RwaPorts`]); the worm drive contact is [`WormContact`]
//!   (Eqs. 3.16 to 3.28).
//! * **Inputs** — any [`InputSource`]: the open-loop [`Inputs`] of [`Signal`]s (pulse, step, ramp,
//!   sine, CSV table), [`Held`] values, a [`Linear`] ramp, or a closure ([`FromFn`]).
//! * **Running** — [`simulate`] records a [`Trajectory`] with any [`SolverConfig`] ([`Rk4`], the
//!   paper's fixed step; [`Dopri5`], the default; [`Rodas4`] for stiff sets); step by step, a
//!   [`Stepper`] (from [`SolverConfig::stepper`]) or the object-safe [`DynSimulator`] advances a
//!   state to any `t_next` — `simulate` is a loop over the same stepper.
//! * **The experiment** — [`run_experiment`] runs the paper's stages a and b and returns the
//!   family (Table 1), the refined best amplitude, tau_HWA, s_EPS2HWA and the errors
//!   ([`ExperimentResult`]); [`metric`] has Eqs. 4.2 to 4.4 and the time constant.
//! * **Steering feel** — [`feel::run_feel`] runs a manoeuvre ([`feel::Manoeuvre`]: the ISO
//!   13674-1 weave, a transition ramp, parking) on the EPS car and on the SBW car (the car file
//!   `params/car.toml`, [`embedded_car_params`]) and compares their weave figures
//!   ([`feel::weave_figures`]), the RWA's tracking and the loop's stability;
//!   [`feel::latency_sweep`] does it over bus latencies.
//! * **Calibration** — [`calibrate`] fits parameters named by their TOML paths, inside bounds,
//!   to the paper's published results or to measured trajectories ([`CalibrationSpec`]).
//!
//! Simulate a model under the paper's pulse, and under an input of your own (a closure):
//!
//! ```
//! use steerfeel::{simulate, Eps, EpsPorts, FromFn, Inputs, Parameters, Sampling, Signal, SolverConfig};
//! let p = Parameters::embedded();
//! let eps = Eps::new(*p.eps());
//! let sampling = Sampling { t_end: 0.2, interval: 1e-3 };
//! let pulse = Inputs::motor(Signal::pulse(4.5, 0.125));
//! let traj = simulate(&eps, &pulse, SolverConfig::default(), sampling).unwrap();
//! assert!(traj.row(200)[Eps::STEERING_WHEEL_ANGLE] > 0.0);
//!
//! // A driver torque that grows as t^2 while the motor holds 1 N m: any function of time.
//! let custom = FromFn(|t: f64| EpsPorts { motor_torque: 1.0, driver_torque: 20.0 * t * t, rack_force: 0.0 });
//! let traj = simulate(&eps, &custom, SolverConfig::default(), sampling).unwrap();
//! assert!(traj.row(200)[Eps::STEERING_WHEEL_ANGLE] > 0.0);
//! ```
//!
//! Step a model in a loop, as a controller or a co-simulation master would, with the model
//! chosen at run time:
//!
//! ```
//! use steerfeel::{AnySimulator, DynSimulator, Parameters, Port, SolverConfig, SystemKind};
//! let p = Parameters::embedded();
//! let mut hwa = AnySimulator::new(SystemKind::Hwa, p.eps(), p.hwa(), p.rwa(), SolverConfig::default());
//! for k in 1..=200 {
//!     let torque = if k <= 125 { 3.26 } else { 0.0 }; // held over each 1 ms step
//!     hwa.set_input(Port::MotorTorque, torque).unwrap();
//!     hwa.advance(k as f64 * 1e-3).unwrap();
//! }
//! assert!(hwa.state()[0] > 0.0);
//! // The HWA has no rack: a rack force is refused, not ignored.
//! assert!(hwa.set_input(Port::RackForce, 100.0).is_err());
//! ```
//!
//! Run the paper's experiment (stages a and b, the refinement, tau_HWA):
//!
//! ```
//! use steerfeel::{run_experiment, ExperimentConfig, NoProgress, Parameters};
//! let r = run_experiment(&Parameters::embedded(), &ExperimentConfig::default(), &NoProgress).unwrap();
//! assert!(r.criterion_met);
//! println!("s_EPS2HWA = {:.4}, tau_HWA = {:.4} s", r.scaling_coefficient, r.tau_hwa);
//! ```

/// The README's Rust example, compiled and run by `cargo test --doc`.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeExamples;

mod error;
mod input;
mod io;
mod run;
mod study;

pub use error::{core_class, Error, ErrorClass, Result, Suggestion, ValueOrigin};
pub use input::{Inputs, Signal, Table};
pub use io::{
    car_params_from_toml_str, car_params_toml, embedded_car_params, number_text, read_car_params, NumberText,
    Parameters, EMBEDDED_CAR_NAME, EMBEDDED_CAR_TOML, EMBEDDED_NAME, EMBEDDED_TOML, SYSTEMS,
};
pub use run::{
    simulate, simulate_end_stopped, simulate_from, simulate_kind, simulate_kind_from, solver_choice_from_options,
    solver_from_name, solver_from_options, ChosenRun, RunLimits, SolverChoice, SolverSwitch, Trajectory,
};
pub use steerfeel_core::*;
pub use study::calibrate::{
    calibrate, calibration_json, CalibrationProgress, CalibrationResult, CalibrationSpec, FitSettings, FreeParameter,
    ParameterFit, Scale, TargetFit, TargetSpec,
};
pub use study::experiment::paper_figures;
pub use study::experiment::{
    hwa_trajectory, reference_trajectory, run_experiment, ExperimentConfig, ExperimentResult, Member, NoProgress,
    Progress, MAX_HORIZON, PAPER_AMPLITUDES,
};
pub use study::feel;
pub use study::identify;
pub use study::identify::{identify, BenchLog, Identification, IdentifyConfig};
/// The transient phase: HWA torques that match the EPS inside the excitation window too
/// (strategies `scale`, `filter`, `emulation`, `tracking`, `optimal`; see
/// [`matching::match_eps`], [`matching::match_eps_with_model`] and [`matching::study`]).
pub use study::matching;
pub use study::matching::{match_eps, match_eps_with_model, MatchConfig, Matching, Strategy};
pub use study::metric;
pub use study::scaling::{scaling_coefficient, ScalingConfig, ScalingResult};
/// The scaling study of Eq. 5.3: s* over the HWA/EPS parameter ratios and the EPS-side factors,
/// one at a time or over a Sobol' design, with Sobol' indices (see [`scaling::Factor`]).
pub mod scaling {
    pub use crate::study::scaling::{
        check_points, first_order, indices_json, merge_shards, normal_quantile, points_csv, points_header,
        prediction_accuracy, prediction_json, read_points, run_design, saltelli_unit_points, sobol_indices,
        study_indices, sweeps, total_order, Block, Bootstrap, Design, DesignKind, DesignPoint, Estimate, Factor,
        FactorIndices, FactorSweep, Outcome, PointResult, PointRow, PredictionAccuracy, Range, Ratio, SaltelliOutputs,
        Shard, SobolIndices, StudyProgress, MAX_SAMPLES,
    };
    /// The `study.json` format of a study's folder.
    pub use crate::study::scaling::{
        parse_study_json, study_json, BootstrapSettings, Settings, Study, StudyKind, FORMAT, STUDY_JSON,
    };
}
