//! Fuzz target: a parameter file as `steerfeel --params FILE` reads it
//! (`Parameters::from_toml_str`), then what a user does next, kept cheap: print it back
//! (`steerfeel params`), build the three models, evaluate them at rest, simulate 10 ms of each
//! under the paper's pulse with the default solver.
//!
//! `predict_scaling` (what `steerfeel scaling predict` and `paper --no-family` run next) is left
//! out: its work grows with the HWA's time constant (0.6 s for a 5 kg m^2 motor inertia, once
//! 17 s before the reduced models' steps per pass were bounded, see
//! crates/steerfeel/tests/data/fuzz/predict_scaling_slow.toml), far more than this reader's.
//!
//! Never panics on its own account except where an invariant of the reader is broken:
//! every value read is one its key admits, the documented file parses back to the same set, and
//! at rest with no input nothing moves (the models are odd, so the rest derivative is exactly
//! zero unless a term overflows, which must show as a non-finite number, never a finite lie).
#![no_main]

use libfuzzer_sys::fuzz_target;
use steerfeel::{
    simulate, Eps, EpsPorts, Hwa, HwaPorts, Inputs, Parameters, Rwa, RwaPorts, Sampling, Signal, SolverConfig, System,
};

/// 10 ms sampled every millisecond: eleven samples, a bounded amount of work.
const TEN_MS: Sampling = Sampling {
    t_end: 0.01,
    interval: 1e-3,
};

/// `rhs` at rest with zero input is exactly zero, or not finite at all.
fn check_rest<S: System<N>, const N: usize>(system: &S, zero: S::Input) {
    let mut dx = [f64::NAN; N];
    system.rhs(0.0, &[0.0; N], &zero, &mut dx);
    if dx.iter().all(|v| v.is_finite()) {
        assert!(dx.iter().all(|&v| v == 0.0), "{} moves at rest: {dx:?}", system.name());
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(params) = Parameters::from_toml_str(text, "fuzz.toml") else {
        return;
    };
    for (path, value, spec) in params.entries() {
        assert!(spec.constraint.admits(value), "{path} = {value} was accepted");
    }
    let written = params.to_documented_toml();
    let back = Parameters::from_toml_str(&written, "written.toml")
        .unwrap_or_else(|e| panic!("the documented file does not parse back: {e}\n{written}"));
    assert_eq!(back, params, "the documented file parses back to another set");

    let (eps, hwa, rwa) = (Eps::new(*params.eps()), Hwa::new(*params.hwa()), Rwa::new(*params.rwa()));
    check_rest(&eps, EpsPorts::default());
    check_rest(&hwa, HwaPorts::default());
    check_rest(&rwa, RwaPorts::default());

    let pulse = Inputs::motor(Signal::pulse(
        params.excitation().reference_amplitude,
        params.excitation().duration,
    ));
    let solver = SolverConfig::DEFAULT;
    for trajectory in [
        simulate(&eps, &pulse, solver, TEN_MS),
        simulate(&hwa, &pulse, solver, TEN_MS),
        simulate(&rwa, &pulse, solver, TEN_MS),
    ]
    .into_iter()
    .flatten()
    {
        // "No NaN reaches a result": a run that returns has finite samples only.
        for k in 0..trajectory.len() {
            assert!(trajectory.row(k).iter().all(|v| v.is_finite()), "sample {k} not finite");
        }
    }
});
