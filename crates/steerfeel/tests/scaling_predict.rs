//! The predicted scaling coefficient ([`steerfeel::predict_scaling`]: the reduced models' Eq. 4.4
//! minimum times the fitted correction) against the searched s* ([`steerfeel::scaling_coefficient`])
//! on points the correction was not fitted on: a seeded Latin hypercube of the nine HWA/EPS
//! ratios in [0.5, 2] (seed 77; the fit used seeds 1, 1001 and 2001), and EPS-side and pulse
//! changes at equal ratios, which no fit saw.

use rayon::prelude::*;
use steerfeel::{predict_scaling, scaling_coefficient, Parameters, ScalingConfig, ScalingRatio, SCALING_CORRECTION};

#[path = "../examples/shared/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

/// Points of the held-out hypercube.
const POINTS: usize = 36;

/// A Latin hypercube of `n` points, every ratio in [1/2, 2] uniform in its logarithm (the fit's
/// construction, another seed).
fn latin_hypercube(n: usize, seed: u64) -> Vec<[f64; 9]> {
    let mut rng = SplitMix(seed);
    let columns: Vec<Vec<f64>> = (0..9)
        .map(|_| {
            let mut strata: Vec<usize> = (0..n).collect();
            for i in (1..n).rev() {
                let j = ((rng.next() * (i + 1) as f64) as usize).min(i);
                strata.swap(i, j);
            }
            strata
                .iter()
                .map(|&s| 2f64.powf(2.0 * (s as f64 + rng.next()) / n as f64 - 1.0))
                .collect()
        })
        .collect();
    (0..n).map(|i| std::array::from_fn(|d| columns[d][i])).collect()
}

/// The embedded set with the HWA's nine parameters at `ratios` times the EPS's.
fn with_ratios(ratios: &[f64; 9]) -> Parameters {
    let mut p = Parameters::embedded();
    for (ratio, r) in ScalingRatio::ALL.into_iter().zip(ratios) {
        p.set_ratio(ratio, *r).expect("an admissible value");
    }
    p
}

/// `s_pred / s* - 1` and `s_0 / s* - 1` (uncorrected) of a parameter set.
fn errors(p: &Parameters) -> (f64, f64) {
    let s = scaling_coefficient(p, &ScalingConfig::default())
        .expect("s*")
        .scaling_coefficient;
    let pred = predict_scaling(p.eps(), p.hwa(), p.excitation()).expect("a prediction");
    (pred.scaling_coefficient / s - 1.0, pred.uncorrected / s - 1.0)
}

/// On held-out ratios in the fit range, the prediction is held to the accuracy the fit
/// measured on its own 200 held-out points (`crates/steerfeel-core/data/scaling_correction.rs`,
/// version 1: RMS 0.28 %, max 0.96 %), with margins for a 36-point sample:
///
/// * RMS <= 0.5 %: the RMS of 36 points scatters by about 1/sqrt(72) = 12 % of itself around
///   the true one, so 0.28 % would have to be nearly doubled by chance;
/// * every point within 1.5 %: the measured maximum over 200 points is 0.96 %, and a sample of
///   36 rarely holds a larger one; 1.5 % leaves room without hiding a regression (the rigid body
///   alone misses by 11 % RMS, the reduced models alone by 0.35 %);
/// * the uncorrected reduced models within 0.6 % RMS (measured 0.35 %): the physics carries the
///   prediction, not the fit.
///
/// s* itself is the search's to 1e-4 N m (2e-5 in s), far inside these margins. Runs in about a
/// second in release mode (36 searches and predictions, in parallel).
#[test]
fn prediction_holds_its_measured_accuracy_on_held_out_ratios() {
    let points = latin_hypercube(POINTS, 77);
    let results: Vec<(f64, f64)> = points.par_iter().map(|r| errors(&with_ratios(r))).collect();
    let rms = |pick: fn(&(f64, f64)) -> f64| {
        (results.iter().map(|e| pick(e).powi(2)).sum::<f64>() / results.len() as f64).sqrt()
    };
    let (corrected, uncorrected) = (rms(|e| e.0), rms(|e| e.1));
    let max = results.iter().fold(0.0f64, |m, e| m.max(e.0.abs()));
    eprintln!(
        "{POINTS} held-out points: RMS {:.3} %, max {:.3} % (uncorrected RMS {:.3} %)",
        100.0 * corrected,
        100.0 * max,
        100.0 * uncorrected
    );
    for (r, e) in points.iter().zip(&results) {
        assert!(
            e.0.abs() <= 0.015,
            "ratios {r:?}: s_pred / s* - 1 = {:+.3} %",
            100.0 * e.0
        );
    }
    assert!(
        corrected <= 0.005,
        "RMS {:.3} % (uncorrected {:.3} %)",
        100.0 * corrected,
        100.0 * uncorrected
    );
    assert!(uncorrected <= 0.006, "uncorrected RMS {:.3} %", 100.0 * uncorrected);
    assert!(points.iter().all(|r| SCALING_CORRECTION.covers(r)));
}

/// EPS-side and pulse changes at equal HWA/EPS ratios (the rack, the reference amplitude, the
/// duration, the flank friction: none of them in the fit, whose design held the EPS fixed) are
/// carried by the reduced models' physics: within 1 % (measured: 0.33 % at most), where the
/// rigid body misses by up to 23 %.
#[test]
fn prediction_follows_eps_and_pulse_changes_the_fit_never_saw() {
    let cases: [(&str, f64); 7] = [
        ("eps.rack.damping", 0.5),
        ("eps.rack.damping", 2.0),
        ("eps.rack.mass", 2.0),
        ("excitation.reference_amplitude", 2.0),
        ("excitation.duration", 0.5),
        ("eps.worm_drive.friction_max", 2.0),
        ("eps.worm_drive.preload", 3.0),
    ];
    let results: Vec<(String, f64)> = cases
        .par_iter()
        .map(|(path, factor)| {
            let mut p = Parameters::embedded();
            let v = p.get(path).expect("a path");
            p.set(path, v * factor).expect("an admissible value");
            (format!("{path} x{factor}"), errors(&p).0)
        })
        .collect();
    for (what, e) in results {
        assert!(e.abs() <= 0.01, "{what}: s_pred / s* - 1 = {:+.3} %", 100.0 * e);
    }
}

/// Regression (issue 20: "friction holds it" where the search finds s*): on an HWA of ratio 1
/// against an EPS whose rack damping is 75 to 150 times the paper's, the EPS barely moves, and
/// the reduced models' fixed point of amplitude and tau_HWA walked down to amplitudes below the
/// HWA's breakaway. The golden-section search on Eq. 4.4 that takes over answers within 3 % of
/// the searched s* (measured +0.3 % and +3.4 %; the search's own best pulse misses Eq. 4.4 by 18
/// and 36 % there, so the prediction is held to its scale, not to the 1 % of ordinary sets).
#[test]
fn a_heavily_damped_eps_rack_still_gets_a_prediction() {
    let cases: [&[(&str, f64)]; 2] = [
        &[("eps.rack.damping", 103_132.0), ("eps.motor.shaft_damping", 0.792_08)],
        &[
            ("eps.rack.damping", 207_155.2),
            ("eps.worm_drive.contact_stiffness", 426_086.0),
        ],
    ];
    let results: Vec<(String, f64)> = cases
        .par_iter()
        .map(|changes| {
            let mut p = Parameters::embedded();
            for (path, value) in changes.iter() {
                p.set(path, *value).expect("an admissible value");
            }
            (format!("{changes:?}"), errors(&p).0)
        })
        .collect();
    for (what, e) in results {
        assert!(e.abs() <= 0.05, "{what}: s_pred / s* - 1 = {:+.3} %", 100.0 * e);
    }
}
