//! Files in and out: parameter TOML ([`Parameters`]) and CSV tables.

pub(crate) mod csv;
mod params;

pub use params::{Parameters, EMBEDDED_NAME, EMBEDDED_TOML, SYSTEMS};
