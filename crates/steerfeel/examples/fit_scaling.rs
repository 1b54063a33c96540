//! Fits the correction of the predicted scaling coefficient ([`steerfeel::predict_scaling`]: the
//! reduced models' s_0 times `exp(polynomial in the log-ratios)`) and writes it to
//! `crates/steerfeel-core/data/scaling_correction.rs`.
//!
//! ```sh
//! cargo run --release -p steerfeel --example fit_scaling            # fit, report, write the data file
//! cargo run --release -p steerfeel --example fit_scaling -- --check # report only, write nothing
//! ```
//!
//! Options: `--points N` (design size, default 1200), `--held-out M` (held-out points per range,
//! default 200), `--seed S` (default 1; the held-out sets use S + 1000 and S + 2000), `--cache
//! FILE` (default `target/fit_scaling_cache.csv`: every s* computed is kept there, keyed by its
//! nine ratios, so a refit recomputes nothing; delete it when the models, the EPS defaults or the
//! search change), `--min-gain F` (default 0.02) and `--max-extra K` (default 12) for the term
//! selection, `--out FILE`, `--check`. From an empty cache a run takes about two minutes on two
//! cores (some 1600 searches of s*), from a full one about twenty seconds.
//!
//! The design is a seeded Latin hypercube in log-ratio space, all nine HWA/EPS ratios of Eq. 5.3
//! in [0.5, 2] at once, on the embedded parameter set (the EPS and the excitation fixed). s* comes
//! from [`steerfeel::scaling_coefficient`] with its default settings, in parallel. The correction
//! `ln(s* / s_0)` is a polynomial in the log-ratios: the constant, the nine first-order terms and
//! the second-order terms a forward selection keeps (each must lower the residual by `--min-gain`
//! of what is left), fitted by least squares (normal equations, Cholesky). Held-out Latin
//! hypercubes (other seeds, never fitted) over [0.5, 2] and [0.25, 4] measure the accuracy of the
//! rigid body, the uncorrected and the corrected prediction; a quadratic in the log-ratios without
//! the models is the baseline. Then which ratios matter: elasticities and variance shares of ln s*
//! on the design, and one-at-a-time sweeps. Points where s* or the prediction fails are counted
//! and listed, never dropped silently. A refit whose terms equal the compiled-in ones (to 1e-12)
//! keeps their bits and the version (the file is rewritten only if its text changes); any other
//! raises the version.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use rayon::prelude::*;
use steerfeel::{
    predict_scaling, scaling_coefficient, CorrectionTerm, Parameters, ScalingConfig, ScalingCorrection, ScalingRatio,
};

#[path = "shared/splitmix.rs"]
mod splitmix;
use splitmix::SplitMix;

/// Nine ratios HWA / EPS.
type Ratios = [f64; 9];

/// The outcome of s* at one design point.
#[derive(Debug, Clone)]
enum Outcome {
    /// The searched s*.
    Ok(f64),
    /// Why the search failed.
    Failed(String),
}

/// A seeded Latin hypercube of `n` points, every ratio in `[1 / spread, spread]`, uniform in its
/// logarithm: each ratio's `n` strata are permuted at random, one point per stratum, jittered.
fn latin_hypercube(n: usize, spread: f64, seed: u64) -> Vec<Ratios> {
    let mut rng = SplitMix(seed);
    let mut columns = Vec::new();
    for _ in 0..9 {
        let mut strata: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            let j = (rng.next() * (i + 1) as f64) as usize;
            strata.swap(i, j.min(i));
        }
        let column: Vec<f64> = strata
            .iter()
            .map(|&s| {
                let u = (s as f64 + rng.next()) / n as f64; // in [0, 1)
                spread.powf(2.0 * u - 1.0)
            })
            .collect();
        columns.push(column);
    }
    (0..n).map(|i| std::array::from_fn(|d| columns[d][i])).collect()
}

/// The embedded parameter set with the HWA's nine parameters at `ratios` times the EPS's.
fn with_ratios(base: &Parameters, ratios: &Ratios) -> Parameters {
    let mut p = base.clone();
    for (ratio, r) in ScalingRatio::ALL.into_iter().zip(ratios) {
        p.set_ratio(ratio, *r).expect("an admissible value");
    }
    p
}

/// The cache key of a design point: its ratios, each to 17 significant digits.
fn key(r: &Ratios) -> String {
    r.iter().map(|v| format!("{v:.16e}")).collect::<Vec<_>>().join(",")
}

/// First line of the cache file: what its numbers are.
const CACHE_HEADER: &str =
    "# fit_scaling cache v1: s* of scaling_coefficient(ScalingConfig::default()) on the embedded set with the HWA at these ratios";

/// The cache's outcomes by key (empty if there is no cache or it is of another kind).
fn load_cache(path: &PathBuf) -> HashMap<String, Outcome> {
    let mut cache = HashMap::new();
    let Ok(text) = std::fs::read_to_string(path) else {
        return cache;
    };
    let mut lines = text.lines();
    if lines.next() != Some(CACHE_HEADER) {
        eprintln!("cache {} is of another kind: ignored", path.display());
        return cache;
    }
    for line in lines {
        let fields: Vec<&str> = line.splitn(10, ',').collect();
        if fields.len() != 10 {
            continue;
        }
        let k = fields[..9].join(",");
        let outcome = match fields[9].strip_prefix("failed:") {
            Some(reason) => Outcome::Failed(reason.to_string()),
            None => match fields[9].parse() {
                Ok(s) => Outcome::Ok(s),
                Err(_) => continue,
            },
        };
        cache.insert(k, outcome);
    }
    cache
}

/// Appends fresh outcomes to the cache (creating it with its header).
fn append_cache(path: &PathBuf, fresh: &[(String, Outcome)]) {
    if fresh.is_empty() {
        return;
    }
    if let Some(dir) = path.parent() {
        let _ = std::fs::create_dir_all(dir);
    }
    let exists = path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .expect("open the cache");
    if !exists {
        writeln!(f, "{CACHE_HEADER}").expect("write the cache");
    }
    for (k, o) in fresh {
        match o {
            Outcome::Ok(s) => writeln!(f, "{k},{s:.17e}"),
            Outcome::Failed(reason) => writeln!(f, "{k},failed:{}", reason.replace('\n', " ")),
        }
        .expect("write the cache");
    }
}

/// s* at every point (from the cache where it has them, computed in parallel otherwise).
fn evaluate(
    base: &Parameters,
    points: &[Ratios],
    cache: &mut HashMap<String, Outcome>,
    path: &PathBuf,
) -> Vec<Outcome> {
    let missing: Vec<&Ratios> = points.iter().filter(|r| !cache.contains_key(&key(r))).collect();
    if !missing.is_empty() {
        let t0 = Instant::now();
        let fresh: Vec<(String, Outcome)> = missing
            .par_iter()
            .map(|r| {
                let p = with_ratios(base, r);
                let o = match scaling_coefficient(&p, &ScalingConfig::default()) {
                    Ok(s) => Outcome::Ok(s.scaling_coefficient),
                    Err(e) => Outcome::Failed(e.to_string()),
                };
                (key(r), o)
            })
            .collect();
        eprintln!(
            "computed s* at {} points in {:.1} s",
            fresh.len(),
            t0.elapsed().as_secs_f64()
        );
        append_cache(path, &fresh);
        cache.extend(fresh);
    }
    points.iter().map(|r| cache[&key(r)].clone()).collect()
}

/// One candidate term of the correction: the product of the log-ratios it names.
type Factors = [Option<u8>; 2];

/// The value of a term at log-ratios `x`.
fn term_value(f: &Factors, x: &[f64; 9]) -> f64 {
    f.iter().flatten().fold(1.0, |acc, &i| acc * x[usize::from(i)])
}

/// A term's name, e.g. `ln(J_em)`, `ln(k_tb)^2`, `ln(J_sw) ln(k_tb)`.
fn term_name(f: &Factors) -> String {
    let name = |i: u8| format!("ln({})", ScalingRatio::ALL[usize::from(i)].symbol());
    match f {
        [None, _] => "1".into(),
        [Some(i), None] => name(*i),
        [Some(i), Some(j)] if i == j => format!("{}^2", name(*i)),
        [Some(i), Some(j)] => format!("{} {}", name(*i), name(*j)),
    }
}

/// Least squares `X b = y` over the rows' values of `terms`, by the normal equations (Cholesky).
fn least_squares(rows: &[([f64; 9], f64)], terms: &[Factors]) -> Option<Vec<f64>> {
    let p = terms.len();
    let mut a = vec![vec![0.0; p]; p];
    let mut b = vec![0.0; p];
    for (x, y) in rows {
        let v: Vec<f64> = terms.iter().map(|t| term_value(t, x)).collect();
        for i in 0..p {
            b[i] += v[i] * y;
            for j in 0..=i {
                a[i][j] += v[i] * v[j];
            }
        }
    }
    // Cholesky a = L L^T in place (lower triangle), then L z = b and L^T coef = z.
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(u, v)| u * v).sum::<f64>();
    for j in 0..p {
        let d = a[j][j] - dot(&a[j][..j], &a[j][..j]);
        if d <= 0.0 {
            return None;
        }
        let d = d.sqrt();
        a[j][j] = d;
        for i in j + 1..p {
            a[i][j] = (a[i][j] - dot(&a[i][..j], &a[j][..j])) / d;
        }
    }
    let mut z = vec![0.0; p];
    for i in 0..p {
        z[i] = (b[i] - dot(&a[i][..i], &z[..i])) / a[i][i];
    }
    let mut coef = vec![0.0; p];
    for i in (0..p).rev() {
        let tail: f64 = (i + 1..p).map(|k| a[k][i] * coef[k]).sum();
        coef[i] = (z[i] - tail) / a[i][i];
    }
    Some(coef)
}

/// Residual sum of squares of a fit.
fn rss(rows: &[([f64; 9], f64)], terms: &[Factors], coef: &[f64]) -> f64 {
    rows.iter()
        .map(|(x, y)| {
            let f: f64 = terms.iter().zip(coef).map(|(t, c)| c * term_value(t, x)).sum();
            (y - f).powi(2)
        })
        .sum()
}

/// Greedy forward selection of second-order terms on top of the constant and the nine first-order
/// ones: each round adds the term that lowers the residual most, while it lowers it by at least
/// `min_gain` of what is left, at most `max_extra` terms.
fn select_terms(rows: &[([f64; 9], f64)], min_gain: f64, max_extra: usize) -> (Vec<Factors>, Vec<f64>) {
    let mut terms: Vec<Factors> = vec![[None, None]];
    terms.extend((0..9u8).map(|i| [Some(i), None]));
    let mut coef = least_squares(rows, &terms).expect("a well-posed first-order fit");
    let mut current = rss(rows, &terms, &coef);
    let candidates: Vec<Factors> = (0..9u8)
        .flat_map(|i| (i..9u8).map(move |j| [Some(i), Some(j)]))
        .collect();
    for _ in 0..max_extra {
        let best = candidates
            .par_iter()
            .filter(|c| !terms.contains(c))
            .filter_map(|c| {
                let mut t = terms.clone();
                t.push(*c);
                let k = least_squares(rows, &t)?;
                Some((rss(rows, &t, &k), *c, k))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match best {
            Some((r, c, k)) if current - r >= min_gain * current => {
                terms.push(c);
                coef = k;
                current = r;
            }
            _ => break,
        }
    }
    (terms, coef)
}

/// Accuracy of one set of points: the rigid body (0), the uncorrected (1) and the corrected
/// prediction (2).
#[derive(Default)]
struct Accuracy {
    /// Points with both s* and a prediction.
    n: usize,
    /// Points where the search for s* failed.
    failed_search: usize,
    /// Points where the prediction failed.
    failed_prediction: usize,
    /// Sums of squared relative errors.
    sq: [f64; 3],
    /// Largest absolute relative errors.
    max: [f64; 3],
}

impl Accuracy {
    fn add(&mut self, which: usize, relative_error: f64) {
        self.sq[which] += relative_error * relative_error;
        self.max[which] = self.max[which].max(relative_error.abs());
    }
    fn rms(&self, which: usize) -> f64 {
        (self.sq[which] / self.n.max(1) as f64).sqrt()
    }
}

/// The s* and the predictions (rigid body, uncorrected, corrected with `correction`) of a set.
fn accuracy(
    base: &Parameters,
    points: &[Ratios],
    outcomes: &[Outcome],
    correction: &ScalingCorrection,
    failures: &mut Vec<String>,
    label: &str,
) -> Accuracy {
    let mut acc = Accuracy::default();
    for (r, o) in points.iter().zip(outcomes) {
        let Outcome::Ok(s) = o else {
            acc.failed_search += 1;
            if let Outcome::Failed(reason) = o {
                failures.push(format!("{label}: s* failed at ratios {}: {reason}", fmt_ratios(r)));
            }
            continue;
        };
        let p = with_ratios(base, r);
        match predict_scaling(p.eps(), p.hwa(), p.excitation()) {
            Ok(pr) => {
                acc.n += 1;
                acc.add(0, pr.rigid_body / s - 1.0);
                acc.add(1, pr.uncorrected / s - 1.0);
                acc.add(2, pr.uncorrected * correction.factor(&pr.ratios) / s - 1.0);
            }
            Err(e) => {
                acc.failed_prediction += 1;
                failures.push(format!("{label}: prediction failed at ratios {}: {e}", fmt_ratios(r)));
            }
        }
    }
    acc
}

/// Ratios for messages, four decimals each.
fn fmt_ratios(r: &Ratios) -> String {
    r.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(" ")
}

/// The data file's text.
fn data_file(c: &ScalingCorrection, fitted_on: &str, accuracy_lines: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "//! The fitted correction of the predicted scaling coefficient, `ln(s* / s_0)` as a polynomial in\n\
         //! the log-ratios `ln(HWA / EPS)` of Eq. 5.3 (Eq. F1 of `predict_scaling`). Generated by\n\
         //! `crates/steerfeel/examples/fit_scaling.rs`; do not edit by hand.\n\
         //!\n\
         //! Version {}.\n\
         //!\n\
         //! Fitted on: {fitted_on}\n\
         //!\n\
         //! Accuracy of the prediction `s_pred / s* - 1` on held-out points (never fitted):\n\
         //!\n{accuracy_lines}\
         //!\n\
         //! Refit (after a change of the models, the search, the EPS defaults or the closed form):\n\
         //!\n\
         //! ```sh\n\
         //! rm -f target/fit_scaling_cache.csv\n\
         //! cargo run --release -p steerfeel --example fit_scaling\n\
         //! ```\n",
        c.version
    );
    s.push_str("use crate::scaling::{CorrectionTerm, ScalingCorrection};\n\n");
    s.push_str("/// The compiled-in correction (a generated table, one term a line).\n#[rustfmt::skip]\n");
    s.push_str("pub(crate) const CORRECTION: ScalingCorrection = ScalingCorrection {\n");
    let _ = writeln!(s, "    version: {},", c.version);
    let _ = writeln!(s, "    fit_range: [{:?}, {:?}],", c.fit_range[0], c.fit_range[1]);
    let _ = writeln!(s, "    clamp_range: [{:?}, {:?}],", c.clamp_range[0], c.clamp_range[1]);
    let _ = writeln!(s, "    points: {},", c.points);
    let _ = writeln!(s, "    held_out_rms: {:?},", c.held_out_rms);
    let _ = writeln!(s, "    held_out_max: {:?},", c.held_out_max);
    s.push_str("    terms: &[\n");
    for t in c.terms {
        let f = |o: Option<u8>| o.map_or("None".to_string(), |i| format!("Some({i})"));
        let _ = writeln!(
            s,
            "        // {}\n        CorrectionTerm {{ factors: [{}, {}], coefficient: {:?} }},",
            term_name(&t.factors),
            f(t.factors[0]),
            f(t.factors[1]),
            t.coefficient
        );
    }
    s.push_str("    ],\n};\n");
    s
}

/// Sample, evaluate, fit, report, write.
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let points: usize = value("--points").map_or(1200, |v| v.parse().expect("--points N"));
    let held_out: usize = value("--held-out").map_or(200, |v| v.parse().expect("--held-out M"));
    let seed: u64 = value("--seed").map_or(1, |v| v.parse().expect("--seed S"));
    let cache_path = PathBuf::from(value("--cache").unwrap_or_else(|| "target/fit_scaling_cache.csv".into()));
    let out =
        PathBuf::from(value("--out").unwrap_or_else(|| "crates/steerfeel-core/data/scaling_correction.rs".into()));
    let check = args.iter().any(|a| a == "--check");
    let min_gain: f64 = value("--min-gain").map_or(0.02, |v| v.parse().expect("--min-gain F"));
    let max_extra: usize = value("--max-extra").map_or(12, |v| v.parse().expect("--max-extra K"));
    let t_start = Instant::now();

    let base = Parameters::embedded();
    let mut cache = load_cache(&cache_path);
    let design = latin_hypercube(points, 2.0, seed);
    let test_in = latin_hypercube(held_out, 2.0, seed.wrapping_add(1000));
    let test_wide = latin_hypercube(held_out, 4.0, seed.wrapping_add(2000));
    let mut all = design.clone();
    all.extend(test_in.iter().copied());
    all.extend(test_wide.iter().copied());
    let outcomes = evaluate(&base, &all, &mut cache, &cache_path);
    let (design_out, rest) = outcomes.split_at(design.len());
    let (in_out, wide_out) = rest.split_at(test_in.len());

    // The fit's rows: log-ratios and ln(s* / s_0) where both exist.
    let t_fit = Instant::now();
    let rows: Vec<([f64; 9], f64)> = design
        .par_iter()
        .zip(design_out)
        .filter_map(|(r, o)| {
            let Outcome::Ok(s) = o else { return None };
            let p = with_ratios(&base, r);
            let pr = predict_scaling(p.eps(), p.hwa(), p.excitation()).ok()?;
            Some((r.map(f64::ln), (s / pr.uncorrected).ln()))
        })
        .collect();
    let (terms, coef) = select_terms(&rows, min_gain, max_extra);
    let fitted_terms: &'static [CorrectionTerm] = Box::leak(
        terms
            .iter()
            .zip(&coef)
            .map(|(f, c)| CorrectionTerm {
                factors: *f,
                coefficient: *c,
            })
            .collect::<Vec<_>>()
            .into_boxed_slice(),
    );
    let compiled = steerfeel::SCALING_CORRECTION;
    // Unchanged: the same terms with the same coefficients but for round-off.
    let changed = compiled.terms.len() != fitted_terms.len()
        || compiled
            .terms
            .iter()
            .zip(fitted_terms)
            .any(|(a, b)| a.factors != b.factors || (a.coefficient - b.coefficient).abs() > 1e-12);
    let mut correction = ScalingCorrection {
        version: if changed {
            compiled.version + 1
        } else {
            compiled.version
        },
        fit_range: [0.5, 2.0],
        clamp_range: [0.5, 2.0],
        points: rows.len(),
        held_out_rms: 0.0,
        held_out_max: 0.0,
        terms: fitted_terms,
    };

    let mut failures = Vec::new();
    let acc_design = accuracy(&base, &design, design_out, &correction, &mut failures, "design");
    let acc_in = accuracy(&base, &test_in, in_out, &correction, &mut failures, "held-out [0.5, 2]");
    let acc_wide = accuracy(
        &base,
        &test_wide,
        wide_out,
        &correction,
        &mut failures,
        "held-out [0.25, 4]",
    );
    correction.held_out_rms = acc_in.rms(2);
    correction.held_out_max = acc_in.max[2];
    eprintln!("fit and predictions in {:.1} s", t_fit.elapsed().as_secs_f64());

    let mut report = String::new();
    let _ = writeln!(report, "|s_pred / s* - 1|      | points | s* failed | pred. failed | rigid body RMS / max | uncorrected RMS / max | corrected RMS / max |");
    let _ = writeln!(report, "|---|---|---|---|---|---|---|");
    for (name, a) in [
        ("design [0.5, 2] (fitted)", &acc_design),
        ("held-out [0.5, 2]", &acc_in),
        ("held-out [0.25, 4]", &acc_wide),
    ] {
        let _ = writeln!(
            report,
            "| {name} | {} | {} | {} | {:.2} % / {:.2} % | {:.3} % / {:.3} % | {:.3} % / {:.3} % |",
            a.n,
            a.failed_search,
            a.failed_prediction,
            100.0 * a.rms(0),
            100.0 * a.max[0],
            100.0 * a.rms(1),
            100.0 * a.max[1],
            100.0 * a.rms(2),
            100.0 * a.max[2]
        );
    }
    let _ = writeln!(
        report,
        "\ncorrection terms (ln(s*/s_0) = sum), version {}:",
        correction.version
    );
    for t in correction.terms {
        let _ = writeln!(report, "  {:>24} {:+.6}", term_name(&t.factors), t.coefficient);
    }
    // Which ratios matter: the elasticities d ln s* / d ln r of a first-order fit of ln s* itself
    // on the design, and each one's share of the variance of ln s*.
    let ln_s: Vec<([f64; 9], f64)> = design
        .iter()
        .zip(design_out)
        .filter_map(|(r, o)| match o {
            Outcome::Ok(s) => Some((r.map(f64::ln), s.ln())),
            Outcome::Failed(_) => None,
        })
        .collect();
    let linear: Vec<Factors> = std::iter::once([None, None])
        .chain((0..9u8).map(|i| [Some(i), None]))
        .collect();
    let el = least_squares(&ln_s, &linear).expect("first-order fit of ln s*");
    let mean = ln_s.iter().map(|r| r.1).sum::<f64>() / ln_s.len() as f64;
    let var = ln_s.iter().map(|r| (r.1 - mean).powi(2)).sum::<f64>() / ln_s.len() as f64;
    let var_u = (2.0f64.ln() * 2.0).powi(2) / 12.0; // variance of ln r, uniform on [-ln 2, ln 2]
                                                    // The baseline without the models: ln s* itself as a full quadratic in the log-ratios.
    let quadratic: Vec<Factors> = linear
        .iter()
        .copied()
        .chain((0..9u8).flat_map(|i| (i..9u8).map(move |j| [Some(i), Some(j)])))
        .collect();
    let q = least_squares(&ln_s, &quadratic).expect("quadratic fit of ln s*");
    let r2_full = 1.0 - rss(&ln_s, &quadratic, &q) / (var * ln_s.len() as f64);
    let baseline = |pts: &[Ratios], outs: &[Outcome]| {
        let errors: Vec<f64> = pts
            .iter()
            .zip(outs)
            .filter_map(|(r, o)| match o {
                Outcome::Ok(s) => {
                    let x = r.map(f64::ln);
                    let f: f64 = quadratic.iter().zip(&q).map(|(t, c)| c * term_value(t, &x)).sum();
                    Some(f.exp() / s - 1.0)
                }
                Outcome::Failed(_) => None,
            })
            .collect();
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len().max(1) as f64).sqrt();
        (rms, errors.iter().fold(0.0f64, |m, e| m.max(e.abs())))
    };
    let (b_in, b_wide) = (baseline(&test_in, in_out), baseline(&test_wide, wide_out));
    let _ = writeln!(
        report,
        "\nbaseline without the models, ln s* as a full quadratic (55 terms) in the log-ratios: held-out [0.5, 2] \
         RMS {:.2} % / max {:.2} %, [0.25, 4] RMS {:.2} % / max {:.2} %",
        100.0 * b_in.0,
        100.0 * b_in.1,
        100.0 * b_wide.0,
        100.0 * b_wide.1
    );
    let _ = writeln!(
        report,
        "\nwhich ratios matter (design, ln s* on the log-ratios; std of ln s* = {:.4}; full quadratic R^2 = {:.4}):",
        var.sqrt(),
        r2_full
    );
    let _ = writeln!(
        report,
        "  ratio | elasticity d ln s*/d ln r | first-order share | total share (its quadratic terms) | correction's first-order coefficient"
    );
    let rss_full = rss(&ln_s, &quadratic, &q);
    for i in 0..9u8 {
        let k = usize::from(i);
        let share = el[k + 1] * el[k + 1] * var_u / var;
        // Total share: what the full quadratic loses without every term that involves ratio i.
        let without: Vec<Factors> = quadratic.iter().copied().filter(|f| !f.contains(&Some(i))).collect();
        let qw = least_squares(&ln_s, &without).expect("reduced quadratic fit");
        let total = (rss(&ln_s, &without, &qw) - rss_full) / (var * ln_s.len() as f64);
        let corr = correction
            .terms
            .iter()
            .find(|t| t.factors == [Some(i), None])
            .map_or(0.0, |t| t.coefficient);
        let _ = writeln!(
            report,
            "  {:>5} | {:+.4} | {:>5.1} % | {:>5.1} % | {:+.5}",
            ScalingRatio::ALL[k].symbol(),
            el[k + 1],
            100.0 * share,
            100.0 * total,
            corr
        );
    }
    // One ratio at a time over [0.5, 2], the others at 1: the prediction's range (25 points), and
    // s* at the ends.
    let _ = writeln!(
        report,
        "\none at a time (the others at 1): s_pred at 0.5 / 1 / 2, its min and max over [0.5, 2] (25 points), s* at 0.5 / 2"
    );
    let sweep: Vec<f64> = (0..25).map(|k| 2f64.powf(-1.0 + k as f64 / 12.0)).collect();
    let ends: Vec<Ratios> = (0..9)
        .flat_map(|i| {
            [0.5, 2.0].map(|v| {
                let mut r = [1.0; 9];
                r[i] = v;
                r
            })
        })
        .collect();
    let end_s = evaluate(&base, &ends, &mut cache, &cache_path);
    for i in 0..9 {
        let s_at: Vec<f64> = sweep
            .par_iter()
            .map(|&v| {
                let mut r = [1.0; 9];
                r[i] = v;
                let p = with_ratios(&base, &r);
                predict_scaling(p.eps(), p.hwa(), p.excitation()).map_or(f64::NAN, |pr| pr.scaling_coefficient)
            })
            .collect();
        let (lo, hi) = s_at
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let star = |j: usize| match &end_s[2 * i + j] {
            Outcome::Ok(s) => format!("{s:.4}"),
            Outcome::Failed(_) => "failed".into(),
        };
        let _ = writeln!(
            report,
            "  {:>5} | {:.4} / {:.4} / {:.4} | min {:.4} max {:.4} | s* {} / {}",
            ScalingRatio::ALL[i].symbol(),
            s_at[0],
            s_at[12],
            s_at[24],
            lo,
            hi,
            star(0),
            star(1)
        );
    }
    if !failures.is_empty() {
        let _ = writeln!(report, "\nfailures ({}):", failures.len());
        for f in &failures {
            let _ = writeln!(report, "  {f}");
        }
    }
    print!("{report}");

    let fitted_on = format!(
        "{} points of a Latin hypercube (seed {seed}) in log-ratio space, all nine ratios in [0.5, 2] at once,\n\
         //! on the embedded parameter set (`params/paper.toml`; the EPS and the excitation fixed), s* from\n\
         //! `scaling_coefficient` with `ScalingConfig::default()` (left out: {} points where s* or the prediction\n\
         //! failed). Terms: the constant, the nine first-order ones, and the second-order ones a forward selection\n\
         //! kept (each lowering the residual by at least {:.0} % of what was left). Each ratio is clamped to\n\
         //! [{}, {}] before the polynomial is evaluated.",
        rows.len(),
        design.len() - rows.len(),
        100.0 * min_gain,
        correction.clamp_range[0],
        correction.clamp_range[1],
    );
    let mut lines = String::new();
    for (name, a) in [
        (format!("[0.5, 2], {} points (seed {})", acc_in.n, seed + 1000), &acc_in),
        (
            format!("[0.25, 4], {} points (seed {})", acc_wide.n, seed + 2000),
            &acc_wide,
        ),
    ] {
        let _ = writeln!(
            lines,
            "//! - {name}: uncorrected RMS {:.3} %, max {:.3} %; corrected RMS {:.3} %, max {:.3} %; s* failed at {}, the prediction at {}.",
            100.0 * a.rms(1),
            100.0 * a.max[1],
            100.0 * a.rms(2),
            100.0 * a.max[2],
            a.failed_search,
            a.failed_prediction
        );
    }
    if check {
        eprintln!(
            "--check: {} not written (version would be {})",
            out.display(),
            correction.version
        );
    } else {
        // Unchanged terms keep their compiled-in bits and version; the file is rewritten only if
        // its text (the header's numbers or wording) differs.
        if !changed {
            correction.terms = compiled.terms;
        }
        let text = data_file(&correction, &fitted_on, &lines);
        if std::fs::read_to_string(&out).ok().as_deref() == Some(text.as_str()) {
            eprintln!("{} is up to date (version {})", out.display(), correction.version);
        } else {
            std::fs::write(&out, text).expect("write the data file");
            eprintln!("wrote {} (version {})", out.display(), correction.version);
        }
    }
    eprintln!("total {:.1} s", t_start.elapsed().as_secs_f64());
}
