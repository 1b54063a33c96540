//! The ECU form of the HWA torque matching (the transient phase, the paper's second open
//! problem): a sample-by-sample `step(T_em) -> T_em'` for an electronic control unit, in `f64`
//! and `f32`, without allocation.
//!
//! The strategy is *emulation* ([`Emulation`]): the EPS model runs on the ECU beside the HWA,
//! advanced one ECU period at a time under the reference motor torque held over that period, and
//! the HWA motor torque is the one that makes the HWA's steering wheel follow the emulated EPS's
//! (its dynamics inverted from the EPS's state, see [`emulation`]). The plain data it runs on is
//! [`EmulationData`]; the `steerfeel` crate writes it as TOML, JSON and a C header and runs the
//! same code in `f64` for its offline path (so the two agree bit for bit).
//!
//! The tracking strategy ([`Tracking`]) feeds the emulation's inverse forward and closes two
//! loops on what an HWA measures (its motor encoder, its steering wheel angle): see [`tracking`].
//!
//! The arithmetic is generic over [`Real`] (implemented for `f32` and `f64`), so one source gives
//! both precisions.

pub mod emulation;
mod real;
pub mod tracking;

pub use emulation::{Emulation, EmulationData, EpsConstants, EpsRates, HwaConstants, HwaTargets, MIN_RATE_HZ};
pub use real::Real;
pub use tracking::{HwaMeasured, Tracking, TrackingData, TrackingGains};
