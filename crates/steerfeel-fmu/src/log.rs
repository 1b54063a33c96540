//! The FMU's log categories (modelDescription.xml `LogCategories`): their own module, so that the
//! model, which logs, and the description, which lists them, both use it and neither the other.

use fmi_export::fmi3::ModelLoggingCategory;

/// The log categories (modelDescription.xml `LogCategories`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
pub enum LogCategory {
    /// `logStatusError`: every call that returns a status other than OK says why. On from
    /// instantiation, whatever `loggingOn` says (like the Reference FMUs' errors).
    #[default]
    StatusError,
    /// `logCalls`: a trace of the FMI calls (debug logging).
    Calls,
}

impl LogCategory {
    /// The category's name in modelDescription.xml.
    pub const fn name(self) -> &'static str {
        match self {
            Self::StatusError => "logStatusError",
            Self::Calls => "logCalls",
        }
    }

    /// What the category logs.
    pub const fn description(self) -> &'static str {
        match self {
            Self::StatusError => "Why a call did not return fmi3OK (always on from instantiation)",
            Self::Calls => "A trace of the FMI calls",
        }
    }
}

impl core::fmt::Display for LogCategory {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for LogCategory {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::all_categories()
            .find(|c| c.name() == s)
            .ok_or_else(|| format!("unknown log category `{s}`: expected logStatusError or logCalls"))
    }
}

impl ModelLoggingCategory for LogCategory {
    fn all_categories() -> impl Iterator<Item = Self> {
        [Self::StatusError, Self::Calls].into_iter()
    }
    fn trace_category() -> Self {
        Self::Calls
    }
    fn error_category() -> Self {
        Self::StatusError
    }
}
