//! The experiment's results as one JSON object: `steerfeel paper --json` and `summary.json`.

use serde_json::json;
use steerfeel::{paper_figures, ExperimentResult, Parameters, ScalingConfig, ScalingResult};

use crate::solver::SolverUsed;

/// The results as one JSON object (family members in grid order, each with its grid `index`).
pub fn to_json(r: &ExperimentResult) -> serde_json::Value {
    let family: Vec<_> = r
        .family
        .iter()
        .enumerate()
        .map(|(j, m)| {
            json!({
                "index": j,
                "amplitude": m.amplitude,
                "mean_relative_error_pct": m.mean_relative_error_pct,
                "paper_error_pct": paper_figures::table1_error(m.amplitude),
            })
        })
        .collect();
    json!({
        "family": family,
        "best": {
            "amplitude": r.best.amplitude,
            "mean_relative_error_pct": r.best.mean_relative_error_pct,
        },
        "tau_hwa": r.tau_hwa,
        "window_end": r.window_end,
        "scaling_coefficient": r.scaling_coefficient,
        "excitation_window_error_pct": r.excitation_window_error_pct,
        "criterion_met": r.criterion_met,
        "best_outside_family": r.best_outside_family,
        "criterion_pct": r.config.criterion_pct,
        "reference_amplitude": r.reference_amplitude,
        "pulse_duration": r.pulse_duration,
        "solver": r.config.solver.name(),
        "dt": r.config.solver.dt(),
        "rtol": r.config.solver.tolerances().map(|t| t.rtol),
        "atol": r.config.solver.tolerances().map(|t| t.atol),
        "sample_interval": r.config.sample_interval,
        "tau_fraction": r.config.tau_fraction,
        "hwa_simulations": r.hwa_simulations,
        "paper": paper_json(),
    })
}

/// [`to_json`] with how the solver was chosen: `solver_choice` (`auto` or the solver's name) and
/// `solver_switch` (null, or what `auto` switched to and why); `solver` is the one the results
/// are from.
pub fn with_solver(r: &ExperimentResult, solver: &SolverUsed) -> serde_json::Value {
    let mut v = to_json(r);
    solver.add_to_json(&mut v);
    v
}

/// `steerfeel paper --no-family --json`: the keys of [`to_json`] that the fast search has (no
/// `family`, `window_end` or `best_outside_family`), with the same meaning.
pub fn scaling_json(r: &ScalingResult, params: &Parameters, c: &ScalingConfig) -> serde_json::Value {
    json!({
        "best": {
            "amplitude": r.amplitude,
            "mean_relative_error_pct": r.mean_relative_error_pct,
        },
        "tau_hwa": r.tau_hwa,
        "scaling_coefficient": r.scaling_coefficient,
        "excitation_window_error_pct": r.excitation_window_error_pct,
        "criterion_met": r.criterion_met,
        "criterion_pct": c.criterion_pct,
        "reference_amplitude": params.excitation().reference_amplitude,
        "pulse_duration": params.excitation().duration,
        "solver": c.solver.name(),
        "dt": c.solver.dt(),
        "rtol": c.solver.tolerances().map(|t| t.rtol),
        "atol": c.solver.tolerances().map(|t| t.atol),
        "sample_interval": c.sample_interval,
        "tau_fraction": c.tau_fraction,
        "hwa_simulations": r.hwa_runs,
        "paper": paper_json(),
    })
}

/// The paper's published figures.
fn paper_json() -> serde_json::Value {
    json!({
        "best_amplitude": paper_figures::BEST_AMPLITUDE,
        "best_error_pct": paper_figures::BEST_ERROR_PCT,
        "tau_hwa": paper_figures::TAU_HWA,
        "scaling_coefficient": paper_figures::SCALING_COEFFICIENT,
        "excitation_window_error_pct": paper_figures::EXCITATION_WINDOW_ERROR_PCT,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::experiment;

    #[test]
    fn family_members_carry_their_grid_index_and_the_best_its_own_entry() {
        let r = experiment();
        let v = to_json(r);
        let family = v["family"].as_array().expect("a list");
        assert_eq!(family.len(), r.family.len());
        for (j, (entry, m)) in family.iter().zip(&r.family).enumerate() {
            assert_eq!(entry["index"], j);
            assert_eq!(entry["amplitude"], m.amplitude);
            assert_eq!(entry["mean_relative_error_pct"], m.mean_relative_error_pct);
        }
        assert_eq!(family[2]["paper_error_pct"], 4.568);
        assert!(
            family[1]["paper_error_pct"].is_null(),
            "1 N m is not in the paper's grid"
        );
        assert_eq!(v["best"]["amplitude"], r.best.amplitude);
        assert!(v["best"].get("index").is_none());
        assert_eq!(v["solver"], "rk4");
        assert_eq!(v["dt"], 5e-5);
        assert!(v["rtol"].is_null());
    }
}
