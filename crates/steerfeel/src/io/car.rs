//! The closed-loop cars' parameter file (`params/car.toml`, [`CarParams`]): the EPS's assist,
//! the road, the SBW's ratio, bus and controllers, the rack-force baseline and the driver. Every
//! key is required and checked against the schema as the steering systems' are (unknown keys
//! with a suggestion, missing keys, values outside their constraint), then the checks that join
//! keys.

use std::fmt::Write as _;
use std::path::Path;

use steerfeel_core::CarParams;

use crate::error::{Error, Result};
use crate::io::params::read::{read_section, unknown};
use crate::io::params::write::write_key;

/// The name used in messages for the embedded car file.
pub const EMBEDDED_CAR_NAME: &str = "<embedded params/car.toml>";

/// The embedded car file, as shipped in `params/car.toml`.
pub const EMBEDDED_CAR_TOML: &str = include_str!("../../../../params/car.toml");

/// The embedded car parameters (`params/car.toml`), parsed and validated.
pub fn embedded_car_params() -> CarParams {
    // The embedded file is checked by a test; failure here is a build defect.
    car_params_from_toml_str(EMBEDDED_CAR_TOML, EMBEDDED_CAR_NAME).expect("embedded params/car.toml is valid")
}

/// Reads and validates a car parameter file.
pub fn read_car_params(path: &Path) -> Result<CarParams> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    car_params_from_toml_str(&text, &path.display().to_string())
}

/// The top-level tables of a car file and the tables nested in them.
fn groups() -> Vec<(&'static str, Vec<&'static str>)> {
    let mut out: Vec<(&'static str, Vec<&'static str>)> = Vec::new();
    for table in CarParams::TABLES {
        let (group, sub) = table.split_once('.').unwrap_or((table, ""));
        match out.iter_mut().find(|(g, _)| *g == group) {
            Some((_, subs)) => subs.push(sub),
            None => out.push((group, vec![sub])),
        }
    }
    out
}

/// Parses and validates car parameter TOML; `file` names the source in messages.
pub fn car_params_from_toml_str(text: &str, file: &str) -> Result<CarParams> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::ParamsSyntax {
        file: file.to_string(),
        message: e.to_string().trim_end().to_string(),
    })?;
    let groups = groups();
    let not_a_table = |key: &str, v: &toml::Value| Error::InvalidValue {
        file: file.into(),
        key: key.into(),
        value: v.to_string(),
        expected: "a table".into(),
    };
    for (name, value) in &table {
        let Some((_, subs)) = groups.iter().find(|(g, _)| g == name) else {
            return Err(unknown(file, name, groups.iter().map(|(g, _)| *g)));
        };
        let inner = value.as_table().ok_or_else(|| not_a_table(name, value))?;
        if subs != &[""] {
            for (sub, v) in inner {
                if !subs.contains(&sub.as_str()) {
                    return Err(unknown(file, &format!("{name}.{sub}"), subs.iter().copied()));
                }
                if v.as_table().is_none() {
                    return Err(not_a_table(&format!("{name}.{sub}"), v));
                }
            }
        }
    }
    let mut params = CarParams::default();
    for name in CarParams::TABLES {
        let (group, sub) = name.split_once('.').unwrap_or((name, ""));
        let t = table.get(group).and_then(|v| v.as_table());
        let t = if sub.is_empty() {
            t
        } else {
            t.and_then(|t| t.get(sub)).and_then(|v| v.as_table())
        };
        let target = params.section_mut(name).expect("own table");
        read_section(file, name, t, target, true)?;
    }
    params.check().map_err(|e| Error::InvalidValue {
        file: file.into(),
        key: e.key.into(),
        value: steerfeel_core::Num(e.value).to_string(),
        expected: e.expected.into(),
    })?;
    Ok(params)
}

/// The car parameters as a documented TOML file: every key with its meaning, unit and symbol.
/// Parsing it gives back equal parameters.
pub fn car_params_toml(params: &CarParams) -> String {
    let mut s = String::from(
        "# steerfeel car file: what the closed-loop cars of `steerfeel feel` have beside the\n\
         # steering systems of the parameter file. SI units. Every key is required.\n\
         # Each key: value, then its meaning, [unit] and (symbol).\n",
    );
    for name in CarParams::TABLES {
        let sec = params.section(name).expect("own table");
        let _ = writeln!(s, "\n[{name}]");
        for f in sec.fields() {
            write_key(&mut s, f, sec.get(f.key).expect("key"));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_car_file_is_the_documented_default() {
        assert_eq!(embedded_car_params(), CarParams::default());
        assert_eq!(EMBEDDED_CAR_TOML, car_params_toml(&CarParams::default()));
    }

    #[test]
    fn bad_car_files_name_the_key_and_what_was_expected() {
        let good = car_params_toml(&CarParams::default());
        let cases = [
            (
                good.replace("dead_band ", "dead_bnd "),
                "unknown key `eps.assist.dead_bnd`",
            ),
            (good.replace("[sbw.bus]", "[sbw.buss]"), "unknown key `sbw.buss`"),
            (good.replace("[vehicle]", "[vehicles]"), "unknown key `vehicles`"),
            (
                good.replace("mass                 = 1500.0", "mass = -1.0"),
                "key `vehicle.mass` = -1: expected a finite number > 0",
            ),
            (
                good.replace("latency              = 0.0", "latency = 2.5"),
                "expected a whole number >= 0",
            ),
            (
                good.replace("frame_loss           = 0.0", "frame_loss = 1.0"),
                "expected a number >= 0 and < 1",
            ),
            (
                good.replace("latency              = 0.0", "latency = 5000"),
                "at most 1000 periods",
            ),
            (
                good.replace("high_speed           = 30.0", "high_speed = 2.0"),
                "greater than sbw.ratio.low_speed",
            ),
            (
                good.replace("lag                  = 0.0", "lag = nan"),
                "key `eps.assist.lag` = NaN",
            ),
        ];
        for (text, want) in cases {
            assert_ne!(text, good, "the case must change the file ({want})");
            let e = car_params_from_toml_str(&text, "car.toml").unwrap_err().to_string();
            assert!(e.contains(want), "{e} (wanted {want})");
        }
        let missing: String = good
            .lines()
            .filter(|l| !l.starts_with("stiffness            = 10000000.0"))
            .collect::<Vec<_>>()
            .join("\n");
        let e = car_params_from_toml_str(&missing, "car.toml").unwrap_err().to_string();
        assert!(e.contains("missing key `end_stop.stiffness`"), "{e}");
    }
}
