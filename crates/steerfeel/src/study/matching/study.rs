//! The strategies judged over the space of HWAs, not at points (`steerfeel match study`): every
//! strategy on each point of a scrambled Sobol' design of the nine Eq. 5.3 ratios, optionally
//! with the ECU's model of the HWA off by a seeded log-uniform factor per parameter, and per
//! strategy the share of points that meet the targets, the median and the worst errors.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::error::{Error, ErrorClass, Result};
use crate::input::Signal;
use crate::io::Parameters;
use crate::study::matching::{match_eps_with_model, Errors, MatchConfig, Status, Strategy};
use crate::study::scaling::{Range, Ratio, StudyProgress};

/// The HWA model parameters a model error scales (the dynamics a bench identifies, each within
/// some per cent; the worm's geometry, from its drawing, stays exact).
pub const MODEL_ERROR_PATHS: [&str; 14] = [
    "hwa.steering_wheel.inertia",
    "hwa.steering_wheel.damping",
    "hwa.torsion_bar.stiffness",
    "hwa.column.inertia",
    "hwa.column.damping",
    "hwa.worm.inertia",
    "hwa.motor.inertia",
    "hwa.motor.damping",
    "hwa.motor.shaft_stiffness",
    "hwa.motor.shaft_damping",
    "hwa.worm_drive.contact_stiffness",
    "hwa.worm_drive.preload",
    "hwa.worm_drive.friction_max",
    "hwa.worm_drive.friction_sharpness",
];

/// Most points of one study (the Sobol' sequence's length).
pub const MAX_POINTS: usize = 1 << 16;

/// How the study is drawn and run.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchStudyConfig {
    /// Points of the design. Default 256.
    pub points: usize,
    /// The Owen scrambling's seed (`sobol_burley`). Default 0.
    pub seed: u32,
    /// The range of every Eq. 5.3 ratio (log-uniform). Default [0.5, 2].
    pub ratio_range: Range,
    /// The model error E: each parameter of [`MODEL_ERROR_PATHS`] in the ECU's model scaled by a
    /// log-uniform factor in [1 - E, 1 + E], drawn from further dimensions of the same design;
    /// 0 is the exact model. Default 0.
    pub model_error: f64,
    /// The strategies, in the order of the outputs. Default every one.
    pub strategies: Vec<Strategy>,
    /// How each point is matched and judged.
    pub matching: MatchConfig,
}

impl Default for MatchStudyConfig {
    fn default() -> Self {
        Self {
            points: 256,
            seed: 0,
            ratio_range: Range { lower: 0.5, upper: 2.0 },
            model_error: 0.0,
            strategies: Strategy::ALL.to_vec(),
            matching: MatchConfig::default(),
        }
    }
}

impl MatchStudyConfig {
    /// Checks the settings before any run.
    pub fn validate(&self) -> Result<()> {
        if self.points == 0 || self.points > MAX_POINTS {
            return Err(Error::InvalidSetting {
                name: "points".into(),
                value: self.points.to_string(),
                expected: format!("1 to {MAX_POINTS} points"),
            });
        }
        if !(self.model_error.is_finite() && (0.0..1.0).contains(&self.model_error)) {
            return Err(Error::InvalidSetting {
                name: "model-error".into(),
                value: self.model_error.to_string(),
                expected: "a relative model error E in [0, 1) (each factor in [1 - E, 1 + E])".into(),
            });
        }
        if self.strategies.is_empty() {
            return Err(Error::InvalidSetting {
                name: "strategies".into(),
                value: String::new(),
                expected: "at least one strategy".into(),
            });
        }
        self.ratio_range.validate()
    }
}

/// One point of the design.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyPoint {
    /// Its position in the design (0-based).
    pub index: usize,
    /// The nine Eq. 5.3 ratios of the true HWA, in [`Ratio::ALL`] order.
    pub ratios: [f64; 9],
    /// The model's factor on each of [`MODEL_ERROR_PATHS`] (all 1 without a model error).
    pub model_factors: [f64; 14],
    /// Each strategy's outcome, in the config's order.
    pub outcomes: Vec<StrategyOutcome>,
}

/// One strategy on one point.
#[derive(Debug, Clone, PartialEq)]
pub enum StrategyOutcome {
    /// It ran: its errors and whether they meet the point's targets.
    Judged {
        /// The errors.
        errors: Errors,
        /// Whether both targets are met.
        meets: bool,
    },
    /// It (or the point's reference run) failed: why.
    Failed(String),
}

/// One strategy over the whole design.
#[derive(Debug, Clone, PartialEq)]
pub struct StrategySummary {
    /// The strategy.
    pub strategy: Strategy,
    /// Points that meet both targets.
    pub meets: usize,
    /// Points where it failed to run.
    pub failed: usize,
    /// Points in all.
    pub points: usize,
    /// Median and worst window error over the points that ran [%].
    pub window_pct: (f64, f64),
    /// Median and worst whole-window error over the points that ran [%].
    pub whole_window_pct: (f64, f64),
}

impl StrategySummary {
    /// The share of points that meet both targets [%].
    pub fn share_pct(&self) -> f64 {
        100.0 * self.meets as f64 / self.points as f64
    }
}

/// The study: its points and its summary per strategy.
#[derive(Debug, Clone, PartialEq)]
pub struct MatchStudy {
    /// How it was drawn and run.
    pub config: MatchStudyConfig,
    /// The points, in design order.
    pub points: Vec<StudyPoint>,
    /// One summary per strategy, in the config's order.
    pub summaries: Vec<StrategySummary>,
}

/// The design's points: each one's ratios and model factors.
pub fn design(config: &MatchStudyConfig) -> Result<Vec<([f64; 9], [f64; 14])>> {
    config.validate()?;
    let model_range = Range {
        lower: 1.0 - config.model_error,
        upper: 1.0 + config.model_error,
    };
    Ok((0..config.points)
        .map(|i| {
            let u = |dim: usize| f64::from(sobol_burley::sample(i as u32, dim as u32, config.seed));
            let ratios = core::array::from_fn(|d| config.ratio_range.at_log_fraction(u(d)));
            let factors = core::array::from_fn(|d| {
                if config.model_error > 0.0 {
                    model_range.at_log_fraction(u(9 + d))
                } else {
                    1.0
                }
            });
            (ratios, factors)
        })
        .collect())
}

/// The true parameters and the ECU's model of a point: `base` with the HWA at `ratios`, and the
/// same with each model-error parameter times its factor.
pub fn point_sets(base: &Parameters, ratios: &[f64; 9], factors: &[f64; 14]) -> Result<(Parameters, Parameters)> {
    let mut plant = base.clone();
    for (&r, &v) in Ratio::ALL.iter().zip(ratios) {
        plant.set_ratio(r, v)?;
    }
    let mut model = plant.clone();
    for (path, &f) in MODEL_ERROR_PATHS.iter().zip(factors) {
        if f != 1.0 {
            let v = model.get(path)?;
            model.set(path, v * f)?;
        }
    }
    Ok((plant, model))
}

/// Runs the study on `base` for the EPS reference torque `reference`, telling `progress` as
/// points are done.
pub fn run_match_study(
    base: &Parameters,
    reference: &Signal,
    config: &MatchStudyConfig,
    progress: &dyn StudyProgress,
) -> Result<MatchStudy> {
    let drawn = design(config)?;
    config.matching.validate(base)?;
    let done = AtomicUsize::new(0);
    let points = drawn
        .par_iter()
        .enumerate()
        .map(|(index, (ratios, factors))| {
            let outcomes = point_outcomes(base, reference, config, ratios, factors)?;
            progress.point_done(done.fetch_add(1, Ordering::Relaxed) + 1, drawn.len());
            Ok(StudyPoint {
                index,
                ratios: *ratios,
                model_factors: *factors,
                outcomes,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let summaries = config
        .strategies
        .iter()
        .enumerate()
        .map(|(k, &strategy)| summarise(strategy, points.iter().map(|p| &p.outcomes[k])))
        .collect();
    Ok(MatchStudy {
        config: config.clone(),
        points,
        summaries,
    })
}

/// The outcomes of every strategy on one point (a run failure of the point's own runs fails
/// each strategy; bad input stops the study).
fn point_outcomes(
    base: &Parameters,
    reference: &Signal,
    config: &MatchStudyConfig,
    ratios: &[f64; 9],
    factors: &[f64; 14],
) -> Result<Vec<StrategyOutcome>> {
    let (plant, model) = point_sets(base, ratios, factors)?;
    let run = |strategies: &[Strategy]| match_eps_with_model(&plant, &model, reference, strategies, &config.matching);
    let judged = |m: &crate::study::matching::Matching, s: Strategy| match m.result(s) {
        Some(r) => StrategyOutcome::Judged {
            errors: r.errors,
            meets: r.status == Status::Meets,
        },
        None => StrategyOutcome::Failed(
            m.failures
                .iter()
                .find(|f| f.strategy == s)
                .map_or_else(|| "not run".into(), |f| f.reason.clone()),
        ),
    };
    match run(&config.strategies) {
        Ok(m) => Ok(config.strategies.iter().map(|&s| judged(&m, s)).collect()),
        // A run failure (one strategy's HWA run out of steps, or the point's own runs): each
        // strategy alone, so one that fails does not take the others down.
        Err(e) if e.class() == ErrorClass::RunFailed => config
            .strategies
            .iter()
            .map(|&s| match run(&[s]) {
                Ok(m) => Ok(judged(&m, s)),
                Err(e) if e.class() == ErrorClass::RunFailed => Ok(StrategyOutcome::Failed(e.to_string())),
                Err(e) => Err(e),
            })
            .collect(),
        Err(e) => Err(e),
    }
}

/// The median of `values` (sorted in place; NaN-free); 0 for none.
fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

fn summarise<'a>(strategy: Strategy, outcomes: impl Iterator<Item = &'a StrategyOutcome>) -> StrategySummary {
    let (mut window, mut whole) = (Vec::new(), Vec::new());
    let (mut meets, mut failed, mut points) = (0, 0, 0);
    for o in outcomes {
        points += 1;
        match o {
            StrategyOutcome::Judged { errors, meets: m } => {
                meets += usize::from(*m);
                window.push(errors.window_pct);
                whole.push(errors.whole_window_pct);
            }
            StrategyOutcome::Failed(_) => failed += 1,
        }
    }
    let worst = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    StrategySummary {
        strategy,
        meets,
        failed,
        points,
        window_pct: (median(&mut window), worst(&window)),
        whole_window_pct: (median(&mut whole), worst(&whole)),
    }
}

/// |Spearman's rank correlation| of each ratio (in [`Ratio::ALL`] order) with `strategy`'s
/// error `error` picks (the window's or the whole window's) over the points where it ran: which
/// ratios the error rides on.
pub fn influence(study: &MatchStudy, strategy: Strategy, error: fn(&Errors) -> f64) -> Vec<(Ratio, f64)> {
    let Some(k) = study.config.strategies.iter().position(|&s| s == strategy) else {
        return Vec::new();
    };
    let rows: Vec<(&StudyPoint, f64)> = study
        .points
        .iter()
        .filter_map(|p| match &p.outcomes[k] {
            StrategyOutcome::Judged { errors, .. } => Some((p, error(errors))),
            StrategyOutcome::Failed(_) => None,
        })
        .collect();
    let ranks = |values: Vec<f64>| -> Vec<f64> {
        let mut order: Vec<usize> = (0..values.len()).collect();
        order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
        let mut r = vec![0.0; values.len()];
        for (rank, &i) in order.iter().enumerate() {
            r[i] = rank as f64;
        }
        r
    };
    let error_ranks = ranks(rows.iter().map(|r| r.1).collect());
    Ratio::ALL
        .iter()
        .enumerate()
        .map(|(d, &ratio)| {
            let x = ranks(rows.iter().map(|r| r.0.ratios[d]).collect());
            (ratio, pearson(&x, &error_ranks).abs())
        })
        .collect()
}

/// Pearson's correlation of two equally long samples (0 where either is constant).
fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    if x.len() < 2 {
        return 0.0;
    }
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        0.0
    } else {
        sxy / (sxx * syy).sqrt()
    }
}
