//! [`SystemKind`]: which of the three models, by name; the one home of `eps`/`hwa`/`rwa`.

use core::fmt;
use core::str::FromStr;

use crate::ports::{EpsPorts, HwaPorts, Port, PortValues, RwaPorts};
use crate::{Eps, Hwa, Rwa};

/// One of the three steering models.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SystemKind {
    /// The column EPS, 5 DOF (Eqs. 3.1-3.5).
    Eps,
    /// The SBW hand wheel actuator, 4 DOF (Eqs. 3.6-3.9).
    Hwa,
    /// The SBW road wheel actuator, 4 DOF (Eqs. 3.10-3.13).
    Rwa,
}

impl SystemKind {
    /// Every kind, in the order EPS, HWA, RWA.
    pub const ALL: [SystemKind; 3] = [SystemKind::Eps, SystemKind::Hwa, SystemKind::Rwa];

    /// The name as files and the command line write it: `eps`, `hwa`, `rwa`.
    pub const fn name(self) -> &'static str {
        match self {
            SystemKind::Eps => "eps",
            SystemKind::Hwa => "hwa",
            SystemKind::Rwa => "rwa",
        }
    }

    /// A title for figures and reports, e.g. `SBW hand wheel actuator (HWA)`.
    pub const fn title(self) -> &'static str {
        match self {
            SystemKind::Eps => "Column EPS",
            SystemKind::Hwa => "SBW hand wheel actuator (HWA)",
            SystemKind::Rwa => "SBW road wheel actuator (RWA)",
        }
    }

    /// The names of the model's state variables.
    pub const fn state_names(self) -> &'static [&'static str] {
        match self {
            SystemKind::Eps => &Eps::STATE_NAMES,
            SystemKind::Hwa => &Hwa::STATE_NAMES,
            SystemKind::Rwa => &Rwa::STATE_NAMES,
        }
    }

    /// The model's input ports.
    pub const fn ports(self) -> &'static [Port] {
        match self {
            SystemKind::Eps => EpsPorts::PORTS,
            SystemKind::Hwa => HwaPorts::PORTS,
            SystemKind::Rwa => RwaPorts::PORTS,
        }
    }
}

impl fmt::Display for SystemKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The error of parsing a [`SystemKind`]: the name was not `eps`, `hwa` or `rwa`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("expected one of eps, hwa, rwa")]
pub struct UnknownSystem;

impl FromStr for SystemKind {
    type Err = UnknownSystem;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SystemKind::ALL.into_iter().find(|k| k.name() == s).ok_or(UnknownSystem)
    }
}
