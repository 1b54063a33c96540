//! Profiling helper: repeated 5 s EPS runs with Dopri5 and RK4 (a `perf record` target).
//!
//! `cargo run --release -p steerfeel --example dp5_loop`

use steerfeel::{integrate, Dopri5, Eps, Inputs, Parameters, Rk4, Sampling, Signal};

fn main() {
    let p = match std::env::args().nth(1) {
        Some(path) => Parameters::from_file(std::path::Path::new(&path)).unwrap(),
        None => Parameters::embedded(),
    };
    let eps = Eps::new(*p.eps());
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    let s = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    let mut acc = 0.0;
    for _ in 0..20 {
        let mut stepper = Dopri5::new(1e-7, 1e-9).unwrap().stepper();
        acc += integrate(&mut stepper, &eps, &inputs, [0.0; 10], s, |_, _, _| {}).unwrap()[0];
    }
    let mut stepper = Rk4 { dt: 1e-5 }.stepper();
    acc += integrate(&mut stepper, &eps, &inputs, [0.0; 10], s, |_, _, _| {}).unwrap()[0];
    println!("{acc}");
}
