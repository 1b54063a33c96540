//! `steerfeel scaling` end to end: a small sweep and design with a coarse solver, the inputs
//! refused before any simulation (exit code 2), shards merged into exactly the single run, a
//! failing point recorded rather than dropped, and given points (SALib's layout) evaluated.

use std::path::Path;
use std::process::Output;

mod common;
use common::{stderr, steerfeel};

/// The coarse, fast solver of these tests.
const COARSE: [&str; 4] = ["--solver", "rk4", "--dt", "1e-4"];

fn scaling(args: &[&str]) -> Output {
    let mut all = vec!["scaling"];
    all.extend_from_slice(args);
    all.push("-q");
    steerfeel(&all)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_small_sweep_writes_its_points_figure_and_json_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sweep");
    let mut args = vec![
        "sweep",
        "--factors",
        "J_em,k_tb",
        "--points",
        "2",
        "--json",
        "--out",
        s(&out),
    ];
    args.extend(COARSE);
    let o = scaling(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out.join("points.csv"));
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some(
            "index,block,J_em,k_tb,s,s_predicted,amplitude,mean_relative_error_pct,excitation_window_error_pct,\
             tau_hwa,criterion_met,hwa_runs,status,reason"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Two points per factor and the base value 1 between them.
    assert_eq!(rows.len(), 6);
    let values: Vec<(&str, &str, &str)> = rows.iter().map(|r| (r[1], r[2], r[3])).collect();
    assert_eq!(
        values,
        vec![
            ("J_em", "0.25", "1"),
            ("J_em", "1", "1"),
            ("J_em", "4", "1"),
            ("k_tb", "1", "0.25"),
            ("k_tb", "1", "1"),
            ("k_tb", "1", "4")
        ]
    );
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0], i.to_string());
        assert_eq!((r[12], r[13]), ("ok", ""), "{r:?}");
        let s: f64 = r[4].parse().unwrap();
        let amplitude: f64 = r[6].parse().unwrap();
        assert!((s * 4.5 - amplitude).abs() < 1e-12, "s = amplitude / T_max: {r:?}");
        // The prediction's held-out accuracy over [0.25, 4] is 5.6 % at worst (README); these
        // one-factor points lie well inside it.
        let predicted: f64 = r[5].parse().unwrap();
        assert!(
            (predicted / s - 1.0).abs() < 0.03,
            "predicted {predicted} against searched {s}"
        );
    }
    assert_eq!(rows[1][4..12], rows[4][4..12], "the base point twice, the same run");
    assert!(
        (rows[1][4].parse::<f64>().unwrap() - 0.725).abs() < 0.005,
        "the paper's s on the default set"
    );
    for f in [
        "scaling_sweep.svg",
        "scaling_sweep.png",
        "scaling_prediction.svg",
        "scaling_prediction.png",
        "study.json",
    ] {
        assert!(out.join(f).metadata().unwrap().len() > 100, "{f}");
    }
    let html = read(&out.join("report.html"));
    for part in [
        "<figure id=\"scaling_sweep\">",
        "<figure id=\"scaling_prediction\">",
        "<h2 id=\"prediction\">",
        "<code>hwa.motor.inertia</code>",
    ] {
        assert!(html.contains(part), "report.html lacks {part}");
    }
    assert!(!html.contains("http"), "the page names no outside address");
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["study"]["kind"], "sweep");
    assert_eq!(json["study"]["factors"], serde_json::json!(["J_em", "k_tb"]));
    assert_eq!(json["summary"]["points"], 6);
    assert_eq!(json["summary"]["failed"], 0);
    assert_eq!(json["summary"]["prediction"]["points"], 6);
    assert!(json["summary"]["prediction"]["max_relative_error"].as_f64().unwrap() < 0.03);
    let j_em = &json["summary"]["factors"][0];
    assert_eq!(j_em["values"], serde_json::json!([0.25, 1.0, 4.0]));
    assert_eq!(j_em["scaling_coefficient"].as_array().unwrap().len(), 3);
    assert!(j_em["change_pct_at_lower"].as_f64().unwrap() < -5.0, "{j_em}");
    assert!(
        json["study"].get("params").is_none(),
        "stdout leaves the parameter list out"
    );
    let study: serde_json::Value = serde_json::from_str(&read(&out.join("study.json"))).unwrap();
    assert_eq!(study["study"]["params"]["eps.rack.mass"], 200.0);
}

#[test]
fn bad_input_exits_2_before_any_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("never");
    let o_flag = s(&out);
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["sweep", "--factors", "J_em,J_xx"], "J_xx"),
        (vec!["sweep", "--factors", "J_em,J_em"], "twice"),
        (vec!["sweep", "--range", "4,0.25"], "empty or inverted"),
        (vec!["sweep", "--range", "1,1"], "empty or inverted"),
        (vec!["sweep", "--range", "0,4"], "> 0"),
        (vec!["sweep", "--range", "-0.5,4"], "> 0"),
        (vec!["sweep", "--range", "0.25"], "two bounds"),
        (vec!["sweep", "--range", "a,4"], "not a number"),
        (vec!["sweep", "--points", "1"], "at least 2"),
        (vec!["sweep", "--shard", "0/3", "--out", o_flag], "K/N"),
        (vec!["sweep", "--shard", "4/3", "--out", o_flag], "K/N"),
        (vec!["sweep", "--shard", "1of3", "--out", o_flag], "K/N"),
        (vec!["sweep", "--shard", "1/3"], "needs --out"),
        (vec!["design", "--samples", "1"], "base samples"),
        (vec!["design", "--confidence", "1"], "--confidence"),
        (vec!["sweep", "--dt", "1e-4", "--rtol", "1e-6"], "rtol"),
        (vec!["sweep", "--sample", "0"], "sample"),
    ];
    for (args, needle) in cases {
        let o = scaling(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(needle), "{args:?}: {e}");
    }
    // An unknown factor lists the known ones.
    let e = stderr(&scaling(&["sweep", "--factors", "J_xx"]));
    assert!(
        e.contains("did you mean `J_em`") && e.contains("k_tb (torsion_bar_stiffness)"),
        "{e}"
    );
    assert!(!out.join("points.csv").exists(), "nothing was run");
}

/// Runs `args` whole into `dir/whole` and as `n` shards into `dir/shard{k}`, merges the shards
/// into `dir/merged`, and returns the three folders' paths.
fn whole_shards_merged(
    dir: &Path,
    args: &[&str],
    n: usize,
) -> (std::path::PathBuf, Vec<std::path::PathBuf>, std::path::PathBuf) {
    let whole = dir.join("whole");
    let mut a = args.to_vec();
    a.extend(["--out", s(&whole)]);
    let o = scaling(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    let shards: Vec<std::path::PathBuf> = (1..=n).map(|k| dir.join(format!("shard{k}"))).collect();
    for (k, shard_dir) in shards.iter().enumerate() {
        let shard = format!("{}/{n}", k + 1);
        let mut a = args.to_vec();
        a.extend(["--shard", &shard, "--out", s(shard_dir)]);
        let o = scaling(&a);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let merged = dir.join("merged");
    let mut a = vec!["merge", "--out", s(&merged)];
    a.extend(shards.iter().rev().map(|p| s(p)));
    let o = scaling(&a);
    assert!(o.status.success(), "{}", stderr(&o));
    (whole, shards, merged)
}

#[test]
fn shards_merged_give_exactly_the_single_run_and_misfits_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec!["sweep", "--factors", "J_em,k_tb", "--points", "2"];
    args.extend(COARSE);
    let (whole, shards, merged) = whole_shards_merged(dir.path(), &args, 4);
    for f in ["points.csv", "study.json", "scaling_sweep.svg"] {
        assert_eq!(read(&merged.join(f)), read(&whole.join(f)), "{f}");
    }
    assert_eq!(
        read(&shards[3].join("points.csv")).lines().count(),
        2,
        "shard 4/4: header and point 3"
    );
    assert!(!shards[0].join("scaling_sweep.svg").exists(), "a shard draws no figure");

    let merge = |dirs: &[&Path]| {
        let out = dir.path().join("bad");
        let mut a = vec!["merge", "--out", s(&out)];
        a.extend(dirs.iter().map(|p| s(p)));
        scaling(&a)
    };
    let [s1, s2, s3, s4] = [&shards[0], &shards[1], &shards[2], &shards[3]].map(|p| p.as_path());
    let o = merge(&[s1, s2, s4]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing: 3/4"), "{}", stderr(&o));
    let o = merge(&[s1, s2, s3, s4, s2]);
    assert!(
        o.status.code() == Some(2) && stderr(&o).contains("twice"),
        "{}",
        stderr(&o)
    );
    // A shard of another study (another range) does not fit.
    let other = dir.path().join("other");
    let mut a = args.clone();
    a.extend(["--range", "0.5,2", "--shard", "3/4", "--out", s(&other)]);
    assert!(scaling(&a).status.success());
    let o = merge(&[s1, s2, &other, s4]);
    assert!(
        o.status.code() == Some(2) && stderr(&o).contains("different studies"),
        "{}",
        stderr(&o)
    );
    // A folder without its points file.
    std::fs::remove_file(shards[1].join("points.csv")).unwrap();
    let o = merge(&[s1, s2, s3, s4]);
    assert!(
        o.status.code() == Some(2) && stderr(&o).contains("points.csv"),
        "{}",
        stderr(&o)
    );
    let o = merge(&[s1, &dir.path().join("nowhere"), s3, s4]);
    assert!(
        o.status.code() == Some(2) && stderr(&o).contains("study.json"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_small_design_gives_its_indices_and_merged_shards_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "design",
        "--factors",
        "J_em,c_em",
        "--samples",
        "4",
        "--resamples",
        "50",
    ];
    args.extend(COARSE);
    let (whole, _, merged) = whole_shards_merged(dir.path(), &args, 3);
    for f in ["points.csv", "study.json", "indices.csv", "indices.json"] {
        assert_eq!(read(&merged.join(f)), read(&whole.join(f)), "{f}");
    }
    let points = read(&whole.join("points.csv"));
    let blocks: Vec<&str> = points
        .lines()
        .skip(1)
        .take(4)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(blocks, ["A", "AB_J_em", "AB_c_em", "B"], "SALib's order");
    assert_eq!(points.lines().count(), 1 + 4 * 4);
    let indices = read(&whole.join("indices.csv"));
    assert_eq!(
        indices.lines().next(),
        Some("factor,S1,S1_conf,S1_low,S1_high,ST,ST_conf,ST_low,ST_high")
    );
    assert_eq!(indices.lines().count(), 3);
    assert!(whole.join("sobol_indices.png").exists() && whole.join("sobol_indices.svg").exists());
    // `indices` recomputes the same numbers from the folder.
    let again = dir.path().join("again");
    let o = scaling(&["indices", s(&whole), "--resamples", "50", "--out", s(&again)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&again.join("indices.csv")), indices);
}

#[test]
fn a_failing_point_is_a_row_with_its_reason_and_the_rest_goes_on() {
    // Given points, in Saltelli's layout for one factor (A, AB, B): a motor shaft 400 times
    // stiffer than the EPS one makes RK4 at dt = 1e-4 s diverge; the others run.
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("given.csv");
    std::fs::write(&file, "k_ms\n1\n400\n400\n2\n0.5\n0.5\n0.7\n1.5\n1.5\n").unwrap();
    let out = dir.path().join("eval");
    let mut args = vec!["eval", "--points", s(&file), "--out", s(&out)];
    args.extend(COARSE);
    let o = scaling(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("try a smaller step, e.g. --dt 1e-5"),
        "{}",
        stderr(&o)
    );
    let points = read(&out.join("points.csv"));
    let rows: Vec<&str> = points.lines().skip(1).collect();
    assert_eq!(rows.len(), 9, "no row dropped");
    for (i, row) in rows.iter().enumerate() {
        let failed = i == 1 || i == 2;
        assert_eq!(row.contains(",failed,"), failed, "{row}");
        if failed {
            assert!(row.contains("simulation diverged"), "{row}");
        }
    }
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        text.contains("2 base samples used, 1 left out"),
        "the first sample's group is left out of the indices: {text}"
    );
    assert!(out.join("indices.csv").exists());
    // A points file naming an unknown factor is refused.
    std::fs::write(&file, "k_xx\n1\n").unwrap();
    let o = scaling(&["eval", "--points", s(&file)]);
    assert!(
        o.status.code() == Some(2) && stderr(&o).contains("k_xx"),
        "{}",
        stderr(&o)
    );
}

/// `scaling predict`: the reduced-model prediction in JSON, and with `--verify` the searched s*
/// beside it; on the default set (equal parameters, inside the fit range) the two agree within
/// the prediction's held-out maximum error of 1 % (README, "The scaling coefficient over
/// parameter ratios").
#[test]
fn predict_prints_the_prediction_and_verifies_it_against_the_search() {
    let o = scaling(&["predict", "--json", "--verify"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let predicted = v["predicted"].as_f64().expect("predicted");
    let searched = v["searched"].as_f64().expect("searched");
    assert!((searched - 0.7251).abs() < 1e-3, "searched {searched}");
    assert!(
        (predicted / searched - 1.0).abs() < 0.01,
        "predicted {predicted}, searched {searched}"
    );
    assert_eq!(v["relative_difference"].as_f64(), Some(predicted / searched - 1.0));
    assert_eq!(v["in_fit_range"], serde_json::Value::Bool(true));
    assert_eq!(v["ratios"]["c_em"].as_f64(), Some(1.0));
    // Solver options without --verify would be silently ignored: an input error instead.
    let o = scaling(&["predict", "--dt", "1e-4"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--verify"), "{}", stderr(&o));
}
