//! `steerfeel simulate`: one system, one input, its trajectory as CSV (and, with `--plot` or
//! `--plot-dir`, its positions drawn against time).

use std::path::PathBuf;

use anyhow::Result;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::ValueEnum;
use steerfeel::{
    simulate_end_stopped, simulate_kind, CoreError, Inputs, Port, Sampling, Signal, SystemKind, Table, Trajectory,
};

use crate::limits::LimitArgs;
use crate::output::{Csv, OutputPlan};
use crate::params::{CarArg, ParamsArg};
use crate::progress::GlobalOptions;
use crate::solver::{finish_run, SolverArgs};
use crate::{figures, plot, BadInput};

/// `--system eps|hwa|rwa`: the library's [`SystemKind`] by name, each value with its title.
fn system_parser() -> impl TypedValueParser<Value = SystemKind> {
    PossibleValuesParser::new(
        SystemKind::ALL
            .map(|k| PossibleValue::new(k.name()).help(format!("{}, {} DOF", k.title(), k.state_names().len() / 2))),
    )
    .map(|name| name.parse::<SystemKind>().expect("one of the possible values"))
}

/// The shape of the motor torque T_em(t).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InputKind {
    /// A (1(t - start) - 1(t - start - duration)), the paper's Eq. 4.5.
    Pulse,
    /// A 1(t - start).
    Step,
    /// rate (t - start), held after start + duration.
    Ramp,
    /// A sin(2 pi f (t - start)) for t >= start.
    Sine,
    /// Piecewise-linear table from --table FILE.csv (columns t, T_em).
    Table,
}

/// Options of `steerfeel simulate`.
#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// Which system.
    #[arg(long, value_parser = system_parser())]
    pub system: SystemKind,
    /// The parameter set.
    #[command(flatten)]
    pub params: ParamsArg,
    /// Shape of the motor torque T_em(t).
    #[arg(long, value_enum, default_value = "pulse")]
    pub input: InputKind,
    /// Torque amplitude A [N m] (pulse, step, sine).
    #[arg(long, allow_negative_numbers = true)]
    pub amplitude: Option<f64>,
    /// Pulse duration, or ramp length [s] (default: excitation.duration of the parameters).
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Time the input starts [s].
    #[arg(long, allow_negative_numbers = true, default_value_t = 0.0)]
    pub start: f64,
    /// Sine frequency [Hz].
    #[arg(long, allow_negative_numbers = true)]
    pub frequency: Option<f64>,
    /// Ramp rate [N m/s].
    #[arg(long, allow_negative_numbers = true)]
    pub rate: Option<f64>,
    /// CSV table (t [s], T_em [N m]) for --input table.
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,
    /// CSV table (t [s], T_dr [N m]) of the driver's torque (EPS, HWA); default 0.
    #[arg(long, value_name = "FILE")]
    pub driver_torque: Option<PathBuf>,
    /// CSV table (t [s], F_r [N]) of the rack force (EPS, RWA); default 0.
    #[arg(long, value_name = "FILE")]
    pub rack_force: Option<PathBuf>,
    /// End time [s].
    #[arg(long, allow_negative_numbers = true, default_value_t = 5.0)]
    pub t_end: f64,
    /// The solver and its step or tolerances.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Interval between CSV rows [s].
    #[arg(long, allow_negative_numbers = true, default_value_t = 1e-3)]
    pub sample: f64,
    /// The run-size limits.
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Also write the velocity states (omega_*, v_r) after the positions.
    #[arg(long)]
    pub velocities: bool,
    /// Put end stops on the rack (EPS, RWA): a stiff one-sided spring and damper at +-x_max,
    /// from the car file's [end_stop] (the paper's experiment has none).
    #[arg(long)]
    pub end_stops: bool,
    /// The car file whose [end_stop] `--end-stops` takes.
    #[command(flatten)]
    pub car: CarArg,
    /// Output CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Also draw the positions against time into FILE (.png or .svg).
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Also draw the positions against time as DIR/trajectory.svg and DIR/trajectory.png.
    #[arg(long, value_name = "DIR")]
    pub plot_dir: Option<PathBuf>,
}

fn need(value: Option<f64>, flag: &str, input: &str, kind_flag: &str) -> Result<f64> {
    value.ok_or_else(|| BadInput(format!("{kind_flag} {input} needs {flag}")).into())
}

/// The options that shape a motor torque signal, whatever the command calls them: `simulate`'s
/// `--input` and `--rate`, `match`'s `--reference` and `--ramp-rate` (one builder, one set of
/// messages).
#[derive(Debug, Clone)]
pub struct SignalOptions<'a> {
    /// The option that names the shape (e.g. `--input`), for messages.
    pub kind_flag: &'static str,
    /// The shape.
    pub kind: InputKind,
    /// Amplitude A [N m] (pulse, step, sine).
    pub amplitude: Option<f64>,
    /// The amplitude when none is given (`None`: the amplitude is required).
    pub default_amplitude: Option<f64>,
    /// Pulse duration or ramp length [s].
    pub duration: Option<f64>,
    /// Start time [s].
    pub start: f64,
    /// Sine frequency [Hz].
    pub frequency: Option<f64>,
    /// Ramp rate [N m/s].
    pub rate: Option<f64>,
    /// The option that gives the ramp rate (e.g. `--rate`), for messages.
    pub rate_flag: &'static str,
    /// CSV table (t, T_em).
    pub table: Option<&'a std::path::Path>,
}

impl SimulateArgs {
    /// `simulate`'s signal options.
    pub fn signal_options(&self) -> SignalOptions<'_> {
        SignalOptions {
            kind_flag: "--input",
            kind: self.input,
            amplitude: self.amplitude,
            default_amplitude: None,
            duration: self.duration,
            start: self.start,
            frequency: self.frequency,
            rate: self.rate,
            rate_flag: "--rate",
            table: self.table.as_deref(),
        }
    }
}

/// Builds T_em(t) from the options.
pub fn motor_signal(args: &SimulateArgs, default_duration: f64) -> Result<Signal> {
    signal_from(&args.signal_options(), default_duration)
}

/// Builds a motor torque signal from its options.
pub fn signal_from(o: &SignalOptions, default_duration: f64) -> Result<Signal> {
    check_applies(o)?;
    let duration = o.duration.unwrap_or(default_duration);
    let amplitude = |input: &str| need(o.amplitude.or(o.default_amplitude), "--amplitude", input, o.kind_flag);
    let signal = match o.kind {
        InputKind::Pulse => Signal::Pulse {
            amplitude: amplitude("pulse")?,
            start: o.start,
            duration,
        },
        InputKind::Step => Signal::Step {
            amplitude: amplitude("step")?,
            start: o.start,
        },
        InputKind::Ramp => Signal::Ramp {
            rate: need(o.rate, o.rate_flag, "ramp", o.kind_flag)?,
            start: o.start,
            end: o.start + o.duration.unwrap_or(f64::INFINITY),
        },
        InputKind::Sine => Signal::Sine {
            amplitude: amplitude("sine")?,
            frequency: need(o.frequency, "--frequency", "sine", o.kind_flag)?,
            start: o.start,
        },
        InputKind::Table => {
            let path = o
                .table
                .ok_or_else(|| BadInput(format!("{} table needs --table FILE.csv", o.kind_flag)))?;
            Signal::Table(Table::from_csv_path(path)?)
        }
    };
    signal.validate(o.kind_flag)?;
    Ok(signal)
}

/// An option given for a shape that does not use it is an input error, not silently ignored
/// (`--frequency` with a pulse, `--amplitude` with a table, `--table` with a step).
fn check_applies(o: &SignalOptions) -> Result<()> {
    let (name, takes): (&str, &[&str]) = match o.kind {
        InputKind::Pulse => ("pulse", &["--amplitude", "--duration", "--start"]),
        InputKind::Step => ("step", &["--amplitude", "--start"]),
        InputKind::Ramp => ("ramp", &[o.rate_flag, "--duration", "--start"]),
        InputKind::Sine => ("sine", &["--amplitude", "--frequency", "--start"]),
        InputKind::Table => ("table", &["--table"]),
    };
    let given = [
        ("--amplitude", o.amplitude.is_some()),
        ("--duration", o.duration.is_some()),
        ("--frequency", o.frequency.is_some()),
        (o.rate_flag, o.rate.is_some()),
        ("--table", o.table.is_some()),
        ("--start", o.start != 0.0),
    ];
    for (flag, is_given) in given {
        if is_given && !takes.contains(&flag) {
            return Err(BadInput(format!(
                "{flag} does not apply to {} {name} (it takes {})",
                o.kind_flag,
                takes.join(", ")
            ))
            .into());
        }
    }
    Ok(())
}

fn table_signal(path: Option<&PathBuf>) -> Result<Signal> {
    Ok(match path {
        Some(p) => Signal::Table(Table::from_csv_path(p)?),
        None => Signal::Zero,
    })
}

/// The option that feeds `port`.
fn port_option(port: Port) -> &'static str {
    match port {
        Port::MotorTorque => "--input",
        Port::DriverTorque => "--driver-torque",
        Port::RackForce => "--rack-force",
        // The closed-loop cars' ports are fed by `steerfeel feel`, not by an option here.
        other => other.name(),
    }
}

/// Runs `steerfeel simulate`.
pub fn run(args: &SimulateArgs, global: GlobalOptions) -> Result<()> {
    let params = args.params.load()?;
    let end_stop = match (args.end_stops, args.system) {
        (true, SystemKind::Hwa) => {
            return Err(BadInput("--end-stops: the HWA has no rack (it applies to eps and rwa)".into()).into())
        }
        (true, _) => Some(args.car.load()?.end_stop),
        (false, _) if args.car.car.is_some() => {
            return Err(BadInput("--car applies with --end-stops only".into()).into())
        }
        (false, _) => None,
    };
    let inputs = Inputs {
        motor_torque: motor_signal(args, params.excitation().duration)?,
        driver_torque: table_signal(args.driver_torque.as_ref())?,
        rack_force: table_signal(args.rack_force.as_ref())?,
    };
    if let Some(path) = &args.plot {
        plot::Format::of(path)?; // fail before the run, not after it
    }
    // The outputs, apart from each other and from the inputs, before the run.
    let mut plan = OutputPlan::new()
        .input_if("--params", args.params.params.as_deref())
        .input_if("--car", args.car.car.as_deref())
        .input_if("--table", args.table.as_deref())
        .input_if("--driver-torque", args.driver_torque.as_deref())
        .input_if("--rack-force", args.rack_force.as_deref())
        .file("--out", &args.out);
    if let Some(path) = &args.plot {
        plan = plan.file("--plot", path);
    }
    if let Some(dir) = &args.plot_dir {
        for ext in ["svg", "png"] {
            plan = plan.file_in_new_folder("--plot-dir", &dir.join(format!("{}.{ext}", figures::TRAJECTORY_STEM)));
        }
    }
    let mut tx = plan.begin()?;
    let choice = args.solver.choice()?;
    let sampling = Sampling {
        t_end: args.t_end,
        interval: args.sample,
    };
    args.limits.check(&choice.first(), sampling)?;
    let run_on = |solver| -> steerfeel::Result<Trajectory> {
        match &end_stop {
            Some(stop) => simulate_end_stopped(args.system, &params, stop, &inputs, solver, sampling),
            None => simulate_kind(args.system, &params, &inputs, solver, sampling),
        }
    };
    let run = choice.run(run_on);
    // An input the system has no port for (a rack force on the HWA): name the option too.
    if let Err(e @ steerfeel::Error::Stepping(CoreError::NoSuchPort { port, .. })) = run.result {
        return Err(anyhow::Error::new(e).context(port_option(port)));
    }
    let (trajectory, _) = finish_run(run, choice, global)?;
    // The CSV and the plots are written together, or none of them.
    let csv = trajectory_csv(&trajectory, args.velocities)?;
    let plots = plot_files(args, &trajectory)?;
    tx.write(&args.out, &csv)?;
    for (path, bytes) in &plots {
        tx.write(path, bytes)?;
    }
    tx.commit()
}

/// The plot files asked for (`--plot FILE`, `--plot-dir DIR`) and their bytes.
fn plot_files(args: &SimulateArgs, trajectory: &Trajectory) -> Result<Vec<(PathBuf, Vec<u8>)>> {
    if args.plot.is_none() && args.plot_dir.is_none() {
        return Ok(Vec::new());
    }
    let title = format!(
        "{} under a {} motor torque",
        args.system.title(),
        input_name(args.input)
    );
    let fig = figures::trajectory_figure(trajectory, &title);
    let mut files = Vec::new();
    if let Some(path) = &args.plot {
        files.push((path.clone(), plot::render_for(&fig, path)?));
    }
    if let Some(dir) = &args.plot_dir {
        files.push((
            dir.join(format!("{}.svg", fig.stem)),
            plot::render_svg(&fig)?.into_bytes(),
        ));
        files.push((dir.join(format!("{}.png", fig.stem)), plot::render_png(&fig)?));
    }
    Ok(files)
}

fn input_name(input: InputKind) -> &'static str {
    match input {
        InputKind::Pulse => "pulse",
        InputKind::Step => "step",
        InputKind::Ramp => "ramp",
        InputKind::Sine => "sine",
        InputKind::Table => "tabulated",
    }
}

/// Writes `t` and the position columns (and the velocities if asked) of a trajectory.
/// The trajectory CSV: `t` and the positions (and with `velocities` the velocities).
pub fn trajectory_csv(trajectory: &Trajectory, velocities: bool) -> Result<Vec<u8>> {
    let n_pos = trajectory.width() / 2;
    let n_cols = if velocities { trajectory.width() } else { n_pos };
    let mut header = vec!["t"];
    header.extend_from_slice(&trajectory.names()[..n_cols]);
    let mut csv = Csv::new(&header)?;
    for (k, &t) in trajectory.times().iter().enumerate() {
        csv.row(std::iter::once(Some(t)).chain(trajectory.row(k)[..n_cols].iter().map(|&v| Some(v))))?;
    }
    csv.into_bytes()
}
