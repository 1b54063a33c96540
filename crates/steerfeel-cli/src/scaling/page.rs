//! A scaling study's `report.html`: one self-contained page (no external CSS, JS, fonts or
//! images) with the command line, the study's definition (factors, ranges, search settings), the
//! summary, the prediction's accuracy, the figures as inline SVG and every base parameter.

use std::fmt::Write as _;

use steerfeel::scaling::{prediction_accuracy, Design, PointResult, Settings, SobolIndices, Study};
use steerfeel::Parameters;

use super::report::text;
use crate::figures::Figure;
use crate::html::{escape, figures_section, parameters_section, STYLE};

/// What the page is made of.
pub struct StudyPage<'a> {
    /// The study's definition (its `study.json`).
    pub study: &'a Study,
    /// Its design.
    pub design: &'a Design,
    /// The evaluated points.
    pub results: &'a [PointResult],
    /// A design's Sobol' indices (or why there are none).
    pub indices: Option<&'a anyhow::Result<SobolIndices>>,
    /// The base parameter set.
    pub base: &'a Parameters,
    /// The command line that wrote the page.
    pub command_line: &'a str,
    /// The figures and their SVG text, in order.
    pub figures: &'a [(Figure, String)],
}

/// The whole page.
pub fn study_html(page: &StudyPage<'_>) -> String {
    let (study, design) = (page.study, page.design);
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>steerfeel scaling study</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>steerfeel: the scaling coefficient over parameter ratios (Eq. 5.3)</h1>\n\
         <p>Produced by <code>{}</code> (steerfeel {}), base parameters: {}.</p>\n",
        escape(page.command_line),
        env!("CARGO_PKG_VERSION"),
        escape(&study.params_source)
    );
    let kind = match (study.points_per_factor, study.samples, study.seed) {
        (Some(points), _, _) => format!("one factor at a time, {points} log-spaced values per factor"),
        (_, Some(samples), Some(seed)) => {
            format!("Saltelli's design, N = {samples} base samples (Sobol' points, seed {seed})")
        }
        _ => "points given in a file".to_string(),
    };
    let _ = write!(
        s,
        "<h2 id=\"study\">Study</h2>\n<p>{} ({} points). s* = T_em'Amp / T_max is the amplitude ratio \
         of the HWA pulse whose steering wheel angle best follows the EPS reference (the minimum of Eq. 4.4 \
         over [0, 5 τ<sub>HWA</sub>]); a ratio is the HWA parameter over the EPS one, T_max and the rack \
         factors are multiples of the base value.</p>\n<table>\n<tr><th>factor</th><th>parameter</th>\
         <th>lower</th><th>upper</th><th>base value</th></tr>\n",
        escape(&kind),
        study.design_points
    );
    for (i, f) in design.factors.iter().enumerate() {
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td><code>{}</code></td><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{}</td></tr>",
            escape(&f.label()),
            escape(&f.path()),
            design.ranges[i].lower,
            design.ranges[i].upper,
            design.base_values[i]
        );
    }
    let st = &study.settings;
    let _ = write!(
        s,
        "</table>\n<p>Search: solver {}, samples every {} s, τ<sub>HWA</sub> at {} of the settled angle, \
         amplitude to {} N m, criterion of Eq. 4.1 at {} %.</p>\n",
        escape(&solver_text(st)),
        st.sample,
        st.tau_fraction,
        st.refine_tol,
        st.criterion_pct
    );
    let _ = write!(
        s,
        "<h2 id=\"summary\">Summary</h2>\n<pre>{}</pre>\n",
        escape(&text(design, page.results, page.indices))
    );
    if let Some(a) = prediction_accuracy(page.results) {
        let _ = write!(
            s,
            "<h2 id=\"prediction\">Prediction</h2>\n<p>The predicted s* (<code>steerfeel scaling predict</code>: \
             the reduced models of both systems times the fitted correction) against the searched s* at {} \
             points: RMS of predicted/searched − 1 = {:.2} %, largest {:.2} % (point {}). Each point's value \
             is the column <code>s_predicted</code> of <code>points.csv</code>.</p>\n",
            a.points,
            100.0 * a.rms,
            100.0 * a.max,
            a.worst_index
        );
    }
    s.push_str(&figures_section(page.figures));
    s.push_str(&parameters_section(page.base, &study.params_source));
    s.push_str("</body>\n</html>\n");
    s
}

/// The solver and its step or tolerances, as a user would write them.
fn solver_text(st: &Settings) -> String {
    match (st.dt, st.rtol, st.atol) {
        (Some(dt), _, _) => format!("{} (dt {dt} s)", st.solver),
        (_, Some(rtol), Some(atol)) => format!("{} (rtol {rtol}, atol {atol})", st.solver),
        _ => st.solver.clone(),
    }
}
