//! The fast scaling coefficient against the full search of the paper's experiment, on parameter
//! sets whose HWA differs from the EPS (Eq. 5.3's ratios), and beyond the family's range.

use steerfeel::{run_experiment, scaling_coefficient, ExperimentConfig, NoProgress, Parameters, ScalingConfig};

/// The default set with the HWA keys `changes` multiplied by their factors.
fn with_ratios(changes: &[(&str, f64)]) -> Parameters {
    let mut p = Parameters::embedded();
    for (path, ratio) in changes {
        let v = p.get(path).expect("a parameter path");
        p.set(path, v * ratio).expect("an admissible value");
    }
    p
}

/// Sets whose Eq. 4.4 has a sharp minimum in the amplitude: one HWA ratio of Eq. 5.3 each.
const SHARP: [(&str, f64); 7] = [
    ("hwa.worm.inertia", 0.7),
    ("hwa.column.inertia", 1.3),
    ("hwa.steering_wheel.inertia", 0.8),
    ("hwa.motor.shaft_stiffness", 1.5),
    ("hwa.torsion_bar.stiffness", 0.6),
    ("hwa.motor.damping", 1.8),
    ("hwa.steering_wheel.damping", 1.4),
];

/// The fast path lands on the full search's best amplitude to the search tolerance (1e-4 N m:
/// both stop within half of it of the minimiser their model of the angle predicts), with one
/// EPS run and at most four HWA runs (the full search runs the 13-member family and more).
#[test]
fn fast_scaling_coefficient_equals_the_full_search_on_unequal_sets() {
    for (path, ratio) in SHARP {
        let p = with_ratios(&[(path, ratio)]);
        let fast = scaling_coefficient(&p, &ScalingConfig::default()).expect("fast");
        let full = run_experiment(&p, &ExperimentConfig::default(), &NoProgress).expect("full");
        let what = format!("{path} x{ratio}");
        assert!(
            (fast.amplitude - full.best.amplitude).abs() <= 1e-4,
            "{what}: fast {} N m, full {} N m",
            fast.amplitude,
            full.best.amplitude
        );
        assert!(
            (fast.scaling_coefficient - full.scaling_coefficient).abs() <= 1e-4 / 4.5,
            "{what}"
        );
        // The same window and the same run statistics up to the amplitude difference.
        assert!(
            (fast.tau_hwa - full.tau_hwa).abs() <= 1e-3 * full.tau_hwa,
            "{what}: tau"
        );
        assert!(
            (fast.mean_relative_error_pct - full.best.mean_relative_error_pct).abs() <= 1e-3,
            "{what}: error {} vs {}",
            fast.mean_relative_error_pct,
            full.best.mean_relative_error_pct
        );
        assert!(fast.hwa_runs <= 4, "{what}: {} HWA runs", fast.hwa_runs);
    }
}

/// Where Eq. 4.4 is flat around its minimum (its positive and negative residuals balance over an
/// interval), the two searches may stop up to 2e-4 N m apart; both are then equally good: their
/// errors agree to 1e-5 percentage points (the adaptive solver's noise in Eq. 4.4).
#[test]
fn on_a_flat_minimum_both_searches_are_equally_good() {
    let sets = [
        Parameters::from_file(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../params/in-range.toml"
        )))
        .expect("in-range set"),
        with_ratios(&[("hwa.motor.inertia", 1.6)]),
    ];
    for p in &sets {
        let fast = scaling_coefficient(p, &ScalingConfig::default()).expect("fast");
        let full = run_experiment(p, &ExperimentConfig::default(), &NoProgress).expect("full");
        assert!(
            (fast.amplitude - full.best.amplitude).abs() <= 3e-4,
            "{} vs {}",
            fast.amplitude,
            full.best.amplitude
        );
        assert!(
            (fast.mean_relative_error_pct - full.best.mean_relative_error_pct).abs() <= 1e-5,
            "{} vs {}",
            fast.mean_relative_error_pct,
            full.best.mean_relative_error_pct
        );
    }
}

/// A heavier, more damped HWA needs more than the EPS's amplitude (s* > 1 region's edge): the
/// best lies above the family's 4.5 N m top. Neither search is bounded by it, and the full one
/// says so.
#[test]
fn the_search_goes_past_the_family_range() {
    let p = with_ratios(&[
        ("hwa.motor.inertia", 2.56),
        ("hwa.worm.inertia", 0.7),
        ("hwa.column.inertia", 1.3),
        ("hwa.steering_wheel.inertia", 0.8),
        ("hwa.motor.shaft_stiffness", 1.5),
        ("hwa.torsion_bar.stiffness", 0.6),
        ("hwa.motor.damping", 1.8),
        ("hwa.motor.shaft_damping", 0.5),
        ("hwa.steering_wheel.damping", 1.4),
    ]);
    let fast = scaling_coefficient(&p, &ScalingConfig::default()).expect("fast");
    let full = run_experiment(&p, &ExperimentConfig::default(), &NoProgress).expect("full");
    assert!(
        fast.amplitude > 4.5 && full.best.amplitude > 4.5,
        "{} {}",
        fast.amplitude,
        full.best.amplitude
    );
    assert!(full.best_outside_family);
    // At 12 % error Eq. 4.4 is flat around its minimum here: the two stop up to 3e-4 N m apart
    // with errors equal to 1e-5 percentage points (as on_a_flat_minimum_both_searches_are_equally_good).
    assert!(
        (fast.amplitude - full.best.amplitude).abs() <= 3e-4
            && (fast.mean_relative_error_pct - full.best.mean_relative_error_pct).abs() <= 1e-5,
        "fast {} N m ({} %, {} runs), full {} N m ({} %)",
        fast.amplitude,
        fast.mean_relative_error_pct,
        fast.hwa_runs,
        full.best.amplitude,
        full.best.mean_relative_error_pct
    );
    // Stepping past the grid found a better amplitude than the grid's top.
    let top = full.family.last().expect("the 4.5 N m member");
    assert!(full.best.mean_relative_error_pct < top.mean_relative_error_pct);
}

/// Equal EPS and HWA parameters (the paper's case): the fast path gives the paper run's s*.
#[test]
fn equal_parameters_give_the_paper_runs_scaling_coefficient() {
    let p = Parameters::embedded();
    let fast = scaling_coefficient(&p, &ScalingConfig::default()).expect("fast");
    let full = run_experiment(&p, &ExperimentConfig::default(), &NoProgress).expect("full");
    assert!(
        (fast.amplitude - full.best.amplitude).abs() <= 1e-5,
        "{} vs {}",
        fast.amplitude,
        full.best.amplitude
    );
    assert!(!full.best_outside_family && fast.criterion_met);
    assert!(fast.hwa_runs <= 3, "{} runs", fast.hwa_runs);
}
