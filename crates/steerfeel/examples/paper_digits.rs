//! Which solver settings reprint `steerfeel paper`'s digits: the experiment with RK4 at dt = 1e-6 s
//! (the reference), then with each setting; for every printed figure, the largest deviation from
//! the reference and how far the reference lies from its nearest rounding boundary.
//!
//! `cargo run --release -p steerfeel --example paper_digits [-- PARAMS.toml]`

use std::time::Instant;

use steerfeel::{
    run_experiment, Dopri5, ExperimentConfig, ExperimentResult, NoProgress, Parameters, Rk4, SolverConfig,
};

/// The printed figures of `steerfeel paper`: (name, value, decimals printed).
fn printed(r: &ExperimentResult) -> Vec<(String, f64, i32)> {
    let mut v: Vec<(String, f64, i32)> = r
        .family
        .iter()
        .enumerate()
        .map(|(index, m)| {
            (
                format!("row {index:2} ({:.5} N m) [%]", m.amplitude),
                m.mean_relative_error_pct,
                3,
            )
        })
        .collect();
    v.push(("refined amplitude [N m]".into(), r.best.amplitude, 5));
    v.push(("best amplitude [N m]".into(), r.best.amplitude, 4));
    v.push(("best error [%]".into(), r.best.mean_relative_error_pct, 3));
    v.push(("tau_HWA [s]".into(), r.tau_hwa, 4));
    v.push(("s_EPS2HWA".into(), r.scaling_coefficient, 4));
    v.push(("excitation-window error [%]".into(), r.excitation_window_error_pct, 1));
    v
}

fn run(p: &Parameters, solver: SolverConfig) -> (ExperimentResult, f64) {
    let t0 = Instant::now();
    let r = run_experiment(
        p,
        &ExperimentConfig {
            solver,
            ..ExperimentConfig::default()
        },
        &NoProgress,
    )
    .unwrap();
    (r, t0.elapsed().as_secs_f64())
}

fn main() {
    let p = match std::env::args().nth(1) {
        Some(path) => Parameters::from_file(std::path::Path::new(&path)).unwrap(),
        None => Parameters::embedded(),
    };
    let (truth, secs) = run(&p, SolverConfig::Rk4(Rk4 { dt: 1e-6 }));
    println!("reference: RK4 dt 1e-6 s ({secs:.1} s)");
    let reference = printed(&truth);
    println!("{:<32} {:>16} {:>12}", "figure", "reference", "to boundary");
    for (name, value, d) in &reference {
        let q = 10f64.powi(*d);
        let boundary = ((value * q).floor() + 0.5) / q;
        println!("{name:<32} {value:>16.9} {:>12.2e}", (value - boundary).abs());
    }
    let mut settings = vec![SolverConfig::Rk4(Rk4 { dt: 1e-5 })];
    for (rtol, atol) in [(1e-5, 1e-7), (1e-6, 1e-8), (1e-7, 1e-9), (1e-8, 1e-10), (1e-9, 1e-11)] {
        settings.push(SolverConfig::Dopri5(Dopri5::new(rtol, atol).unwrap()));
    }
    println!();
    println!(
        "{:<34} {:>9} {:>22} {:>16} {:>8}",
        "setting", "time [s]", "largest deviation", "min margin", "digits"
    );
    for s in settings {
        let (r, secs) = run(&p, s);
        let mut worst = (0.0f64, String::new());
        let mut margin = f64::INFINITY;
        let mut same = true;
        for ((name, want, d), (_, got, _)) in reference.iter().zip(printed(&r)) {
            let q = 10f64.powi(*d);
            let boundary = ((want * q).floor() + 0.5) / q;
            let dev = (got - want).abs();
            // How many times the deviation fits into the distance to the boundary.
            margin = margin.min((want - boundary).abs() / dev.max(1e-300));
            if dev / q.recip() > worst.0 {
                worst = (dev / q.recip(), name.clone());
            }
            same &= format!("{:.*}", *d as usize, want) == format!("{:.*}", *d as usize, got);
        }
        println!(
            "{:<34} {secs:>9.3} {:>9.2e} of last digit {:>8.0}x {:>8}",
            s.to_string(),
            worst.0,
            margin,
            if same { "same" } else { "differ" }
        );
        println!("{:>44} ({})", "", worst.1);
    }
}
