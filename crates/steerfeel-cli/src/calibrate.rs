//! `steerfeel calibrate`: fit parameters to the paper's results or to measurements.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use steerfeel::{calibrate, calibration_json, CalibrationResult, CalibrationSpec, TargetSpec};

use crate::output::OutputPlan;
use crate::params::ParamsArg;
use crate::progress::{FitBar, GlobalOptions};
use crate::solver::{HintDivergence as _, SolverArgs};

/// Options of `steerfeel calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The calibration spec: `[settings]`, `[[parameter]]` and `[[target]]` tables (see README).
    #[arg(long, value_name = "FILE")]
    pub spec: PathBuf,
    /// The starting parameter set.
    #[command(flatten)]
    pub params: ParamsArg,
    /// Where to write the fitted parameter set (documented TOML).
    #[arg(long, value_name = "FILE.toml")]
    pub out: PathBuf,
    /// Where to write the fit report (it is printed on stdout as well).
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// The solver during the fit; any of these options replaces the spec's `[settings]` solver,
    /// `dt`, `rtol` and `atol` together.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Print the fit as one JSON object on stdout instead of the report (costs, evaluations,
    /// each target and each parameter).
    #[arg(long)]
    pub json: bool,
}

/// The fit report: each target (value, fit, residual) and each parameter (start, fit, bounds).
pub fn report_text(r: &CalibrationResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "cost {:.6e} -> {:.6e} after {} evaluations ({} failed simulations given a large cost)\n",
        r.start_cost, r.cost, r.evaluations, r.failed_evaluations
    );
    let _ = writeln!(
        s,
        "{:<42} {:>12} {:>12} {:>10} {:>7}",
        "target", "value", "fit", "residual", "weight"
    );
    for t in &r.targets {
        let value = if t.target.is_nan() {
            "-".to_string()
        } else {
            format!("{:.5}", t.target)
        };
        let _ = writeln!(
            s,
            "{:<42} {:>12} {:>12.5} {:>10.4} {:>7}",
            t.name, value, t.fitted, t.residual, t.weight
        );
    }
    let _ = writeln!(
        s,
        "\n{:<36} {:>13} {:>13} {:>13} {:>13}",
        "parameter", "start", "fit", "lower", "upper"
    );
    for p in &r.parameters {
        let _ = writeln!(
            s,
            "{:<36} {:>13.6e} {:>13.6e} {:>13.6e} {:>13.6e}{}",
            p.path,
            p.start,
            p.fitted,
            p.lower,
            p.upper,
            if p.at_bound { "  at a bound" } else { "" }
        );
    }
    s
}

/// Runs `steerfeel calibrate`.
pub fn run(args: &CalibrateArgs, global: GlobalOptions) -> Result<()> {
    let base = args.params.load()?;
    let mut spec = CalibrationSpec::from_file(&args.spec)?;
    // Before the fit, not after it: the outputs, apart from each other and from the inputs.
    let mut plan = OutputPlan::new()
        .input("--spec", &args.spec)
        .input_if("--params", args.params.params.as_deref())
        .file("--out", &args.out);
    for target in &spec.targets {
        if let TargetSpec::Trajectory { csv, input_table, .. } = target {
            plan = plan
                .input("a [[target]] csv of --spec", csv)
                .input_if("a [[target]] input_table of --spec", input_table.as_deref());
        }
    }
    if let Some(report) = &args.report {
        plan = plan.file("--report", report);
    }
    let mut tx = plan.begin()?;
    if args.solver.any_given() {
        spec.settings.solver = args.solver.config()?;
    }
    let bar = FitBar::new(global);
    let result = calibrate(&base, &spec, &bar).hint_divergence(&spec.settings.solver)?;
    drop(bar);
    let report = report_text(&result);
    let header = format!(
        "# Fitted by `steerfeel calibrate --spec {}`: cost {:.6e} -> {:.6e}.\n",
        args.spec.display(),
        result.start_cost,
        result.cost
    );
    // The fitted file and the report are written together, or neither.
    let fitted = format!("{header}{}", result.params.to_documented_toml());
    tx.write(&args.out, fitted.as_bytes())?;
    if let Some(path) = &args.report {
        tx.write(path, report.as_bytes())?;
    }
    tx.commit()?;
    if args.json {
        crate::output::out!("{}\n", serde_json::to_string_pretty(&calibration_json(&result))?)?;
    } else {
        crate::output::out!("{report}")?;
    }
    Ok(())
}
