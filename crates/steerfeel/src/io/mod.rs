//! Files in and out: parameter TOML ([`Parameters`]) and CSV tables.

pub(crate) mod csv;
mod number;
mod params;

pub use number::{number_text, NumberText};
pub use params::{Parameters, EMBEDDED_NAME, EMBEDDED_TOML, SYSTEMS};
