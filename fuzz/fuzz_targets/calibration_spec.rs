//! Fuzz target: a calibration spec as `steerfeel calibrate --spec FILE` reads it
//! (`CalibrationSpec::from_toml_str`), then what `calibrate` looks at first, kept cheap: every
//! free parameter's path in the schema, the solver settings.
//!
//! Never panics on its own account except where an invariant of the reader is broken: a spec
//! that parses has settings a fit can run with (the checks happen when the file is read, before
//! any simulation), and its error messages format.
#![no_main]

use libfuzzer_sys::fuzz_target;
use steerfeel::{CalibrationSpec, Parameters};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let spec = match CalibrationSpec::from_toml_str(text, "fuzz.toml") {
        Ok(spec) => spec,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let s = &spec.settings;
    assert!(s.solver.validate().is_ok(), "solver {} accepted", s.solver);
    assert!(s.sample.is_finite() && s.sample > 0.0, "sample {} accepted", s.sample);
    assert!(
        s.tau_fraction > 0.0 && s.tau_fraction < 1.0,
        "tau_fraction {} accepted",
        s.tau_fraction
    );
    assert!(
        s.amplitudes.iter().all(|a| a.is_finite() && *a >= 0.0),
        "amplitudes {:?} accepted",
        s.amplitudes
    );
    assert!(
        s.tolerance.is_finite() && s.tolerance >= 0.0,
        "tolerance {} accepted",
        s.tolerance
    );
    assert!(
        s.initial_step.is_finite() && s.initial_step > 0.0,
        "initial_step {} accepted",
        s.initial_step
    );
    // What `calibrate` looks up first; its bounds, starts, targets and weights are checked there
    // against the base set before any simulation.
    for p in &spec.parameters {
        if let Ok(field) = Parameters::spec(&p.path) {
            let _ = field.constraint.admits(p.lower) && field.constraint.admits(p.upper);
        }
    }
    let _ = spec.targets.len();
});
