//! The fit's targets: checked and loaded from the spec (measurements read), and evaluated for one
//! parameter set into weighted residuals.

use std::path::Path;

use steerfeel_core::{interp, Sampling, SystemKind};

use super::spec::{CalibrationSpec, FitSettings, TargetSpec};
use crate::error::{Error, Result};
use crate::input::{Inputs, Signal, Table};
use crate::io::csv::{csv_error, NumericCsv};
use crate::io::Parameters;
use crate::run::simulate_kind;
use crate::study::experiment::{run_experiment, ExperimentConfig, NoProgress};

/// A measured trajectory, loaded.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Measured {
    system: SystemKind,
    inputs: Inputs,
    column: usize,
    times: Vec<f64>,
    values: Vec<f64>,
    rms: f64,
}

/// A target, checked and loaded.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Target {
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

/// Targets with their weights.
pub(super) type Weighted = Vec<(Target, f64)>;

pub(super) fn bad(file: &str, key: String, value: String, expected: &str) -> Error {
    Error::InvalidValue {
        file: file.into(),
        key,
        value,
        expected: expected.to_string(),
    }
}

/// Checks and loads the spec's targets (measurements read, rows checked against T_max).
pub(super) fn check_targets(base: &Parameters, spec: &CalibrationSpec) -> Result<Weighted> {
    let file = "calibration spec";
    let mut targets = Vec::new();
    let t_max = base.excitation().reference_amplitude;
    for (i, t) in spec.targets.iter().enumerate() {
        let key = |k: &str| format!("target[{i}].{k}");
        let finite = |k: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(bad(file, key(k), v.to_string(), "a finite number"))
            }
        };
        // tau_HWA and the best amplitude are fitted by their relative residual: they must be > 0
        // (a 0 target made every cost infinite, and the fit still wrote a "fitted" file).
        let positive = |k: &str, v: f64, unit: &str| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(file, key(k), v.to_string(), &format!("a finite value > 0 {unit}")))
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
                positive("value", *value, "s")?;
                (Target::TauHwa(*value), *weight)
            }
            TargetSpec::BestAmplitude { value, weight } => {
                positive("value", *value, "N m")?;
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
                    None => Signal::pulse(*amplitude, duration.unwrap_or(base.excitation().duration)),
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
    Ok(targets)
}

/// Reads the (time, value) columns of a measurement CSV with a header row.
fn read_measured(path: &Path, time_column: &str, value_column: &str) -> Result<(Vec<f64>, Vec<f64>)> {
    let name = path.display().to_string();
    let table = NumericCsv::from_path(path)?;
    let (ti, vi) = (table.column(time_column, &name)?, table.column(value_column, &name)?);
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for row in &table.rows {
        let (Some(&t), Some(&v)) = (row.values.get(ti), row.values.get(vi)) else {
            return Err(csv_error(
                &name,
                format!("line {}: {} columns, the header has more", row.line, row.values.len()),
            ));
        };
        if t < 0.0 || times.last().is_some_and(|&p| t <= p) {
            return Err(csv_error(
                &name,
                format!("line {}: t = {t} s: times must be >= 0 and increase", row.line),
            ));
        }
        times.push(t);
        values.push(v);
    }
    if times.is_empty() {
        return Err(csv_error(&name, "no data rows".into()));
    }
    Ok((times, values))
}

/// Evaluates every target for one parameter set.
pub(super) fn evaluate(
    params: &Parameters,
    targets: &[(Target, f64)],
    settings: &FitSettings,
) -> Result<Vec<TargetFit>> {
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
                let traj = simulate_kind(m.system, params, &m.inputs, solver, sampling)?;
                let sq: f64 = m
                    .times
                    .iter()
                    .zip(&m.values)
                    .map(|(&t, &v)| (interp::piecewise_linear(traj.times(), |k| traj.row(k)[m.column], t) - v).powi(2))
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

pub(super) fn cost_of(fits: &[TargetFit]) -> f64 {
    fits.iter().map(|f| (f.weight * f.residual).powi(2)).sum()
}
