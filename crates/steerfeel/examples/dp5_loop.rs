//! Profiling helper: repeated 5 s EPS runs with Dopri5 and RK4 (a `perf record` target).
//!
//! `cargo run --release -p steerfeel --example dp5_loop`

use steerfeel::{Dopri5, Eps, Inputs, Parameters, Rk4, Sampling, Signal};

fn main() {
    let p = match std::env::args().nth(1) {
        Some(path) => Parameters::from_file(std::path::Path::new(&path)).unwrap(),
        None => Parameters::embedded(),
    };
    let eps = Eps::new(p.eps, Inputs::motor(Signal::pulse(4.5, 0.125)));
    let s = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    let mut acc = 0.0;
    for _ in 0..20 {
        acc += Dopri5::new(1e-7, 1e-9)
            .unwrap()
            .integrate(&eps, [0.0; 10], s, |_, _, _| {})
            .unwrap()[0];
    }
    acc += Rk4 { dt: 1e-5 }.integrate(&eps, [0.0; 10], s, |_, _, _| {}).unwrap()[0];
    println!("{acc}");
}
