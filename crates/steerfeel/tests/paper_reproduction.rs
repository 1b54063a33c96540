//! The calibrated default parameter set (params/paper.toml) against the paper's published
//! results, within the tolerances the calibration met (README, "Reproducing the paper").
//! A change of the models, the metric or the defaults that loses the match fails here.

mod common;

use common::{check, Expect};
use steerfeel::{paper_figures as paper, run_experiment, ExperimentConfig, NoProgress, Parameters, PAPER_AMPLITUDES};

/// Tolerance of each Table 1 row from index 2 on [percentage points]: what the calibration met,
/// rounded up. Rows 8 to 10 (near the optimum) and row 2 (just above a breakaway the paper's
/// model seems to have) are out of reach of the model within the literature ranges (README).
const ROW_TOLERANCE: [(usize, f64, &str); 11] = [
    (
        2,
        3.8,
        "below a breakaway threshold the paper shows and the tanh law has not",
    ),
    (3, 1.6, "linear part of the curve, 1.4-1.6 points above the paper"),
    (4, 1.6, "linear part"),
    (5, 1.6, "linear part"),
    (6, 1.6, "linear part"),
    (7, 1.6, "linear part"),
    (8, 3.1, "near the optimum: bounded by the EPS/HWA inertia ratio"),
    (9, 3.1, "near the optimum"),
    (10, 3.1, "near the optimum"),
    (11, 0.3, "right branch"),
    (12, 1.0, "right branch"),
];

#[test]
fn calibrated_default_reproduces_the_paper_within_the_tolerances_met() {
    let r = run_experiment(&Parameters::embedded(), &ExperimentConfig::default(), &NoProgress).unwrap();
    assert_eq!(r.family.len(), PAPER_AMPLITUDES.len());
    assert_eq!(
        r.family[0].mean_relative_error_pct, 100.0,
        "no torque: exactly 100 % off (paper 96.688)"
    );
    for (index, tol, why) in ROW_TOLERANCE {
        check(
            r.family[index].mean_relative_error_pct,
            &Expect {
                name: "Table 1 row",
                want: paper::TABLE1_ERROR_PCT[index],
                tol,
                why,
            },
        );
    }
    check(
        r.tau_hwa,
        &Expect {
            name: "tau_HWA",
            want: paper::TAU_HWA,
            tol: 0.001 * paper::TAU_HWA,
            why: "fitted to 0.1 %",
        },
    );
    check(
        r.best.amplitude,
        &Expect {
            name: "best amplitude",
            want: paper::BEST_AMPLITUDE,
            tol: 0.009 * paper::BEST_AMPLITUDE,
            why: "0.84 % below the paper, traded against the rows",
        },
    );
    check(
        r.scaling_coefficient,
        &Expect {
            name: "s_EPS2HWA",
            want: paper::SCALING_COEFFICIENT,
            tol: 0.009 * paper::SCALING_COEFFICIENT,
            why: "Eq. 5.1, follows the best amplitude",
        },
    );
    check(
        r.best.mean_relative_error_pct,
        &Expect {
            name: "best error",
            want: paper::BEST_ERROR_PCT,
            tol: 3.1,
            why: "bounded like rows 8-10",
        },
    );
    check(
        r.excitation_window_error_pct,
        &Expect {
            name: "excitation-window error",
            want: paper::EXCITATION_WINDOW_ERROR_PCT,
            tol: 5.5,
            why: "bounded by 1 - s (m_r C_f r_p / J_HWA) during the pulse",
        },
    );
}
