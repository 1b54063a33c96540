//! Fuzz target: a scaling study's `points.csv` as `steerfeel scaling merge|indices` and the
//! Python bindings read it back (`steerfeel::scaling::read_points`), then what those commands
//! do next, kept cheap: check the rows against the study's design, write them again
//! (`points_csv`), merge them as one shard, and compute the accuracy of the prediction and, for
//! a whole Saltelli study, the Sobol' indices with a few bootstrap resamples.
//!
//! The study is fixed: Saltelli, 4 base samples, seed 1, over c_em'/c_em and c_sw'/c_sw on
//! [0.25, 4] of the embedded set (16 points); the seeds are its
//! points.csv (from `run_design`) and its first five rows with a failed point and a missing
//! prediction.
//! Invariants: every number read back is finite ("no NaN reaches a result"), and rows that fit
//! the design are written again into bytes that read back to the same rows.
#![no_main]

use std::sync::OnceLock;

use libfuzzer_sys::fuzz_target;
use steerfeel::scaling::{
    check_points, merge_shards, points_csv, prediction_accuracy, read_points, study_indices, sweeps, Bootstrap, Design,
    Factor, Outcome, Range, Ratio, Shard,
};
use steerfeel::Parameters;

/// The study's design, built once.
fn design() -> &'static Design {
    static DESIGN: OnceLock<Design> = OnceLock::new();
    DESIGN.get_or_init(|| {
        let factors = [
            (Factor::Ratio(Ratio::MotorDamping), Range::DEFAULT),
            (Factor::Ratio(Ratio::SteeringWheelDamping), Range::DEFAULT),
        ];
        Design::saltelli(&Parameters::embedded(), &factors, 4, 1).expect("a valid design")
    })
}

fuzz_target!(|data: &[u8]| {
    let design = design();
    let symbols: Vec<&str> = design.factors.iter().map(|f| f.symbol()).collect();
    let rows = match read_points(data, "points.csv", &symbols) {
        Ok(rows) => rows,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    for row in &rows {
        assert!(
            row.values.iter().all(|v| v.is_finite()),
            "factor values {:?}",
            row.values
        );
        if let Some(p) = row.result.predicted {
            assert!(p.is_finite(), "s_predicted {p}");
        }
        if let Outcome::Done(s) = &row.result.outcome {
            for v in [
                s.scaling_coefficient,
                s.amplitude,
                s.mean_relative_error_pct,
                s.excitation_window_error_pct,
                s.tau_hwa,
            ] {
                assert!(v.is_finite(), "result {v} of point {}", row.index);
            }
        }
    }
    let results: Vec<_> = rows.iter().map(|r| r.result.clone()).collect();
    let _ = prediction_accuracy(&results);
    if check_points(&rows, design, "points.csv").is_err() {
        return;
    }
    let written = points_csv(design, &results).expect("rows of the design are written");
    let again = read_points(&written, "written.csv", &symbols).expect("written rows read back");
    assert_eq!(again, rows, "rows written and read back differ");
    let _ = sweeps(design, &results);
    if let Ok(merged) = merge_shards(design.len(), vec![(Shard::WHOLE, results)]) {
        let bootstrap = Bootstrap {
            resamples: 20,
            ..Bootstrap::default()
        };
        if let Ok(indices) = study_indices(design, &merged, &bootstrap) {
            let _ = indices;
        }
    }
});
