//! The EPS FMU's shared library (modelIdentifier `steerfeel_eps`): the FMI 3.0 and FMI 2.0 C APIs
//! of steerfeel-fmu's EPS model, one library for both. Packed into `steerfeel_eps.fmu` (3.0) or an
//! FMI 2.0 FMU (`--fmi-version 2`) by the `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::EpsFmu);
steerfeel_fmu::export_fmi2!(steerfeel_fmu::EpsFmu);
