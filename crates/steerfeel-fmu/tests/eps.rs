//! The EPS FMU through its C API, as an importer calls it: co-simulation equals steerfeel-core's
//! stepping bit for bit, model exchange gives the model's right-hand side, and every bad call
//! (an invalid parameter, a NaN input, a step backwards, a function the FMU does not have, a
//! wrong token) returns an error status with a logged reason and leaves the process running.

mod common;

use common::{Fmu, ERROR, OK};
use steerfeel_core::{DynSimulator, EpsParams, Port, Rodas4, SolverConfig, Tolerances};
use steerfeel_fmu::params::SystemParams;
use steerfeel_fmu::EpsKind;

steerfeel_fmu::export_fmi3!(steerfeel_fmu::EpsFmu);

type Eps = Fmu<steerfeel_fmu::EpsFmu>;

#[test]
fn co_simulation_matches_any_simulator_bit_for_bit() {
    common::co_simulation_matches_any_simulator::<EpsKind>(api!(), 300);
}

#[test]
fn a_saved_state_replays_bit_for_bit() {
    common::a_saved_state_replays_bit_for_bit::<EpsKind>(|| api!());
}

#[test]
fn directional_derivatives_match_differences_of_the_derivatives() {
    common::directional_derivatives_match_differences::<EpsKind>(api!());
}

#[test]
fn model_exchange_derivatives_are_the_models_rhs() {
    common::derivatives_are_the_models_rhs::<EpsKind>(api!());
}

#[test]
fn an_invalid_parameter_is_refused_with_a_logged_reason_and_the_value_kept() {
    let mut fmu = Eps::co_simulation(api!());
    for (name, bad) in [
        ("steering_wheel.inertia", -0.04),
        ("rack.mass", 0.0),
        ("worm_drive.lead_angle_deg", 95.0),
        ("motor.damping", f64::NAN),
    ] {
        let before = fmu.get(name);
        assert_eq!(fmu.set(name, bad), ERROR, "{name} = {bad} was accepted");
        let errors = fmu.take_errors();
        assert!(
            errors.iter().any(|m| m.contains(name) && m.contains("expected")),
            "{name}: {errors:?}"
        );
        assert_eq!(fmu.get(name), before, "{name} changed");
    }
    // A valid one is taken.
    assert_eq!(fmu.set("rack.mass", 150.0), OK);
    assert_eq!(fmu.get("rack.mass"), 150.0);
}

#[test]
fn a_parameter_set_by_the_importer_is_the_one_simulated() {
    // rack.mass 150 kg and Rodas4 at rtol 1e-7: the FMU's doStep equals AnySimulator built
    // with the same parameters and solver, bit for bit, and differs from the default run.
    let mut fmu = Eps::co_simulation(api!());
    assert_eq!(fmu.set("rack.mass", 150.0), OK);
    assert_eq!(fmu.set_int("solver.method", 2), OK, "{:?}", fmu.messages());
    assert_eq!(fmu.set("solver.rtol", 1e-7), OK);
    fmu.initialize(0.0);
    let mut params = EpsParams::default();
    params.rack.mass = 150.0;
    let solver = SolverConfig::Rodas4(Rodas4 {
        tol: Tolerances {
            rtol: 1e-7,
            atol: SolverConfig::DEFAULT_ATOL,
        },
    });
    let mut sim = SystemParams::Eps(params).simulator(solver);
    let mut default = SystemParams::Eps(EpsParams::default()).simulator(SolverConfig::DEFAULT);
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let u = common::pulse(t);
        fmu.set("T_em", u);
        sim.set_input(Port::MotorTorque, u).unwrap();
        default.set_input(Port::MotorTorque, u).unwrap();
        assert_eq!(fmu.do_step(t, 1e-3), OK, "{:?}", fmu.messages());
        sim.advance(t + 1e-3).unwrap();
        default.advance(t + 1e-3).unwrap();
    }
    assert_eq!(fmu.get("x_r").to_bits(), sim.state()[4].to_bits());
    // A lighter rack moves further, so this is not the default run: the rack is a small part of
    // the inertia the motor drives (the motor's, reflected through the worm, dominates), so a
    // quarter less rack mass gives 0.6 % more travel at 0.2 s, far above the solvers' 1e-6.
    assert!(
        fmu.get("x_r") > default.state()[4] * 1.001,
        "{} vs {}",
        fmu.get("x_r"),
        default.state()[4]
    );
}

#[test]
fn a_bad_solver_setting_is_refused() {
    let mut fmu = Eps::co_simulation(api!());
    assert_eq!(fmu.set_int("solver.method", 9), ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("solver.method = 9")));
    assert_eq!(fmu.set("solver.rtol", 0.0), ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("rtol")));
    assert_eq!(fmu.set("solver.rk4_step", -1e-5), ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("dt")));
    // The Int32 is not a Float64.
    assert_eq!(fmu.set("solver.method", 1.0), ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("Int32")));
}

#[test]
fn a_nan_input_is_refused_and_the_last_value_kept() {
    let mut fmu = Eps::co_simulation(api!());
    fmu.initialize(0.0);
    assert_eq!(fmu.set("T_em", 2.0), OK);
    assert_eq!(fmu.set("T_em", f64::NAN), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("T_em") && m.contains("finite")));
    assert_eq!(fmu.get("T_em"), 2.0);
    assert_eq!(fmu.set("F_r", f64::INFINITY), ERROR);
}

#[test]
fn a_step_that_does_not_start_where_the_last_ended_is_an_error_and_the_fmu_goes_on() {
    let mut fmu = Eps::co_simulation(api!());
    fmu.initialize(0.0);
    fmu.set("T_em", 4.5);
    assert_eq!(fmu.do_step(0.0, 0.01), OK);
    let angle = fmu.get("theta_sw");
    // Backwards, forwards past a gap, a zero and a NaN step.
    for (t, h) in [(0.0, 0.01), (0.005, 0.01), (0.02, 0.01), (0.01, 0.0), (0.01, f64::NAN)] {
        assert_eq!(fmu.do_step(t, h), ERROR, "doStep({t}, {h}) was accepted");
        let errors = fmu.take_errors();
        assert!(errors.iter().any(|m| m.contains("fmi3DoStep")), "{errors:?}");
        assert_eq!(fmu.get("theta_sw"), angle, "a refused step moved the state");
    }
    // Rounding of the importer's time (k h against a sum of steps) is not a gap.
    assert_eq!(fmu.do_step(0.01 + 1e-15, 0.01), OK, "{:?}", fmu.messages());
}

/// A communication step that would take more RK4 steps than the command line's default limit
/// (1e9: minutes of work) is refused before it starts, with the figure; the FMU goes on.
#[test]
fn a_step_of_too_many_rk4_steps_is_refused_before_it_runs() {
    let mut fmu = Eps::co_simulation(api!());
    assert_eq!(fmu.set_int("solver.method", 0), OK, "{:?}", fmu.messages());
    assert_eq!(fmu.set("solver.rk4_step", 1e-9), OK);
    fmu.initialize(0.0);
    assert_eq!(fmu.do_step(0.0, 10.0), ERROR);
    let errors = fmu.take_errors();
    assert!(
        errors
            .iter()
            .any(|m| m.contains("1.000e10 RK4 steps") && m.contains("solver.rk4_step")),
        "{errors:?}"
    );
    assert_eq!(fmu.get("theta_sw"), 0.0, "the refused step moved the state");
    assert_eq!(fmu.do_step(0.0, 1e-6), OK, "{:?}", fmu.messages());
}

#[test]
fn fixed_parameters_cannot_change_after_initialization() {
    let mut fmu = Eps::co_simulation(api!());
    fmu.initialize(0.0);
    assert_eq!(fmu.set("rack.mass", 150.0), ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("fixed parameter")));
    assert_eq!(fmu.set("der(theta_sw)", 1.0), ERROR);
    assert_eq!(fmu.set("motor_shaft_torque", 1.0), ERROR);
}

#[test]
fn the_functions_the_fmu_does_not_have_return_an_error_not_an_abort() {
    let fmu = Eps::co_simulation(api!());
    let i = fmu.instance;
    let api = &fmu.api;
    let unknown = 1u32;
    let mut interval = 0.0;
    let mut qualifier = 0;
    unsafe {
        assert_eq!(
            (api.get_interval_decimal.unwrap())(i, &unknown, 1, &mut interval, &mut qualifier),
            ERROR
        );
        assert_eq!((api.evaluate_discrete_states.unwrap())(i), ERROR);
        let mut s: *const std::ffi::c_char = std::ptr::null();
        assert_eq!((api.get_string.unwrap())(i, &unknown, 1, &mut s, 1), ERROR);
    }
    let errors = fmu.take_errors();
    for function in ["fmi3GetIntervalDecimal", "fmi3EvaluateDiscreteStates"] {
        assert!(
            errors
                .iter()
                .any(|m| m.starts_with(function) && m.contains("not supported")),
            "{function}: {errors:?}"
        );
    }
    // A NULL instance is an error too.
    let mut state: *mut std::ffi::c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (api.get_fmu_state.unwrap())(std::ptr::null_mut(), &mut state) },
        ERROR
    );
}

#[test]
fn bad_fmu_states_are_refused_with_a_logged_reason() {
    use steerfeel_fmu::snapshot::{FmiVersion, SavedState};
    use steerfeel_fmu::SteeringFmu;
    let mut fmu = Eps::co_simulation(api!());
    fmu.initialize(0.0);
    let expect_error = |fmu: &mut Eps, status, words: &[&str]| {
        assert_eq!(status, ERROR);
        let errors = fmu.take_errors();
        assert!(
            errors.iter().any(|m| words.iter().all(|w| m.contains(w))),
            "{words:?}: {errors:?}"
        );
    };
    // A pointer this FMU did not hand out is not read.
    let mut not_a_state = [0u64; 64];
    let s = fmu.restore(not_a_state.as_mut_ptr().cast());
    expect_error(&mut fmu, s, &["fmi3SetFMUState", "not an FMU state of this FMU"]);
    // Bytes that are no state, a state of the HWA, a state of the FMI 2.0 interface.
    let s = fmu.deserialize(b"steerfeel? no.").unwrap_err();
    expect_error(&mut fmu, s, &["not a serialized steerfeel FMU state"]);
    let hwa = SavedState::<steerfeel_fmu::HwaFmu> {
        fmu: SteeringFmu::default(),
        mode: 6,
        interface: 1,
        time: 0.0,
        version: FmiVersion::V3,
    };
    let s = fmu.deserialize(&hwa.serialize()).unwrap_err();
    expect_error(&mut fmu, s, &["steerfeel-hwa", "steerfeel-eps"]);
    let fmi2 = SavedState::<steerfeel_fmu::EpsFmu> {
        fmu: SteeringFmu::default(),
        mode: 6,
        interface: 1,
        time: 0.0,
        version: FmiVersion::V2,
    };
    let s = fmu.deserialize(&fmi2.serialize()).unwrap_err();
    expect_error(&mut fmu, s, &["FMI 2.0"]);
    // A co-simulation state does not become a model-exchange instance's.
    let state = fmu.save();
    let bytes = fmu.serialize(state);
    let mut me = Eps::model_exchange(api!());
    let s = me.deserialize(&bytes).unwrap_err();
    expect_error(&mut me, s, &["co-simulation", "model exchange"]);
    // A buffer too small, NULL arguments.
    let mut small = [0u8; 8];
    let s = unsafe { (fmu.api.serialize_fmu_state.unwrap())(fmu.instance, state, small.as_mut_ptr(), 8) };
    expect_error(&mut fmu, s, &["holds 8 bytes"]);
    let s = unsafe { (fmu.api.get_fmu_state.unwrap())(fmu.instance, std::ptr::null_mut()) };
    expect_error(&mut fmu, s, &["NULL"]);
    let s = unsafe { (fmu.api.serialized_fmu_state_size.unwrap())(fmu.instance, state, std::ptr::null_mut()) };
    expect_error(&mut fmu, s, &["NULL"]);
    let mut null_state: *mut std::ffi::c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (fmu.api.free_fmu_state.unwrap())(fmu.instance, &mut null_state) },
        OK,
        "freeing NULL is allowed"
    );
    fmu.free_state(state);
    // A freed state is no longer one.
    let s = fmu.restore(state);
    expect_error(&mut fmu, s, &["not an FMU state"]);
    // Directional derivatives: a parameter is not a known, a NaN seed and short arrays are refused.
    let (der, mass, theta) = (fmu.vr("der(omega_sw)"), fmu.vr("rack.mass"), fmu.vr("theta_sw"));
    let call = |fmu: &Eps, known: u32, seed: f64, n_sensitivity: usize| {
        let mut out = [0.0; 2];
        unsafe {
            (fmu.api.get_directional_derivative.unwrap())(
                fmu.instance,
                &der,
                1,
                &known,
                1,
                &seed,
                1,
                out.as_mut_ptr(),
                n_sensitivity,
            )
        }
    };
    let s = call(&fmu, mass, 1.0, 1);
    expect_error(&mut fmu, s, &["rack.mass", "not a known"]);
    let s = call(&fmu, theta, f64::NAN, 1);
    expect_error(&mut fmu, s, &["seed", "NaN"]);
    let s = call(&fmu, theta, 1.0, 2);
    expect_error(&mut fmu, s, &["nSensitivity = 2"]);
    assert_eq!(call(&fmu, theta, 1.0, 1), OK);
}

#[test]
fn a_wrong_instantiation_token_gives_no_instance_and_says_why() {
    let log = match Eps::instantiate_with_token(api!(), "{not-this-fmu}") {
        Ok(_) => panic!("instantiated with a wrong token"),
        Err(log) => log,
    };
    let entries = log.entries.lock().unwrap();
    assert!(
        entries
            .iter()
            .any(|(s, _, m)| *s == ERROR && m.contains("instantiation token")),
        "{entries:?}"
    );
}

#[test]
fn reset_returns_to_the_start_values() {
    let mut fmu = Eps::co_simulation(api!());
    assert_eq!(fmu.set("rack.mass", 150.0), OK);
    fmu.initialize(0.0);
    fmu.set("T_em", 4.5);
    assert_eq!(fmu.do_step(0.0, 0.01), OK);
    assert!(fmu.get("theta_sw") > 0.0);
    assert_eq!(unsafe { (fmu.api.reset.unwrap())(fmu.instance) }, OK);
    assert_eq!(fmu.get("rack.mass"), EpsParams::default().rack.mass);
    assert_eq!(fmu.get("theta_sw"), 0.0);
    assert_eq!(fmu.get("T_em"), 0.0);
}

#[test]
fn a_start_state_and_a_start_time_are_where_the_simulation_starts() {
    // theta_sw = 0.1 rad at rest elsewhere, start at t = 2 s: the torsion bar is twisted by
    // 0.1 rad (k_tb 0.1 N m), and the first step must start at 2 s.
    let mut fmu = Eps::co_simulation(api!());
    assert_eq!(fmu.set("theta_sw", 0.1), OK);
    fmu.initialize(2.0);
    assert_eq!(
        fmu.get("torsion_bar_torque"),
        EpsParams::default().torsion_bar.stiffness * 0.1
    );
    assert_eq!(fmu.do_step(0.0, 0.01), ERROR);
    fmu.take_errors();
    assert_eq!(fmu.do_step(2.0, 0.01), OK, "{:?}", fmu.messages());
    // The twisted bar pulls the wheel back.
    assert!(fmu.get("theta_sw") < 0.1);
}
