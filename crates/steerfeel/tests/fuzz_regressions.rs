//! Regression tests of the inputs the fuzz targets (`fuzz/`, see the README's "Fuzzing and
//! properties") found, each with what it guards: the reader must refuse them with a typed error
//! that names the file, the key or row, the value and what was expected. And the fuzz corpus
//! replayed through the readers, so plain `cargo test` (no libFuzzer) keeps every input the
//! fuzzers kept for their coverage free of panics and of accepted nonsense.

use std::path::{Path, PathBuf};

use steerfeel::scaling::read_points;
use steerfeel::{
    car_params_from_toml_str, car_params_toml, CalibrationSpec, CarParams, Error, Parameters, Signal, Table,
};

/// The header of a points.csv over the factors `c_em` and `c_sw` (the `points` target's study).
const POINTS_HEADER: &str = "index,block,c_em,c_sw,s,s_predicted,amplitude,mean_relative_error_pct,\
                             excitation_window_error_pct,tau_hwa,criterion_met,hwa_runs,status,reason";

/// Guards points.csv against non-finite results: `0.748e886951505263` (the fuzzer's input: an
/// exponent that overflows), `inf` and `NaN` all parse as f64, and were taken as s*, so a merged
/// study's Sobol' indices became NaN. Each is refused naming the row, the column and the value.
#[test]
fn points_csv_refuses_non_finite_numbers() {
    let row = |s: &str| {
        format!(
            "{POINTS_HEADER}\n0,A,0.8231470395497222,1.996316794198032,{s},0.7496,3.3699,4.7163,21.594,0.9914,true,3,ok,\n"
        )
    };
    for s in ["0.748e886951505263", "inf", "-inf", "NaN"] {
        let err = read_points(row(s).as_bytes(), "points.csv", &["c_em", "c_sw"]).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, Error::Malformed { .. }), "{msg}");
        assert!(
            msg.contains("points.csv") && msg.contains("row 1") && msg.contains("column s") && msg.contains(s),
            "{msg}"
        );
        assert!(msg.contains("expected a finite number"), "{msg}");
    }
    // A factor value too: the same rule for every number of the row.
    let text = format!("{POINTS_HEADER}\n0,A,1e999,1.0,,,,,,,,,failed,diverged\n");
    let msg = read_points(text.as_bytes(), "points.csv", &["c_em", "c_sw"])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("column c_em") && msg.contains("inf"), "{msg}");
    // and a finite row still reads
    let rows = read_points(row("0.7488").as_bytes(), "points.csv", &["c_em", "c_sw"]).unwrap();
    assert_eq!(rows[0].result.outcome.scaling_coefficient(), Some(0.7488));
}

/// Guards the calibration spec's settings: `sample = 0e-3` (the fuzzer's input, calibration/paper.toml
/// with one digit changed) was accepted when read, and the fit then failed every evaluation
/// until its budget was spent. Every setting a fit cannot run with is refused when the spec is
/// read, naming the setting, the value and what was expected.
#[test]
fn calibration_spec_refuses_settings_a_fit_cannot_run_with() {
    let cases = [
        ("sample = 0e-3", "settings.sample", "> 0 s"),
        ("sample = -1e-3", "settings.sample", "> 0 s"),
        ("sample = nan", "settings.sample", "> 0 s"),
        (
            "tau_fraction = 1.0",
            "settings.tau_fraction",
            "strictly between 0 and 1",
        ),
        ("tau_fraction = 0", "settings.tau_fraction", "strictly between 0 and 1"),
        ("amplitudes = [1.0, -2.0]", "settings.amplitudes", ">= 0 N m"),
        ("amplitudes = [inf]", "settings.amplitudes", ">= 0 N m"),
        ("tolerance = -1e-6", "settings.tolerance", ">= 0"),
        ("initial_step = 0.0", "settings.initial_step", "> 0"),
        ("initial_step = inf", "settings.initial_step", "> 0"),
    ];
    for (line, key, expected) in cases {
        let text = format!("[settings]\n{line}\n");
        let msg = CalibrationSpec::from_toml_str(&text, "spec.toml")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("spec.toml") && msg.contains(key) && msg.contains(expected),
            "`{line}`: {msg}"
        );
    }
    // The defaults and calibration/paper.toml's own settings still read.
    let ok = "[settings]\nsample = 1e-3\ntau_fraction = 0.6231\namplitudes = [0.0, 4.5]\ntolerance = 0.0\n";
    CalibrationSpec::from_toml_str(ok, "spec.toml").unwrap();
}

/// Guards signal tables whose rows are finite but whose interpolation is not: values far apart
/// (1e308 to -1e308: the difference overflows, the value between the rows was -inf) or rows
/// closer in time than the change of value allows (5e-324 s apart: the slope, which Rodas4
/// evaluates, was inf). Both are refused naming the rows and the slope.
#[test]
fn signal_table_refuses_rows_whose_slope_is_not_finite() {
    for text in ["0,1e308\n1,-1e308\n", "0,0\n5e-324,1\n", "t,T\n0,0\n1e-300,1e300\n"] {
        let err = Table::from_csv_str(text, "torque.csv").unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, Error::Signal { .. }), "{msg}");
        assert!(
            msg.contains("torque.csv") && msg.contains("rows 1 to 2") && msg.contains("expected a finite slope"),
            "{text:?}: {msg}"
        );
    }
    // Steep but finite tables still read, and their value and slope between rows are finite.
    let table = Table::from_csv_str("0,0\n1e-9,4.5\n1,-1e300\n", "torque.csv").unwrap();
    let signal = Signal::Table(table);
    for t in [5e-10, 0.5] {
        assert!(
            signal.value(t).is_finite() && signal.derivative(t).is_finite(),
            "t = {t}"
        );
    }
}

/// Guards the work of `predict_scaling` (what `steerfeel scaling predict` runs after reading a
/// set): params/literature.toml with `eps.motor.inertia = 5.0003907` kg m^2 (the `params`
/// target's input, `tests/data/fuzz/predict_scaling_slow.toml`) settles over minutes, and the
/// reduced models stepped each pass over its 3 248 s window at 1 ms (3.2 million steps per run,
/// 17 s in all). Their steps after the pulse are now bounded; the answer stays that of the 1 ms
/// steps, measured before the bound (s* = 0.9777123106054231, tau_HWA = 636.8051303740963 s),
/// within 1e-7 in s* and 1e-4 in tau_HWA (the longer steps change them by 3.6e-8 and 1.1e-5).
#[test]
fn predict_scaling_on_a_slow_set_keeps_its_answer() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz/predict_scaling_slow.toml");
    let p = Parameters::from_file(&path).expect("the set reads");
    let prediction = steerfeel::predict_scaling(p.eps(), p.hwa(), p.excitation()).expect("a prediction");
    let s_fine = 0.977_712_310_605_423_1;
    let tau_fine = 636.805_130_374_096_3;
    assert!(
        (prediction.scaling_coefficient / s_fine - 1.0).abs() < 1e-7,
        "{prediction:?}"
    );
    assert!((prediction.tau_hwa / tau_fine - 1.0).abs() < 1e-4, "{prediction:?}");
}

/// The inputs of the fuzz target `target`: its seeds (`fuzz/seeds/<target>/`) and its corpus
/// (`fuzz/corpus/<target>/`), neither empty.
fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz");
    let mut files = Vec::new();
    for dir in [fuzz.join("seeds").join(target), fuzz.join("corpus").join(target)] {
        let before = files.len();
        files.extend(
            std::fs::read_dir(&dir)
                .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
                .map(|entry| entry.unwrap().path()),
        );
        assert!(files.len() > before, "{}: empty", dir.display());
    }
    files.sort();
    files
        .into_iter()
        .map(|path| {
            let bytes = std::fs::read(&path).unwrap();
            (path, bytes)
        })
        .collect()
}

/// Guards the parameter reader over the `params` corpus: no panic; a set it accepts has only
/// values its keys admit and prints as a documented file that reads back to the same set (the
/// seeds, params/*.toml among them, are accepted).
#[test]
fn params_corpus_replays() {
    let mut accepted = 0;
    for (path, bytes) in corpus("params") {
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(p) = Parameters::from_toml_str(text, "corpus.toml") else {
            continue;
        };
        accepted += 1;
        for (key, value, spec) in p.entries() {
            assert!(spec.constraint.admits(value), "{}: {key} = {value}", path.display());
        }
        let back = Parameters::from_toml_str(&p.to_documented_toml(), "written.toml").unwrap();
        assert_eq!(back, p, "{}", path.display());
    }
    assert!(accepted >= 4, "the seeds parse: {accepted} accepted");
}

/// Guards the car file reader over the `car_file` corpus: no panic; a car file it accepts has
/// only values its keys admit and prints as a documented file that reads back to the same set
/// (the seeds, params/car.toml among them, are accepted).
#[test]
fn car_file_corpus_replays() {
    let mut accepted = 0;
    for (path, bytes) in corpus("car_file") {
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(car) = car_params_from_toml_str(text, "corpus.toml") else {
            continue;
        };
        accepted += 1;
        for table in CarParams::TABLES {
            let section = car.section(table).unwrap();
            for f in section.fields() {
                let v = section.get(f.key).unwrap();
                assert!(f.constraint.admits(v), "{}: {table}.{} = {v}", path.display(), f.key);
            }
        }
        let back = car_params_from_toml_str(&car_params_toml(&car), "written.toml").unwrap();
        assert_eq!(back, car, "{}", path.display());
    }
    assert!(accepted >= 3, "the seeds parse: {accepted} accepted");
}

/// Guards the calibration spec reader over the `calibration_spec` corpus: no panic; a spec it
/// accepts has settings a fit can run with.
#[test]
fn calibration_spec_corpus_replays() {
    for (path, bytes) in corpus("calibration_spec") {
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(spec) = CalibrationSpec::from_toml_str(text, "corpus.toml") else {
            continue;
        };
        let s = &spec.settings;
        assert!(
            s.sample > 0.0 && s.tau_fraction > 0.0 && s.tau_fraction < 1.0 && s.initial_step > 0.0,
            "{}: {s:?}",
            path.display()
        );
        assert!(s.solver.validate().is_ok(), "{}", path.display());
    }
}

/// Guards the signal table reader over the `signal_table` corpus: no panic; a table it accepts
/// has a finite value and slope at and between its rows.
#[test]
fn signal_table_corpus_replays() {
    for (path, bytes) in corpus("signal_table") {
        let Ok(text) = std::str::from_utf8(&bytes) else {
            continue;
        };
        let Ok(table) = Table::from_csv_str(text, "corpus.csv") else {
            continue;
        };
        let times = table.times().to_vec();
        let signal = Signal::Table(table);
        for w in times.windows(2) {
            for t in [w[0], 0.5 * w[0] + 0.5 * w[1]] {
                let (v, d) = (signal.value(t), signal.derivative(t));
                assert!(v.is_finite() && d.is_finite(), "{}: t = {t}: {v}, {d}", path.display());
            }
        }
    }
}

/// Guards the points.csv reader over the `points` corpus (a study over c_em and c_sw): no
/// panic; every number of a file it accepts is finite.
#[test]
fn points_corpus_replays() {
    for (path, bytes) in corpus("points") {
        let Ok(rows) = read_points(&bytes, "corpus.csv", &["c_em", "c_sw"]) else {
            continue;
        };
        for row in rows {
            let s = row.result.outcome.scaling_coefficient();
            assert!(
                row.values
                    .iter()
                    .chain(s.iter())
                    .chain(row.result.predicted.iter())
                    .all(|v| v.is_finite()),
                "{}: point {}",
                path.display(),
                row.index
            );
        }
    }
}
