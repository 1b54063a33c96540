//! [`export_fmi2!`](crate::export_fmi2): the `fmi2*` symbols of `fmi2Functions.h` for one model
//! kind, each a call into [`super::api`], each signature checked against the standard's
//! `fmi2...TYPE` from fmi-sys's bindings (as `fmi3_function!` does for FMI 3.0).

/// Defines one exported C function and checks its signature against the standard's function
/// type `<name>TYPE` from `fmi2FunctionTypes.h` (via fmi-sys's bindings).
#[doc(hidden)]
#[macro_export]
macro_rules! fmi2_function {
    ($name:ident ( $($arg:ident : $ty:ty),* $(,)? ) -> $ret:ty $body:block) => {
        #[allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]
        #[unsafe(no_mangle)]
        /// An FMI 2.0 function (fmi2Functions.h).
        pub unsafe extern "C" fn $name($($arg: $ty),*) -> $ret $body
        $crate::paste::paste! {
            const _: $crate::fmi::fmi2::binding::[<$name TYPE>] = Some($name);
        }
    };
}

/// Exports the FMI 2.0 C API (model exchange and co-simulation) of the FMU of one model
/// (`EpsFmu`, `HwaFmu`, `RwaFmu`, `SbwCarFmu`: co-simulation only). Beside [`export_fmi3!`](crate::export_fmi3) in the same
/// shared library: the `fmi2*` and `fmi3*` symbols do not clash, so one library serves the
/// FMI 2.0 and the FMI 3.0 FMU.
#[macro_export]
macro_rules! export_fmi2 {
    ($kind:ty) => {
        #[doc(hidden)]
        type __SteerfeelFmi2Kind = $kind;

        /// The FMI 2.0 C API (`fmi2*` symbols); callable from Rust too (tests).
        #[doc(hidden)]
        #[allow(non_snake_case, unused_imports)]
        pub mod fmi2_exports {
            use $crate::fmi::fmi2::binding::{
                fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2Component, fmi2EventInfo, fmi2FMUstate, fmi2Integer,
                fmi2Real, fmi2Status, fmi2StatusKind, fmi2String, fmi2Type, fmi2ValueReference,
            };
            use $crate::fmi2::api as x;
            use $crate::fmi2::api::StatusQuery;
            type K = super::__SteerfeelFmi2Kind;

            $crate::fmi2_function!(fmi2GetTypesPlatform() -> *const ::std::ffi::c_char { x::get_types_platform() });
            $crate::fmi2_function!(fmi2GetVersion() -> *const ::std::ffi::c_char { x::get_version() });
            $crate::fmi2_function!(fmi2SetDebugLogging(c: fmi2Component, logging_on: fmi2Boolean, n_categories: usize, categories: *const fmi2String) -> fmi2Status {
                unsafe { x::set_debug_logging::<K>(c, logging_on, n_categories, categories) }
            });
            $crate::fmi2_function!(fmi2Instantiate(
                instance_name: fmi2String, fmu_type: fmi2Type, fmu_guid: fmi2String, fmu_resource_location: fmi2String,
                functions: *const fmi2CallbackFunctions, _visible: fmi2Boolean, logging_on: fmi2Boolean,
            ) -> fmi2Component {
                unsafe { x::instantiate::<K>(instance_name, fmu_type, fmu_guid, fmu_resource_location, functions, logging_on) }
            });
            $crate::fmi2_function!(fmi2FreeInstance(c: fmi2Component) -> () { unsafe { x::free_instance::<K>(c) } });
            $crate::fmi2_function!(fmi2SetupExperiment(c: fmi2Component, _tolerance_defined: fmi2Boolean, _tolerance: fmi2Real, start_time: fmi2Real, stop_time_defined: fmi2Boolean, stop_time: fmi2Real) -> fmi2Status {
                unsafe { x::setup_experiment::<K>(c, start_time, stop_time_defined, stop_time) }
            });
            $crate::fmi2_function!(fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status { unsafe { x::enter_initialization_mode::<K>(c) } });
            $crate::fmi2_function!(fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status { unsafe { x::exit_initialization_mode::<K>(c) } });
            $crate::fmi2_function!(fmi2Terminate(c: fmi2Component) -> fmi2Status { unsafe { x::terminate::<K>(c) } });
            $crate::fmi2_function!(fmi2Reset(c: fmi2Component) -> fmi2Status { unsafe { x::reset::<K>(c) } });

            $crate::fmi2_function!(fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Real) -> fmi2Status {
                unsafe { x::get_real::<K>(c, vr, nvr, value) }
            });
            $crate::fmi2_function!(fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *mut fmi2Integer) -> fmi2Status {
                unsafe { x::get_integer::<K>(c, vr, nvr, value) }
            });
            $crate::fmi2_function!(fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *mut fmi2Boolean) -> fmi2Status {
                unsafe { x::no_variables_of_type::<K>(c, "fmi2GetBoolean", "Boolean", true, vr, nvr) }
            });
            $crate::fmi2_function!(fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *mut fmi2String) -> fmi2Status {
                unsafe { x::no_variables_of_type::<K>(c, "fmi2GetString", "String", true, vr, nvr) }
            });
            $crate::fmi2_function!(fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Real) -> fmi2Status {
                unsafe { x::set_real::<K>(c, vr, nvr, value) }
            });
            $crate::fmi2_function!(fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, value: *const fmi2Integer) -> fmi2Status {
                unsafe { x::set_integer::<K>(c, vr, nvr, value) }
            });
            $crate::fmi2_function!(fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *const fmi2Boolean) -> fmi2Status {
                unsafe { x::no_variables_of_type::<K>(c, "fmi2SetBoolean", "Boolean", false, vr, nvr) }
            });
            $crate::fmi2_function!(fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, _value: *const fmi2String) -> fmi2Status {
                unsafe { x::no_variables_of_type::<K>(c, "fmi2SetString", "String", false, vr, nvr) }
            });

            $crate::fmi2_function!(fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { x::get_fmu_state::<K>(c, state) }
            });
            $crate::fmi2_function!(fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
                unsafe { x::set_fmu_state::<K>(c, state) }
            });
            $crate::fmi2_function!(fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { x::free_fmu_state::<K>(c, state) }
            });
            $crate::fmi2_function!(fmi2SerializedFMUstateSize(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
                unsafe { x::serialized_fmu_state_size::<K>(c, state, size) }
            });
            $crate::fmi2_function!(fmi2SerializeFMUstate(c: fmi2Component, state: fmi2FMUstate, bytes: *mut fmi2Byte, size: usize) -> fmi2Status {
                unsafe { x::serialize_fmu_state::<K>(c, state, bytes, size) }
            });
            $crate::fmi2_function!(fmi2DeSerializeFMUstate(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status {
                unsafe { x::deserialize_fmu_state::<K>(c, bytes, size, state) }
            });
            $crate::fmi2_function!(fmi2GetDirectionalDerivative(c: fmi2Component, unknowns: *const fmi2ValueReference, n_unknowns: usize, knowns: *const fmi2ValueReference, n_knowns: usize, dv_known: *const fmi2Real, dv_unknown: *mut fmi2Real) -> fmi2Status {
                unsafe { x::get_directional_derivative::<K>(c, unknowns, n_unknowns, knowns, n_knowns, dv_known, dv_unknown) }
            });

            $crate::fmi2_function!(fmi2EnterEventMode(c: fmi2Component) -> fmi2Status { unsafe { x::enter_event_mode::<K>(c) } });
            $crate::fmi2_function!(fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status {
                unsafe { x::new_discrete_states::<K>(c, info) }
            });
            $crate::fmi2_function!(fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status { unsafe { x::enter_continuous_time_mode::<K>(c) } });
            $crate::fmi2_function!(fmi2CompletedIntegratorStep(c: fmi2Component, _no_set_fmu_state_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean, terminate_simulation: *mut fmi2Boolean) -> fmi2Status {
                unsafe { x::completed_integrator_step::<K>(c, enter_event_mode, terminate_simulation) }
            });
            $crate::fmi2_function!(fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status { unsafe { x::set_time::<K>(c, time) } });
            $crate::fmi2_function!(fmi2SetContinuousStates(c: fmi2Component, states: *const fmi2Real, nx: usize) -> fmi2Status {
                unsafe { x::set_continuous_states::<K>(c, states, nx) }
            });
            $crate::fmi2_function!(fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { x::get_derivatives::<K>(c, derivatives, nx) }
            });
            $crate::fmi2_function!(fmi2GetEventIndicators(c: fmi2Component, _indicators: *mut fmi2Real, ni: usize) -> fmi2Status {
                unsafe { x::get_event_indicators::<K>(c, ni) }
            });
            $crate::fmi2_function!(fmi2GetContinuousStates(c: fmi2Component, states: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { x::get_continuous_states::<K>(c, states, nx) }
            });
            $crate::fmi2_function!(fmi2GetNominalsOfContinuousStates(c: fmi2Component, nominals: *mut fmi2Real, nx: usize) -> fmi2Status {
                unsafe { x::get_nominals_of_continuous_states::<K>(c, nominals, nx) }
            });

            $crate::fmi2_function!(fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, nvr: usize, order: *const fmi2Integer, value: *const fmi2Real) -> fmi2Status {
                unsafe { x::set_real_input_derivatives::<K>(c, vr, nvr, order, value) }
            });
            $crate::fmi2_function!(fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, nvr: usize, _order: *const fmi2Integer, _value: *mut fmi2Real) -> fmi2Status {
                unsafe { x::no_io_derivatives::<K>(c, "fmi2GetRealOutputDerivatives", nvr, "the FMU provides no output derivatives (maxOutputDerivativeOrder = 0)") }
            });
            $crate::fmi2_function!(fmi2DoStep(c: fmi2Component, current_communication_point: fmi2Real, communication_step_size: fmi2Real, no_set_fmu_state_prior: fmi2Boolean) -> fmi2Status {
                unsafe { x::do_step::<K>(c, current_communication_point, communication_step_size, no_set_fmu_state_prior) }
            });
            $crate::fmi2_function!(fmi2CancelStep(c: fmi2Component) -> fmi2Status { unsafe { x::cancel_step::<K>(c) } });
            $crate::fmi2_function!(fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
                unsafe { x::get_status::<K>(c, "fmi2GetStatus", StatusQuery::Status, s, value.cast()) }
            });
            $crate::fmi2_function!(fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
                unsafe { x::get_status::<K>(c, "fmi2GetRealStatus", StatusQuery::Real, s, value.cast()) }
            });
            $crate::fmi2_function!(fmi2GetIntegerStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Integer) -> fmi2Status {
                unsafe { x::get_status::<K>(c, "fmi2GetIntegerStatus", StatusQuery::Integer, s, value.cast()) }
            });
            $crate::fmi2_function!(fmi2GetBooleanStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Boolean) -> fmi2Status {
                unsafe { x::get_status::<K>(c, "fmi2GetBooleanStatus", StatusQuery::Boolean, s, value.cast()) }
            });
            $crate::fmi2_function!(fmi2GetStringStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2String) -> fmi2Status {
                unsafe { x::get_status::<K>(c, "fmi2GetStringStatus", StatusQuery::String, s, value.cast()) }
            });
        }
    };
}
