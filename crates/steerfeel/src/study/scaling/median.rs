//! The weighted median: the `x` that minimises `sum_k w_k |x - c_k|` exactly (the search needs the
//! minimiser itself; the prediction in the core uses `continuous_weighted_median`, which
//! interpolates between the pairs so that its fixed point moves smoothly with the data).

/// The weighted median of `(value, weight)` pairs (weights >= 0): the smallest value at which the
/// cumulative weight of the sorted values reaches half the total. `None` when no weight is
/// positive. Non-finite pairs are left out.
pub(crate) fn weighted_median(mut points: Vec<(f64, f64)>) -> Option<f64> {
    points.retain(|(c, w)| c.is_finite() && w.is_finite() && *w > 0.0);
    if points.is_empty() {
        return None;
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = points.iter().map(|p| p.1).sum();
    let mut cumulative = 0.0;
    for &(c, w) in &points {
        cumulative += w;
        if cumulative >= 0.5 * total {
            return Some(c);
        }
    }
    points.last().map(|p| p.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force: the minimum of sum w |x - c| over the candidate values themselves.
    fn brute(points: &[(f64, f64)]) -> f64 {
        let cost = |x: f64| points.iter().map(|(c, w)| w * (x - c).abs()).sum::<f64>();
        points
            .iter()
            .map(|p| p.0)
            .min_by(|a, b| cost(*a).total_cmp(&cost(*b)))
            .unwrap()
    }

    #[test]
    fn the_weighted_median_minimises_the_weighted_absolute_deviation() {
        let cases: [&[(f64, f64)]; 4] = [
            &[(1.0, 1.0), (2.0, 1.0), (10.0, 1.0)],
            &[(1.0, 5.0), (2.0, 1.0), (10.0, 1.0)],
            &[(3.0, 0.1), (-1.0, 0.2), (7.0, 3.0), (2.0, 0.5), (5.0, 0.4)],
            &[(0.5, 1.0), (4.0, 0.0), (2.5, 2.0)],
        ];
        for points in cases {
            let m = weighted_median(points.to_vec()).unwrap();
            let cost = |x: f64| points.iter().map(|(c, w)| w * (x - c).abs()).sum::<f64>();
            assert!((cost(m) - cost(brute(points))).abs() < 1e-12, "{points:?}: {m}");
        }
        assert_eq!(weighted_median(vec![(1.0, 0.0)]), None);
        assert_eq!(weighted_median(vec![(f64::NAN, 1.0), (2.0, 1.0)]), Some(2.0));
    }
}
