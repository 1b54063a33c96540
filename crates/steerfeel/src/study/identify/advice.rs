//! The plain warnings of an identification: parameters the data cannot tell apart or determine,
//! with the experiment that would, and columns the model does not explain.

use super::{ColumnFit, ParameterEstimate, CORRELATION_WARNING};

/// What moves a parameter's effect into view, by what it is: the part of the bench log that
/// excites it.
fn excites(path: &str) -> &'static str {
    let key = path.rsplit('.').next().unwrap_or(path);
    let section = path.split('.').nth(1).unwrap_or("");
    match (section, key) {
        ("motor", "shaft_stiffness" | "shaft_damping") | ("worm", "inertia") => {
            "the motor shaft's mode (sqrt(k_ms / J_wg), near 850 Hz for the paper's set): log the motor \
             encoder faster than 2 kHz with a chirp up to it, or hold the column so the shaft twists"
        }
        ("torsion_bar", _) => {
            "the torsion bar's mode (near 9 Hz for the paper's set): a chirp through it with the torsion bar \
             torque logged, or a log with the steering wheel held"
        }
        (_, "inertia") => {
            "accelerations: torque steps and a chirp up to the torsion bar's mode, with the angle on each \
             side of the torsion bar logged (theta_sw and theta_em)"
        }
        (_, "damping") => {
            "velocities: a long constant torque or a slow sine and the free decay after it, with the angle \
             on each side of the torsion bar logged (theta_sw and theta_em)"
        }
        (_, "stiffness") => "the deflection of this spring: a log of the angles on both of its ends",
        _ => "a log in which this parameter changes the measured columns (a different input or sensor)",
    }
}

/// The warnings for `parameters` with their `correlation` and the `columns` fitted.
pub(super) fn warnings(
    parameters: &[ParameterEstimate],
    correlation: &[Vec<f64>],
    columns: &[ColumnFit],
) -> Vec<String> {
    let mut out = Vec::new();
    for (i, a) in parameters.iter().enumerate() {
        for (j, b) in parameters.iter().enumerate().skip(i + 1) {
            let r = correlation[i][j];
            if r.abs() > CORRELATION_WARNING {
                let (ea, eb) = (excites(&a.path), excites(&b.path));
                let how = if ea == eb {
                    format!(
                        "both need {ea}; to separate them, log them once with the steering wheel free and once held"
                    )
                } else {
                    format!("`{}` needs {ea}; `{}` needs {eb}", a.path, b.path)
                };
                out.push(format!(
                    "`{}` and `{}` cannot be told apart by these logs (correlation {r:.4}): {how}",
                    a.path, b.path
                ));
            }
        }
    }
    for p in parameters {
        let width = p.ci95[1] - p.ci95[0];
        if width > p.estimate || width.is_nan() {
            out.push(format!(
                "`{}` is not determined by these logs (95 % interval [{:.4e}, {:.4e}] is wider than the \
                 estimate {:.4e}): it needs {}",
                p.path,
                p.ci95[0],
                p.ci95[1],
                p.estimate,
                excites(&p.path)
            ));
        }
    }
    for c in columns.iter().filter(|c| c.noise_given) {
        if c.residual_rms > 1.5 * c.noise {
            out.push(format!(
                "column `{}`: residual RMS {:.4e} is {:.1} times its given noise {:.4e}: the model does not \
                 explain it to its noise (a missing effect, a wrong fixed parameter, or a larger noise)",
                c.name,
                c.residual_rms,
                c.residual_rms / c.noise,
                c.noise
            ));
        }
    }
    out
}
