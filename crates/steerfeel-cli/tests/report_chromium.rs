//! The `report.html` pages in a real browser: the paper's (`steerfeel paper --out`) and a scaling
//! study's (`steerfeel scaling sweep|design --out`) opened in headless Chromium (Debian's
//! `chromium`), where every figure must render (an inline SVG with a size on the page and drawn
//! marks) and nothing may be logged to the console.
//!
//! The page is opened as a copy with a probe script added (the pages have no script of their
//! own): it records every error event and console error or warning from the start of the page,
//! and after the load measures each figure, then writes its findings into the page, which
//! `--dump-dom` prints. Chromium's own log (`--enable-logging=stderr`) must hold no console line.
//!
//! Where no `chromium` is installed the test is skipped with the reason on stderr, unless
//! `STEERFEEL_REQUIRE_CHROMIUM=1` (as `.ci/run` sets after installing it) makes that a failure.
//! `STEERFEEL_CHROMIUM=PATH` names another binary.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Added at the start of `<head>`: keeps every error and console error or warning, then after the
/// load writes, URI-encoded (so the DOM's escaping cannot touch it), a JSON object into
/// `<pre id="steerfeel-probe">`: `errors`, and per `<figure>` its id, the size of its SVG on the
/// page, its marks (paths, lines, polylines, rectangles, circles, text) and those of them with a
/// size; per `<img>` whether it loaded.
const PROBE: &str = r#"<script>
window.__probeErrors = [];
window.addEventListener('error', function (e) { __probeErrors.push('error: ' + (e.message || e.type)); }, true);
['error', 'warn'].forEach(function (level) {
  var original = console[level];
  console[level] = function () { __probeErrors.push('console.' + level + ': ' + Array.from(arguments).join(' ')); original.apply(console, arguments); };
});
window.addEventListener('load', function () {
  var figures = Array.from(document.querySelectorAll('figure')).map(function (f) {
    var svg = f.querySelector('svg');
    var rect = svg ? svg.getBoundingClientRect() : { width: 0, height: 0 };
    var marks = svg ? Array.from(svg.querySelectorAll('path, line, polyline, polygon, rect, circle, text')) : [];
    var drawn = marks.filter(function (m) { var b = m.getBBox(); return b.width > 0 || b.height > 0; });
    return { id: f.id, width: rect.width, height: rect.height, marks: marks.length, drawn: drawn.length,
             text: svg ? svg.querySelectorAll('text').length : 0 };
  });
  var images = Array.from(document.images).map(function (i) { return { src: i.src, loaded: i.complete && i.naturalWidth > 0 }; });
  var out = document.createElement('pre');
  out.id = 'steerfeel-probe';
  out.textContent = encodeURIComponent(JSON.stringify({ errors: __probeErrors, figures: figures, images: images }));
  document.body.appendChild(out);
});
</script>"#;

/// What the probe found on one page.
#[derive(Debug)]
struct Rendered {
    errors: Vec<String>,
    figures: Vec<serde_json::Value>,
    images: Vec<serde_json::Value>,
    console_lines: Vec<String>,
}

/// The Chromium binary, if there is one.
fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("STEERFEEL_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("chromium"))
        .find(|candidate| candidate.is_file())
}

/// Chromium, or `None` after saying why the test is skipped (a failure under
/// `STEERFEEL_REQUIRE_CHROMIUM=1`).
fn chromium_or_skip() -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        let required = std::env::var("STEERFEEL_REQUIRE_CHROMIUM").is_ok_and(|v| v == "1");
        assert!(
            !required,
            "STEERFEEL_REQUIRE_CHROMIUM=1 but no chromium on PATH (apt-get install -y chromium)"
        );
        // Straight to stderr: the harness keeps what `eprintln!` prints from a passing test.
        let _ = writeln!(
            std::io::stderr(),
            "report_chromium: skipped: no `chromium` on PATH (apt-get install -y chromium; \
             STEERFEEL_REQUIRE_CHROMIUM=1 makes this a failure)"
        );
    }
    found
}

fn steerfeel(args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_steerfeel"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

/// A child's exit status, standard output and error (through files, so that a large page cannot
/// fill a pipe), killed after `limit` (a browser that hangs fails the test, not CI).
fn output_within(mut command: Command, scratch: &Path, limit: Duration) -> (Option<i32>, String, String) {
    let (out_path, err_path) = (scratch.join("chromium.out"), scratch.join("chromium.err"));
    let mut child = command
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .expect("chromium starts");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "chromium did not finish within {limit:?}: {}",
                std::fs::read_to_string(&err_path).unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let read = |p: &Path| String::from_utf8_lossy(&std::fs::read(p).unwrap_or_default()).into_owned();
    (status.code(), read(&out_path), read(&err_path))
}

/// `%XX` sequences decoded (what `encodeURIComponent` wrote).
fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).expect("ASCII");
            out.push(u8::from_str_radix(hex, 16).expect("two hex digits"));
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).expect("UTF-8")
}

/// Opens a copy of `page` with the probe in headless Chromium and reads what it found.
fn render(chromium: &Path, page: &Path, scratch: &Path) -> Rendered {
    let html = std::fs::read_to_string(page).expect("the page");
    assert!(
        html.contains("<head>") && !html.contains("<script"),
        "a page without scripts"
    );
    let probed = scratch.join(format!(
        "probed-{}",
        page.parent().unwrap().file_name().unwrap().to_string_lossy()
    ));
    std::fs::create_dir_all(&probed).unwrap();
    let copy = probed.join("report.html");
    std::fs::write(&copy, html.replacen("<head>", &format!("<head>\n{PROBE}"), 1)).unwrap();
    let profile = tempfile::tempdir().unwrap();
    let mut command = Command::new(chromium);
    command.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--enable-logging=stderr",
        "--v=0",
        "--virtual-time-budget=10000",
        "--window-size=1280,1024",
    ]);
    command.arg(format!("--user-data-dir={}", profile.path().display()));
    command.arg("--dump-dom");
    command.arg(format!("file://{}", copy.canonicalize().unwrap().display()));
    let (code, dom, log) = output_within(command, &probed, Duration::from_secs(120));
    let start = dom
        .find("<pre id=\"steerfeel-probe\">")
        .unwrap_or_else(|| panic!("the probe ran (exit {code:?}); the log:\n{log}"))
        + "<pre id=\"steerfeel-probe\">".len();
    let end = start + dom[start..].find("</pre>").expect("the probe's end");
    let found: serde_json::Value = serde_json::from_str(&percent_decode(&dom[start..end])).expect("the probe's JSON");
    let list = |key: &str| found[key].as_array().cloned().unwrap_or_default();
    Rendered {
        errors: list("errors").iter().map(|e| e.to_string()).collect(),
        figures: list("figures"),
        images: list("images"),
        console_lines: log
            .lines()
            .filter(|l| l.contains(":CONSOLE"))
            .map(String::from)
            .collect(),
    }
}

/// Every figure of the page in `dir` rendered, with nothing on the console.
fn assert_renders(chromium: &Path, dir: &Path, scratch: &Path, least_figures: usize) {
    let page = dir.join("report.html");
    let html = std::fs::read_to_string(&page).unwrap();
    let figures_in_page = html.matches("<figure").count();
    let svg_files = std::fs::read_dir(dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "svg"))
        .count();
    assert!(
        figures_in_page >= least_figures,
        "{figures_in_page} figures in {}",
        page.display()
    );
    assert_eq!(
        figures_in_page, svg_files,
        "one figure in the page per SVG file written"
    );
    let r = render(chromium, &page, scratch);
    assert!(r.errors.is_empty(), "{}: errors {:?}", page.display(), r.errors);
    assert!(
        r.console_lines.is_empty(),
        "{}: console {:#?}",
        page.display(),
        r.console_lines
    );
    assert!(
        r.images.iter().all(|i| i["loaded"] == true),
        "broken images: {:?}",
        r.images
    );
    assert_eq!(r.figures.len(), figures_in_page);
    for f in &r.figures {
        let number = |key: &str| f[key].as_f64().unwrap_or(0.0);
        // A plotted figure is hundreds of pixels on a 1280 px page, with axes, tick labels and
        // series: at least an axis pair, a series and a few labels drawn with a size.
        assert!(
            number("width") >= 200.0 && number("height") >= 100.0,
            "{}: figure not laid out: {f}",
            page.display()
        );
        assert!(
            number("drawn") >= 10.0 && number("text") >= 3.0,
            "{}: figure drawn empty: {f}",
            page.display()
        );
    }
}

#[test]
fn the_report_pages_render_every_figure_in_chromium_with_no_console_error() {
    let Some(chromium) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    let paper = root.join("paper");
    steerfeel(&["-q", "paper", "--out", paper.to_str().unwrap()]);
    assert_renders(&chromium, &paper, root, 6);

    // A study's page: a sweep (one curve per factor) and a design (its indices), coarse and small.
    let coarse = ["--solver", "rk4", "--dt", "1e-4"];
    let sweep = root.join("sweep");
    let mut args = vec!["-q", "scaling", "sweep", "--factors", "J_em,k_tb", "--points", "3"];
    args.extend(coarse);
    args.extend(["--out", sweep.to_str().unwrap()]);
    steerfeel(&args);
    assert_renders(&chromium, &sweep, root, 1);
    let design = root.join("design");
    let mut args = vec!["-q", "scaling", "design", "--factors", "J_em,c_em", "--samples", "8"];
    args.extend(coarse);
    args.extend(["--out", design.to_str().unwrap()]);
    steerfeel(&args);
    assert_renders(&chromium, &design, root, 1);
}

/// The probe tells a drawn figure from an empty one and a loaded image from a missing one (what
/// the test above relies on to fail).
#[test]
fn the_probe_sees_an_empty_figure_and_a_missing_image() {
    let Some(chromium) = chromium_or_skip() else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let page_dir = dir.path().join("page");
    std::fs::create_dir_all(&page_dir).unwrap();
    let drawn = (0..12)
        .map(|i| format!("<line x1=\"0\" y1=\"{i}0\" x2=\"300\" y2=\"{i}0\" stroke=\"black\"/><text x=\"5\" y=\"{i}5\">{i}</text>"))
        .collect::<String>();
    let page = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>t</title>\n</head>\n<body>\n\
         <figure id=\"empty\"><svg width=\"400\" height=\"300\"></svg></figure>\n\
         <figure id=\"drawn\"><svg width=\"400\" height=\"300\">{drawn}</svg></figure>\n\
         <img src=\"missing.png\" alt=\"\">\n</body>\n</html>\n"
    );
    std::fs::write(page_dir.join("report.html"), page).unwrap();
    let r = render(&chromium, &page_dir.join("report.html"), dir.path());
    let by_id = |id: &str| r.figures.iter().find(|f| f["id"] == id).cloned().expect(id);
    assert_eq!(by_id("empty")["drawn"], 0, "{:?}", r.figures);
    assert_eq!(by_id("drawn")["drawn"], 24, "{:?}", r.figures);
    assert_eq!(by_id("drawn")["width"], 400, "{:?}", r.figures);
    assert_eq!(r.images.len(), 1);
    assert_eq!(r.images[0]["loaded"], false, "{:?}", r.images);
    assert!(!r.errors.is_empty(), "the missing image's error event is kept");
}
