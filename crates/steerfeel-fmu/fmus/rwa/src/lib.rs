//! The RWA FMU's shared library (modelIdentifier `steerfeel_rwa`): the FMI 3.0 and FMI 2.0 C APIs
//! of steerfeel-fmu's RWA model, one library for both. Packed into `steerfeel_rwa.fmu` (3.0) or an
//! FMI 2.0 FMU (`--fmi-version 2`) by the `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::RwaFmu);
steerfeel_fmu::export_fmi2!(steerfeel_fmu::RwaFmu);
