//! `steerfeel match study`: every strategy over a scrambled Sobol' design of HWAs (the nine
//! Eq. 5.3 ratios), optionally with the ECU's model off; writes `DIR/points.csv` (one row per
//! point), `DIR/summary.csv` and the figure, and prints the summary (or `--json`).

use std::path::PathBuf;

use anyhow::Result;
use steerfeel::matching::study::{run_match_study, MatchStudy, MatchStudyConfig, StrategyOutcome, MODEL_ERROR_PATHS};
use steerfeel::matching::{MatchConfig, Strategy};
use steerfeel::scaling::{Range, Ratio};
use steerfeel::Signal;

use super::SensorArgs;
use crate::output::{fixed_or_scientific, Csv, OutputPlan, OwnFiles};
use crate::params::ParamsArg;
use crate::progress::{GlobalOptions, StudyBar};
use crate::solver::SolverArgs;
use crate::{figures, plot};

/// Options of `steerfeel match study`.
#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// The base parameter set (its EPS is every point's; its HWA is replaced by the ratios).
    #[command(flatten)]
    pub params: ParamsArg,
    /// Points of the design.
    #[arg(long, default_value_t = 256)]
    pub points: usize,
    /// The Sobol' scrambling seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Range of every Eq. 5.3 ratio, LOWER,UPPER (log-uniform).
    #[arg(long, value_name = "LOWER,UPPER", default_value = "0.5,2")]
    pub range: String,
    /// Model error E: each HWA model parameter (inertias, dampings, stiffnesses, the contact's
    /// stiffness, preload and friction) scaled by a log-uniform factor in [1 - E, 1 + E].
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub model_error: f64,
    /// The strategies, comma-separated [default: all].
    #[arg(long, value_delimiter = ',')]
    pub strategies: Vec<String>,
    /// ECU rate [Hz].
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// The HWA's sensors.
    #[command(flatten)]
    pub sensors: SensorArgs,
    /// The solver of the runs.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Interval between the samples of the errors [s].
    #[arg(long, default_value_t = 1e-3)]
    pub sample: f64,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "match-study")]
    pub out: PathBuf,
    /// Print the summary as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn parse_range(text: &str) -> Result<Range> {
    let parts: Vec<&str> = text.split(',').collect();
    let bad = || anyhow::anyhow!("--range {text}: expected LOWER,UPPER, two numbers with 0 < LOWER < UPPER");
    if parts.len() != 2 {
        return Err(bad());
    }
    let lower: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let upper: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    Ok(Range::new(lower, upper)?)
}

/// Runs `steerfeel match study`.
pub fn run(args: &StudyArgs, global: GlobalOptions) -> Result<()> {
    let base = args.params.load()?;
    let strategies = if args.strategies.is_empty() {
        Strategy::ALL.to_vec()
    } else {
        args.strategies
            .iter()
            .map(|s| s.parse::<Strategy>())
            .collect::<steerfeel::Result<Vec<_>>>()?
    };
    let solver = args.solver.config()?;
    let config = MatchStudyConfig {
        points: args.points,
        seed: args.seed,
        ratio_range: parse_range(&args.range)?,
        model_error: args.model_error,
        strategies,
        matching: MatchConfig {
            rate_hz: args.rate,
            solver,
            sample_interval: args.sample,
            sensors: args.sensors.sensors(),
            ..MatchConfig::default()
        },
    };
    config.validate()?;
    config.matching.validate(&base)?;
    config.matching.sensors.validate()?;
    let e = base.excitation();
    let reference = Signal::Pulse {
        amplitude: e.reference_amplitude,
        start: 0.0,
        duration: e.duration,
    };
    let mut tx = OutputPlan::new()
        .input_if("--params", args.params.params.as_deref())
        .folder(
            "--out",
            &args.out,
            OwnFiles::new(&["points.csv", "summary.csv"], &[figures::matching::STUDY_STEM]),
        )
        .begin()?;
    let bar = StudyBar::new(global);
    let study = run_match_study(&base, &reference, &config, &bar);
    bar.finish();
    let study = study?;
    tx.write(&args.out.join("points.csv"), &points_csv(&study)?)?;
    tx.write(&args.out.join("summary.csv"), &summary_csv(&study)?)?;
    plot::stage_figure(&figures::matching::study_figure(&study), &args.out, &mut tx)?;
    tx.commit()?;
    if args.json {
        crate::output::out!("{}\n", serde_json::to_string_pretty(&summary_json(&study))?)?;
    } else {
        crate::output::out!("{}", summary_text(&study))?;
    }
    Ok(())
}

fn points_csv(study: &MatchStudy) -> Result<Vec<u8>> {
    let mut header: Vec<String> = vec!["index".into()];
    header.extend(Ratio::ALL.iter().map(|r| format!("ratio_{}", r.name())));
    header.extend(
        MODEL_ERROR_PATHS
            .iter()
            .map(|p| format!("model_factor_{}", p.trim_start_matches("hwa."))),
    );
    for s in &study.config.strategies {
        for col in ["window_error_pct", "whole_window_error_pct", "status"] {
            header.push(format!("{}_{col}", s.name()));
        }
    }
    let mut csv = Csv::new(&header)?;
    for p in &study.points {
        let mut fields = vec![p.index.to_string()];
        fields.extend(p.ratios.iter().map(|v| v.to_string()));
        fields.extend(p.model_factors.iter().map(|v| v.to_string()));
        for o in &p.outcomes {
            match o {
                StrategyOutcome::Judged { errors, meets } => {
                    fields.push(errors.window_pct.to_string());
                    fields.push(errors.whole_window_pct.to_string());
                    fields.push(if *meets { "meets" } else { "misses" }.into());
                }
                StrategyOutcome::Failed(reason) => {
                    fields.extend([String::new(), String::new(), format!("failed: {reason}")]);
                }
            }
        }
        csv.record(fields)?;
    }
    csv.into_bytes()
}

const SUMMARY_COLUMNS: [&str; 8] = [
    "strategy",
    "meets",
    "points",
    "failed",
    "window_error_median_pct",
    "window_error_worst_pct",
    "whole_window_error_median_pct",
    "whole_window_error_worst_pct",
];

fn summary_csv(study: &MatchStudy) -> Result<Vec<u8>> {
    let mut csv = Csv::new(&SUMMARY_COLUMNS)?;
    for s in &study.summaries {
        csv.record([
            s.strategy.name().to_string(),
            s.meets.to_string(),
            s.points.to_string(),
            s.failed.to_string(),
            s.window_pct.0.to_string(),
            s.window_pct.1.to_string(),
            s.whole_window_pct.0.to_string(),
            s.whole_window_pct.1.to_string(),
        ])?;
    }
    csv.into_bytes()
}

fn summary_json(study: &MatchStudy) -> serde_json::Value {
    let c = &study.config;
    serde_json::json!({
        "points": c.points,
        "seed": c.seed,
        "ratio_range": [c.ratio_range.lower, c.ratio_range.upper],
        "model_error": c.model_error,
        "rate_hz": c.matching.rate_hz,
        "default_strategy": Strategy::DEFAULT.name(),
        "strategies": study.summaries.iter().map(|s| serde_json::json!({
            "strategy": s.strategy.name(),
            "meets": s.meets,
            "points": s.points,
            "failed": s.failed,
            "share_pct": s.share_pct(),
            "window_error_pct": {"median": s.window_pct.0, "worst": s.window_pct.1},
            "whole_window_error_pct": {"median": s.whole_window_pct.0, "worst": s.whole_window_pct.1},
        })).collect::<Vec<_>>(),
    })
}

fn summary_text(study: &MatchStudy) -> String {
    let c = &study.config;
    let mut out = format!(
        "{} HWAs, every Eq. 5.3 ratio log-uniform in [{}, {}] (seed {}); model error {}; ECU rate {} Hz\n\
         Targets per point: window <= 5 %, whole window <= 2 % (2 % / 1 % where the HWA equals the EPS)\n\n",
        c.points, c.ratio_range.lower, c.ratio_range.upper, c.seed, c.model_error, c.matching.rate_hz
    );
    out += &format!(
        "{:<10} {:>7} {:>8} {:>7} {:>12} {:>12} {:>12} {:>12}\n",
        "strategy", "meets", "share %", "failed", "window med", "window max", "whole med", "whole max"
    );
    for s in &study.summaries {
        out += &format!(
            "{:<10} {:>7} {:>8.1} {:>7} {:>12} {:>12} {:>12} {:>12}{}\n",
            s.strategy.name(),
            format!("{}/{}", s.meets, s.points),
            s.share_pct(),
            s.failed,
            fixed_or_scientific(s.window_pct.0, 3),
            fixed_or_scientific(s.window_pct.1, 3),
            fixed_or_scientific(s.whole_window_pct.0, 3),
            fixed_or_scientific(s.whole_window_pct.1, 3),
            if s.strategy == Strategy::DEFAULT {
                "  (default)"
            } else {
                ""
            }
        );
    }
    out
}
