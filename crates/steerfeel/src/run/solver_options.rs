//! Building a [`SolverConfig`] from names and optional settings, by the one rule the command line
//! and the fit specs share.

use steerfeel_core::{Dopri5, Rk4, Rodas4, SolverConfig, SOLVER_NAMES};

use crate::error::{Error, Result};

/// Builds a solver by name (`rk4`, `dopri5`, `rodas4`): `dt` is used by RK4 only, the
/// tolerances by the adaptive solvers only.
pub fn solver_from_name(name: &str, dt: f64, rtol: f64, atol: f64) -> Result<SolverConfig> {
    Ok(match name {
        "rk4" => SolverConfig::Rk4(Rk4::new(dt)?),
        "dopri5" => SolverConfig::Dopri5(Dopri5::new(rtol, atol)?),
        "rodas4" => SolverConfig::Rodas4(Rodas4::new(rtol, atol)?),
        other => {
            return Err(Error::InvalidSetting {
                name: "solver".into(),
                value: other.into(),
                expected: format!("one of {}", SOLVER_NAMES.join(", ")),
            })
        }
    })
}

/// Builds a solver from optional settings, by the rule of the command line and of fit specs:
/// a `name` selects the solver; without one, `dt` alone selects RK4 and nothing selects
/// [`SolverConfig::DEFAULT`]; unset values take their defaults ([`SolverConfig::DEFAULT_DT`],
/// [`SolverConfig::DEFAULT_RTOL`], [`SolverConfig::DEFAULT_ATOL`]). A step given to an adaptive
/// solver, or tolerances to RK4, are [`Error::InvalidSetting`]s named `{key_prefix}dt`,
/// `{key_prefix}rtol` or `{key_prefix}atol` (`--` on the command line, `settings.` in a spec).
pub fn solver_from_options(
    name: Option<&str>,
    dt: Option<f64>,
    rtol: Option<f64>,
    atol: Option<f64>,
    key_prefix: &str,
) -> Result<SolverConfig> {
    let name = match (name, dt) {
        (Some(name), _) => name,
        (None, Some(_)) => "rk4",
        (None, None) => SolverConfig::DEFAULT.name(),
    };
    let mismatch = |key: &str, value: f64, expected: String| {
        Err(Error::InvalidSetting {
            name: format!("{key_prefix}{key}"),
            value: crate::number_text(value),
            expected,
        })
    };
    if name == "rk4" {
        if let Some((key, value)) = rtol.map(|r| ("rtol", r)).or(atol.map(|a| ("atol", a))) {
            return mismatch(key, value, "no rtol/atol with the rk4 solver (it takes dt)".into());
        }
    } else if let Some(dt) = dt {
        return mismatch(
            "dt",
            dt,
            format!("no dt with the {name} solver (it takes rtol/atol; dt is rk4's step)"),
        );
    }
    solver_from_name(
        name,
        dt.unwrap_or(SolverConfig::DEFAULT_DT),
        rtol.unwrap_or(SolverConfig::DEFAULT_RTOL),
        atol.unwrap_or(SolverConfig::DEFAULT_ATOL),
    )
    .map_err(|e| match e {
        // A value out of range is named as the caller knows it (`--dt`, `settings.dt`).
        Error::InvalidSetting { name, value, expected } => Error::InvalidSetting {
            name: format!("{key_prefix}{name}"),
            value,
            expected,
        },
        other => other,
    })
}
