//! The feel report as one JSON value, the keys `steerfeel feel --json` prints and Python's
//! `feel()` returns alike: the report, the sweep, each figure in the field's units and the
//! published values, the stability analysis and map when run (the front ends add where their
//! inputs came from).

use crate::study::feel::compare::{FeelReport, SbwComparison};
use crate::study::feel::map::StabilityMap;
use crate::study::feel::stability::StrategyStability;
use crate::study::feel::table::{comparison_rows, PUBLISHED_VALUES};

/// The report of `report` (`manoeuvre`, `strategy`, `speed`, `window`, `eps`, and the SBW car's
/// `latency`, `stability`, `sbw`, `difference_pct`, `tracking`), `latency_sweep` (the SBW car at
/// each latency of `sweep`, `null` without one), `field_units` (per figure its unit in the
/// field's usage, the factor from SI and each car's value in it: `{"torque_gradient_0g": {"unit":
/// "N m/g", "factor": 9.80665, "eps": ..., "sbw": ...}, ...}`) and `published` (the published
/// passenger-car values, [`PUBLISHED_VALUES`]); with a stability analysis (`stability`, of
/// [`crate::feel::stability_analysis`]) `stability_analysis`, and with a stability map (`map`,
/// of [`crate::feel::stability_map`]) `stability_map`, each as serde writes it.
pub fn report_json(
    report: &FeelReport,
    sweep: Option<&[SbwComparison]>,
    stability: Option<&[StrategyStability]>,
    map: Option<&StabilityMap>,
) -> serde_json::Result<serde_json::Value> {
    let mut value = serde_json::to_value(report)?;
    let sweep = match sweep {
        Some(s) => serde_json::to_value(s)?,
        None => serde_json::Value::Null,
    };
    let field: serde_json::Map<String, serde_json::Value> = comparison_rows(&report.eps, &report.sbw)
        .iter()
        .map(|r| {
            let value = serde_json::json!({
                "unit": r.field.unit,
                "factor": r.field.factor,
                "eps": r.eps.map(|v| r.field.of(v)),
                "sbw": r.sbw.map(|v| r.field.of(v)),
            });
            (r.name.to_string(), value)
        })
        .collect();
    let published = serde_json::to_value(PUBLISHED_VALUES)?;
    if let Some(object) = value.as_object_mut() {
        object.insert("latency_sweep".into(), sweep);
        object.insert("field_units".into(), field.into());
        object.insert("published".into(), published);
        if let Some(stability) = stability {
            object.insert("stability_analysis".into(), serde_json::to_value(stability)?);
        }
        if let Some(map) = map {
            object.insert("stability_map".into(), serde_json::to_value(map)?);
        }
    }
    Ok(value)
}
