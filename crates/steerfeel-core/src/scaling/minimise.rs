//! The minimum of Eq. 4.4 in the HWA amplitude between two model responses, as the weighted
//! median of the samples' own minimisers (section 2 of [`super::predict_scaling`]), iterated with tau_HWA to one
//! fixed point: on the rigid bodies' closed-form responses, and on the reduced models' runs.

use super::reduced::{ReducedModel, ReducedRun};
use super::rigid::PulseResponse;
use super::{PredictionError, PREDICTION_TAU_FRACTION};
use crate::math;

/// Number of samples of Eq. 4.4 over [0, 5 tau_HWA] (the experiment takes one every 1 ms; the
/// weighted median of a smooth curve needs far fewer).
pub(crate) const NODES: usize = 500;

/// Most rounds of an amplitude iteration.
const MAX_ITERATIONS: usize = 60;

/// Longest step of the reduced models' integration [s]: the torsion-bar mode (~60 rad/s) gets
/// a hundred steps per period, and so does the flank force the friction drag follows.
const MAX_STEP: f64 = 1e-3;

/// The reduced runs are sampled 2 % beyond 5 tau_HWA, so the time constant's fixed point finds
/// the angle at 5 tau among the samples.
const WINDOW_MARGIN: f64 = 1.02;

/// Relative change of the amplitude and tau_HWA at which an iteration has settled.
const TOLERANCE: f64 = 1e-9;

/// Whether an iteration `(amplitude, tau)` has settled, from its previous, current and next
/// iterates: the next within [`TOLERANCE`] of the current (the answer: the next), or a two-cycle
/// within 1e-6 (the next back at the previous; the answer: the cycle's middle).
fn settled(previous: (f64, f64), current: (f64, f64), next: (f64, f64)) -> Option<(f64, f64)> {
    let close = |x: (f64, f64), y: (f64, f64), tol: f64| {
        (x.0 - y.0).abs() <= tol * y.0.abs() && (x.1 - y.1).abs() <= tol * y.1.abs()
    };
    if close(next, current, TOLERANCE) {
        Some(next)
    } else if close(next, previous, TOLERANCE) && close(next, current, 1e-6) {
        Some((0.5 * (next.0 + current.0), 0.5 * (next.1 + current.1)))
    } else {
        None
    }
}

/// The weighted median of `(value, weight)` pairs, continuous in the data: each pair holds the
/// stretch `[W_(i-1), W_i]` of the cumulative weight of the sorted values, and the value is
/// interpolated linearly between the stretches' midpoints at half the total weight.
pub(crate) fn continuous_weighted_median(points: &mut [(f64, f64)]) -> Option<f64> {
    if points.is_empty() {
        return None;
    }
    points.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
    let half = 0.5 * points.iter().map(|p| p.1).sum::<f64>();
    let mut below = 0.0;
    let mut prev: Option<(f64, f64)> = None; // (midpoint, value)
    for &(value, weight) in points.iter() {
        let mid = below + 0.5 * weight;
        if mid >= half {
            return Some(match prev {
                Some((m0, v0)) if mid > m0 => v0 + (value - v0) * (half - m0) / (mid - m0),
                _ => value,
            });
        }
        prev = Some((mid, value));
        below += weight;
    }
    prev.map(|p| p.1)
}

/// The samples' pairs `(c_k, w_k)` of Eq. 4.4 linearised in the amplitude about `a` (section 2):
/// `c_k = a - (theta'_k - theta_k) / d_k`, `w_k = |d_k / theta_k|`, from the reference `theta`,
/// the HWA angle `theta'` at `a` and its slope `d` in the amplitude; samples where the reference
/// is 0 (left out of Eq. 4.4) or the angle does not move with the amplitude do not count.
fn linearised_terms(a: f64, samples: impl Iterator<Item = (f64, f64, f64)>, points: &mut [(f64, f64); NODES]) -> usize {
    let mut n = 0;
    for (r, theta, d) in samples {
        if r != 0.0 && d != 0.0 && n < NODES {
            points[n] = (a - (theta - r) / d, (d / r).abs());
            n += 1;
        }
    }
    n
}

/// The amplitude at which the rigid HWA settles at `target` (the settled angle grows with the
/// amplitude, nearly in proportion): secant steps from the proportional guess.
pub(crate) fn settled_match(hwa_at: &impl Fn(f64) -> PulseResponse, target: f64, start: f64) -> Option<f64> {
    let g = |a: f64| hwa_at(a).settled_angle() - target;
    let (mut a0, mut g0) = (start, g(start));
    let mut a1 = if g0 + target != 0.0 {
        start * target / (g0 + target)
    } else {
        2.0 * start
    };
    for _ in 0..MAX_ITERATIONS {
        let g1 = g(a1);
        if g1 == 0.0 || (a1 - a0).abs() <= 1e-14 * a1.abs() {
            return Some(a1);
        }
        let next = if g1 != g0 {
            a1 - g1 * (a1 - a0) / (g1 - g0)
        } else {
            2.0 * a1
        };
        (a0, g0, a1) = (a1, g1, next);
        if !a1.is_finite() {
            return None;
        }
    }
    (g(a1).abs() <= 1e-9 * target.abs()).then_some(a1)
}

/// tau_HWA of a closed-form response: the first time it reaches [`PREDICTION_TAU_FRACTION`] of
/// its value at 5 tau, as the fixed point of that map, from `start`.
fn rigid_time_constant(response: &PulseResponse, start: f64) -> Option<f64> {
    let mut tau = start;
    for _ in 0..200 {
        let end = 5.0 * tau;
        let target = PREDICTION_TAU_FRACTION * response.angle(end);
        if target == 0.0 || !target.is_finite() {
            return None;
        }
        let next = response.first_time_at(target, end);
        if (next - tau).abs() <= 1e-13 * tau {
            return Some(next);
        }
        tau = next;
    }
    None
}

/// One round of an amplitude iteration, as the model's side computes it at `(a, tau)`.
enum Round {
    /// The round's linearised terms are the first `count` points; `tau` is tau_HWA of the round
    /// (the one it is judged settled with) and `next_tau` the one the next round starts from.
    Terms { count: usize, tau: f64, next_tau: f64 },
    /// The samples fell short of the time constant: the round again, from this tau_HWA.
    Retry { tau: f64 },
}

/// The HWA held by the reduced models' friction at the pulse amplitude `a` [N m], its
/// breakaway torque at the motor `breakaway` [N m].
fn held_hwa(a: f64, breakaway: f64) -> PredictionError {
    PredictionError::NoMotion {
        system: "HWA",
        amplitude: a,
        breakaway,
    }
}

/// The fixed point of the amplitude and tau_HWA from `start` and `tau_start`, whichever models
/// give the responses: `round(a, tau, points)` writes the linearised terms of Eq. 4.4 at `a`
/// into `points` ([`linearised_terms`]); their weighted median is the next amplitude, until
/// [`settled`].
fn amplitude_fixed_point(
    start: f64,
    tau_start: f64,
    breakaway: f64,
    mut round: impl FnMut(f64, f64, &mut [(f64, f64); NODES]) -> Result<Round, PredictionError>,
) -> Result<(f64, f64), PredictionError> {
    let (mut a, mut tau) = (start, tau_start);
    let mut points = [(0.0, 0.0); NODES];
    let mut previous = (f64::NAN, f64::NAN);
    for _ in 0..MAX_ITERATIONS {
        let (count, current, next_tau) = match round(a, tau, &mut points)? {
            Round::Terms { count, tau, next_tau } => (count, tau, next_tau),
            Round::Retry { tau: longer } => {
                tau = longer;
                continue;
            }
        };
        let next = continuous_weighted_median(&mut points[..count]).ok_or(held_hwa(a, breakaway))?;
        if let Some(done) = settled(previous, (a, current), (next, next_tau)) {
            return Ok(done);
        }
        previous = (a, current);
        (a, tau) = (next, next_tau);
    }
    Err(PredictionError::NotConverged { rounds: MAX_ITERATIONS })
}

/// The HWA amplitude minimising Eq. 4.4 between the rigid HWA (`hwa_at`) and the rigid EPS
/// (`reference`) over [0, 5 tau_HWA], with tau_HWA that of the minimiser, and that tau_HWA.
pub(crate) fn rigid_minimiser(
    reference: &PulseResponse,
    hwa_at: &impl Fn(f64) -> PulseResponse,
    start: f64,
    tau_start: f64,
    breakaway: f64,
) -> Result<(f64, f64), PredictionError> {
    amplitude_fixed_point(start, tau_start, breakaway, |a, tau_guess, points| {
        let h = hwa_at(a);
        let tau = rigid_time_constant(&h, tau_guess).ok_or(held_hwa(a, breakaway))?;
        let delta = 1e-6 * a.abs().max(1e-9);
        let (hi, lo) = (hwa_at(a + delta), hwa_at(a - delta));
        let samples = (1..=NODES).map(|k| {
            let t = 5.0 * tau * k as f64 / NODES as f64;
            (
                reference.angle(t),
                h.angle(t),
                (hi.angle(t) - lo.angle(t)) / (2.0 * delta),
            )
        });
        let count = linearised_terms(a, samples, points);
        Ok(Round::Terms {
            count,
            tau,
            next_tau: tau,
        })
    })
}

/// The steering wheel angles of one pass at the nodes `t_k = k W / NODES`, k = 1..=NODES: the
/// EPS under T_max and the HWA under `a` and `a + delta`.
struct Pass {
    eps: [f64; NODES],
    hwa: [f64; NODES],
    up: [f64; NODES],
}

/// Most steps of a reduced run over the pulse in one pass, and most after it: the work of a pass
/// is bounded whatever the pulse and the window. A set whose HWA settles over minutes (a motor
/// inertia of 5 kg m^2 gives tau_HWA = 637 s, a window of 3 248 s) once took 3.2 million 1 ms
/// steps per run and pass, 17 s in all; the sets of the fit's range (windows up to tens of
/// seconds) never reach the bound, so their prediction is unchanged, bit for bit.
const MAX_PASS_STEPS: f64 = 200_000.0;

/// The reduced models' step over the pulse: at most [`MAX_STEP`] (unless the pulse would need
/// more than [`MAX_PASS_STEPS`] of them), with the pulse's end on a step boundary.
fn step_of(duration: f64) -> f64 {
    duration / math::ceil(duration / MAX_STEP).clamp(1.0, MAX_PASS_STEPS)
}

/// The step after the pulse, in a pass over `[0, window]`: the pulse's `h`, or longer where the
/// rest of the window would need more than [`MAX_PASS_STEPS`] of them (a slow set's long window:
/// the linear part is exact for any step, the drag is implicit, and the nodes lie window / 500
/// apart).
fn step_after(h: f64, duration: f64, window: f64) -> f64 {
    h.max((window - duration) / MAX_PASS_STEPS)
}

/// The reduced runs' time grid: `h` over the first `pulse_steps` steps, `after` beyond (one
/// uniform grid `j h` where they are equal).
struct Grid {
    h: f64,
    pulse_steps: usize,
    after: f64,
}

impl Grid {
    /// The time after `j` steps.
    fn time(&self, j: usize) -> f64 {
        if self.after == self.h || j <= self.pulse_steps {
            j as f64 * self.h
        } else {
            self.pulse_steps as f64 * self.h + (j - self.pulse_steps) as f64 * self.after
        }
    }

    /// The length of step `j` (from `time(j)` to `time(j + 1)`).
    fn step(&self, j: usize) -> f64 {
        if j < self.pulse_steps {
            self.h
        } else {
            self.after
        }
    }
}

/// One pass of the three reduced runs over `[0, window]`, in lockstep on the fixed step of
/// [`step_of`], each node read by cubic Hermite interpolation between the steps around it (so the
/// runs do not depend on the window, only where they are read does).
fn pass(models: &(ReducedModel, ReducedModel), t_max: f64, duration: f64, a: f64, delta: f64, window: f64) -> Pass {
    let (me, mh) = models;
    let h = step_of(duration);
    let pulse_steps = math::floor(duration / h + 0.5) as usize;
    let grid = Grid {
        h,
        pulse_steps,
        after: step_after(h, duration, window),
    };
    let (de, dh) = (me.discretise(h), mh.discretise(h));
    let (de_after, dh_after) = if grid.after == h {
        (de, dh)
    } else {
        (me.discretise(grid.after), mh.discretise(grid.after))
    };
    let mut runs = [ReducedRun::new(t_max), ReducedRun::new(a), ReducedRun::new(a + delta)];
    let mut before = runs;
    let mut out = Pass {
        eps: [0.0; NODES],
        hwa: [0.0; NODES],
        up: [0.0; NODES],
    };
    let mut j = 0usize; // steps taken: `runs` are at t = j h, `before` at (j - 1) h
    for k in 0..NODES {
        let t = window * (k + 1) as f64 / NODES as f64;
        while grid.time(j) < t {
            before = runs;
            let on = j < pulse_steps;
            let (de, dh) = if on { (&de, &dh) } else { (&de_after, &dh_after) };
            runs[0].step(me, de, on);
            runs[1].step(mh, dh, on);
            runs[2].step(mh, dh, on);
            j += 1;
        }
        let step = grid.step(j - 1);
        let u = (t - grid.time(j - 1)) / step;
        out.eps[k] = before[0].interpolate(me, &runs[0], u, step);
        out.hwa[k] = before[1].interpolate(mh, &runs[1], u, step);
        out.up[k] = before[2].interpolate(mh, &runs[2], u, step);
    }
    out
}

/// The nodes `k spacing` (k = 1, 2, ...) within [0, 5 tau], Eq. 4.4's window, at most [`NODES`].
fn nodes_within(tau: f64, spacing: f64) -> usize {
    (math::floor(5.0 * tau / spacing * (1.0 + 1e-12)) as usize).min(NODES)
}

/// tau_HWA of angles sampled at `t_k = k spacing` (k = 1, 2, ...; 0 at t = 0), as the
/// experiment defines it (the fixed point of "the first time the angle reaches
/// [`PREDICTION_TAU_FRACTION`] of its value at 5 tau", linear between samples), from `start`;
/// `Err(needed)` where 5 tau lies beyond the samples.
fn sampled_time_constant(angle: &[f64], spacing: f64, start: f64) -> Result<Option<f64>, f64> {
    let value = |i: usize| {
        if i == 0 {
            0.0
        } else {
            angle[(i - 1).min(angle.len() - 1)]
        }
    };
    let at = |t: f64| {
        let u = t / spacing;
        let k = math::floor(u);
        let (left, right) = (value(k as usize), value(k as usize + 1));
        left + (right - left) * (u - k)
    };
    let t_last = angle.len() as f64 * spacing;
    let mut tau = start;
    for _ in 0..200 {
        let end = 5.0 * tau;
        if end > t_last * (1.0 + 1e-12) {
            return Err(end);
        }
        let target = PREDICTION_TAU_FRACTION * at(end);
        if target <= 0.0 || !target.is_finite() {
            return Ok(None);
        }
        let Some(k) = angle.iter().position(|&v| v >= target) else {
            return Ok(None);
        };
        let next = (k as f64 + (target - value(k)) / (angle[k] - value(k))) * spacing;
        if (next - tau).abs() <= 1e-12 * tau {
            return Ok(Some(next));
        }
        tau = next;
    }
    Ok(None)
}

/// The HWA amplitude minimising Eq. 4.4 between the reduced HWA and the reduced EPS over
/// [0, 5 tau_HWA] (tau_HWA that of the minimiser: one fixed point), from `start` and
/// `tau_start` (the rigid bodies' answer), and that tau_HWA.
///
/// Where that fixed point has no answer (it leaves the amplitudes at which the reduced HWA moves,
/// or does not settle: a set damped far from the default, e.g. an EPS rack damping 75 to 150
/// times the paper's), the minimum of Eq. 4.4 by a golden-section search over the amplitude, each
/// with its own tau_HWA, as the experiment's search on the full models defines it
/// ([`searched_minimum`]).
pub(crate) fn reduced_minimiser(
    problem: &ReducedProblem<'_>,
    start: f64,
    tau_start: f64,
) -> Result<(f64, f64), PredictionError> {
    match reduced_fixed_point(problem, start, tau_start) {
        Err(PredictionError::NoMotion { .. } | PredictionError::NotConverged { .. }) => {
            searched_minimum(problem, start, tau_start)
        }
        answer => answer,
    }
}

/// What the reduced models' minimum of Eq. 4.4 is taken over: the reduced EPS and HWA, the
/// reference pulse and the reduced HWA's breakaway (for the message where it does not move).
#[derive(Clone, Copy)]
pub(crate) struct ReducedProblem<'a> {
    /// The reduced EPS and HWA.
    pub models: &'a (ReducedModel, ReducedModel),
    /// The reference pulse's amplitude T_max [N m].
    pub t_max: f64,
    /// The pulse's duration tau [s].
    pub duration: f64,
    /// The reduced HWA's breakaway torque at the motor [N m].
    pub breakaway: f64,
}

/// Golden-section steps of [`searched_minimum`]: the bracket of a factor 64 shrinks to 1e-9 of
/// itself (the fixed point's own tolerance) in about 45.
const GOLDEN_STEPS: usize = 48;

/// The most reduced-model steps [`searched_minimum`] takes over all its passes: a hundred passes
/// over a 40 s window at 1 ms (an ordinary set's window is a few seconds), or ten of the longest
/// ([`MAX_PASS_STEPS`] each way), about 3 s on a host; beyond it the search gives up
/// (`WorkBound`) rather than make the 5 ms prediction a minute's work (a set whose HWA settles
/// over minutes).
const SEARCH_STEP_BUDGET: f64 = 4.0e6;

/// The reduced-model steps of one [`pass`] over `[0, window]` (an upper bound).
fn pass_steps(duration: f64, window: f64) -> f64 {
    let h = step_of(duration);
    math::ceil(duration / h) + math::ceil((window - duration).max(0.0) / step_after(h, duration, window))
}

/// Eq. 4.4 between the reduced runs at the amplitude `a` over [0, 5 tau_HWA(a)] (the mean
/// relative error of the nodes there, the reference's zeros left out) and that tau_HWA, from the
/// guess `tau`; `None` where the reduced HWA does not move at `a`.
fn reduced_error(problem: &ReducedProblem<'_>, a: f64, mut tau: f64, steps: &mut f64) -> Option<(f64, f64)> {
    for _ in 0..MAX_ITERATIONS {
        let window = 5.0 * tau * WINDOW_MARGIN;
        let spacing = window / NODES as f64;
        *steps += pass_steps(problem.duration, window);
        let p = pass(problem.models, problem.t_max, problem.duration, a, 0.0, window);
        match sampled_time_constant(&p.hwa, spacing, tau) {
            Ok(Some(t)) => {
                let used = nodes_within(t, spacing);
                let (sum, count) = (0..used).filter(|&k| p.eps[k] != 0.0).fold((0.0, 0usize), |(s, n), k| {
                    (s + ((p.hwa[k] - p.eps[k]) / p.eps[k]).abs(), n + 1)
                });
                return (count > 0).then(|| (sum / count as f64, t));
            }
            Ok(None) => return None,
            Err(needed) => tau = needed / 5.0,
        }
    }
    None
}

/// The amplitude minimising Eq. 4.4 ([`reduced_error`]) by a golden-section search in ln a over
/// [start / 8, 8 start] (an amplitude at which the reduced HWA does not move counts as the
/// worst), and its tau_HWA. `NoMotion` where it moves nowhere in the bracket; `NotConverged` where
/// the minimum lies on the bracket's edge (no interior minimum to answer with).
fn searched_minimum(problem: &ReducedProblem<'_>, start: f64, tau_start: f64) -> Result<(f64, f64), PredictionError> {
    let breakaway = problem.breakaway;
    let mut steps = 0.0;
    let mut evaluations = 0;
    let mut error = |ln_a: f64| {
        if steps > SEARCH_STEP_BUDGET {
            return Err(PredictionError::WorkBound { evaluations, steps });
        }
        evaluations += 1;
        Ok(reduced_error(problem, math::exp(ln_a), tau_start, &mut steps).map_or(f64::INFINITY, |(e, _)| e))
    };
    let ratio = 0.5 * (math::sqrt(5.0) - 1.0);
    let (lo, hi) = (math::ln(start.abs() / 8.0), math::ln(start.abs() * 8.0));
    let (mut a, mut b) = (lo, hi);
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fd) = (error(c)?, error(d)?);
    for _ in 0..GOLDEN_STEPS {
        if fc <= fd {
            (b, d, fd) = (d, c, fc);
            c = b - ratio * (b - a);
            fc = error(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + ratio * (b - a);
            fd = error(d)?;
        }
    }
    let best = 0.5 * (a + b);
    if !fc.min(fd).is_finite() {
        return Err(held_hwa(start, breakaway));
    }
    let edge = 1e-6 * (hi - lo);
    if best - lo < edge || hi - best < edge {
        return Err(PredictionError::NotConverged { rounds: GOLDEN_STEPS });
    }
    let amplitude = math::exp(best);
    let (_, tau) = reduced_error(problem, amplitude, tau_start, &mut steps).ok_or(held_hwa(amplitude, breakaway))?;
    Ok((amplitude, tau))
}

/// The fixed point of [`reduced_minimiser`].
fn reduced_fixed_point(
    problem: &ReducedProblem<'_>,
    start: f64,
    tau_start: f64,
) -> Result<(f64, f64), PredictionError> {
    let ReducedProblem {
        models,
        t_max,
        duration,
        breakaway,
    } = *problem;
    amplitude_fixed_point(start, tau_start, breakaway, |a, tau, points| {
        let window = 5.0 * tau * WINDOW_MARGIN;
        let spacing = window / NODES as f64;
        let delta = 1e-4 * a.abs().max(1e-9);
        let p = pass(models, t_max, duration, a, delta, window);
        let next_tau = match sampled_time_constant(&p.hwa, spacing, tau) {
            Ok(Some(t)) => t,
            Ok(None) => return Err(held_hwa(a, breakaway)),
            Err(needed) => return Ok(Round::Retry { tau: needed / 5.0 }),
        };
        let used = nodes_within(next_tau, spacing);
        let samples = (0..used).map(|k| (p.eps[k], p.hwa[k], (p.up[k] - p.hwa[k]) / delta));
        let count = linearised_terms(a, samples, points);
        Ok(Round::Terms { count, tau, next_tau })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The weighted median: the middle value of an odd count of equal weights, the median of a
    /// fine sample of a distribution (`c = u^2` of u uniform on (0, 1): 1/4; with weights `2 u`,
    /// half the weight lies below `u = 1/sqrt(2)`: 1/2), and continuous in the data.
    #[test]
    fn weighted_median_of_fine_samples_is_the_distribution_median() {
        assert_eq!(
            continuous_weighted_median(&mut [(3.0, 1.0), (1.0, 1.0), (2.0, 1.0)]),
            Some(2.0)
        );
        assert_eq!(continuous_weighted_median(&mut []), None);
        let mut fine: [(f64, f64); 400] = core::array::from_fn(|k| {
            let u = (k as f64 + 0.5) / 400.0;
            (u * u, 1.0)
        });
        let m = continuous_weighted_median(&mut fine).unwrap();
        assert!((m - 0.25).abs() < 1e-5, "{m}");
        // Weights w(u) = 2 u on u in (0, 1): half the weight below u = 1/sqrt(2), c = 1/2.
        let mut weighted: [(f64, f64); 400] = core::array::from_fn(|k| {
            let u = (k as f64 + 0.5) / 400.0;
            (u * u, 2.0 * u)
        });
        let m = continuous_weighted_median(&mut weighted).unwrap();
        assert!((m - 0.5).abs() < 1e-4, "{m}");
        let m = |x: f64| continuous_weighted_median(&mut [(0.0, 1.0), (1.0, 1.0), (x, 1.0), (5.0, 1.0)]).unwrap();
        assert!((m(2.0) - m(2.0 + 1e-9)).abs() < 1e-8);
    }

    /// tau of a sampled first-order rise `1 - e^(-t/T)` is T (the 1 - 1/e point of its value at
    /// 5 T, a hair short of T: the value at 5 T is 1 - e^-5).
    #[test]
    fn sampled_time_constant_of_a_first_order_rise() {
        let (t_c, spacing) = (0.8, 0.01);
        let angle: [f64; 500] = core::array::from_fn(|k| 1.0 - math::exp(-((k + 1) as f64) * spacing / t_c));
        let tau = sampled_time_constant(&angle, spacing, 0.5).unwrap().unwrap();
        // Exact: 1 - e^(-tau/T) = f (1 - e^(-5 tau/T)), near tau = T.
        let f = PREDICTION_TAU_FRACTION;
        let exact = (0..50).fold(t_c, |t, _| -t_c * math::ln(1.0 - f * (1.0 - math::exp(-5.0 * t / t_c))));
        assert!((tau - exact).abs() < 2e-4 * exact, "tau {tau}, exact {exact}");
        assert_eq!(sampled_time_constant(&angle[..50], spacing, 0.5), Err(2.5));
    }
}
