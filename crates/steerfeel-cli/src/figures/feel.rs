//! The figures of `steerfeel feel`: steering wheel torque against steering wheel angle and
//! against lateral acceleration over the analysed window (EPS and SBW overlaid), the time
//! histories of both cars, and with a sweep the |difference| of the main figures against the
//! bus latency, the latencies where the loop lost stability marked.

use steerfeel::feel::{
    comparison_rows, CarHistory, FeelReport, Manoeuvre, SbwComparison, StabilityMap, MARKED_DIFFERENCE_PCT,
};

use super::{Figure, Panel, Role, Series, XAxis};

/// Steering wheel torque against steering wheel angle.
pub const TORQUE_ANGLE: &str = "torque_angle";
/// Steering wheel torque against lateral acceleration (not at standstill).
pub const TORQUE_LATERAL_ACCELERATION: &str = "torque_lateral_acceleration";
/// The time histories.
pub const TIME_HISTORIES: &str = "time_histories";
/// The latency sweep.
pub const LATENCY_SWEEP: &str = "latency_sweep";
/// The stability map.
pub const STABILITY_MAP: &str = "stability_map";

/// Most points drawn of a series: a history longer than this is drawn every n-th sample (at
/// 1 kHz over 20 s, every 5th: 200 Hz, forty points per period of the 7.4 Hz column mode).
const MAX_POINTS: usize = 4000;

/// The stems of the figures of `manoeuvre`, in the order [`feel_figures`] makes them.
pub fn stems(manoeuvre: Manoeuvre, sweep: bool) -> Vec<&'static str> {
    let mut out = vec![TORQUE_ANGLE];
    if manoeuvre != Manoeuvre::Parking {
        out.push(TORQUE_LATERAL_ACCELERATION);
    }
    out.push(TIME_HISTORIES);
    if sweep {
        out.push(LATENCY_SWEEP);
    }
    out
}

/// The sample indices drawn of `h` within `[start, end]` s: every n-th, at most about
/// [`MAX_POINTS`], the last one included.
fn drawn(h: &CarHistory, (start, end): (f64, f64)) -> Vec<usize> {
    let inside: Vec<usize> = (0..h.time.len())
        .filter(|&k| h.time[k] >= start && h.time[k] <= end)
        .collect();
    let stride = inside.len().div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<usize> = inside.iter().copied().step_by(stride).collect();
    if let (Some(&last), Some(&kept)) = (inside.last(), out.last()) {
        if last != kept {
            out.push(last);
        }
    }
    out
}

/// `y` against `x` of `h` at the samples `at`, each scaled.
fn series(label: &str, role: Role, at: &[usize], (x, fx): (&[f64], f64), (y, fy): (&[f64], f64)) -> Series {
    Series {
        label: label.into(),
        role,
        x: at
            .iter()
            .filter(|&&k| k < x.len().min(y.len()))
            .map(|&k| x[k] * fx)
            .collect(),
        y: at
            .iter()
            .filter(|&&k| k < x.len().min(y.len()))
            .map(|&k| y[k] * fy)
            .collect(),
    }
}

const EPS: Role = Role::Reference;
const SBW: Role = Role::Member(1);
const TARGET: Role = Role::Best;
const DEG: f64 = 180.0 / std::f64::consts::PI;

/// The manoeuvre, the strategy and the latency, for titles.
fn setting(r: &FeelReport) -> String {
    format!(
        "{}, {}, {} ms",
        r.manoeuvre,
        r.strategy,
        steerfeel::Num(r.sbw.latency * 1e3)
    )
}

/// The SBW curve's label: `SBW`, or when its loop lost stability, `SBW (unstable from t s)`.
fn sbw_label(r: &FeelReport) -> String {
    match (r.sbw.stability.stable, r.sbw.stability.time) {
        (false, Some(t)) => format!("SBW (unstable from {t:.2} s)"),
        _ => "SBW".into(),
    }
}

/// Steering wheel torque against `x` (angle or lateral acceleration) over the window.
fn loop_figure(r: &FeelReport, stem: &str, what: &str, x_label: &str, x: fn(&CarHistory) -> (&[f64], f64)) -> Figure {
    let window = (r.window[0], r.window[1]);
    let eps = &r.eps_history;
    let sbw = &r.sbw.history;
    Figure {
        stem: stem.into(),
        title: format!("Torque against {what} ({})", setting(r)),
        caption: format!(
            "The driver's steering wheel torque [N m] against {what} over the analysed window [{}, {}] s, the EPS car (green) and the SBW car (red) overlaid.",
            r.window[0], r.window[1]
        ),
        x_label: x_label.into(),
        x_axis: XAxis::Linear,
        panels: vec![Panel {
            y_label: "steering wheel torque [N m]".into(),
            series: vec![
                series("EPS", EPS, &drawn(eps, window), x(eps), (&eps.steering_wheel_torque, 1.0)),
                series(&sbw_label(r), SBW, &drawn(sbw, window), x(sbw), (&sbw.steering_wheel_torque, 1.0)),
            ],
            y_from_zero: false,
        }],
    }
}

/// Steering wheel angle, torque, lateral acceleration (not at standstill) and rack position
/// over the whole run.
fn time_histories(r: &FeelReport, manoeuvre: Manoeuvre) -> Figure {
    let eps = &r.eps_history;
    let sbw = &r.sbw.history;
    let all = (f64::NEG_INFINITY, f64::INFINITY);
    let (at_eps, at_sbw) = (drawn(eps, all), drawn(sbw, all));
    let sbw_label = sbw_label(r);
    let pair = |y_label: &str, pick: fn(&CarHistory) -> &[f64], factor: f64| Panel {
        y_label: y_label.into(),
        series: vec![
            series("EPS", EPS, &at_eps, (&eps.time, 1.0), (pick(eps), factor)),
            series(&sbw_label, SBW, &at_sbw, (&sbw.time, 1.0), (pick(sbw), factor)),
        ],
        y_from_zero: false,
    };
    let mut angle = pair("steering wheel angle [deg]", |h| &h.steering_wheel_angle, DEG);
    angle.series.insert(
        0,
        series(
            "driver's target",
            TARGET,
            &at_eps,
            (&eps.time, 1.0),
            (&eps.target_angle, DEG),
        ),
    );
    let mut panels = vec![
        angle,
        pair("steering wheel torque [N m]", |h| &h.steering_wheel_torque, 1.0),
    ];
    if manoeuvre != Manoeuvre::Parking {
        panels.push(pair("lateral acceleration [m/s^2]", |h| &h.lateral_acceleration, 1.0));
    }
    let mut rack = pair("rack position [mm]", |h| &h.rack_position, 1e3);
    rack.series.push(series(
        "SBW rack target",
        TARGET,
        &at_sbw,
        (&sbw.time, 1.0),
        (&sbw.rack_target, 1e3),
    ));
    panels.push(rack);
    Figure {
        stem: TIME_HISTORIES.into(),
        title: format!("EPS and SBW over time ({})", setting(r)),
        caption: format!(
            "Steering wheel angle (with the driver's target), steering wheel torque, {}rack position (with the RWA's rack target) of the EPS car and the SBW car against time.",
            if manoeuvre == Manoeuvre::Parking {
                ""
            } else {
                "lateral acceleration, "
            }
        ),
        x_label: "t [s]".into(),
        x_axis: XAxis::Linear,
        panels,
    }
}

/// The weave figures drawn against latency (eight of the thirteen: the dead band follows the
/// torque at 0 g, the friction torque is half the torque hysteresis, the peak angle is the
/// target's).
const SWEPT_WEAVE_FIGURES: [&str; 8] = [
    "torque_at_0g",
    "torque_gradient_0g",
    "torque_gradient_01g",
    "lateral_acceleration_at_0nm",
    "steering_stiffness",
    "torque_hysteresis",
    "angle_hysteresis",
    "peak_steering_wheel_torque",
];

/// Markers at 0 for the latencies [ms] where the loop lost stability (none when it never did).
fn unstable_markers(latencies_ms: Vec<f64>) -> Option<Series> {
    (!latencies_ms.is_empty()).then(|| Series {
        label: "loop unstable (no figures)".into(),
        role: Role::Unstable,
        y: vec![0.0; latencies_ms.len()],
        x: latencies_ms,
    })
}

/// |difference| of the main figures against latency (each line broken where a latency gave no
/// figure), a line at 10 %, and the unstable latencies marked on the axis.
fn sweep_figure(r: &FeelReport, sweep: &[SbwComparison]) -> Figure {
    let names: Vec<&'static str> = comparison_rows(&r.eps, &r.sbw)
        .iter()
        .map(|row| row.name)
        .filter(|name| r.manoeuvre != Manoeuvre::Weave.name() || SWEPT_WEAVE_FIGURES.contains(name))
        .collect();
    let latencies_ms: Vec<f64> = sweep.iter().map(|c| c.latency * 1e3).collect();
    let mut series: Vec<Series> = names
        .iter()
        .enumerate()
        .map(|(i, &name)| {
            let y: Vec<f64> = sweep
                .iter()
                .map(|c| {
                    let row = comparison_rows(&r.eps, c).into_iter().find(|row| row.name == name);
                    row.and_then(|row| row.difference).map_or(f64::NAN, f64::abs)
                })
                .collect();
            let x = latencies_ms.clone();
            Series {
                label: name.into(),
                role: Role::Curve(i),
                x,
                y,
            }
        })
        .filter(|s| s.y.iter().any(|v| v.is_finite()))
        .collect();
    let first = latencies_ms.first().copied().unwrap_or(0.0);
    let last = latencies_ms.last().copied().unwrap_or(1.0);
    series.push(Series {
        label: format!("{MARKED_DIFFERENCE_PCT} %"),
        role: Role::Best,
        x: vec![first, last],
        y: vec![MARKED_DIFFERENCE_PCT; 2],
    });
    let unstable: Vec<f64> = sweep
        .iter()
        .zip(&latencies_ms)
        .filter(|(c, _)| !c.stability.stable)
        .map(|(_, &ms)| ms)
        .collect();
    series.extend(unstable_markers(unstable));
    Figure {
        stem: LATENCY_SWEEP.into(),
        title: format!(
            "SBW against EPS over the bus latency ({}, HWA {})",
            r.manoeuvre, r.strategy
        ),
        caption: "|100 (SBW - EPS) / EPS| of the main figures against the bus latency [ms]; the latencies where the SBW loop lost stability are marked at 0 (no figures there).".into(),
        x_label: "bus latency [ms]".into(),
        x_axis: XAxis::Linear,
        panels: vec![Panel {
            y_label: "|difference| [%]".into(),
            series,
            y_from_zero: true,
        }],
    }
}

/// The just-noticeable difference of steering force [%]: the second line of the map.
const NOTICEABLE_DIFFERENCE_PCT: f64 = 15.0;

/// The stability map: one panel per speed, in each the largest |difference| against the bus
/// latency, one line per frame loss (broken where the loop lost stability), the 10 % and 15 %
/// lines, and the unstable cells marked at 0.
pub fn map_figure(map: &StabilityMap) -> Figure {
    let mut speeds: Vec<f64> = Vec::new();
    let mut losses: Vec<f64> = Vec::new();
    for c in &map.cells {
        if !speeds.contains(&c.speed) {
            speeds.push(c.speed);
        }
        if !losses.contains(&c.frame_loss) {
            losses.push(c.frame_loss);
        }
    }
    let latencies_ms: Vec<f64> = map
        .cells
        .iter()
        .filter(|c| c.speed == speeds[0] && c.frame_loss == losses[0])
        .map(|c| c.latency * 1e3)
        .collect();
    let (first, last) = (
        latencies_ms.first().copied().unwrap_or(0.0),
        latencies_ms.last().copied().unwrap_or(1.0),
    );
    let panels = speeds
        .iter()
        .map(|&speed| {
            let at_speed: Vec<_> = map.cells.iter().filter(|c| c.speed == speed).collect();
            let mut series: Vec<Series> = losses
                .iter()
                .enumerate()
                .map(|(i, &loss)| {
                    let cells: Vec<_> = at_speed.iter().filter(|c| c.frame_loss == loss).collect();
                    Series {
                        label: format!("frame loss {} %", steerfeel::Num(loss * 100.0)),
                        role: Role::Curve(i),
                        x: cells.iter().map(|c| c.latency * 1e3).collect(),
                        y: cells
                            .iter()
                            .map(|c| c.largest_difference_pct.filter(|_| c.stable).map_or(f64::NAN, f64::abs))
                            .collect(),
                    }
                })
                .collect();
            for (limit, role) in [
                (MARKED_DIFFERENCE_PCT, Role::Best),
                (NOTICEABLE_DIFFERENCE_PCT, Role::Reference),
            ] {
                series.push(Series {
                    label: format!("{} %", steerfeel::Num(limit)),
                    role,
                    x: vec![first, last],
                    y: vec![limit; 2],
                });
            }
            let unstable: Vec<f64> = at_speed.iter().filter(|c| !c.stable).map(|c| c.latency * 1e3).collect();
            series.extend(unstable_markers(unstable));
            Panel {
                y_label: format!("{} km/h: |difference| [%]", steerfeel::Num(speed * 3.6)),
                series,
                y_from_zero: true,
            }
        })
        .collect();
    Figure {
        stem: STABILITY_MAP.into(),
        title: format!("SBW stability map ({}, HWA {})", map.manoeuvre, map.strategy),
        caption: "Per vehicle speed (one panel each), the largest |100 (SBW - EPS) / EPS| of the weave's figures against the bus latency [ms], one line per frame loss; 10 % and 15 % (about the just-noticeable difference of steering force) drawn; the cells where the SBW loop lost stability marked at 0.".into(),
        x_label: "bus latency [ms]".into(),
        x_axis: XAxis::Linear,
        panels,
    }
}

/// The figures of a report (and its sweep), in the order of [`stems`].
pub fn feel_figures(r: &FeelReport, sweep: Option<&[SbwComparison]>) -> Vec<Figure> {
    let manoeuvre = Manoeuvre::ALL
        .into_iter()
        .find(|m| m.name() == r.manoeuvre)
        .unwrap_or(Manoeuvre::Weave);
    let mut out = vec![loop_figure(
        r,
        TORQUE_ANGLE,
        "steering wheel angle",
        "steering wheel angle [deg]",
        |h| (h.steering_wheel_angle.as_slice(), DEG),
    )];
    if manoeuvre != Manoeuvre::Parking {
        out.push(loop_figure(
            r,
            TORQUE_LATERAL_ACCELERATION,
            "lateral acceleration",
            "lateral acceleration [m/s^2]",
            |h| (h.lateral_acceleration.as_slice(), 1.0),
        ));
    }
    out.push(time_histories(r, manoeuvre));
    if let Some(s) = sweep {
        out.push(sweep_figure(r, s));
    }
    out
}
