//! Linear interpolation, written once: [`lerp`] between two values, over a sorted grid of times
//! ([`piecewise_linear`]) and over a uniform one ([`uniform`]).

use crate::math;

/// `a + k (b - a)`: `a` at `k = 0`, `b` at `k = 1`.
#[inline(always)]
pub fn lerp(a: f64, b: f64, k: f64) -> f64 {
    a + k * (b - a)
}

/// The value at `t` of the piecewise-linear function through `(times[i], value(i))`, held
/// constant before the first and after the last time. `times` must be non-empty and increasing.
pub fn piecewise_linear(times: &[f64], value: impl Fn(usize) -> f64, t: f64) -> f64 {
    let n = times.len();
    if t <= times[0] {
        return value(0);
    }
    if t >= times[n - 1] {
        return value(n - 1);
    }
    let i = times.partition_point(|&x| x <= t); // times[i-1] <= t < times[i]
    let (t0, t1) = (times[i - 1], times[i]);
    lerp(value(i - 1), value(i), (t - t0) / (t1 - t0))
}

/// The value at `t >= 0` of `values` sampled every `interval` from t = 0 (at least two samples;
/// past the last sample the last segment is extended).
pub fn uniform(values: &[f64], interval: f64, t: f64) -> f64 {
    let x = t / interval;
    let k = (math::floor(x) as usize).min(values.len() - 2);
    lerp(values[k], values[k + 1], x - k as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_hits_the_nodes_is_linear_between_and_holds_outside() {
        let times = [0.0, 1.0, 3.0];
        let values = [2.0, 4.0, 0.0];
        let f = |t| piecewise_linear(&times, |i| values[i], t);
        assert_eq!((f(-1.0), f(0.0), f(1.0), f(3.0), f(9.0)), (2.0, 2.0, 4.0, 0.0, 0.0));
        assert_eq!(f(0.5), 3.0);
        assert_eq!(f(2.0), 2.0);
        let u = [0.0, 1.0, 4.0];
        assert_eq!(uniform(&u, 0.5, 0.25), 0.5);
        assert_eq!(uniform(&u, 0.5, 0.75), 2.5);
        assert_eq!(uniform(&u, 0.5, 1.0), 4.0);
    }
}
