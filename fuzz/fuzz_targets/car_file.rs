//! Fuzz target: a car file as `steerfeel feel --car FILE` reads it
//! (`car_params_from_toml_str`), then what a user does next, kept cheap: print it back
//! (`steerfeel params --car`), build both cars on the default steering set and run 20 ms of the
//! weave's start on each (the SBW car through its loop: controllers, bus and all).
//!
//! Never panics on its own account except where an invariant of the reader is broken: every
//! value read is one its key admits, the documented file parses back to the same set, and a run
//! that returns has finite samples only ("no NaN reaches a result").
#![no_main]

use libfuzzer_sys::fuzz_target;
use steerfeel::feel::{run_eps_car, run_sbw_car, Manoeuvre, ManoeuvrePlan, SbwOptions};
use steerfeel::{car_params_from_toml_str, car_params_toml, CarParams, Parameters, SolverConfig};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(car) = car_params_from_toml_str(text, "fuzz.toml") else {
        return;
    };
    for table in CarParams::TABLES {
        let section = car.section(table).expect("own table");
        for f in section.fields() {
            let v = section.get(f.key).expect("own key");
            assert!(f.constraint.admits(v), "{table}.{} = {v} was accepted", f.key);
        }
    }
    let written = car_params_toml(&car);
    let back = car_params_from_toml_str(&written, "written.toml")
        .unwrap_or_else(|e| panic!("the documented file does not parse back: {e}\n{written}"));
    assert_eq!(back, car, "the documented file parses back to another set");

    let params = Parameters::embedded();
    let Ok(mut plan) = ManoeuvrePlan::new(Manoeuvre::Weave, params.eps(), &car) else {
        return;
    };
    plan.duration = 0.02;
    plan.window = (0.0, 0.02);
    if let Ok(h) = run_eps_car(&params, &car, &plan, SolverConfig::DEFAULT) {
        for (name, column) in h.columns() {
            assert!(column.iter().all(|v| v.is_finite()), "EPS car: {name} not finite");
        }
    }
    if let Ok((h, _)) = run_sbw_car(&params, &car, &plan, &SbwOptions::default()) {
        for (name, column) in h.columns() {
            assert!(column.iter().all(|v| v.is_finite()), "SBW car: {name} not finite");
        }
    }
});
