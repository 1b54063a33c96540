//! The HWA FMU's shared library (modelIdentifier `steerfeel_hwa`): the FMI 3.0 C API of
//! steerfeel-fmu's HWA model. Packed into `steerfeel_hwa.fmu` by the `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::HwaKind);
