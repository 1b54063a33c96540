//! [`Real`], the number type of the ECU form, is the crate's (`crate::real`): re-exported here,
//! where it has always been reached (`steerfeel_core::ecu::Real`).

pub use crate::real::Real;
