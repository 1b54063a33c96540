//! One 5 s EPS run under the 4.5 N m pulse per solver setting: step counts, best-of-5 wall time
//! and the final steering wheel angle's deviation from RK4 at dt = 1e-6 s.
//!
//! `cargo run --release -p steerfeel --example solver_stats`

use std::time::Instant;

use steerfeel::{
    integrate, Dopri5, Eps, Inputs, Parameters, Rk4, Rodas4, Sampling, Signal, SolverConfig, SolverStats, Stepper,
};

/// One whole run on a fresh `stepper`: the final theta_sw and the steps it took.
fn run<St: Stepper<10>>(mut stepper: St, eps: &Eps, inputs: &Inputs, sampling: Sampling) -> (f64, SolverStats) {
    let x = integrate(&mut stepper, eps, inputs, [0.0; 10], sampling, |_, _, _| {}).unwrap();
    (x[0], stepper.stats())
}

fn main() {
    let p = match std::env::args().nth(1) {
        Some(path) => Parameters::from_file(std::path::Path::new(&path)).unwrap(),
        None => Parameters::embedded(),
    };
    let eps = Eps::new(*p.eps());
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    let sampling = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    let reference = run(Rk4 { dt: 1e-6 }.stepper(), &eps, &inputs, sampling).0;
    println!("RK4 dt 1e-6: theta_sw(5 s) = {reference:.12} rad (the reference)");
    println!(
        "{:<34} {:>8} {:>8} {:>10} {:>12}",
        "solver", "steps", "rejected", "time [ms]", "rel. error"
    );
    let mut configs: Vec<SolverConfig> = [1e-5, 5e-5, 1e-4, 1.25e-4]
        .map(|dt| SolverConfig::Rk4(Rk4 { dt }))
        .to_vec();
    for (rtol, atol) in [(1e-6, 1e-8), (1e-7, 1e-9), (1e-8, 1e-10), (1e-9, 1e-11)] {
        configs.push(SolverConfig::Dopri5(Dopri5::new(rtol, atol).unwrap()));
    }
    for (rtol, atol) in [(1e-4, 1e-6), (1e-6, 1e-8), (1e-8, 1e-10)] {
        configs.push(SolverConfig::Rodas4(Rodas4::new(rtol, atol).unwrap()));
    }
    for c in configs {
        let mut best = f64::INFINITY;
        let mut out = (0.0, SolverStats::default());
        for _ in 0..5 {
            let t0 = Instant::now();
            // The typed stepper of each solver.
            out = match c {
                SolverConfig::Rk4(r) => run(r.stepper(), &eps, &inputs, sampling),
                SolverConfig::Dopri5(s) => run(s.stepper(), &eps, &inputs, sampling),
                SolverConfig::Rodas4(s) => run(s.stepper(), &eps, &inputs, sampling),
            };
            best = best.min(t0.elapsed().as_secs_f64() * 1e3);
        }
        let _ = run(c.stepper(), &eps, &inputs, sampling); // the enum path (AnyStepper) as well
        println!(
            "{:<34} {:>8} {:>8} {:>10.2} {:>12.2e}",
            c.to_string(),
            out.1.accepted,
            out.1.rejected,
            best,
            (out.0 - reference).abs() / reference.abs()
        );
    }
}
