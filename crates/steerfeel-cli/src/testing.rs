//! Test fixtures shared by the unit tests of this binary: one coarse but stable run of the
//! experiment, computed once.

use std::sync::OnceLock;

use steerfeel::{run_experiment, ExperimentConfig, ExperimentResult, NoProgress, Parameters, Rk4, SolverConfig};

use crate::figures::MemberChoice;

/// The experiment on the embedded parameters, RK4 at 5e-5 s, over five amplitudes: 0, 1, the
/// paper's j = 8 (3.2769 N m) and j = 11 (4.0025 N m), and 4.5.
pub fn experiment() -> &'static ExperimentResult {
    static RESULT: OnceLock<ExperimentResult> = OnceLock::new();
    RESULT.get_or_init(|| {
        let config = ExperimentConfig {
            solver: SolverConfig::Rk4(Rk4 { dt: 5e-5 }),
            amplitudes: vec![0.0, 1.0, 3.2769, 4.0025, 4.5],
            ..Default::default()
        };
        run_experiment(&Parameters::embedded(), &config, &NoProgress).expect("the experiment runs")
    })
}

/// Members 0, 2 (3.2769 N m, the paper's j = 8) and 3 (4.0025 N m, the paper's j = 11).
pub fn choice() -> MemberChoice {
    MemberChoice::new(Some(&[0, 2, 3]), experiment().family.len()).expect("in range")
}
