//! The SBW car FMU's shared library (modelIdentifier `steerfeel_sbw_car`): the FMI 3.0 and FMI 2.0
//! C APIs of steerfeel-fmu's SBW car (co-simulation), one library for both. Packed into
//! `sbw_car.fmu` (3.0) or an FMI 2.0 FMU (`--fmi-version 2`) by the `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::SbwCarFmu);
steerfeel_fmu::export_fmi2!(steerfeel_fmu::SbwCarFmu);
