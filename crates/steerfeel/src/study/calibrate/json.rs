//! A calibration as one JSON value, the keys `steerfeel calibrate --json` prints and Python's
//! `calibrate()` returns alike (built once here so the two cannot drift).

use serde_json::{json, Value};

use super::CalibrationResult;

/// The fit `r`: `start_cost` and `cost` (the weighted sum of squared residuals at the start and
/// the end), `evaluations`, `failed_evaluations` (simulations that failed, given a large cost),
/// `targets` (per target its `name`, `target` value (null for a trajectory), `fitted` value,
/// `residual` (points or percent) and `weight`) and `parameters` (per free parameter its
/// `path`, `start`, `fitted`, `lower` and `upper` bound, in its SI unit, and `at_bound`: the
/// fit ended within 0.1 % of the range of a bound).
pub fn calibration_json(r: &CalibrationResult) -> Value {
    let targets: Vec<Value> = r
        .targets
        .iter()
        .map(|t| {
            json!({
                "name": t.name,
                "target": if t.target.is_nan() { Value::Null } else { json!(t.target) },
                "fitted": t.fitted,
                "residual": t.residual,
                "weight": t.weight,
            })
        })
        .collect();
    let parameters: Vec<Value> = r
        .parameters
        .iter()
        .map(|p| {
            json!({
                "path": p.path,
                "start": p.start,
                "fitted": p.fitted,
                "lower": p.lower,
                "upper": p.upper,
                "at_bound": p.at_bound,
            })
        })
        .collect();
    json!({
        "start_cost": r.start_cost,
        "cost": r.cost,
        "evaluations": r.evaluations,
        "failed_evaluations": r.failed_evaluations,
        "targets": targets,
        "parameters": parameters,
    })
}
