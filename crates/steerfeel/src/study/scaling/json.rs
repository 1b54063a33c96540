//! The scaling study's JSON values that the command line prints and Python's functions return
//! alike, built once here so the two cannot drift: the prediction of `steerfeel scaling predict
//! --json` ([`prediction_json`]) and a design's Sobol' indices of `steerfeel scaling indices
//! --json` and `indices.json` ([`indices_json`]).

use serde_json::{json, Value};
use steerfeel_core::{ScalingPrediction, ScalingRatio, SCALING_CORRECTION};

use super::design::Design;
use super::sobol::{Estimate, SobolIndices};
use super::ScalingResult;

/// The predicted scaling coefficient (the reduced models of both systems and the fitted
/// correction, [`steerfeel_core::predict_scaling`]): `predicted` (s*), `predicted_amplitude`
/// [N m], `uncorrected` (the reduced models' s*), `correction` (its factor) and
/// `correction_version`, `in_fit_range`, `rigid_body`, `settled_angle_ratio`, `tau_hwa` [s],
/// `eps_damping`, `hwa_damping` (damping ratios), `hwa_torsion_frequency` [rad/s] and `ratios`
/// (the nine HWA/EPS ratios of Eq. 5.3 by symbol); with the searched s* of the full models
/// (`searched`) also `searched`, `searched_amplitude` [N m], `searched_error_pct` [%] and
/// `relative_difference` (predicted / searched - 1).
pub fn prediction_json(prediction: &ScalingPrediction, searched: Option<&ScalingResult>) -> Value {
    let ratios: serde_json::Map<String, Value> = ScalingRatio::ALL
        .iter()
        .zip(prediction.ratios)
        .map(|(r, v)| (r.symbol().to_string(), json!(v)))
        .collect();
    let mut out = json!({
        "predicted": prediction.scaling_coefficient,
        "predicted_amplitude": prediction.amplitude,
        "uncorrected": prediction.uncorrected,
        "correction": prediction.correction,
        "correction_version": SCALING_CORRECTION.version,
        "in_fit_range": prediction.in_fit_range,
        "rigid_body": prediction.rigid_body,
        "settled_angle_ratio": prediction.settled_angle_ratio,
        "tau_hwa": prediction.tau_hwa,
        "eps_damping": prediction.eps_damping,
        "hwa_damping": prediction.hwa_damping,
        "hwa_torsion_frequency": prediction.hwa_torsion_frequency,
        "ratios": ratios,
    });
    if let Some(s) = searched {
        out["searched"] = json!(s.scaling_coefficient);
        out["searched_amplitude"] = json!(s.amplitude);
        out["searched_error_pct"] = json!(s.mean_relative_error_pct);
        out["relative_difference"] = json!(prediction.scaling_coefficient / s.scaling_coefficient - 1.0);
    }
    out
}

fn estimate_json(e: &Estimate) -> Value {
    json!({"value": e.value, "conf": e.conf, "low": e.low, "high": e.high})
}

/// A design's Sobol' indices (`indices.json`): the settings (`samples`, `dropped`, `mean`,
/// `variance` of s*, `resamples`, `confidence`, `bootstrap_seed`) and per factor (`factors`, in
/// the design's order) its `factor` symbol, `label`, `path`, and its `first_order` and `total`
/// index, each `{"value", "conf" (the interval's half-width), "low", "high" (the bootstrap
/// percentile interval)}`.
pub fn indices_json(design: &Design, indices: &SobolIndices) -> Value {
    json!({
        "samples": indices.samples,
        "dropped": indices.dropped,
        "mean": indices.mean,
        "variance": indices.variance,
        "resamples": indices.bootstrap.resamples,
        "confidence": indices.bootstrap.confidence,
        "bootstrap_seed": indices.bootstrap.seed,
        "factors": design.factors.iter().zip(&indices.factors).map(|(f, i)| json!({
            "factor": f.symbol(),
            "label": f.label(),
            "path": f.path(),
            "first_order": estimate_json(&i.first),
            "total": estimate_json(&i.total),
        })).collect::<Vec<_>>(),
    })
}
