//! The coverage study of `identify` (issue 23, item 3): synthetic benches of HWAs with every
//! Eq. 5.3 ratio drawn log-uniformly in [0.5, 2], run under the bench protocol with a bench's
//! noise, identified with the nine ratio parameters free from the default set; counts how often
//! the true value lies inside its 95 % interval, per parameter.
//!
//! `cargo run --release -p steerfeel --example identify_coverage -- [SETS] [SEEDS] [9|6]` (default
//! 10 sets of 5 noise seeds: 50 benches, nine free; `6`: the motor shaft's three at their
//! defaults, the other six drawn and free); prints one row per fit, then the coverage table.

use std::time::Instant;

use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use steerfeel::identify::{
    bench_protocol, protocol_inputs, simulate_bench, BenchNoise, ProtocolConfig, ScalingCheck, BENCH_TOLERANCES,
};
use steerfeel::{identify, scaling_coefficient, IdentifyConfig, Parameters, ScalingConfig, ScalingRatio, SystemKind};

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("a count")).collect();
    let sets = args.first().copied().unwrap_or(10);
    let seeds = args.get(1).copied().unwrap_or(5);
    let base = Parameters::embedded();
    let table = bench_protocol(&base, &ProtocolConfig::for_params(&base)).unwrap();
    let inputs = protocol_inputs(&table);
    // `six`: the motor shaft's mode (k_ms, c_ms, J_wg; near 850 Hz) lies above what a 1 kHz log
    // resolves: their ratios stay 1 and the other six are drawn and freed.
    let six = args.get(2) == Some(&6);
    let shaft = [
        ScalingRatio::MotorShaftStiffness,
        ScalingRatio::MotorShaftDamping,
        ScalingRatio::WormInertia,
    ];
    let varied: Vec<ScalingRatio> = ScalingRatio::ALL
        .into_iter()
        .filter(|r| !six || !shaft.contains(r))
        .collect();
    let free: Vec<String> = varied
        .iter()
        .map(|r| format!("hwa.{}.{}", r.section(), r.key()))
        .collect();
    let config = IdentifyConfig {
        free: free.clone(),
        scaling_check: Some(ScalingCheck { samples: 0, seed: 1 }),
        ..IdentifyConfig::default()
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let started = Instant::now();
    let (mut inside, mut errors) = (vec![0usize; free.len()], vec![Vec::new(); free.len()]);
    let (mut fits, mut converged, mut s_errors, mut s_inside) = (0usize, 0usize, Vec::new(), 0usize);
    println!(
        "set seed iterations converged seconds s*_true s*_fit s*_lo s*_hi | per parameter: inside, estimate/true - 1"
    );
    for set in 0..sets {
        let mut truth = base.clone();
        for &r in &varied {
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            truth.set_ratio(r, (2f64.ln() * (2.0 * u - 1.0)).exp()).unwrap();
        }
        let s_true = scaling_coefficient(&truth, &ScalingConfig::default())
            .unwrap()
            .scaling_coefficient;
        for seed in 0..seeds {
            let noise = BenchNoise::bench(SystemKind::Hwa);
            let log = simulate_bench(
                SystemKind::Hwa,
                &truth,
                &inputs,
                table.times(),
                &noise,
                (100 * set + seed) as u64,
                BENCH_TOLERANCES,
            )
            .unwrap();
            let t0 = Instant::now();
            let fit = identify(SystemKind::Hwa, &base, &[log], &config).unwrap();
            fits += 1;
            converged += usize::from(fit.converged);
            let mut cells = Vec::new();
            for (j, p) in fit.parameters.iter().enumerate() {
                let v = truth.get(&p.path).unwrap();
                let hit = p.ci95[0] <= v && v <= p.ci95[1];
                inside[j] += usize::from(hit);
                errors[j].push(p.estimate / v - 1.0);
                cells.push(format!("{}:{:+.2e}", u8::from(hit), p.estimate / v - 1.0));
            }
            let sc = fit.scaling.as_ref().expect("s* of the fitted set");
            s_errors.push(sc.estimate / s_true - 1.0);
            s_inside += usize::from(sc.ci95[0] <= s_true && s_true <= sc.ci95[1]);
            println!(
                "{set} {seed} {} {} {:.1} {s_true:.5} {:.5} {:.5} {:.5} | {}",
                fit.iterations,
                fit.converged,
                t0.elapsed().as_secs_f64(),
                sc.estimate,
                sc.ci95[0],
                sc.ci95[1],
                cells.join(" ")
            );
        }
    }
    println!(
        "\n{fits} fits ({converged} converged), {:.0} s",
        started.elapsed().as_secs_f64()
    );
    println!("| parameter | coverage of the 95 % interval | RMS error | largest error |");
    println!("| --- | --- | --- | --- |");
    for (j, path) in free.iter().enumerate() {
        let rms = (errors[j].iter().map(|e| e * e).sum::<f64>() / fits as f64).sqrt();
        let max = errors[j].iter().fold(0.0_f64, |m, e| m.max(e.abs()));
        println!(
            "| `{path}` | {}/{fits} ({:.0} %) | {:.2} % | {:.2} % |",
            inside[j],
            100.0 * inside[j] as f64 / fits as f64,
            100.0 * rms,
            100.0 * max
        );
    }
    let total: usize = inside.iter().sum();
    println!(
        "| all nine | {total}/{} ({:.1} %) | | |",
        fits * free.len(),
        100.0 * total as f64 / (fits * free.len()) as f64
    );
    let rms = (s_errors.iter().map(|e| e * e).sum::<f64>() / fits as f64).sqrt();
    let max = s_errors.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    println!(
        "| s* | {s_inside}/{fits} inside its propagated interval | {:.2} % | {:.2} % |",
        100.0 * rms,
        100.0 * max
    );
}
