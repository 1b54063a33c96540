//! The core stays `no_std`, and works with nothing but itself: its default dependency tree has no
//! `std` in it, and its models and steppers run (and stand still) without the `steerfeel` crate.

use std::process::Command;

use steerfeel_core::{Dopri5, Eps, EpsParams, EpsPorts, Held, Rk4, Rodas4, Stepper, WormContact, WormDrive};

/// Packages the core may pull in with its default features: itself, libm (the float functions
/// without std), thiserror without its `std` feature, and thiserror's derive macro with the
/// proc-macro crates it is built with (host build-time crates: they never reach the target).
const ALLOWED: [&str; 7] = [
    "steerfeel-core",
    "libm",
    "thiserror",
    "thiserror-impl",
    "proc-macro2",
    "quote",
    "syn",
];
/// Also allowed: a dependency of the proc-macro crates above.
const ALLOWED_HOST: [&str; 1] = ["unicode-ident"];

/// `cargo tree` of the core alone, default features, normal and build dependencies, one
/// `name version features` line per package.
fn core_tree() -> String {
    let run = |offline: bool| {
        let mut cmd = Command::new(env!("CARGO"));
        cmd.current_dir(env!("CARGO_MANIFEST_DIR")).args([
            "tree",
            "-p",
            "steerfeel-core",
            "-e",
            "normal,build",
            "--prefix",
            "none",
            "-f",
            "{p} {f}",
        ]);
        if offline {
            cmd.arg("--offline");
        }
        cmd.output().expect("run cargo tree")
    };
    // Offline first (no network needed: Cargo.lock pins everything); online if that fails.
    let out = match run(true) {
        out if out.status.success() => out,
        _ => run(false),
    };
    assert!(
        out.status.success(),
        "cargo tree failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

/// Guards the `no_std` promise of the core (it runs on an ECU): with its default features no
/// package in its dependency tree is outside the allowed list, and none has a `std` feature on
/// (thiserror in particular must come without it).
#[test]
fn default_features_pull_no_std_into_the_dependency_tree() {
    let tree = core_tree();
    let mut packages = Vec::new();
    for line in tree.lines().filter(|l| !l.trim().is_empty()) {
        // e.g. `thiserror v2.0.12 ` or `libm v0.2.11 arch,default` or
        // `thiserror-impl v2.0.12 (proc-macro) ` or `steerfeel-core v0.1.0 (/path) default`
        // and `(*)` at the end of a package already shown.
        let mut words = line.trim().splitn(3, ' ');
        let name = words.next().expect("a package name");
        let _version = words.next().expect("a version");
        let rest = words.next().unwrap_or("").trim();
        let rest = rest.strip_suffix("(*)").unwrap_or(rest).trim();
        let rest = match rest.strip_prefix('(') {
            Some(r) => r.split_once(')').map_or("", |(_, after)| after).trim(),
            None => rest,
        };
        let features: Vec<&str> = rest.split(',').filter(|f| !f.is_empty()).collect();
        assert!(
            ALLOWED.contains(&name) || ALLOWED_HOST.contains(&name),
            "steerfeel-core's default features pull in `{name}`, which is not known to be no_std \
             (allowed: {ALLOWED:?} and {ALLOWED_HOST:?}); the line: `{line}`\nthe whole tree:\n{tree}"
        );
        assert!(
            !features.contains(&"std"),
            "`{name}` has its `std` feature enabled under steerfeel-core's default features: it \
             leaks std into the no_std core (a dependency declared without \
             `default-features = false`, or a feature that turns std on); the line: `{line}`\n\
             the whole tree:\n{tree}"
        );
        packages.push(name);
    }
    for needed in ["steerfeel-core", "libm", "thiserror"] {
        assert!(
            packages.contains(&needed),
            "`{needed}` is missing from the tree; has the parsing of `cargo tree` gone wrong?\n{tree}"
        );
    }
}

/// Guards the crate attribute itself: without `#![no_std]` the core would link std whatever its
/// dependencies.
#[test]
fn the_core_is_declared_no_std() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/src/lib.rs");
    let lib = std::fs::read_to_string(path).expect("read src/lib.rs");
    assert!(
        lib.lines().any(|l| l.trim() == "#![no_std]"),
        "{path} has no `#![no_std]` line: the core must stay no_std"
    );
    // std may only come in for the `std` feature (std floats) or the unit tests.
    for line in lib.lines().filter(|l| l.contains("extern crate std")) {
        let at = lib.find(line).expect("the line");
        let before = lib[..at].lines().last().unwrap_or("");
        assert!(
            before.contains("cfg(") && before.contains("feature = \"std\""),
            "`{line}` in {path} is not behind the `std` feature: `{before}`"
        );
    }
}

/// Guards the paper's own check (Table 1, index 0) with the core alone: the EPS at rest under
/// zero held inputs stays exactly at rest under every stepper (the preloaded flanks balance, the
/// friction is odd), while 4.5 N m held moves it.
#[test]
fn zero_held_input_gives_exactly_zero_motion_under_every_stepper() {
    let eps = Eps::new(EpsParams::default());
    let zero = Held(EpsPorts::default());
    let torque = Held(EpsPorts {
        motor_torque: 4.5,
        ..EpsPorts::default()
    });
    let rk4 = Rk4::new(1e-5).unwrap();
    let dopri5 = Dopri5::new(1e-6, 1e-8).unwrap();
    let rodas4 = Rodas4::new(1e-6, 1e-8).unwrap();
    fn run<St: Stepper<10>>(mut stepper: St, eps: &Eps, input: &Held<EpsPorts>) -> [f64; 10] {
        for k in 1..=100 {
            stepper.advance_to(eps, input, k as f64 * 1e-3).unwrap();
        }
        assert_eq!(stepper.time(), 0.1);
        *stepper.state()
    }
    let runs: [(&str, [f64; 10], [f64; 10]); 3] = [
        (
            "rk4",
            run(rk4.stepper(), &eps, &zero),
            run(rk4.stepper(), &eps, &torque),
        ),
        (
            "dopri5",
            run(dopri5.stepper(), &eps, &zero),
            run(dopri5.stepper(), &eps, &torque),
        ),
        (
            "rodas4",
            run(rodas4.stepper(), &eps, &zero),
            run(rodas4.stepper(), &eps, &torque),
        ),
    ];
    for (name, still, moved) in runs {
        assert!(
            still.iter().all(|&v| v == 0.0),
            "{name}: moved under zero input: {still:?}"
        );
        assert!(
            moved[Eps::STEERING_WHEEL_ANGLE] > 0.01,
            "{name}: 4.5 N m must turn the wheel: {moved:?}"
        );
    }
}

/// Guards the worm kinematics of Eqs. 3.16 to 3.28: the static ratio is r_ww / (r_wg tan gamma)
/// for the default worm drive (computed here from the parameters, not from the contact's sin and
/// cos), to rounding.
#[test]
fn worm_ratio_is_the_closed_form() {
    let wd = WormDrive::default();
    let closed_form = wd.wheel_radius / (wd.worm_radius * wd.lead_angle_deg.to_radians().tan());
    let ratio = WormContact::new(&wd).ratio();
    assert!(
        ((ratio - closed_form) / closed_form).abs() <= 1e-14,
        "ratio {ratio} vs r_ww / (r_wg tan gamma) = {closed_form}"
    );
    // The default drive: 0.041 / (0.009 tan 12.5 deg), about 20.5 worm turns per wheel turn.
    assert!((20.0..21.0).contains(&ratio), "{ratio}");
}
