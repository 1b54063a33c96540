//! What a scaling study reports: the summary (text on stdout, JSON in `study.json` and with
//! `--json`), and a design's indices as `indices.csv` and `indices.json`.

use std::fmt::Write as _;

use anyhow::Result;
use serde_json::{json, Value};
use steerfeel::scaling::{
    indices_json, prediction_accuracy, sweeps, Design, DesignKind, Estimate, FactorSweep, PointResult, SobolIndices,
};

use crate::output::Csv;

/// The sweep of one factor, summarised.
struct SweepSummary {
    /// s* at the base value.
    base: Option<f64>,
    /// s* at the range's ends.
    ends: (Option<f64>, Option<f64>),
    /// Smallest and largest s*.
    extremes: Option<(f64, f64)>,
    /// d ln s* / d ln x at the base value, from its two neighbours in the sweep.
    elasticity: Option<f64>,
}

fn summarise(sweep: &FactorSweep, base_value: f64) -> SweepSummary {
    let n = sweep.values.len();
    let elasticity = sweep.values.iter().position(|&v| v == base_value).and_then(|i| {
        let (lo, hi) = (i.checked_sub(1)?, (i + 1 < n).then_some(i + 1)?);
        let (s_lo, s_hi) = (sweep.scaling[lo]?, sweep.scaling[hi]?);
        Some((s_hi / s_lo).ln() / (sweep.values[hi] / sweep.values[lo]).ln())
    });
    SweepSummary {
        base: sweep.at(base_value),
        ends: (
            sweep.scaling.first().copied().flatten(),
            sweep.scaling.last().copied().flatten(),
        ),
        extremes: sweep.extremes(),
        elasticity,
    }
}

/// Percent change of `s` from `base`.
fn change_pct(s: Option<f64>, base: Option<f64>) -> Option<f64> {
    Some(100.0 * (s? / base? - 1.0))
}

/// `indices.csv`: `factor,S1,S1_conf,S1_low,S1_high,ST,ST_conf,ST_low,ST_high`.
pub fn indices_csv(design: &Design, indices: &SobolIndices) -> Result<Vec<u8>> {
    let mut csv = Csv::new(&[
        "factor", "S1", "S1_conf", "S1_low", "S1_high", "ST", "ST_conf", "ST_low", "ST_high",
    ])?;
    for (f, i) in design.factors.iter().zip(&indices.factors) {
        let mut fields = vec![f.symbol().to_string()];
        for e in [i.first, i.total] {
            fields.extend([e.value, e.conf, e.low, e.high].iter().map(f64::to_string));
        }
        csv.record(fields)?;
    }
    csv.into_bytes()
}

/// The number of points that did not fail and that did.
fn counts(results: &[PointResult]) -> (usize, usize) {
    let ok = results.iter().filter(|r| r.outcome.result().is_some()).count();
    (ok, results.len() - ok)
}

/// The summary of a run's results (a shard's, or the whole study's): counts; for a sweep each
/// factor's s* curve; for a design the spread of s* and, when given, the indices.
pub fn summary_json(design: &Design, results: &[PointResult], indices: Option<&Result<SobolIndices>>) -> Value {
    let (ok, failed) = counts(results);
    let mut out = json!({"points": results.len(), "ok": ok, "failed": failed});
    let s: Vec<f64> = results.iter().filter_map(|r| r.outcome.scaling_coefficient()).collect();
    if !s.is_empty() {
        let mean = s.iter().sum::<f64>() / s.len() as f64;
        let sd = (s.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / s.len() as f64).sqrt();
        out["scaling_coefficient"] = json!({
            "mean": mean,
            "sd": sd,
            "min": s.iter().copied().fold(f64::INFINITY, f64::min),
            "max": s.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        });
    }
    if let DesignKind::Sweep { .. } = design.kind {
        let factors: Vec<Value> = sweeps(design, results)
            .iter()
            .map(|sweep| {
                let f = design.factors[sweep.position];
                let base_value = design.base_values[sweep.position];
                let sum = summarise(sweep, base_value);
                json!({
                    "factor": f.symbol(),
                    "label": f.label(),
                    "path": f.path(),
                    "base_value": base_value,
                    "values": sweep.values,
                    "scaling_coefficient": sweep.scaling,
                    "at_base": sum.base,
                    "min": sum.extremes.map(|e| e.0),
                    "max": sum.extremes.map(|e| e.1),
                    "change_pct_at_lower": change_pct(sum.ends.0, sum.base),
                    "change_pct_at_upper": change_pct(sum.ends.1, sum.base),
                    "elasticity_at_base": sum.elasticity,
                })
            })
            .collect();
        out["factors"] = Value::Array(factors);
    }
    if let Some(a) = prediction_accuracy(results) {
        out["prediction"] = json!({
            "points": a.points,
            "rms_relative_error": a.rms,
            "max_relative_error": a.max,
            "worst_index": a.worst_index,
        });
    }
    let missed = results
        .iter()
        .filter(|r| r.outcome.result().is_some_and(|s| !s.criterion_met))
        .count();
    out["criterion_missed"] = json!(missed);
    match indices {
        Some(Ok(i)) => out["indices"] = indices_json(design, i),
        Some(Err(e)) => out["indices_error"] = json!(format!("{e:#}")),
        None => {}
    }
    out
}

/// Most failed points listed by the text summary.
const MAX_LISTED: usize = 10;

/// A number with four decimals, or `-`.
fn num(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{x:.4}"))
}

/// The text summary on stdout.
pub fn text(design: &Design, results: &[PointResult], indices: Option<&Result<SobolIndices>>) -> String {
    let mut t = String::new();
    let (ok, failed) = counts(results);
    let factors: Vec<&str> = design.factors.iter().map(|f| f.symbol()).collect();
    let _ = writeln!(
        t,
        "{} points evaluated ({ok} ok, {failed} failed) of {} in the design; factors {}",
        results.len(),
        design.len(),
        factors.join(", ")
    );
    match design.kind {
        DesignKind::Sweep { .. } => {
            let all = sweeps(design, results);
            let _ = writeln!(t, "\ns* one factor at a time (the others at their base values):\n");
            let mut last_header = None;
            for sweep in &all {
                if sweep.values.is_empty() {
                    continue;
                }
                let header: String = sweep
                    .values
                    .iter()
                    .map(|v| format!("{:>9}", format!("{v:.4}")))
                    .collect();
                if last_header.as_ref() != Some(&header) {
                    let _ = writeln!(t, "{:<18}{header}   change at ends   d ln s/d ln x", "value");
                    last_header = Some(header);
                }
                let f = design.factors[sweep.position];
                let base_value = design.base_values[sweep.position];
                let sum = summarise(sweep, base_value);
                let row: String = sweep.scaling.iter().map(|s| format!("{:>9}", num(*s))).collect();
                let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{x:+.2} %"));
                let _ = writeln!(
                    t,
                    "{:<18}{row}   {:>8} {:>8}   {:>8}",
                    f.label(),
                    pct(change_pct(sum.ends.0, sum.base)),
                    pct(change_pct(sum.ends.1, sum.base)),
                    sum.elasticity.map_or("-".into(), |e| format!("{e:+.4}"))
                );
            }
        }
        _ => {
            let s: Vec<f64> = results.iter().filter_map(|r| r.outcome.scaling_coefficient()).collect();
            if !s.is_empty() {
                let mean = s.iter().sum::<f64>() / s.len() as f64;
                let sd = (s.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / s.len() as f64).sqrt();
                let (lo, hi) = s
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
                let _ = writeln!(t, "s*: mean {mean:.4}, sd {sd:.4}, min {lo:.4}, max {hi:.4}");
            }
        }
    }
    if let Some(a) = prediction_accuracy(results) {
        let _ = writeln!(
            t,
            "\npredicted s* against searched ({} points): RMS {:.2} %, max {:.2} % (point {})",
            a.points,
            100.0 * a.rms,
            100.0 * a.max,
            a.worst_index
        );
    }
    let missed = results
        .iter()
        .filter(|r| r.outcome.result().is_some_and(|s| !s.criterion_met))
        .count();
    if missed > 0 {
        let _ = writeln!(
            t,
            "the best pulse misses the 5 % criterion of Eq. 4.1 at {missed} of {ok} points (criterion_met = false in points.csv)"
        );
    }
    match indices {
        Some(Ok(i)) => {
            let _ = writeln!(
                t,
                "\nSobol' indices of s* ({} base samples used, {} left out; {} % bootstrap percentile \
                 intervals, {} resamples):\n",
                i.samples,
                i.dropped,
                i.bootstrap.confidence * 100.0,
                i.bootstrap.resamples
            );
            let _ = writeln!(
                t,
                "{:<18}{:>8} {:>20}   {:>8} {:>20}",
                "factor", "S1", "interval", "ST", "interval"
            );
            for (f, x) in design.factors.iter().zip(&i.factors) {
                let iv = |e: &Estimate| format!("[{:.4}, {:.4}]", e.low, e.high);
                let _ = writeln!(
                    t,
                    "{:<18}{:>8.4} {:>20}   {:>8.4} {:>20}",
                    f.label(),
                    x.first.value,
                    iv(&x.first),
                    x.total.value,
                    iv(&x.total)
                );
            }
        }
        Some(Err(e)) => {
            let _ = writeln!(t, "\nno Sobol' indices: {e:#}");
        }
        None => {}
    }
    let failures: Vec<(usize, &str)> = results
        .iter()
        .filter_map(|r| match &r.outcome {
            steerfeel::scaling::Outcome::Failed(reason) => Some((r.index, reason.as_str())),
            _ => None,
        })
        .collect();
    if !failures.is_empty() {
        let _ = writeln!(t);
    }
    for (index, reason) in failures.iter().take(MAX_LISTED) {
        let _ = writeln!(t, "point {index} failed: {reason}");
    }
    if failures.len() > MAX_LISTED {
        let _ = writeln!(
            t,
            "... and {} more failed points (status `failed` in points.csv)",
            failures.len() - MAX_LISTED
        );
    }
    t
}
