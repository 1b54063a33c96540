//! The files of `steerfeel feel --out DIR` besides the figures: `feel.json` (what `--json`
//! prints), `eps.csv` and `sbw.csv` (each car's histories, one row per 1 ms sample, every column
//! named with its SI unit), with a sweep `latency_sweep.csv` (one row per latency) and with a map
//! `stability_map.csv` (one row per cell).

use anyhow::Result;
use steerfeel::feel::{
    comparison_rows, largest_difference, report_json, CarHistory, RackTracking, SbwComparison, StabilityMap,
};

use super::FeelOutcome;
use crate::output::Csv;

/// The JSON report.
pub const JSON: &str = "feel.json";
/// The EPS car's histories.
pub const EPS_CSV: &str = "eps.csv";
/// The SBW car's histories.
pub const SBW_CSV: &str = "sbw.csv";
/// The latency sweep.
pub const SWEEP_CSV: &str = "latency_sweep.csv";
/// The stability map.
pub const MAP_CSV: &str = "stability_map.csv";

/// The report as JSON: the library's [`steerfeel::feel::FeelReport`] (`manoeuvre`, `strategy`,
/// `speed`, `window`, `eps`, and the SBW car's `latency`, `stability`, `sbw`, `difference_pct`,
/// `tracking`), plus `latency_sweep` (an array of the SBW car at each latency, `null` without a
/// sweep), `field_units` (per figure its unit in the field's usage, the factor from SI and each
/// car's value in it: `{"torque_gradient_0g": {"unit": "N m/g", "factor": 9.80665, "eps": ...,
/// "sbw": ...}, ...}`), `published` (the published passenger-car values,
/// [`steerfeel::feel::PUBLISHED_VALUES`]) and where the parameters came from (`parameter_file`,
/// `car_file`).
pub fn json_text(o: &FeelOutcome) -> Result<String> {
    let mut value = report_json(&o.report, o.sweep.as_deref(), o.stability.as_deref(), o.map.as_ref())?;
    let object = value
        .as_object_mut()
        .ok_or_else(|| anyhow::anyhow!("the feel report is not a JSON object"))?;
    object.insert("parameter_file".into(), o.params_source.clone().into());
    object.insert("car_file".into(), o.car_source.clone().into());
    Ok(serde_json::to_string_pretty(&value)?)
}

/// The unit suffix of a history column, from its SI unit ([`CarHistory::unit`]): `_rad`, `_nm`,
/// `_m_per_s2`, ...
fn unit_suffix(column: &str) -> String {
    match CarHistory::unit(column) {
        "" => String::new(),
        unit => format!(
            "_{}",
            unit.replace("/s^2", "_per_s2")
                .replace("/s", "_per_s")
                .replace(' ', "")
                .to_lowercase()
        ),
    }
}

/// A car's histories as CSV: a header of the library's column names with their unit suffixes
/// (`t_s,target_angle_rad,steering_wheel_angle_rad,steering_wheel_torque_nm,...`), then one row
/// per sample, numbers in their shortest round-trip form.
pub fn history_csv(h: &CarHistory) -> Result<Vec<u8>> {
    let columns = h.columns();
    let header: Vec<String> = columns
        .iter()
        .map(|(name, _)| format!("{name}{}", unit_suffix(name)))
        .collect();
    let mut csv = Csv::new(&header)?;
    for k in 0..h.time.len() {
        csv.row(columns.iter().map(|(_, c)| c.get(k).copied()))?;
    }
    csv.into_bytes()
}

/// The sweep's columns.
const SWEEP_COLUMNS: [&str; 12] = [
    "latency_s",
    "stable",
    "unstable_time_s",
    "largest_difference_figure",
    "largest_difference_pct",
    "rack_tracking_rms_m",
    "rack_tracking_max_m",
    "rack_tracking_delay_s",
    "pinion_tracking_rms_m",
    "pinion_tracking_max_m",
    "pinion_tracking_delay_s",
    "unstable_reason",
];

/// One row per latency: its stability, the largest difference and its figure, the tracking,
/// then each figure's difference [%] (`FIGURE_difference_pct`; empty where there is none).
pub fn sweep_csv(o: &FeelOutcome, sweep: &[SbwComparison]) -> Result<Vec<u8>> {
    let figure_names: Vec<&str> = comparison_rows(&o.report.eps, &o.report.sbw)
        .iter()
        .map(|r| r.name)
        .collect();
    let mut header: Vec<String> = SWEEP_COLUMNS.iter().map(|c| c.to_string()).collect();
    header.extend(figure_names.iter().map(|n| format!("{n}_difference_pct")));
    let mut csv = Csv::new(&header)?;
    let text = |x: Option<f64>| x.map_or(String::new(), steerfeel::number_text);
    for c in sweep {
        let rows = comparison_rows(&o.report.eps, c);
        let largest = largest_difference(&rows);
        let track = |pick: fn(&RackTracking) -> f64| text(c.tracking.as_ref().map(pick));
        let mut fields = vec![
            steerfeel::number_text(c.latency),
            c.stability.stable.to_string(),
            text(c.stability.time),
            largest.map_or(String::new(), |(name, _)| name.to_string()),
            text(largest.map(|(_, d)| d)),
            track(|t| t.rack.rms),
            track(|t| t.rack.max),
            track(|t| t.rack.delay),
            track(|t| t.pinion.rms),
            track(|t| t.pinion.max),
            track(|t| t.pinion.delay),
            c.stability.reason.clone().unwrap_or_default(),
        ];
        fields.extend(rows.iter().map(|r| text(r.difference)));
        csv.record(fields)?;
    }
    csv.into_bytes()
}

/// The map: one row per cell, speed in km/h and latency in ms as a map is read, with the
/// stability and the largest difference and its figure (empty where the loop lost stability).
pub fn map_csv(map: &StabilityMap) -> Result<Vec<u8>> {
    let mut csv = Csv::new(&[
        "speed_kmh",
        "latency_ms",
        "frame_loss",
        "stable",
        "largest_difference_figure",
        "largest_difference_pct",
    ])?;
    let text = |x: Option<f64>| x.map_or(String::new(), steerfeel::number_text);
    // The speed as it was asked for: km/h to 1e-9 (the m/s of the library times 3.6 ends in
    // round-off such as 60.00000000000001).
    let kmh = |v: f64| (v * 3.6 * 1e9).round() / 1e9;
    for c in &map.cells {
        csv.record(vec![
            steerfeel::number_text(kmh(c.speed)),
            steerfeel::number_text(c.latency * 1e3),
            steerfeel::number_text(c.frame_loss),
            c.stable.to_string(),
            c.largest_difference_figure.unwrap_or_default().to_string(),
            text(c.largest_difference_pct),
        ])?;
    }
    csv.into_bytes()
}

/// `feel.json`, `eps.csv`, `sbw.csv` and, with a sweep, `latency_sweep.csv`, with a map
/// `stability_map.csv`, by file name.
pub fn contents(o: &FeelOutcome, json: &str) -> Result<Vec<(String, Vec<u8>)>> {
    let mut files = vec![
        (JSON.to_string(), format!("{json}\n").into_bytes()),
        (EPS_CSV.to_string(), history_csv(&o.report.eps_history)?),
        (SBW_CSV.to_string(), history_csv(&o.report.sbw.history)?),
    ];
    if let Some(sweep) = &o.sweep {
        files.push((SWEEP_CSV.to_string(), sweep_csv(o, sweep)?));
    }
    if let Some(map) = &o.map {
        files.push((MAP_CSV.to_string(), map_csv(map)?));
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every column the library records has its unit in the header.
    #[test]
    fn every_history_column_is_named_with_its_unit() {
        let h = CarHistory {
            time: vec![0.0, 0.001],
            rack_target: vec![0.0, 1e-4],
            ..CarHistory::default()
        };
        let columns = h.columns();
        assert_eq!(columns.len(), 14, "the SBW's own columns are recorded");
        for (name, _) in columns {
            assert!(!unit_suffix(name).is_empty(), "`{name}` has no unit");
        }
        let text = String::from_utf8(history_csv(&h).unwrap()).unwrap();
        let mut lines = text.lines();
        assert!(lines
            .next()
            .unwrap()
            .starts_with("t_s,target_angle_rad,steering_wheel_angle_rad,steering_wheel_torque_nm,"));
        assert_eq!(lines.next().unwrap().split(',').next(), Some("0"));
        assert_eq!(lines.next().unwrap().split(',').nth(10), Some("0.0001"), "rack_target");
    }
}
