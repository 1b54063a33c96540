//! The figures of `steerfeel paper --out`: the data of the paper's Figs. 4a, 4b (raw and
//! normalised), 5 and 6, and Table 1 as a curve, computed from an [`ExperimentResult`].

use steerfeel::metric::samples_up_to;
use steerfeel::{paper_figures, Eps, ExperimentResult, Hwa, Member, Signal, PAPER_AMPLITUDES};

use super::{Figure, MemberChoice, Panel, Role, Series, XAxis};

/// Number of samples of `r` from t = 0 up to `t_end` (inclusive), at most the whole trajectory.
fn samples(r: &ExperimentResult, t_end: f64) -> usize {
    samples_up_to(t_end, r.config.sample_interval).min(r.reference.len())
}

/// The time span of Fig. 4a [s]: four pulse durations (the torques are zero afterwards).
pub fn fig4a_t_end(r: &ExperimentResult) -> f64 {
    4.0 * r.pulse_duration
}

/// Fig. 4a: the EPS reference torque T_em(t) and the HWA torques T_em'(t) of the chosen members
/// and the refined best [N m], over [0, [`fig4a_t_end`]]: the inputs the experiment ran with.
pub fn fig4a_series(r: &ExperimentResult, choice: &MemberChoice) -> Vec<Series> {
    let n = samples(r, fig4a_t_end(r));
    let t = &r.reference.times()[..n];
    let sampled = |s: &Signal| t.iter().map(|&t| s.value(t)).collect::<Vec<_>>();
    std::iter::once(Series {
        label: format!("EPS reference T_em, T_max = {:.4} N m", r.reference_amplitude),
        role: Role::Reference,
        x: t.to_vec(),
        y: sampled(&r.reference_torque),
    })
    .chain(choice.drawn(r).into_iter().map(|d| Series {
        label: d.label(),
        role: d.role,
        x: t.to_vec(),
        y: sampled(&d.member.motor_torque),
    }))
    .collect()
}

/// How Fig. 4b's angles are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AngleScale {
    /// Steering wheel angle in degrees.
    Degrees,
    /// Divided by [`normaliser`] (dimensionless; the EPS reference ends at 1).
    Normalised,
}

/// The normaliser of Fig. 4b: the EPS reference steering wheel angle [rad] at the last sample of
/// the error window, t = 5 tau_HWA.
pub fn normaliser(r: &ExperimentResult) -> f64 {
    r.reference.row(r.window_samples - 1)[Eps::STEERING_WHEEL_ANGLE]
}

/// Fig. 4b: the EPS steering wheel angle theta_sw(t) and the HWA angles theta_sw'(t) of the chosen
/// members and the refined best over [0, 5 tau_HWA], in degrees or normalised.
pub fn fig4b_series(r: &ExperimentResult, choice: &MemberChoice, scale: AngleScale) -> Vec<Series> {
    let n = r.window_samples.min(r.reference.len());
    let t = &r.reference.times()[..n];
    let norm = normaliser(r);
    let convert = |angle: Vec<f64>| -> Vec<f64> {
        angle[..n]
            .iter()
            .map(|&a| match scale {
                AngleScale::Degrees => a.to_degrees(),
                AngleScale::Normalised => a / norm,
            })
            .collect()
    };
    std::iter::once(Series {
        label: "EPS reference θ_sw".to_string(),
        role: Role::Reference,
        x: t.to_vec(),
        y: convert(r.reference.column(Eps::STEERING_WHEEL_ANGLE)),
    })
    .chain(choice.drawn(r).into_iter().map(|d| Series {
        label: d.label(),
        role: d.role,
        x: t.to_vec(),
        y: convert(d.member.trajectory.column(Hwa::STEERING_WHEEL_ANGLE)),
    }))
    .collect()
}

/// The momentary relative error of the best member [%] at the samples with t <= `t_end`
/// (samples where it is undefined, the reference being zero, are left out).
fn error_series(r: &ExperimentResult, t_end: f64) -> Series {
    let n = samples(r, t_end).min(r.momentary_error_pct.len());
    let (x, y) = r.momentary_error_pct[..n]
        .iter()
        .zip(r.reference.times())
        .filter_map(|(e, &t)| e.map(|e| (t, e)))
        .unzip();
    Series {
        label: format!("δθ_sw′, refined best A = {:.4} N m", r.best.amplitude),
        role: Role::Error,
        x,
        y,
    }
}

/// Fig. 5: the momentary relative error (Eq. 4.2) of the best member over [0, 5 tau_HWA] [%].
pub fn fig5_series(r: &ExperimentResult) -> Vec<Series> {
    vec![error_series(r, r.window_end)]
}

/// Fig. 6: the same over the excitation window [0, tau] [%].
pub fn fig6_series(r: &ExperimentResult) -> Vec<Series> {
    vec![error_series(r, r.pulse_duration.min(r.window_end))]
}

/// Table 1 as a curve: steerfeel's family errors sorted by amplitude, the paper's Table 1 as
/// markers, and the refined minimum as one marker. Amplitudes [N m], errors [%].
pub fn error_vs_amplitude_series(r: &ExperimentResult) -> Vec<Series> {
    let mut family: Vec<&Member> = r.family.iter().collect();
    family.sort_by(|a, b| a.amplitude.total_cmp(&b.amplitude));
    vec![
        Series {
            label: "steerfeel, family (Eq. 4.4)".to_string(),
            role: Role::Family,
            x: family.iter().map(|m| m.amplitude).collect(),
            y: family.iter().map(|m| m.mean_relative_error_pct).collect(),
        },
        Series {
            label: "paper, Table 1".to_string(),
            role: Role::Paper,
            x: PAPER_AMPLITUDES.to_vec(),
            y: paper_figures::TABLE1_ERROR_PCT.to_vec(),
        },
        Series {
            label: format!(
                "refined minimum: {:.4} N m, {:.3} %",
                r.best.amplitude, r.best.mean_relative_error_pct
            ),
            role: Role::RefinedMinimum,
            x: vec![r.best.amplitude],
            y: vec![r.best.mean_relative_error_pct],
        },
    ]
}

/// The stems of the figures of `steerfeel paper --out`, in report order.
pub const STEMS: [&str; 6] = [
    "fig4a_torques",
    "fig4b_angles_deg",
    "fig4b_angles_normalised",
    "fig5_error_window",
    "fig6_error_excitation",
    "table1_error_vs_amplitude",
];

/// The figures of `steerfeel paper --out`, in report order.
pub fn paper_figures(r: &ExperimentResult, choice: &MemberChoice) -> Vec<Figure> {
    let time = "t [s]".to_string();
    let window = format!("[0, 5 τ_HWA] = [0, {:.3} s]", r.window_end);
    let norm = normaliser(r);
    let members = choice.describe();
    vec![
        Figure {
            stem: STEMS[0].into(),
            title: "Fig. 4a  Driving torques T_em (EPS) and T_em′ (HWA)".into(),
            caption: format!(
                "Fig. 4a. The EPS reference driving torque T_em(t) (pulse of {:.4} N m for τ = {} s, Eq. 4.5) \
                 and the HWA driving torques T_em′(t) of family members {members} and of the refined best \
                 (Eq. 4.6), over [0, 4 τ] = [0, {:.3} s]; all are zero afterwards.",
                r.reference_amplitude,
                r.pulse_duration,
                fig4a_t_end(r)
            ),
            x_label: time.clone(),
            x_axis: XAxis::Linear,
            panels: vec![Panel {
                y_label: "driving torque [N m]".into(),
                series: fig4a_series(r, choice),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: STEMS[1].into(),
            title: "Fig. 4b  Steering wheel angles θ_sw (EPS) and θ_sw′ (HWA)".into(),
            caption: format!(
                "Fig. 4b (raw). Steering wheel angle of the EPS under the reference torque and of the HWA \
                 members {members} and the refined best, in degrees, over {window}."
            ),
            x_label: time.clone(),
            x_axis: XAxis::Linear,
            panels: vec![Panel {
                y_label: "steering wheel angle [deg]".into(),
                series: fig4b_series(r, choice, AngleScale::Degrees),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: STEMS[2].into(),
            title: "Fig. 4b  Steering wheel angles, normalised".into(),
            caption: format!(
                "Fig. 4b (normalised, as in the paper). The same angles, each divided by the EPS reference \
                 angle at t = 5 τ_HWA = {:.3} s, θ_sw(5 τ_HWA) = {:.4} deg: the reference ends at 1.",
                r.window_end,
                norm.to_degrees()
            ),
            x_label: time.clone(),
            x_axis: XAxis::Linear,
            panels: vec![Panel {
                y_label: "θ / θ_sw,EPS(5 τ_HWA) [-]".into(),
                series: fig4b_series(r, choice, AngleScale::Normalised),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: STEMS[3].into(),
            title: "Fig. 5  Momentary relative error until the steady state".into(),
            caption: format!(
                "Fig. 5. Momentary relative error δθ_sw′(t) = |θ_sw′ − θ_sw| / |θ_sw| · 100 % (Eq. 4.2) of the \
                 refined best member (A = {:.4} N m) over {window}; its mean is {:.3} % (paper: {} % for j = 8). \
                 t = 0, where the reference is 0, is left out.",
                r.best.amplitude,
                r.best.mean_relative_error_pct,
                paper_figures::BEST_ERROR_PCT
            ),
            x_label: time.clone(),
            x_axis: XAxis::Linear,
            panels: vec![Panel {
                y_label: "momentary relative error [%]".into(),
                series: fig5_series(r),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: STEMS[4].into(),
            title: "Fig. 6  Momentary relative error during the excitation".into(),
            caption: format!(
                "Fig. 6. The same error over the excitation window [0, τ] = [0, {} s]; its mean is {:.1} % \
                 (paper: {} %).",
                r.pulse_duration,
                r.excitation_window_error_pct,
                paper_figures::EXCITATION_WINDOW_ERROR_PCT
            ),
            x_label: time,
            x_axis: XAxis::Linear,
            panels: vec![Panel {
                y_label: "momentary relative error [%]".into(),
                series: fig6_series(r),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: STEMS[5].into(),
            title: "Table 1  Mean relative error against HWA amplitude".into(),
            caption: format!(
                "Table 1 as a curve. Mean relative error of θ_sw′ (Eq. 4.4) over {window} for each family \
                 amplitude (line), the paper's Table 1 (markers) and the refined minimum (black dot)."
            ),
            x_label: "HWA pulse amplitude A [N m]".into(),
            x_axis: XAxis::Linear,
            panels: vec![Panel {
                y_label: "mean relative error [%]".into(),
                series: error_vs_amplitude_series(r),
                y_from_zero: true,
            }],
        },
    ]
}

#[cfg(test)]
mod tests {
    use steerfeel::Trajectory;

    use super::*;
    use crate::testing::{choice, experiment as result};

    fn assert_close(a: f64, b: f64, what: &str) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{what}: {a} != {b}");
    }

    #[test]
    fn fig4a_torques_are_the_pulses() {
        let r = result();
        let series = fig4a_series(r, &choice());
        let n = samples_up_to(4.0 * r.pulse_duration, r.config.sample_interval);
        let amplitudes: Vec<f64> = std::iter::once(r.reference_amplitude)
            .chain(choice().indices.iter().map(|&i| r.family[i].amplitude))
            .chain(std::iter::once(r.best.amplitude))
            .collect();
        assert_eq!(series.len(), amplitudes.len());
        assert_eq!(series[0].role, Role::Reference);
        assert_eq!(series.last().unwrap().role, Role::Best);
        for (s, &a) in series.iter().zip(&amplitudes) {
            assert_eq!(s.x, r.reference.times()[..n].to_vec());
            for (&t, &y) in s.x.iter().zip(&s.y) {
                let expected = if t < r.pulse_duration { a } else { 0.0 };
                assert_eq!(y, expected, "{} at t = {t}", s.label);
            }
        }
        // The pulse is on for the first tau and off for the rest of the span.
        assert!(series[0].y[0] == r.reference_amplitude && *series[0].y.last().unwrap() == 0.0);
        // The member with no torque draws a flat zero, the others their amplitude.
        assert!(series[1].y.iter().all(|&y| y == 0.0));
        assert_eq!(series[2].y[0], r.family[2].amplitude);
    }

    #[test]
    fn fig4a_draws_the_torques_the_experiment_ran_with() {
        // A result whose member torques are not the pulses the amplitudes would give: the figure
        // draws the recorded signals, not a rebuilt pulse.
        let mut r = result().clone();
        r.reference_torque = Signal::Step {
            amplitude: 1.5,
            start: 0.0,
        };
        r.best.motor_torque = Signal::Zero;
        r.family[2].motor_torque = Signal::pulse(2.0, 0.25);
        let series = fig4a_series(&r, &choice());
        assert!(series[0].y.iter().all(|&y| y == 1.5));
        assert!(series.last().unwrap().y.iter().all(|&y| y == 0.0));
        for (&t, &y) in series[2].x.iter().zip(&series[2].y) {
            assert_eq!(y, if t < 0.25 { 2.0 } else { 0.0 }, "t = {t}");
        }
    }

    #[test]
    fn fig4b_raw_angles_are_the_trajectories_in_degrees() {
        let r = result();
        let series = fig4b_series(r, &choice(), AngleScale::Degrees);
        let n = r.window_samples;
        let trajectories: Vec<&Trajectory> = std::iter::once(&r.reference)
            .chain(choice().indices.iter().map(|&i| &r.family[i].trajectory))
            .chain(std::iter::once(&r.best.trajectory))
            .collect();
        assert_eq!(series.len(), trajectories.len());
        for (s, t) in series.iter().zip(trajectories) {
            assert_eq!(s.x, r.reference.times()[..n].to_vec());
            let expected: Vec<f64> = t.column(0)[..n].iter().map(|a| a.to_degrees()).collect();
            assert_eq!(s.y, expected, "{}", s.label);
        }
        // Member 0 (no torque) does not move.
        assert!(series[1].y.iter().all(|&y| y == 0.0));
        // The window ends at 5 tau_HWA.
        assert!(*series[0].x.last().unwrap() <= r.window_end + 1e-12);
        assert!(r.window_end - series[0].x.last().unwrap() < r.config.sample_interval);
    }

    #[test]
    fn fig4b_normalised_angles_are_divided_by_the_reference_at_5_tau() {
        let r = result();
        let norm = normaliser(r);
        assert_eq!(norm, r.reference.column(0)[r.window_samples - 1]);
        assert!(norm > 0.0);
        let raw = fig4b_series(r, &choice(), AngleScale::Degrees);
        let normalised = fig4b_series(r, &choice(), AngleScale::Normalised);
        assert_eq!(raw.len(), normalised.len());
        for (a, b) in raw.iter().zip(&normalised) {
            assert_eq!(a.x, b.x);
            for (&d, &v) in a.y.iter().zip(&b.y) {
                assert_close(v, d.to_radians() / norm, &b.label);
            }
        }
        // The reference ends at exactly 1.
        assert_eq!(*normalised[0].y.last().unwrap(), 1.0);
        // Series 2 is the second chosen member, grid index 2.
        assert_eq!(normalised[2].y[10], r.family[2].trajectory.column(0)[10] / norm);
    }

    #[test]
    fn fig5_is_the_momentary_error_over_the_whole_window() {
        let r = result();
        let [s] = fig5_series(r).try_into().expect("one series");
        let expected: Vec<(f64, f64)> = r
            .momentary_error_pct
            .iter()
            .enumerate()
            .take(r.window_samples)
            .filter_map(|(k, e)| e.map(|e| (r.reference.times()[k], e)))
            .collect();
        assert_eq!(s.x.len(), r.window_samples - 1, "only t = 0 is left out");
        assert_eq!(s.x, expected.iter().map(|p| p.0).collect::<Vec<_>>());
        assert_eq!(s.y, expected.iter().map(|p| p.1).collect::<Vec<_>>());
        // Its mean is the best member's mean relative error (Eq. 4.4).
        let mean = s.y.iter().sum::<f64>() / s.y.len() as f64;
        assert!((mean - r.best.mean_relative_error_pct).abs() < 1e-9, "{mean}");
    }

    #[test]
    fn fig6_is_the_momentary_error_over_the_excitation_window() {
        let r = result();
        let [s] = fig6_series(r).try_into().expect("one series");
        let n = samples_up_to(r.pulse_duration, r.config.sample_interval);
        assert_eq!(s.x.len(), n - 1);
        assert!(s.x.iter().all(|&t| t > 0.0 && t <= r.pulse_duration + 1e-12));
        for (k, (&t, &y)) in s.x.iter().zip(&s.y).enumerate() {
            assert_eq!(t, r.reference.times()[k + 1]);
            assert_eq!(Some(y), r.momentary_error_pct[k + 1]);
        }
        let mean = s.y.iter().sum::<f64>() / s.y.len() as f64;
        assert!((mean - r.excitation_window_error_pct).abs() < 1e-9, "{mean}");
    }

    #[test]
    fn error_curve_is_the_family_sorted_by_amplitude_with_the_refined_minimum() {
        // Shuffle the family to check the sorting.
        let mut r = result().clone();
        r.family.reverse();
        r.family.swap(0, 2);
        let series = error_vs_amplitude_series(&r);
        let family = series.iter().find(|s| s.role == Role::Family).expect("family");
        let mut expected: Vec<(f64, f64)> = r
            .family
            .iter()
            .map(|m| (m.amplitude, m.mean_relative_error_pct))
            .collect();
        expected.sort_by(|a, b| a.0.total_cmp(&b.0));
        assert_eq!(family.x, expected.iter().map(|p| p.0).collect::<Vec<_>>());
        assert_eq!(family.y, expected.iter().map(|p| p.1).collect::<Vec<_>>());
        assert!(family.x.windows(2).all(|w| w[0] <= w[1]));

        let min = series.iter().find(|s| s.role == Role::RefinedMinimum).expect("minimum");
        assert_eq!(min.x, vec![r.best.amplitude]);
        assert_eq!(min.y, vec![r.best.mean_relative_error_pct]);
        assert!(family.y.iter().all(|&e| e >= r.best.mean_relative_error_pct));

        let paper = series.iter().find(|s| s.role == Role::Paper).expect("paper");
        assert_eq!(paper.x, PAPER_AMPLITUDES.to_vec());
        assert_eq!(paper.y, paper_figures::TABLE1_ERROR_PCT.to_vec());
    }

    #[test]
    fn paper_figures_have_units_and_data() {
        let figs = paper_figures(result(), &choice());
        let stems: Vec<&str> = figs.iter().map(|f| f.stem.as_str()).collect();
        assert_eq!(
            stems,
            [
                "fig4a_torques",
                "fig4b_angles_deg",
                "fig4b_angles_normalised",
                "fig5_error_window",
                "fig6_error_excitation",
                "table1_error_vs_amplitude"
            ]
        );
        for f in &figs {
            assert!(f.x_label.contains('['), "{}", f.x_label);
            for p in &f.panels {
                assert!(p.y_label.contains('['), "{}", p.y_label);
                assert!(p.series.iter().all(|s| s.x.len() == s.y.len() && !s.x.is_empty()));
            }
        }
        assert!(
            figs[0].caption.contains("family members 0, 2, 3 "),
            "{}",
            figs[0].caption
        );
        assert!(figs[2].caption.contains("5 τ_HWA"));
    }

    #[test]
    fn figures_render_as_svg_and_png() {
        let fig = &paper_figures(result(), &choice())[5];
        let svg = crate::plot::render_svg(fig).expect("svg");
        assert!(svg.contains("<svg") && svg.contains("mean relative error"));
        let png = crate::plot::render_png(fig).expect("png");
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    }
}
