//! `steerfeel feel` end to end: the JSON's keys and the weave's agreement of the SBW car with the
//! EPS car, the Eq. 5.2 strategy's miss, the files of `--out`, the latency sweep that finds the
//! loop unstable, bad inputs, and `steerfeel params --car`.

use std::path::Path;
use std::process::Output;

use serde_json::Value;

mod common;
use common::{stderr, steerfeel};

fn json(o: &Output) -> Value {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    serde_json::from_slice(&o.stdout).expect("stdout is one JSON object")
}

/// The weave figures, as the JSON names them.
const WEAVE_FIGURES: [&str; 13] = [
    "torque_at_0g",
    "torque_dead_band",
    "torque_gradient_0g",
    "torque_gradient_01g",
    "lateral_acceleration_at_0nm",
    "steering_stiffness",
    "steering_sensitivity",
    "torque_hysteresis",
    "angle_hysteresis",
    "friction_torque",
    "peak_lateral_acceleration",
    "peak_steering_wheel_torque",
    "peak_steering_wheel_angle",
];

/// The differences [%] of a report (or sweep entry) that exist.
fn differences(v: &Value) -> Vec<(String, f64)> {
    v["difference_pct"]
        .as_object()
        .expect("difference_pct is an object")
        .iter()
        .filter_map(|(k, d)| d.as_f64().map(|d| (k.clone(), d)))
        .collect()
}

/// With the default (the paper's strategy with the matching: the EPS emulated in the HWA's
/// controller, zero latency, ideal sensors), every weave figure of the SBW car is within 10 % of
/// the EPS car's: the criterion. The library gives about 2.5 % at most today; 10 % is
/// the bound, not a tolerance fitted to today's number.
#[test]
fn the_default_weave_agrees_within_10_percent_and_the_json_has_the_documented_keys() {
    let v = json(&steerfeel(&["feel", "--manoeuvre", "weave", "--json"]));
    for key in [
        "manoeuvre",
        "strategy",
        "speed",
        "window",
        "eps",
        "sbw",
        "difference_pct",
        "tracking",
        "stability",
        "latency",
        "latency_sweep",
    ] {
        assert!(v.get(key).is_some(), "key `{key}` missing: {v}");
    }
    assert_eq!(v["manoeuvre"], "weave");
    assert_eq!(v["strategy"], "predictor");
    assert!(
        (v["speed"].as_f64().unwrap() - 100.0 / 3.6).abs() < 1e-12,
        "100 km/h in m/s"
    );
    assert_eq!(v["window"], serde_json::json!([5.0, 20.0]));
    assert_eq!(v["latency"], 0.0);
    assert!(v["latency_sweep"].is_null(), "no sweep without several latencies");
    assert_eq!(v["stability"]["stable"], true);
    for car in ["eps", "sbw"] {
        for figure in WEAVE_FIGURES {
            let x = v[car][figure].as_f64();
            assert!(x.is_some_and(f64::is_finite), "{car}.{figure} = {}", v[car][figure]);
        }
    }
    // SI units: the peak steering wheel angle is the target's, sized on the EPS car for
    // 2 m/s^2 (about 17.6 deg), in rad; and the weave reaches its 2 m/s^2.
    let peak = v["eps"]["peak_steering_wheel_angle"].as_f64().unwrap();
    assert!((0.2..0.4).contains(&peak), "peak angle {peak} rad");
    let ay = v["eps"]["peak_lateral_acceleration"].as_f64().unwrap();
    assert!((ay - 2.0).abs() < 0.01, "peak lateral acceleration {ay} m/s^2");
    let d = differences(&v);
    assert_eq!(d.len(), WEAVE_FIGURES.len(), "every weave figure is compared: {d:?}");
    for (figure, pct) in &d {
        assert!(pct.abs() <= 10.0, "{figure}: {pct} %");
    }
    for part in ["rack", "pinion"] {
        for key in ["rms", "max", "delay"] {
            assert!(
                v["tracking"][part][key].as_f64().is_some_and(f64::is_finite),
                "tracking.{part}.{key}"
            );
        }
    }
    // The pinion, which the RWA's controller holds, follows the rack target to well under a
    // tenth of a millimetre (the weave's rack amplitude is about 2.5 mm).
    assert!(v["tracking"]["pinion"]["max"].as_f64().unwrap() < 1e-4);
}

/// Eq. 5.2's scaling coefficient compensates the HWA's inertia, not the rack's statics: its
/// on-centre torque misses the EPS's by more than 10 %, and the table marks what misses.
#[test]
fn the_scale_strategy_misses_by_more_than_10_percent_and_the_table_marks_it() {
    let v = json(&steerfeel(&[
        "feel",
        "--manoeuvre",
        "weave",
        "--strategy",
        "scale",
        "--json",
    ]));
    assert_eq!(v["strategy"], "scale");
    let d = differences(&v);
    let worst = d.iter().map(|(_, p)| p.abs()).fold(0.0, f64::max);
    assert!(worst > 10.0, "scale: {d:?}");
    let gradient = d.iter().find(|(f, _)| f == "torque_gradient_0g").unwrap().1;
    assert!(
        gradient < -10.0,
        "the scaled HWA gives a lighter on-centre gradient: {gradient} %"
    );
    let o = steerfeel(&["feel", "--manoeuvre", "weave", "--strategy", "scale"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let row = text
        .lines()
        .find(|l| l.starts_with("torque_gradient_0g "))
        .expect("a row per figure");
    assert!(row.ends_with('*'), "the miss is marked: {row}");
    let marked = text
        .lines()
        .find(|l| l.contains("* beyond 10 %: "))
        .expect("the marked list");
    assert!(marked.contains("torque_gradient_0g"), "{text}");
}

/// The largest number of points of the polylines drawn in `colour` in an SVG.
fn most_points(svg: &str, colour: &str) -> usize {
    svg.split("<polyline")
        .skip(1)
        .filter(|p| p.contains(&format!("stroke=\"{colour}\"")))
        .filter_map(|p| p.split("points=\"").nth(1)?.split('"').next())
        .map(|points| points.split_whitespace().count())
        .max()
        .unwrap_or(0)
}

/// The EPS car's green and the SBW car's red of the figures.
const EPS_GREEN: &str = "#009600";
const SBW_RED: &str = "#DC1414";

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// `--out DIR` writes the JSON `--json` prints, both cars' histories with units in the header,
/// and the figures with both cars' curves; nothing else (no temporary file) is left.
#[test]
fn out_writes_the_json_the_histories_and_the_figures_of_both_cars() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("feel");
    let o = steerfeel(&["feel", "--manoeuvre", "weave", "--json", "--out", out.to_str().unwrap()]);
    let printed = json(&o);
    let file: Value = serde_json::from_str(&read(&out.join("feel.json"))).unwrap();
    assert_eq!(printed, file, "feel.json is what --json prints");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let expected = [
        "eps.csv",
        "feel.json",
        "sbw.csv",
        "time_histories.png",
        "time_histories.svg",
        "torque_angle.png",
        "torque_angle.svg",
        "torque_lateral_acceleration.png",
        "torque_lateral_acceleration.svg",
    ];
    assert_eq!(names, expected);
    for (name, columns) in [("eps.csv", 10), ("sbw.csv", 14)] {
        let text = read(&out.join(name));
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), columns, "{name}: {header:?}");
        assert_eq!(
            &header[..4],
            [
                "t_s",
                "target_angle_rad",
                "steering_wheel_angle_rad",
                "steering_wheel_torque_nm"
            ]
        );
        assert!(header.contains(&"lateral_acceleration_m_per_s2") && header.contains(&"rack_position_m"));
        // 20 s at 1 ms: 20 001 rows, each a full row of numbers.
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 20_001, "{name}");
        let last: Vec<f64> = rows[20_000].split(',').map(|f| f.parse().unwrap()).collect();
        assert_eq!(last.len(), columns);
        assert_eq!(last[0], 20.0);
    }
    assert!(read(&out.join("sbw.csv"))
        .lines()
        .next()
        .unwrap()
        .ends_with("rack_target_m,rwa_motor_torque_nm,rack_force_estimate_n,pinion_position_m"));
    for stem in ["torque_angle", "torque_lateral_acceleration", "time_histories"] {
        let svg = read(&out.join(format!("{stem}.svg")));
        assert!(
            svg.contains("EPS") && svg.contains("SBW"),
            "{stem}: the legend names both cars"
        );
        // Each car's curve is drawn from its samples (about 4000 points a curve at most).
        for colour in [EPS_GREEN, SBW_RED] {
            let n = most_points(&svg, colour);
            assert!((1000..=4001).contains(&n), "{stem}: {n} points in {colour}");
        }
        let png = std::fs::read(out.join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
    }
    let histories = read(&out.join("time_histories.svg"));
    for label in [
        "steering wheel angle [deg]",
        "lateral acceleration [m/s^2]",
        "rack position [mm]",
    ] {
        assert!(histories.contains(label), "time histories: panel `{label}`");
    }
}

/// A latency sweep: at 10 ms the emulation strategy's loop on the car of the boost curve alone
/// loses stability (its EPS column mode near 7.4 Hz is lightly damped, and the rack force
/// arriving late gives it negative damping).
/// That is a result, not a failure: exit 0, the point reported unstable with when and why, no
/// figures (never NaN), and the sweep's files.
/// The car file of the boost curve alone, as the car was before `[eps.controller]` (a 0.3 N m
/// dead band, v_half 10 m/s, no controller): its lightly damped column mode loses the emulation
/// loop at 10 ms (the default car's damping keeps it).
fn boost_curve_alone(dir: &Path) -> String {
    let d = steerfeel::CarParams::default();
    let car = steerfeel::CarParams {
        assist: steerfeel::Assist {
            dead_band: 0.3,
            gain_half_speed: 10.0,
            ..d.assist
        },
        eps_controller: steerfeel::EpsEcu::from(d.assist).controller,
        // The RWA steering to each angle frame as it says (no latency bridged), as before.
        rwa_controller: steerfeel::RwaController {
            latency_compensation: 0.0,
            ..d.rwa_controller
        },
        ..d
    };
    let file = dir.join("boost_curve_alone.toml");
    std::fs::write(&file, steerfeel::car_params_toml(&car)).unwrap();
    file.to_str().unwrap().to_string()
}

#[test]
fn a_latency_that_destabilises_the_loop_is_reported_with_exit_0() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let car = boost_curve_alone(dir.path());
    // The run, as a table (below) and as JSON with its files.
    let run = [
        "feel",
        "--manoeuvre",
        "weave",
        "--strategy",
        "emulation",
        "--car",
        &car,
        "--latency",
        "0,10",
    ];
    let o = steerfeel(&[&run[..], &["--json", "--out", out.to_str().unwrap()]].concat());
    let v = json(&o);
    assert_eq!(v["latency"], 0.0, "the main run is at the car file's latency");
    let sweep = v["latency_sweep"].as_array().expect("a sweep");
    assert_eq!(sweep.len(), 2);
    assert_eq!(sweep[0]["latency"], 0.0);
    assert_eq!(sweep[0]["stability"]["stable"], true);
    assert_eq!(sweep[0]["difference_pct"], v["difference_pct"], "0 ms is the main run");
    assert!((sweep[1]["latency"].as_f64().unwrap() - 0.01).abs() < 1e-15);
    let lost = &sweep[1]["stability"];
    assert_eq!(lost["stable"], false, "{lost}");
    let t = lost["time"].as_f64().unwrap();
    assert!(t > 0.0 && t <= 20.0, "lost at {t} s");
    assert!(!lost["reason"].as_str().unwrap().is_empty());
    for key in ["sbw", "difference_pct", "tracking"] {
        assert!(
            sweep[1][key].is_null(),
            "{key} of the unstable point: {}",
            sweep[1][key]
        );
    }
    let csv = read(&out.join("latency_sweep.csv"));
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 3, "{csv}");
    assert!(rows[0].starts_with("latency_s,stable,unstable_time_s,"));
    assert!(rows[1].starts_with("0,true,,"), "{}", rows[1]);
    assert!(rows[2].starts_with("0.01,false,"), "{}", rows[2]);
    let svg = read(&out.join("latency_sweep.svg"));
    assert!(svg.contains("loop unstable"), "the unstable latency is marked");
    let text = steerfeel(&run);
    assert_eq!(text.status.code(), Some(0), "{}", stderr(&text));
    let text = String::from_utf8(text.stdout).unwrap();
    let row = text
        .lines()
        .find(|l| l.trim_start().starts_with("10 ms"))
        .expect("a row at 10 ms");
    assert!(row.contains("UNSTABLE"), "{row}");
    assert!(text.contains("10 ms: unstable from t = "), "{text}");
}

/// `--map` on a small grid: one cell per latency x frame loss x speed in the JSON, the CSV and
/// the figure, each stable for the default strategy (the predictor) with its largest
/// difference, and the table's map rows.
#[test]
fn the_stability_map_is_written_as_json_csv_figure_and_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("map");
    let args = [
        "feel",
        "--manoeuvre",
        "weave",
        "--map",
        "--latency",
        "0,20",
        "--map-loss",
        "0.2",
        "--map-speed",
        "60",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = steerfeel(&args);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    let row = text
        .lines()
        .find(|l| l.trim_start().starts_with("60 km/h"))
        .unwrap_or_else(|| panic!("no map row: {text}"));
    assert!(row.contains("20 %") && !row.contains("UNSTABLE"), "{row}");
    let v: Value = serde_json::from_str(&read(&out.join("feel.json"))).unwrap();
    let cells = v["stability_map"]["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 2);
    for (c, latency) in cells.iter().zip([0.0, 0.02]) {
        assert_eq!(c["latency"].as_f64().unwrap(), latency);
        assert_eq!(c["frame_loss"], 0.2);
        assert!((c["speed"].as_f64().unwrap() - 60.0 / 3.6).abs() < 1e-12);
        assert_eq!(c["stable"], true);
        assert!(c["largest_difference_pct"].as_f64().unwrap().abs() < 10.0, "{c}");
    }
    let csv = read(&out.join("stability_map.csv"));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("speed_kmh,latency_ms,frame_loss,stable,largest_difference_figure,largest_difference_pct")
    );
    assert!(lines.next().unwrap().starts_with("60,0,0.2,true,"), "{csv}");
    assert!(lines.next().unwrap().starts_with("60,20,0.2,true,"), "{csv}");
    assert!(out.join("stability_map.svg").exists() && out.join("stability_map.png").exists());
}

/// One latency sets the run's: the SBW car's latency is reported in seconds.
#[test]
fn one_latency_is_the_runs_latency() {
    let v = json(&steerfeel(&[
        "feel",
        "--manoeuvre",
        "weave",
        "--latency",
        "2",
        "--json",
    ]));
    assert!(
        (v["latency"].as_f64().unwrap() - 0.002).abs() < 1e-15,
        "{}",
        v["latency"]
    );
    assert!(v["latency_sweep"].is_null());
}

/// At standstill there is no lateral acceleration: no torque against it is drawn, and the table
/// says so.
#[test]
fn parking_draws_no_torque_against_lateral_acceleration_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("parking");
    let o = steerfeel(&["feel", "--manoeuvre", "parking", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("parking at standstill"), "{text}");
    assert!(text.contains("no torque against lateral acceleration figure"), "{text}");
    assert!(out.join("torque_angle.svg").exists() && out.join("time_histories.svg").exists());
    assert!(!out.join("torque_lateral_acceleration.svg").exists());
    let v: Value = serde_json::from_str(&read(&out.join("feel.json"))).unwrap();
    assert_eq!(v["speed"], 0.0);
    assert!(
        v["eps"]["torque_gradient"].is_null(),
        "no torque gradient at standstill"
    );
    assert!(
        v["eps"]["peak_steering_wheel_torque"].as_f64().unwrap() > 1.0,
        "the scrub is felt"
    );
}

/// Bad inputs exit 2 with a message that names what was wrong, before any run or file.
#[test]
fn bad_inputs_exit_2_naming_what_was_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let car = dir.path().join("car.toml");
    let good = steerfeel::car_params_toml(&steerfeel::CarParams::default());
    std::fs::write(&car, good.replace("dead_band ", "dead_bnd ")).unwrap();
    let source = dir.path().join("source.toml");
    std::fs::write(
        &source,
        good.replace("angle_source         = \"column\"", "angle_source = \"wheel\""),
    )
    .unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let cases: [(&[&str], &str); 12] = [
        (
            &["--manoeuvre", "parking", "--stability"],
            "--stability: the parking has no weave centre to linearise about",
        ),
        (
            &["--manoeuvre", "parking", "--map"],
            "--map: it compares the weave's figures, the parking has others",
        ),
        (
            &["--manoeuvre", "weave", "--map", "--map-loss", "0,1"],
            "--map: invalid setting `map frame loss` = 1: expected a probability in [0, 1)",
        ),
        (
            &["--manoeuvre", "weave", "--map", "--map-speed", "100,60"],
            "--map: invalid setting `map speed` = 16.67 m/s (60 km/h): expected increasing values, each once",
        ),
        (
            &["--manoeuvre", "weave", "--car", source.to_str().unwrap()],
            "key `sbw.bus.angle_source` = \"wheel\": expected one of column, steering_wheel (a string)",
        ),
        (
            &["--manoeuvre", "parking", "--speed", "30"],
            "invalid setting `speed` = 30 km/h: expected no speed: parking runs at standstill",
        ),
        (&["--manoeuvre", "zigzag"], "invalid value 'zigzag' for '--manoeuvre"),
        (
            &["--manoeuvre", "weave", "--latency", "0.3"],
            "--latency 0.3 ms: invalid setting `latency` = 3e-4 s: expected a whole number of controller periods (0.001 s)",
        ),
        (
            &["--manoeuvre", "weave", "--latency", "-1"],
            "--latency -1 ms: invalid setting `latency` = -0.001 s: expected a latency >= 0 s",
        ),
        (
            &["--manoeuvre", "weave", "--latency", "0,10,5"],
            "5 ms after 10 ms: expected increasing latencies",
        ),
        (
            &["--manoeuvre", "weave", "--car", car.to_str().unwrap()],
            "unknown key `eps.assist.dead_bnd`, did you mean `dead_band`?",
        ),
        (&["--manoeuvre", "weave", "--strategy", "mirror"], "invalid value 'mirror' for '--strategy"),
    ];
    for (args, message) in cases {
        let mut all = vec!["feel"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", out]);
        let o = steerfeel(&all);
        assert_eq!(o.status.code(), Some(2), "{all:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(message),
            "{all:?}: `{}` lacks `{message}`",
            stderr(&o)
        );
        assert!(o.stdout.is_empty(), "{all:?}");
        assert!(!Path::new(out).exists(), "{all:?} made the output folder");
    }
}

/// `steerfeel params --car` prints the documented default car file, which reads back as the
/// default car; with a file it prints that file's car in full.
#[test]
fn params_car_prints_the_documented_default_car_file() {
    let o = steerfeel(&["params", "--car"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("[sbw.bus]") && text.contains("(T_db)") && text.contains("[periods]"));
    let car = steerfeel::car_params_from_toml_str(&text, "stdout").unwrap();
    assert_eq!(car, steerfeel::CarParams::default());
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("car.toml");
    std::fs::write(&file, text.replace("latency              = 0.0", "latency = 3.0")).unwrap();
    let o = steerfeel(&["params", "--car", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let printed = steerfeel::car_params_from_toml_str(&String::from_utf8(o.stdout).unwrap(), "stdout").unwrap();
    assert_eq!(printed.bus.latency, 3);
    let o = steerfeel(&["params", "--car", "--params", "params/paper.toml"]);
    assert_eq!(o.status.code(), Some(2), "one file at a time");
}

/// `simulate --end-stops` puts the car file's end stops on the rack: the paper's pulse, which
/// drives the free EPS rack some 360 mm, ends inside x_max plus the stop's compliance; the HWA,
/// which has no rack, refuses the option, and `--car` alone is refused too.
#[test]
fn simulate_with_end_stops_holds_the_rack() {
    let dir = tempfile::tempdir().unwrap();
    let rack_peak = |extra: &[&str]| -> f64 {
        let out = dir.path().join("run.csv");
        let mut args = vec![
            "simulate",
            "--system",
            "eps",
            "--amplitude",
            "4.5",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = steerfeel(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let text = std::fs::read_to_string(&out).unwrap();
        let column = text
            .lines()
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == "x_r")
            .unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').nth(column).unwrap().parse::<f64>().unwrap().abs())
            .fold(0.0, f64::max)
    };
    assert!(rack_peak(&[]) > 0.3, "the free rack runs far");
    let stopped = rack_peak(&["--end-stops"]);
    assert!(stopped > 0.075 && stopped < 0.08, "the stop holds it: {stopped} m");
    let o = steerfeel(&[
        "simulate",
        "--system",
        "hwa",
        "--amplitude",
        "3",
        "--end-stops",
        "--out",
        "x.csv",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the HWA has no rack"), "{}", stderr(&o));
    let o = steerfeel(&[
        "simulate",
        "--system",
        "eps",
        "--amplitude",
        "3",
        "--car",
        "params/car.toml",
        "--out",
        "x.csv",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("--car applies with --end-stops only"),
        "{}",
        stderr(&o)
    );
}

/// `--stability`: per strategy the Floquet delay margin (`margin`, `frequency`,
/// `spectral_radius`), the centre's beside it (`centre_*`) and the sweep's `simulated`, in the
/// JSON and the table. Over 18 to 20 ms the emulation's Floquet margin and its sweep's first
/// unstable latency are both 19 ms (the list starts at 18, so "first" is within it).
#[test]
fn the_stability_analysis_reports_the_floquet_margin_beside_the_centres_and_the_sweep() {
    // One run: the table on stdout, the same analysis in `--out`'s feel.json.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = steerfeel(&[
        "feel",
        "--manoeuvre",
        "weave",
        "--stability",
        "--latency",
        "18,19,20",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(0), "{}", stderr(&run));
    let v: Value = serde_json::from_str(&read(&out.join("feel.json"))).unwrap();
    let rows = v["stability_analysis"].as_array().expect("stability_analysis");
    assert_eq!(rows.len(), 4);
    for r in rows {
        for key in [
            "strategy",
            "margin",
            "frequency",
            "spectral_radius",
            "centre_margin",
            "centre_frequency",
            "centre_spectral_radius",
            "simulated",
        ] {
            assert!(r.get(key).is_some(), "{key} missing from {r}");
        }
        assert_eq!(r["spectral_radius"].as_array().unwrap().len(), 3);
    }
    let emulation = rows.iter().find(|r| r["strategy"] == "emulation").unwrap();
    assert_eq!(emulation["margin"], 0.019);
    assert_eq!(emulation["simulated"], 0.019);
    let text = String::from_utf8(run.stdout).unwrap();
    assert!(
        text.contains("delay margin") && text.contains("at centre") && text.contains("first unstable (sweep)"),
        "{text}"
    );
}
