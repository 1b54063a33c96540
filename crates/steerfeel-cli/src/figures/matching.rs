//! The figures of `steerfeel match`: the paper's Fig. 6 (momentary error inside the excitation
//! window) and Fig. 5 (over [0, 5 tau_HWA]) with one curve per strategy, and the torques over
//! [0, 4 tau]; and the study's errors over a design of HWAs.

use steerfeel::matching::study::{self, MatchStudy, StrategyOutcome};
use steerfeel::matching::{Errors, Matching, Strategy};
use steerfeel::scaling::Ratio;

use super::{Figure, Panel, Role, Series, XAxis};

/// The momentary error of each strategy over the samples `0..end` (t = 0, where the reference is
/// zero and the error undefined, left out).
fn error_series(m: &Matching, end: usize) -> Vec<Series> {
    m.results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let (x, y): (Vec<f64>, Vec<f64>) = (0..end.min(r.momentary_error_pct.len()))
                .filter_map(|k| r.momentary_error_pct[k].map(|e| (m.times[k], e)))
                .unzip();
            Series {
                label: r.strategy.name().into(),
                role: Role::Member(i),
                x,
                y,
            }
        })
        .collect()
}

/// The stems of [`matching_figures`]'s figures.
pub const STEMS: [&str; 3] = ["fig6_matching_window", "fig5_matching_error", "matching_torques"];

/// The stem of [`study_figure`].
pub const STUDY_STEM: &str = "match_study_errors";

/// The three figures.
pub fn matching_figures(m: &Matching) -> Vec<Figure> {
    let tau = m.excitation_samples;
    let fig6 = Figure {
        stem: STEMS[0].into(),
        title: "Momentary error inside the excitation window, per strategy (cf. Fig. 6)".into(),
        caption:
            "Momentary relative error of the HWA steering wheel angle (Eq. 4.2) over [0, tau], one curve per strategy."
                .into(),
        x_label: "t [s]".into(),
        x_axis: XAxis::Linear,
        panels: vec![Panel {
            y_label: "momentary error [%]".into(),
            series: error_series(m, tau),
            y_from_zero: true,
        }],
    };
    let fig5 = Figure {
        stem: STEMS[1].into(),
        title: "Momentary error until the steady state, per strategy (cf. Fig. 5)".into(),
        caption: "Momentary relative error (Eq. 4.2) over [0, 5 tau_HWA], one curve per strategy.".into(),
        x_label: "t [s]".into(),
        x_axis: XAxis::Linear,
        panels: vec![Panel {
            y_label: "momentary error [%]".into(),
            series: error_series(m, m.window_samples),
            y_from_zero: true,
        }],
    };
    let t_end = 4.0 * m.times.get(tau.saturating_sub(1)).copied().unwrap_or(0.125);
    let mut torques = vec![reference_series(m, t_end)];
    for (i, r) in m.results.iter().enumerate() {
        let (t, v) = r.torque.corners();
        let (x, y): (Vec<f64>, Vec<f64>) = t.into_iter().zip(v).filter(|(t, _)| *t <= t_end).unzip();
        torques.push(Series {
            label: r.strategy.name().into(),
            role: Role::Member(i),
            x,
            y,
        });
    }
    let fig_t = Figure {
        stem: STEMS[2].into(),
        title: "EPS reference torque and the HWA torque of each strategy".into(),
        caption: "T_em(t) of the EPS and T_em'(t) of each strategy (held at the ECU rate; optimal piecewise linear between its knots) over [0, 4 tau].".into(),
        x_label: "t [s]".into(),
        x_axis: XAxis::Linear,
        panels: vec![Panel {
            y_label: "motor torque [N m]".into(),
            series: torques,
            y_from_zero: true,
        }],
    };
    vec![fig6, fig5, fig_t]
}

/// The reference torque at the error samples up to `t_end`.
fn reference_series(m: &Matching, t_end: f64) -> Series {
    let (x, y): (Vec<f64>, Vec<f64>) = m
        .times
        .iter()
        .filter(|&&t| t <= t_end)
        .map(|&t| (t, m.reference.value(t)))
        .unzip();
    Series {
        label: "EPS T_em".into(),
        role: Role::Reference,
        x,
        y,
    }
}

/// The study's figure: each strategy's window error against the ratio the default strategy's
/// window error rides on most (|Spearman's rho|), and its whole-window error against the ratio
/// the default's whole-window error rides on most.
pub fn study_figure(study: &MatchStudy) -> Figure {
    let window = (|e: &Errors| e.window_pct) as fn(&Errors) -> f64;
    let whole = (|e: &Errors| e.whole_window_pct) as fn(&Errors) -> f64;
    let mut panels = Vec::new();
    for (label, pick) in [("window", window), ("whole window", whole)] {
        let influence = study::influence(study, Strategy::DEFAULT, pick);
        let (d, rho) = influence
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
            .map_or((0, 0.0), |(d, (_, rho))| (d, *rho));
        let ratio = Ratio::ALL[d];
        let series = study
            .config
            .strategies
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let (x, y): (Vec<f64>, Vec<f64>) = study
                    .points
                    .iter()
                    .filter_map(|p| match &p.outcomes[k] {
                        StrategyOutcome::Judged { errors, .. } => Some((p.ratios[d], pick(errors))),
                        StrategyOutcome::Failed(_) => None,
                    })
                    .unzip();
                Series {
                    label: s.name().into(),
                    role: Role::Points(k),
                    x,
                    y,
                }
            })
            .collect();
        panels.push(Panel {
            y_label: format!("{label} % ({}'/{}, rho {rho:.2})", ratio.symbol(), ratio.symbol()),
            series,
            y_from_zero: true,
        });
    }
    Figure {
        stem: STUDY_STEM.into(),
        title: "Matching errors over a random design of HWAs, per strategy".into(),
        caption: format!(
            "Mean momentary error over [0, tau] (top) and mean relative error over [0, 5 tau_HWA] (bottom) of each \
             strategy on each of {} HWAs (every Eq. 5.3 ratio log-uniform in [{}, {}]; model error {}), against the \
             ratio the default strategy's error correlates with most (|Spearman's rho|).",
            study.points.len(),
            study.config.ratio_range.lower,
            study.config.ratio_range.upper,
            study.config.model_error
        ),
        x_label: "ratio HWA / EPS [-]".into(),
        x_axis: XAxis::Log2,
        panels,
    }
}
