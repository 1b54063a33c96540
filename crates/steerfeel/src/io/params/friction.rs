//! The worm contacts' friction law in a parameter file: the string key `friction_law` of
//! `[*.worm_drive]` (`"tanh"`, the default, or `"lugre"`), inherited from eps by hwa/rwa like
//! every other key, and the check of the front ends that run the tanh models only.

use steerfeel_core::{ContactFriction, FrictionLaw, SystemKind};

use super::Parameters;
use crate::error::{Error, Result};

/// The key of the friction law within `[*.worm_drive]`.
pub(crate) const FRICTION_LAW_KEY: &str = "friction_law";

/// What `friction_law` admits, in messages.
const EXPECTED: &str = "\"tanh\" (Eq. 3.26) or \"lugre\" (LuGre, [*.lugre])";

/// The dotted path of `kind`'s friction law, e.g. `hwa.worm_drive.friction_law`.
pub(crate) fn law_path(kind: SystemKind) -> String {
    format!("{}.worm_drive.{FRICTION_LAW_KEY}", kind.name())
}

/// Splits `friction_law` off a `[*.worm_drive]` table: the law, if given, and the table's
/// numeric keys (for the usual section reader). `prefix` is e.g. `eps.worm_drive`.
pub(crate) fn split_law(file: &str, prefix: &str, table: &toml::Table) -> Result<(Option<FrictionLaw>, toml::Table)> {
    let mut rest = table.clone();
    let Some(value) = rest.remove(FRICTION_LAW_KEY) else {
        return Ok((None, rest));
    };
    let invalid = || Error::InvalidValue {
        file: file.into(),
        key: format!("{prefix}.{FRICTION_LAW_KEY}"),
        value: value.to_string(),
        expected: EXPECTED.into(),
    };
    let law = value.as_str().ok_or_else(invalid)?.parse().map_err(|_| invalid())?;
    Ok((Some(law), rest))
}

/// The index of `kind` in [`Parameters`]'s friction array.
fn index(kind: SystemKind) -> usize {
    match kind {
        SystemKind::Eps => 0,
        SystemKind::Hwa => 1,
        SystemKind::Rwa => 2,
    }
}

impl Parameters {
    /// The friction of `kind`'s worm contact: its law (`friction_law` of `[*.worm_drive]`) and
    /// its LuGre parameters (`[*.lugre]`).
    pub fn friction(&self, kind: SystemKind) -> &ContactFriction {
        &self.friction[index(kind)]
    }

    pub(crate) fn friction_mut(&mut self, kind: SystemKind) -> &mut ContactFriction {
        &mut self.friction[index(kind)]
    }

    /// The friction law of `kind`'s worm contact.
    pub fn friction_law(&self, kind: SystemKind) -> FrictionLaw {
        self.friction(kind).law
    }

    /// Sets the friction law of `kind`'s worm contact. As with [`Parameters::set`], the eps law
    /// also sets the hwa/rwa laws that inherit it, and an hwa/rwa law is marked overridden.
    pub fn set_friction_law(&mut self, kind: SystemKind, law: FrictionLaw) {
        self.friction_mut(kind).law = law;
        match kind {
            SystemKind::Eps => {
                for other in [SystemKind::Hwa, SystemKind::Rwa] {
                    if !self.overrides.contains(&law_path(other)) {
                        self.friction_mut(other).law = law;
                    }
                }
            }
            SystemKind::Hwa | SystemKind::Rwa => {
                self.overrides.insert(law_path(kind));
            }
        }
    }

    /// Refuses a set in which one of `kinds` selects a friction law other than tanh, for a
    /// front end (named `front_end`, e.g. `the matching study`) that has the tanh models only:
    /// an error naming the key, rather than a run that silently ignores the law.
    pub fn require_tanh(&self, front_end: &str, kinds: &[SystemKind]) -> Result<()> {
        for &kind in kinds {
            let law = self.friction_law(kind);
            if law != FrictionLaw::Tanh {
                return Err(Error::InvalidSetting {
                    name: law_path(kind),
                    value: format!("\"{law}\""),
                    expected: format!(
                        "\"tanh\": {front_end} has the tanh friction law (Eq. 3.26) only \
                         (the LuGre models run in simulate (with end stops too), paper, calibrate, feel, identify, \
                         the scaling study and Python's Simulator)"
                    ),
                });
            }
        }
        Ok(())
    }
}
