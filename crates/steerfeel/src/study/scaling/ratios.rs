//! The factors of the scaling study: the nine HWA/EPS parameter ratios of Eq. 5.3 ([`Ratio`]),
//! and the factors that are not ratios but move s* all the same ([`Factor`]): the EPS reference
//! amplitude T_max and the EPS-only rack.
//!
//! Eq. 5.3 asks for s = T_em'Amp / T_max as a function of J_em'/J_em, J_wg'/J_wg, J_ww'/J_ww,
//! J_sw'/J_sw, k_ms'/k_ms, k_tb'/k_tb, c_em'/c_em, c_ms'/c_ms, c_sw'/c_sw and T_em'/T_em. The
//! first nine are HWA parameters over their EPS counterparts: a [`Ratio`] sets the HWA value to
//! the ratio times the EPS value. The last one is not a parameter ratio: T_em' is the HWA torque
//! the experiment solves for, so s cannot depend on it. What the torque level does change is s
//! itself, through the worm friction (the only part of either model that is not linear in the
//! torque): the study takes T_em'/T_em of Eq. 5.3 as the EPS reference amplitude T_max
//! (`excitation.reference_amplitude`), [`Factor::ReferenceAmplitude`], a multiple of the base
//! value. The rack (`eps.rack.mass`, `eps.rack.stiffness`, `eps.rack.damping`) has no HWA
//! counterpart, but it loads the EPS reference and so moves s: [`Factor::RackMass`],
//! [`Factor::RackStiffness`] and [`Factor::RackDamping`], each a multiple of its base value.

use std::fmt;
use std::str::FromStr;

use steerfeel_core::SystemKind;

use crate::error::{did_you_mean, Error, Result};
use crate::io::Parameters;

/// One of the nine HWA/EPS parameter ratios of Eq. 5.3 (HWA value over EPS value): the core's
/// typed key of the parameter, whose field it reads and writes in both systems.
pub use steerfeel_core::ScalingRatio as Ratio;

/// The dotted TOML path of `ratio`'s parameter in `kind`, e.g. `hwa.motor.inertia` (for the
/// files, the command line and messages; the library reaches the field through the key).
pub fn ratio_path(ratio: Ratio, kind: SystemKind) -> String {
    format!("{kind}.{}.{}", ratio.section(), ratio.key())
}

impl Parameters {
    /// The ratio `ratio` of this set: its HWA value over its EPS value (1 when the HWA inherits
    /// it).
    pub fn ratio(&self, ratio: Ratio) -> Result<f64> {
        let (hwa, eps) = (ratio.hwa(self.hwa()), ratio.eps(self.eps()));
        if hwa == eps {
            Ok(1.0)
        } else if eps == 0.0 {
            Err(Error::InvalidSetting {
                name: ratio_path(ratio, SystemKind::Hwa),
                value: crate::number_text(hwa),
                expected: format!(
                    "a value with a ratio to `{}` = 0 (none has)",
                    ratio_path(ratio, SystemKind::Eps)
                ),
            })
        } else {
            Ok(hwa / eps)
        }
    }

    /// Sets the HWA value of `ratio`'s parameter to `value` times the EPS value (marked
    /// overridden, as [`Parameters::update_hwa`] marks it).
    pub fn set_ratio(&mut self, ratio: Ratio, value: f64) -> Result<()> {
        let eps = ratio.eps(self.eps());
        self.update_hwa(|hwa| *ratio.hwa_mut(hwa) = value * eps)
    }
}

/// A factor of the study: a parameter ratio of Eq. 5.3, or a multiple of an EPS-side value that
/// is not a ratio (the reference amplitude T_max, the rack).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Factor {
    /// An HWA/EPS parameter ratio; its value is the ratio (1 = the paper's equal parameters).
    Ratio(Ratio),
    /// T_max, the EPS reference amplitude (`excitation.reference_amplitude`), as a multiple of
    /// its base value: the study's reading of Eq. 5.3's T_em'/T_em (see the module docs).
    ReferenceAmplitude,
    /// m_r, the EPS rack mass (`eps.rack.mass`), as a multiple of its base value.
    RackMass,
    /// k_r, the EPS rack stiffness (`eps.rack.stiffness`), as a multiple of its base value.
    RackStiffness,
    /// c_r, the EPS rack damping (`eps.rack.damping`), as a multiple of its base value.
    RackDamping,
}

impl Factor {
    /// Every factor: the nine ratios ([`Ratio::ALL`]), T_max, then the rack's mass, stiffness and
    /// damping.
    pub const ALL: [Factor; 13] = {
        let mut all = [Factor::ReferenceAmplitude; 13];
        let mut i = 0;
        while i < Ratio::ALL.len() {
            all[i] = Factor::Ratio(Ratio::ALL[i]);
            i += 1;
        }
        all[10] = Factor::RackMass;
        all[11] = Factor::RackStiffness;
        all[12] = Factor::RackDamping;
        all
    };

    /// The arguments of Eq. 5.3: the nine ratios and T_max (for T_em'/T_em), the first ten of
    /// [`Factor::ALL`]. The default set of factors of a study.
    pub const EQ_5_3: [Factor; 10] = {
        let mut eq = [Factor::ReferenceAmplitude; 10];
        let mut i = 0;
        while i < eq.len() {
            eq[i] = Factor::ALL[i];
            i += 1;
        }
        eq
    };

    /// The symbol: the parameter's (`J_em`, `T_max`, `m_r`, `k_r`, `c_r`). It names the factor's
    /// column in the study's CSV.
    pub const fn symbol(self) -> &'static str {
        match self {
            Factor::Ratio(r) => r.symbol(),
            Factor::ReferenceAmplitude => "T_max",
            Factor::RackMass => "m_r",
            Factor::RackStiffness => "k_r",
            Factor::RackDamping => "c_r",
        }
    }

    /// The snake_case name (`motor_inertia`, `reference_amplitude`, `rack_mass`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            Factor::Ratio(r) => r.name(),
            Factor::ReferenceAmplitude => "reference_amplitude",
            Factor::RackMass => "rack_mass",
            Factor::RackStiffness => "rack_stiffness",
            Factor::RackDamping => "rack_damping",
        }
    }

    /// What the factor's value is, e.g. `J_em'/J_em` or `T_max/T_max,base`.
    pub fn label(self) -> String {
        match self {
            Factor::Ratio(r) => format!("{0}'/{0}", r.symbol()),
            other => format!("{0}/{0},base", other.symbol()),
        }
    }

    /// The dotted TOML path of the parameter the factor sets: the HWA path of a ratio, the EPS
    /// or excitation path of the others (for the files and messages; [`Factor::apply`] sets the
    /// field).
    pub fn path(self) -> String {
        match self {
            Factor::Ratio(r) => ratio_path(r, SystemKind::Hwa),
            Factor::ReferenceAmplitude => "excitation.reference_amplitude".into(),
            Factor::RackMass => "eps.rack.mass".into(),
            Factor::RackStiffness => "eps.rack.stiffness".into(),
            Factor::RackDamping => "eps.rack.damping".into(),
        }
    }

    /// Whether the factor is one of the nine parameter ratios.
    pub const fn is_ratio(self) -> bool {
        matches!(self, Factor::Ratio(_))
    }

    /// The factor's value in `base`: a ratio's HWA/EPS value, 1 for the multiples.
    pub fn base_value(self, base: &Parameters) -> Result<f64> {
        match self {
            Factor::Ratio(r) => base.ratio(r),
            _ => Ok(1.0),
        }
    }

    /// Sets the factor to `value` in `params`, a copy of `base` that the factors not yet applied
    /// have left alone: a ratio sets the HWA value to `value` times the EPS value, a multiple sets
    /// its path to `value` times the base value. A value equal to the base value leaves `params`
    /// as it is (bit for bit the base set).
    pub fn apply(self, params: &mut Parameters, base: &Parameters, value: f64) -> Result<()> {
        if !(value.is_finite() && value > 0.0) {
            return Err(Error::InvalidSetting {
                name: self.symbol().into(),
                value: crate::number_text(value),
                expected: "a factor value > 0".into(),
            });
        }
        if value == self.base_value(base)? {
            return Ok(());
        }
        let (eps, excitation) = (*base.eps(), *base.excitation());
        match self {
            Factor::Ratio(r) => params.set_ratio(r, value),
            Factor::ReferenceAmplitude => {
                params.update_excitation(|x| x.reference_amplitude = value * excitation.reference_amplitude)
            }
            Factor::RackMass => params.update_eps(|e| e.rack.mass = value * eps.rack.mass),
            Factor::RackStiffness => params.update_eps(|e| e.rack.stiffness = value * eps.rack.stiffness),
            Factor::RackDamping => params.update_eps(|e| e.rack.damping = value * eps.rack.damping),
        }
    }

    /// Every name a factor is known by, for messages: `J_em (motor_inertia), ...`.
    pub fn known_names() -> String {
        Factor::ALL
            .iter()
            .map(|f| format!("{} ({})", f.symbol(), f.name()))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Parses a comma-separated list of factor names (each once).
    pub fn parse_list(text: &str) -> Result<Vec<Factor>> {
        let mut out: Vec<Factor> = Vec::new();
        for word in text.split(',').map(str::trim) {
            let factor: Factor = word.parse()?;
            if out.contains(&factor) {
                return Err(Error::InvalidSetting {
                    name: "factors".into(),
                    value: text.into(),
                    expected: format!("each factor once ({} is given twice)", factor.symbol()),
                });
            }
            out.push(factor);
        }
        Ok(out)
    }
}

impl fmt::Display for Factor {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

impl FromStr for Factor {
    type Err = Error;

    /// A factor by its symbol (`J_em`, `T_max`, also `T_em` for T_max, and `J_em'/J_em`), its
    /// snake_case name (`motor_inertia`) or its parameter path (`hwa.motor.inertia`); case and
    /// `-` for `_` do not matter.
    fn from_str(s: &str) -> Result<Self> {
        let norm = |x: &str| x.trim().to_ascii_lowercase().replace('-', "_");
        let word = norm(s);
        let found = Factor::ALL.into_iter().find(|f| {
            [f.symbol(), f.name(), f.path().as_str(), f.label().as_str()]
                .iter()
                .any(|n| norm(n) == word)
                || (*f == Factor::ReferenceAmplitude && word == "t_em")
        });
        found.ok_or_else(|| {
            let candidates: Vec<&str> = Factor::ALL.iter().flat_map(|f| [f.symbol(), f.name()]).collect();
            let hint = did_you_mean(s.trim(), candidates.iter().copied());
            Error::InvalidSetting {
                name: "factor".into(),
                value: format!("`{}`{hint}", s.trim()),
                expected: format!("one of {}", Factor::known_names()),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_factor_parses_from_its_symbol_name_and_path() {
        for f in Factor::ALL {
            for word in [
                f.symbol().to_string(),
                f.name().to_string(),
                f.path().to_string(),
                f.label(),
            ] {
                assert_eq!(word.parse::<Factor>().unwrap(), f, "{word}");
            }
            assert_eq!(f.symbol().to_uppercase().parse::<Factor>().unwrap(), f);
            Parameters::spec(&f.path()).unwrap();
        }
        assert_eq!("T_em".parse::<Factor>().unwrap(), Factor::ReferenceAmplitude);
        let symbols = |fs: &[Factor]| fs.iter().map(|f| f.symbol()).collect::<Vec<_>>().join(",");
        assert_eq!(
            symbols(&Factor::ALL),
            "J_em,J_wg,J_ww,J_sw,k_ms,k_tb,c_em,c_ms,c_sw,T_max,m_r,k_r,c_r"
        );
        assert_eq!(symbols(&Factor::EQ_5_3), symbols(&Factor::ALL[..10]));
        assert_eq!(
            "motor-inertia".parse::<Factor>().unwrap(),
            Factor::Ratio(Ratio::MotorInertia)
        );
        for (i, r) in Ratio::ALL.into_iter().enumerate() {
            // Each variant reads its own row of the core's table: the variant's name, in
            // snake_case, is the row's name (so the two orders cannot drift apart).
            assert_eq!(r as usize, i);
            let snake: String = format!("{r:?}")
                .chars()
                .enumerate()
                .flat_map(|(k, c)| {
                    let lower = c.to_ascii_lowercase();
                    if c.is_ascii_uppercase() && k > 0 {
                        vec!['_', lower]
                    } else {
                        vec![lower]
                    }
                })
                .collect();
            assert_eq!(r.name(), snake, "{r:?}");
            let spec = Parameters::spec(&ratio_path(r, SystemKind::Eps)).unwrap();
            assert_eq!(spec.symbol, r.symbol(), "the symbol is the schema's");
        }
    }

    #[test]
    fn each_ratio_reads_and_writes_the_field_its_path_names() {
        // Every ratio's HWA and EPS parameter set by path to its own value: the typed key reads
        // exactly that value back (so no two keys share a field, and none reads another's).
        let mut p = Parameters::embedded();
        for (i, r) in Ratio::ALL.into_iter().enumerate() {
            p.set(&ratio_path(r, SystemKind::Eps), 10.0 + i as f64).unwrap();
            p.set(&ratio_path(r, SystemKind::Hwa), 20.0 + i as f64).unwrap();
        }
        for (i, r) in Ratio::ALL.into_iter().enumerate() {
            assert_eq!(r.eps(p.eps()), 10.0 + i as f64, "{r:?}");
            assert_eq!(r.hwa(p.hwa()), 20.0 + i as f64, "{r:?}");
            let mut hwa = *p.hwa();
            *r.hwa_mut(&mut hwa) = 30.0;
            assert_eq!(r.hwa(&hwa), 30.0, "{r:?}");
        }
        // Set through the key, read through the path.
        let mut q = Parameters::embedded();
        q.set_ratio(Ratio::TorsionBarStiffness, 2.0).unwrap();
        assert_eq!(
            q.get("hwa.torsion_bar.stiffness").unwrap(),
            2.0 * q.get("eps.torsion_bar.stiffness").unwrap()
        );
        assert!(q.is_overridden("hwa.torsion_bar.stiffness"));
    }

    #[test]
    fn an_unknown_factor_lists_the_known_ones() {
        let e = "J_en".parse::<Factor>().unwrap_err().to_string();
        assert!(e.contains("J_en") && e.contains("did you mean `J_em`"), "{e}");
        assert!(
            e.contains("k_tb (torsion_bar_stiffness)") && e.contains("c_r (rack_damping)"),
            "{e}"
        );
        let e = Factor::parse_list("J_em,k_tb,J_em").unwrap_err().to_string();
        assert!(e.contains("twice"), "{e}");
        assert_eq!(
            Factor::parse_list("J_em, k_tb").unwrap(),
            vec![
                Factor::Ratio(Ratio::MotorInertia),
                Factor::Ratio(Ratio::TorsionBarStiffness)
            ]
        );
    }

    #[test]
    fn a_ratio_sets_the_hwa_value_from_the_eps_value_and_a_multiple_scales_the_base() {
        let base = Parameters::embedded();
        let mut p = base.clone();
        Factor::Ratio(Ratio::MotorInertia).apply(&mut p, &base, 2.0).unwrap();
        assert_eq!(
            p.get("hwa.motor.inertia").unwrap(),
            2.0 * base.get("eps.motor.inertia").unwrap()
        );
        assert_eq!(
            p.get("eps.motor.inertia").unwrap(),
            base.get("eps.motor.inertia").unwrap()
        );
        assert_eq!(p.ratio(Ratio::MotorInertia).unwrap(), 2.0);
        Factor::RackMass.apply(&mut p, &base, 0.5).unwrap();
        assert_eq!(
            p.get("eps.rack.mass").unwrap(),
            0.5 * base.get("eps.rack.mass").unwrap()
        );
        Factor::ReferenceAmplitude.apply(&mut p, &base, 2.0).unwrap();
        assert_eq!(
            p.excitation().reference_amplitude,
            2.0 * base.excitation().reference_amplitude
        );
        // At the base value nothing moves.
        let mut q = base.clone();
        for f in Factor::ALL {
            f.apply(&mut q, &base, f.base_value(&base).unwrap()).unwrap();
        }
        assert_eq!(q, base);
        assert!(Factor::RackMass.apply(&mut q, &base, 0.0).is_err());
    }
}
