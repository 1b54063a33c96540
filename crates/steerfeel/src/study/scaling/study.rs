//! Running a scaling study: s* ([`scaling_coefficient`]) at every point of a [`Design`], in
//! parallel (rayon; each point is independent, results in design order, bit for bit the same
//! whatever the thread count), with a progress callback; a point whose simulation fails is
//! recorded with the reason, never dropped, and does not stop the study. A study can be split
//! into shards ([`Shard`]: point i belongs to shard K of N iff i % N == K - 1) run apart and
//! merged back ([`merge_shards`]) into exactly the whole study's results.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use steerfeel_core::{predict_scaling, FrictionLaw, SystemKind};

use crate::error::{Error, Result};
use crate::io::Parameters;
use crate::study::experiment::NoProgress;

use super::design::{Block, Design};
use super::sobol::{sobol_indices, Bootstrap, SaltelliOutputs, SobolIndices};
use super::{scaling_coefficient, ScalingConfig, ScalingResult};

/// A part of a study: shard `index` of `count` (1-based) holds the points i with
/// `i % count == index - 1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// Which shard, 1 to `count`.
    pub index: usize,
    /// How many shards.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self::WHOLE
    }
}

impl Shard {
    /// The whole study (shard 1 of 1).
    pub const WHOLE: Shard = Shard { index: 1, count: 1 };

    /// A checked shard: `1 <= index <= count`.
    pub fn new(index: usize, count: usize) -> Result<Self> {
        if count == 0 || index == 0 || index > count {
            return Err(Error::InvalidSetting {
                name: "shard".into(),
                value: format!("{index}/{count}"),
                expected: "K/N with 1 <= K <= N".into(),
            });
        }
        Ok(Self { index, count })
    }

    /// Parses `K/N`.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || Error::InvalidSetting {
            name: "shard".into(),
            value: text.into(),
            expected: "K/N with whole numbers 1 <= K <= N, e.g. 2/4".into(),
        };
        let (k, n) = text.trim().split_once('/').ok_or_else(bad)?;
        let k: usize = k.trim().parse().map_err(|_| bad())?;
        let n: usize = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n).map_err(|_| bad())
    }

    /// Whether point `i` belongs to this shard.
    pub fn contains(&self, i: usize) -> bool {
        i % self.count == self.index - 1
    }

    /// Whether this is the whole study.
    pub fn is_whole(&self) -> bool {
        self.count == 1
    }

    /// The points of a design of `len` points that belong to this shard, in order.
    pub fn indices(&self, len: usize) -> impl Iterator<Item = usize> {
        (self.index - 1..len).step_by(self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// What the evaluation of one point gave: s* with what goes with it, or why it failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The scaling coefficient and its run.
    Done(ScalingResult),
    /// The simulation failed (diverged, no time constant, no convergence): the library's message.
    Failed(String),
}

impl Outcome {
    /// The result, if the point did not fail.
    pub fn result(&self) -> Option<&ScalingResult> {
        match self {
            Outcome::Done(r) => Some(r),
            Outcome::Failed(_) => None,
        }
    }

    /// s*, if the point did not fail.
    pub fn scaling_coefficient(&self) -> Option<f64> {
        self.result().map(|r| r.scaling_coefficient)
    }
}

/// One evaluated point of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// The point's index in the design.
    pub index: usize,
    /// Its outcome.
    pub outcome: Outcome,
    /// The predicted s* of the point's parameters ([`steerfeel_core::predict_scaling`]: the
    /// reduced models times the fitted correction), beside the searched one; `None` where the
    /// prediction has no answer (a system that does not move or does not settle, or a LuGre
    /// contact: the closed form is the tanh law's).
    pub predicted: Option<f64>,
}

/// How close the predicted s* came to the searched s* over a study's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictionAccuracy {
    /// The points with both a searched and a predicted s*.
    pub points: usize,
    /// RMS of `predicted / searched - 1` (a fraction, not %).
    pub rms: f64,
    /// The largest `|predicted / searched - 1|`.
    pub max: f64,
    /// The index of the point where it is largest.
    pub worst_index: usize,
}

/// The accuracy of the prediction over the points of `results` that have both s* values;
/// `None` when none has.
pub fn prediction_accuracy(results: &[PointResult]) -> Option<PredictionAccuracy> {
    let errors: Vec<(usize, f64)> = results
        .iter()
        .filter_map(|r| Some((r.index, r.predicted? / r.outcome.scaling_coefficient()? - 1.0)))
        .collect();
    let (worst_index, max) =
        errors
            .iter()
            .map(|&(i, e)| (i, e.abs()))
            .fold(None, |best: Option<(usize, f64)>, (i, e)| match best {
                Some((_, m)) if m >= e => best,
                _ => Some((i, e)),
            })?;
    let rms = (errors.iter().map(|(_, e)| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    Some(PredictionAccuracy {
        points: errors.len(),
        rms,
        max,
        worst_index,
    })
}

/// Told after each point of a study.
pub trait StudyProgress: Sync {
    /// `done` of `total` points of this run (this shard) are evaluated.
    fn point_done(&self, done: usize, total: usize);
}

impl StudyProgress for NoProgress {
    fn point_done(&self, _: usize, _: usize) {}
}

/// Whether an error of one point is the point's failure (recorded) rather than a setting that
/// fails every point (returned).
/// Whether the EPS's and the HWA's worm contacts both have the tanh law, for which the
/// prediction's reduced models are derived.
fn has_tanh_contacts(p: &Parameters) -> bool {
    [SystemKind::Eps, SystemKind::Hwa]
        .iter()
        .all(|&k| p.friction_law(k) == FrictionLaw::Tanh)
}

fn is_point_failure(e: &Error) -> bool {
    !matches!(e, Error::InvalidSetting { .. })
}

/// Evaluates s* at the points of `design` that belong to `shard`, in parallel; returns them in
/// design order. A point's failure (divergence, no time constant, an optimiser that does not
/// settle, a parameter the factors push out of its domain) is recorded in its
/// [`Outcome::Failed`]; an invalid `config` is an error (it fails before any simulation).
pub fn run_design(
    base: &Parameters,
    design: &Design,
    config: &ScalingConfig,
    shard: Shard,
    progress: &dyn StudyProgress,
) -> Result<Vec<PointResult>> {
    let indices: Vec<usize> = shard.indices(design.len()).collect();
    let total = indices.len();
    let done = AtomicUsize::new(0);
    let evaluated: Vec<Result<PointResult>> = indices
        .par_iter()
        .map(|&index| {
            let params = design.parameters(base, index);
            // The closed form is derived for the tanh law (Eq. 3.26): a LuGre point has none.
            let predicted = params.as_ref().ok().filter(|p| has_tanh_contacts(p)).and_then(|p| {
                predict_scaling(p.eps(), p.hwa(), p.excitation())
                    .ok()
                    .map(|x| x.scaling_coefficient)
            });
            let outcome = params.and_then(|p| scaling_coefficient(&p, config));
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress.point_done(n, total);
            match outcome {
                Ok(r) => Ok(PointResult {
                    index,
                    outcome: Outcome::Done(r),
                    predicted,
                }),
                Err(e) if is_point_failure(&e) => Ok(PointResult {
                    index,
                    outcome: Outcome::Failed(e.to_string()),
                    predicted,
                }),
                Err(e) => Err(e),
            }
        })
        .collect();
    evaluated.into_iter().collect()
}

/// Merges the results of shards of one study of `len` points: every shard 1/N to N/N once,
/// each with exactly its own points. Returns the whole study's results in design order.
pub fn merge_shards(len: usize, shards: Vec<(Shard, Vec<PointResult>)>) -> Result<Vec<PointResult>> {
    let bad = |value: String, expected: String| Error::InvalidSetting {
        name: "shards".into(),
        value,
        expected,
    };
    let given = || shards.iter().map(|(s, _)| s.to_string()).collect::<Vec<_>>().join(", ");
    let Some(count) = shards.first().map(|(s, _)| s.count) else {
        return Err(bad(String::new(), "at least one shard".into()));
    };
    if shards.iter().any(|(s, _)| s.count != count) {
        return Err(bad(given(), "shards of one split (the same N in every K/N)".into()));
    }
    let mut seen = vec![false; count];
    for (s, _) in &shards {
        if std::mem::replace(&mut seen[s.index - 1], true) {
            return Err(bad(given(), format!("each shard once ({s} is given twice)")));
        }
    }
    let missing: Vec<String> = (1..=count)
        .filter(|k| !seen[k - 1])
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(bad(
            given(),
            format!(
                "every shard 1/{count} to {count}/{count} (missing: {})",
                missing.join(", ")
            ),
        ));
    }
    let mut slots: Vec<Option<PointResult>> = vec![None; len];
    for (shard, results) in shards {
        let expected: Vec<usize> = shard.indices(len).collect();
        let got: Vec<usize> = results.iter().map(|r| r.index).collect();
        if got != expected {
            return Err(bad(
                format!("shard {shard} with {} points", got.len()),
                format!(
                    "the {} points i < {len} with i % {count} = {} in order (a shard of another study?)",
                    expected.len(),
                    shard.index - 1
                ),
            ));
        }
        for r in results {
            let i = r.index;
            slots[i] = Some(r);
        }
    }
    Ok(slots.into_iter().flatten().collect())
}

/// One factor's sweep: its values and s* at each (`None` where the point failed).
#[derive(Debug, Clone, PartialEq)]
pub struct FactorSweep {
    /// The factor's position in the design.
    pub position: usize,
    /// The swept values, in order.
    pub values: Vec<f64>,
    /// s* at each value.
    pub scaling: Vec<Option<f64>>,
    /// The points' indices.
    pub indices: Vec<usize>,
}

impl FactorSweep {
    /// s* at the factor's base value, if the sweep has it and it did not fail.
    pub fn at(&self, value: f64) -> Option<f64> {
        self.values
            .iter()
            .position(|&v| v == value)
            .and_then(|i| self.scaling[i])
    }

    /// The smallest and largest s* of the sweep (of the points that did not fail).
    pub fn extremes(&self) -> Option<(f64, f64)> {
        let ok = self.scaling.iter().flatten();
        let lo = ok.clone().copied().reduce(f64::min)?;
        let hi = ok.copied().reduce(f64::max)?;
        Some((lo, hi))
    }
}

/// The sweeps of a sweep design, one per factor, from the results of its points (results may
/// be those of a shard: points without a result are left out).
pub fn sweeps(design: &Design, results: &[PointResult]) -> Vec<FactorSweep> {
    let mut out: Vec<FactorSweep> = (0..design.factors.len())
        .map(|position| FactorSweep {
            position,
            values: Vec::new(),
            scaling: Vec::new(),
            indices: Vec::new(),
        })
        .collect();
    for r in results {
        if let Some(Block::Sweep(position)) = design.points.get(r.index).map(|p| p.block) {
            let s = &mut out[position];
            s.values.push(design.points[r.index].values[position]);
            s.scaling.push(r.outcome.scaling_coefficient());
            s.indices.push(r.index);
        }
    }
    out
}

/// The first-order and total Sobol' indices of s* from the results of a whole design in
/// Saltelli's layout ([`Design::saltelli_samples`]); base samples with a failed point are left
/// out ([`SobolIndices::dropped`]).
pub fn study_indices(design: &Design, results: &[PointResult], bootstrap: &Bootstrap) -> Result<SobolIndices> {
    if design.saltelli_samples().is_none() {
        return Err(Error::InvalidSetting {
            name: "design".into(),
            value: format!("{} points over {} factors", design.len(), design.factors.len()),
            expected: "Saltelli's layout (groups of A, AB_1..AB_k, B) for the Sobol' indices".into(),
        });
    }
    let whole = results.len() == design.len() && results.iter().enumerate().all(|(i, r)| r.index == i);
    if !whole {
        return Err(Error::InvalidSetting {
            name: "results".into(),
            value: format!("{} of {} points", results.len(), design.len()),
            expected: "the whole design in order (merge the shards first)".into(),
        });
    }
    let outputs: Vec<Option<f64>> = results.iter().map(|r| r.outcome.scaling_coefficient()).collect();
    sobol_indices(
        &SaltelliOutputs::from_design_order(design.factors.len(), &outputs)?,
        bootstrap,
    )
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use steerfeel_core::{Rk4, SolverConfig};

    use super::*;
    use crate::study::scaling::design::Range;
    use crate::study::scaling::ratios::{Factor, Ratio};

    const J_EM: Factor = Factor::Ratio(Ratio::MotorInertia);
    const K_TB: Factor = Factor::Ratio(Ratio::TorsionBarStiffness);

    #[test]
    fn shards_parse_and_partition_the_points() {
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        for bad in ["0/3", "4/3", "1/0", "3", "a/b", "1/2/3", "", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let len = 11;
        let mut all: Vec<usize> = (1..=3)
            .flat_map(|k| Shard::new(k, 3).unwrap().indices(len).collect::<Vec<_>>())
            .collect();
        assert!(Shard::new(2, 3).unwrap().indices(len).all(|i| i % 3 == 1));
        all.sort_unstable();
        assert_eq!(all, (0..len).collect::<Vec<_>>());
        assert_eq!(Shard::WHOLE.indices(len).count(), len);
    }

    fn fake(indices: impl Iterator<Item = usize>) -> Vec<PointResult> {
        indices
            .map(|index| PointResult {
                index,
                outcome: Outcome::Failed(format!("point {index}")),
                predicted: None,
            })
            .collect()
    }

    #[test]
    fn prediction_accuracy_is_the_rms_and_largest_relative_difference_over_points_with_both() {
        let point = |index: usize, s: Option<f64>, predicted: Option<f64>| PointResult {
            index,
            outcome: match s {
                Some(s) => Outcome::Done(ScalingResult {
                    scaling_coefficient: s,
                    amplitude: 4.5 * s,
                    mean_relative_error_pct: 1.0,
                    excitation_window_error_pct: 1.0,
                    tau_hwa: 1.0,
                    criterion_met: true,
                    hwa_runs: 2,
                }),
                None => Outcome::Failed("diverged".into()),
            },
            predicted,
        };
        // Relative differences +1 % and -3 %; the failed and the unpredicted points do not count.
        let results = [
            point(0, Some(1.0), Some(1.01)),
            point(1, Some(2.0), Some(1.94)),
            point(2, None, Some(1.0)),
            point(3, Some(1.0), None),
        ];
        let a = prediction_accuracy(&results).unwrap();
        assert_eq!((a.points, a.worst_index), (2, 1));
        assert!((a.max - 0.03).abs() < 1e-12, "{a:?}");
        assert!(
            (a.rms - (0.5f64 * (0.01 * 0.01 + 0.03 * 0.03)).sqrt()).abs() < 1e-12,
            "{a:?}"
        );
        assert_eq!(prediction_accuracy(&results[2..3]), None);
    }

    #[test]
    fn merging_every_shard_gives_the_whole_and_a_misfit_is_refused() {
        let len = 10;
        let shards = |count: usize| -> Vec<(Shard, Vec<PointResult>)> {
            (1..=count)
                .rev()
                .map(|k| {
                    let s = Shard::new(k, count).unwrap();
                    (s, fake(s.indices(len)))
                })
                .collect()
        };
        assert_eq!(merge_shards(len, shards(3)).unwrap(), fake(0..len));
        let mut missing = shards(3);
        missing.remove(1);
        let e = merge_shards(len, missing).unwrap_err().to_string();
        assert!(e.contains("missing: 2/3"), "{e}");
        let mut mixed = shards(3);
        mixed.push(shards(2).remove(0));
        assert!(merge_shards(len, mixed).is_err());
        let mut twice = shards(2);
        twice.push(twice[0].clone());
        assert!(merge_shards(len, twice).unwrap_err().to_string().contains("twice"));
        assert!(merge_shards(len + 1, shards(2)).is_err(), "a shard of another length");
    }

    /// A coarse, fast setting of the search for the tests.
    fn coarse() -> ScalingConfig {
        ScalingConfig {
            solver: SolverConfig::Rk4(Rk4 { dt: 1e-4 }),
            ..ScalingConfig::default()
        }
    }

    #[test]
    fn shards_run_apart_and_merged_equal_the_whole_run_bit_for_bit() {
        let base = Parameters::embedded();
        let design = Design::sweep(&base, &[(J_EM, Range::DEFAULT), (K_TB, Range::DEFAULT)], 2).unwrap();
        assert_eq!(design.len(), 6);
        let calls = Mutex::new(Vec::new());
        struct Log<'a>(&'a Mutex<Vec<(usize, usize)>>);
        impl StudyProgress for Log<'_> {
            fn point_done(&self, done: usize, total: usize) {
                self.0.lock().unwrap().push((done, total));
            }
        }
        let whole = run_design(&base, &design, &coarse(), Shard::WHOLE, &Log(&calls)).unwrap();
        let mut calls = calls.into_inner().unwrap();
        calls.sort_unstable();
        assert_eq!(calls, (1..=6).map(|d| (d, 6)).collect::<Vec<_>>());
        assert!(whole.iter().all(|r| r.outcome.result().is_some()), "{whole:?}");
        // The two base points (ratio 1) are the same run.
        assert_eq!(whole[1].outcome, whole[4].outcome);
        let s = |i: usize| whole[i].outcome.scaling_coefficient().unwrap();
        assert!(s(0) != s(2) && s(3) != s(5), "the ratios move s*");
        let parts: Vec<(Shard, Vec<PointResult>)> = (1..=4)
            .map(|k| {
                let shard = Shard::new(k, 4).unwrap();
                (
                    shard,
                    run_design(&base, &design, &coarse(), shard, &NoProgress).unwrap(),
                )
            })
            .collect();
        assert_eq!(parts[3].1.len(), 1, "shard 4/4 holds point 3 only");
        assert_eq!(merge_shards(design.len(), parts).unwrap(), whole);
        // One thread or many: the same numbers.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let serial = pool.install(|| run_design(&base, &design, &coarse(), Shard::WHOLE, &NoProgress).unwrap());
        assert_eq!(serial, whole);
        let sw = sweeps(&design, &whole);
        assert_eq!(sw[1].values, vec![0.25, 1.0, 4.0]);
        assert_eq!(sw[1].at(1.0), Some(s(4)));
    }

    #[test]
    fn a_failing_point_is_recorded_with_its_reason_and_the_study_goes_on() {
        // A motor shaft 400 times stiffer puts the HWA's fastest mode far past RK4's stability
        // at dt = 1e-4 s: that point diverges, the base point does not.
        let base = Parameters::embedded();
        let shaft = Factor::Ratio(Ratio::MotorShaftStiffness);
        let design = Design::given(&base, &[shaft], vec![vec![400.0], vec![1.0]]).unwrap();
        let r = run_design(&base, &design, &coarse(), Shard::WHOLE, &NoProgress).unwrap();
        assert_eq!(r.len(), 2);
        match &r[0].outcome {
            Outcome::Failed(reason) => assert!(reason.contains("diverged"), "{reason}"),
            other => panic!("expected a failure, got {other:?}"),
        }
        assert!(r[1].outcome.result().is_some());
        // An invalid setting fails the study, not a point.
        let bad = ScalingConfig {
            tolerance: -1.0,
            ..coarse()
        };
        assert!(run_design(&base, &design, &bad, Shard::WHOLE, &NoProgress).is_err());
    }

    #[test]
    fn indices_need_the_whole_design_in_saltellis_layout() {
        let base = Parameters::embedded();
        let design = Design::saltelli(&base, &[(J_EM, Range::DEFAULT)], 4, 0).unwrap();
        let results: Vec<PointResult> = (0..design.len())
            .map(|index| PointResult {
                index,
                outcome: Outcome::Failed("x".into()),
                predicted: None,
            })
            .collect();
        let e = study_indices(&design, &results[..5], &Bootstrap::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("whole design"), "{e}");
        let e = study_indices(&design, &results, &Bootstrap::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("4 left out"), "{e}");
        let sweep = Design::sweep(&base, &[(J_EM, Range::DEFAULT)], 3).unwrap();
        assert!(study_indices(&sweep, &results[..3], &Bootstrap::default()).is_err());
    }
}
