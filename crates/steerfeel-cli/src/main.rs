//! `steerfeel`: the command-line program (thin layer over the steerfeel library).
//!
//! Exit codes, mapped in one place ([`exit_code`]): 0 success, 1 the run failed, 2 bad usage or input.

mod calibrate;
mod feel;
mod figures;
mod html;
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

/// The exit code for an error: 2 for bad usage or input, 1 for a run that failed, 3 for an output
/// that could not be written after the run (the README's table).
fn exit_code(err: &anyhow::Error) -> u8 {
    for cause in err.chain() {
        if cause.downcast_ref::<BadInput>().is_some() {
            return 2;
        }
        if cause.downcast_ref::<output::WriteFailed>().is_some() {
            return 3;
        }
        let library = cause
            .downcast_ref::<steerfeel::Error>()
            .or_else(|| cause.downcast_ref::<solver::DivergedRun>().map(|d| &d.error));
        if let Some(e) = library {
            use steerfeel::Error as E;
            return match e {
                E::Diverged { .. }
                | E::TimeConstant { .. }
                | E::Optimizer(_)
                | E::Analysis { .. }
                | E::StrategyFailed { .. }
                | E::Stepping(steerfeel::CoreError::StepBudget { .. }) => 1,
                E::Io { .. }
                | E::ParamsSyntax { .. }
                | E::UnknownKey { .. }
                | E::MissingKey { .. }
                | E::InvalidValue { .. }
                | E::UnknownParameter { .. }
                | E::Signal { .. }
                | E::Malformed { .. }
                | E::TooLarge { .. }
                | E::InvalidSetting { .. }
                | E::Stepping(_) => 2,
            };
        }
    }
    1
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Paper(args) => paper::run(&args, cli.global),
        Command::Simulate(args) => simulate::run(&args, cli.global),
        Command::Calibrate(args) => calibrate::run(&args, cli.global),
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
    let outcome = run(cli);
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
    use super::*;

    /// The README's exit-code table, row by row: what kind of error gets which code.
    #[test]
    fn each_kind_of_error_gets_the_code_of_the_readme_table() {
        let diverged = steerfeel::Error::Diverged {
            time: 1.0,
            variable: "omega_wg",
            value: f64::NAN,
            step: 1e-5,
        };
        let out_of_steps = steerfeel::Error::Stepping(steerfeel::CoreError::StepBudget {
            start: 0.0,
            time: 1e-9,
            end: 1.0,
            steps: 10_000,
        });
        let too_large = steerfeel::Error::TooLarge {
            what: "1e9 s".into(),
            needed: 1e12,
            unit: "samples",
            limit: 1e7,
            setting: "max_samples",
        };
        let cases: Vec<(anyhow::Error, u8)> = vec![
            (anyhow::Error::new(diverged), 1),
            (anyhow::Error::new(out_of_steps), 1),
            (anyhow::Error::new(steerfeel::Error::Optimizer("no".into())), 1),
            (
                anyhow::Error::new(steerfeel::Error::StrategyFailed {
                    strategy: "emulation",
                    time: 0.005,
                    value: f64::NAN,
                    reason: "no",
                }),
                1,
            ),
            (
                anyhow::Error::new(steerfeel::Error::Analysis {
                    what: "weave analysis".into(),
                    reason: "fewer than one full cycle".into(),
                }),
                1,
            ),
            (anyhow::Error::new(BadInput("--range 4,1".into())), 2),
            (anyhow::Error::new(too_large), 2),
            (
                anyhow::Error::new(steerfeel::Error::UnknownParameter {
                    path: "eps.x".into(),
                    hint: String::new(),
                }),
                2,
            ),
            (
                anyhow::Error::new(output::WriteFailed("out.csv: cannot write".into())),
                3,
            ),
            (anyhow::Error::new(BadInput("inner".into())).context("outer"), 2),
        ];
        for (err, code) in cases {
            assert_eq!(exit_code(&err), code, "{err:#}");
        }
    }
}
