//! `steerfeel identify`: free parameters of an EPS, HWA or RWA fitted to bench logs with their
//! standard errors, 95 % intervals, correlations and warnings (and, for an HWA, s* with its
//! interval); `--protocol` writes the bench's motor torque table instead (and, with
//! `--simulate`, a synthetic bench log of a known set under it).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use steerfeel::identify::{
    bench_protocol, protocol_csv, protocol_inputs, report_json, simulate_bench, BenchNoise, ProtocolConfig,
    ScalingCheck, BENCH_TOLERANCES, PARTS,
};
use steerfeel::{identify, BenchLog, Identification, IdentifyConfig, Parameters, SystemKind};

use crate::output::OutputPlan;
use crate::params::ParamsArg;
use crate::BadInput;

/// Options of `steerfeel identify`.
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    /// Which system the bench logs are of.
    #[arg(long, value_parser = ["eps", "hwa", "rwa"])]
    pub system: String,
    /// A bench log (CSV: `t`, the inputs T_em, T_dr, F_r, measured outputs such as theta_sw,
    /// theta_em, torsion_bar_torque); repeat for several experiments fitted together.
    #[arg(long, value_name = "FILE.csv", required_unless_present = "protocol")]
    pub data: Vec<PathBuf>,
    /// The free parameters by dotted path, comma-separated (e.g. hwa.motor.damping,hwa.steering_wheel.inertia).
    #[arg(
        long,
        value_name = "PATH[,PATH...]",
        value_delimiter = ',',
        required_unless_present = "protocol"
    )]
    pub free: Vec<String>,
    /// The start set, whose other parameters stay fixed (and whose EPS is the reference of s*).
    #[command(flatten)]
    pub params: ParamsArg,
    /// Noise levels of measured columns, in their units (e.g. theta_sw=1e-3); the others are
    /// estimated from their residuals.
    #[arg(long, value_name = "COL=VALUE[,...]", value_delimiter = ',')]
    pub noise: Vec<String>,
    /// Sets drawn from the covariance to check s*'s interval (HWA; 0: no check).
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub scaling_samples: usize,
    /// Where to write the fitted parameter set (a whole documented TOML set), or with
    /// `--protocol` the motor torque table (CSV t,T_em).
    #[arg(long, value_name = "FILE")]
    pub out: PathBuf,
    /// Where to write the fit report (it is printed on stdout as well, unless --json).
    #[arg(long, value_name = "FILE")]
    pub report: Option<PathBuf>,
    /// Print the result as JSON instead of the report.
    #[arg(long)]
    pub json: bool,
    /// Write the bench protocol (a motor torque table: steps, a chirp, the paper's pulse) to --out
    /// instead of identifying.
    #[arg(long, conflicts_with_all = ["data", "free", "noise"])]
    pub protocol: bool,
    /// With --protocol: the motor's torque limit [N m] (default: the set's T_max).
    #[arg(long, value_name = "N_M", requires = "protocol")]
    pub torque_limit: Option<f64>,
    /// With --protocol: also run the set of --params under the protocol as a synthetic bench
    /// (theta_sw 1 mrad, theta_em 0.2 mrad, torsion_bar_torque 0.02 N m of noise) and write its
    /// log here.
    #[arg(long, value_name = "FILE.csv", requires = "protocol")]
    pub simulate: Option<PathBuf>,
    /// With --simulate: the seed of the bench's noise.
    #[arg(long, default_value_t = 1, requires = "simulate")]
    pub seed: u64,
}

/// `--noise col=value,...` as pairs.
fn parse_noise(items: &[String]) -> Result<Vec<(String, f64)>> {
    items
        .iter()
        .map(|item| {
            let (col, value) = item
                .split_once('=')
                .ok_or_else(|| BadInput(format!("--noise {item}: expected COLUMN=VALUE (e.g. theta_sw=1e-3)")))?;
            let v: f64 = value
                .trim()
                .parse()
                .map_err(|_| BadInput(format!("--noise {item}: `{value}` is not a number")))?;
            Ok((col.trim().to_string(), v))
        })
        .collect()
}

/// The fit report: parameters, correlations, columns, s*, warnings.
pub fn report_text(r: &Identification) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} iterations, {}; weighted residual variance {:.4}\n",
        r.iterations,
        if r.converged { "converged" } else { "NOT converged" },
        r.residual_variance
    );
    let _ = writeln!(
        s,
        "{:<30} {:>12} {:>14} {:>10} {:>14} {:>14}",
        "parameter", "start", "estimate", "std", "ci95 lo", "ci95 hi"
    );
    for p in &r.parameters {
        let _ = writeln!(
            s,
            "{:<30} {:>12.5e} {:>14.7e} {:>10.3e} {:>14.7e} {:>14.7e}",
            p.path, p.start, p.estimate, p.std, p.ci95[0], p.ci95[1]
        );
    }
    let _ = writeln!(s, "\ncorrelation");
    for (i, row) in r.correlation.iter().enumerate() {
        let cells: Vec<String> = row.iter().map(|c| format!("{c:+.3}")).collect();
        let _ = writeln!(s, "  {:>2} {}", i + 1, cells.join(" "));
    }
    let _ = writeln!(s, "\n{:<22} {:>12} {:>12}", "column", "residual RMS", "noise");
    for c in &r.columns {
        let origin = if c.noise_given { "given" } else { "estimated" };
        let _ = writeln!(
            s,
            "{:<22} {:>12.4e} {:>12.4e} {origin}",
            c.name, c.residual_rms, c.noise
        );
    }
    if let Some(sc) = &r.scaling {
        let _ = writeln!(
            s,
            "\nscaling coefficient s* {:.6}, 95 % interval [{:.6}, {:.6}] (propagated)",
            sc.estimate, sc.ci95[0], sc.ci95[1]
        );
        if let Some(check) = &sc.sampled {
            let _ = writeln!(
                s,
                "  by sampling: [{:.6}, {:.6}] over {} sets drawn from the covariance ({} failed)",
                check.ci95[0], check.ci95[1], check.samples, check.failed
            );
        }
    }
    if !r.warnings.is_empty() {
        let _ = writeln!(s, "\nwarnings");
        for w in &r.warnings {
            let _ = writeln!(s, "- {w}");
        }
    }
    s
}

/// Runs `steerfeel identify`.
pub fn run(args: &IdentifyArgs) -> Result<()> {
    let kind: SystemKind = args
        .system
        .parse()
        .map_err(|_| BadInput(format!("--system {}", args.system)))?;
    let start = args.params.load()?;
    if args.protocol {
        return run_protocol(args, kind, &start);
    }
    // Before the fit, not after it: the outputs checked, none of them an input.
    let mut plan = OutputPlan::new()
        .input_if("--params", args.params.params.as_deref())
        .file("--out", &args.out);
    for data in &args.data {
        plan = plan.input("--data", data);
    }
    if let Some(report) = &args.report {
        plan = plan.file("--report", report);
    }
    let mut tx = plan.begin()?;
    let logs = args
        .data
        .iter()
        .map(|path| BenchLog::from_path(kind, path))
        .collect::<steerfeel::Result<Vec<_>>>()?;
    let config = IdentifyConfig {
        free: args.free.iter().map(|f| f.trim().to_string()).collect(),
        noise: parse_noise(&args.noise)?,
        scaling_check: Some(ScalingCheck {
            samples: args.scaling_samples,
            ..ScalingCheck::default()
        }),
        ..IdentifyConfig::default()
    };
    let result = identify(kind, &start, &logs, &config)?;
    let report = report_text(&result);
    let files: Vec<String> = args.data.iter().map(|p| p.display().to_string()).collect();
    let header = format!(
        "# Identified by `steerfeel identify --system {kind}` from {} (free: {}).\n",
        files.join(", "),
        config.free.join(", ")
    );
    let fitted = format!("{header}{}", result.params.to_documented_toml());
    tx.write(&args.out, fitted.as_bytes())?;
    if let Some(path) = &args.report {
        tx.write(path, report.as_bytes())?;
    }
    tx.commit()?;
    if args.json {
        crate::output::out!("{}\n", serde_json::to_string_pretty(&report_json(&result))?)?;
    } else {
        crate::output::out!("{report}")?;
    }
    Ok(())
}

/// `--protocol`: the table, and with `--simulate` a synthetic bench log under it.
fn run_protocol(args: &IdentifyArgs, kind: SystemKind, params: &Parameters) -> Result<()> {
    let mut plan = OutputPlan::new()
        .input_if("--params", args.params.params.as_deref())
        .file("--out", &args.out);
    if let Some(path) = &args.simulate {
        plan = plan.file("--simulate", path);
    }
    let mut tx = plan.begin()?;
    let mut config = ProtocolConfig::for_params(params);
    if let Some(limit) = args.torque_limit {
        config.torque_limit = limit;
    }
    let table = bench_protocol(params, &config)?;
    let csv = protocol_csv(&table);
    let log = match &args.simulate {
        Some(_) => Some(
            simulate_bench(
                kind,
                params,
                &protocol_inputs(&table),
                table.times(),
                &BenchNoise::bench(kind),
                args.seed,
                BENCH_TOLERANCES,
            )?
            .to_csv(),
        ),
        None => None,
    };
    tx.write(&args.out, csv.as_bytes())?;
    if let (Some(path), Some(log)) = (&args.simulate, &log) {
        tx.write(path, log.as_bytes())?;
    }
    tx.commit()?;
    let mut s = format!(
        "bench protocol: {} rows, 0 to {} s, |T_em| <= {} N m\n",
        table.times().len(),
        PARTS[2].end,
        config.torque_limit
    );
    for p in PARTS {
        let _ = writeln!(s, "  {:>5} {:>4}-{:<4} s  {}", p.name, p.start, p.end, p.excites);
    }
    crate::output::out!("{s}")?;
    Ok(())
}
