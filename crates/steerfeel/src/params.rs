//! Parameters of the EPS, HWA and RWA models: schema, defaults, TOML loading and validation.
//!
//! Every key has a meaning, an SI unit, the paper's symbol and a default, declared once in the
//! `section!` tables below; the documented default file (`steerfeel params`), the rustdoc and the
//! validation all come from those tables. Angles are in degrees only where the key ends in `_deg`.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use crate::error::{did_you_mean, Error, Result};

/// The physical constraint a parameter value must satisfy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Constraint {
    /// A finite number > 0 (inertias, stiffnesses, radii).
    Positive,
    /// A finite number >= 0 (dampings, preload, friction).
    NonNegative,
    /// An angle in degrees strictly between 0 and 90.
    AngleDeg,
}

impl Constraint {
    /// Whether `v` satisfies the constraint.
    pub fn admits(self, v: f64) -> bool {
        v.is_finite()
            && match self {
                Constraint::Positive => v > 0.0,
                Constraint::NonNegative => v >= 0.0,
                Constraint::AngleDeg => v > 0.0 && v < 90.0,
            }
    }

    fn describe(self, unit: &str) -> String {
        match self {
            Constraint::Positive => format!("a finite number > 0 ({unit})"),
            Constraint::NonNegative => format!("a finite number >= 0 ({unit})"),
            Constraint::AngleDeg => "an angle in degrees strictly between 0 and 90".to_string(),
        }
    }
}

/// The schema entry of one parameter key.
#[derive(Debug, Clone, Copy)]
pub struct FieldSpec {
    /// The TOML key within its section, e.g. `inertia`.
    pub key: &'static str,
    /// SI unit (degrees for `_deg` keys).
    pub unit: &'static str,
    /// The paper's symbol, e.g. `J_sw`.
    pub symbol: &'static str,
    /// What the parameter means.
    pub meaning: &'static str,
    /// What values are admissible.
    pub constraint: Constraint,
}

/// Uniform access to one parameter section (a TOML table such as `[eps.rack]`).
pub trait Section {
    /// The schema: one entry per key, in file order.
    fn fields(&self) -> &'static [FieldSpec];
    /// The value of `key`, if the section has it.
    fn get(&self, key: &str) -> Option<f64>;
    /// A mutable reference to the value of `key`, if the section has it.
    fn get_mut(&mut self, key: &str) -> Option<&mut f64>;
}

macro_rules! section {
    (
        $(#[doc = $sdoc:literal])*
        $name:ident {
            $( $field:ident = $default:literal, $unit:literal, $symbol:literal, $cons:ident, $meaning:literal; )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct $name {
            $(
                #[doc = concat!($meaning, ".\n\nUnit: ", $unit, ". Paper symbol: `", $symbol,
                                "`. Default: `", stringify!($default), "`.")]
                pub $field: f64,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $($field: $default),* }
            }
        }

        impl $name {
            /// The schema of this section: one entry per key, in file order.
            pub const FIELDS: &'static [FieldSpec] = &[
                $( FieldSpec {
                    key: stringify!($field),
                    unit: $unit,
                    symbol: $symbol,
                    meaning: $meaning,
                    constraint: Constraint::$cons,
                } ),*
            ];
        }

        impl Section for $name {
            fn fields(&self) -> &'static [FieldSpec] {
                Self::FIELDS
            }
            fn get(&self, key: &str) -> Option<f64> {
                match key {
                    $( stringify!($field) => Some(self.$field), )*
                    _ => None,
                }
            }
            fn get_mut(&mut self, key: &str) -> Option<&mut f64> {
                match key {
                    $( stringify!($field) => Some(&mut self.$field), )*
                    _ => None,
                }
            }
        }
    };
}

section! {
    /// The steering wheel (Eqs. 3.1, 3.6).
    SteeringWheel {
        inertia = 0.0401, "kg m^2", "J_sw", Positive, "Moment of inertia of the steering wheel";
        damping = 0.02926, "N m s/rad", "c_sw", NonNegative, "Viscous damping of the steering wheel";
    }
}

section! {
    /// The torsion bar between steering wheel and column (Eqs. 3.1, 3.2, 3.6, 3.7).
    TorsionBar {
        stiffness = 121.7, "N m/rad", "k_tb", Positive, "Torsional stiffness of the torsion bar";
    }
}

section! {
    /// The column with the worm wheel (Eqs. 3.2, 3.7, 3.10).
    Column {
        inertia = 0.002838, "kg m^2", "J_ww", Positive, "Moment of inertia of the column and worm wheel assembly";
        damping = 0.01547, "N m s/rad", "c_ww", NonNegative,
            "Viscous damping of the column (used in Eqs. 3.2, 3.7, 3.10; absent from the paper's nomenclature)";
    }
}

section! {
    /// The worm (Eqs. 3.3, 3.8, 3.11).
    Worm {
        inertia = 1e-5, "kg m^2", "J_wg", Positive, "Moment of inertia of the worm";
    }
}

section! {
    /// The electric motor and its shaft coupling to the worm (Eqs. 3.3, 3.4, 3.8, 3.9, 3.11, 3.12).
    Motor {
        inertia = 3.063e-4, "kg m^2", "J_em", Positive, "Moment of inertia of the motor rotor";
        damping = 2.297e-4, "N m s/rad", "c_em", NonNegative, "Viscous damping of the motor";
        shaft_stiffness = 274.0, "N m/rad", "k_ms", Positive, "Stiffness of the motor shaft / worm engagement";
        shaft_damping = 0.001081, "N m s/rad", "c_ms", NonNegative, "Damping of the motor shaft / worm engagement";
    }
}

section! {
    /// The worm drive contact (Eqs. 3.16 to 3.28).
    WormDrive {
        worm_radius = 0.009, "m", "r_wg", Positive, "Pitch radius of the worm";
        wheel_radius = 0.041, "m", "r_ww", Positive, "Pitch radius of the worm wheel";
        lead_angle_deg = 12.5, "deg", "gamma", AngleDeg, "Lead angle of the worm thread";
        pressure_angle_deg = 19.54, "deg", "beta", AngleDeg, "Normal pressure angle of the flanks";
        contact_stiffness = 1e7, "N/m", "k_c", Positive, "Stiffness of each flank contact (points 1 and 2)";
        preload = 10.11, "N", "F_0", NonNegative, "Anti-rattle preload pressing the worm into the wheel";
        friction_max = 0.01306, "-", "mu_kmax", NonNegative,
            "Maximum kinetic friction coefficient of the Rooney-Deravi law (Eq. 3.26)";
        friction_sharpness = 100.7, "s/m", "C", Positive,
            "Sharpness of the tanh friction law (Eq. 3.26): about 1 / saturation sliding speed";
    }
}

section! {
    /// The rack and pinion (Eqs. 3.2, 3.5, 3.10, 3.13).
    Rack {
        mass = 200.0, "kg", "m_r", Positive, "Mass of the steering rack with what moves with it (the default lumps the tie rods and both wheels about their steering axes, reflected to the rack)";
        stiffness = 8.59e5, "N/m", "k_r", Positive, "Stiffness between pinion and rack";
        damping = 1385.0, "N s/m", "c_r", NonNegative, "Damping of the rack";
        pinion_radius = 0.008, "m", "r_p", Positive,
            "Pinion radius in the rack coupling torque of Eq. 3.2 (energy-conserving when equal to C_f)";
        c_factor = 0.008, "m/rad", "C_f", Positive, "C-factor: rack travel per pinion radian (Eqs. 3.2, 3.5)";
    }
}

section! {
    /// The pulse excitation of the experiment (Eqs. 4.5, 4.6).
    Excitation {
        reference_amplitude = 4.5, "N m", "T_max", Positive, "Amplitude of the reference EPS motor torque pulse";
        duration = 0.125, "s", "tau", Positive, "Duration of the torque pulse";
    }
}

/// Parameters of the column EPS, 5 degrees of freedom (Eqs. 3.1 to 3.5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EpsParams {
    /// `[eps.steering_wheel]`
    pub steering_wheel: SteeringWheel,
    /// `[eps.torsion_bar]`
    pub torsion_bar: TorsionBar,
    /// `[eps.column]`
    pub column: Column,
    /// `[eps.worm]`
    pub worm: Worm,
    /// `[eps.motor]`
    pub motor: Motor,
    /// `[eps.worm_drive]`
    pub worm_drive: WormDrive,
    /// `[eps.rack]`
    pub rack: Rack,
}

/// Parameters of the SBW hand wheel actuator, 4 degrees of freedom (Eqs. 3.6 to 3.9).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HwaParams {
    /// `[hwa.steering_wheel]`
    pub steering_wheel: SteeringWheel,
    /// `[hwa.torsion_bar]`
    pub torsion_bar: TorsionBar,
    /// `[hwa.column]`
    pub column: Column,
    /// `[hwa.worm]`
    pub worm: Worm,
    /// `[hwa.motor]`
    pub motor: Motor,
    /// `[hwa.worm_drive]`
    pub worm_drive: WormDrive,
}

/// Parameters of the SBW road wheel actuator, 4 degrees of freedom (Eqs. 3.10 to 3.13).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RwaParams {
    /// `[rwa.column]`
    pub column: Column,
    /// `[rwa.worm]`
    pub worm: Worm,
    /// `[rwa.motor]`
    pub motor: Motor,
    /// `[rwa.worm_drive]`
    pub worm_drive: WormDrive,
    /// `[rwa.rack]`
    pub rack: Rack,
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
pub const EMBEDDED_TOML: &str = include_str!("../../../params/paper.toml");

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
                expected: spec.constraint.describe(spec.unit),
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
        let expected = spec.constraint.describe(spec.unit);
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
