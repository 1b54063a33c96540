//! `report.html`: one self-contained page (no external CSS, JS, fonts or images) with the command
//! line, the summary, Table 1 beside the paper's, the figures as inline SVG and every parameter.

use std::fmt::Write as _;

use steerfeel::{paper_figures, ExperimentResult, Parameters};

use super::text::report_text;
use crate::figures::Figure;
use crate::html::{escape, figures_section, parameters_section, STYLE};

/// What the report is made of.
pub struct ReportInput<'a> {
    /// The experiment's results.
    pub result: &'a ExperimentResult,
    /// The parameter set used.
    pub params: &'a Parameters,
    /// Where the parameters came from (a file name or the embedded set).
    pub params_source: &'a str,
    /// The command line that produced the report.
    pub command_line: &'a str,
    /// The figures and their SVG text, in order.
    pub figures: &'a [(Figure, String)],
}

/// The whole page.
pub fn report_html(input: &ReportInput<'_>) -> String {
    let r = input.result;
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>steerfeel paper report</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>steerfeel: the paper's experiment</h1>\n\
         <p>Produced by <code>{}</code> (steerfeel {}), parameters: {}.</p>\n",
        escape(input.command_line),
        env!("CARGO_PKG_VERSION"),
        escape(input.params_source)
    );

    let _ = write!(
        s,
        "<h2 id=\"table1\">Table 1</h2>\n<p>Mean relative error of θ<sub>sw′</sub> (Eq. 4.4) over \
         [0, 5 τ<sub>HWA</sub>] = [0, {:.3} s] ({} samples; t = 0, where the reference is 0, left out).</p>\n\
         <table>\n<tr><th>index</th><th>amplitude [N m]</th><th>steerfeel error [%]</th><th>paper error [%]</th></tr>\n",
        r.window_end, r.window_samples
    );
    for (j, m) in r.family.iter().enumerate() {
        let paper = paper_figures::table1_error(m.amplitude).map_or("–".to_string(), |e| format!("{e:.3}"));
        let _ = writeln!(
            s,
            "<tr><td class=\"n\">{j}</td><td class=\"n\">{:.5}</td><td class=\"n\">{:.3}</td><td class=\"n\">{paper}</td></tr>",
            m.amplitude, m.mean_relative_error_pct
        );
    }
    let _ = writeln!(
        s,
        "<tr><td>refined</td><td class=\"n\">{:.5}</td><td class=\"n\">{:.3}</td><td class=\"n\">{} (best, {:.3})</td></tr>\n</table>",
        r.best.amplitude,
        r.best.mean_relative_error_pct,
        paper_figures::BEST_AMPLITUDE,
        paper_figures::BEST_ERROR_PCT
    );

    let _ = write!(
        s,
        "<h2 id=\"summary\">Summary</h2>\n<pre>{}</pre>\n",
        escape(&report_text(r))
    );

    s.push_str(&figures_section(input.figures));
    s.push_str(&parameters_section(input.params, input.params_source));
    s.push_str("</body>\n</html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_holds_the_text_report_the_figures_and_every_parameter() {
        let r = crate::testing::experiment();
        let params = Parameters::embedded();
        let fig = Figure {
            stem: "fig_x".into(),
            title: "X".into(),
            caption: "A <caption> & more".into(),
            x_label: "t [s]".into(),
            x_axis: crate::figures::XAxis::Linear,
            panels: Vec::new(),
        };
        let svg = "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"><path d=\"M0 0\"/></svg>";
        let html = report_html(&ReportInput {
            result: r,
            params: &params,
            params_source: "<embedded>",
            command_line: "steerfeel paper --out 'my figs'",
            figures: &[(fig, svg.to_string())],
        });
        assert!(html.contains(&format!("<pre>{}</pre>", escape(&report_text(r)))));
        assert!(html.contains("<code>steerfeel paper --out 'my figs'</code>"));
        assert!(html.contains("parameters: &lt;embedded&gt;."));
        assert!(html.contains(
            "<figure id=\"fig_x\">\n<svg role=\"img\" style=\"max-width:100%;height:auto\"><path d=\"M0 0\"/></svg>\n\
             <figcaption>A &lt;caption&gt; &amp; more (Files"
        ));
        let rows = html.matches("<tr><td class=\"n\">").count();
        assert_eq!(rows, r.family.len(), "one Table 1 row per member");
        for (j, m) in r.family.iter().enumerate() {
            let row = format!("<tr><td class=\"n\">{j}</td><td class=\"n\">{:.5}</td>", m.amplitude);
            assert!(html.contains(&row), "{row}");
        }
        assert_eq!(html.matches("<tr><td><code>").count(), params.entries().len());
        assert!(!html.contains("http"));
    }
}
