//! The refinement of the best amplitude: the grid's bracket, a surrogate that interpolates the
//! simulated angles in the amplitude (Lagrange), Brent (argmin) on it, and the window's fixed
//! point predicted from the grid alone.

use argmin::core::{CostFunction, Executor};
use argmin::solver::brent::BrentOpt;

use super::cache::{Cache, Run};
use super::{grid_errors, ExperimentConfig, Progress};
use crate::error::{Error, Result};
use crate::study::metric::{mean_relative_error, samples_up_to, time_constant};

/// The surrogate of the refinement: the HWA steering wheel angle at every sample interpolated
/// in the amplitude (Lagrange, through a few simulated nodes), and its mean relative error.
struct Surrogate<'a> {
    nodes: Vec<(f64, &'a [f64])>,
    reference: &'a [f64],
    window: usize,
}

impl Surrogate<'_> {
    /// Eq. 4.4 of the interpolated angle at `amplitude` [%] (infinite where no sample counts).
    fn error(&self, amplitude: f64) -> f64 {
        let angle = interpolate_angle(&self.nodes, amplitude, self.window);
        mean_relative_error(self.reference, &angle, 0..self.window).unwrap_or(f64::INFINITY)
    }
}

impl CostFunction for Surrogate<'_> {
    type Param = f64;
    type Output = f64;

    fn cost(&self, amplitude: &f64) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.error(*amplitude))
    }
}

/// Most refinement rounds (one HWA simulation each) before the refinement gives up converging.
const MAX_REFINEMENT_ROUNDS: usize = 30;

/// The grid's best member and its neighbours, which bracket the minimum: `(lo, hi, best)`, with
/// `best = (amplitude, error)`. `None` when there is nothing to refine (a single amplitude, or
/// neighbours within `tolerance`).
fn bracket(amplitudes: &[f64], errors: &[f64], tolerance: f64) -> (Option<(f64, f64)>, (f64, f64)) {
    // Sort the grid by amplitude so neighbours bracket the minimum.
    let mut order: Vec<usize> = (0..errors.len()).collect();
    order.sort_by(|&a, &b| amplitudes[a].total_cmp(&amplitudes[b]));
    let pos = (0..order.len())
        .min_by(|&a, &b| errors[order[a]].total_cmp(&errors[order[b]]))
        .expect("non-empty grid");
    let grid_best = (amplitudes[order[pos]], errors[order[pos]]);
    let lo = amplitudes[order[pos.saturating_sub(1)]];
    let hi = amplitudes[order[(pos + 1).min(order.len() - 1)]];
    let range = (order.len() >= 2 && hi - lo > tolerance).then_some((lo, hi));
    (range, grid_best)
}

/// Least node spacing of the surrogate in the bracket `[lo, hi]`.
fn node_spacing(lo: f64, hi: f64, tolerance: f64) -> f64 {
    ((hi - lo) / 64.0).max(2.0 * tolerance)
}

/// Where the surrogate through the runs around `estimate` in `[lo, hi]` has its minimum of
/// Eq. 4.4 over samples `0..window`, to a twentieth of `tolerance` (Brent, argmin).
fn surrogate_minimiser(
    runs: &[Run],
    (lo, hi): (f64, f64),
    estimate: f64,
    tolerance: f64,
    reference: &[f64],
    window: usize,
) -> Result<f64> {
    let nodes = surrogate_nodes(runs, lo, hi, estimate, node_spacing(lo, hi, tolerance));
    let (a, b) = nodes
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), n| (a.min(n.0), b.max(n.0)));
    if b - a <= tolerance {
        return Ok(estimate);
    }
    let surrogate = Surrogate {
        nodes,
        reference,
        window,
    };
    // Brent's accuracy is 3 (eps |x| + t): eps = sqrt(machine epsilon).
    let brent = BrentOpt::new(a, b).set_tolerance(f64::EPSILON.sqrt(), tolerance / 60.0);
    let run = Executor::new(surrogate, brent)
        .configure(|s| s.max_iters(500))
        .run()
        .map_err(|e| Error::Optimizer(e.to_string()))?;
    run.state()
        .best_param
        .ok_or_else(|| Error::Optimizer("no best amplitude".into()))
}

/// The fixed point of (window, best amplitude, tau_HWA) found on the surrogate of the grid alone,
/// from `tau`: the window the refinement should start from, so that its first simulation is
/// already near the answer. No simulation is run; where the surrogate cannot say (no bracket, a
/// trajectory without a time constant, no convergence), `tau` is returned unchanged.
pub(super) fn surrogate_time_constant(config: &ExperimentConfig, runs: &[Run], reference: &[f64], tau: f64) -> f64 {
    let interval = config.sample_interval;
    let t_last = (reference.len() - 1) as f64 * interval;
    let mut current = tau;
    for _ in 0..50 {
        if 5.0 * current > t_last {
            return tau;
        }
        let window = samples_up_to(5.0 * current, interval);
        let errors = grid_errors(&runs[..config.amplitudes.len()], reference, window);
        let (Some(range), grid_best) = bracket(&config.amplitudes, &errors, config.refine_tolerance) else {
            return tau;
        };
        let Ok(a) = surrogate_minimiser(runs, range, grid_best.0, config.refine_tolerance, reference, window) else {
            return tau;
        };
        let nodes = surrogate_nodes(
            runs,
            range.0,
            range.1,
            a,
            node_spacing(range.0, range.1, config.refine_tolerance),
        );
        let angle = interpolate_angle(&nodes, a, reference.len());
        let Ok(next) = time_constant(&angle, interval, config.tau_fraction) else {
            return tau;
        };
        if (next - current).abs() <= 1e-9 * current {
            return next;
        }
        current = next;
    }
    tau
}

/// Refinement of the grid minimum inside its neighbours; returns (amplitude, error), the
/// amplitude one that was simulated and the error that of its simulation.
///
/// Each round interpolates the simulated angles in the amplitude (the surrogate: Lagrange
/// through at most four simulated nodes around the current estimate, at least
/// `(hi - lo) / 64` apart so that the solver's round-off is not differentiated), minimises the
/// surrogate's Eq. 4.4 with Brent (argmin) to a twentieth of the tolerance, and simulates the
/// minimiser, which becomes a node. It ends when a simulated node lies within half the tolerance
/// of the surrogate's minimiser. The surrogate is smooth in the amplitude where the adaptive
/// solver's error is not, so the answer does not jitter with the step sequence; and every
/// simulation lands near the answer, so one or two rounds usually do.
pub(super) fn refine(
    config: &ExperimentConfig,
    cache: &mut Cache<'_>,
    ref_angle: &[f64],
    window: usize,
    errors: &[f64],
    progress: &dyn Progress,
) -> Result<(f64, f64)> {
    let tol = config.refine_tolerance;
    let real_error = |angle: &[f64]| mean_relative_error(ref_angle, angle, 0..window).unwrap_or(f64::INFINITY);
    let (range, grid_best) = bracket(&config.amplitudes, errors, tol);
    let (range, grid_best) = beyond_the_grid(config, cache, range, grid_best, &real_error)?;
    let Some((lo, hi)) = range else {
        return Ok(grid_best);
    };
    let mut estimate = grid_best.0;
    for _ in 0..MAX_REFINEMENT_ROUNDS {
        let minimiser = surrogate_minimiser(&cache.runs, (lo, hi), estimate, tol, ref_angle, window)?;
        let nearest = cache
            .runs
            .iter()
            .filter(|r| (lo..=hi).contains(&r.amplitude))
            .min_by(|x, y| {
                (x.amplitude - minimiser)
                    .abs()
                    .total_cmp(&(y.amplitude - minimiser).abs())
            })
            .expect("the bracket's ends are simulated");
        if (nearest.amplitude - minimiser).abs() <= tol / 2.0 {
            let found = (nearest.amplitude, real_error(&nearest.angle));
            // Never return worse than the grid.
            return Ok(if found.1 <= grid_best.1 { found } else { grid_best });
        }
        let run = cache.get(minimiser)?;
        progress.refinement_evaluated(minimiser, real_error(&run.angle));
        estimate = minimiser;
    }
    Err(Error::Optimizer(format!(
        "the amplitude refinement did not settle in {MAX_REFINEMENT_ROUNDS} rounds in [{lo}, {hi}] N m (last estimate {estimate} N m)"
    )))
}

/// A bracket `(lo, hi)` of the minimum, if there is one to refine, and the best `(amplitude,
/// error)` simulated so far.
type BracketAndBest = (Option<(f64, f64)>, (f64, f64));

/// The search is not bounded by the grid: while the best member is the largest amplitude of the
/// grid (or the smallest, above 0), amplitudes beyond it are simulated, each a quarter further,
/// until the error rises again; that run closes the bracket. Returns the bracket and the best
/// simulated point.
fn beyond_the_grid(
    config: &ExperimentConfig,
    cache: &mut Cache<'_>,
    range: Option<(f64, f64)>,
    best: (f64, f64),
    real_error: &dyn Fn(&[f64]) -> f64,
) -> Result<BracketAndBest> {
    let top = config.amplitudes.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let bottom = config.amplitudes.iter().copied().fold(f64::INFINITY, f64::min);
    let factor = if best.0 == top && top > 0.0 {
        1.25
    } else if best.0 == bottom && bottom > 0.0 && config.amplitudes.len() >= 2 {
        0.8
    } else {
        return Ok((range, best));
    };
    let (mut previous, mut best) = (
        range.map_or(best.0, |(lo, hi)| if factor > 1.0 { lo } else { hi }),
        best,
    );
    for _ in 0..MAX_REFINEMENT_ROUNDS {
        let next = best.0 * factor;
        let error = real_error(&cache.get(next)?.angle);
        if error >= best.1 {
            let (a, b) = (previous.min(next), previous.max(next));
            return Ok((Some((a, b)), best));
        }
        previous = best.0;
        best = (next, error);
    }
    Err(Error::Optimizer(format!(
        "the error still falls at {} N m, {MAX_REFINEMENT_ROUNDS} steps beyond the grid's range [{bottom}, {top}] N m",
        best.0
    )))
}

/// The surrogate's angle at `amplitude` at every one of the first `len` samples.
pub(crate) fn interpolate_angle(nodes: &[(f64, &[f64])], amplitude: f64, len: usize) -> Vec<f64> {
    let weights = lagrange_weights(nodes, amplitude);
    (0..len)
        .map(|k| nodes.iter().zip(&weights).map(|(&(_, a), w)| w * a[k]).sum())
        .collect()
}

/// The Lagrange basis of `nodes` at `amplitude`.
pub(crate) fn lagrange_weights(nodes: &[(f64, &[f64])], amplitude: f64) -> Vec<f64> {
    (0..nodes.len())
        .map(|i| {
            let ai = nodes[i].0;
            nodes
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, &(aj, _))| (amplitude - aj) / (ai - aj))
                .product()
        })
        .collect()
}

/// The surrogate's nodes: the simulated run nearest `estimate` in `[lo, hi]`, then the nearest
/// ones on alternate sides, each at least `spacing` from those taken, four at most.
fn surrogate_nodes(runs: &[Run], lo: f64, hi: f64, estimate: f64, spacing: f64) -> Vec<(f64, &[f64])> {
    let mut inside: Vec<&Run> = runs.iter().filter(|r| (lo..=hi).contains(&r.amplitude)).collect();
    inside.sort_by(|x, y| {
        (x.amplitude - estimate)
            .abs()
            .total_cmp(&(y.amplitude - estimate).abs())
    });
    let mut taken: Vec<&Run> = Vec::with_capacity(4);
    let far_enough = |taken: &[&Run], r: &Run| taken.iter().all(|t| (t.amplitude - r.amplitude).abs() >= spacing);
    if let Some(first) = inside.first() {
        taken.push(first);
    }
    let centre = taken.first().map_or(estimate, |r| r.amplitude);
    let (mut left, mut right): (Vec<&Run>, Vec<&Run>) = inside.iter().skip(1).partition(|r| r.amplitude < centre);
    left.reverse();
    right.reverse();
    // Alternate sides, nearest first; a side that runs out leaves the places to the other.
    let mut side_left = true;
    while taken.len() < 4 && !(left.is_empty() && right.is_empty()) {
        let side = if (side_left && !left.is_empty()) || right.is_empty() {
            &mut left
        } else {
            &mut right
        };
        if let Some(r) = side.pop() {
            if far_enough(&taken, r) {
                taken.push(r);
                side_left = !side_left;
            }
        }
    }
    taken.iter().map(|r| (r.amplitude, r.angle.as_slice())).collect()
}

#[cfg(test)]
mod tests {
    use steerfeel_core::Hwa;

    use super::*;
    use crate::run::Trajectory;

    /// An HWA run of `amplitude` whose steering wheel angle is `angle` (the other states zero).
    fn run(amplitude: f64, angle: &[f64]) -> Run {
        let (n, w) = (angle.len(), Hwa::N);
        let mut rows = vec![0.0; n * w];
        for (k, a) in angle.iter().enumerate() {
            rows[k * w + Hwa::STEERING_WHEEL_ANGLE] = *a;
        }
        let times = (0..n).map(|k| k as f64 * 1e-3).collect();
        Run::new(
            amplitude,
            Trajectory::new(Hwa::STATE_NAMES.to_vec(), times, rows).expect("consistent"),
        )
    }

    /// A reference-like angle: zero at t = 0 (left out of Eq. 4.4), then rising.
    fn base() -> Vec<f64> {
        (0..50).map(|k| (k as f64 * 0.1).sin() + 0.02 * k as f64).collect()
    }

    #[test]
    fn bracket_is_the_best_member_and_its_neighbours_in_amplitude_order() {
        // The grid is not sorted: the bracket must come from the amplitude order.
        let amplitudes = [0.0, 3.0, 1.0, 2.0];
        let errors = [90.0, 12.0, 40.0, 5.0];
        let (range, best) = bracket(&amplitudes, &errors, 1e-4);
        assert_eq!(best, (2.0, 5.0));
        assert_eq!(range, Some((1.0, 3.0)));
    }

    #[test]
    fn bracket_at_the_grid_edge_takes_the_one_neighbour_and_nothing_when_too_close() {
        let (range, best) = bracket(&[0.0, 1.0, 2.0], &[1.0, 5.0, 9.0], 1e-4);
        assert_eq!((range, best), (Some((0.0, 1.0)), (0.0, 1.0)));
        // Neighbours closer than the tolerance: nothing left to refine.
        let (range, _) = bracket(&[1.0, 1.00001, 1.00002], &[3.0, 1.0, 2.0], 1e-4);
        assert_eq!(range, None);
        // A single amplitude.
        assert_eq!(bracket(&[2.0], &[7.0], 1e-4), (None, (2.0, 7.0)));
    }

    #[test]
    fn lagrange_weights_sum_to_one_and_reproduce_a_cubic_exactly() {
        // Four nodes interpolate any cubic exactly; tolerance: round-off of O(10) terms.
        let cubic = |a: f64| a * a * a - 2.0 * a + 0.5;
        let values: Vec<Vec<f64>> = [1.0, 2.0, 3.5, 4.0].iter().map(|&a| vec![cubic(a)]).collect();
        let nodes: Vec<(f64, &[f64])> = [1.0, 2.0, 3.5, 4.0]
            .iter()
            .zip(&values)
            .map(|(&a, v)| (a, v.as_slice()))
            .collect();
        for x in [0.5, 1.0, 2.7, 3.9, 5.0] {
            let w = lagrange_weights(&nodes, x);
            assert!(
                (w.iter().sum::<f64>() - 1.0).abs() < 1e-12,
                "weights at {x} sum to {}",
                w.iter().sum::<f64>()
            );
            let got = interpolate_angle(&nodes, x, 1)[0];
            assert!(
                (got - cubic(x)).abs() < 1e-10 * cubic(x).abs().max(1.0),
                "at {x}: {got} vs {}",
                cubic(x)
            );
        }
    }

    #[test]
    fn surrogate_nodes_start_nearest_alternate_sides_keep_their_spacing_and_stop_at_four() {
        let b = base();
        let runs: Vec<Run> = [1.0, 1.9, 2.0, 2.05, 2.2, 2.6, 3.0, 5.0]
            .iter()
            .map(|&a| run(a, &b))
            .collect();
        let nodes = surrogate_nodes(&runs, 1.0, 3.0, 2.04, 0.1);
        let amps: Vec<f64> = nodes.iter().map(|n| n.0).collect();
        // 2.05 is nearest; then 2.0 would be 0.05 away (< spacing), so the left side gives 1.9;
        // then the right side 2.2, the left side 1.0; 5.0 is outside the bracket.
        assert_eq!(amps, vec![2.05, 1.9, 2.2, 1.0]);
        for (i, a) in amps.iter().enumerate() {
            for c in &amps[i + 1..] {
                assert!((a - c).abs() >= 0.1, "nodes {a} and {c} closer than the spacing");
            }
        }
    }

    #[test]
    fn surrogate_error_is_eq_4_4_of_the_interpolated_angle() {
        // Angles linear in the amplitude: the surrogate is exact, so its error at the reference's
        // own amplitude is zero and at 80 % of it is 20 % (Eq. 4.4 of a uniformly scaled angle).
        let b = base();
        let scaled = |a: f64| b.iter().map(|v| a * v).collect::<Vec<f64>>();
        let runs: Vec<Run> = [1.0, 2.0, 3.0].iter().map(|&a| run(a, &scaled(a))).collect();
        let reference = scaled(2.5);
        let surrogate = Surrogate {
            nodes: surrogate_nodes(&runs, 1.0, 3.0, 2.5, 0.01),
            reference: &reference,
            window: reference.len(),
        };
        assert!(surrogate.error(2.5) < 1e-12, "{}", surrogate.error(2.5));
        assert!((surrogate.error(2.0) - 20.0).abs() < 1e-10, "{}", surrogate.error(2.0));
    }

    #[test]
    fn surrogate_minimiser_finds_the_amplitude_that_reproduces_the_reference() {
        // A mildly nonlinear response (as friction makes it): angle = (a + 0.05 a^2) base. The
        // reference is the response at 2.7; Brent must land within the refinement tolerance.
        let b = base();
        let response = |a: f64| b.iter().map(|v| (a + 0.05 * a * a) * v).collect::<Vec<f64>>();
        let runs: Vec<Run> = [1.0, 2.0, 2.5, 3.0, 4.0]
            .iter()
            .map(|&a| run(a, &response(a)))
            .collect();
        let reference = response(2.7);
        let tol = 1e-4;
        let found = surrogate_minimiser(&runs, (2.0, 3.0), 2.5, tol, &reference, reference.len()).expect("brent");
        assert!((found - 2.7).abs() < tol, "minimiser {found}, want 2.7 within {tol}");
    }
}
