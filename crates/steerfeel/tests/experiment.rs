//! The metric (Eqs. 4.2 to 4.4), the time constant and the amplitude search on cases with
//! known answers, and the experiment against an independent first fit.

mod common;

use common::{check, Expect};
use steerfeel::metric::{mean_relative_error, momentary_relative_error, time_constant, TimeConstantFailure};
use steerfeel::{
    hwa_trajectory, reference_trajectory, run_experiment, ExperimentConfig, Hwa, NoProgress, Parameters, Rk4, Sampling,
    Signal, SolverConfig,
};

#[test]
fn metric_known_answers() {
    let reference = [0.0, 1.0, 2.0, 4.0, -2.0];
    let candidate = [0.0, 1.1, 1.8, 4.0, -1.0];
    let momentary = momentary_relative_error(&reference, &candidate);
    assert_eq!(momentary[0], None, "zero reference: no relative error");
    let want = [10.0, 10.0, 0.0, 50.0];
    for (got, want) in momentary[1..].iter().zip(want) {
        check(
            got.unwrap(),
            &Expect {
                name: "Eq. 4.2",
                want,
                tol: 1e-12,
                why: "rounding",
            },
        );
    }
    let mean = mean_relative_error(&reference, &candidate, 0..5).unwrap();
    check(
        mean,
        &Expect {
            name: "Eq. 4.4",
            want: 17.5,
            tol: 1e-12,
            why: "the zero sample is left out: 70/4",
        },
    );
    assert_eq!(mean_relative_error(&reference, &candidate, 0..1), None);
    // A still candidate against any moving reference is exactly 100 % off.
    assert_eq!(mean_relative_error(&reference, &[0.0; 5], 0..5), Some(100.0));
}

/// The exact fixed point of tau = first t with 1 - exp(-t/T) = f (1 - exp(-5 tau / T)).
fn first_order_tau(time_constant: f64, fraction: f64) -> f64 {
    let h = |tau: f64| (1.0 - (-tau / time_constant).exp()) - fraction * (1.0 - (-5.0 * tau / time_constant).exp());
    let (mut lo, mut hi) = (1e-6, 3.0 * time_constant);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if h(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn time_constant_of_a_first_order_response() {
    let interval = 1e-3;
    for (t, fraction, gain) in [(0.8, 1.0 - (-1.0f64).exp(), 1.0), (0.5, 0.6231, -3.0), (1.2, 0.5, 0.01)] {
        let angle: Vec<f64> = (0..=8000)
            .map(|k| gain * (1.0 - (-(k as f64) * interval / t).exp()))
            .collect();
        let got = time_constant(&angle, interval, fraction).unwrap();
        check(
            got,
            &Expect {
                name: "tau",
                want: first_order_tau(t, fraction),
                tol: 1e-6,
                why: "linear interpolation between 1 ms samples of a smooth curve",
            },
        );
    }
    // Too short a record for 5 tau: the caller is told how long it must be.
    let angle: Vec<f64> = (0..=2000).map(|k| 1.0 - (-(k as f64) * 1e-3 / 0.8).exp()).collect();
    match time_constant(&angle, 1e-3, 0.6321) {
        Err(TimeConstantFailure::HorizonTooShort { needed }) => assert!(needed > 2.0),
        other => panic!("expected HorizonTooShort, got {other:?}"),
    }
    assert!(matches!(
        time_constant(&[0.0; 100], 1e-3, 0.6321),
        Err(TimeConstantFailure::NotFound(_))
    ));
}

/// Parameters whose HWA is linear (no friction, preload so large that both flanks stay
/// loaded), so the HWA angle is exactly proportional to the amplitude.
fn linear_hwa_params() -> Parameters {
    let mut p = Parameters::embedded();
    p.set("hwa.worm_drive.friction_max", 0.0).unwrap();
    p.set("hwa.worm_drive.preload", 5000.0).unwrap();
    p
}

fn coarse() -> ExperimentConfig {
    ExperimentConfig {
        solver: SolverConfig::Rk4(Rk4 { dt: 5e-5 }),
        ..ExperimentConfig::default()
    }
}

/// For a linear HWA, theta_b(A) = A g(t), and the mean relative error sum |A g_i - a_i| / |a_i|
/// is minimised by the weighted median of a_i / g_i with weights |g_i / a_i|: an answer found
/// without the experiment's grid, Brent search or tau iteration.
#[test]
fn search_finds_the_known_minimum_of_a_linear_hwa() {
    let p = linear_hwa_params();
    let config = coarse();
    let result = run_experiment(&p, &config, &NoProgress).unwrap();

    // The horizon the experiment ended with (it grows when 5 tau needs more).
    let sampling = Sampling {
        t_end: *result.reference.times().last().unwrap(),
        interval: config.sample_interval,
    };
    let unit = hwa_trajectory(&p, 1.0, &config.solver, sampling)
        .unwrap()
        .column(Hwa::STEERING_WHEEL_ANGLE);
    let reference = result.reference.column(0);
    let tau = time_constant(&unit, config.sample_interval, config.tau_fraction).unwrap();
    check(
        result.tau_hwa,
        &Expect {
            name: "tau_HWA",
            want: tau,
            tol: 1e-9,
            why: "tau is scale-free for a linear HWA",
        },
    );
    let n = result.window_samples;
    let mut pts: Vec<(f64, f64)> = (1..n)
        .map(|i| (reference[i] / unit[i], (unit[i] / reference[i]).abs()))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = pts.iter().map(|p| p.1).sum();
    let mut acc = 0.0;
    let median = pts.iter().find(|p| {
        acc += p.1;
        acc >= total / 2.0
    });
    let best = median.unwrap().0;
    check(
        result.best.amplitude,
        &Expect {
            name: "best amplitude",
            want: best,
            tol: 1.5e-4,
            why: "Brent to 1e-4 N m on a convex kinked curve",
        },
    );
    let err_at =
        |a: f64| mean_relative_error(&reference, &unit.iter().map(|g| a * g).collect::<Vec<_>>(), 0..n).unwrap();
    check(
        result.best.mean_relative_error_pct,
        &Expect {
            name: "best error",
            want: err_at(best),
            tol: 1e-3,
            why: "the curve is flat at its minimum",
        },
    );
    // Every grid row is the same metric of the same (scaled) trajectory.
    for m in &result.family {
        check(
            m.mean_relative_error_pct,
            &Expect {
                name: "Table 1 row",
                want: err_at(m.amplitude),
                tol: 1e-9,
                why: "linearity, rounding only",
            },
        );
    }
    check(
        result.scaling_coefficient,
        &Expect {
            name: "s_EPS2HWA",
            want: result.best.amplitude / 4.5,
            tol: 1e-15,
            why: "Eq. 5.1",
        },
    );
    assert_eq!(result.criterion_met, result.best.mean_relative_error_pct <= 5.0);
    let exc = (1..=125)
        .map(|i| ((result.best.amplitude * unit[i] - reference[i]) / reference[i]).abs())
        .sum::<f64>()
        / 125.0
        * 100.0;
    check(
        result.excitation_window_error_pct,
        &Expect {
            name: "excitation-window error",
            want: exc,
            tol: 1e-6,
            why: "mean of Eq. 4.2 over t in (0, 0.125]",
        },
    );
}

/// Guards the experiment end to end: Table 1 index 0 (no torque) is exactly 100 % off, and
/// the other rows of the parameter set of params/literature.md land
/// within 0.5 points of the figures an independent implementation found for it (window 4.915 s,
/// dt 2e-5 s; ours differ in window and step, which moves the rows by up to ~0.2 points).
#[test]
fn literature_parameter_set_reproduces_its_first_fit() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../params/literature.toml");
    let p = Parameters::from_file(std::path::Path::new(path)).unwrap();
    let result = run_experiment(
        &p,
        &ExperimentConfig {
            solver: SolverConfig::Rk4(Rk4 { dt: 2e-5 }),
            ..ExperimentConfig::default()
        },
        &NoProgress,
    )
    .unwrap();
    assert_eq!(result.family[0].mean_relative_error_pct, 100.0);
    let first_fit = [88.5, 70.9, 56.1, 41.3, 26.6, 11.9, 7.66, 7.75, 9.56, 19.0, 32.1];
    for (m, want) in result.family[2..].iter().zip(first_fit) {
        check(
            m.mean_relative_error_pct,
            &Expect {
                name: "Table 1 row",
                want,
                tol: 0.5,
                why: "independent implementation, other window and step",
            },
        );
    }
    check(
        result.tau_hwa,
        &Expect {
            name: "tau_HWA",
            want: 0.978,
            tol: 0.03,
            why: "same, tau quoted as 'about'",
        },
    );
}

/// The refinement lands on the minimum of Eq. 4.4 that a fine scan of real simulations finds:
/// nine RK4 runs 1e-4 N m apart around the answer. The curve is flat and kinked there (on the
/// default set it rises ten times faster to the right of its minimum than to the left), so no
/// parabola fits it: the scan's lowest point is the reference.
#[test]
fn refinement_lands_on_the_minimum_of_a_fine_scan() {
    let p = Parameters::embedded();
    let config = ExperimentConfig {
        solver: SolverConfig::Rk4(Rk4 { dt: 1e-5 }),
        ..ExperimentConfig::default()
    };
    let result = run_experiment(&p, &config, &NoProgress).unwrap();
    let sampling = Sampling {
        t_end: *result.reference.times().last().unwrap(),
        interval: config.sample_interval,
    };
    let reference = result.reference.column(0);
    let n = result.window_samples;
    let h = 1e-4;
    let centre = (result.best.amplitude / h).round() * h;
    let scan: Vec<(f64, f64)> = (-4..=4)
        .map(|i| {
            let a = centre + i as f64 * h;
            let angle = hwa_trajectory(&p, a, &config.solver, sampling)
                .unwrap()
                .column(Hwa::STEERING_WHEEL_ANGLE);
            (a, mean_relative_error(&reference, &angle, 0..n).unwrap())
        })
        .collect();
    let lowest = scan.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(
        lowest.0 > scan[0].0 && lowest.0 < scan[8].0,
        "the scan does not bracket the minimum: {scan:?}"
    );
    check(
        result.best.amplitude,
        &Expect {
            name: "refined amplitude",
            want: lowest.0,
            tol: config.refine_tolerance + h / 2.0,
            why: "the refinement's 1e-4 N m plus half the scan's step",
        },
    );
    assert!(
        result.best.mean_relative_error_pct <= lowest.1 + 1e-6,
        "refined error {} above the scan's lowest {lowest:?}",
        result.best.mean_relative_error_pct
    );
}

/// Regression guard for the refinement's surrogate: the refined amplitude must not follow the
/// adaptive solver's step sequence. Before the surrogate, Brent on real runs returned amplitudes
/// 2.4e-4 N m apart for Dopri5 at 1e-6 and RK4 (the curve is so flat that solver noise of 4e-6
/// %-points moves its minimum by that much); now they agree to 1.3e-6.
#[test]
fn refined_amplitude_does_not_depend_on_the_solver() {
    let p = Parameters::embedded();
    let run = |solver| {
        run_experiment(
            &p,
            &ExperimentConfig {
                solver,
                ..ExperimentConfig::default()
            },
            &NoProgress,
        )
        .unwrap()
    };
    let rk4 = run(SolverConfig::Rk4(Rk4 { dt: 1e-5 }));
    for (rtol, atol) in [(1e-6, 1e-8), (1e-7, 1e-9), (1e-9, 1e-11)] {
        let dp = run(SolverConfig::Dopri5(steerfeel::Dopri5::new(rtol, atol).unwrap()));
        check(
            dp.best.amplitude,
            &Expect {
                name: "refined amplitude, Dopri5 against RK4",
                want: rk4.best.amplitude,
                tol: 1e-5,
                why: "a tenth of the refinement tolerance; measured 1.3e-6",
            },
        );
        check(
            dp.tau_hwa,
            &Expect {
                name: "tau_HWA, Dopri5 against RK4",
                want: rk4.tau_hwa,
                tol: 1e-6,
                why: "same best member, solver error only; measured 4e-8 s",
            },
        );
    }
}

/// Every member of the result is what it says: `family[j]` is grid index j (the grid is not
/// sorted here, and runs finish in any order), run with the pulse of its amplitude (Eq. 4.6) and
/// carrying that run's trajectory, bit for bit as `hwa_trajectory` gives it, and its Eq. 4.4
/// error over the window; the refined best is a simulated run of its own amplitude (not an
/// interpolation of the grid), and the reference is stage a under its torque (Eq. 4.5).
#[test]
fn members_carry_their_grid_index_torque_trajectory_and_error() {
    let p = Parameters::embedded();
    let config = ExperimentConfig {
        amplitudes: vec![4.5, 0.0, 3.3, 2.0, 3.0, 1.0],
        ..ExperimentConfig::default()
    };
    let r = run_experiment(&p, &config, &NoProgress).unwrap();
    let duration = p.excitation().duration;
    let sampling = Sampling {
        t_end: *r.reference.times().last().unwrap(),
        interval: config.sample_interval,
    };
    assert_eq!(
        r.reference_torque,
        Signal::pulse(p.excitation().reference_amplitude, duration)
    );
    assert_eq!(r.reference, reference_trajectory(&p, &config.solver, sampling).unwrap());
    let reference = r.reference.column(0);
    let window = 0..r.window_samples;
    assert_eq!(r.family.len(), config.amplitudes.len());
    for (j, (m, &a)) in r.family.iter().zip(&config.amplitudes).enumerate() {
        assert_eq!(m.amplitude.to_bits(), a.to_bits(), "family[{j}] is grid index {j}");
        assert_eq!(m.motor_torque, Signal::pulse(a, duration), "family[{j}]");
        assert_eq!(
            m.trajectory,
            hwa_trajectory(&p, a, &config.solver, sampling).unwrap(),
            "family[{j}]"
        );
        let angle = m.trajectory.column(Hwa::STEERING_WHEEL_ANGLE);
        check(
            m.mean_relative_error_pct,
            &Expect {
                name: "Table 1 row",
                want: mean_relative_error(&reference, &angle, window.clone()).unwrap(),
                tol: 1e-12 * m.mean_relative_error_pct,
                why: "Eq. 4.4 of the member's own trajectory, rounding only",
            },
        );
    }
    let best = &r.best;
    assert!(
        !config.amplitudes.contains(&best.amplitude),
        "the refined best {} should lie between grid points here",
        best.amplitude
    );
    assert_eq!(best.motor_torque, Signal::pulse(best.amplitude, duration));
    assert_eq!(
        best.trajectory,
        hwa_trajectory(&p, best.amplitude, &config.solver, sampling).unwrap()
    );
    let angle = best.trajectory.column(Hwa::STEERING_WHEEL_ANGLE);
    check(
        best.mean_relative_error_pct,
        &Expect {
            name: "best error",
            want: mean_relative_error(&reference, &angle, window).unwrap(),
            tol: 1e-12 * best.mean_relative_error_pct,
            why: "Eq. 4.4 of the best run's own trajectory, rounding only",
        },
    );
    check(
        r.window_end,
        &Expect {
            name: "window end",
            want: 5.0 * r.tau_hwa,
            tol: 1e-15 * r.window_end,
            why: "5 tau_HWA",
        },
    );
    assert_eq!(
        r.window_samples,
        steerfeel::samples_up_to(r.window_end, config.sample_interval)
    );
}
