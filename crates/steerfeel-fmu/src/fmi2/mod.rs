//! The FMI 2.0 FMUs (model exchange and co-simulation in one FMU) of the EPS, HWA and RWA: the
//! same variable table ([`Layout`](crate::Layout)) and the same model ([`SteeringFmu`](crate::SteeringFmu):
//! its get/set checks, `do_step` and derivatives) as the FMI 3.0 FMUs, behind the C API of
//! `fmi2Functions.h`.
//!
//! fmi-export 0.3.0 exports FMI 3.0 only (it has no FMI 2.0 counterpart of its `ModelInstance`
//! or `export_fmu!`), so this module is the FMI 2.0 layer: the C types and the function types
//! the exported symbols are checked against come from the `fmi` crate's FMI 2.0 bindings
//! (`fmi::fmi2::binding`, fmi-sys's bindgen of the standard's headers), and fmi-export's
//! `Context` trait is implemented by this module's own context so that the model code runs as
//! it is.
//!
//! * [`instance`] — the instance: the model, the FMI 2.0 mode state machine, the importer's
//!   logger with its `componentEnvironment`, the time;
//! * [`api`] — the functions' bodies: `catch_unwind`, pointer checks, statuses; the FMU states
//!   (the model's [`SavedState`](crate::snapshot::SavedState), recorded as FMI 2.0) and the
//!   directional derivatives (the model's analytic Jacobian);
//! * [`export_fmi2!`](crate::export_fmi2) — the `fmi2*` symbols, exported beside the `fmi3*`
//!   ones from the same shared library of each `fmus/` crate;
//! * [`description`] — modelDescription.xml for FMI 2.0, from the layout.
//!
//! Value references are the FMI 3.0 FMU's: 0 is `time`, the layout's variable `i` is `i + 1`.
//! The solver method is an fmi2Integer (`solver.method`), the other variables fmi2Real.

pub mod api;
pub mod description;
pub mod instance;
mod macros;

/// Whether the FMI 2.0 FMUs can get, set and serialize their state (canGetAndSetFMUstate,
/// canSerializeFMUstate): yes, the model's [`SavedState`](crate::snapshot::SavedState), recorded
/// as an FMI 2.0 state (the FMI 3.0 FMU refuses its bytes, and this one the 3.0 FMU's).
pub const FMU_STATE: bool = true;

/// Whether the FMI 2.0 FMUs provide directional derivatives (providesDirectionalDerivative): yes,
/// from the model's analytic Jacobian (`FmuModel::directional_derivative` of `SteeringFmu`).
pub const DIRECTIONAL_DERIVATIVES: bool = true;
