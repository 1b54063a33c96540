//! End-to-end tests of the figures and the report: `steerfeel paper --out DIR` and
//! `steerfeel simulate --plot`, run as the built binary.

use std::path::Path;
use std::process::Command;

const PNG_SIGNATURE: &[u8] = b"\x89PNG\r\n\x1a\n";

const FIGURES: [&str; 6] = [
    "fig4a_torques",
    "fig4b_angles_deg",
    "fig4b_angles_normalised",
    "fig5_error_window",
    "fig6_error_excitation",
    "table1_error_vs_amplitude",
];

fn steerfeel() -> Command {
    Command::new(env!("CARGO_BIN_EXE_steerfeel"))
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `s` as HTML text: `&`, `<`, `>` and `"` escaped.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn check_png(path: &Path) {
    let bytes = read(path);
    assert!(bytes.len() > 1000, "{}: {} bytes", path.display(), bytes.len());
    assert!(bytes.starts_with(PNG_SIGNATURE), "{}: not a PNG", path.display());
}

fn check_svg(path: &Path) -> String {
    let text = String::from_utf8(read(path)).expect("SVG is UTF-8");
    assert!(text.contains("<svg"), "{}: not an SVG", path.display());
    text
}

#[test]
fn paper_out_writes_figures_and_a_self_contained_report() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("figs");
    let run = steerfeel()
        .args(["paper", "--dt", "5e-5", "--quiet", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert!(run.status.success(), "stderr: {}", String::from_utf8_lossy(&run.stderr));
    assert!(run.stderr.is_empty(), "--quiet and no terminal: no progress bar");

    let mut svgs = Vec::new();
    for stem in FIGURES {
        check_png(&out.join(format!("{stem}.png")));
        svgs.push(check_svg(&out.join(format!("{stem}.svg"))));
    }
    let html = String::from_utf8(read(&out.join("report.html"))).expect("UTF-8");
    assert!(html.starts_with("<!DOCTYPE html>"));
    // Table 1: one row per family member with its grid index, amplitude, error and the paper's
    // error, as summary.json has them, then the refined best.
    assert!(html.contains("<h2 id=\"table1\">Table 1</h2>"));
    assert!(html.contains("<th>paper error [%]</th>"));
    let summary: serde_json::Value = serde_json::from_slice(&read(&out.join("summary.json"))).expect("summary.json");
    let family = summary["family"].as_array().expect("family");
    assert_eq!(family.len(), 13);
    for (j, m) in family.iter().enumerate() {
        let paper = m["paper_error_pct"].as_f64().expect("the paper's grid");
        let row = format!(
            "<tr><td class=\"n\">{j}</td><td class=\"n\">{:.5}</td><td class=\"n\">{:.3}</td><td class=\"n\">{paper:.3}</td></tr>",
            m["amplitude"].as_f64().unwrap(),
            m["mean_relative_error_pct"].as_f64().unwrap(),
        );
        assert!(html.contains(&row), "Table 1 row {row}");
    }
    let best = format!(
        "<tr><td>refined</td><td class=\"n\">{:.5}</td><td class=\"n\">{:.3}</td>",
        summary["best"]["amplitude"].as_f64().unwrap(),
        summary["best"]["mean_relative_error_pct"].as_f64().unwrap(),
    );
    assert!(html.contains(&best), "refined row {best}");
    assert!(html.contains("<td class=\"n\">32.827</td>"), "paper's error at 4.5 N m");
    // The summary, as in the text report.
    assert!(html.contains("<h2 id=\"summary\">Summary</h2>"));
    assert!(html.contains("s_EPS2HWA (Eq. 5.1)"));
    assert!(html.contains("tau_HWA [s]"));
    // Every figure inline: its SVG file's drawing (all after the opening tag, which the page
    // rewrites), inside the figure of its name, once.
    assert_eq!(html.matches("<svg").count(), FIGURES.len());
    for (stem, svg) in FIGURES.iter().zip(&svgs) {
        let start = html
            .find(&format!("<figure id=\"{stem}\">"))
            .unwrap_or_else(|| panic!("no figure {stem}"));
        let figure = &html[start..start + html[start..].find("</figure>").expect("closed")];
        let open = svg.find("<svg").expect("an svg element");
        let body = &svg[open + svg[open..].find('>').expect("tag ends") + 1..];
        assert!(body.len() > 1000, "{stem}: an empty drawing");
        assert!(figure.contains(body.trim_end()), "{stem}: the SVG file is not inlined");
        assert!(figure.contains(&format!("<code>{stem}.png</code>")), "{stem}");
    }
    // The parameter table: every parameter path with its value, unit, symbol and meaning.
    let entries = steerfeel::Parameters::embedded().entries();
    assert!(entries.len() > 40, "{} parameters", entries.len());
    for (path, value, spec) in entries {
        let row = format!(
            "<tr><td><code>{}</code></td><td class=\"n\">{value:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            escape(&path),
            escape(spec.unit),
            escape(spec.symbol),
            escape(spec.meaning)
        );
        assert!(html.contains(&row), "parameter row {row}");
    }
    assert!(html.contains("--dt 5e-5"));
    // Nothing from outside: no addresses, no external style, script or font.
    assert!(!html.contains("http"), "report.html names an outside address");
    assert!(!html.contains("<script") && !html.contains("<link") && !html.contains("@import"));
    assert!(!html.contains("<img src="));
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("list")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn paper_rejects_members_outside_the_family() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = steerfeel()
        .args([
            "paper",
            "--quiet",
            "--amplitudes",
            "0,3,4.5",
            "--members",
            "0,3",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .expect("runs");
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("--members 3"));
    assert!(
        std::fs::read_dir(dir.path()).expect("list").next().is_none(),
        "nothing written"
    );
}

#[test]
fn simulate_plots_the_positions() {
    let dir = tempfile::tempdir().expect("temp dir");
    let d = dir.path();
    let run = steerfeel()
        .args([
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "4.5",
            "--t-end",
            "0.5",
            "--dt",
            "5e-5",
            "--out",
        ])
        .arg(d.join("eps.csv"))
        .arg("--plot")
        .arg(d.join("eps.png"))
        .arg("--plot-dir")
        .arg(d.join("plots"))
        .output()
        .expect("runs");
    assert!(run.status.success(), "stderr: {}", String::from_utf8_lossy(&run.stderr));
    check_png(&d.join("eps.png"));
    check_png(&d.join("plots/trajectory.png"));
    let svg = check_svg(&d.join("plots/trajectory.svg"));
    assert!(svg.contains("theta_sw [deg]") && svg.contains("x_r [mm]"));

    let svg_run = steerfeel()
        .args([
            "simulate",
            "--system",
            "hwa",
            "--amplitude",
            "3",
            "--t-end",
            "0.2",
            "--out",
        ])
        .arg(d.join("hwa.csv"))
        .arg("--plot")
        .arg(d.join("hwa.svg"))
        .output()
        .expect("runs");
    assert!(svg_run.status.success());
    check_svg(&d.join("hwa.svg"));
}

#[test]
fn simulate_rejects_an_unknown_plot_format() {
    let dir = tempfile::tempdir().expect("temp dir");
    let run = steerfeel()
        .args([
            "simulate",
            "--system",
            "hwa",
            "--amplitude",
            "3",
            "--t-end",
            "0.2",
            "--out",
        ])
        .arg(dir.path().join("hwa.csv"))
        .arg("--plot")
        .arg(dir.path().join("hwa.jpg"))
        .output()
        .expect("runs");
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains(".png or .svg"));
    assert!(!dir.path().join("hwa.csv").exists(), "checked before the run");
}
