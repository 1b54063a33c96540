//! The HWA controller FMU's shared library (modelIdentifier `steerfeel_hwa_controller`): the FMI
//! 3.0 and FMI 2.0 C APIs of steerfeel-fmu's SBW HWA controller (co-simulation), one library for
//! both. Packed into `hwa_controller.fmu` (3.0) or an FMI 2.0 FMU (`--fmi-version 2`) by the
//! `steerfeel-fmu` command.

steerfeel_fmu::export_fmi3!(steerfeel_fmu::HwaControllerFmu);
steerfeel_fmu::export_fmi2!(steerfeel_fmu::HwaControllerFmu);
