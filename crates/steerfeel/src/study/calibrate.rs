//! Fitting parameters to targets: the paper's published results (Table 1 rows, tau_HWA, the best
//! amplitude and errors) or measured trajectories, with Nelder-Mead (argmin) inside bounds.
//!
//! Each free parameter is named by its TOML path and moves inside `[lower, upper]` through the
//! smooth map `p = lower + (upper - lower) (1 + sin x) / 2` (in log space for scale parameters),
//! so the unconstrained simplex never leaves the bounds. The cost is
//! `sum (weight * residual)^2` with residuals in percentage points or percent (see
//! [`TargetSpec`]). Everything is deterministic: same spec, same result, bit for bit.

use std::cell::{Cell, RefCell};
use std::path::{Path, PathBuf};

use argmin::core::{CostFunction, Executor};
use argmin::solver::neldermead::NelderMead;
use serde::Deserialize;

use crate::error::{Error, Result};
use crate::study::experiment::{run_experiment, ExperimentConfig, NoProgress, PAPER_AMPLITUDES};
use crate::study::metric::DEFAULT_TAU_FRACTION;
use steerfeel_core::{Eps, Hwa, Rwa, Sampling, SolverConfig, SystemKind};

use crate::io::Parameters;
use crate::input::{Inputs, Signal, Table};
use crate::run::solver_from_options;
use crate::run::{simulate, Trajectory};

/// A calibration: free parameters, targets and settings (the `calibrate` TOML file).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// How the fit runs.
    #[serde(default)]
    pub settings: FitSettings,
    /// The parameters to fit (`[[parameter]]` tables).
    #[serde(rename = "parameter", default)]
    pub parameters: Vec<FreeParameter>,
    /// What to fit them to (`[[target]]` tables).
    #[serde(rename = "target", default)]
    pub targets: Vec<TargetSpec>,
}

/// Settings of a fit. Defaults in brackets.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "FitSettingsFile")]
pub struct FitSettings {
    /// Solver during the fit [the library default, Dopri5 at rtol 1e-6, atol 1e-8]. In the spec
    /// file: `solver` (`rk4`, `dopri5`, `rodas4`), `dt` (rk4 only; alone it selects rk4), `rtol`
    /// and `atol` (adaptive solvers only), by the command line's rule
    /// ([`crate::solver_from_options`]).
    pub solver: SolverConfig,
    /// Sample interval of the error metric and of simulated trajectories [s] [1e-3].
    pub sample: f64,
    /// Fraction of the settled angle defining tau_HWA [1 - 1/e].
    pub tau_fraction: f64,
    /// The experiment's amplitude grid [N m] [the paper's 13]; target rows are added to it.
    pub amplitudes: Vec<f64>,
    /// Most cost evaluations [300].
    pub max_evaluations: usize,
    /// Stop when the costs of the simplex differ by less than this (standard deviation) [1e-6].
    pub tolerance: f64,
    /// Initial simplex step in the unconstrained coordinate (pi/2 spans half a range) [0.3].
    pub initial_step: f64,
    /// Nelder-Mead restarts from the best point while they improve the cost [2].
    pub restarts: usize,
}

/// `[settings]` as the spec file writes it: the solver by name and optional settings.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct FitSettingsFile {
    solver: Option<String>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    sample: f64,
    tau_fraction: f64,
    amplitudes: Vec<f64>,
    max_evaluations: usize,
    tolerance: f64,
    initial_step: f64,
    restarts: usize,
}

impl Default for FitSettingsFile {
    fn default() -> Self {
        let d = FitSettings::default();
        Self {
            solver: None,
            dt: None,
            rtol: None,
            atol: None,
            sample: d.sample,
            tau_fraction: d.tau_fraction,
            amplitudes: d.amplitudes,
            max_evaluations: d.max_evaluations,
            tolerance: d.tolerance,
            initial_step: d.initial_step,
            restarts: d.restarts,
        }
    }
}

impl TryFrom<FitSettingsFile> for FitSettings {
    type Error = Error;

    fn try_from(f: FitSettingsFile) -> Result<Self> {
        Ok(Self {
            solver: solver_from_options(f.solver.as_deref(), f.dt, f.rtol, f.atol, "settings.")?,
            sample: f.sample,
            tau_fraction: f.tau_fraction,
            amplitudes: f.amplitudes,
            max_evaluations: f.max_evaluations,
            tolerance: f.tolerance,
            initial_step: f.initial_step,
            restarts: f.restarts,
        })
    }
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            solver: SolverConfig::DEFAULT,
            sample: 1e-3,
            tau_fraction: DEFAULT_TAU_FRACTION,
            amplitudes: PAPER_AMPLITUDES.to_vec(),
            max_evaluations: 300,
            tolerance: 1e-6,
            initial_step: 0.3,
            restarts: 2,
        }
    }
}

/// How a parameter moves between its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Uniformly in log(p): for scale parameters (dampings, stiffnesses, inertias).
    Log,
    /// Uniformly in p.
    Linear,
}

/// One parameter to fit.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeParameter {
    /// TOML path, e.g. `eps.rack.damping`. An `eps` path also moves the `hwa`/`rwa` keys that
    /// inherit it (the paper's equal-parameter case).
    pub path: String,
    /// Lower bound (in the parameter's unit).
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// `log` or `linear` [log when lower > 0].
    #[serde(default)]
    pub scale: Option<Scale>,
    /// Starting value [the base parameter set's value].
    #[serde(default)]
    pub start: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// One target of the fit, with the unit of its residual.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TargetSpec {
    /// A Table 1 row: residual = model error - `error_pct` [percentage points].
    TableRow {
        /// The HWA amplitude [N m].
        amplitude: f64,
        /// The mean relative error to reach [%].
        error_pct: f64,
        /// Weight of the residual.
        #[serde(default = "one")]
        weight: f64,
    },
    /// tau_HWA: residual = 100 (model - value) / value [%].
    TauHwa {
        /// [s]
        value: f64,
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
    },
    /// The refined best amplitude: residual = 100 (model - value) / value [%].
    BestAmplitude {
        /// [N m]
        value: f64,
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
    },
    /// The best member's mean relative error: residual = model - value [points].
    BestError {
        /// [%]
        value: f64,
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
    },
    /// The mean error inside the excitation window: residual = model - value [points].
    ExcitationWindowError {
        /// [%]
        value: f64,
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
    },
    /// A measured trajectory: residual = 100 RMS(model - measured) / RMS(measured) [%] over the
    /// CSV's samples (model interpolated linearly at the measured times).
    Trajectory {
        /// `eps`, `hwa` or `rwa`.
        system: String,
        /// CSV file with a header row (relative paths: to the spec file).
        csv: PathBuf,
        /// The model's state to compare, e.g. `theta_sw`.
        column: String,
        /// The CSV's time column [`t`].
        #[serde(default)]
        time_column: Option<String>,
        /// The CSV's value column [same name as `column`].
        #[serde(default)]
        value_column: Option<String>,
        /// Motor torque pulse amplitude [N m] (ignored when `input_table` is given).
        #[serde(default)]
        amplitude: f64,
        /// Pulse duration [s] [excitation.duration].
        #[serde(default)]
        duration: Option<f64>,
        /// A CSV table (t, T_em) for the motor torque instead of a pulse.
        #[serde(default)]
        input_table: Option<PathBuf>,
        /// Weight.
        #[serde(default = "one")]
        weight: f64,
    },
}

/// A measured trajectory, loaded.
#[derive(Debug, Clone, PartialEq)]
struct Measured {
    system: SystemKind,
    inputs: Inputs,
    column: usize,
    times: Vec<f64>,
    values: Vec<f64>,
    rms: f64,
}

/// A target, checked and loaded.
#[derive(Debug, Clone, PartialEq)]
enum Target {
    TableRow { amplitude: f64, error_pct: f64 },
    TauHwa(f64),
    BestAmplitude(f64),
    BestError(f64),
    ExcitationWindowError(f64),
    Trajectory(Box<Measured>),
}

/// One target's value, the fit's value and the weighted residual.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetFit {
    /// What the target is, e.g. `Table 1 row A = 3.2769 N m [%]`.
    pub name: String,
    /// The target value (NaN for a trajectory: see `name`).
    pub target: f64,
    /// The fitted model's value.
    pub fitted: f64,
    /// The residual in its unit (points or percent).
    pub residual: f64,
    /// Its weight.
    pub weight: f64,
}

/// One fitted parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterFit {
    /// TOML path.
    pub path: String,
    /// Starting value.
    pub start: f64,
    /// Fitted value.
    pub fitted: f64,
    /// Bounds.
    pub lower: f64,
    /// Bounds.
    pub upper: f64,
    /// Whether the fit ended within 0.1 % (of the range) of a bound.
    pub at_bound: bool,
}

/// What a calibration found.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationResult {
    /// The fitted parameter set.
    pub params: Parameters,
    /// The cost at the start.
    pub start_cost: f64,
    /// The cost at the end.
    pub cost: f64,
    /// Cost evaluations made.
    pub evaluations: usize,
    /// Evaluations whose simulation failed (diverged, no time constant): given a large cost.
    pub failed_evaluations: usize,
    /// Each target at the end.
    pub targets: Vec<TargetFit>,
    /// Each parameter at the end.
    pub parameters: Vec<ParameterFit>,
}

/// Receives the progress of a fit.
pub trait CalibrationProgress: Sync {
    /// Evaluation `n` (of at most `max`) had `cost`; the best so far is `best`.
    fn evaluated(&self, _n: usize, _max: usize, _cost: f64, _best: f64) {}
}

impl CalibrationProgress for NoProgress {}

/// The cost given to a parameter set whose simulation fails.
const FAILED_COST: f64 = 1e12;

impl CalibrationSpec {
    /// Reads a spec file; relative CSV paths in it are taken relative to its folder.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut spec = Self::from_toml_str(&text, &path.display().to_string())?;
        let dir = path.parent().unwrap_or(Path::new("."));
        for t in &mut spec.targets {
            if let TargetSpec::Trajectory { csv, input_table, .. } = t {
                if csv.is_relative() {
                    *csv = dir.join(&*csv);
                }
                if let Some(p) = input_table {
                    if p.is_relative() {
                        *p = dir.join(&*p);
                    }
                }
            }
        }
        Ok(spec)
    }

    /// Parses a spec; `file` names it in errors.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        toml::from_str(text).map_err(|e| Error::ParamsSyntax {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
    }
}

fn bad(file: &str, key: String, value: String, expected: &str) -> Error {
    Error::InvalidValue {
        file: file.to_string(),
        key,
        value,
        expected: expected.to_string(),
    }
}

/// A free parameter with its bounds checked and its map to the unconstrained coordinate.
#[derive(Debug, Clone)]
struct Mapped {
    path: String,
    lo: f64,
    hi: f64,
    log: bool,
    start: f64,
}

impl Mapped {
    fn to_value(&self, x: f64) -> f64 {
        let u = 0.5 * (1.0 + x.sin());
        if self.log {
            (self.lo.ln() + u * (self.hi.ln() - self.lo.ln()))
                .exp()
                .clamp(self.lo, self.hi)
        } else {
            (self.lo + u * (self.hi - self.lo)).clamp(self.lo, self.hi)
        }
    }

    fn to_coordinate(&self, p: f64) -> f64 {
        let u = if self.hi == self.lo {
            0.5
        } else if self.log {
            (p.ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (p - self.lo) / (self.hi - self.lo)
        };
        (2.0 * u - 1.0).clamp(-1.0, 1.0).asin()
    }
}

/// Targets with their weights.
type Weighted = Vec<(Target, f64)>;

fn check_spec(base: &Parameters, spec: &CalibrationSpec) -> Result<(Vec<Mapped>, Weighted)> {
    let file = "calibration spec";
    let s = &spec.settings;
    if spec.parameters.is_empty() {
        return Err(bad(file, "parameter".into(), "[]".into(), "at least one [[parameter]]"));
    }
    if spec.targets.is_empty() {
        return Err(bad(file, "target".into(), "[]".into(), "at least one [[target]]"));
    }
    if s.max_evaluations == 0 {
        return Err(bad(file, "settings.max_evaluations".into(), "0".into(), "at least 1"));
    }
    let mut mapped = Vec::new();
    for (i, p) in spec.parameters.iter().enumerate() {
        let field = Parameters::spec(&p.path)?;
        let key = |k: &str| format!("parameter[{i}] ({}).{k}", p.path);
        for (k, v) in [("lower", p.lower), ("upper", p.upper)] {
            if !field.constraint.admits(v) {
                return Err(bad(file, key(k), v.to_string(), "a value the parameter admits"));
            }
        }
        if p.lower > p.upper {
            return Err(bad(
                file,
                key("lower"),
                format!("{} > upper {}", p.lower, p.upper),
                "lower <= upper",
            ));
        }
        let log = match p.scale {
            Some(Scale::Log) if p.lower <= 0.0 => {
                return Err(bad(
                    file,
                    key("scale"),
                    "log".into(),
                    "linear scale for a lower bound <= 0",
                ))
            }
            Some(Scale::Log) => true,
            Some(Scale::Linear) => false,
            None => p.lower > 0.0,
        };
        let start = match p.start {
            Some(v) => v,
            None => base.get(&p.path)?,
        };
        if !(start >= p.lower && start <= p.upper) {
            return Err(bad(
                file,
                key("start"),
                start.to_string(),
                &format!("a start inside [{}, {}]", p.lower, p.upper),
            ));
        }
        if mapped.iter().any(|m: &Mapped| m.path == p.path) {
            return Err(bad(file, key("path"), p.path.clone(), "each parameter once"));
        }
        mapped.push(Mapped {
            path: p.path.clone(),
            lo: p.lower,
            hi: p.upper,
            log,
            start,
        });
    }
    let mut targets = Vec::new();
    let t_max = base.excitation.reference_amplitude;
    for (i, t) in spec.targets.iter().enumerate() {
        let key = |k: &str| format!("target[{i}].{k}");
        let finite = |k: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(file, key(k), v.to_string(), "a finite number"))
            }
        };
        let (target, weight) = match t {
            TargetSpec::TableRow {
                amplitude,
                error_pct,
                weight,
            } => {
                if !(*amplitude >= 0.0 && *amplitude <= t_max) {
                    return Err(bad(
                        file,
                        key("amplitude"),
                        amplitude.to_string(),
                        &format!("an amplitude in [0, T_max = {t_max}] N m"),
                    ));
                }
                finite("error_pct", *error_pct)?;
                (
                    Target::TableRow {
                        amplitude: *amplitude,
                        error_pct: *error_pct,
                    },
                    *weight,
                )
            }
            TargetSpec::TauHwa { value, weight } => {
                finite("value", *value)?;
                (Target::TauHwa(*value), *weight)
            }
            TargetSpec::BestAmplitude { value, weight } => {
                finite("value", *value)?;
                (Target::BestAmplitude(*value), *weight)
            }
            TargetSpec::BestError { value, weight } => {
                finite("value", *value)?;
                (Target::BestError(*value), *weight)
            }
            TargetSpec::ExcitationWindowError { value, weight } => {
                finite("value", *value)?;
                (Target::ExcitationWindowError(*value), *weight)
            }
            TargetSpec::Trajectory {
                system,
                csv,
                column,
                time_column,
                value_column,
                amplitude,
                duration,
                input_table,
                weight,
            } => {
                let kind: SystemKind = system
                    .parse()
                    .map_err(|_| bad(file, key("system"), system.clone(), "eps, hwa or rwa"))?;
                let names = kind.state_names();
                let col = names.iter().position(|n| n == column).ok_or_else(|| {
                    bad(
                        file,
                        key("column"),
                        column.clone(),
                        &format!("a state of {system}: {}", names.join(", ")),
                    )
                })?;
                let motor = match input_table {
                    Some(p) => Signal::Table(Table::from_csv_path(p)?),
                    None => Signal::pulse(*amplitude, duration.unwrap_or(base.excitation.duration)),
                };
                motor.validate(&key("input"))?;
                let (times, values) = read_measured(
                    csv,
                    time_column.as_deref().unwrap_or("t"),
                    value_column.as_deref().unwrap_or(column),
                )?;
                let rms = (values.iter().map(|v| v * v).sum::<f64>() / values.len() as f64).sqrt();
                if rms == 0.0 {
                    return Err(bad(
                        file,
                        key("csv"),
                        csv.display().to_string(),
                        "a measurement that is not all zero",
                    ));
                }
                (
                    Target::Trajectory(Box::new(Measured {
                        system: kind,
                        inputs: Inputs::motor(motor),
                        column: col,
                        times,
                        values,
                        rms,
                    })),
                    *weight,
                )
            }
        };
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(bad(file, key("weight"), weight.to_string(), "a weight >= 0"));
        }
        targets.push((target, weight));
    }
    Ok((mapped, targets))
}

/// Reads the (time, value) columns of a measurement CSV with a header row.
fn read_measured(path: &Path, time_column: &str, value_column: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let name = path.display().to_string();
    let err = |message: String| Error::Signal {
        source_name: name.clone(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| err(e.to_string()))?.clone();
    let find = |c: &str| {
        headers.iter().position(|h| h == c).ok_or_else(|| {
            err(format!(
                "no column `{c}` (columns: {})",
                headers.iter().collect::<Vec<_>>().join(", ")
            ))
        })
    };
    let (ti, vi) = (find(time_column)?, find(value_column)?);
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(|e| err(e.to_string()))?;
        let parse = |i: usize| -> Result<f64> {
            record
                .get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(format!("row {}: column {} is not a finite number", row + 2, i + 1)))
        };
        let t = parse(ti)?;
        if t < 0.0 || times.last().is_some_and(|&p| t <= p) {
            return Err(err(format!(
                "row {}: t = {t} s: times must be >= 0 and increase",
                row + 2
            )));
        }
        times.push(t);
        values.push(parse(vi)?);
    }
    if times.is_empty() {
        return Err(err("no data rows".into()));
    }
    Ok((times, values))
}

fn interpolate(traj: &Trajectory, column: usize, t: f64) -> f64 {
    let times = traj.times();
    let k = times.partition_point(|&x| x <= t).clamp(1, times.len() - 1);
    let (t0, t1) = (times[k - 1], times[k]);
    let (v0, v1) = (traj.row(k - 1)[column], traj.row(k)[column]);
    v0 + (v1 - v0) * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
}

/// Evaluates every target for one parameter set.
fn evaluate(params: &Parameters, targets: &[(Target, f64)], settings: &FitSettings) -> Result<Vec<TargetFit>> {
    let needs_experiment = targets.iter().any(|(t, _)| !matches!(t, Target::Trajectory(_)));
    let experiment = if needs_experiment {
        let mut amplitudes = settings.amplitudes.clone();
        for (t, _) in targets {
            if let Target::TableRow { amplitude, .. } = t {
                if !amplitudes.contains(amplitude) {
                    amplitudes.push(*amplitude);
                }
            }
        }
        let config = ExperimentConfig {
            amplitudes,
            solver: settings.solver,
            sample_interval: settings.sample,
            tau_fraction: settings.tau_fraction,
            ..ExperimentConfig::default()
        };
        Some(run_experiment(params, &config, &NoProgress)?)
    } else {
        None
    };
    let mut out = Vec::with_capacity(targets.len());
    for (target, weight) in targets {
        let fit = |name: String, target: f64, fitted: f64, residual: f64| TargetFit {
            name,
            target,
            fitted,
            residual,
            weight: *weight,
        };
        let e = experiment.as_ref();
        out.push(match target {
            Target::TableRow { amplitude, error_pct } => {
                let r = e.expect("experiment");
                let m = r
                    .family
                    .iter()
                    .find(|m| m.amplitude == *amplitude)
                    .expect("row in grid");
                fit(
                    format!("Table 1 row A = {amplitude} N m [%]"),
                    *error_pct,
                    m.mean_relative_error_pct,
                    m.mean_relative_error_pct - error_pct,
                )
            }
            Target::TauHwa(v) => {
                let got = e.expect("experiment").tau_hwa;
                fit("tau_HWA [s]".into(), *v, got, 100.0 * (got - v) / v)
            }
            Target::BestAmplitude(v) => {
                let got = e.expect("experiment").best.amplitude;
                fit("best amplitude [N m]".into(), *v, got, 100.0 * (got - v) / v)
            }
            Target::BestError(v) => {
                let got = e.expect("experiment").best.mean_relative_error_pct;
                fit("best mean relative error [%]".into(), *v, got, got - v)
            }
            Target::ExcitationWindowError(v) => {
                let got = e.expect("experiment").excitation_window_error_pct;
                fit("excitation-window error [%]".into(), *v, got, got - v)
            }
            Target::Trajectory(m) => {
                let t_end = m.times.last().copied().unwrap_or(0.0).max(settings.sample);
                let sampling = Sampling {
                    t_end: t_end + settings.sample,
                    interval: settings.sample,
                };
                let solver = settings.solver;
                let traj = match m.system {
                    SystemKind::Eps => simulate(&Eps::new(params.eps), &m.inputs, solver, sampling)?,
                    SystemKind::Hwa => simulate(&Hwa::new(params.hwa), &m.inputs, solver, sampling)?,
                    SystemKind::Rwa => simulate(&Rwa::new(params.rwa), &m.inputs, solver, sampling)?,
                };
                let sq: f64 = m
                    .times
                    .iter()
                    .zip(&m.values)
                    .map(|(&t, &v)| (interpolate(&traj, m.column, t) - v).powi(2))
                    .sum();
                let rms = (sq / m.times.len() as f64).sqrt();
                fit(
                    format!("trajectory {} RMS error [% of RMS]", traj.names()[m.column]),
                    0.0,
                    100.0 * rms / m.rms,
                    100.0 * rms / m.rms,
                )
            }
        });
    }
    Ok(out)
}

fn cost_of(fits: &[TargetFit]) -> f64 {
    fits.iter().map(|f| (f.weight * f.residual).powi(2)).sum()
}

fn apply(base: &Parameters, mapped: &[Mapped], x: &[f64]) -> Result<Parameters> {
    let mut p = base.clone();
    for (m, &xi) in mapped.iter().zip(x) {
        p.set(&m.path, m.to_value(xi))?;
    }
    Ok(p)
}

struct Problem<'a> {
    base: &'a Parameters,
    mapped: &'a [Mapped],
    targets: &'a [(Target, f64)],
    settings: &'a FitSettings,
    progress: &'a dyn CalibrationProgress,
    evaluations: Cell<usize>,
    failures: Cell<usize>,
    best: RefCell<(f64, Vec<f64>)>,
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        // The start, and each restart's centre, is the best point so far and already costed:
        // evaluations are deterministic, so its cost is reused instead of simulated again.
        {
            let best = self.best.borrow();
            if best.1 == *x {
                return Ok(best.0);
            }
        }
        let n = self.evaluations.get() + 1;
        if n > self.settings.max_evaluations {
            // Past the budget every point costs the same and nothing is simulated: the simplex
            // collapses at once and the best point found stays the answer.
            return Ok(FAILED_COST);
        }
        self.evaluations.set(n);
        let cost = match apply(self.base, self.mapped, x).and_then(|p| evaluate(&p, self.targets, self.settings)) {
            Ok(fits) => cost_of(&fits),
            Err(_) => {
                self.failures.set(self.failures.get() + 1);
                FAILED_COST
            }
        };
        let mut best = self.best.borrow_mut();
        if cost < best.0 {
            *best = (cost, x.clone());
        }
        self.progress.evaluated(n, self.settings.max_evaluations, cost, best.0);
        Ok(cost)
    }
}

/// Fits `spec.parameters` of `base` to `spec.targets`.
pub fn calibrate(
    base: &Parameters,
    spec: &CalibrationSpec,
    progress: &dyn CalibrationProgress,
) -> Result<CalibrationResult> {
    let (mapped, targets) = check_spec(base, spec)?;
    let settings = &spec.settings;
    let x0: Vec<f64> = mapped.iter().map(|m| m.to_coordinate(m.start)).collect();
    let start_params = apply(base, &mapped, &x0)?;
    // A start whose simulation fails is costed like any failed point: the fit moves away from it.
    let (start_cost, start_failed) = match evaluate(&start_params, &targets, settings) {
        Ok(fits) => (cost_of(&fits), 0),
        Err(_) => (FAILED_COST, 1),
    };
    let mut problem = Problem {
        base,
        mapped: &mapped,
        targets: &targets,
        settings,
        progress,
        evaluations: Cell::new(0),
        failures: Cell::new(start_failed),
        best: RefCell::new((start_cost, x0.clone())),
    };
    // Nelder-Mead, restarted from the best point with a fresh simplex while a round improves the
    // cost and budget is left (a restart undoes the simplex's collapse in a few directions).
    for _ in 0..=settings.restarts {
        let (cost_before, centre) = problem.best.borrow().clone();
        if problem.evaluations.get() >= settings.max_evaluations {
            break;
        }
        let mut simplex = vec![centre.clone()];
        for i in 0..centre.len() {
            let mut v = centre.clone();
            // Step towards the middle of the range so the first moves stay inside it.
            v[i] += if centre[i] > 0.0 {
                -settings.initial_step
            } else {
                settings.initial_step
            };
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(settings.tolerance)
            .map_err(|e| Error::Optimizer(e.to_string()))?;
        let run = Executor::new(problem, solver)
            .configure(|s| s.max_iters(settings.max_evaluations as u64))
            .run()
            .map_err(|e| Error::Optimizer(e.to_string()))?;
        problem = run.problem.problem.expect("the problem is returned");
        if problem.best.borrow().0 >= cost_before {
            break;
        }
    }
    let (_, best_x) = problem.best.into_inner();
    let params = apply(base, &mapped, &best_x)?;
    let fits = evaluate(&params, &targets, settings)?;
    let parameters = mapped
        .iter()
        .zip(&best_x)
        .map(|(m, &x)| {
            let v = m.to_value(x);
            let span = m.hi - m.lo;
            ParameterFit {
                path: m.path.clone(),
                start: m.start,
                fitted: v,
                lower: m.lo,
                upper: m.hi,
                at_bound: span > 0.0 && ((v - m.lo) < 1e-3 * span || (m.hi - v) < 1e-3 * span),
            }
        })
        .collect();
    Ok(CalibrationResult {
        cost: cost_of(&fits),
        params,
        start_cost,
        evaluations: problem.evaluations.get(),
        failed_evaluations: problem.failures.get(),
        targets: fits,
        parameters,
    })
}
