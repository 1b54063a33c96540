//! The HWA FMU through its C API: co-simulation equals steerfeel-core's stepping bit for bit,
//! model exchange gives the model's right-hand side (one test binary per FMU: each exports the
//! fmi3* symbols of one model).

mod common;

use steerfeel_fmu::HwaKind;

steerfeel_fmu::export_fmi3!(steerfeel_fmu::HwaFmu);

#[test]
fn co_simulation_matches_any_simulator_bit_for_bit() {
    common::co_simulation_matches_any_simulator::<HwaKind>(api!(), 300);
}

#[test]
fn a_saved_state_replays_bit_for_bit() {
    common::a_saved_state_replays_bit_for_bit::<HwaKind>(|| api!());
}

#[test]
fn directional_derivatives_match_differences_of_the_derivatives() {
    common::directional_derivatives_match_differences::<HwaKind>(api!());
}

#[test]
fn model_exchange_derivatives_are_the_models_rhs() {
    common::derivatives_are_the_models_rhs::<HwaKind>(api!());
}

#[test]
fn the_hwa_has_no_rack_force() {
    let layout = steerfeel_fmu::Layout::of(steerfeel_fmu::Subject::Model(steerfeel_core::SystemKind::Hwa));
    assert!(layout.index_of("F_r").is_none());
    assert!(layout.index_of("rack.mass").is_none());
    assert!(layout.index_of("T_dr").is_some());
}
