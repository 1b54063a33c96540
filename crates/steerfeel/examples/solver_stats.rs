//! One 5 s EPS run under the 4.5 N m pulse per solver setting: step counts, best-of-5 wall time
//! and the final steering wheel angle's deviation from RK4 at dt = 1e-6 s.
//!
//! `cargo run --release -p steerfeel --example solver_stats`

use std::time::Instant;

use steerfeel::{Dopri5, Eps, Inputs, Integrator, Parameters, Rk4, Rodas4, Sampling, Signal, SolverConfig};

fn main() {
    let p = match std::env::args().nth(1) {
        Some(path) => Parameters::from_file(std::path::Path::new(&path)).unwrap(),
        None => Parameters::embedded(),
    };
    let eps = Eps::new(p.eps, Inputs::motor(Signal::pulse(4.5, 0.125)));
    let sampling = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    let reference = Rk4 { dt: 1e-6 }
        .integrate(&eps, [0.0; 10], sampling, |_, _, _| {})
        .unwrap()[0];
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
        let mut out = (0.0, None);
        for _ in 0..5 {
            let t0 = Instant::now();
            let (x, stats) = match c {
                SolverConfig::Rk4(r) => (r.integrate(&eps, [0.0; 10], sampling, |_, _, _| {}).unwrap(), None),
                SolverConfig::Dopri5(s) => {
                    let (x, st) = s.integrate_with_stats(&eps, [0.0; 10], sampling, |_, _, _| {}).unwrap();
                    (x, Some(st))
                }
                SolverConfig::Rodas4(s) => {
                    let (x, st) = s.integrate_with_stats(&eps, [0.0; 10], sampling, |_, _, _| {}).unwrap();
                    (x, Some(st))
                }
            };
            best = best.min(t0.elapsed().as_secs_f64() * 1e3);
            out = (x[0], stats);
        }
        let _ = c.solve(&eps, [0.0; 10], sampling, |_, _, _| {}); // the enum path as well
        let steps = match (out.1, c.dt()) {
            (Some(s), _) => (s.accepted, s.rejected),
            (None, Some(dt)) => ((5.0 / dt).round() as usize, 0),
            (None, None) => (0, 0),
        };
        println!(
            "{:<34} {:>8} {:>8} {:>10.2} {:>12.2e}",
            c.to_string(),
            steps.0,
            steps.1,
            best,
            (out.0 - reference).abs() / reference.abs()
        );
    }
}
