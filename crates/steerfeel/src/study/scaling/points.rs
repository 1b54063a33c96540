//! A study's `points.csv`, one row per evaluated design point: `index`, `block`, every factor's
//! value (its symbol as the column), then `s` (s*), `s_predicted` (the predicted s*, empty
//! where the prediction has no answer), `amplitude` (T_em'Amp [N m]),
//! `mean_relative_error_pct`, `excitation_window_error_pct`, `tau_hwa` [s], `criterion_met`,
//! `hwa_runs`, `status` (`ok` or `failed`) and `reason` (why it failed; empty when ok). The
//! result fields of a failed point are empty. Numbers are written in their shortest round-trip
//! form, so reading a file back gives the same numbers, bit for bit, and writing them again the
//! same bytes: merged shards (from `steerfeel scaling --shard`, the Python bindings or a Dask
//! run) equal the single run byte for byte.

use crate::error::{Error, Result};
use crate::io::number_text;
use crate::study::scaling::{Block, Design, Outcome, PointResult};
use crate::ScalingResult;

/// The result columns after the factors.
const RESULT_COLUMNS: [&str; 10] = [
    "s",
    "s_predicted",
    "amplitude",
    "mean_relative_error_pct",
    "excitation_window_error_pct",
    "tau_hwa",
    "criterion_met",
    "hwa_runs",
    "status",
    "reason",
];

/// The header of `points.csv` for a study over the factors with these symbols.
pub fn points_header<S: AsRef<str>>(factor_symbols: &[S]) -> Vec<String> {
    ["index", "block"]
        .into_iter()
        .map(String::from)
        .chain(factor_symbols.iter().map(|f| f.as_ref().to_string()))
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// `points.csv` of `results` (points of `design`, in the order given) as bytes.
pub fn points_csv(design: &Design, results: &[PointResult]) -> Result<Vec<u8>> {
    let symbols: Vec<&str> = design.factors.iter().map(|f| f.symbol()).collect();
    let csv_error = |e: csv::Error| Error::Malformed {
        file: "points.csv".into(),
        message: e.to_string(),
    };
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(points_header(&symbols)).map_err(csv_error)?;
    for r in results {
        let point = design.points.get(r.index).ok_or_else(|| Error::Malformed {
            file: "points.csv".into(),
            message: format!("result for point {} of a design of {} points", r.index, design.len()),
        })?;
        let mut fields = vec![r.index.to_string(), point.block.label(&design.factors)];
        fields.extend(point.values.iter().map(|&v| number_text(v)));
        let predicted = r.predicted.map(number_text).unwrap_or_default();
        match &r.outcome {
            Outcome::Done(s) => {
                fields.push(number_text(s.scaling_coefficient));
                fields.push(predicted);
                fields.extend(
                    [
                        s.amplitude,
                        s.mean_relative_error_pct,
                        s.excitation_window_error_pct,
                        s.tau_hwa,
                    ]
                    .iter()
                    .map(|&v| number_text(v)),
                );
                fields.extend([
                    s.criterion_met.to_string(),
                    s.hwa_runs.to_string(),
                    "ok".into(),
                    String::new(),
                ]);
            }
            Outcome::Failed(reason) => {
                fields.push(String::new());
                fields.push(predicted);
                fields.extend(std::iter::repeat_n(String::new(), 6));
                fields.extend(["failed".to_string(), reason.clone()]);
            }
        }
        writer.write_record(&fields).map_err(csv_error)?;
    }
    writer.into_inner().map_err(|e| Error::Malformed {
        file: "points.csv".into(),
        message: e.to_string(),
    })
}

/// One row of `points.csv` read back: the point's index, block label, factor values and outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct PointRow {
    /// The point's index in its design.
    pub index: usize,
    /// Its block label (`A`, `B`, `AB:<symbol>` or a sweep's factor).
    pub block: String,
    /// Its factor values, in the study's factor order.
    pub values: Vec<f64>,
    /// Its outcome.
    pub result: PointResult,
}

/// Reads the bytes of a `points.csv` (named `file` in errors) of a study over the factors with
/// these symbols, checking its header and every field.
pub fn read_points<S: AsRef<str>>(bytes: &[u8], file: &str, factor_symbols: &[S]) -> Result<Vec<PointRow>> {
    let malformed = |message: String| Error::Malformed {
        file: file.to_string(),
        message,
    };
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(bytes);
    let expected = points_header(factor_symbols);
    let got: Vec<String> = reader
        .headers()
        .map_err(|e| malformed(format!("no CSV header ({e})")))?
        .iter()
        .map(String::from)
        .collect();
    if got != expected {
        return Err(malformed(format!(
            "header `{}` does not fit the study (expected `{}`)",
            got.join(","),
            expected.join(",")
        )));
    }
    let k = factor_symbols.len();
    let mut rows = Vec::new();
    for (line, record) in reader.records().enumerate() {
        let bad = |what: String| malformed(format!("row {}: {what}", line + 1));
        let record = record.map_err(|e| bad(e.to_string()))?;
        let field = |i: usize| record.get(i).unwrap_or("");
        // A finite number: `NaN`, `inf` and an overflowing `1e999` parse as f64 but are no result.
        let number = |i: usize| -> Result<f64> {
            match field(i).parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(v) => Err(bad(format!(
                    "`{}` in column {} is {v}: expected a finite number",
                    field(i),
                    expected[i]
                ))),
                Err(_) => Err(bad(format!("`{}` in column {} is not a number", field(i), expected[i]))),
            }
        };
        let index: usize = field(0)
            .parse()
            .map_err(|_| bad("the index is not a whole number".into()))?;
        let values = (0..k).map(|i| number(2 + i)).collect::<Result<Vec<f64>>>()?;
        let at = 2 + k;
        let predicted = match field(at + 1) {
            "" => None,
            _ => Some(number(at + 1)?),
        };
        let outcome = match field(at + 8) {
            "ok" => Outcome::Done(ScalingResult {
                scaling_coefficient: number(at)?,
                amplitude: number(at + 2)?,
                mean_relative_error_pct: number(at + 3)?,
                excitation_window_error_pct: number(at + 4)?,
                tau_hwa: number(at + 5)?,
                criterion_met: match field(at + 6) {
                    "true" => true,
                    "false" => false,
                    _ => return Err(bad("criterion_met is neither true nor false".into())),
                },
                hwa_runs: field(at + 7)
                    .parse()
                    .map_err(|_| bad("hwa_runs is not a whole number".into()))?,
            }),
            "failed" => Outcome::Failed(field(at + 9).to_string()),
            other => return Err(bad(format!("status `{other}` is neither ok nor failed"))),
        };
        rows.push(PointRow {
            index,
            block: field(1).to_string(),
            values,
            result: PointResult {
                index,
                outcome,
                predicted,
            },
        });
    }
    Ok(rows)
}

/// Checks that `rows` (read from `file`) are points of `design`: each row's block and factor
/// values those of the design's point of the same index, bit for bit.
pub fn check_points(rows: &[PointRow], design: &Design, file: &str) -> Result<()> {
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
            return Err(Error::Malformed {
                file: file.to_string(),
                message: format!(
                    "point {} is not the study's point of that index (another design, range, seed or \
                     parameter set?)",
                    row.index
                ),
            });
        }
    }
    Ok(())
}
