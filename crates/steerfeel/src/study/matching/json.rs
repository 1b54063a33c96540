//! The comparison of one match as one JSON value, the keys `steerfeel match --json` prints and
//! Python's `match()` returns alike (the front ends add how the solver was chosen): the
//! settings, s*, the window, the targets, each strategy's errors, torque figures, ECU cost and
//! status, the failures, and how far the default strategy is from the offline optimum.

use crate::study::matching::{Matching, Status, Strategy};

impl Matching {
    /// How far the default (real-time) strategy's errors are above the offline optimum's, in
    /// percentage points `(window, whole window)`; `None` unless both ran.
    pub fn default_above_optimal(&self) -> Option<(f64, f64)> {
        let d = self.result(Strategy::DEFAULT)?;
        let o = self.result(Strategy::Optimal)?;
        Some((
            d.errors.window_pct - o.errors.window_pct,
            d.errors.whole_window_pct - o.errors.whole_window_pct,
        ))
    }
}

/// The comparison of `m` with `written` the strategy whose torque the command writes:
/// `written_strategy`, `rate_hz` [Hz], `emulation_hold`, `tau_hwa_s` [s], `window_end_s` [s],
/// `scaling_coefficient` (s*, Eq. 5.1), `targets` (the error targets [%] and whether the sets
/// are equal), `default_strategy`, `default_above_optimal` (percentage points, window and whole
/// window), `strategies` (per strategy: `window_error_pct`, `whole_window_error_pct`,
/// `max_error_after_10ms_pct` [%], `peak_torque_nm` [N m], `peak_torque_rate_nm_per_s`
/// [N m/s], the ECU's `ecu_multiply_adds`, `ecu_divisions`, `ecu_exponentials` per period,
/// `real_time`, `meets_targets`, `status`), `failed` (`strategy`, `reason`) and
/// `model_is_plant`.
pub fn comparison_json(m: &Matching, written: Strategy) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = m
        .results
        .iter()
        .map(|r| {
            serde_json::json!({
                "strategy": r.strategy.name(),
                "window_error_pct": r.errors.window_pct,
                "whole_window_error_pct": r.errors.whole_window_pct,
                "max_error_after_10ms_pct": r.errors.max_after_10ms_pct,
                "peak_torque_nm": r.peak_torque,
                "peak_torque_rate_nm_per_s": r.peak_torque_rate,
                "ecu_multiply_adds": r.cost.multiply_adds,
                "ecu_divisions": r.cost.divisions,
                "ecu_exponentials": r.cost.exponentials,
                "real_time": r.strategy.is_real_time(),
                "meets_targets": r.status == Status::Meets,
                "status": r.status.text(),
            })
        })
        .collect();
    serde_json::json!({
        "written_strategy": written.name(),
        "rate_hz": m.config.rate_hz,
        "emulation_hold": m.config.hold.name(),
        "tau_hwa_s": m.scaling.tau_hwa,
        "window_end_s": m.window_end,
        "scaling_coefficient": m.scaling.scaling_coefficient,
        "targets": {
            "window_pct": m.targets.window_pct,
            "whole_window_pct": m.targets.whole_window_pct,
            "equal_parameters": m.targets.equal_parameters,
            "optimal_window_pct": m.targets.optimal_window_pct,
            "optimal_whole_window_pct": m.targets.optimal_whole_window_pct,
        },
        "default_strategy": Strategy::DEFAULT.name(),
        "default_above_optimal": m.default_above_optimal().map(|(w, a)| serde_json::json!({
            "window_points": w,
            "whole_window_points": a,
        })),
        "strategies": rows,
        "failed": m.failures.iter().map(|f| serde_json::json!({
            "strategy": f.strategy.name(),
            "reason": f.reason,
        })).collect::<Vec<_>>(),
        "model_is_plant": m.model_is_plant,
    })
}
