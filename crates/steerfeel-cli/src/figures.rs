//! The data behind each figure (paper Figs. 4a, 4b, 5, 6, Table 1 as a curve, `simulate --plot`),
//! as plain series computed from the results, kept apart from the drawing in [`crate::plot`].

use anyhow::Result;
use steerfeel::metric::samples_up_to;
use steerfeel::{paper_figures, Eps, ExperimentResult, FamilyMember, Hwa, Signal, Trajectory, PAPER_AMPLITUDES};

use crate::BadInput;

/// The family members drawn in Figs. 4a and 4b when `--members` is not given (as in the paper).
pub const DEFAULT_MEMBERS: [usize; 3] = [0, 8, 11];

/// What a series stands for; the drawing picks its colour and line or marker from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The EPS reference (stage a).
    Reference,
    /// The `n`-th chosen family member (0 = first of `--members`).
    Member(usize),
    /// The refined best member.
    Best,
    /// A momentary error trace.
    Error,
    /// steerfeel's family errors against amplitude (line with markers).
    Family,
    /// The paper's published values (markers only).
    Paper,
    /// The refined minimum (one large marker).
    RefinedMinimum,
}

/// One curve or set of markers: `y[k]` against `x[k]`, in the plotted units.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// What it stands for.
    pub role: Role,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
}

/// One set of axes (the legend goes in the corner where it hides the fewest points).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Y axis label, with its unit.
    pub y_label: String,
    /// The series, drawn in order.
    pub series: Vec<Series>,
    /// Force the y axis to include 0.
    pub y_from_zero: bool,
}

/// A figure: a title, one shared x axis label and one or more panels stacked vertically.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name without extension, e.g. `fig4a_torques`.
    pub stem: String,
    /// Title drawn above the plot.
    pub title: String,
    /// Caption for the report (what is drawn, units, normalisation).
    pub caption: String,
    /// X axis label, with its unit.
    pub x_label: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// The family members to draw in Figs. 4a and 4b, by index into the family.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemberChoice {
    /// Indices into [`ExperimentResult::family`], in legend order.
    pub indices: Vec<usize>,
}

impl MemberChoice {
    /// The choice from `--members` (checked against the family size), or the paper's 0, 8, 11,
    /// keeping only those the family has.
    pub fn new(requested: Option<&[usize]>, family_size: usize) -> Result<Self> {
        let indices = match requested {
            Some(r) => {
                if let Some(bad) = r.iter().find(|&&i| i >= family_size) {
                    return Err(BadInput(format!(
                        "--members {bad}: the family has {family_size} members (indices 0 to {})",
                        family_size.saturating_sub(1)
                    ))
                    .into());
                }
                r.to_vec()
            }
            None => DEFAULT_MEMBERS.iter().copied().filter(|&i| i < family_size).collect(),
        };
        Ok(Self { indices })
    }

    /// The chosen members followed by the refined best.
    fn members<'r>(&self, r: &'r ExperimentResult) -> Vec<(Role, &'r FamilyMember)> {
        self.indices
            .iter()
            .enumerate()
            .map(|(n, &i)| (Role::Member(n), &r.family[i]))
            .chain(std::iter::once((Role::Best, &r.best)))
            .collect()
    }
}

fn member_label(m: &FamilyMember, role: Role) -> String {
    match role {
        Role::Best => format!("HWA, refined best, A = {:.4} N m", m.amplitude),
        _ => format!("HWA, j = {}, A = {:.4} N m", m.index, m.amplitude),
    }
}

/// Number of samples of `r` from t = 0 up to `t_end` (inclusive), at most the whole trajectory.
fn samples(r: &ExperimentResult, t_end: f64) -> usize {
    samples_up_to(t_end, r.config.sample_interval).min(r.reference.len())
}

/// The time span of Fig. 4a [s]: four pulse durations (the torques are zero afterwards).
pub fn fig4a_t_end(r: &ExperimentResult) -> f64 {
    4.0 * r.pulse_duration
}

/// Fig. 4a: the EPS reference torque T_em(t) and the HWA torques T_em'(t) of the chosen members
/// and the refined best [N m], over [0, [`fig4a_t_end`]].
pub fn fig4a_series(r: &ExperimentResult, choice: &MemberChoice) -> Vec<Series> {
    let n = samples(r, fig4a_t_end(r));
    let t = &r.reference.times()[..n];
    let pulse = |amplitude: f64| {
        let s = Signal::pulse(amplitude, r.pulse_duration);
        t.iter().map(|&t| s.value(t)).collect::<Vec<_>>()
    };
    std::iter::once(Series {
        label: format!("EPS reference T_em, T_max = {:.4} N m", r.reference_amplitude),
        role: Role::Reference,
        x: t.to_vec(),
        y: pulse(r.reference_amplitude),
    })
    .chain(choice.members(r).into_iter().map(|(role, m)| Series {
        label: member_label(m, role),
        role,
        x: t.to_vec(),
        y: pulse(m.amplitude),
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
    .chain(choice.members(r).into_iter().map(|(role, m)| Series {
        label: member_label(m, role),
        role,
        x: t.to_vec(),
        y: convert(m.trajectory.column(Hwa::STEERING_WHEEL_ANGLE)),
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
    let mut family: Vec<&FamilyMember> = r.family.iter().collect();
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

/// The figures of `steerfeel paper --out`, in report order.
pub fn paper_figures(r: &ExperimentResult, choice: &MemberChoice) -> Vec<Figure> {
    let time = "t [s]".to_string();
    let window = format!("[0, 5 τ_HWA] = [0, {:.3} s]", r.window_end);
    let norm = normaliser(r);
    vec![
        Figure {
            stem: "fig4a_torques".into(),
            title: "Fig. 4a  Driving torques T_em (EPS) and T_em′ (HWA)".into(),
            caption: format!(
                "Fig. 4a. The EPS reference driving torque T_em(t) (pulse of {:.4} N m for τ = {} s, Eq. 4.5) \
                 and the HWA driving torques T_em′(t) of family members {} and of the refined best (Eq. 4.6), \
                 over [0, 4 τ] = [0, {:.3} s]; all are zero afterwards.",
                r.reference_amplitude,
                r.pulse_duration,
                join(&choice.indices),
                fig4a_t_end(r)
            ),
            x_label: time.clone(),
            panels: vec![Panel {
                y_label: "driving torque [N m]".into(),
                series: fig4a_series(r, choice),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: "fig4b_angles_deg".into(),
            title: "Fig. 4b  Steering wheel angles θ_sw (EPS) and θ_sw′ (HWA)".into(),
            caption: format!(
                "Fig. 4b (raw). Steering wheel angle of the EPS under the reference torque and of the HWA \
                 members {} and the refined best, in degrees, over {window}.",
                join(&choice.indices)
            ),
            x_label: time.clone(),
            panels: vec![Panel {
                y_label: "steering wheel angle [deg]".into(),
                series: fig4b_series(r, choice, AngleScale::Degrees),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: "fig4b_angles_normalised".into(),
            title: "Fig. 4b  Steering wheel angles, normalised".into(),
            caption: format!(
                "Fig. 4b (normalised, as in the paper). The same angles, each divided by the EPS reference \
                 angle at t = 5 τ_HWA = {:.3} s, θ_sw(5 τ_HWA) = {:.4} deg: the reference ends at 1.",
                r.window_end,
                norm.to_degrees()
            ),
            x_label: time.clone(),
            panels: vec![Panel {
                y_label: "θ / θ_sw,EPS(5 τ_HWA) [-]".into(),
                series: fig4b_series(r, choice, AngleScale::Normalised),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: "fig5_error_window".into(),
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
            panels: vec![Panel {
                y_label: "momentary relative error [%]".into(),
                series: fig5_series(r),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: "fig6_error_excitation".into(),
            title: "Fig. 6  Momentary relative error during the excitation".into(),
            caption: format!(
                "Fig. 6. The same error over the excitation window [0, τ] = [0, {} s]; its mean is {:.1} % \
                 (paper: {} %).",
                r.pulse_duration,
                r.excitation_window_error_pct,
                paper_figures::EXCITATION_WINDOW_ERROR_PCT
            ),
            x_label: time,
            panels: vec![Panel {
                y_label: "momentary relative error [%]".into(),
                series: fig6_series(r),
                y_from_zero: true,
            }],
        },
        Figure {
            stem: "table1_error_vs_amplitude".into(),
            title: "Table 1  Mean relative error against HWA amplitude".into(),
            caption: format!(
                "Table 1 as a curve. Mean relative error of θ_sw′ (Eq. 4.4) over {window} for each family \
                 amplitude (line), the paper's Table 1 (markers) and the refined minimum (black dot)."
            ),
            x_label: "HWA pulse amplitude A [N m]".into(),
            panels: vec![Panel {
                y_label: "mean relative error [%]".into(),
                series: error_vs_amplitude_series(r),
                y_from_zero: true,
            }],
        },
    ]
}

fn join(indices: &[usize]) -> String {
    let v: Vec<String> = indices.iter().map(|i| i.to_string()).collect();
    if v.is_empty() {
        "(none)".to_string()
    } else {
        v.join(", ")
    }
}

/// The plotted unit of a position variable: angles (`theta_*`) in degrees, the rack (`x_r`) in mm.
pub fn position_unit(name: &str) -> (&'static str, f64) {
    if name.starts_with("theta") {
        ("deg", 180.0 / std::f64::consts::PI)
    } else {
        ("mm", 1000.0)
    }
}

/// `simulate --plot`: one panel per position variable (the first half of the state) against time.
pub fn trajectory_figure(trajectory: &Trajectory, title: &str) -> Figure {
    let n_pos = trajectory.width() / 2;
    let panels = (0..n_pos)
        .map(|i| {
            let name = trajectory.names()[i];
            let (unit, factor) = position_unit(name);
            Panel {
                y_label: format!("{name} [{unit}]"),
                series: vec![Series {
                    label: name.to_string(),
                    role: Role::Member(i),
                    x: trajectory.times().to_vec(),
                    y: trajectory.column(i).iter().map(|v| v * factor).collect(),
                }],
                y_from_zero: false,
            }
        })
        .collect();
    Figure {
        stem: "trajectory".into(),
        title: title.to_string(),
        caption: format!("Positions of {title} against time."),
        x_label: "t [s]".into(),
        panels,
    }
}
