//! The RWA FMU's shared library (modelIdentifier `steerfeel_rwa`): the FMI 3.0 C API of
//! steerfeel-fmu's RWA model. Packed into `steerfeel_rwa.fmu` by the `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::RwaKind);
