//! The HWA FMU through its FMI 2.0 C API: co-simulation equals steerfeel-core's stepping bit for
//! bit, model exchange gives the model's right-hand side (one test binary per FMU: each exports
//! the fmi2* symbols of one model).

#![cfg(all(target_os = "linux", any(target_arch = "x86_64", target_arch = "aarch64")))]

mod fmi2_common;

use steerfeel_fmu::HwaKind;

steerfeel_fmu::export_fmi2!(steerfeel_fmu::HwaFmu);

#[test]
fn co_simulation_matches_any_simulator_bit_for_bit() {
    fmi2_common::co_simulation_matches_any_simulator::<HwaKind>(api2!(), 300);
}

#[test]
fn model_exchange_derivatives_are_the_models_rhs() {
    fmi2_common::derivatives_are_the_models_rhs::<HwaKind>(api2!());
}

#[test]
fn a_saved_state_replays_bit_for_bit() {
    fmi2_common::saved_states_replay_bit_for_bit::<HwaKind>(|| api2!());
}
