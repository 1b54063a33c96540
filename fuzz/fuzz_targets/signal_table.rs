//! Fuzz target: a signal table as `steerfeel simulate --table/--driver-torque/--rack-force FILE`
//! and a calibration's `input_table` read it (`Table::from_csv_str`, the numeric CSV reader that
//! also reads measured trajectories), then what a run does with it, kept cheap: its values and
//! slopes where the integrator asks for them, its breakpoints, and 10 ms of the EPS under it as
//! motor torque and rack force with the default solver.
//!
//! Invariants of an accepted table: at least one row, finite strictly increasing times, and a
//! finite value and slope at every time (what the steppers evaluate; Rodas4 uses the slope).
#![no_main]

use libfuzzer_sys::fuzz_target;
use steerfeel::{simulate, Eps, Inputs, Parameters, Sampling, Signal, SolverConfig, Table};

/// 10 ms sampled every millisecond: eleven samples, a bounded amount of work.
const TEN_MS: Sampling = Sampling {
    t_end: 0.01,
    interval: 1e-3,
};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let table = match Table::from_csv_str(text, "fuzz.csv") {
        Ok(table) => table,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let (times, values) = (table.times(), table.values());
    assert!(!times.is_empty() && times.len() == values.len());
    assert!(times.iter().chain(values).all(|v| v.is_finite()));
    assert!(times.windows(2).all(|w| w[0] < w[1]), "times not increasing: {times:?}");

    let signal = Signal::Table(table.clone());
    let mut probes = vec![times[0] - 1.0, times[times.len() - 1] + 1.0];
    for (i, &t) in times.iter().enumerate() {
        probes.push(t);
        if let Some(&next) = times.get(i + 1) {
            probes.push(0.5 * t + 0.5 * next);
            probes.push(next.next_down());
        }
    }
    for &t in &probes {
        let (v, d) = (signal.value(t), signal.derivative(t));
        assert!(v.is_finite(), "value {v} at t = {t}");
        assert!(d.is_finite(), "slope {d} at t = {t}");
    }
    // Each breakpoint lies after the last, and there are no more than rows.
    let mut after = f64::NEG_INFINITY;
    let mut count = 0;
    while let Some(b) = signal.next_breakpoint(after) {
        assert!(b > after, "breakpoint {b} not after {after}");
        after = b;
        count += 1;
        assert!(count <= times.len(), "more breakpoints than rows");
    }
    assert_eq!(
        signal.scaled(-1.0).scaled(-1.0),
        signal,
        "mirroring twice is the identity"
    );

    let eps = Eps::new(*Parameters::embedded().eps());
    for inputs in [
        Inputs::motor(signal.clone()),
        Inputs {
            rack_force: signal,
            ..Inputs::default()
        },
    ] {
        if let Ok(trajectory) = simulate(&eps, &inputs, SolverConfig::DEFAULT, TEN_MS) {
            for k in 0..trajectory.len() {
                assert!(trajectory.row(k).iter().all(|v| v.is_finite()), "sample {k} not finite");
            }
        }
    }
});
