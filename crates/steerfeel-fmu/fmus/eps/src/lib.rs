//! The EPS FMU's shared library (modelIdentifier `steerfeel_eps`): the FMI 3.0 C API of
//! steerfeel-fmu's EPS model. Packed into `steerfeel_eps.fmu` by the `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::EpsKind);
