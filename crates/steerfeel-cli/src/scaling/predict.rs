//! `steerfeel scaling predict`: the predicted scaling coefficient of one parameter set (the
//! reduced models of both systems and the fitted correction, no simulation of the full models),
//! and with `--verify` the searched s* beside it.

use std::fmt::Write as _;

use anyhow::Result;
use steerfeel::scaling::prediction_json;
use steerfeel::{predict_scaling, scaling_coefficient, ScalingConfig, ScalingRatio, SCALING_CORRECTION};

use crate::params::ParamsArg;
use crate::progress::GlobalOptions;
use crate::solver::{finish_run, SolverArgs};
use crate::BadInput;

/// Options of `steerfeel scaling predict`.
#[derive(Debug, clap::Args)]
pub struct PredictArgs {
    /// The parameter set.
    #[command(flatten)]
    pub params: ParamsArg,
    /// Also search s* on the full models (one EPS run and a few HWA runs) and give the
    /// prediction's relative difference to it.
    #[arg(long)]
    pub verify: bool,
    /// The solver of `--verify`'s search.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Print one JSON object on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `steerfeel scaling predict`.
pub fn run(args: &PredictArgs, global: GlobalOptions) -> Result<()> {
    if !args.verify && args.solver.any_given() {
        return Err(BadInput("--solver, --dt, --rtol and --atol apply to --verify only".into()).into());
    }
    let p = args.params.load()?;
    // The closed form (Eq. 5.3 answered for the tanh models) knows no other friction law.
    p.require_tanh(
        "the scaling prediction (its reduced models are derived for the tanh law)",
        &steerfeel::SystemKind::ALL,
    )?;
    let choice = args.solver.choice()?;
    let prediction = predict_scaling(p.eps(), p.hwa(), p.excitation())?;
    let (searched, used) = if args.verify {
        let run = choice.run(|solver| {
            let config = ScalingConfig {
                solver,
                ..ScalingConfig::default()
            };
            scaling_coefficient(&p, &config)
        });
        let (searched, used) = finish_run(run, choice, global)?;
        (Some(searched), Some(used))
    } else {
        (None, None)
    };
    if args.json {
        // The library's builder, which Python's `scaling_predict` returns too.
        let mut out = prediction_json(&prediction, searched.as_ref());
        if let Some(used) = &used {
            used.add_to_json(&mut out);
        }
        crate::output::out!("{}\n", serde_json::to_string_pretty(&out)?)?;
        return Ok(());
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "predicted s_EPS2HWA = {:.4} (amplitude {:.4} N m; reduced models {:.4} x correction {:.4}, version {})",
        prediction.scaling_coefficient,
        prediction.amplitude,
        prediction.uncorrected,
        prediction.correction,
        SCALING_CORRECTION.version
    );
    if !prediction.in_fit_range {
        let _ = writeln!(
            s,
            "  (a ratio lies outside the correction's fit range [0.5, 2]: the correction is taken at the range's end)"
        );
    }
    let _ = writeln!(
        s,
        "  rigid bodies: {:.4}; settled angles alone: {:.4}",
        prediction.rigid_body, prediction.settled_angle_ratio
    );
    let listed: Vec<String> = ScalingRatio::ALL
        .iter()
        .zip(prediction.ratios)
        .map(|(r, v)| format!("{}'/{} = {v:.4}", r.symbol(), r.symbol()))
        .collect();
    let _ = writeln!(s, "  ratios: {}", listed.join(", "));
    if let Some(r) = &searched {
        let _ = writeln!(
            s,
            "searched s* = {:.4} (amplitude {:.4} N m, error {:.3} %): prediction {:+.2} %",
            r.scaling_coefficient,
            r.amplitude,
            r.mean_relative_error_pct,
            100.0 * (prediction.scaling_coefficient / r.scaling_coefficient - 1.0)
        );
    }
    crate::output::out!("{s}")?;
    Ok(())
}
