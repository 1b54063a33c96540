//! `steerfeel`: the command-line program (thin layer over the steerfeel library).
//!
//! Exit codes, mapped in one place ([`exit_code`]) from the library's [`ErrorClass`]: 0 success,
//! 1 the run failed, 2 bad usage or input, 3 an output that could not be written, 130 interrupted.

mod calibrate;
mod feel;
mod figures;
mod html;
mod identify;
mod limits;
mod matching;
mod output;
mod paper;
mod params;
mod plot;
mod progress;
mod scaling;
mod search;
mod simulate;
mod solver;
#[cfg(test)]
mod testing;

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use steerfeel::ErrorClass;

/// Steering feel simulator: column EPS and steer-by-wire (HWA, RWA) models, and the paper's
/// experiment that finds the HWA motor torque matching the EPS steering wheel motion.
#[derive(Debug, Parser)]
#[command(name = "steerfeel", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    #[command(flatten)]
    global: progress::GlobalOptions,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the paper's experiment (stages a and b): Table 1, tau_HWA, s_EPS2HWA.
    Paper(paper::PaperArgs),
    /// Simulate one system under one input and write its trajectory as CSV.
    Simulate(simulate::SimulateArgs),
    /// Fit parameters to the paper's published results or to measured trajectories.
    Calibrate(calibrate::CalibrateArgs),
    /// Identify parameters from bench logs with their uncertainty (and s* for an HWA), or write
    /// the bench protocol.
    Identify(identify::IdentifyArgs),
    /// Print a parameter set as a documented TOML file (default: the embedded set).
    Params(params::ParamsArgs),
    /// The scaling study of Eq. 5.3: s* over the HWA/EPS parameter ratios, one at a time or over
    /// a Sobol' design with its sensitivity indices.
    Scaling(scaling::ScalingArgs),
    /// The transient phase: the HWA motor torque that matches the EPS inside the excitation
    /// window too (strategies scale, filter, emulation), its comparison and the ECU data.
    Match(matching::MatchArgs),
    /// Steering feel, EPS against SBW: one manoeuvre (weave, transition, parking) on both cars,
    /// the figures of each and their difference, the RWA's tracking, a latency sweep.
    Feel(feel::FeelArgs),
}

/// An error in what the user gave (exit code 2), as opposed to a run that failed (exit code 1).
#[derive(Debug)]
pub struct BadInput(pub String);

impl std::error::Error for BadInput {}

impl std::fmt::Display for BadInput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// The class of one error of a chain: the CLI's own [`BadInput`] and [`output::WriteFailed`], and
/// the library's errors by [`steerfeel::Error::class`] (a [`solver::DivergedRun`] is its library
/// error with a hint); `None` for an error that is none of these (a context message).
fn class_of(cause: &(dyn std::error::Error + 'static)) -> Option<ErrorClass> {
    if cause.downcast_ref::<BadInput>().is_some() {
        return Some(ErrorClass::BadInput);
    }
    if cause.downcast_ref::<output::WriteFailed>().is_some() {
        return Some(ErrorClass::OutputFailed);
    }
    cause
        .downcast_ref::<steerfeel::Error>()
        .or_else(|| cause.downcast_ref::<solver::DivergedRun>().map(|d| &d.error))
        .map(steerfeel::Error::class)
}

/// The exit code for an error: 2 for bad usage or input, 1 for a run that failed, 3 for an output
/// that could not be written after the run, 130 for a run stopped on request (the README's table). The outermost error of the chain
/// that has a class decides; an error of none is a run that failed.
fn exit_code(err: &anyhow::Error) -> u8 {
    match err.chain().find_map(class_of) {
        Some(ErrorClass::BadInput) => 2,
        Some(ErrorClass::RunFailed) | None => 1,
        Some(ErrorClass::OutputFailed) => 3,
        Some(ErrorClass::Interrupted) => INTERRUPTED as u8,
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Paper(args) => paper::run(&args, cli.global),
        Command::Simulate(args) => simulate::run(&args, cli.global),
        Command::Calibrate(args) => calibrate::run(&args, cli.global),
        Command::Identify(args) => identify::run(&args),
        Command::Params(args) => params::run(&args),
        Command::Scaling(args) => scaling::run(&args, cli.global),
        Command::Match(args) => matching::run(&args, cli.global),
        Command::Feel(args) => feel::run(&args),
    }
}

/// The exit code after SIGINT or SIGTERM (128 + SIGINT, as shells report an interrupted command).
const INTERRUPTED: i32 = 130;

fn main() -> ExitCode {
    // On SIGINT or SIGTERM no file of an unfinished write is left, temporary ones included.
    let _ = ctrlc::set_handler(|| output::remove_unfinished_and_exit(INTERRUPTED));
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    let outcome = run(cli).map_err(params::name_the_file);
    match &outcome {
        Err(err) if !err.chain().any(|c| c.downcast_ref::<output::StdoutClosed>().is_some()) => output::discard(),
        _ => output::finish(),
    }
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of standard output closed it (`| head`): the run itself went well.
        Err(err) if err.chain().any(|c| c.downcast_ref::<output::StdoutClosed>().is_some()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("steerfeel: error: {err:#}");
            ExitCode::from(exit_code(&err))
        }
    }
}

#[cfg(test)]
mod exit_code_tests {
    use steerfeel::{CoreError, Error};

    use super::*;

    /// The name of a library error's variant (of the core's, for a stepping error). No `_` arm: a
    /// new variant does not compile until it is named here, and then the test below asks for
    /// its row.
    fn variant(e: &Error) -> &'static str {
        match e {
            Error::Io { .. } => "Io",
            Error::ParamsSyntax { .. } => "ParamsSyntax",
            Error::UnknownKey { .. } => "UnknownKey",
            Error::MissingKey { .. } => "MissingKey",
            Error::InvalidValue { .. } => "InvalidValue",
            Error::UnknownParameter { .. } => "UnknownParameter",
            Error::Signal { .. } => "Signal",
            Error::TooLarge { .. } => "TooLarge",
            Error::Malformed { .. } => "Malformed",
            Error::InvalidSetting { .. } => "InvalidSetting",
            Error::Diverged { .. } => "Diverged",
            Error::Stepping(CoreError::Diverged { .. }) => "Stepping(Diverged)",
            Error::Stepping(CoreError::InvalidSetting { .. }) => "Stepping(InvalidSetting)",
            Error::Stepping(CoreError::NoSuchPort { .. }) => "Stepping(NoSuchPort)",
            Error::Stepping(CoreError::Length { .. }) => "Stepping(Length)",
            Error::Stepping(CoreError::StepBudget { .. }) => "Stepping(StepBudget)",
            Error::Stepping(CoreError::Backwards { .. }) => "Stepping(Backwards)",
            Error::Stepping(CoreError::Stopped { .. }) => "Stepping(Stopped)",
            Error::TimeConstant { .. } => "TimeConstant",
            Error::Analysis { .. } => "Analysis",
            Error::StrategyFailed { .. } => "StrategyFailed",
            Error::Optimizer(_) => "Optimizer",
            Error::InCar { .. } => "InCar",
            Error::BenchLog { .. } => "BenchLog",
            Error::FreeParameter { .. } => "FreeParameter",
            Error::TooFewSamples { .. } => "TooFewSamples",
            Error::Identification { .. } => "Identification",
        }
    }

    /// Every variant of [`variant`], in its order.
    const ALL: [&str; 27] = [
        "Io",
        "ParamsSyntax",
        "UnknownKey",
        "MissingKey",
        "InvalidValue",
        "UnknownParameter",
        "Signal",
        "TooLarge",
        "Malformed",
        "InvalidSetting",
        "Diverged",
        "Stepping(Diverged)",
        "Stepping(InvalidSetting)",
        "Stepping(NoSuchPort)",
        "Stepping(Length)",
        "Stepping(StepBudget)",
        "Stepping(Backwards)",
        "Stepping(Stopped)",
        "TimeConstant",
        "Analysis",
        "StrategyFailed",
        "Optimizer",
        "InCar",
        "BenchLog",
        "FreeParameter",
        "TooFewSamples",
        "Identification",
    ];

    /// One error of every variant of the library's (and the core's stepping) errors, each with
    /// the exit code of the README's table.
    fn library_table() -> Vec<(Error, u8)> {
        let text = || String::from("x");
        vec![
            (
                Error::Io {
                    path: "a.toml".into(),
                    source: std::io::Error::from(std::io::ErrorKind::NotFound),
                },
                2,
            ),
            (
                Error::ParamsSyntax {
                    file: text(),
                    message: text(),
                },
                2,
            ),
            (
                Error::UnknownKey {
                    file: text(),
                    key: "eps.rack.dampin".into(),
                    hint: Some(steerfeel::Suggestion("damping".into())),
                },
                2,
            ),
            (
                Error::MissingKey {
                    file: text(),
                    key: text(),
                    expected: text(),
                },
                2,
            ),
            (
                Error::InvalidValue {
                    file: steerfeel::ValueOrigin::SetByPath,
                    key: text(),
                    value: text(),
                    expected: text(),
                },
                2,
            ),
            (
                Error::UnknownParameter {
                    path: "eps.x".into(),
                    hint: None,
                },
                2,
            ),
            (
                Error::Signal {
                    source_name: text(),
                    message: text(),
                },
                2,
            ),
            (
                Error::TooLarge {
                    what: "1e9 s".into(),
                    needed: 1e12,
                    unit: "samples",
                    limit: 1e7,
                    setting: "max_samples",
                },
                2,
            ),
            (
                Error::Malformed {
                    file: text(),
                    message: text(),
                },
                2,
            ),
            (
                Error::InvalidSetting {
                    name: "dt".into(),
                    value: "0".into(),
                    expected: text(),
                },
                2,
            ),
            (
                Error::Diverged {
                    time: 1.0,
                    variable: "omega_wg",
                    value: f64::NAN,
                    step: 1e-5,
                },
                1,
            ),
            (
                Error::Stepping(CoreError::Diverged {
                    time: 1.0,
                    variable: "omega_wg",
                    value: f64::NAN,
                    step: 1e-5,
                }),
                1,
            ),
            (
                Error::Stepping(CoreError::InvalidSetting {
                    name: "dt",
                    value: 0.0,
                    expected: "> 0",
                }),
                2,
            ),
            (
                Error::Stepping(CoreError::NoSuchPort {
                    system: "HWA",
                    port: steerfeel::Port::RackForce,
                    ports: &[],
                }),
                2,
            ),
            (
                Error::Stepping(CoreError::Length {
                    what: "state of the EPS",
                    expected: 4,
                    got: 3,
                }),
                2,
            ),
            (
                Error::Stepping(CoreError::StepBudget {
                    start: 0.0,
                    time: 1e-9,
                    end: 1.0,
                    steps: 10_000,
                }),
                1,
            ),
            (
                Error::Stepping(CoreError::Backwards {
                    time: 1.0,
                    requested: 0.5,
                }),
                2,
            ),
            (Error::Stepping(CoreError::Stopped { time: 0.5 }), 130),
            (Error::TimeConstant { reason: text() }, 1),
            (
                Error::Analysis {
                    what: "weave analysis".into(),
                    reason: "fewer than one full cycle".into(),
                },
                1,
            ),
            (
                Error::StrategyFailed {
                    strategy: "emulation",
                    time: 0.005,
                    value: f64::NAN,
                    reason: "no",
                },
                1,
            ),
            (Error::Optimizer("no".into()), 1),
            (
                Error::InCar {
                    car: "SBW",
                    source: Box::new(Error::Optimizer("no".into())),
                },
                1,
            ),
            (
                Error::BenchLog {
                    file: "bench.csv".into(),
                    line: Some(3),
                    column: Some("t".into()),
                    reason: text(),
                },
                2,
            ),
            (
                Error::FreeParameter {
                    path: "eps.rack.mass".into(),
                    reason: text(),
                },
                2,
            ),
            (Error::TooFewSamples { values: 2, free: 3 }, 2),
            (Error::Identification { reason: text() }, 1),
        ]
    }

    /// Every library error variant gets the code of the README's table (under a context), and so
    /// does one with a divergence hint.
    #[test]
    fn every_library_error_gets_the_code_of_the_readme_table() {
        let table = library_table();
        let named: Vec<&str> = table.iter().map(|(e, _)| variant(e)).collect();
        assert_eq!(named, ALL, "one row per variant, in order");
        for (e, code) in table {
            let name = variant(&e);
            let wrapped = anyhow::Error::new(e).context("while reading");
            assert_eq!(exit_code(&wrapped), code, "{name}: {wrapped:#}");
        }
        let hinted = anyhow::Error::new(solver::DivergedRun {
            error: Error::Stepping(CoreError::StepBudget {
                start: 0.0,
                time: 1e-9,
                end: 1.0,
                steps: 10_000,
            }),
            hint: "try --solver rodas4".into(),
        });
        assert_eq!(exit_code(&hinted), 1, "{hinted:#}");
    }

    /// The command line's own errors, under a context too, and an error of no class.
    #[test]
    fn the_command_lines_errors_get_their_codes() {
        let cases: Vec<(anyhow::Error, u8)> = vec![
            (anyhow::Error::new(BadInput("--range 4,1".into())), 2),
            (
                anyhow::Error::new(output::WriteFailed("out.csv: cannot write".into())),
                3,
            ),
            (anyhow::Error::new(BadInput("inner".into())).context("outer"), 2),
            (anyhow::anyhow!("an error of no class"), 1),
        ];
        for (err, code) in cases {
            assert_eq!(exit_code(&err), code, "{err:#}");
        }
    }
}
