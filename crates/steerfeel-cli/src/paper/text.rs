//! The text report of the experiment: Table 1 beside the paper's and the summary, as `steerfeel
//! paper` prints it (and `report.html` shows it).

use std::fmt::Write as _;

use steerfeel::{paper_figures, ExperimentResult, Parameters, ScalingConfig, ScalingResult};

/// Decimals of an amplitude refined to `tolerance` [N m]: those the tolerance fixes, 0 to 5.
fn refined_digits(tolerance: f64) -> usize {
    ((-tolerance.log10() - 1e-9).ceil().max(0.0) as usize).min(5)
}

fn pct(x: f64) -> String {
    format!("{x:.3}")
}

/// The table and the summary as text.
pub fn report_text(r: &ExperimentResult) -> String {
    let mut s = String::new();
    let c = &r.config;
    let _ = writeln!(
        s,
        "steerfeel paper: EPS reference pulse T_max = {} N m for tau = {} s; {}; samples every {} s",
        r.reference_amplitude, r.pulse_duration, c.solver, c.sample_interval
    );
    let _ = writeln!(
        s,
        "\nTable 1. HWA pulse amplitudes and the mean relative error of theta_sw' (Eq. 4.4)\n\
         over [0, 5 tau_HWA] = [0, {:.3} s] ({} samples; t = 0, where the reference is 0, left out)\n",
        r.window_end, r.window_samples
    );
    let _ = writeln!(
        s,
        "{:>7}  {:>15}  {:>15}  {:>10}",
        "index", "amplitude [N m]", "error [%]", "paper [%]"
    );
    for (j, m) in r.family.iter().enumerate() {
        let paper = paper_figures::table1_error(m.amplitude).map_or("-".to_string(), pct);
        let _ = writeln!(
            s,
            "{:>7}  {:>15.5}  {:>15}  {:>10}",
            j,
            m.amplitude,
            pct(m.mean_relative_error_pct),
            paper
        );
    }
    // The refined amplitude is known to the refinement's tolerance: print the digits it fixes
    // (4 at the default 1e-4 N m), with the decimal point under the column's.
    let digits = refined_digits(c.refine_tolerance);
    let _ = writeln!(
        s,
        "{:>7}  {:>w$.digits$}{:pad$}  {:>15}  {:>10}",
        "refined",
        r.best.amplitude,
        "",
        pct(r.best.mean_relative_error_pct),
        "-",
        w = 15 - (5 - digits),
        pad = 5 - digits,
    );
    summary_table(
        &mut s,
        &ScalingResult {
            scaling_coefficient: r.scaling_coefficient,
            amplitude: r.best.amplitude,
            mean_relative_error_pct: r.best.mean_relative_error_pct,
            excitation_window_error_pct: r.excitation_window_error_pct,
            tau_hwa: r.tau_hwa,
            criterion_met: r.criterion_met,
            hwa_runs: r.hwa_simulations,
        },
    );
    if r.best_outside_family {
        let (lo, hi) = r.family.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), m| {
            (lo.min(m.amplitude), hi.max(m.amplitude))
        });
        let _ = writeln!(
            s,
            "\nThe refined best {:.4} N m lies outside the family's range [{lo}, {hi}] N m: the search stepped beyond it.",
            r.best.amplitude
        );
    }
    let _ = writeln!(
        s,
        "\n({} HWA simulations, {} window iterations; tau fraction {:.4})",
        r.hwa_simulations, r.iterations, c.tau_fraction
    );
    s
}

/// The summary: the best amplitude, its error, tau_HWA, s_EPS2HWA, the excitation-window error
/// and the criterion, each beside the paper's figure.
fn summary_table(s: &mut String, r: &ScalingResult) {
    let _ = writeln!(s, "\nSummary{:>44}{:>12}", "steerfeel", "paper");
    let rows: [(&str, String, String); 6] = [
        (
            "best amplitude T_em'Amp [N m]",
            format!("{:.4}", r.amplitude),
            format!("{}", paper_figures::BEST_AMPLITUDE),
        ),
        (
            "its mean relative error [%]",
            pct(r.mean_relative_error_pct),
            pct(paper_figures::BEST_ERROR_PCT),
        ),
        (
            "tau_HWA [s]",
            format!("{:.4}", r.tau_hwa),
            format!("{}", paper_figures::TAU_HWA),
        ),
        (
            "s_EPS2HWA (Eq. 5.1)",
            format!("{:.4}", r.scaling_coefficient),
            format!("{}", paper_figures::SCALING_COEFFICIENT),
        ),
        (
            "excitation-window error [0, tau] [%]",
            format!("{:.1}", r.excitation_window_error_pct),
            format!("{}", paper_figures::EXCITATION_WINDOW_ERROR_PCT),
        ),
        (
            "criterion Q <= 5 % (Eq. 4.1)",
            (if r.criterion_met { "met" } else { "not met" }).to_string(),
            "met".to_string(),
        ),
    ];
    for (name, ours, theirs) in rows {
        let _ = writeln!(s, "  {name:<39}{ours:>12}{theirs:>12}");
    }
}

/// The text of `steerfeel paper --no-family`: the fast search's s* and what goes with it, beside
/// the paper's figures.
pub fn scaling_text(r: &ScalingResult, params: &Parameters, c: &ScalingConfig) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "steerfeel paper --no-family: EPS reference pulse T_max = {} N m for tau = {} s; {}; samples every {} s",
        params.excitation().reference_amplitude,
        params.excitation().duration,
        c.solver,
        c.sample_interval
    );
    summary_table(&mut s, r);
    let _ = writeln!(
        s,
        "\n({} HWA simulations, no family; tau fraction {:.4})",
        r.hwa_runs, c.tau_fraction
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::experiment;

    #[test]
    fn refined_digits_follow_the_tolerance() {
        assert_eq!(refined_digits(1e-4), 4);
        assert_eq!(refined_digits(1e-3), 3);
        assert_eq!(refined_digits(5e-4), 4);
        assert_eq!(refined_digits(1.0), 0);
        assert_eq!(refined_digits(1e-9), 5);
    }

    #[test]
    fn the_table_has_one_row_per_member_by_grid_index_then_the_refined_best() {
        let r = experiment();
        let text = report_text(r);
        let rows: Vec<&str> = text
            .lines()
            .skip_while(|l| !l.trim_start().starts_with("index"))
            .skip(1)
            .take_while(|l| !l.is_empty())
            .collect();
        assert_eq!(rows.len(), r.family.len() + 1, "{text}");
        for (j, (row, m)) in rows.iter().zip(&r.family).enumerate() {
            let fields: Vec<&str> = row.split_whitespace().collect();
            assert_eq!(fields[0], j.to_string(), "{row}");
            assert_eq!(fields[1], format!("{:.5}", m.amplitude), "{row}");
            assert_eq!(fields[2], format!("{:.3}", m.mean_relative_error_pct), "{row}");
        }
        // 3.2769 N m is the paper's j = 8: its Table 1 value is beside ours; 1 N m is not the paper's.
        assert!(rows[2].ends_with("4.568"), "{}", rows[2]);
        assert!(rows[1].ends_with('-'), "{}", rows[1]);
        let refined: Vec<&str> = rows[r.family.len()].split_whitespace().collect();
        assert_eq!(
            refined[..3],
            [
                "refined",
                &format!("{:.4}", r.best.amplitude),
                &pct(r.best.mean_relative_error_pct)
            ]
        );
        let scaling = text
            .lines()
            .find(|l| l.trim_start().starts_with("s_EPS2HWA"))
            .expect("a row");
        let fields: Vec<&str> = scaling.split_whitespace().collect();
        assert_eq!(
            fields[3..],
            [format!("{:.4}", r.scaling_coefficient).as_str(), "0.7282"],
            "{scaling}"
        );
    }
}
