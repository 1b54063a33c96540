//! `identify`: the sensitivities against finite differences of whole trajectories, recovery of
//! a known set from noise-free logs, a parameter the logs cannot see refused, and the coverage
//! of the 95 % intervals on a fixed small study of noisy synthetic benches.

use steerfeel::identify::{
    bench_protocol, evaluate, protocol_inputs, simulate_bench, BenchNoise, ProtocolConfig, BENCH_TOLERANCES,
    TORSION_BAR_TORQUE,
};
use steerfeel::{identify, BenchLog, Error, IdentifyConfig, Inputs, Parameters, SystemKind, Tolerances};

/// The protocol's table and inputs for the default set.
fn protocol() -> (Vec<f64>, Inputs) {
    let base = Parameters::embedded();
    let table = bench_protocol(&base, &ProtocolConfig::for_params(&base)).unwrap();
    (table.times().to_vec(), protocol_inputs(&table))
}

/// The default set with `path` multiplied by `factor` for each pair.
fn moved(changes: &[(&str, f64)]) -> Parameters {
    let mut p = Parameters::embedded();
    for &(path, factor) in changes {
        let v = p.get(path).unwrap();
        p.set(path, v * factor).unwrap();
    }
    p
}

fn free(paths: &[&str]) -> Vec<String> {
    paths.iter().map(|p| p.to_string()).collect()
}

const TIGHT: Tolerances = Tolerances {
    rtol: 1e-11,
    atol: 1e-13,
};

/// `d y / d ln p` of the sensitivity equations against a central difference of whole
/// trajectories (steps of 1e-4 in ln p, both at tight tolerances): within 1e-3 of the largest
/// sensitivity of each column, for the parameters a 1 kHz log sees.
#[test]
fn sensitivities_match_finite_differences_of_whole_trajectories() {
    let (times, inputs) = protocol();
    let base = Parameters::embedded();
    let noise = BenchNoise(vec![
        ("theta_sw".into(), 0.0),
        ("theta_em".into(), 0.0),
        (TORSION_BAR_TORQUE.into(), 0.0),
    ]);
    let log = simulate_bench(SystemKind::Hwa, &base, &inputs, &times[..2001], &noise, 0, TIGHT).unwrap();
    let logs = [log];
    let paths = free(&[
        "hwa.motor.inertia",
        "hwa.steering_wheel.inertia",
        "hwa.torsion_bar.stiffness",
        "hwa.motor.damping",
        "hwa.steering_wheel.damping",
    ]);
    let e = evaluate(SystemKind::Hwa, &base, &paths, &logs, TIGHT).unwrap();
    let h: f64 = 1e-4;
    for (j, path) in paths.iter().enumerate() {
        let run = |f: f64| evaluate(SystemKind::Hwa, &moved(&[(path, f)]), &[], &logs, TIGHT).unwrap();
        let (up, down) = (run(h.exp()), run((-h).exp()));
        for c in 0..3 {
            let (mut err, mut scale) = (0.0_f64, 0.0_f64);
            for k in 0..logs[0].times.len() {
                let fd = (up.predicted[0][c][k] - down.predicted[0][c][k]) / (2.0 * h);
                err = err.max((fd - e.sensitivity[0][c][k * paths.len() + j]).abs());
                scale = scale.max(fd.abs());
            }
            assert!(
                scale > 0.0 && err < 1e-3 * scale,
                "{path}, column {c}: error {err:e} of {scale:e}"
            );
        }
    }
}

/// A known set (four parameters 10 to 25 % off the start) from its own noise-free log: every
/// estimate within 1e-6 of the true value.
#[test]
fn a_known_set_is_recovered_from_noise_free_logs() {
    let (times, inputs) = protocol();
    let changes = [
        ("hwa.steering_wheel.inertia", 1.2),
        ("hwa.motor.damping", 0.8),
        ("hwa.steering_wheel.damping", 1.25),
        ("hwa.torsion_bar.stiffness", 0.9),
    ];
    let truth = moved(&changes);
    let noise = BenchNoise(vec![("theta_sw".into(), 0.0), ("theta_em".into(), 0.0)]);
    let log = simulate_bench(SystemKind::Hwa, &truth, &inputs, &times[..3001], &noise, 0, TIGHT).unwrap();
    let config = IdentifyConfig {
        free: changes.iter().map(|c| c.0.to_string()).collect(),
        tolerances: TIGHT,
        scaling_check: None,
        ..IdentifyConfig::default()
    };
    let fit = identify(SystemKind::Hwa, &Parameters::embedded(), &[log], &config).unwrap();
    assert!(fit.converged, "{:?}", fit.warnings);
    for p in &fit.parameters {
        let v = truth.get(&p.path).unwrap();
        assert!(
            (p.estimate / v - 1.0).abs() < 1e-6,
            "{}: {} against {v}",
            p.path,
            p.estimate
        );
    }
    assert_eq!(fit.params.get("hwa.motor.damping").unwrap(), fit.parameters[1].estimate);
}

/// The rack with an HWA: the HWA has none, its logs cannot see it: refused before any run,
/// naming the path; so are a repeated path, an unknown one and too few values.
#[test]
fn parameters_the_logs_cannot_see_are_refused() {
    let text = "t,T_em,theta_sw\n0,0,0\n0.001,1,0\n";
    let log = BenchLog::parse(SystemKind::Hwa, text, "tiny.csv").unwrap();
    let fit = |paths: &[&str]| {
        let config = IdentifyConfig {
            free: free(paths),
            ..IdentifyConfig::default()
        };
        identify(
            SystemKind::Hwa,
            &Parameters::embedded(),
            std::slice::from_ref(&log),
            &config,
        )
        .unwrap_err()
    };
    let e = fit(&["eps.rack.mass"]);
    assert!(
        matches!(e, Error::FreeParameter { .. }) && e.to_string().contains("eps.rack.mass"),
        "{e}"
    );
    let e = fit(&["hwa.motor.damping", "hwa.motor.damping"]);
    assert!(e.to_string().contains("given twice"), "{e}");
    let e = fit(&["hwa.motor.dampin"]);
    assert!(matches!(e, Error::UnknownParameter { .. }), "{e}");
    let e = fit(&["hwa.motor.damping", "hwa.motor.inertia"]);
    assert!(matches!(e, Error::TooFewSamples { values: 2, free: 2 }), "{e}");
}

/// Coverage on a fixed small study: eight noisy benches (the bench's noise, seeds 0 to 7) of one
/// known set, the protocol's first 3 s, three parameters free: 24 intervals, of which honest
/// 95 % intervals leave out about one (20 or more inside with probability 0.99 for independent
/// ones); each estimated noise within 5 % of the bench's.
#[test]
fn the_coverage_of_the_intervals_on_a_small_study_is_near_nominal() {
    let (times, inputs) = protocol();
    let changes = [
        ("hwa.steering_wheel.inertia", 1.3),
        ("hwa.motor.damping", 0.7),
        ("hwa.steering_wheel.damping", 1.4),
    ];
    let truth = moved(&changes);
    let config = IdentifyConfig {
        free: changes.iter().map(|c| c.0.to_string()).collect(),
        scaling_check: None,
        ..IdentifyConfig::default()
    };
    let (mut inside, mut total) = (0, 0);
    for seed in 0..8 {
        let log = simulate_bench(
            SystemKind::Hwa,
            &truth,
            &inputs,
            &times[..3001],
            &BenchNoise::bench(SystemKind::Hwa),
            seed,
            BENCH_TOLERANCES,
        )
        .unwrap();
        let fit = identify(SystemKind::Hwa, &Parameters::embedded(), &[log], &config).unwrap();
        assert!(fit.converged, "seed {seed}: {:?}", fit.warnings);
        for c in &fit.columns {
            let given = BenchNoise::bench(SystemKind::Hwa)
                .0
                .into_iter()
                .find(|n| n.0 == c.name)
                .unwrap()
                .1;
            assert!(
                (c.noise / given - 1.0).abs() < 0.05,
                "{}: noise {} against {given}",
                c.name,
                c.noise
            );
        }
        for p in &fit.parameters {
            let v = truth.get(&p.path).unwrap();
            total += 1;
            inside += usize::from(p.ci95[0] <= v && v <= p.ci95[1]);
        }
    }
    assert!(
        inside >= 20,
        "{inside} of {total} true values inside their 95 % intervals"
    );
}

/// The LuGre law (issue 19: every front end runs both laws): a LuGre HWA with its motor damping
/// and its Coulomb friction level off is recovered from noise-free logs of the protocol's first
/// second (the bristle deflection a state from rest like the others); s* is not propagated, as
/// the prediction is the tanh law's, and the warning says so; under the tanh law a `[*.lugre]`
/// key does not enter the model and is refused.
#[test]
fn a_lugre_hwa_is_recovered_and_its_friction_keys_enter_only_under_lugre() {
    let (times, inputs) = protocol();
    let mut start = Parameters::embedded();
    start.set_friction_law(SystemKind::Eps, steerfeel::FrictionLaw::LuGre);
    let changes = [("hwa.motor.damping", 0.8), ("hwa.lugre.coulomb_friction", 1.3)];
    let mut truth = start.clone();
    for &(path, factor) in &changes {
        truth.set(path, truth.get(path).unwrap() * factor).unwrap();
    }
    let noise = BenchNoise(vec![("theta_sw".into(), 0.0), ("theta_em".into(), 0.0)]);
    let log = simulate_bench(SystemKind::Hwa, &truth, &inputs, &times[..1001], &noise, 0, TIGHT).unwrap();
    let config = IdentifyConfig {
        free: changes.iter().map(|c| c.0.to_string()).collect(),
        tolerances: TIGHT,
        scaling_check: None,
        ..IdentifyConfig::default()
    };
    let fit = identify(SystemKind::Hwa, &start, std::slice::from_ref(&log), &config).unwrap();
    assert!(fit.converged, "{:?}", fit.warnings);
    for p in &fit.parameters {
        let v = truth.get(&p.path).unwrap();
        assert!(
            (p.estimate / v - 1.0).abs() < 1e-5,
            "{}: {} against {v}",
            p.path,
            p.estimate
        );
    }
    assert!(
        fit.scaling.is_none() && fit.warnings.iter().any(|w| w.contains("tanh law")),
        "{:?}",
        fit.warnings
    );
    let tanh = IdentifyConfig {
        free: free(&["hwa.lugre.coulomb_friction"]),
        ..IdentifyConfig::default()
    };
    let e = identify(SystemKind::Hwa, &Parameters::embedded(), &[log], &tanh).unwrap_err();
    assert!(
        matches!(e, Error::FreeParameter { .. }) && e.to_string().contains("hwa.lugre.coulomb_friction"),
        "{e}"
    );
}
