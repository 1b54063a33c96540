//! The coverage study of `identify` (issue 23, item 3): synthetic benches of HWAs with every
//! Eq. 5.3 ratio drawn log-uniformly in [0.5, 2], run under the bench protocol with a bench's
//! noise, identified with the nine ratio parameters free from the default set; counts how often
//! the true value lies inside its 95 % interval, per parameter.
//!
//! `cargo run --release -p steerfeel --example identify_coverage -- [SEEDS] [SETS]`

use std::time::Instant;

use rand_xoshiro::rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use steerfeel::identify::{bench_protocol, protocol_inputs, simulate_bench, BenchNoise, ProtocolConfig};
use steerfeel::{identify, IdentifyConfig, Parameters, ScalingRatio, SystemKind};

fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("a count")).collect();
    let seeds = args.first().copied().unwrap_or(50);
    let sets = args.get(1).copied().unwrap_or(1);
    let base = Parameters::embedded();
    let table = bench_protocol(&base, &ProtocolConfig::for_params(&base)).unwrap();
    let inputs = protocol_inputs(&table);
    let free: Vec<String> = ScalingRatio::ALL
        .iter()
        .map(|r| format!("hwa.{}.{}", r.section(), r.key()))
        .collect();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(23);
    let started = Instant::now();
    println!("set seed {}", free.join(" "));
    for set in 0..sets {
        let mut truth = base.clone();
        for r in ScalingRatio::ALL {
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            truth.set_ratio(r, (2f64.ln() * (2.0 * u - 1.0)).exp()).unwrap();
        }
        for seed in 0..seeds {
            let log = simulate_bench(
                SystemKind::Hwa,
                &truth,
                &inputs,
                table.times(),
                &BenchNoise::bench(SystemKind::Hwa),
                seed as u64,
            )
            .unwrap();
            let config = IdentifyConfig {
                free: free.clone(),
                scaling_check: None,
                ..IdentifyConfig::default()
            };
            let t0 = Instant::now();
            let fit = identify(SystemKind::Hwa, &base, &[log], &config).unwrap();
            let inside: Vec<String> = fit
                .parameters
                .iter()
                .map(|p| {
                    let v = truth.get(&p.path).unwrap();
                    format!(
                        "{}:{:+.3e}:{}",
                        u8::from(p.ci95[0] <= v && v <= p.ci95[1]),
                        p.estimate / v - 1.0,
                        p.log_std
                    )
                })
                .collect();
            println!(
                "{set} {seed} it={} conv={} {:.1}s {}",
                fit.iterations,
                fit.converged,
                t0.elapsed().as_secs_f64(),
                inside.join(" ")
            );
        }
    }
    eprintln!("{:.1} s", started.elapsed().as_secs_f64());
}
