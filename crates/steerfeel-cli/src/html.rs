//! What every `report.html` page shares: HTML escaping, the quoted command line, inline SVG and
//! the page style, the figures and the parameter table.

use std::fmt::Write as _;

use steerfeel::Parameters;

use crate::figures::Figure;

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

/// The page style of every report (no external sheet).
pub const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.25em .6em}\
td.n{text-align:right;font-variant-numeric:tabular-nums}th{background:#eee}\
figure{margin:2em 0}figcaption{margin-top:.5em}pre{background:#f6f6f6;padding:1em;overflow-x:auto}\
code{background:#f6f6f6}";

/// The "Figures" section: each figure inline with its caption and file names.
pub fn figures_section(figures: &[(Figure, String)]) -> String {
    let mut s = String::from("<h2 id=\"figures\">Figures</h2>\n");
    for (fig, svg) in figures {
        let _ = write!(
            s,
            "<figure id=\"{}\">\n{}\n<figcaption>{} (Files <code>{0}.svg</code>, <code>{0}.png</code>.)</figcaption>\n</figure>\n",
            escape(&fig.stem),
            inline_svg(svg),
            escape(&fig.caption)
        );
    }
    s
}

/// The "Parameters" section: every key of `params` with its value, unit, symbol and meaning.
pub fn parameters_section(params: &Parameters, source: &str) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "<h2 id=\"parameters\">Parameters</h2>\n<p>Every key of the parameter set used ({}).</p>\n<table>\n\
         <tr><th>path</th><th>value</th><th>unit</th><th>symbol</th><th>meaning</th></tr>\n",
        escape(source)
    );
    for (path, value, spec) in params.entries() {
        let _ = writeln!(
            s,
            "<tr><td><code>{}</code></td><td class=\"n\">{value:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&path),
            escape(spec.unit),
            escape(spec.symbol),
            escape(spec.meaning)
        );
    }
    s.push_str("</table>\n");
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
    fn inline_svg_drops_the_prolog_and_namespace() {
        let svg =
            "<?xml version=\"1.0\"?>\n<svg width=\"10\" height=\"10\" xmlns=\"http://www.w3.org/2000/svg\"><g/></svg>";
        let s = inline_svg(svg);
        assert!(s.starts_with("<svg role=\"img\""));
        assert!(!s.contains("http") && !s.contains("<?xml"));
    }
}
