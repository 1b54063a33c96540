//! The figures of `steerfeel scaling`: s* against each factor of a sweep (one panel per factor,
//! log axis), and the first-order and total Sobol' indices of a design (points with their
//! bootstrap intervals as whiskers, one category per factor), and the predicted s* against the
//! searched one at every point (split by whether the point meets the criterion of Eq. 4.1).

use steerfeel::scaling::{prediction_accuracy, sweeps, Design, PointResult, SobolIndices};

use super::{Figure, Panel, Role, Series, XAxis};

/// The stems of the scaling study's figures: the sweep, the Sobol' indices, the prediction.
pub const STEMS: [&str; 3] = ["scaling_sweep", "sobol_indices", "scaling_prediction"];

/// The sweep figure: for each factor a panel of s* against the factor's value (log axis); failed
/// points are left out of the curve, the base value is marked.
pub fn sweep_figure(design: &Design, results: &[PointResult]) -> Figure {
    let panels = sweeps(design, results)
        .into_iter()
        .map(|sweep| {
            let factor = design.factors[sweep.position];
            let base = design.base_values[sweep.position];
            let (x, y): (Vec<f64>, Vec<f64>) = sweep
                .values
                .iter()
                .zip(&sweep.scaling)
                .filter_map(|(&v, s)| s.map(|s| (v, s)))
                .unzip();
            let mut series = vec![Series {
                label: format!("s* against {}", factor.label()),
                role: Role::Family,
                x,
                y,
            }];
            if let Some(s) = sweep.at(base) {
                series.push(Series {
                    label: format!("base, {} = {}", factor.label(), base),
                    role: Role::RefinedMinimum,
                    x: vec![base],
                    y: vec![s],
                });
            }
            Panel {
                y_label: format!("s* ({})", factor.symbol()),
                series,
                y_from_zero: false,
            }
        })
        .collect();
    Figure {
        stem: STEMS[0].into(),
        title: "Scaling coefficient s* = T_em'Amp / T_max, one factor at a time".into(),
        caption: "The scaling coefficient s* (Eq. 5.1) against each factor, the others at their base values: \
                  a ratio is the HWA parameter over the EPS one (1 = equal), T_max and the rack factors are \
                  multiples of the base value. Log axis; failed points are left out; the large marker is the \
                  base set."
            .into(),
        x_label: "factor value (HWA/EPS ratio, or multiple of the base value), log scale".into(),
        x_axis: XAxis::Log2,
        panels,
    }
}

/// The indices figure: S_i and S_Ti of each factor with their bootstrap percentile intervals.
pub fn indices_figure(design: &Design, indices: &SobolIndices) -> Figure {
    let names: Vec<String> = design.factors.iter().map(|f| f.symbol().to_string()).collect();
    let offset = 0.12;
    let mut series = Vec::new();
    let kinds = [("first order S_i", -offset), ("total S_Ti", offset)];
    for (n, (label, dx)) in kinds.into_iter().enumerate() {
        let pick = |i: usize| {
            let f = &indices.factors[i];
            if n == 0 {
                f.first
            } else {
                f.total
            }
        };
        let k = indices.factors.len();
        series.push(Series {
            label: label.to_string(),
            role: Role::Points(n),
            x: (0..k).map(|i| i as f64 + dx).collect(),
            y: (0..k).map(|i| pick(i).value).collect(),
        });
        series.push(Series {
            label: String::new(),
            role: Role::Interval(n),
            x: (0..k).flat_map(|i| [i as f64 + dx; 2]).collect(),
            y: (0..k).flat_map(|i| [pick(i).low, pick(i).high]).collect(),
        });
    }
    let level = indices.bootstrap.confidence * 100.0;
    Figure {
        stem: STEMS[1].into(),
        title: format!(
            "Sobol' indices of s* (N = {}{}, {level} % bootstrap intervals)",
            indices.samples,
            if indices.dropped > 0 {
                format!(" base samples, {} left out", indices.dropped)
            } else {
                " base samples".into()
            }
        ),
        caption: format!(
            "First-order (Saltelli 2010) and total (Jansen) Sobol' indices of the scaling coefficient s* \
             over the design's factors, each log-uniform over its range; whiskers: {level} % bootstrap \
             percentile intervals ({} resamples). {} base samples used, {} left out for failed points.",
            indices.bootstrap.resamples, indices.samples, indices.dropped
        ),
        x_label: "factor".into(),
        x_axis: XAxis::Categories(names),
        panels: vec![Panel {
            y_label: "Sobol' index of s*".into(),
            series,
            y_from_zero: true,
        }],
    }
}

/// The prediction figure: the predicted s* ([`steerfeel::predict_scaling`]) against the searched
/// s* at every point that has both, with the line predicted = searched; the points whose best
/// pulse meets the criterion of Eq. 4.1 (mean relative error <= 5 %) and those where no
/// amplitude does are told apart. `None` when no point has both values.
pub fn prediction_figure(results: &[PointResult]) -> Option<Figure> {
    let accuracy = prediction_accuracy(results)?;
    let mut met = (Vec::new(), Vec::new());
    let mut missed = (Vec::new(), Vec::new());
    for r in results {
        let (Some(found), Some(predicted)) = (r.outcome.result(), r.predicted) else {
            continue;
        };
        let into = if found.criterion_met { &mut met } else { &mut missed };
        into.0.push(found.scaling_coefficient);
        into.1.push(predicted);
    }
    let all = met.0.iter().chain(&missed.0).chain(&met.1).chain(&missed.1);
    let (lo, hi) = all.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    let mut series = vec![Series {
        label: "predicted = searched".into(),
        role: Role::Reference,
        x: vec![lo, hi],
        y: vec![lo, hi],
    }];
    for (n, (label, (x, y))) in [
        ("criterion of Eq. 4.1 met (Q <= 5 %)", met),
        ("criterion missed by the best pulse", missed),
    ]
    .into_iter()
    .enumerate()
    {
        if !x.is_empty() {
            series.push(Series {
                label: format!("{label}: {} points", x.len()),
                role: Role::Points(n),
                x,
                y,
            });
        }
    }
    Some(Figure {
        stem: STEMS[2].into(),
        title: format!(
            "Predicted against searched s* ({} points: RMS {:.2} %, max {:.2} %)",
            accuracy.points,
            100.0 * accuracy.rms,
            100.0 * accuracy.max
        ),
        caption: format!(
            "The predicted scaling coefficient (reduced models of both systems times the fitted correction; \
             `steerfeel scaling predict`) against the searched s* (the minimum of Eq. 4.4) at each of the \
             {} points with both; the line is predicted = searched. RMS of predicted/searched - 1: {:.2} %, \
             largest {:.2} % (point {}). Points whose best pulse misses the 5 % criterion of Eq. 4.1 lie \
             where pulse scaling is not enough.",
            accuracy.points,
            100.0 * accuracy.rms,
            100.0 * accuracy.max,
            accuracy.worst_index
        ),
        x_label: "searched s*".into(),
        x_axis: XAxis::Linear,
        panels: vec![Panel {
            y_label: "predicted s*".into(),
            series,
            y_from_zero: false,
        }],
    })
}

#[cfg(test)]
mod tests {
    use steerfeel::scaling::{Bootstrap, Design, Factor, Outcome, Range, Ratio, SaltelliOutputs};
    use steerfeel::{Parameters, ScalingResult};

    use super::*;

    fn done(index: usize, s: f64) -> PointResult {
        PointResult {
            index,
            outcome: Outcome::Done(ScalingResult {
                scaling_coefficient: s,
                amplitude: 4.5 * s,
                mean_relative_error_pct: 1.0,
                excitation_window_error_pct: 2.0,
                tau_hwa: 1.0,
                criterion_met: true,
                hwa_runs: 3,
            }),
            predicted: Some(s),
        }
    }

    #[test]
    fn the_sweep_figure_has_a_panel_per_factor_on_a_log_axis_without_the_failed_points() {
        let base = Parameters::embedded();
        let factors = [Factor::Ratio(Ratio::MotorInertia), Factor::RackMass].map(|f| (f, Range::DEFAULT));
        let design = Design::sweep(&base, &factors, 3).unwrap();
        let mut results: Vec<PointResult> = (0..6).map(|i| done(i, 0.7 + 0.01 * i as f64)).collect();
        results[5].outcome = Outcome::Failed("diverged".into());
        let fig = sweep_figure(&design, &results);
        assert_eq!(fig.x_axis, XAxis::Log2);
        assert_eq!(fig.panels.len(), 2);
        assert_eq!(fig.panels[0].series[0].x, vec![0.25, 1.0, 4.0]);
        assert_eq!(
            fig.panels[1].series[0].x,
            vec![0.25, 1.0],
            "the failed point is left out"
        );
        assert_eq!(fig.panels[1].series[1].y, vec![0.7 + 0.04], "the base point is marked");
        assert_eq!(fig.panels[1].y_label, "s* (m_r)");
    }

    #[test]
    fn the_indices_figure_draws_each_factors_two_indices_with_whiskers() {
        let base = Parameters::embedded();
        let factors = [Factor::Ratio(Ratio::MotorDamping), Factor::ReferenceAmplitude].map(|f| (f, Range::DEFAULT));
        let design = Design::saltelli(&base, &factors, 8, 0).unwrap();
        let y: Vec<Option<f64>> = design
            .points
            .iter()
            .map(|p| Some(p.values[0] + 0.1 * p.values[1]))
            .collect();
        let indices = steerfeel::scaling::sobol_indices(
            &SaltelliOutputs::from_design_order(2, &y).unwrap(),
            &Bootstrap::default(),
        )
        .unwrap();
        let fig = indices_figure(&design, &indices);
        assert_eq!(fig.x_axis, XAxis::Categories(vec!["c_em".into(), "T_max".into()]));
        let series = &fig.panels[0].series;
        assert_eq!(series.len(), 4);
        assert_eq!(
            series[0].y,
            vec![indices.factors[0].first.value, indices.factors[1].first.value]
        );
        assert_eq!(series[3].x.len(), 4, "two whisker ends per factor");
        assert_eq!(series[3].y[0], indices.factors[0].total.low);
        assert!(
            series[0].x[0] < 0.0 && series[2].x[0] > 0.0,
            "first order left of total"
        );
    }
}
