//! Files in and out: parameter TOML ([`Parameters`]) and CSV tables.

mod car;
pub(crate) mod csv;
mod number;
mod params;

pub use car::{
    car_params_from_toml_str, car_params_toml, embedded_car_params, read_car_params, EMBEDDED_CAR_NAME,
    EMBEDDED_CAR_TOML,
};
pub use number::{number_text, NumberText};
pub(crate) use params::friction::law_path;
pub use params::{Parameters, EMBEDDED_NAME, EMBEDDED_TOML, SYSTEMS};
