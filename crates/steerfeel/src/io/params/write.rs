//! Writing a parameter set as a documented TOML file: every key with its meaning, unit and
//! symbol.

use std::fmt::Write as _;

use steerfeel_core::{Excitation, FieldSpec, Section};

use super::{section_names, Parameters};

impl Parameters {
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
}

pub(crate) fn write_key(s: &mut String, f: &FieldSpec, value: f64) {
    let v = format!("{value:?}");
    let _ = writeln!(
        s,
        "{:<20} = {:<12} # {} [{}] ({})",
        f.key, v, f.meaning, f.unit, f.symbol
    );
}
