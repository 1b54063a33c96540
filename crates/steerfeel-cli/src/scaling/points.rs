//! `points.csv`, one row per evaluated design point: `index`, `block`, every factor's value (its
//! symbol as the column), then `s` (s*), `amplitude` (T_em'Amp [N m]),
//! `mean_relative_error_pct`, `excitation_window_error_pct`, `tau_hwa` [s], `criterion_met`,
//! `hwa_runs`, `status` (`ok` or `failed`) and `reason` (why it failed; empty when ok). The
//! result fields of a failed point are empty. Numbers are written in their shortest round-trip
//! form, so reading a file back gives the same numbers, bit for bit, and writing them again the
//! same bytes (which is how merged shards equal the single run).

use std::path::Path;

use anyhow::{Context, Result};
use steerfeel::scaling::{Block, Design, Outcome, PointResult};
use steerfeel::ScalingResult;

use crate::output::Csv;
use crate::BadInput;

/// The result columns after the factors.
const RESULT_COLUMNS: [&str; 9] = [
    "s",
    "amplitude",
    "mean_relative_error_pct",
    "excitation_window_error_pct",
    "tau_hwa",
    "criterion_met",
    "hwa_runs",
    "status",
    "reason",
];

/// The header of a design's `points.csv`.
pub fn header(design: &Design) -> Vec<String> {
    ["index", "block"]
        .into_iter()
        .map(String::from)
        .chain(design.factors.iter().map(|f| f.symbol().to_string()))
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// `points.csv` of `results` (points of `design`) as bytes.
pub fn to_csv(design: &Design, results: &[PointResult]) -> Result<Vec<u8>> {
    let mut csv = Csv::new(&header(design))?;
    for r in results {
        let point = &design.points[r.index];
        let mut fields = vec![r.index.to_string(), point.block.label(&design.factors)];
        fields.extend(point.values.iter().map(f64::to_string));
        match &r.outcome {
            Outcome::Done(s) => {
                fields.extend(
                    [
                        s.scaling_coefficient,
                        s.amplitude,
                        s.mean_relative_error_pct,
                        s.excitation_window_error_pct,
                        s.tau_hwa,
                    ]
                    .iter()
                    .map(f64::to_string),
                );
                fields.extend([
                    s.criterion_met.to_string(),
                    s.hwa_runs.to_string(),
                    "ok".into(),
                    String::new(),
                ]);
            }
            Outcome::Failed(reason) => {
                fields.extend(std::iter::repeat_n(String::new(), 7));
                fields.extend(["failed".to_string(), reason.clone()]);
            }
        }
        csv.record(fields)?;
    }
    csv.into_bytes()
}

/// One row read back: the point's index, block label, factor values and outcome.
pub struct Row {
    /// The point's index.
    pub index: usize,
    /// Its block label.
    pub block: String,
    /// Its factor values.
    pub values: Vec<f64>,
    /// Its outcome.
    pub result: PointResult,
}

/// Reads `points.csv` of a study over `factors` (symbols), checking its header.
pub fn read(path: &Path, factors: &[String]) -> Result<Vec<Row>> {
    let text = std::fs::read(path).map_err(|e| {
        BadInput(format!(
            "{}: cannot read ({e}); is its folder the --out of a scaling run?",
            path.display()
        ))
    })?;
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_slice());
    let expected: Vec<String> = ["index", "block"]
        .into_iter()
        .map(String::from)
        .chain(factors.iter().cloned())
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect();
    let got: Vec<String> = reader
        .headers()
        .with_context(|| format!("{}: no CSV header", path.display()))?
        .iter()
        .map(String::from)
        .collect();
    if got != expected {
        return Err(BadInput(format!(
            "{}: header `{}` does not fit the study (expected `{}`)",
            path.display(),
            got.join(","),
            expected.join(",")
        ))
        .into());
    }
    let k = factors.len();
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let record = record.with_context(|| format!("{}: row {}", path.display(), line + 1))?;
        let bad = |what: &str| BadInput(format!("{}: row {}: {what}", path.display(), line + 1));
        let field = |i: usize| record.get(i).unwrap_or("");
        let number = |i: usize| -> Result<f64> {
            field(i)
                .parse::<f64>()
                .map_err(|_| bad(&format!("`{}` in column {} is not a number", field(i), expected[i])).into())
        };
        let index: usize = field(0).parse().map_err(|_| bad("the index is not a whole number"))?;
        let values = (0..k).map(|i| number(2 + i)).collect::<Result<Vec<f64>>>()?;
        let at = 2 + k;
        let outcome = match field(at + 7) {
            "ok" => Outcome::Done(ScalingResult {
                scaling_coefficient: number(at)?,
                amplitude: number(at + 1)?,
                mean_relative_error_pct: number(at + 2)?,
                excitation_window_error_pct: number(at + 3)?,
                tau_hwa: number(at + 4)?,
                criterion_met: match field(at + 5) {
                    "true" => true,
                    "false" => false,
                    _ => return Err(bad("criterion_met is neither true nor false").into()),
                },
                hwa_runs: field(at + 6)
                    .parse()
                    .map_err(|_| bad("hwa_runs is not a whole number"))?,
            }),
            "failed" => Outcome::Failed(field(at + 8).to_string()),
            other => return Err(bad(&format!("status `{other}` is neither ok nor failed")).into()),
        };
        rows.push(Row {
            index,
            block: field(1).to_string(),
            values,
            result: PointResult { index, outcome },
        });
    }
    Ok(rows)
}

/// Checks that `rows` are points of `design`: each row's block and factor values those of the
/// design's point of the same index, bit for bit.
pub fn check_against(rows: &[Row], design: &Design, path: &Path) -> Result<()> {
    for row in rows {
        let fits = design.points.get(row.index).is_some_and(|p| {
            Block::parse(&row.block, &design.kind, &design.factors) == Some(p.block)
                && p.values.len() == row.values.len()
                && p.values
                    .iter()
                    .zip(&row.values)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        });
        if !fits {
            return Err(BadInput(format!(
                "{}: point {} is not the study's point of that index (another design, range, seed or \
                 parameter set?)",
                path.display(),
                row.index
            ))
            .into());
        }
    }
    Ok(())
}
