//! The RWA FMU through its C API: co-simulation equals steerfeel-core's stepping bit for bit,
//! model exchange gives the model's right-hand side (one test binary per FMU: each exports the
//! fmi3* symbols of one model).

mod common;

use steerfeel_fmu::RwaKind;

steerfeel_fmu::export_fmi3!(steerfeel_fmu::RwaFmu);

#[test]
fn co_simulation_matches_any_simulator_bit_for_bit() {
    common::co_simulation_matches_any_simulator::<RwaKind>(api!(), 300);
}

#[test]
fn a_saved_state_replays_bit_for_bit() {
    common::a_saved_state_replays_bit_for_bit::<RwaKind>(|| api!());
}

#[test]
fn directional_derivatives_match_differences_of_the_derivatives() {
    common::directional_derivatives_match_differences::<RwaKind>(api!());
}

#[test]
fn model_exchange_derivatives_are_the_models_rhs() {
    common::derivatives_are_the_models_rhs::<RwaKind>(api!());
}

#[test]
fn the_rwa_has_no_driver_torque_and_no_torsion_bar() {
    let layout = steerfeel_fmu::Layout::of(steerfeel_fmu::Subject::Model(steerfeel_core::SystemKind::Rwa));
    assert!(layout.index_of("T_dr").is_none());
    assert!(layout.index_of("torsion_bar_torque").is_none());
    assert!(layout.index_of("F_r").is_some());
}
