//! Seeded multi-start global search on the in-range fit spec `calibration/in-range.toml` (issue 3):
//! `cargo run --release -p steerfeel --example multistart -- K SEED MAX_EVALUATIONS`
//! (or `-- eval FILE.toml` to cost one parameter set on the same spec and solver).
//!
//! Each of the K fits is the library's [`calibrate`] (Nelder-Mead with the spec's restarts) from
//! a start drawn with a seeded SplitMix64 inside the bounds of the spec's free parameters:
//! log-uniformly, or uniformly for `scale = "linear"` (the spec's `start =` entries are ignored).
//! The parameters that are not free come from `params/literature.toml`. The spec's settings are
//! kept except the solver, which is Dopri5 at rtol 1e-7, atol 1e-9 (the library default when the
//! search was run), and `max_evaluations` (per fit, from the command line).
//!
//! Prints one line per start (cost and the residuals of rows 2 to 7, 11, 12, tau_HWA and the best
//! amplitude), writes `calibration/multistart-seed<SEED>.csv` (every target's residual and every
//! fitted parameter) and the best set as a documented TOML, `calibration/multistart-best.toml`.
//! `eval FILE` prints the same line for FILE (its free parameters pinned to their values).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use steerfeel::{
    calibrate, CalibrationResult, CalibrationSpec, Dopri5, NoProgress, Parameters, Scale, SolverConfig, TargetSpec,
    PAPER_AMPLITUDES,
};

#[path = "shared/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

/// The workspace root (the example's paths are relative to it, wherever it is run from).
fn root() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    root.canonicalize().unwrap_or(root)
}

/// A short column label for each target of the spec, in spec order.
fn target_labels(spec: &CalibrationSpec) -> Vec<String> {
    spec.targets
        .iter()
        .map(|t| match t {
            TargetSpec::TableRow { amplitude, .. } => match PAPER_AMPLITUDES.iter().position(|a| a == amplitude) {
                Some(i) => format!("row{i}"),
                None => format!("row_A{amplitude}"),
            },
            TargetSpec::TauHwa { .. } => "tau_hwa".into(),
            TargetSpec::BestAmplitude { .. } => "best_amplitude".into(),
            TargetSpec::BestError { .. } => "best_error".into(),
            TargetSpec::ExcitationWindowError { .. } => "excitation_window_error".into(),
            TargetSpec::Trajectory { column, .. } => format!("trajectory_{column}"),
        })
        .collect()
}

/// The residuals printed per start.
const SHOWN: [&str; 10] = [
    "row2",
    "row3",
    "row4",
    "row5",
    "row6",
    "row7",
    "row11",
    "row12",
    "tau_hwa",
    "best_amplitude",
];

/// One line: cost and the [`SHOWN`] residuals.
fn line(label: &str, r: &CalibrationResult, labels: &[String]) -> String {
    let mut s = format!("{label:>5} cost {:>11.4e}", r.cost);
    for name in SHOWN {
        if let Some(i) = labels.iter().position(|l| l == name) {
            let _ = write!(s, " {name} {:+8.4}", r.targets[i].residual);
        }
    }
    s
}

/// The tolerances of the search (the library default when it was run).
const RTOL: f64 = 1e-7;
/// See [`RTOL`].
const ATOL: f64 = 1e-9;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = root();
    let spec_path = root.join("calibration/in-range.toml");
    let mut spec = CalibrationSpec::from_file(&spec_path).expect("calibration/in-range.toml");
    let (rtol, atol) = (RTOL, ATOL);
    spec.settings.solver = SolverConfig::Dopri5(Dopri5::new(rtol, atol).expect("valid tolerances"));
    let labels = target_labels(&spec);

    if args.first().is_some_and(|a| a == "eval") {
        // Cost one set: pin every free parameter to its value (lower = upper), one evaluation.
        let file = args.get(1).expect("eval FILE.toml");
        let params = Parameters::from_file(Path::new(file)).expect("parameter file");
        for p in &mut spec.parameters {
            let v = params.get(&p.path).expect("free parameter path");
            (p.lower, p.upper, p.start) = (v, v, None);
        }
        spec.settings.max_evaluations = 1;
        let r = calibrate(&params, &spec, &NoProgress).expect("evaluation");
        println!("{}", line("eval", &r, &labels));
        for t in &r.targets {
            println!(
                "  {:<42} {:>12.5} residual {:+9.4} weight {}",
                t.name, t.fitted, t.residual, t.weight
            );
        }
        println!("cost {:.6e} ({file}, dopri5 rtol {:e} atol {:e})", r.cost, rtol, atol);
        return;
    }

    let k: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(12);
    let seed: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let max_evaluations: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(400);
    spec.settings.max_evaluations = max_evaluations;
    let base = Parameters::from_file(&root.join("params/literature.toml")).expect("params/literature.toml");
    let mut rng = SplitMix(seed);

    let mut header = vec![
        "start".to_string(),
        "start_cost".into(),
        "cost".into(),
        "evaluations".into(),
        "failed_evaluations".into(),
        "seconds".into(),
    ];
    header.extend(labels.iter().map(|l| format!("res_{l}")));
    header.extend(spec.parameters.iter().map(|p| p.path.clone()));
    header.extend(spec.parameters.iter().map(|p| format!("start_{}", p.path)));
    let mut csv = header.join(",") + "\n";
    println!(
        "multistart: {k} starts, seed {seed}, at most {max_evaluations} evaluations per fit, {} free parameters, \
         dopri5 rtol {:e} atol {:e}",
        spec.parameters.len(),
        rtol,
        atol
    );
    let mut best: Option<(usize, CalibrationResult)> = None;
    let total = Instant::now();
    for i in 0..k {
        let mut run = spec.clone();
        let mut starts = Vec::with_capacity(run.parameters.len());
        for p in &mut run.parameters {
            let u = rng.next();
            let linear = p.scale == Some(Scale::Linear) || (p.scale.is_none() && p.lower <= 0.0);
            let v = if linear {
                p.lower + u * (p.upper - p.lower)
            } else {
                (p.lower.ln() + u * (p.upper.ln() - p.lower.ln())).exp()
            };
            let v = v.clamp(p.lower, p.upper);
            p.start = Some(v);
            starts.push(v);
        }
        let t0 = Instant::now();
        let r = match calibrate(&base, &run, &NoProgress) {
            Ok(r) => r,
            Err(e) => {
                println!("{i:>5} failed: {e}");
                continue;
            }
        };
        let seconds = t0.elapsed().as_secs_f64();
        println!(
            "{}  ({} evaluations, {} failed, start cost {:.4e}, {seconds:.0} s)",
            line(&i.to_string(), &r, &labels),
            r.evaluations,
            r.failed_evaluations,
            r.start_cost
        );
        let mut row = vec![
            i.to_string(),
            format!("{:e}", r.start_cost),
            format!("{:e}", r.cost),
            r.evaluations.to_string(),
            r.failed_evaluations.to_string(),
            format!("{seconds:.1}"),
        ];
        row.extend(r.targets.iter().map(|t| format!("{:e}", t.residual)));
        row.extend(r.parameters.iter().map(|p| format!("{:e}", p.fitted)));
        row.extend(starts.iter().map(|v| format!("{v:e}")));
        csv += &(row.join(",") + "\n");
        if best.as_ref().is_none_or(|(_, b)| r.cost < b.cost) {
            best = Some((i, r));
        }
    }
    let csv_path = root.join(format!("calibration/multistart-seed{seed}.csv"));
    std::fs::write(&csv_path, csv).expect("write the CSV");
    println!(
        "wrote {} ({:.0} s in all)",
        csv_path.display(),
        total.elapsed().as_secs_f64()
    );
    if let Some((i, r)) = best {
        let toml = format!(
            "# Best of `cargo run --release -p steerfeel --example multistart -- {k} {seed} {max_evaluations}`: \
             start {i}, cost {:.6e}\n# on calibration/in-range.toml with dopri5 (rtol {:e}, atol {:e}).\n{}",
            r.cost,
            rtol,
            atol,
            r.params.to_documented_toml()
        );
        let path = root.join("calibration/multistart-best.toml");
        std::fs::write(&path, toml).expect("write the best set");
        println!("best: start {i}, cost {:.6e}; wrote {}", r.cost, path.display());
    }
}
