//! `steerfeel paper`: the paper's experiment, its Table 1 and summary as text, JSON and CSV, and
//! with `--out` its figures (SVG, PNG) and a self-contained `report.html`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde_json::json;
use steerfeel::{paper_figures, run_experiment, Eps, ExperimentConfig, ExperimentResult, Hwa, Parameters, Signal};

use crate::figures::MemberChoice;
use crate::output::{write_atomic, Csv};
use crate::progress::{Bar, GlobalOptions};
use crate::report::{command_line, report_html, ReportInput};
use crate::{figures, load_params, plot, BadInput};

/// Options of `steerfeel paper`.
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// Parameter file (default: the embedded params/paper.toml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// The solver and its step or tolerances.
    #[command(flatten)]
    pub solver: crate::solver::SolverArgs,
    /// Interval between the samples the errors are computed on [s].
    #[arg(long, default_value_t = 1e-3)]
    pub sample: f64,
    /// Fraction of the settled angle defining tau_HWA (default 1 - 1/e = 0.6321; the paper
    /// prints 62.31 %, most likely a transposition).
    #[arg(long)]
    pub tau_fraction: Option<f64>,
    /// HWA amplitudes of the family [N m], comma separated (default: the paper's 13 of Table 1).
    #[arg(long, value_delimiter = ',', value_name = "A,B,...")]
    pub amplitudes: Option<Vec<f64>>,
    /// Add N evenly spaced amplitudes over [0, T_max] to the family.
    #[arg(long, value_name = "N")]
    pub grid_points: Option<usize>,
    /// Accuracy of the refined best amplitude [N m].
    #[arg(long, default_value_t = 1e-4)]
    pub refine_tol: f64,
    /// Initial simulation length [s] (extended automatically when 5 tau_HWA needs more).
    #[arg(long, default_value_t = 5.5)]
    pub horizon: f64,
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

/// The experiment configuration the options describe.
pub fn config(args: &PaperArgs, t_max: f64) -> Result<ExperimentConfig> {
    let mut amplitudes = args
        .amplitudes
        .clone()
        .unwrap_or_else(|| steerfeel::PAPER_AMPLITUDES.to_vec());
    if let Some(n) = args.grid_points {
        if n < 2 {
            return Err(BadInput(format!("--grid-points {n}: expected at least 2")).into());
        }
        for i in 0..n {
            let a = t_max * i as f64 / (n - 1) as f64;
            if !amplitudes.contains(&a) {
                amplitudes.push(a);
            }
        }
    }
    let defaults = ExperimentConfig::default();
    Ok(ExperimentConfig {
        amplitudes,
        solver: args.solver.config()?,
        sample_interval: args.sample,
        tau_fraction: args.tau_fraction.unwrap_or(defaults.tau_fraction),
        refine_tolerance: args.refine_tol,
        horizon: args.horizon,
        criterion_pct: defaults.criterion_pct,
    })
}

/// Runs `steerfeel paper`.
pub fn run(args: &PaperArgs, global: GlobalOptions) -> Result<()> {
    let params = load_params(args.params.as_ref())?;
    let config = config(args, params.excitation.reference_amplitude)?;
    // Checked before the long run, so a bad --members fails at once.
    let choice = MemberChoice::new(args.members.as_deref(), config.amplitudes.len())?;
    let bar = Bar::new(global);
    let result = run_experiment(&params, &config, &bar)?;
    bar.finish();
    if let Some(dir) = &args.out {
        write_outputs(&result, dir)?;
        let source = args
            .params
            .as_ref()
            .map_or(steerfeel::EMBEDDED_NAME.to_string(), |p| p.display().to_string());
        let report = ReportOptions {
            choice: &choice,
            params: &params,
            params_source: &source,
            command_line: &command_line(std::env::args()),
        };
        write_figures_and_report(&result, &report, dir)?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&to_json(&result))?);
    } else {
        print!("{}", report_text(&result));
    }
    Ok(())
}

/// Decimals of an amplitude refined to `tolerance` [N m]: those the tolerance fixes, 0 to 5.
fn refined_digits(tolerance: f64) -> usize {
    ((-tolerance.log10() - 1e-9).ceil().max(0.0) as usize).min(5)
}

fn pct(x: f64) -> String {
    format!("{x:.3}")
}

/// The table and the summary as text.
pub fn report_text(r: &ExperimentResult) -> String {
    let mut s = String::new();
    let c = &r.config;
    let _ = writeln!(
        s,
        "steerfeel paper: EPS reference pulse T_max = {} N m for tau = {} s; {}; samples every {} s",
        r.reference_amplitude, r.pulse_duration, c.solver, c.sample_interval
    );
    let _ = writeln!(
        s,
        "\nTable 1. HWA pulse amplitudes and the mean relative error of theta_sw' (Eq. 4.4)\n\
         over [0, 5 tau_HWA] = [0, {:.3} s] ({} samples; t = 0, where the reference is 0, left out)\n",
        r.window_end, r.window_samples
    );
    let _ = writeln!(
        s,
        "{:>7}  {:>15}  {:>15}  {:>10}",
        "index", "amplitude [N m]", "error [%]", "paper [%]"
    );
    for m in &r.family {
        let paper = paper_figures::table1_error(m.amplitude).map_or("-".to_string(), pct);
        let _ = writeln!(
            s,
            "{:>7}  {:>15.5}  {:>15}  {:>10}",
            m.index,
            m.amplitude,
            pct(m.mean_relative_error_pct),
            paper
        );
    }
    // The refined amplitude is known to the refinement's tolerance: print the digits it fixes
    // (4 at the default 1e-4 N m), with the decimal point under the column's.
    let digits = refined_digits(c.refine_tolerance);
    let _ = writeln!(
        s,
        "{:>7}  {:>w$.digits$}{:pad$}  {:>15}  {:>10}",
        "refined",
        r.best.amplitude,
        "",
        pct(r.best.mean_relative_error_pct),
        "-",
        w = 15 - (5 - digits),
        pad = 5 - digits,
    );
    let _ = writeln!(s, "\nSummary{:>44}{:>12}", "steerfeel", "paper");
    let rows: [(&str, String, String); 6] = [
        (
            "best amplitude T_em'Amp [N m]",
            format!("{:.4}", r.best.amplitude),
            format!("{}", paper_figures::BEST_AMPLITUDE),
        ),
        (
            "its mean relative error [%]",
            pct(r.best.mean_relative_error_pct),
            pct(paper_figures::BEST_ERROR_PCT),
        ),
        (
            "tau_HWA [s]",
            format!("{:.4}", r.tau_hwa),
            format!("{}", paper_figures::TAU_HWA),
        ),
        (
            "s_EPS2HWA (Eq. 5.1)",
            format!("{:.4}", r.scaling_coefficient),
            format!("{}", paper_figures::SCALING_COEFFICIENT),
        ),
        (
            "excitation-window error [0, tau] [%]",
            format!("{:.1}", r.excitation_window_error_pct),
            format!("{}", paper_figures::EXCITATION_WINDOW_ERROR_PCT),
        ),
        (
            "criterion Q <= 5 % (Eq. 4.1)",
            (if r.criterion_met { "met" } else { "not met" }).to_string(),
            "met".to_string(),
        ),
    ];
    for (name, ours, theirs) in rows {
        let _ = writeln!(s, "  {name:<39}{ours:>12}{theirs:>12}");
    }
    let _ = writeln!(
        s,
        "\n({} HWA simulations, {} window iterations; tau fraction {:.4})",
        r.hwa_simulations, r.iterations, c.tau_fraction
    );
    s
}

/// The results as one JSON object.
pub fn to_json(r: &ExperimentResult) -> serde_json::Value {
    let family: Vec<_> = r
        .family
        .iter()
        .map(|m| {
            json!({
                "index": m.index,
                "amplitude": m.amplitude,
                "mean_relative_error_pct": m.mean_relative_error_pct,
                "paper_error_pct": paper_figures::table1_error(m.amplitude),
            })
        })
        .collect();
    json!({
        "family": family,
        "best": {
            "amplitude": r.best.amplitude,
            "mean_relative_error_pct": r.best.mean_relative_error_pct,
        },
        "tau_hwa": r.tau_hwa,
        "window_end": r.window_end,
        "scaling_coefficient": r.scaling_coefficient,
        "excitation_window_error_pct": r.excitation_window_error_pct,
        "criterion_met": r.criterion_met,
        "criterion_pct": r.config.criterion_pct,
        "reference_amplitude": r.reference_amplitude,
        "pulse_duration": r.pulse_duration,
        "solver": r.config.solver.name(),
        "dt": r.config.solver.dt(),
        "rtol": r.config.solver.tolerances().map(|t| t.rtol),
        "atol": r.config.solver.tolerances().map(|t| t.atol),
        "sample_interval": r.config.sample_interval,
        "tau_fraction": r.config.tau_fraction,
        "hwa_simulations": r.hwa_simulations,
        "paper": {
            "best_amplitude": paper_figures::BEST_AMPLITUDE,
            "best_error_pct": paper_figures::BEST_ERROR_PCT,
            "tau_hwa": paper_figures::TAU_HWA,
            "scaling_coefficient": paper_figures::SCALING_COEFFICIENT,
            "excitation_window_error_pct": paper_figures::EXCITATION_WINDOW_ERROR_PCT,
        },
    })
}

/// Writes `angles.csv`, `torques.csv`, `table.csv`, `momentary_error.csv` and `summary.json`.
pub fn write_outputs(r: &ExperimentResult, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
    let members: Vec<_> = r.family.iter().chain(std::iter::once(&r.best)).collect();
    let label = |m: &steerfeel::FamilyMember| {
        if m.index == r.family.len() {
            "best".to_string()
        } else {
            format!("j{}", m.index)
        }
    };
    let n = r.reference.len();

    let mut header = vec!["t".to_string(), "theta_sw_eps".to_string()];
    header.extend(members.iter().map(|m| format!("theta_sw_hwa_{}", label(m))));
    let mut angles = Csv::new(&header)?;
    let ref_angle = r.reference.column(Eps::STEERING_WHEEL_ANGLE);
    let member_angles: Vec<Vec<f64>> = members
        .iter()
        .map(|m| m.trajectory.column(Hwa::STEERING_WHEEL_ANGLE))
        .collect();
    for k in 0..n {
        let row = std::iter::once(r.reference.times()[k])
            .chain(std::iter::once(ref_angle[k]))
            .chain(member_angles.iter().map(|a| a[k]));
        angles.row(row.map(Some))?;
    }
    angles.write_to(&dir.join("angles.csv"))?;

    let mut header = vec!["t".to_string(), "t_em_eps".to_string()];
    header.extend(members.iter().map(|m| format!("t_em_hwa_{}", label(m))));
    let mut torques = Csv::new(&header)?;
    let reference_pulse = Signal::pulse(r.reference_amplitude, r.pulse_duration);
    let pulses: Vec<Signal> = members
        .iter()
        .map(|m| Signal::pulse(m.amplitude, r.pulse_duration))
        .collect();
    for &t in r.reference.times() {
        let row = [t, reference_pulse.value(t)]
            .into_iter()
            .chain(pulses.iter().map(|p| p.value(t)));
        torques.row(row.map(Some))?;
    }
    torques.write_to(&dir.join("torques.csv"))?;

    let mut table = Csv::new(&["index", "amplitude", "mean_relative_error_pct", "paper_error_pct"])?;
    for m in &members {
        let index = if m.index == r.family.len() {
            None
        } else {
            Some(m.index as f64)
        };
        table.row([
            index,
            Some(m.amplitude),
            Some(m.mean_relative_error_pct),
            paper_figures::table1_error(m.amplitude),
        ])?;
    }
    table.write_to(&dir.join("table.csv"))?;

    let mut err = Csv::new(&["t", "delta_pct"])?;
    for (k, e) in r.momentary_error_pct.iter().enumerate() {
        err.row([Some(r.reference.times()[k]), *e])?;
    }
    err.write_to(&dir.join("momentary_error.csv"))?;

    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&to_json(r))?.as_bytes(),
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

/// Writes each figure as `STEM.svg` and `STEM.png`, then `report.html`, into `dir`.
pub fn write_figures_and_report(r: &ExperimentResult, options: &ReportOptions<'_>, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
    let mut drawn = Vec::new();
    for fig in figures::paper_figures(r, options.choice) {
        let svg = plot::write_figure(&fig, dir)?;
        drawn.push((fig, svg));
    }
    let html = report_html(&ReportInput {
        result: r,
        params: options.params,
        params_source: options.params_source,
        command_line: options.command_line,
        figures: &drawn,
    });
    write_atomic(&dir.join("report.html"), html.as_bytes())
}
