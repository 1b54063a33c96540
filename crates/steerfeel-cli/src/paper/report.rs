//! `report.html`: one self-contained page (no external CSS, JS, fonts or images) with the command
//! line, the summary, Table 1 beside the paper's, the figures as inline SVG and every parameter.

use std::fmt::Write as _;

use steerfeel::{paper_figures, ExperimentResult, Parameters};

use super::text::report_text;
use crate::figures::Figure;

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

/// `s` with `&`, `<`, `>` and `"` escaped for HTML text and attributes.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            _ => out.push(c),
        }
    }
    out
}

/// The command line as a shell would take it back (arguments with spaces or quotes quoted).
pub fn command_line(args: impl IntoIterator<Item = String>) -> String {
    args.into_iter()
        .map(|a| {
            let plain = !a.is_empty() && a.chars().all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
            if plain {
                a
            } else {
                format!("'{}'", a.replace('\'', r"'\''"))
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// An SVG document made fit to sit inside HTML: no XML prolog, no namespace URL (HTML5 needs
/// none, and the page must not name any outside address), scaled to the page width.
pub fn inline_svg(svg: &str) -> String {
    let start = svg.find("<svg").unwrap_or(0);
    svg[start..]
        .replacen(r#" xmlns="http://www.w3.org/2000/svg""#, "", 1)
        .replacen("<svg", r#"<svg role="img" style="max-width:100%;height:auto""#, 1)
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .6em}\
td.n{text-align:right;font-variant-numeric:tabular-nums}th{background:#eee}\
figure{margin:2em 0}figcaption{margin-top:.5em}pre{background:#f6f6f6;padding:1em;overflow-x:auto}\
code{background:#f6f6f6}";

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

    let _ = writeln!(s, "<h2 id=\"figures\">Figures</h2>");
    for (fig, svg) in input.figures {
        let _ = write!(
            s,
            "<figure id=\"{}\">\n{}\n<figcaption>{} (Files <code>{0}.svg</code>, <code>{0}.png</code>.)</figcaption>\n</figure>\n",
            escape(&fig.stem),
            inline_svg(svg),
            escape(&fig.caption)
        );
    }

    let _ = write!(
        s,
        "<h2 id=\"parameters\">Parameters</h2>\n<p>Every key of the parameter set used ({}).</p>\n<table>\n\
         <tr><th>path</th><th>value</th><th>unit</th><th>symbol</th><th>meaning</th></tr>\n",
        escape(input.params_source)
    );
    for (path, value, spec) in input.params.entries() {
        let _ = writeln!(
            s,
            "<tr><td><code>{}</code></td><td class=\"n\">{value:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&path),
            escape(spec.unit),
            escape(spec.symbol),
            escape(spec.meaning)
        );
    }
    s.push_str("</table>\n</body>\n</html>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_html() {
        assert_eq!(
            escape(r#"<a href="x">&</a>"#),
            "&lt;a href=&quot;x&quot;&gt;&amp;&lt;/a&gt;"
        );
    }

    #[test]
    fn quotes_the_command_line() {
        let args = ["steerfeel", "paper", "--out", "my figs", "--members", "0,8"].map(String::from);
        assert_eq!(command_line(args), "steerfeel paper --out 'my figs' --members 0,8");
    }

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

    #[test]
    fn inline_svg_drops_the_prolog_and_namespace() {
        let svg =
            "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\" xmlns=\"http://www.w3.org/2000/svg\"><g/></svg>";
        let s = inline_svg(svg);
        assert!(s.starts_with("<svg role=\"img\""));
        assert!(!s.contains("http") && !s.contains("<?xml"));
    }
}
