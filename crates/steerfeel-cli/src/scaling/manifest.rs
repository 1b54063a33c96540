//! `study.json`'s `study` object: everything that defines a scaling study (design, settings,
//! the base parameter set) and which shard a folder holds. Two shards fit together when their
//! studies are equal but for the shard; the design is rebuilt from it on merge.

use std::collections::BTreeMap;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use steerfeel::scaling::{Bootstrap, Design, DesignKind, Factor, Range, Shard};
use steerfeel::{Parameters, ScalingConfig, SolverConfig};

use crate::BadInput;

/// The format tag of `study.json`.
pub const FORMAT: &str = "steerfeel-scaling-study/2";

/// The search settings of a study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// `rk4`, `dopri5` or `rodas4`.
    pub solver: String,
    /// RK4 step [s].
    pub dt: Option<f64>,
    /// Relative tolerance of an adaptive solver.
    pub rtol: Option<f64>,
    /// Absolute tolerance of an adaptive solver.
    pub atol: Option<f64>,
    /// Sample interval of Eq. 4.4 [s].
    pub sample: f64,
    /// Fraction defining tau_HWA.
    pub tau_fraction: f64,
    /// Accuracy of the best amplitude [N m].
    pub refine_tol: f64,
    /// Initial run length [s].
    pub horizon: f64,
    /// The criterion of Eq. 4.1 [%].
    pub criterion_pct: f64,
}

impl Settings {
    /// The settings of a search configuration.
    pub fn of(config: &ScalingConfig) -> Self {
        let tol = config.solver.tolerances();
        Self {
            solver: config.solver.name().into(),
            dt: config.solver.dt(),
            rtol: tol.map(|t| t.rtol),
            atol: tol.map(|t| t.atol),
            sample: config.sample_interval,
            tau_fraction: config.tau_fraction,
            refine_tol: config.tolerance,
            horizon: config.horizon,
            criterion_pct: config.criterion_pct,
        }
    }

    /// The solver these settings name.
    pub fn solver(&self) -> Result<SolverConfig> {
        Ok(steerfeel::solver_from_options(
            Some(&self.solver),
            self.dt,
            self.rtol,
            self.atol,
            "",
        )?)
    }
}

/// The bootstrap of a study's confidence intervals.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BootstrapSettings {
    /// Resamples.
    pub resamples: usize,
    /// Confidence level.
    pub confidence: f64,
    /// Seed.
    pub seed: u64,
}

impl From<Bootstrap> for BootstrapSettings {
    fn from(b: Bootstrap) -> Self {
        Self {
            resamples: b.resamples,
            confidence: b.confidence,
            seed: b.seed,
        }
    }
}

impl From<BootstrapSettings> for Bootstrap {
    fn from(b: BootstrapSettings) -> Self {
        Self {
            resamples: b.resamples,
            confidence: b.confidence,
            seed: b.seed,
        }
    }
}

/// What defines a study, and the shard a folder holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// [`FORMAT`].
    pub format: String,
    /// `sweep`, `design` or `given`.
    pub kind: String,
    /// The factors' symbols, in column order.
    pub factors: Vec<String>,
    /// Each factor's range `[lower, upper]`.
    pub ranges: Vec<[f64; 2]>,
    /// A sweep's points per factor.
    pub points_per_factor: Option<usize>,
    /// A Saltelli design's base samples N.
    pub samples: Option<usize>,
    /// A Saltelli design's Sobol' seed.
    pub seed: Option<u32>,
    /// Points in the whole design.
    pub design_points: usize,
    /// The shard this folder holds, `K/N` (`1/1`: the whole study).
    pub shard: String,
    /// The search settings.
    pub settings: Settings,
    /// The bootstrap of the indices (designs and given points).
    pub bootstrap: Option<BootstrapSettings>,
    /// Where the base parameters came from (informative; not compared).
    pub params_source: String,
    /// Every base parameter, by path.
    pub params: BTreeMap<String, f64>,
}

impl Study {
    /// The study of `design` on `base` with `config` (and the indices' `bootstrap`), for `shard`.
    pub fn new(
        design: &Design,
        base: &Parameters,
        source: &str,
        config: &ScalingConfig,
        bootstrap: Option<Bootstrap>,
        shard: Shard,
    ) -> Self {
        let (kind, points_per_factor, samples, seed) = match design.kind {
            DesignKind::Sweep { points } => ("sweep", Some(points), None, None),
            DesignKind::Saltelli { samples, seed } => ("design", None, Some(samples), Some(seed)),
            DesignKind::Given => ("given", None, None, None),
        };
        Self {
            format: FORMAT.into(),
            kind: kind.into(),
            factors: design.factors.iter().map(|f| f.symbol().to_string()).collect(),
            ranges: design.ranges.iter().map(|r| [r.lower, r.upper]).collect(),
            points_per_factor,
            samples,
            seed,
            design_points: design.len(),
            shard: shard.to_string(),
            settings: Settings::of(config),
            bootstrap: bootstrap.map(Into::into),
            params_source: source.into(),
            params: base.entries().into_iter().map(|(path, v, _)| (path, v)).collect(),
        }
    }

    /// The shard.
    pub fn shard(&self) -> Result<Shard> {
        Ok(Shard::parse(&self.shard)?)
    }

    /// The factors.
    pub fn factors(&self) -> Result<Vec<Factor>> {
        self.factors
            .iter()
            .map(|f| f.parse::<Factor>().map_err(Into::into))
            .collect()
    }

    /// The same study with the shard and the informative fields blanked: what must agree for
    /// two shards to fit together.
    pub fn identity(&self) -> Self {
        Self {
            shard: String::new(),
            params_source: String::new(),
            ..self.clone()
        }
    }

    /// The base parameter set: the embedded set with every recorded value, `eps` and
    /// `excitation` first, then the `hwa`/`rwa` values that differ from what they inherit.
    pub fn base(&self) -> Result<Parameters> {
        let mut p = Parameters::embedded();
        let mut later = Vec::new();
        for (path, &v) in &self.params {
            if path.starts_with("eps.") || path.starts_with("excitation.") {
                p.set(path, v)
                    .with_context(|| format!("study.json: parameter {path}"))?;
            } else {
                later.push((path, v));
            }
        }
        for (path, v) in later {
            if p.get(path)? != v {
                p.set(path, v)
                    .with_context(|| format!("study.json: parameter {path}"))?;
            }
        }
        Ok(p)
    }

    /// Rebuilds the design (sweeps and Saltelli designs; a given design needs its points).
    pub fn design(&self, base: &Parameters, given: Option<Vec<Vec<f64>>>) -> Result<Design> {
        let factors = self.factors()?;
        if factors.len() != self.ranges.len() {
            return Err(BadInput("study.json: one range per factor expected".into()).into());
        }
        let with_ranges = || -> Result<Vec<(Factor, Range)>> {
            factors
                .iter()
                .zip(&self.ranges)
                .map(|(&f, r)| Ok((f, Range::new(r[0], r[1])?)))
                .collect()
        };
        let design = match (self.kind.as_str(), self.points_per_factor, self.samples, self.seed) {
            ("sweep", Some(points), _, _) => Design::sweep(base, &with_ranges()?, points)?,
            ("design", _, Some(samples), Some(seed)) => Design::saltelli(base, &with_ranges()?, samples, seed)?,
            ("given", _, _, _) => {
                let values = given.ok_or_else(|| BadInput("a given design needs its points".into()))?;
                Design::given(base, &factors, values)?
            }
            (kind, ..) => return Err(BadInput(format!("study.json: an incomplete `{kind}` study")).into()),
        };
        if design.len() != self.design_points {
            return Err(BadInput(format!(
                "study.json: the design rebuilt has {} points, the file says {}",
                design.len(),
                self.design_points
            ))
            .into());
        }
        Ok(design)
    }
}
