//! A whole parameter file ([`Parameters`]): TOML loading with validation and eps→hwa/rwa
//! inheritance, dotted-path get/set, and the documented TOML writer.
//!
//! The schema (every key's meaning, SI unit, the paper's symbol, constraint and default) is
//! steerfeel-core's `section!` tables; the documented default file (`steerfeel params`), the
//! rustdoc and the validation all come from them. Angles are in degrees only where the key ends
//! in `_deg`.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use steerfeel_core::{Constraint, EpsParams, Excitation, FieldSpec, HwaParams, RwaParams, Section};

use crate::error::{did_you_mean, Error, Result};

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

/// The name used in messages for the embedded default parameter file.
pub const EMBEDDED_NAME: &str = "<embedded params/paper.toml>";

/// The embedded default parameter file, as shipped in `params/paper.toml`.
pub const EMBEDDED_TOML: &str = include_str!("../../../../params/paper.toml");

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
            ("eps", "rack") => &$($m)? $p.eps.rack,
            ("hwa", "steering_wheel") => &$($m)? $p.hwa.steering_wheel,
            ("hwa", "torsion_bar") => &$($m)? $p.hwa.torsion_bar,
            ("hwa", "column") => &$($m)? $p.hwa.column,
            ("hwa", "worm") => &$($m)? $p.hwa.worm,
            ("hwa", "motor") => &$($m)? $p.hwa.motor,
            ("hwa", "worm_drive") => &$($m)? $p.hwa.worm_drive,
            ("rwa", "column") => &$($m)? $p.rwa.column,
            ("rwa", "worm") => &$($m)? $p.rwa.worm,
            ("rwa", "motor") => &$($m)? $p.rwa.motor,
            ("rwa", "worm_drive") => &$($m)? $p.rwa.worm_drive,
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

    /// Parses and validates parameter TOML; `file` names the source in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::ParamsSyntax {
            file: file.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let mut params = Parameters::default();
        for (name, value) in &table {
            if !SYSTEMS.contains(&name.as_str()) {
                return Err(unknown(file, name, SYSTEMS.iter().copied()));
            }
            if value.as_table().is_none() {
                return Err(Error::InvalidValue {
                    file: file.into(),
                    key: name.clone(),
                    value: value.to_string(),
                    expected: "a table".into(),
                });
            }
        }
        let empty = toml::Table::new();
        let get_table = |name: &str| table.get(name).and_then(|v| v.as_table()).unwrap_or(&empty);

        // eps and excitation: every key required.
        let eps = get_table("eps");
        check_section_names(file, "eps", eps)?;
        for section in EPS_SECTIONS {
            let sub = sub_table(file, "eps", section, eps)?;
            let target = params.section_mut("eps", section).expect("eps section");
            read_section(file, &format!("eps.{section}"), sub, target, true)?;
        }
        let exc = get_table("excitation");
        read_section(file, "excitation", Some(exc), &mut params.excitation, true)?;
        if !table.contains_key("excitation") {
            return Err(Error::MissingKey {
                file: file.into(),
                key: "excitation".into(),
                expected: "the [excitation] table".into(),
            });
        }

        // hwa and rwa: inherit from eps, then override.
        params.inherit_from_eps();
        for system in ["hwa", "rwa"] {
            let t = get_table(system);
            check_section_names(file, system, t)?;
            for &section in section_names(system) {
                let sub = sub_table(file, system, section, t)?;
                if let Some(sub) = sub {
                    let prefix = format!("{system}.{section}");
                    let target = params.section_mut(system, section).expect("section");
                    read_section(file, &prefix, Some(sub), target, false)?;
                    for key in sub.keys() {
                        params.overrides.insert(format!("{prefix}.{key}"));
                    }
                }
            }
        }
        Ok(params)
    }

    /// Copies every `eps` value into the `hwa`/`rwa` keys that are not overridden.
    fn inherit_from_eps(&mut self) {
        for system in ["hwa", "rwa"] {
            for &section in section_names(system) {
                let fields = self.section("eps", section).expect("eps").fields();
                for f in fields {
                    let path = format!("{system}.{section}.{}", f.key);
                    if self.overrides.contains(&path) {
                        continue;
                    }
                    let v = self.section("eps", section).and_then(|s| s.get(f.key)).expect("key");
                    *self
                        .section_mut(system, section)
                        .and_then(|s| s.get_mut(f.key))
                        .expect("key") = v;
                }
            }
        }
    }

    /// The section `system.section` (e.g. `("eps", "rack")`), if it exists.
    pub fn section(&self, system: &str, section: &str) -> Option<&dyn Section> {
        section_of!(self, system, section)
    }

    /// Mutable access to the section `system.section`.
    pub fn section_mut(&mut self, system: &str, section: &str) -> Option<&mut dyn Section> {
        section_of!(self, system, section, mut)
    }

    /// Every parameter path (`eps.rack.damping`, `excitation.duration`, …) in file order.
    pub fn paths() -> Vec<String> {
        let p = Parameters::default();
        let mut out = Vec::new();
        for system in ["eps", "hwa", "rwa"] {
            for &section in section_names(system) {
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
            hint: did_you_mean(path, all.iter().map(String::as_str)),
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
                file: "<set>".into(),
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

    /// The parameter set as a documented TOML file: every key with its meaning, unit and symbol.
    ///
    /// `hwa`/`rwa` keys appear only where they are overridden; the rest inherit from `eps`.
    /// Parsing the output gives back an equal [`Parameters`] (values print in shortest
    /// round-trip form).
    pub fn to_documented_toml(&self) -> String {
        let mut s = String::new();
        s.push_str(
            "# steerfeel parameter file. SI units; angles in degrees only where the key ends in _deg.\n\
             # Each key: value, then its meaning, [unit] and (the paper's symbol).\n\
             # [hwa.*] and [rwa.*] keys that are not given take the [eps.*] value: the paper's\n\
             # special case of equal EPS and HWA parameters (section 4).\n",
        );
        for system in ["eps", "hwa", "rwa"] {
            for &section in section_names(system) {
                let sec = self.section(system, section).expect("section");
                let given: Vec<&FieldSpec> = sec
                    .fields()
                    .iter()
                    .filter(|f| system == "eps" || self.overrides.contains(&format!("{system}.{section}.{}", f.key)))
                    .collect();
                if given.is_empty() {
                    continue;
                }
                let _ = writeln!(s, "\n[{system}.{section}]");
                for f in given {
                    write_key(&mut s, f, sec.get(f.key).expect("key"));
                }
            }
            if system != "eps" && !self.overrides.iter().any(|p| p.starts_with(&format!("{system}."))) {
                let sections = section_names(system).join(", ");
                let _ = writeln!(
                    s,
                    "\n# [{system}.*] ({sections}): not given, every key takes the [eps.*] value."
                );
            }
        }
        s.push_str("\n[excitation]\n");
        for f in Excitation::FIELDS {
            write_key(&mut s, f, self.excitation.get(f.key).expect("key"));
        }
        s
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

fn write_key(s: &mut String, f: &FieldSpec, value: f64) {
    let v = format!("{value:?}");
    let _ = writeln!(
        s,
        "{:<20} = {:<12} # {} [{}] ({})",
        f.key, v, f.meaning, f.unit, f.symbol
    );
}

fn unknown<'a>(file: &str, key: &str, candidates: impl IntoIterator<Item = &'a str>) -> Error {
    Error::UnknownKey {
        file: file.into(),
        key: key.into(),
        hint: did_you_mean(key.rsplit('.').next().unwrap_or(key), candidates),
    }
}

fn check_section_names(file: &str, system: &str, t: &toml::Table) -> Result<()> {
    let names = section_names(system);
    for (name, v) in t {
        if !names.contains(&name.as_str()) {
            return Err(unknown(file, &format!("{system}.{name}"), names.iter().copied()));
        }
        if v.as_table().is_none() {
            return Err(Error::InvalidValue {
                file: file.into(),
                key: format!("{system}.{name}"),
                value: v.to_string(),
                expected: "a table".into(),
            });
        }
    }
    Ok(())
}

fn sub_table<'t>(file: &str, system: &str, section: &str, t: &'t toml::Table) -> Result<Option<&'t toml::Table>> {
    match t.get(section) {
        None => Ok(None),
        Some(v) => v.as_table().map(Some).ok_or_else(|| Error::InvalidValue {
            file: file.into(),
            key: format!("{system}.{section}"),
            value: v.to_string(),
            expected: "a table".into(),
        }),
    }
}

fn read_section(
    file: &str,
    prefix: &str,
    table: Option<&toml::Table>,
    target: &mut dyn Section,
    required: bool,
) -> Result<()> {
    let fields = target.fields();
    let empty = toml::Table::new();
    let table = match table {
        Some(t) => t,
        None if required => {
            return Err(Error::MissingKey {
                file: file.into(),
                key: prefix.into(),
                expected: format!("the [{prefix}] table"),
            })
        }
        None => &empty,
    };
    for (key, value) in table {
        let Some(spec) = fields.iter().find(|f| f.key == key) else {
            return Err(unknown(file, &format!("{prefix}.{key}"), fields.iter().map(|f| f.key)));
        };
        let full = format!("{prefix}.{key}");
        let expected = describe(spec.constraint, spec.unit);
        let v = match value {
            toml::Value::Float(f) => *f,
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(Error::InvalidValue {
                    file: file.into(),
                    key: full,
                    value: other.to_string(),
                    expected,
                })
            }
        };
        if !spec.constraint.admits(v) {
            return Err(Error::InvalidValue {
                file: file.into(),
                key: full,
                value: value.to_string(),
                expected,
            });
        }
        *target.get_mut(key).expect("key in schema") = v;
    }
    if required {
        for f in fields {
            if !table.contains_key(f.key) {
                return Err(Error::MissingKey {
                    file: file.into(),
                    key: format!("{prefix}.{}", f.key),
                    expected: format!("{} [{}] ({})", f.meaning, f.unit, f.symbol),
                });
            }
        }
    }
    Ok(())
}
