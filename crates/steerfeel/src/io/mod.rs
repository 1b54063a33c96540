//! Files in and out: parameter TOML ([`Parameters`]) and CSV tables.

mod params;

pub use params::{Parameters, EMBEDDED_NAME, EMBEDDED_TOML, SYSTEMS};
