//! A whole parameter file ([`Parameters`]): TOML loading with validation and eps→hwa/rwa
//! inheritance, dotted-path get/set, and the documented TOML writer.
//!
//! The schema (every key's meaning, SI unit, the paper's symbol, constraint and default) is
//! steerfeel-core's `section!` tables; the documented default file (`steerfeel params`), the
//! rustdoc and the validation all come from them. Angles are in degrees only where the key ends
//! in `_deg`.

use std::collections::BTreeSet;
use std::path::Path;

use steerfeel_core::{Constraint, ContactFriction, EpsParams, Excitation, FieldSpec, HwaParams, RwaParams, Section};

pub(crate) mod friction;
pub(crate) mod read;
pub(crate) mod write;

use crate::error::{closest, Error, Result};

/// What a key admits, with its unit: "a finite number > 0 (kg m^2)".
pub(crate) fn describe(constraint: Constraint, unit: &str) -> String {
    match constraint {
        Constraint::AngleDeg => constraint.expected().to_string(),
        _ => format!("{} ({unit})", constraint.expected()),
    }
}

/// A whole parameter file: the three systems and the excitation.
///
/// `hwa` and `rwa` keys not given in the file take the `eps` value (the paper's special case of
/// equal parameters, section 4); [`Parameters::set`] keeps that link for keys never overridden.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Parameters {
    /// The reference EPS.
    pub eps: EpsParams,
    /// The SBW hand wheel actuator.
    pub hwa: HwaParams,
    /// The SBW road wheel actuator.
    pub rwa: RwaParams,
    /// The experiment's pulse.
    pub excitation: Excitation,
    /// The worm contacts' friction of eps, hwa, rwa (`friction_law` of `[*.worm_drive]`,
    /// `[*.lugre]`): read through [`Parameters::friction`], set through
    /// [`Parameters::set_friction_law`] and the `*.lugre.*` paths, so inheritance holds.
    friction: [ContactFriction; 3],
    /// Dotted paths of `hwa`/`rwa` keys given explicitly (not inherited from `eps`).
    overrides: BTreeSet<String>,
}

/// The top-level tables of a parameter file.
pub const SYSTEMS: [&str; 4] = ["eps", "hwa", "rwa", "excitation"];
const EPS_SECTIONS: [&str; 7] = [
    "steering_wheel",
    "torsion_bar",
    "column",
    "worm",
    "motor",
    "worm_drive",
    "rack",
];
const HWA_SECTIONS: [&str; 6] = ["steering_wheel", "torsion_bar", "column", "worm", "motor", "worm_drive"];
const RWA_SECTIONS: [&str; 5] = ["column", "worm", "motor", "worm_drive", "rack"];

fn section_names(system: &str) -> &'static [&'static str] {
    match system {
        "eps" => &EPS_SECTIONS,
        "hwa" => &HWA_SECTIONS,
        "rwa" => &RWA_SECTIONS,
        _ => &[],
    }
}

/// The optional section of each system: the LuGre law's `[*.lugre]` (absent: its defaults).
const LUGRE_SECTION: &str = "lugre";
const EPS_ALL_SECTIONS: [&str; 8] = [
    "steering_wheel",
    "torsion_bar",
    "column",
    "worm",
    "motor",
    "worm_drive",
    LUGRE_SECTION,
    "rack",
];
const HWA_ALL_SECTIONS: [&str; 7] = [
    "steering_wheel",
    "torsion_bar",
    "column",
    "worm",
    "motor",
    "worm_drive",
    LUGRE_SECTION,
];
const RWA_ALL_SECTIONS: [&str; 6] = ["column", "worm", "motor", "worm_drive", LUGRE_SECTION, "rack"];

/// Every section of a system in file order: [`section_names`] with the optional `lugre` after
/// `worm_drive`.
fn all_sections(system: &str) -> &'static [&'static str] {
    match system {
        "eps" => &EPS_ALL_SECTIONS,
        "hwa" => &HWA_ALL_SECTIONS,
        "rwa" => &RWA_ALL_SECTIONS,
        _ => &[],
    }
}

/// The name used in messages for the embedded default parameter file.
pub const EMBEDDED_NAME: &str = "<embedded params/paper.toml>";

/// The embedded default parameter file, as shipped in `params/paper.toml`.
pub const EMBEDDED_TOML: &str = include_str!("../../../../../params/paper.toml");

/// `&` (or `&mut` with a trailing `mut`) of the section named `(system, section)`.
macro_rules! section_of {
    ($p:expr, $system:expr, $section:expr $(, $m:ident)?) => {
        Some(match ($system, $section) {
            ("eps", "steering_wheel") => &$($m)? $p.eps.steering_wheel,
            ("eps", "torsion_bar") => &$($m)? $p.eps.torsion_bar,
            ("eps", "column") => &$($m)? $p.eps.column,
            ("eps", "worm") => &$($m)? $p.eps.worm,
            ("eps", "motor") => &$($m)? $p.eps.motor,
            ("eps", "worm_drive") => &$($m)? $p.eps.worm_drive,
            ("eps", "lugre") => &$($m)? $p.friction[0].lugre,
            ("eps", "rack") => &$($m)? $p.eps.rack,
            ("hwa", "steering_wheel") => &$($m)? $p.hwa.steering_wheel,
            ("hwa", "torsion_bar") => &$($m)? $p.hwa.torsion_bar,
            ("hwa", "column") => &$($m)? $p.hwa.column,
            ("hwa", "worm") => &$($m)? $p.hwa.worm,
            ("hwa", "motor") => &$($m)? $p.hwa.motor,
            ("hwa", "worm_drive") => &$($m)? $p.hwa.worm_drive,
            ("hwa", "lugre") => &$($m)? $p.friction[1].lugre,
            ("rwa", "column") => &$($m)? $p.rwa.column,
            ("rwa", "worm") => &$($m)? $p.rwa.worm,
            ("rwa", "motor") => &$($m)? $p.rwa.motor,
            ("rwa", "worm_drive") => &$($m)? $p.rwa.worm_drive,
            ("rwa", "lugre") => &$($m)? $p.friction[2].lugre,
            ("rwa", "rack") => &$($m)? $p.rwa.rack,
            ("excitation", "") => &$($m)? $p.excitation,
            _ => return None,
        })
    };
}

impl Parameters {
    /// The embedded default set (`params/paper.toml`), parsed and validated.
    pub fn embedded() -> Self {
        // The embedded file is checked by a test; failure here is a build defect.
        Self::from_toml_str(EMBEDDED_TOML, EMBEDDED_NAME).expect("embedded params/paper.toml is valid")
    }

    /// Reads and validates a parameter file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The section `system.section` (e.g. `("eps", "rack")`), if it exists.
    pub fn section(&self, system: &str, section: &str) -> Option<&dyn Section> {
        section_of!(self, system, section)
    }

    /// Mutable access to the section `system.section`.
    pub fn section_mut(&mut self, system: &str, section: &str) -> Option<&mut dyn Section> {
        section_of!(self, system, section, mut)
    }

    /// Every parameter path (`eps.rack.damping`, `excitation.duration`, …) in file order (the
    /// `*.lugre.*` keys of the optional `[*.lugre]` tables after `*.worm_drive.*`).
    pub fn paths() -> Vec<String> {
        let p = Parameters::default();
        let mut out = Vec::new();
        for system in ["eps", "hwa", "rwa"] {
            for &section in all_sections(system) {
                for f in p.section(system, section).expect("section").fields() {
                    out.push(format!("{system}.{section}.{}", f.key));
                }
            }
        }
        for f in Excitation::FIELDS {
            out.push(format!("excitation.{}", f.key));
        }
        out
    }

    fn split_path(path: &str) -> Option<(&str, &str, &str)> {
        let parts: Vec<&str> = path.split('.').collect();
        match parts.as_slice() {
            [system, section, key] => Some((system, section, key)),
            ["excitation", key] => Some(("excitation", "", key)),
            _ => None,
        }
    }

    fn unknown_path(path: &str) -> Error {
        let all = Self::paths();
        Error::UnknownParameter {
            path: path.to_string(),
            hint: closest(path, all.iter().map(String::as_str)),
        }
    }

    /// The value at a dotted path, e.g. `eps.rack.damping`.
    pub fn get(&self, path: &str) -> Result<f64> {
        Self::split_path(path)
            .and_then(|(sys, sec, key)| self.section(sys, sec)?.get(key))
            .ok_or_else(|| Self::unknown_path(path))
    }

    /// The schema entry of a dotted path.
    pub fn spec(path: &str) -> Result<FieldSpec> {
        let p = Parameters::default();
        Self::split_path(path)
            .and_then(|(sys, sec, key)| p.section(sys, sec)?.fields().iter().find(|f| f.key == key).copied())
            .ok_or_else(|| Self::unknown_path(path))
    }

    /// Sets the value at a dotted path, after checking its constraint.
    ///
    /// Setting an `eps` key also sets the `hwa`/`rwa` keys that inherit it (never overridden), so
    /// the paper's equal-parameter case stays equal. Setting an `hwa`/`rwa` key marks it overridden.
    pub fn set(&mut self, path: &str, value: f64) -> Result<()> {
        let spec = Self::spec(path)?;
        if !spec.constraint.admits(value) {
            return Err(Error::InvalidValue {
                file: crate::error::ValueOrigin::SetByPath,
                key: path.into(),
                value: value.to_string(),
                expected: describe(spec.constraint, spec.unit),
            });
        }
        let (sys, sec, key) = Self::split_path(path).expect("checked by spec");
        *self
            .section_mut(sys, sec)
            .and_then(|s| s.get_mut(key))
            .expect("checked") = value;
        match sys {
            "eps" => {
                for other in ["hwa", "rwa"] {
                    let p = format!("{other}.{sec}.{key}");
                    if !self.overrides.contains(&p) {
                        if let Some(v) = self.section_mut(other, sec).and_then(|s| s.get_mut(key)) {
                            *v = value;
                        }
                    }
                }
            }
            "hwa" | "rwa" => {
                self.overrides.insert(path.to_string());
            }
            _ => {}
        }
        Ok(())
    }

    /// Whether an `hwa`/`rwa` key was given explicitly rather than inherited from `eps`.
    pub fn is_overridden(&self, path: &str) -> bool {
        self.overrides.contains(path)
    }

    /// Every parameter as `(path, value, spec)`, eps, hwa, rwa, excitation, in file order.
    pub fn entries(&self) -> Vec<(String, f64, FieldSpec)> {
        Self::paths()
            .into_iter()
            .map(|p| {
                let v = self.get(&p).expect("own path");
                let spec = Self::spec(&p).expect("own path");
                (p, v, spec)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_path_takes_three_parts_or_the_excitation_two() {
        assert_eq!(Parameters::split_path("eps.rack.mass"), Some(("eps", "rack", "mass")));
        assert_eq!(
            Parameters::split_path("excitation.duration"),
            Some(("excitation", "", "duration"))
        );
        assert_eq!(Parameters::split_path("eps.rack"), None);
        assert_eq!(Parameters::split_path("eps.rack.mass.kg"), None);
        assert_eq!(Parameters::split_path("hwa.duration"), None);
    }

    #[test]
    fn every_path_resolves_to_its_schema_entry_and_value() {
        let p = Parameters::embedded();
        let paths = Parameters::paths();
        // steering wheel 2, torsion bar 1, column 2, worm 1, motor 4, worm drive 8, lugre 6, rack
        // 5 keys: the EPS has all eight sections, the HWA all but the rack, the RWA all but the
        // first two (the 6 LuGre keys of the optional [*.lugre] tables included in each).
        let per_system = |sys: &str| paths.iter().filter(|q| q.starts_with(&format!("{sys}."))).count();
        assert_eq!(per_system("eps"), 29);
        assert_eq!(per_system("hwa"), 24);
        assert_eq!(per_system("rwa"), 26);
        assert_eq!(per_system("excitation"), 2);
        for path in &paths {
            let spec = Parameters::spec(path).unwrap();
            assert_eq!(path.rsplit('.').next(), Some(spec.key), "{path}");
            assert!(spec.constraint.admits(p.get(path).unwrap()), "{path}");
        }
    }

    #[test]
    fn an_unknown_path_is_an_error_with_the_nearest_path() {
        let e = Parameters::embedded().get("eps.rack.dampin").unwrap_err().to_string();
        assert!(
            e.contains("eps.rack.dampin") && e.contains("did you mean `eps.rack.damping`"),
            "{e}"
        );
    }

    #[test]
    fn setting_an_eps_key_moves_the_inheriting_keys_and_not_the_overridden_ones() {
        let mut p = Parameters::embedded();
        p.set("hwa.motor.inertia", 1e-3).unwrap();
        p.set("eps.motor.inertia", 2e-3).unwrap();
        assert_eq!(p.get("rwa.motor.inertia").unwrap(), 2e-3, "rwa inherits");
        assert_eq!(p.get("hwa.motor.inertia").unwrap(), 1e-3, "hwa was overridden");
        assert!(p.is_overridden("hwa.motor.inertia") && !p.is_overridden("rwa.motor.inertia"));
        let e = p.set("eps.motor.inertia", -1.0).unwrap_err().to_string();
        assert!(e.contains("> 0"), "{e}");
        assert_eq!(
            p.get("eps.motor.inertia").unwrap(),
            2e-3,
            "a rejected value changes nothing"
        );
    }
}
