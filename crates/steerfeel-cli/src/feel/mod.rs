//! `steerfeel feel`: one manoeuvre on the EPS car and on the SBW car, the steering-feel figures of
//! each and their difference, the RWA's tracking and the loop's stability; with several
//! `--latency` values also a latency sweep. The table ([`text`]) or JSON on stdout, and with
//! `--out DIR` the JSON, the histories and the sweep as CSV ([`files`]) and the figures
//! ([`crate::figures::feel`]), written as one set.

mod files;
mod text;

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use steerfeel::feel::{
    latency_periods, latency_sweep, run_feel, stability_analysis, stability_map, FeelConfig, FeelReport, Manoeuvre,
    ManoeuvrePlan, MapGrid, SbwComparison, StabilityMap, StrategyStability,
};
use steerfeel::{CarParams, HwaStrategy, Num, Sampling};

use crate::limits::LimitArgs;
use crate::output::{OutputPlan, OwnFiles};
use crate::params::{CarArg, ParamsArg};
use crate::solver::{HintDivergence as _, SolverArgs};
use crate::{figures, plot, BadInput};

/// `--manoeuvre weave|transition|parking`.
fn manoeuvre_parser() -> impl TypedValueParser<Value = Manoeuvre> {
    PossibleValuesParser::new(Manoeuvre::ALL.map(|m| {
        PossibleValue::new(m.name()).help(match m {
            Manoeuvre::Weave => "ISO 13674-1: 100 km/h, a 0.2 Hz sine of steering wheel angle to about 2 m/s^2",
            Manoeuvre::Transition => "after ISO 13674-2: 100 km/h, a 10 s ramp to the angle of 4 m/s^2, held 2 s",
            Manoeuvre::Parking => "standstill, a 0.2 Hz sine of 5 rad (286 deg) against the tyres' scrub",
            Manoeuvre::Release => "the weave to its peak at 6.25 s, then hands off: the wheel returns and settles",
        })
    }))
    .map(|name| name.parse::<Manoeuvre>().expect("one of the possible values"))
}

/// `--strategy emulation|scale|rack-force`.
fn strategy_parser() -> impl TypedValueParser<Value = HwaStrategy> {
    PossibleValuesParser::new(HwaStrategy::ALL.map(|s| {
        PossibleValue::new(s.name()).help(match s {
            HwaStrategy::Predictor => {
                "the emulation on a local road model's rack force, corrected by the RWA's estimate at the tick it answers: stable at any latency (the default)"
            }
            HwaStrategy::Emulation => {
                "the EPS runs in the HWA controller on the RWA's rack force estimate, the HWA made to follow it"
            }
            HwaStrategy::Scale => "Eq. 5.2: the emulated EPS's unloaded motor torque times the scaling coefficient s",
            HwaStrategy::RackForce => "the industrial baseline: the rack force's pinion torque times a gain, plus damping",
        })
    }))
    .map(|name| HwaStrategy::from_name(&name).expect("one of the possible values"))
}

/// Options of `steerfeel feel`.
#[derive(Debug, clap::Args)]
pub struct FeelArgs {
    /// The manoeuvre, run on both cars with the same target steering wheel angle.
    #[arg(long, value_parser = manoeuvre_parser())]
    pub manoeuvre: Manoeuvre,
    /// The vehicle speed [km/h] of a driving manoeuvre (weave, transition, release; default
    /// 100 km/h, the on-centre tests'), its target sized for the same lateral acceleration.
    #[arg(long, value_name = "KMH", allow_negative_numbers = true)]
    pub speed: Option<f64>,
    /// The HWA's feedback torque strategy.
    #[arg(long, value_parser = strategy_parser(), default_value = HwaStrategy::DEFAULT.name())]
    pub strategy: HwaStrategy,
    /// Bus latency [ms], a whole number of controller periods: one value is the run's latency;
    /// several (`0,5,10,20,50`, increasing) add a sweep over them to the run at the car file's.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "MS[,MS...]",
        allow_negative_numbers = true
    )]
    pub latency: Vec<f64>,
    /// The parameter set (the EPS, and the HWA and RWA of the SBW car).
    #[command(flatten)]
    pub params: ParamsArg,
    /// The car file (assist, road, SBW bus and controllers).
    #[command(flatten)]
    pub car: CarArg,
    /// The solver of both cars' mechanics.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// The run-size limits.
    #[command(flatten)]
    pub limits: LimitArgs,
    /// Write feel.json, eps.csv, sbw.csv, the figures (SVG and PNG) and, with a sweep,
    /// latency_sweep.csv into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the report as one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also compute every strategy's delay margin (the weave's loop linearised about its centre:
    /// the first latency where an eigenvalue leaves the unit circle, and that mode's frequency)
    /// beside the first unstable latency of its simulated sweep, over the --latency list (one
    /// latency or none: 0 to 100 ms). The weave only.
    #[arg(long)]
    pub stability: bool,
    /// Also map the weave's stability and largest figure difference over bus latency x frame
    /// loss x vehicle speed: the latencies of --latency (several; default 0,2,5,10,20,50,100 ms),
    /// the frame losses of --map-loss and the speeds of --map-speed, one SBW run per cell (the
    /// EPS car's target sized at each speed). The weave only.
    #[arg(long)]
    pub map: bool,
    /// The map's frame-loss probabilities, each in [0, 1), increasing.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "P[,P...]",
        default_value = "0,0.1,0.2",
        allow_negative_numbers = true
    )]
    pub map_loss: Vec<f64>,
    /// The map's vehicle speeds [km/h], each > 0, increasing.
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "KMH[,KMH...]",
        default_value = "30,60,100,150",
        allow_negative_numbers = true
    )]
    pub map_speed: Vec<f64>,
}

/// What `--latency` asks for.
#[derive(Debug, Clone, PartialEq)]
enum LatencyRequest {
    /// The car file's latency.
    CarFile,
    /// One latency [s] for the run.
    Run(f64),
    /// The run at the car file's latency and a sweep over these [s].
    Sweep(Vec<f64>),
}

/// Checks `--latency` against the car's controller periods and converts it to seconds: an input
/// error naming the value as given (ms) and the library's reason.
fn latency_request(values_ms: &[f64], car: &CarParams) -> Result<LatencyRequest> {
    let mut seconds = Vec::with_capacity(values_ms.len());
    for &ms in values_ms {
        let s = ms / 1000.0;
        latency_periods(car, s).with_context(|| format!("--latency {} ms", Num(ms)))?;
        seconds.push(s);
    }
    if let Some(k) = values_ms.windows(2).position(|w| w[1] <= w[0]) {
        return Err(BadInput(format!(
            "--latency: {} ms after {} ms: expected increasing latencies, each once",
            Num(values_ms[k + 1]),
            Num(values_ms[k])
        ))
        .into());
    }
    Ok(match seconds.as_slice() {
        [] => LatencyRequest::CarFile,
        [one] => LatencyRequest::Run(*one),
        _ => LatencyRequest::Sweep(seconds),
    })
}

/// Everything one `steerfeel feel` prints and writes.
pub struct FeelOutcome {
    /// The run at the chosen latency.
    pub report: FeelReport,
    /// The sweep, when several latencies were given.
    pub sweep: Option<Vec<SbwComparison>>,
    /// The stability analysis, with `--stability`.
    pub stability: Option<Vec<StrategyStability>>,
    /// The stability map, with `--map`.
    pub map: Option<StabilityMap>,
    /// Where the parameters came from.
    pub params_source: String,
    /// Where the car came from.
    pub car_source: String,
}

/// Every file a `feel --out DIR` may write, for any manoeuvre, with or without a sweep: the
/// folder's own files ([`OwnFiles`]). The figures are `STEM.svg` and `STEM.png`.
fn own_files() -> OwnFiles {
    let mut stems: Vec<&str> = Vec::new();
    for m in Manoeuvre::ALL {
        for stem in figures::feel::stems(m, true) {
            if !stems.contains(&stem) {
                stems.push(stem);
            }
        }
    }
    stems.push(figures::feel::STABILITY_MAP);
    OwnFiles::new(
        &[
            files::JSON,
            files::EPS_CSV,
            files::SBW_CSV,
            files::SWEEP_CSV,
            files::MAP_CSV,
        ],
        &stems,
    )
}

/// Runs `steerfeel feel`.
pub fn run(args: &FeelArgs) -> Result<()> {
    let params = args.params.load()?;
    let mut car = args.car.load()?;
    let request = latency_request(&args.latency, &car)?;
    if let LatencyRequest::Run(latency) = request {
        car.bus.latency = latency_periods(&car, latency)?;
    }
    let config = FeelConfig {
        manoeuvre: args.manoeuvre,
        strategy: args.strategy,
        solver: args.solver.config()?,
        speed: args.speed.map(|kmh| kmh / 3.6),
    };
    if args.stability && config.manoeuvre != Manoeuvre::Weave {
        return Err(BadInput(format!(
            "--stability: the {} has no weave centre to linearise about: expected --manoeuvre weave",
            config.manoeuvre
        ))
        .into());
    }
    if args.map && config.manoeuvre != Manoeuvre::Weave {
        return Err(BadInput(format!(
            "--map: it compares the weave's figures, the {} has others: expected --manoeuvre weave",
            config.manoeuvre
        ))
        .into());
    }
    let map_grid = if args.map {
        let standard = MapGrid::standard();
        let grid = MapGrid {
            latencies: match &request {
                LatencyRequest::Sweep(latencies) => latencies.clone(),
                _ => standard.latencies,
            },
            frame_losses: args.map_loss.clone(),
            speeds: args.map_speed.iter().map(|kmh| kmh / 3.6).collect(),
        };
        grid.validate(&car).map_err(|e| BadInput(format!("--map: {e}")))?;
        Some(grid)
    } else {
        None
    };
    let plan = ManoeuvrePlan::at_speed(config.manoeuvre, params.eps(), &car, config.speed)?;
    args.limits.check(
        &config.solver,
        Sampling {
            t_end: plan.duration,
            interval: plan.interval,
        },
    )?;
    let mut plan = OutputPlan::new()
        .input_if("--params", args.params.params.as_deref())
        .input_if("--car", args.car.car.as_deref());
    if let Some(dir) = &args.out {
        plan = plan.folder("--out", dir, own_files());
    }
    let mut tx = plan.begin()?;
    let report = run_feel(&params, &car, &config).hint_divergence(&config.solver)?;
    let sweep = match &request {
        LatencyRequest::Sweep(latencies) => {
            Some(latency_sweep(&params, &car, &config, &report, latencies).hint_divergence(&config.solver)?)
        }
        _ => None,
    };
    let stability = if args.stability {
        let latencies = match &request {
            LatencyRequest::Sweep(latencies) => latencies.clone(),
            _ => (0..=100).map(|ms| ms as f64 * 1e-3).collect(),
        };
        for &l in &latencies {
            latency_periods(&car, l)?;
        }
        Some(stability_analysis(&params, &car, &config, &report, &latencies).hint_divergence(&config.solver)?)
    } else {
        None
    };
    let map = match &map_grid {
        Some(grid) => Some(stability_map(&params, &car, &config, grid).hint_divergence(&config.solver)?),
        None => None,
    };
    let outcome = FeelOutcome {
        report,
        sweep,
        stability,
        map,
        params_source: args.params.source(),
        car_source: args.car.source(),
    };
    let json = files::json_text(&outcome)?;
    if let Some(dir) = &args.out {
        for (name, bytes) in files::contents(&outcome, &json)? {
            tx.write(&dir.join(name), &bytes)?;
        }
        for fig in figures::feel::feel_figures(&outcome.report, outcome.sweep.as_deref()) {
            plot::stage_figure(&fig, dir, &mut tx)?;
        }
        if let Some(map) = &outcome.map {
            plot::stage_figure(&figures::feel::map_figure(map), dir, &mut tx)?;
        }
    }
    tx.commit()?;
    if args.json {
        crate::output::out!("{json}\n")?;
    } else {
        crate::output::out!("{}", text::report_text(&outcome))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use steerfeel::embedded_car_params;

    use super::*;

    #[test]
    fn latencies_are_checked_in_milliseconds_and_converted_to_seconds() {
        let car = embedded_car_params();
        assert_eq!(latency_request(&[], &car).unwrap(), LatencyRequest::CarFile);
        assert_eq!(latency_request(&[5.0], &car).unwrap(), LatencyRequest::Run(0.005));
        assert_eq!(
            latency_request(&[0.0, 10.0], &car).unwrap(),
            LatencyRequest::Sweep(vec![0.0, 0.01])
        );
        let message = |ms: &[f64]| format!("{:#}", latency_request(ms, &car).unwrap_err());
        assert!(message(&[0.3]).contains("--latency 0.3 ms"), "{}", message(&[0.3]));
        assert!(message(&[0.3]).contains("a whole number of controller periods (0.001 s)"));
        assert!(message(&[-1.0]).contains("a latency >= 0 s"), "{}", message(&[-1.0]));
        assert!(message(&[10.0, 5.0]).contains("expected increasing latencies"));
        assert!(message(&[5.0, 5.0]).contains("each once"));
    }
}
