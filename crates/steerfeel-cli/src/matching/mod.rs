//! `steerfeel match`: the HWA motor torque T_em'(t) for an EPS reference torque, by one
//! strategy, with the comparison of all strategies, the figures and the ECU form's data.
//!
//! Writes `DIR/torque.csv` (`t,T_em`: the chosen strategy's torque as piecewise-linear rows:
//! a held torque's step corners, the emulation's ramps under `--hold first`, the optimum's
//! knots), `DIR/comparison.csv`, the figures, and the emulation's ECU data
//! (`DIR/ecu/emulation.toml`, `.json` and `steerfeel_emulation.h`, the tracking gains in
//! `DIR/ecu/tracking.toml` and `steerfeel_tracking.h`), and the tracking ECU's log
//! (`DIR/ecu_log.csv`); `--json` prints the comparison as JSON instead of text. `--model FILE`
//! gives the ECU's models another parameter set than the plant's. `steerfeel match study`
//! ([`study`]) judges every strategy over a random design of HWAs.

mod study;

use std::path::PathBuf;

use anyhow::Result;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use steerfeel::matching::closed_loop::Sensors;
use steerfeel::matching::{self, ecu_files, Hold, MatchConfig, Matching, Strategy};
use steerfeel::Signal;

use crate::output::{fixed_or_scientific, Csv, OutputPlan, OwnFiles};
use crate::params::ParamsArg;
use crate::progress::GlobalOptions;
use crate::simulate::{signal_from, InputKind, SignalOptions};
use crate::solver::{finish_run, SolverArgs};
use crate::{figures, plot};

/// `--strategy scale|filter|emulation|optimal`.
fn strategy_parser() -> impl TypedValueParser<Value = Strategy> {
    PossibleValuesParser::new(Strategy::ALL.map(|s| {
        PossibleValue::new(s.name()).help(match s {
            Strategy::Scale => "Eq. 5.2 with the searched s* (the paper's; the baseline)",
            Strategy::Filter => "the model-matching filter G_HWA^-1 G_EPS as second-order sections",
            Strategy::Emulation => "the EPS emulated on the ECU, the HWA's dynamics inverted, open loop",
            Strategy::Tracking => {
                "the emulation's inverse fed forward, feedback on the HWA motor encoder (the default)"
            }
            Strategy::Optimal => "offline, not real time: the least-squares piecewise-linear torque (the lower bound)",
        })
    }))
    .map(|name| name.parse::<Strategy>().expect("one of the possible values"))
}

/// `--hold first|zero`.
fn hold_parser() -> impl TypedValueParser<Value = Hold> {
    PossibleValuesParser::new([
        PossibleValue::new(Hold::FirstOrder.name())
            .help("the reference's ramp over each period in, the HWA torque ramped out (the default)"),
        PossibleValue::new(Hold::Zero.name()).help("the reference's mean over each period in, one value held out"),
    ])
    .map(|name| {
        if name == Hold::Zero.name() {
            Hold::Zero
        } else {
            Hold::FirstOrder
        }
    })
}

/// The HWA's sensors as the tracking strategy reads them.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct SensorArgs {
    /// Steering wheel angle sensor resolution [rad] (0: ideal).
    #[arg(long, allow_negative_numbers = true, default_value_t = Sensors::default().steering_wheel_angle)]
    pub angle_resolution: f64,
    /// Motor encoder resolution [rad] (0: ideal).
    #[arg(long, allow_negative_numbers = true, default_value_t = Sensors::default().motor_angle)]
    pub encoder_resolution: f64,
    /// Torsion bar torque sensor resolution [N m] (0: ideal).
    #[arg(long, allow_negative_numbers = true, default_value_t = Sensors::default().torsion_bar_torque)]
    pub torque_resolution: f64,
}

impl SensorArgs {
    /// The sensors.
    pub fn sensors(&self) -> Sensors {
        Sensors {
            steering_wheel_angle: self.angle_resolution,
            motor_angle: self.encoder_resolution,
            torsion_bar_torque: self.torque_resolution,
        }
    }
}

/// `steerfeel match` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum MatchCommand {
    /// Every strategy over a scrambled Sobol' design of HWAs (the nine Eq. 5.3 ratios), optionally
    /// with the ECU's model off: the share that meets the targets, the median and the worst.
    Study(study::StudyArgs),
}

/// Options of `steerfeel match`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct MatchArgs {
    /// A study over a design instead of one set.
    #[command(subcommand)]
    pub command: Option<MatchCommand>,
    /// The strategy whose torque is written [default: tracking, the real-time one that meets the targets on most HWAs].
    #[arg(long, value_parser = strategy_parser())]
    pub strategy: Option<Strategy>,
    /// The parameter set: the true plant, simulated and judged.
    #[command(flatten)]
    pub params: ParamsArg,
    /// The parameter set the ECU's models assume (the EPS it emulates, the HWA it inverts)
    /// [default: the --params set].
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// The HWA's sensors.
    #[command(flatten)]
    pub sensors: SensorArgs,
    /// Shape of the EPS reference torque T_em(t) [default: the paper's pulse, excitation.reference_amplitude for excitation.duration].
    #[arg(long, value_enum)]
    pub reference: Option<InputKind>,
    /// Reference amplitude A [N m] (pulse, step, sine) [default: excitation.reference_amplitude].
    #[arg(long, allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Pulse duration, or ramp length [s] (default: excitation.duration).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Time the reference starts [s].
    #[arg(long, default_value_t = 0.0)]
    pub start: f64,
    /// Sine frequency [Hz].
    #[arg(long)]
    pub frequency: Option<f64>,
    /// Ramp rate of the reference [N m/s] (`--rate` is the ECU rate here).
    #[arg(long, allow_negative_numbers = true)]
    pub ramp_rate: Option<f64>,
    /// CSV table (t [s], T_em [N m]) for --reference table.
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,
    /// The emulation's hold: what its ECU receives of the reference each period and commands.
    #[arg(long, value_parser = hold_parser(), default_value = "first")]
    pub hold: Hold,
    /// ECU rate [Hz]: at least twice the fastest mode the strategies keep.
    #[arg(long, default_value_t = 1000.0)]
    pub rate: f64,
    /// The solver of the EPS reference and of the HWA runs that judge each torque.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Interval between the samples of the errors [s].
    #[arg(long, default_value_t = 1e-3)]
    pub sample: f64,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "match")]
    pub out: PathBuf,
    /// Print the comparison as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

impl MatchArgs {
    fn reference_signal(&self, params: &steerfeel::Parameters) -> Result<Signal> {
        let options = SignalOptions {
            kind_flag: "--reference",
            kind: self.reference.unwrap_or(InputKind::Pulse),
            amplitude: self.amplitude,
            default_amplitude: Some(params.excitation().reference_amplitude),
            duration: self.duration,
            start: self.start,
            frequency: self.frequency,
            rate: self.ramp_rate,
            rate_flag: "--ramp-rate",
            table: self.table.as_deref(),
        };
        signal_from(&options, params.excitation().duration)
    }
}

/// Runs `steerfeel match`.
pub fn run(args: &MatchArgs, global: GlobalOptions) -> Result<()> {
    if let Some(MatchCommand::Study(study)) = &args.command {
        return study::run(study, global);
    }
    let params = args.params.load()?;
    let model = match &args.model {
        Some(path) => steerfeel::Parameters::from_file(path)?,
        None => params.clone(),
    };
    let reference = args.reference_signal(&params)?;
    let solver = args.solver.choice()?;
    let config = MatchConfig {
        rate_hz: args.rate,
        solver: solver.first(),
        sample_interval: args.sample,
        hold: args.hold,
        sensors: args.sensors.sensors(),
        ..MatchConfig::default()
    };
    let strategy = args.strategy.unwrap_or(Strategy::DEFAULT);
    let mut tx = OutputPlan::new()
        .input_if("--params", args.params.params.as_deref())
        .input_if("--model", args.model.as_deref())
        .input_if("--table", args.table.as_deref())
        .folder("--out", &args.out, own_files())
        .begin()?;
    let run = solver.run(|solver| {
        matching::match_eps_with_model(
            &params,
            &model,
            &reference,
            &Strategy::ALL,
            &MatchConfig { solver, ..config },
        )
    });
    let (result, used) = finish_run(run, solver, global)?;
    if let Some(failed) = result.failures.iter().find(|f| f.strategy == strategy) {
        anyhow::bail!(
            "the {} strategy (the one to write) failed on this set: {}",
            strategy.name(),
            failed.reason
        );
    }
    let out = &args.out;
    tx.write(&out.join("torque.csv"), &torque_csv(&result, strategy)?)?;
    tx.write(&out.join("comparison.csv"), &comparison_csv(&result)?)?;
    let data = matching::tracking_data(&model, args.rate)?;
    if let Some(log) = result.result(Strategy::Tracking).and_then(|r| r.ecu_log.as_deref()) {
        tx.write(&out.join("ecu_log.csv"), &ecu_log_csv(log)?)?;
    }
    let ecu = out.join("ecu");
    tx.write(
        &ecu.join("tracking.toml"),
        ecu_files::tracking_to_toml(&data.gains).as_bytes(),
    )?;
    tx.write(
        &ecu.join("steerfeel_tracking.h"),
        ecu_files::tracking_to_c_header(&data.gains).as_bytes(),
    )?;
    let data = data.emulation;
    tx.write(&ecu.join("emulation.toml"), ecu_files::to_toml(&data).as_bytes())?;
    tx.write(&ecu.join("emulation.json"), ecu_files::to_json(&data).as_bytes())?;
    tx.write(
        &ecu.join("steerfeel_emulation.h"),
        ecu_files::to_c_header(&data).as_bytes(),
    )?;
    for fig in figures::matching::matching_figures(&result) {
        plot::stage_figure(&fig, out, &mut tx)?;
    }
    tx.commit()?;
    if args.json {
        crate::output::out!(
            "{}\n",
            serde_json::to_string_pretty(&{
                let mut v = matching::comparison_json(&result, strategy);
                used.add_to_json(&mut v);
                v
            })?
        )?;
    } else {
        crate::output::out!("{}", comparison_text(&result, strategy, &args.params.source()))?;
    }
    Ok(())
}

/// `ecu_log.csv`: per ECU period, what the tracking ECU read (the reference ramp, the sensors
/// one period old) and the torque ramp it commanded.
fn ecu_log_csv(log: &[steerfeel::matching::closed_loop::EcuLogRow]) -> Result<Vec<u8>> {
    let mut csv = Csv::new(&[
        "t",
        "T_em_start",
        "T_em_end",
        "theta_sw_measured",
        "theta_em_measured",
        "torsion_bar_torque_measured",
        "T_em_hwa_start",
        "T_em_hwa_end",
    ])?;
    for r in log {
        csv.row([
            Some(r.time),
            Some(r.reference.0),
            Some(r.reference.1),
            Some(r.measured.steering_wheel_angle),
            Some(r.measured.motor_angle),
            Some(r.measured.torsion_bar_torque),
            Some(r.command.0),
            Some(r.command.1),
        ])?;
    }
    csv.into_bytes()
}

/// Every file `match` may write into its folder (the figures by their stems).
fn own_files() -> OwnFiles {
    OwnFiles::new(
        &[
            "torque.csv",
            "comparison.csv",
            "ecu_log.csv",
            "ecu/emulation.toml",
            "ecu/emulation.json",
            "ecu/steerfeel_emulation.h",
            "ecu/tracking.toml",
            "ecu/steerfeel_tracking.h",
        ],
        &figures::matching::STEMS,
    )
}

/// `torque.csv`: the torque's piecewise-linear rows (`t,T_em`): a held torque's step corners or
/// the optimum's knots.
fn torque_csv(m: &Matching, strategy: Strategy) -> Result<Vec<u8>> {
    let r = m.result(strategy).expect("every strategy is run");
    let (times, values) = r.torque.corners();
    let mut csv = Csv::new(&["t", "T_em"])?;
    for (t, v) in times.into_iter().zip(values) {
        csv.row([Some(t), Some(v)])?;
    }
    csv.into_bytes()
}

/// The comparison's columns.
const COLUMNS: [&str; 10] = [
    "strategy",
    "window_error_pct",
    "whole_window_error_pct",
    "max_error_after_10ms_pct",
    "peak_torque_nm",
    "peak_torque_rate_nm_per_s",
    "ecu_multiply_adds",
    "ecu_divisions",
    "ecu_exponentials",
    "status",
];

fn comparison_csv(m: &Matching) -> Result<Vec<u8>> {
    let mut csv = Csv::new(&COLUMNS)?;
    for r in &m.results {
        csv.record([
            r.strategy.name().to_string(),
            r.errors.window_pct.to_string(),
            r.errors.whole_window_pct.to_string(),
            r.errors.max_after_10ms_pct.to_string(),
            r.peak_torque.to_string(),
            r.peak_torque_rate.to_string(),
            r.cost.multiply_adds.to_string(),
            r.cost.divisions.to_string(),
            r.cost.exponentials.to_string(),
            r.status.text(),
        ])?;
    }
    for f in &m.failures {
        let mut fields = vec![f.strategy.name().to_string()];
        fields.extend((1..COLUMNS.len() - 1).map(|_| String::new()));
        fields.push(format!("failed: {}", f.reason));
        csv.record(fields)?;
    }
    csv.into_bytes()
}

fn comparison_text(m: &Matching, strategy: Strategy, source: &str) -> String {
    let mut out = format!(
        "Parameters: {source}; ECU rate {} Hz ({} hold); tau_HWA = {:.4} s (window [0, {:.4} s]); s* = {:.4}\n\
         Targets: window <= {} %, whole window <= {} % ({})\n\n",
        m.config.rate_hz,
        if m.config.hold == Hold::Zero {
            "zero-order"
        } else {
            "first-order"
        },
        m.scaling.tau_hwa,
        m.window_end,
        m.scaling.scaling_coefficient,
        m.targets.window_pct,
        m.targets.whole_window_pct,
        if m.targets.equal_parameters {
            "HWA parameters equal the EPS's"
        } else {
            "HWA parameters differ from the EPS's"
        }
    );
    out += &format!(
        "{:<10} {:>10} {:>10} {:>12} {:>9} {:>12} {:>8}  status\n",
        "strategy", "window %", "whole %", "max>10ms %", "peak N m", "peak N m/s", "MAC/smp"
    );
    for r in &m.results {
        out += &format!(
            "{:<10} {:>10} {:>10} {:>12} {:>9} {:>12} {:>8}  {}{}\n",
            r.strategy.name(),
            fixed_or_scientific(r.errors.window_pct, 3),
            fixed_or_scientific(r.errors.whole_window_pct, 3),
            fixed_or_scientific(r.errors.max_after_10ms_pct, 3),
            fixed_or_scientific(r.peak_torque, 3),
            fixed_or_scientific(r.peak_torque_rate, 1),
            r.cost.multiply_adds,
            r.status.text(),
            if r.strategy == strategy { "  (written)" } else { "" }
        );
    }
    for f in &m.failures {
        out += &format!("{:<10} failed: {}\n", f.strategy.name(), f.reason);
    }
    if let Some((w, a)) = m.default_above_optimal() {
        out += &format!(
            "\n{} (the default, real time) is {w:.3} / {a:.3} points above the offline optimum \
             (window / whole window); optimal is not real time (it knows the whole reference).\n",
            Strategy::DEFAULT.name()
        );
    }
    out
}
