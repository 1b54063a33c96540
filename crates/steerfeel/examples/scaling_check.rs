//! Compares the fast scaling coefficient with the full search on a few parameter sets.
use std::time::Instant;

use steerfeel::{run_experiment, scaling_coefficient, ExperimentConfig, NoProgress, Parameters, ScalingConfig};

fn main() {
    let mut sets = vec![("default".to_string(), Parameters::embedded())];
    for f in ["params/in-range.toml", "params/literature.toml"] {
        sets.push((f.into(), Parameters::from_file(std::path::Path::new(f)).unwrap()));
    }
    let ratios: [(&str, f64); 9] = [
        ("hwa.motor.inertia", 1.6),
        ("hwa.worm.inertia", 0.7),
        ("hwa.column.inertia", 1.3),
        ("hwa.steering_wheel.inertia", 0.8),
        ("hwa.motor.shaft_stiffness", 1.5),
        ("hwa.torsion_bar.stiffness", 0.6),
        ("hwa.motor.damping", 1.8),
        ("hwa.motor.shaft_damping", 0.5),
        ("hwa.steering_wheel.damping", 1.4),
    ];
    for (k, (path, r)) in ratios.iter().enumerate() {
        let mut p = Parameters::embedded();
        let v = p.get(path).unwrap();
        p.set(path, v * r).unwrap();
        sets.push((format!("{path} x{r}"), p.clone()));
        if k == 0 {
            let mut q = p.clone();
            for (path, r) in &ratios {
                let v = q.get(path).unwrap();
                q.set(path, v * r).unwrap();
            }
            sets.push(("all ratios".into(), q));
        }
    }
    let only = std::env::args().nth(1);
    for (name, p) in &sets {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        let t0 = Instant::now();
        let fast = scaling_coefficient(p, &ScalingConfig::default());
        let t_fast = t0.elapsed();
        let t1 = Instant::now();
        let full = run_experiment(p, &ExperimentConfig::default(), &NoProgress);
        let t_full = t1.elapsed();
        match (fast, full) {
            (Ok(f), Ok(r)) => println!(
                "{name:40} fast {:.5} ({} runs, {:.1} ms, err {:.6}, tau {:.4}) full {:.5} (err {:.6}, tau {:.4}, {:.1} ms) diff {:+.2e}",
                f.amplitude, f.hwa_runs, t_fast.as_secs_f64() * 1e3, f.mean_relative_error_pct, f.tau_hwa,
                r.best.amplitude, r.best.mean_relative_error_pct, r.tau_hwa, t_full.as_secs_f64() * 1e3,
                f.amplitude - r.best.amplitude
            ),
            (a, b) => println!("{name:40} fast {a:?} full {:?}", b.map(|r| r.best.amplitude)),
        }
    }
}
