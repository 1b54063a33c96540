//! An identification as one JSON value, the keys `steerfeel identify --json` prints and Python's
//! `identify()` returns alike (built once here so the two cannot drift).

use serde_json::{json, Map, Value};

use super::Identification;

/// The identification `r`: `parameters` (per free parameter its `path`, `start`, `estimate`,
/// `std` (standard error) and `ci95` (the 95 % interval), in the parameter's SI unit),
/// `correlation` (the estimates' correlation matrix, the parameters' order), `residual_rms` and
/// `noise` (per measured column, in its unit), `warnings`, `iterations`, `converged`, and for an
/// HWA `scaling_coefficient` (`{"estimate", "ci95"}`: s* of the fitted set with the interval
/// the covariance gives).
pub fn report_json(r: &Identification) -> Value {
    let parameters: Vec<Value> = r
        .parameters
        .iter()
        .map(|p| json!({"path": p.path, "start": p.start, "estimate": p.estimate, "std": p.std, "ci95": p.ci95}))
        .collect();
    let rms: Map<String, Value> = r
        .columns
        .iter()
        .map(|c| (c.name.clone(), json!(c.residual_rms)))
        .collect();
    let noise: Map<String, Value> = r.columns.iter().map(|c| (c.name.clone(), json!(c.noise))).collect();
    let mut doc = json!({
        "parameters": parameters,
        "correlation": r.correlation,
        "residual_rms": rms,
        "noise": noise,
        "warnings": r.warnings,
        "iterations": r.iterations,
        "converged": r.converged,
    });
    if let Some(sc) = &r.scaling {
        doc["scaling_coefficient"] = json!({"estimate": sc.estimate, "ci95": sc.ci95});
    }
    doc
}
