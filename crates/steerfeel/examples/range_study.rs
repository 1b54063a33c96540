//! Range study: how low can the best mean relative error go with every parameter inside the
//! ranges of params/literature.md? Samples parameter sets at random
//! (seeded, reproducible), runs the paper's experiment on each and prints the distribution.
//!
//! `cargo run --release --example range_study -- [SAMPLES] [SEED] [focused]`
//!
//! `focused` narrows three ranges to where tau_HWA is near the paper's 0.983 s and s_EPS2HWA
//! near 0.73 (long motor-dominated time constant, strong rack damping); the rest stay full.

use steerfeel::{run_experiment, ExperimentConfig, NoProgress, Parameters, Rk4, SolverConfig};

/// (path, lower, upper, log scale)
const RANGES: &[(&str, f64, f64, bool)] = &[
    ("eps.steering_wheel.inertia", 0.04, 0.046, true),
    ("eps.steering_wheel.damping", 0.0225, 0.361, true),
    ("eps.torsion_bar.stiffness", 115.0, 172.0, true),
    ("eps.column.inertia", 3e-4, 4e-3, true),
    ("eps.column.damping", 0.01, 0.1, true),
    ("eps.worm.inertia", 5e-6, 1e-5, true),
    ("eps.motor.inertia", 4e-5, 4.5e-4, true),
    ("eps.motor.damping", 1e-4, 3.3e-3, true),
    ("eps.motor.shaft_stiffness", 130.0, 625.0, true),
    ("eps.motor.shaft_damping", 1e-3, 1e-2, true),
    ("eps.rack.mass", 2.0, 32.0, true),
    ("eps.rack.stiffness", 1.4e4, 8e4, true),
    ("eps.rack.damping", 50.0, 3900.0, true),
    ("eps.worm_drive.pressure_angle_deg", 13.5, 20.0, false),
    ("eps.worm_drive.contact_stiffness", 1e6, 1e7, true),
    ("eps.worm_drive.preload", 10.0, 100.0, true),
    ("eps.worm_drive.friction_max", 0.01, 0.1, true),
    ("eps.worm_drive.friction_sharpness", 100.0, 1e4, true),
];

#[path = "shared/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let samples: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(200);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let focused = args.get(3).is_some_and(|a| a == "focused");
    let mut rng = SplitMix(seed);
    let config = ExperimentConfig {
        solver: SolverConfig::Rk4(Rk4 { dt: 5e-5 }),
        amplitudes: vec![0.0, 1.0, 2.0, 2.5, 3.0, 3.25, 3.5, 3.75, 4.0, 4.5],
        refine_tolerance: 1e-3,
        ..Default::default()
    };
    println!(
        "sample,best_amplitude,best_error_pct,tau_hwa,excitation_window_error_pct,{}",
        RANGES.iter().map(|r| r.0).collect::<Vec<_>>().join(",")
    );
    for i in 0..samples {
        let mut p = Parameters::embedded();
        let mut values = Vec::new();
        for &(path, mut lo, mut hi, log) in RANGES {
            if focused {
                (lo, hi) = match path {
                    "eps.rack.damping" => (800.0, 3900.0),
                    "eps.motor.inertia" => (2e-4, 4.5e-4),
                    "eps.motor.damping" => (1e-4, 6e-4),
                    _ => (lo, hi),
                };
            }
            let u = rng.next();
            let v = if log {
                (lo.ln() + u * (hi.ln() - lo.ln())).exp()
            } else {
                lo + u * (hi - lo)
            };
            p.set(path, v).expect("in range");
            values.push(v);
        }
        // The rack's r_p and C_f stay equal (energy-conserving coupling).
        match run_experiment(&p, &config, &NoProgress) {
            Ok(r) => println!(
                "{i},{},{},{},{},{}",
                r.best.amplitude,
                r.best.mean_relative_error_pct,
                r.tau_hwa,
                r.excitation_window_error_pct,
                values.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(",")
            ),
            Err(e) => eprintln!("{i}: {e}"),
        }
    }
}
