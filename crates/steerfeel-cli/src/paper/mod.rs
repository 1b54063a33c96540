//! `steerfeel paper`: the paper's experiment — its options, the experiment configuration they
//! describe, the run, and where each output goes: the text report ([`text`]) or JSON ([`json`])
//! on stdout, and with `--out` the CSV files ([`csv`]), `summary.json`, the figures and
//! `report.html` ([`report`]).

mod csv;
mod json;
mod report;
mod text;

use std::path::{Path, PathBuf};

use anyhow::Result;
use steerfeel::{
    run_experiment, scaling_coefficient, ExperimentConfig, ExperimentResult, Parameters, ScalingConfig, SolverChoice,
};

use crate::figures::MemberChoice;
use crate::html::command_line;
use crate::output::{OutputPlan, OwnFiles, Transaction};
use crate::params::ParamsArg;
use crate::progress::{Bar, GlobalOptions};
use crate::search::SearchArgs;
use crate::solver::{finish_run, SolverUsed};
use crate::{figures, plot, BadInput};
use report::{report_html, ReportInput};

/// Options of `steerfeel paper`.
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// The parameter set.
    #[command(flatten)]
    pub params: ParamsArg,
    /// The search's solver and settings.
    #[command(flatten)]
    pub search: SearchArgs,
    /// HWA amplitudes of the family [N m], comma separated (default: the paper's 13 of Table 1).
    #[arg(long, value_delimiter = ',', value_name = "A,B,...")]
    pub amplitudes: Option<Vec<f64>>,
    /// Add N evenly spaced amplitudes over [0, T_max] to the family.
    #[arg(long, value_name = "N")]
    pub grid_points: Option<usize>,
    /// No family (Table 1): only s*, its amplitude, error and tau_HWA, from the fast search (one
    /// EPS run and about three HWA runs; the library's `scaling_coefficient`), for a set of your
    /// own in a few tens of milliseconds.
    #[arg(long, conflicts_with_all = ["amplitudes", "grid_points", "members", "out"])]
    pub no_family: bool,
    /// Print the results as one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write trajectories, torques, the table and the momentary error as CSV, the figures as SVG
    /// and PNG, and report.html into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Family members (indices into the grid) drawn in Figs. 4a and 4b besides the refined best
    /// (default: 0,8,11 as in the paper, those the family has).
    #[arg(long, value_delimiter = ',', value_name = "I,J,...")]
    pub members: Option<Vec<usize>>,
}

/// Most `--grid-points`: each is one HWA run of the family (about 5 ms each), so 10 000 take a
/// minute on two cores.
pub const MAX_GRID_POINTS: usize = 10_000;

/// The experiment configuration the options describe (with the first solver of the choice), and
/// the solver choice.
pub fn config(args: &PaperArgs, t_max: f64) -> Result<(ExperimentConfig, SolverChoice)> {
    let mut amplitudes = args
        .amplitudes
        .clone()
        .unwrap_or_else(|| steerfeel::PAPER_AMPLITUDES.to_vec());
    if let Some(n) = args.grid_points {
        if !(2..=MAX_GRID_POINTS).contains(&n) {
            return Err(BadInput(format!(
                "--grid-points {n}: expected 2 to {MAX_GRID_POINTS} (each point is an HWA run)"
            ))
            .into());
        }
        for i in 0..n {
            let a = t_max * i as f64 / (n - 1) as f64;
            if !amplitudes.contains(&a) {
                amplitudes.push(a);
            }
        }
    }
    args.search.experiment_choice(amplitudes)
}

/// Runs `steerfeel paper`.
pub fn run(args: &PaperArgs, global: GlobalOptions) -> Result<()> {
    if args.no_family {
        return run_without_family(args, global);
    }
    let params = args.params.load()?;
    let (config, solver) = config(args, params.excitation().reference_amplitude)?;
    // Before the run, not after it.
    let mut plan = OutputPlan::new().input_if("--params", args.params.params.as_deref());
    if let Some(dir) = &args.out {
        plan = plan.folder("--out", dir, own_files());
    }
    let mut tx = plan.begin()?;
    // Checked before the long run, so a bad --members fails at once.
    let choice = MemberChoice::new(args.members.as_deref(), config.amplitudes.len())?;
    let bar = Bar::new(global);
    let run = solver.run(|solver| {
        run_experiment(
            &params,
            &ExperimentConfig {
                solver,
                ..config.clone()
            },
            &bar,
        )
    });
    bar.finish();
    let (result, used) = finish_run(run, solver, global)?;
    if let Some(dir) = &args.out {
        write_outputs(&result, &used, dir, &mut tx)?;
        let report = ReportOptions {
            choice: &choice,
            params: &params,
            params_source: &args.params.source(),
            command_line: &command_line(std::env::args()),
        };
        write_figures_and_report(&result, &report, dir, &mut tx)?;
    }
    tx.commit()?;
    if args.json {
        crate::output::out!(
            "{}\n",
            serde_json::to_string_pretty(&json::with_solver(&result, &used))?
        )?;
    } else {
        crate::output::out!("{}", text::report_text(&result))?;
    }
    Ok(())
}

/// Runs `steerfeel paper --no-family`: the fast s* alone.
fn run_without_family(args: &PaperArgs, global: GlobalOptions) -> Result<()> {
    let params = args.params.load()?;
    let (experiment, solver) = args.search.experiment_choice(Vec::new())?;
    let first = ScalingConfig::from(&experiment);
    let run = solver.run(|solver| scaling_coefficient(&params, &ScalingConfig { solver, ..first }));
    let config = ScalingConfig {
        solver: run.solver,
        ..first
    };
    let (result, used) = finish_run(run, solver, global)?;
    if args.json {
        let mut v = json::scaling_json(&result, &params, &config);
        used.add_to_json(&mut v);
        crate::output::out!("{}\n", serde_json::to_string_pretty(&v)?)?;
    } else {
        crate::output::out!("{}", text::scaling_text(&result, &params, &config))?;
    }
    Ok(())
}

/// The CSV files and `summary.json` of `--out`.
const DATA_FILES: [&str; 5] = [
    csv::ANGLES,
    csv::TORQUES,
    csv::TABLE,
    csv::MOMENTARY_ERROR,
    "summary.json",
];

/// Every file `paper --out DIR` writes ([`OwnFiles`]): the data, the figures, `report.html`.
fn own_files() -> OwnFiles {
    let mut names = DATA_FILES.to_vec();
    names.push("report.html");
    OwnFiles::new(&names, &figures::paper::STEMS)
}

/// Writes `angles.csv`, `torques.csv`, `table.csv`, `momentary_error.csv` and `summary.json`
/// into `dir` (a folder of the transaction `tx`).
pub fn write_outputs(r: &ExperimentResult, solver: &SolverUsed, dir: &Path, tx: &mut Transaction) -> Result<()> {
    csv::write_all(r, dir, tx)?;
    tx.write(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&json::with_solver(r, solver))?.as_bytes(),
    )
}

/// What the figures and the report need besides the results.
pub struct ReportOptions<'a> {
    /// The members drawn in Figs. 4a and 4b.
    pub choice: &'a MemberChoice,
    /// The parameter set used.
    pub params: &'a Parameters,
    /// Where the parameters came from.
    pub params_source: &'a str,
    /// The command line.
    pub command_line: &'a str,
}

/// Writes each figure as `STEM.svg` and `STEM.png`, then `report.html`, into `dir` (a folder of
/// the transaction `tx`).
pub fn write_figures_and_report(
    r: &ExperimentResult,
    options: &ReportOptions<'_>,
    dir: &Path,
    tx: &mut Transaction,
) -> Result<()> {
    let mut drawn = Vec::new();
    for fig in figures::paper_figures(r, options.choice) {
        let svg = plot::stage_figure(&fig, dir, tx)?;
        drawn.push((fig, svg));
    }
    let html = report_html(&ReportInput {
        result: r,
        params: options.params,
        params_source: options.params_source,
        command_line: options.command_line,
        figures: &drawn,
    });
    tx.write(&dir.join("report.html"), html.as_bytes())
}
