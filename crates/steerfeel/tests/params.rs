//! Parameter files: the embedded default, the schema, validation errors.

use steerfeel::{Error, Parameters, EMBEDDED_TOML};

const DEFAULT_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../params/paper.toml");

/// The embedded params/paper.toml is exactly the documented rendering of the schema defaults.
/// Regenerate with `STEERFEEL_BLESS=1 cargo test -p steerfeel --test params`.
#[test]
fn embedded_file_matches_schema_defaults() {
    let generated = Parameters::default().to_documented_toml();
    if std::env::var_os("STEERFEEL_BLESS").is_some() {
        std::fs::write(DEFAULT_PATH, &generated).unwrap();
        return;
    }
    assert_eq!(
        EMBEDDED_TOML, generated,
        "params/paper.toml is stale: rerun with STEERFEEL_BLESS=1"
    );
    assert_eq!(Parameters::embedded(), Parameters::default());
}

#[test]
fn documented_toml_round_trips() {
    let mut p = Parameters::default();
    p.set("hwa.motor.inertia", 1.25e-4).unwrap();
    p.set("eps.rack.damping", 1234.5).unwrap();
    let text = p.to_documented_toml();
    let back = Parameters::from_toml_str(&text, "roundtrip").unwrap();
    assert_eq!(back, p);
    assert!(back.is_overridden("hwa.motor.inertia"));
}

#[test]
fn every_key_has_unit_symbol_and_meaning() {
    for (path, value, spec) in Parameters::default().entries() {
        assert!(
            !spec.unit.is_empty() && !spec.symbol.is_empty() && !spec.meaning.is_empty(),
            "{path}"
        );
        assert!(
            spec.constraint.admits(value),
            "{path} default {value} violates its own constraint"
        );
    }
}

#[test]
fn hwa_and_rwa_inherit_eps_values_when_not_given() {
    let mut text = EMBEDDED_TOML.to_string();
    let at = text.find("[eps.steering_wheel]\ninertia").expect("the section") + "[eps.steering_wheel]\n".len();
    let end = at + text[at..].find('\n').unwrap();
    text.replace_range(at..end, "inertia = 0.05");
    let p = Parameters::from_toml_str(&text, "t").unwrap();
    assert_eq!(p.eps().steering_wheel.inertia, 0.05);
    assert_eq!(p.hwa().steering_wheel.inertia, 0.05, "hwa inherits eps");
    let text = format!("{EMBEDDED_TOML}\n[hwa.column]\ndamping = 0.5\n");
    let p = Parameters::from_toml_str(&text, "t").unwrap();
    assert_eq!(p.hwa().column.damping, 0.5);
    assert_eq!(p.hwa().column.inertia, p.eps().column.inertia);
    assert_eq!(p.rwa().column.damping, p.eps().column.damping);
}

#[test]
fn set_on_eps_follows_into_inheriting_hwa() {
    let mut p = Parameters::default();
    p.set("eps.column.damping", 0.3).unwrap();
    assert_eq!(p.hwa().column.damping, 0.3);
    p.set("hwa.column.damping", 0.1).unwrap();
    p.set("eps.column.damping", 0.2).unwrap();
    assert_eq!(p.hwa().column.damping, 0.1, "an overridden hwa key keeps its value");
    assert!(matches!(
        p.set("eps.rack.dampin", 1.0),
        Err(Error::UnknownParameter { .. })
    ));
    assert!(matches!(
        p.set("eps.rack.damping", -1.0),
        Err(Error::InvalidValue { .. })
    ));
}

/// One bad file and the words its message must contain.
struct BadCase {
    edit: fn(&str) -> String,
    must_contain: &'static [&'static str],
}

fn replace_line(text: &str, starts: &str, with: &str) -> String {
    text.lines()
        .map(|l| {
            if l.starts_with(starts) {
                with.to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn bad_files_give_errors_naming_file_key_and_value() {
    let cases = [
        BadCase {
            edit: |t| t.replacen("mass ", "masss ", 1),
            must_contain: &["bad.toml", "eps.rack.masss", "unknown", "mass"],
        },
        BadCase {
            edit: |t| replace_line(t, "preload", ""),
            must_contain: &["bad.toml", "missing", "eps.worm_drive.preload"],
        },
        BadCase {
            edit: |t| replace_line(t, "lead_angle_deg", "lead_angle_deg = 95.0"),
            must_contain: &["bad.toml", "eps.worm_drive.lead_angle_deg", "95", "between 0 and 90"],
        },
        BadCase {
            edit: |t| replace_line(t, "shaft_stiffness", "shaft_stiffness = 0"),
            must_contain: &["bad.toml", "eps.motor.shaft_stiffness", "= 0", "> 0"],
        },
        BadCase {
            edit: |t| replace_line(t, "shaft_damping", "shaft_damping = -0.1"),
            must_contain: &["eps.motor.shaft_damping", "-0.1", ">= 0"],
        },
        BadCase {
            edit: |t| replace_line(t, "duration", "duration = nan"),
            must_contain: &["excitation.duration", "NaN", "finite"],
        },
        BadCase {
            edit: |t| replace_line(t, "duration", "duration = \"fast\""),
            must_contain: &["excitation.duration", "fast"],
        },
        BadCase {
            edit: |t| format!("{t}\n[hwa.rack]\nmass = 3.0\n"),
            must_contain: &["hwa.rack", "unknown"],
        },
        BadCase {
            edit: |t| format!("{t}\n[vehicle]\nspeed = 3.0\n"),
            must_contain: &["vehicle", "unknown"],
        },
        BadCase {
            edit: |t| t.replacen("[eps.rack]", "[eps.rack", 1),
            must_contain: &["bad.toml", "TOML"],
        },
    ];
    for case in cases {
        let text = (case.edit)(EMBEDDED_TOML);
        let err = Parameters::from_toml_str(&text, "bad.toml").expect_err("must be rejected");
        let msg = err.to_string();
        for word in case.must_contain {
            assert!(msg.contains(word), "message `{msg}` lacks `{word}`");
        }
    }
}
