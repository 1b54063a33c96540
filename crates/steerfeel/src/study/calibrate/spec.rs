//! The calibration spec as the `calibrate` TOML file writes it: settings, free parameters,
//! targets (serde).

use std::path::{Path, PathBuf};

use serde::Deserialize;
use steerfeel_core::SolverConfig;

use crate::error::{Error, Result};
use crate::run::solver_from_options;
use crate::study::experiment::PAPER_AMPLITUDES;
use crate::study::metric::DEFAULT_TAU_FRACTION;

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

impl FitSettingsFile {
    /// Checks the settings a fit cannot run with, when the spec is read rather than at the first
    /// simulation: the experiment would refuse each evaluation, and the fit would end only after
    /// its whole budget of failed evaluations.
    fn check(&self) -> Result<()> {
        let bad = |key: &str, value: f64, expected: &str| {
            Err(Error::InvalidSetting {
                name: format!("settings.{key}"),
                value: crate::number_text(value),
                expected: expected.into(),
            })
        };
        if !(self.sample.is_finite() && self.sample > 0.0) {
            return bad("sample", self.sample, "an interval > 0 s");
        }
        if !(self.tau_fraction > 0.0 && self.tau_fraction < 1.0) {
            return bad("tau_fraction", self.tau_fraction, "a fraction strictly between 0 and 1");
        }
        if let Some(&a) = self.amplitudes.iter().find(|a| !(a.is_finite() && **a >= 0.0)) {
            return bad("amplitudes", a, "finite amplitudes >= 0 N m");
        }
        if !(self.tolerance.is_finite() && self.tolerance >= 0.0) {
            return bad("tolerance", self.tolerance, "a finite tolerance >= 0");
        }
        if !(self.initial_step.is_finite() && self.initial_step > 0.0) {
            return bad(
                "initial_step",
                self.initial_step,
                "a finite step > 0 (pi/2 spans half a range)",
            );
        }
        Ok(())
    }
}

impl TryFrom<FitSettingsFile> for FitSettings {
    type Error = Error;

    fn try_from(f: FitSettingsFile) -> Result<Self> {
        f.check()?;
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
