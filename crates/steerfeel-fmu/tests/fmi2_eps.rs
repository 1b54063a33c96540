//! The EPS FMU through its FMI 2.0 C API, as an importer calls it: co-simulation equals
//! steerfeel-core's stepping bit for bit, model exchange gives the model's right-hand side, a
//! saved state replays bit for bit, the directional derivatives are the model's Jacobian, and
//! every bad call (a wrong value reference, a NaN input, a NULL component or array, a call in the
//! wrong mode or of the other interface, a state the FMU did not make or of the other FMI
//! version, a wrong GUID) returns an error status with the reason logged through the importer's
//! logger, and the process runs on.

#![cfg(all(target_os = "linux", any(target_arch = "x86_64", target_arch = "aarch64")))]

mod fmi2_common;

use std::ffi::CStr;

use fmi2_common::{Fmu, DISCARD, ERROR, OK};
use steerfeel_core::EpsParams;
use steerfeel_fmu::fmi::fmi2::binding as b;
use steerfeel_fmu::EpsKind;

steerfeel_fmu::export_fmi2!(steerfeel_fmu::EpsFmu);

type Eps = Fmu<EpsKind>;

#[test]
fn co_simulation_matches_any_simulator_bit_for_bit() {
    fmi2_common::co_simulation_matches_any_simulator::<EpsKind>(api2!(), 300);
}

#[test]
fn model_exchange_derivatives_are_the_models_rhs() {
    fmi2_common::derivatives_are_the_models_rhs::<EpsKind>(api2!());
}

#[test]
fn the_version_and_platform_are_fmi_2_0s() {
    let api = api2!();
    let text = |p: *const std::ffi::c_char| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string();
    assert_eq!(text(unsafe { (api.get_version.unwrap())() }), "2.0");
    assert_eq!(text(unsafe { (api.get_types_platform.unwrap())() }), "default");
}

#[test]
fn a_wrong_value_reference_is_refused_with_a_logged_reason() {
    let mut fmu = Eps::co_simulation(api2!());
    fmu.initialize(0.0);
    let wrong = 9999u32;
    let mut value = 0.0;
    assert_eq!(
        unsafe { (fmu.api.get_real.unwrap())(fmu.c, &wrong, 1, &mut value) },
        ERROR
    );
    assert!(
        fmu.take_errors().iter().any(|m| m.contains("value reference 9999")),
        "{:?}",
        fmu.messages()
    );
    assert_eq!(unsafe { (fmu.api.set_real.unwrap())(fmu.c, &wrong, 1, &1.0) }, ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("9999")));
    // The time cannot be set, and the FMU has no Boolean variables.
    assert_eq!(unsafe { (fmu.api.set_real.unwrap())(fmu.c, &0, 1, &1.0) }, ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("independent variable")));
    let (vr, mut flag) = (fmu.vr("T_em"), 0);
    assert_eq!(
        unsafe { (fmu.api.get_boolean.unwrap())(fmu.c, &vr, 1, &mut flag) },
        ERROR
    );
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("T_em") && m.contains("not a Boolean")));
    // An Integer is not a Real, and the message says so in FMI 2.0's terms.
    assert_eq!(fmu.try_get("solver.method").0, ERROR);
    let errors = fmu.take_errors();
    assert!(
        errors
            .iter()
            .any(|m| m.contains("Integer") && m.contains("fmi2GetInteger")),
        "{errors:?}"
    );
    assert!(errors.iter().all(|m| !m.contains("fmi3")), "{errors:?}");
    // Still usable.
    assert_eq!(fmu.do_step(0.0, 1e-3), OK, "{:?}", fmu.messages());
}

#[test]
fn a_nan_input_is_refused_and_the_last_value_kept() {
    let mut fmu = Eps::co_simulation(api2!());
    fmu.initialize(0.0);
    assert_eq!(fmu.set("T_em", 2.0), OK);
    assert_eq!(fmu.set("T_em", f64::NAN), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("T_em") && m.contains("finite")));
    assert_eq!(fmu.get("T_em"), 2.0);
    assert_eq!(fmu.set("F_r", f64::INFINITY), ERROR);
    // A NaN state in model exchange is refused as well.
    let mut me = Eps::model_exchange(api2!());
    me.initialize(0.0);
    assert_eq!(unsafe { (me.api.enter_continuous_time_mode.unwrap())(me.c) }, OK);
    let mut x = [0.0; 10];
    x[3] = f64::NAN;
    assert_eq!(
        unsafe { (me.api.set_continuous_states.unwrap())(me.c, x.as_ptr(), x.len()) },
        ERROR
    );
    assert!(me
        .take_errors()
        .iter()
        .any(|m| m.contains("x[3]") && m.contains("finite")));
}

#[test]
fn an_invalid_parameter_is_refused_and_a_valid_one_simulated() {
    let mut fmu = Eps::co_simulation(api2!());
    assert_eq!(fmu.set("rack.mass", -1.0), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("rack.mass") && m.contains("expected")));
    assert_eq!(fmu.set("rack.mass", 150.0), OK);
    assert_eq!(fmu.set_int("solver.method", 2), OK, "{:?}", fmu.messages());
    assert_eq!(fmu.set_int("solver.method", 9), ERROR);
    assert!(fmu.take_errors().iter().any(|m| m.contains("solver.method = 9")));
    fmu.initialize(0.0);
    assert_eq!(fmu.get("rack.mass"), 150.0);
    assert_eq!(fmu.get_int("solver.method"), 2);
    // Fixed after initialization.
    assert_eq!(fmu.set("rack.mass", 120.0), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("fixed parameter") && m.contains("fmi2ExitInitializationMode")));
}

#[test]
fn a_null_component_or_array_is_an_error_not_a_crash() {
    let api = api2!();
    let null = std::ptr::null_mut();
    let (vr, mut value) = (1u32, 0.0);
    unsafe {
        assert_eq!((api.get_real.unwrap())(null, &vr, 1, &mut value), ERROR);
        assert_eq!((api.do_step.unwrap())(null, 0.0, 1e-3, 1), ERROR);
        assert_eq!((api.enter_initialization_mode.unwrap())(null), ERROR);
        assert_eq!((api.reset.unwrap())(null), ERROR);
        // Freeing NULL is nothing, as FMI says.
        (api.free.unwrap())(null);
    }
    let mut fmu = Eps::co_simulation(api2!());
    fmu.initialize(0.0);
    unsafe {
        assert_eq!(
            (fmu.api.get_real.unwrap())(fmu.c, std::ptr::null(), 2, &mut value),
            ERROR
        );
        assert_eq!((fmu.api.set_real.unwrap())(fmu.c, &vr, 1, std::ptr::null()), ERROR);
        // NULL with no elements is allowed.
        assert_eq!(
            (fmu.api.get_real.unwrap())(fmu.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
    }
    let errors = fmu.take_errors();
    assert!(
        errors.iter().any(|m| m.contains("vr is NULL with 2 elements")),
        "{errors:?}"
    );
    assert!(errors.iter().any(|m| m.contains("value is NULL")), "{errors:?}");
    // Instantiation without callback functions is refused (there is no logger to say why).
    let (name, guid) = (
        c"test",
        std::ffi::CString::new(<EpsKind as steerfeel_fmu::FmuKind>::TOKEN).unwrap(),
    );
    let c = unsafe {
        (fmu.api.instantiate.unwrap())(
            name.as_ptr(),
            b::fmi2Type_fmi2CoSimulation,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn calls_in_the_wrong_mode_or_of_the_other_interface_are_refused() {
    let mut fmu = Eps::co_simulation(api2!());
    // Before initialization: no step, no reading.
    assert_eq!(fmu.do_step(0.0, 1e-3), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("fmi2DoStep is not allowed in instantiated")));
    assert_eq!(fmu.try_get("theta_sw").0, ERROR);
    assert_eq!(unsafe { (fmu.api.exit_initialization_mode.unwrap())(fmu.c) }, ERROR);
    fmu.take_errors();
    fmu.initialize(0.0);
    // Initialized: no second initialization, no model exchange functions.
    assert_eq!(unsafe { (fmu.api.enter_initialization_mode.unwrap())(fmu.c) }, ERROR);
    assert_eq!(unsafe { (fmu.api.set_time.unwrap())(fmu.c, 0.5) }, ERROR);
    let errors = fmu.take_errors();
    assert!(
        errors
            .iter()
            .any(|m| m.contains("fmi2EnterInitializationMode is not allowed in stepComplete")),
        "{errors:?}"
    );
    assert!(
        errors.iter().any(|m| m.contains("Model Exchange function")),
        "{errors:?}"
    );
    // A step backwards is refused and the FMU stays where it was.
    fmu.set("T_em", 4.5);
    assert_eq!(fmu.do_step(0.0, 0.01), OK);
    let angle = fmu.get("theta_sw");
    assert_eq!(fmu.do_step(0.0, 0.01), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("fmi2DoStep") && m.contains("each step must start where the last one ended")));
    assert_eq!(fmu.get("theta_sw"), angle);
    // The last successful time; no asynchronous step to ask about.
    let mut t = f64::NAN;
    assert_eq!(
        unsafe { (fmu.api.get_real_status.unwrap())(fmu.c, b::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t) },
        OK
    );
    assert_eq!(t, 0.01);
    let mut s = OK;
    assert_eq!(
        unsafe { (fmu.api.get_status.unwrap())(fmu.c, b::fmi2StatusKind_fmi2DoStepStatus, &mut s) },
        DISCARD
    );
    assert!(fmu.take_errors().is_empty(), "Discard is not logged as an error");
    // Terminated: no more steps, values still readable.
    assert_eq!(unsafe { (fmu.api.terminate.unwrap())(fmu.c) }, OK);
    assert_eq!(fmu.do_step(0.01, 0.01), ERROR);
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("not allowed in terminated")));
    assert_eq!(fmu.get("theta_sw"), angle);

    let mut me = Eps::model_exchange(api2!());
    me.initialize(0.0);
    // Event Mode: states are set in Continuous-Time Mode only; a step is co-simulation's.
    let x = [0.0; 10];
    assert_eq!(
        unsafe { (me.api.set_continuous_states.unwrap())(me.c, x.as_ptr(), 10) },
        ERROR
    );
    assert_eq!(me.do_step(0.0, 1e-3), ERROR);
    let errors = me.take_errors();
    assert!(
        errors.iter().any(|m| m.contains("not allowed in Event Mode")),
        "{errors:?}"
    );
    assert!(
        errors.iter().any(|m| m.contains("Co-Simulation function")),
        "{errors:?}"
    );
    assert_eq!(
        unsafe { (me.api.get_event_indicators.unwrap())(me.c, std::ptr::null_mut(), 0) },
        OK
    );
}

#[test]
fn a_saved_state_replays_bit_for_bit() {
    fmi2_common::saved_states_replay_bit_for_bit::<EpsKind>(|| api2!());
}

#[test]
fn a_state_the_fmu_did_not_make_or_of_another_version_or_interface_is_refused() {
    use steerfeel_fmu::snapshot::{FmiVersion, SavedState};
    let mut fmu = Eps::co_simulation(api2!());
    fmu.initialize(0.0);
    let api = &fmu.api;
    // A pointer that is not a state of this FMU: refused before it is read.
    let mut word = 0u64;
    let foreign: b::fmi2FMUstate = (&mut word as *mut u64).cast();
    assert_eq!(unsafe { (api.set_fmu_state.unwrap())(fmu.c, foreign) }, ERROR);
    // The FMI 3.0 FMU's bytes, and bytes of nothing.
    let v3 = SavedState::<steerfeel_fmu::EpsFmu> {
        fmu: Default::default(),
        mode: 6,
        interface: 1,
        time: 0.0,
        version: FmiVersion::V3,
    }
    .serialize();
    let mut state: b::fmi2FMUstate = std::ptr::null_mut();
    let deserialize = |bytes: &[u8], state: &mut b::fmi2FMUstate| unsafe {
        (api.deserialize_fmu_state.unwrap())(fmu.c, bytes.as_ptr().cast(), bytes.len(), state)
    };
    assert_eq!(deserialize(&v3, &mut state), ERROR);
    assert_eq!(deserialize(b"not a state", &mut state), ERROR);
    assert!(state.is_null(), "no state was made");
    // A co-simulation state does not become a model-exchange instance's.
    assert_eq!(unsafe { (api.get_fmu_state.unwrap())(fmu.c, &mut state) }, OK);
    let mut size = 0;
    assert_eq!(
        unsafe { (api.serialized_fmu_state_size.unwrap())(fmu.c, state, &mut size) },
        OK
    );
    let mut bytes = vec![0 as b::fmi2Byte; size];
    // Too small a buffer, then the right one.
    assert_eq!(
        unsafe { (api.serialize_fmu_state.unwrap())(fmu.c, state, bytes.as_mut_ptr(), size - 1) },
        ERROR
    );
    assert_eq!(
        unsafe { (api.serialize_fmu_state.unwrap())(fmu.c, state, bytes.as_mut_ptr(), size) },
        OK
    );
    let errors = fmu.take_errors();
    for (function, why) in [
        ("fmi2SetFMUstate", "not an FMU state of this FMU"),
        ("fmi2DeSerializeFMUstate", "FMI 3.0"),
        ("fmi2DeSerializeFMUstate", "not a serialized steerfeel FMU state"),
        ("fmi2SerializeFMUstate", "fmi2SerializedFMUstateSize"),
    ] {
        assert!(
            errors.iter().any(|m| m.starts_with(function) && m.contains(why)),
            "{function} ({why}): {errors:?}"
        );
    }
    let me = Eps::model_exchange(api2!());
    let mut other: b::fmi2FMUstate = std::ptr::null_mut();
    let s = unsafe { (me.api.deserialize_fmu_state.unwrap())(me.c, bytes.as_ptr(), size, &mut other) };
    assert_eq!(s, ERROR);
    assert!(me.take_errors().iter().any(|m| m.contains("Co-Simulation instance")));
    let old = state;
    assert_eq!(unsafe { (api.free_fmu_state.unwrap())(fmu.c, &mut state) }, OK);
    // Freed: no longer a state.
    assert_eq!(unsafe { (api.set_fmu_state.unwrap())(fmu.c, old) }, ERROR);
    // Still usable.
    assert_eq!(fmu.do_step(0.0, 1e-3), OK, "{:?}", fmu.messages());
}

#[test]
fn directional_derivatives_are_the_models_jacobian() {
    // der(theta_sw) = omega_sw, so d der(theta_sw) / d omega_sw = 1; Eq. 3.1:
    // J_sw der(omega_sw) = T_dr - c_sw omega_sw - k_tb (theta_sw - theta_ww), so
    // d der(omega_sw) / d omega_sw = -c_sw / J_sw, d der(omega_sw) / d theta_sw = -k_tb / J_sw
    // and d der(omega_sw) / d T_dr = 1 / J_sw (the model is linear in its inputs). Each is one
    // division, exact to the last bit. A seed combines the columns linearly.
    let mut fmu = Eps::model_exchange(api2!());
    fmu.initialize(0.0);
    let p = EpsParams::default();
    let (k_tb, c_sw, j_sw) = (
        p.torsion_bar.stiffness,
        p.steering_wheel.damping,
        p.steering_wheel.inertia,
    );
    let unknowns = [fmu.vr("der(theta_sw)"), fmu.vr("der(omega_sw)")];
    let knowns = [fmu.vr("omega_sw"), fmu.vr("theta_sw"), fmu.vr("T_dr")];
    let derivative = |fmu: &Eps, seed: [f64; 3]| {
        let mut out = [f64::NAN; 2];
        let s = unsafe {
            (fmu.api.get_directional_derivative.unwrap())(
                fmu.c,
                unknowns.as_ptr(),
                2,
                knowns.as_ptr(),
                3,
                seed.as_ptr(),
                out.as_mut_ptr(),
            )
        };
        assert_eq!(s, OK, "{:?}", fmu.messages());
        out
    };
    assert_eq!(derivative(&fmu, [1.0, 0.0, 0.0]), [1.0, -c_sw / j_sw]);
    assert_eq!(derivative(&fmu, [0.0, 1.0, 0.0]), [0.0, -k_tb / j_sw]);
    assert_eq!(derivative(&fmu, [0.0, 0.0, 1.0]), [0.0, 1.0 / j_sw]);
    let combined = derivative(&fmu, [2.0, 0.5, -1.0]);
    assert_eq!(combined[0], 2.0);
    // Within rounding of the sum of three products (a few ulps of the largest term).
    let expected = 2.0 * (-c_sw / j_sw) + 0.5 * (-k_tb / j_sw) - 1.0 / j_sw;
    assert!(
        (combined[1] - expected).abs() <= 1e-12 * expected.abs(),
        "{combined:?} vs {expected}"
    );
    // A parameter is not a known, a NaN seed is refused, a NULL seed with knowns too.
    let mut out = [0.0; 1];
    let param = [fmu.vr("rack.mass")];
    let s = unsafe {
        (fmu.api.get_directional_derivative.unwrap())(
            fmu.c,
            unknowns.as_ptr(),
            1,
            param.as_ptr(),
            1,
            [1.0].as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, ERROR);
    let s = unsafe {
        (fmu.api.get_directional_derivative.unwrap())(
            fmu.c,
            unknowns.as_ptr(),
            1,
            knowns.as_ptr(),
            1,
            [f64::NAN].as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, ERROR);
    let s = unsafe {
        (fmu.api.get_directional_derivative.unwrap())(
            fmu.c,
            unknowns.as_ptr(),
            1,
            knowns.as_ptr(),
            1,
            std::ptr::null(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, ERROR);
    let errors = fmu.take_errors();
    assert!(
        errors
            .iter()
            .any(|m| m.contains("rack.mass") && m.contains("not a known")),
        "{errors:?}"
    );
    assert!(errors.iter().any(|m| m.contains("NaN")), "{errors:?}");
    assert!(errors.iter().any(|m| m.contains("dvKnown is NULL")), "{errors:?}");
    // Before initialization: the wrong mode.
    let fresh = Eps::model_exchange(api2!());
    let s = unsafe {
        (fresh.api.get_directional_derivative.unwrap())(
            fresh.c,
            unknowns.as_ptr(),
            1,
            knowns.as_ptr(),
            1,
            [1.0].as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, ERROR);
    assert!(fresh
        .take_errors()
        .iter()
        .any(|m| m.contains("not allowed in instantiated")));
}

#[test]
fn a_wrong_guid_gives_no_instance_and_says_why() {
    let log = match Eps::instantiate(api2!(), b::fmi2Type_fmi2CoSimulation, "{not-this-fmu}") {
        Ok(_) => panic!("instantiated with a wrong GUID"),
        Err(log) => log,
    };
    let entries = log.entries.lock().unwrap();
    assert!(
        entries
            .iter()
            .any(|(name, s, _, m)| name == "test" && *s == ERROR && m.contains("GUID `{not-this-fmu}`")),
        "{entries:?}"
    );
    drop(entries);
    // Neither interface: refused too.
    assert!(Eps::instantiate(api2!(), 7, <EpsKind as steerfeel_fmu::FmuKind>::TOKEN).is_err());
}

#[test]
fn reset_returns_to_the_start_values() {
    let mut fmu = Eps::co_simulation(api2!());
    assert_eq!(fmu.set("rack.mass", 150.0), OK);
    fmu.initialize(0.0);
    fmu.set("T_em", 4.5);
    assert_eq!(fmu.do_step(0.0, 0.01), OK);
    assert!(fmu.get("theta_sw") > 0.0);
    assert_eq!(unsafe { (fmu.api.reset.unwrap())(fmu.c) }, OK);
    // instantiated again: set, then initialize and read.
    fmu.initialize(0.0);
    assert_eq!(fmu.get("rack.mass"), EpsParams::default().rack.mass);
    assert_eq!(fmu.get("theta_sw"), 0.0);
    assert_eq!(fmu.get("T_em"), 0.0);
}

#[test]
fn a_start_state_and_a_start_time_are_where_the_simulation_starts() {
    // theta_sw = 0.1 rad at rest elsewhere, start at t = 2 s (fmi2SetupExperiment): the torsion
    // bar is twisted by 0.1 rad, and the first step must start at 2 s.
    let mut fmu = Eps::co_simulation(api2!());
    assert_eq!(fmu.set("theta_sw", 0.1), OK);
    fmu.initialize(2.0);
    assert_eq!(
        fmu.get("torsion_bar_torque"),
        EpsParams::default().torsion_bar.stiffness * 0.1
    );
    assert_eq!(fmu.do_step(0.0, 0.01), ERROR);
    fmu.take_errors();
    assert_eq!(fmu.do_step(2.0, 0.01), OK, "{:?}", fmu.messages());
    assert!(fmu.get("theta_sw") < 0.1);
}

#[test]
fn debug_logging_traces_the_calls_and_an_unknown_category_is_refused() {
    let mut fmu = Eps::co_simulation(api2!());
    let calls = c"logCalls";
    assert_eq!(
        unsafe { (fmu.api.set_debug_logging.unwrap())(fmu.c, 1, 1, &calls.as_ptr()) },
        OK
    );
    fmu.initialize(0.0);
    let traced: Vec<String> = fmu.messages().into_iter().filter(|m| m.contains("logCalls")).collect();
    assert!(
        traced
            .iter()
            .any(|m| m.contains("fmi2ExitInitializationMode (in Initialization Mode)")),
        "{traced:?}"
    );
    fmu.take_errors();
    let unknown = c"logEverything";
    assert_eq!(
        unsafe { (fmu.api.set_debug_logging.unwrap())(fmu.c, 1, 1, &unknown.as_ptr()) },
        ERROR
    );
    assert!(fmu
        .take_errors()
        .iter()
        .any(|m| m.contains("unknown log category `logEverything`")));
    // Every category off (nCategories = 0): no trace, but the reason of an error is still given.
    assert_eq!(
        unsafe { (fmu.api.set_debug_logging.unwrap())(fmu.c, 0, 0, std::ptr::null()) },
        OK
    );
    fmu.take_errors();
    assert_eq!(fmu.do_step(5.0, 1e-3), ERROR);
    let messages = fmu.messages();
    assert!(messages.iter().all(|m| !m.contains("logCalls")), "{messages:?}");
    assert!(fmu.take_errors().iter().any(|m| m.contains("fmi2DoStep")));
}
