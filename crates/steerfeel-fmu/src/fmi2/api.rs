//! The FMI 2.0 C functions' bodies, generic over the model kind; [`export_fmi2!`](crate::export_fmi2)
//! defines each `fmi2*` symbol (its signature checked against the standard's `fmi2...TYPE`) as a
//! call of one of these.
//!
//! Every function runs under `catch_unwind` (a panic is logged, the instance goes to its error
//! state and the call returns fmi2Error: nothing unwinds into the importer), checks its
//! component for NULL and every array for NULL with a length > 0 (NULL with 0 is allowed, as FMI
//! allows it), and logs the reason of every status but fmi2OK through the importer's logger.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr::NonNull;

use fmi::fmi2::binding as b;
use fmi::fmi3::{Fmi3Error, Fmi3Res};
use fmi::InterfaceType;

use super::instance::{status, CallResult, Context2, Instance2, Logger2, Mode, READABLE};
use crate::log::LogCategory;
use crate::model::FmuModel;
use crate::snapshot::{c_api, FmiVersion, Registry};

const ERROR: b::fmi2Status = b::fmi2Status_fmi2Error;

/// The string behind a C pointer, or `default` for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn string_or(p: *const c_char, default: &str) -> String {
    if p.is_null() {
        default.to_string()
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract (FMI strings).
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The instance behind a component, if it is not NULL.
///
/// # Safety
/// `c` is NULL or a component [`instantiate`] made for `K` and not yet freed.
unsafe fn instance_mut<'a, K: FmuModel>(c: b::fmi2Component) -> Option<&'a mut Instance2<K>> {
    // SAFETY: by the caller's contract the pointer came from `Box::into_raw` in `instantiate`.
    NonNull::new(c.cast::<Instance2<K>>()).map(|mut p| unsafe { p.as_mut() })
}

/// Runs `f` on the instance under `catch_unwind`: a NULL component is fmi2Error (said on
/// stderr: there is no logger without an instance); a panic is logged, puts the instance in its
/// error state and is fmi2Error.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn guarded<K: FmuModel>(
    function: &str,
    c: b::fmi2Component,
    f: impl FnOnce(&mut Instance2<K>) -> CallResult,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance_mut::<K>(c) }) else {
        eprintln!("{function}: the component is NULL (expected an instance from fmi2Instantiate)");
        return ERROR;
    };
    inst.trace(function);
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(result) => status(result),
        Err(payload) => {
            let why = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            // SAFETY: as above; the closure that held the borrow has unwound.
            if let Some(inst) = unsafe { instance_mut::<K>(c) } {
                inst.mode = Mode::Error;
                inst.log_error(format_args!(
                    "{function}: internal error ({why}); call fmi2Reset or fmi2FreeInstance"
                ));
            }
            ERROR
        }
    }
}

/// The slice behind an array argument of `n` elements: empty for `n == 0` (the pointer may then
/// be NULL), the logged error for NULL with `n > 0`.
///
/// # Safety
/// `p` is NULL or points to `n` valid elements that outlive the call.
pub unsafe fn slice<'a, T, K: FmuModel>(
    inst: &Instance2<K>,
    function: &str,
    what: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Fmi3Error> {
    match (n, p.is_null()) {
        (0, _) => Ok(&[]),
        (_, true) => {
            inst.log_error(format_args!("{function}: {what} is NULL with {n} elements"));
            Err(Fmi3Error::Error)
        }
        // SAFETY: non-null with n elements by the caller's contract.
        _ => Ok(unsafe { std::slice::from_raw_parts(p, n) }),
    }
}

/// As `slice`, mutable (an output array).
///
/// # Safety
/// As for `slice`, and nothing else refers to the elements during the call.
pub unsafe fn slice_mut<'a, T, K: FmuModel>(
    inst: &Instance2<K>,
    function: &str,
    what: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Fmi3Error> {
    match (n, p.is_null()) {
        (0, _) => Ok(&mut []),
        (_, true) => {
            inst.log_error(format_args!("{function}: {what} is NULL with {n} elements"));
            Err(Fmi3Error::Error)
        }
        // SAFETY: non-null with n exclusive elements by the caller's contract.
        _ => Ok(unsafe { std::slice::from_raw_parts_mut(p, n) }),
    }
}

/// The output behind a pointer argument, or the logged error for NULL.
///
/// # Safety
/// `p` is NULL or valid for writes during the call.
pub unsafe fn out<'a, T, K: FmuModel>(
    inst: &Instance2<K>,
    function: &str,
    what: &str,
    p: *mut T,
) -> Result<&'a mut T, Fmi3Error> {
    match NonNull::new(p) {
        // SAFETY: non-null and valid by the caller's contract.
        Some(mut p) => Ok(unsafe { p.as_mut() }),
        None => {
            inst.log_error(format_args!("{function}: {what} is NULL"));
            Err(Fmi3Error::Error)
        }
    }
}

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn get_types_platform() -> *const c_char {
    b::fmi2TypesPlatform.as_ptr().cast()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn get_version() -> *const c_char {
    b::fmi2Version.as_ptr().cast()
}

/// `fmi2Instantiate`: NULL (with the reason logged, when there is a logger) for a GUID that is
/// not this FMU's, an interface type that is neither, or no callback functions.
///
/// # Safety
/// The strings are NULL or NUL-terminated; `functions` is NULL or valid for the call, and its
/// logger (if any) valid while the instance lives.
pub unsafe fn instantiate<K: FmuModel>(
    instance_name: b::fmi2String,
    fmu_type: b::fmi2Type,
    guid: b::fmi2String,
    resource_location: b::fmi2String,
    functions: *const b::fmi2CallbackFunctions,
    logging_on: b::fmi2Boolean,
) -> b::fmi2Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract.
        let (name, guid, resources) = unsafe {
            (
                string_or(instance_name, "steerfeel"),
                string_or(guid, ""),
                string_or(resource_location, ""),
            )
        };
        // SAFETY: NULL or valid for the call by the caller's contract.
        let Some(functions) = (unsafe { functions.as_ref() }) else {
            eprintln!("fmi2Instantiate({name}): functions is NULL (expected the importer's fmi2CallbackFunctions)");
            return std::ptr::null_mut();
        };
        let logger = Logger2::new(functions.logger, functions.componentEnvironment, &name);
        let refuse = |message: String| {
            logger.log(
                ERROR,
                LogCategory::StatusError.name(),
                &format!("fmi2Instantiate: {message}"),
            );
            std::ptr::null_mut()
        };
        if guid != K::TOKEN {
            return refuse(format!(
                "GUID `{guid}` is not this FMU's `{}`: the modelDescription.xml belongs to another build",
                K::TOKEN
            ));
        }
        let interface = match fmu_type {
            b::fmi2Type_fmi2ModelExchange => InterfaceType::ModelExchange,
            b::fmi2Type_fmi2CoSimulation => InterfaceType::CoSimulation,
            other => {
                return refuse(format!(
                    "fmuType = {other}: expected fmi2ModelExchange (0) or fmi2CoSimulation (1)"
                ))
            }
        };
        if interface == InterfaceType::ModelExchange && !K::SUPPORTS_MODEL_EXCHANGE {
            return refuse(format!(
                "the {} FMU is co-simulation only (its controllers are sampled): fmuType = fmi2CoSimulation",
                K::SUBJECT
            ));
        }
        let context = Context2::<K>::new(logger, logging_on != 0, PathBuf::from(resources));
        Box::into_raw(Box::new(Instance2::<K>::new(interface, context))).cast()
    }));
    made.unwrap_or_else(|_| {
        eprintln!("fmi2Instantiate: internal error (a panic, caught)");
        std::ptr::null_mut()
    })
}

/// `fmi2FreeInstance`: a NULL component is ignored.
///
/// # Safety
/// As for `instance_mut`; the component is not used afterwards.
pub unsafe fn free_instance<K: FmuModel>(c: b::fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: made by `Box::into_raw` in `instantiate` for `K`.
    let boxed = unsafe { Box::from_raw(c.cast::<Instance2<K>>()) };
    if catch_unwind(AssertUnwindSafe(move || drop(boxed))).is_err() {
        eprintln!("fmi2FreeInstance: internal error (a panic, caught)");
    }
}

/// `fmi2SetDebugLogging`: `nCategories = 0` means every category.
///
/// # Safety
/// As for `instance_mut`; `categories` holds `n` strings.
pub unsafe fn set_debug_logging<K: FmuModel>(
    c: b::fmi2Component,
    logging_on: b::fmi2Boolean,
    n: usize,
    categories: *const b::fmi2String,
) -> b::fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let categories = slice(inst, F, "categories", categories, n)?;
            let names: Vec<String> = categories.iter().map(|&p| string_or(p, "")).collect();
            inst.set_debug_logging(logging_on != 0, &names)
        })
    }
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn setup_experiment<K: FmuModel>(
    c: b::fmi2Component,
    start_time: f64,
    stop_time_defined: b::fmi2Boolean,
    stop_time: f64,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi2SetupExperiment", c, |inst| {
            inst.setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
        })
    }
}

/// Defines a function of the component alone, calling one method of the instance.
macro_rules! simple {
    ($(#[$doc:meta])* $name:ident, $fname:literal, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for `instance_mut`: NULL or a live component of this FMU.
        pub unsafe fn $name<K: FmuModel>(c: b::fmi2Component) -> b::fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { guarded::<K>($fname, c, |inst| inst.$method()) }
        }
    };
}

simple!(
    /// `fmi2EnterInitializationMode`.
    enter_initialization_mode, "fmi2EnterInitializationMode", enter_initialization_mode
);
simple!(
    /// `fmi2ExitInitializationMode`.
    exit_initialization_mode, "fmi2ExitInitializationMode", exit_initialization_mode
);
simple!(
    /// `fmi2Terminate`.
    terminate, "fmi2Terminate", terminate
);
simple!(
    /// `fmi2Reset`: back to the start values.
    reset, "fmi2Reset", reset
);
simple!(
    /// `fmi2EnterEventMode`.
    enter_event_mode, "fmi2EnterEventMode", enter_event_mode
);
simple!(
    /// `fmi2EnterContinuousTimeMode`.
    enter_continuous_time_mode, "fmi2EnterContinuousTimeMode", enter_continuous_time_mode
);

/// `fmi2GetReal`.
///
/// # Safety
/// As for `instance_mut`; the arrays hold `nvr` elements.
pub unsafe fn get_real<K: FmuModel>(c: b::fmi2Component, vr: *const u32, nvr: usize, value: *mut f64) -> b::fmi2Status {
    const F: &str = "fmi2GetReal";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let vrs = slice(inst, F, "vr", vr, nvr)?;
            let values = slice_mut(inst, F, "value", value, nvr)?;
            inst.get_real(vrs, values)
        })
    }
}

/// `fmi2SetReal`.
///
/// # Safety
/// As for `instance_mut`; the arrays hold `nvr` elements.
pub unsafe fn set_real<K: FmuModel>(
    c: b::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
) -> b::fmi2Status {
    const F: &str = "fmi2SetReal";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let vrs = slice(inst, F, "vr", vr, nvr)?;
            let values = slice(inst, F, "value", value, nvr)?;
            inst.set_real(vrs, values)
        })
    }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// As for `instance_mut`; the arrays hold `nvr` elements.
pub unsafe fn get_integer<K: FmuModel>(
    c: b::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *mut i32,
) -> b::fmi2Status {
    const F: &str = "fmi2GetInteger";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let vrs = slice(inst, F, "vr", vr, nvr)?;
            let values = slice_mut(inst, F, "value", value, nvr)?;
            inst.get_integer(vrs, values)
        })
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// As for `instance_mut`; the arrays hold `nvr` elements.
pub unsafe fn set_integer<K: FmuModel>(
    c: b::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *const i32,
) -> b::fmi2Status {
    const F: &str = "fmi2SetInteger";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let vrs = slice(inst, F, "vr", vr, nvr)?;
            let values = slice(inst, F, "value", value, nvr)?;
            inst.set_integer(vrs, values)
        })
    }
}

/// `fmi2GetBoolean`, `fmi2GetString` (`get = true`), `fmi2SetBoolean`, `fmi2SetString`: the
/// FMU has no Boolean or String variables.
///
/// # Safety
/// As for `instance_mut`; `vr` holds `nvr` elements.
pub unsafe fn no_variables_of_type<K: FmuModel>(
    c: b::fmi2Component,
    function: &str,
    type_name: &str,
    get: bool,
    vr: *const u32,
    nvr: usize,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(function, c, |inst| {
            let vrs = slice(inst, function, "vr", vr, nvr)?;
            let allowed = if get { READABLE } else { super::instance::WRITABLE };
            inst.no_variables_of_type(function, type_name, vrs, allowed)
        })
    }
}

/// Runs `f` as [`guarded`] does; its `Err(why)` is logged as `function: why` and is fmi2Error.
///
/// # Safety
/// As for `instance_mut`.
unsafe fn checked<K: FmuModel>(
    function: &str,
    c: b::fmi2Component,
    f: impl FnOnce(&mut Instance2<K>) -> Result<(), String>,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(function, c, |inst| match f(inst) {
            Ok(()) => Ok(Fmi3Res::OK),
            Err(why) => {
                inst.log_error(format_args!("{function}: {why}"));
                Err(Fmi3Error::Error)
            }
        })
    }
}

/// `fmi2GetFMUstate`: a copy of the instance's state (model, mode, time), into a new state
/// (`*FMUstate` NULL) or over one this FMU made.
///
/// # Safety
/// As for `instance_mut`; `state` is NULL or points to a state pointer.
pub unsafe fn get_fmu_state<K: FmuModel>(c: b::fmi2Component, state: *mut b::fmi2FMUstate) -> b::fmi2Status {
    // SAFETY: forwarded contract; `state` checked for NULL before it is used.
    unsafe { checked::<K>("fmi2GetFMUstate", c, |inst| c_api::store(state, inst.save())) }
}

/// `fmi2SetFMUstate`: the instance becomes the saved state (model, mode, time); a pointer this
/// FMU did not hand out, or a state of the other interface, is refused before it is read.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn set_fmu_state<K: FmuModel>(c: b::fmi2Component, state: b::fmi2FMUstate) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi2SetFMUstate", c, |inst| {
            let saved = Registry::get::<K>(state)?.clone();
            inst.restore(saved)
        })
    }
}

/// `fmi2FreeFMUstate`: a NULL state (or a pointer to NULL) is nothing to free, as FMI says;
/// `*FMUstate` is NULL afterwards.
///
/// # Safety
/// As for `instance_mut`; `state` is NULL or points to a state pointer.
pub unsafe fn free_fmu_state<K: FmuModel>(c: b::fmi2Component, state: *mut b::fmi2FMUstate) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { checked::<K>("fmi2FreeFMUstate", c, |_| c_api::free::<K>(state)) }
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// As for `instance_mut`; `size` is NULL or valid for a write.
pub unsafe fn serialized_fmu_state_size<K: FmuModel>(
    c: b::fmi2Component,
    state: b::fmi2FMUstate,
    size: *mut usize,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi2SerializedFMUstateSize", c, |_| {
            c_api::serialized_size::<K>(state, size)
        })
    }
}

/// `fmi2SerializeFMUstate`: the state's bytes (self-describing: format, FMI version 2.0, the
/// FMU's GUID, the values) into the importer's buffer of `size` bytes.
///
/// # Safety
/// As for `instance_mut`; `bytes` is NULL or holds `size` bytes.
pub unsafe fn serialize_fmu_state<K: FmuModel>(
    c: b::fmi2Component,
    state: b::fmi2FMUstate,
    bytes: *mut b::fmi2Byte,
    size: usize,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi2SerializeFMUstate", c, |_| {
            c_api::serialize::<K>(state, bytes.cast(), size, "fmi2SerializedFMUstateSize")
        })
    }
}

/// `fmi2DeSerializeFMUstate`: a state from bytes, checked (another FMU's, another FMI
/// version's or another build's bytes are refused with the reason), into a new state
/// (`*FMUstate` NULL) or over one this FMU made.
///
/// # Safety
/// As for `instance_mut`; `bytes` is NULL or holds `size` bytes; `state` is NULL or valid.
pub unsafe fn deserialize_fmu_state<K: FmuModel>(
    c: b::fmi2Component,
    bytes: *const b::fmi2Byte,
    size: usize,
    state: *mut b::fmi2FMUstate,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi2DeSerializeFMUstate", c, |inst| {
            c_api::deserialize::<K>(bytes.cast(), size, FmiVersion::V2, state, |saved| {
                inst.restorable(saved).map(drop)
            })
        })
    }
}

/// `fmi2GetDirectionalDerivative`.
///
/// # Safety
/// As for `instance_mut`; `unknowns` and `dv_unknown` hold `n_unknown` elements, `knowns` and
/// `dv_known` `n_known`.
pub unsafe fn get_directional_derivative<K: FmuModel>(
    c: b::fmi2Component,
    unknowns: *const u32,
    n_unknown: usize,
    knowns: *const u32,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> b::fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    // SAFETY: forwarded contract; every array checked for NULL with a non-zero count.
    unsafe {
        guarded::<K>(F, c, |inst| {
            inst.require(F, READABLE)?;
            let u = slice(inst, F, "vUnknown_ref", unknowns, n_unknown)?;
            let k = slice(inst, F, "vKnown_ref", knowns, n_known)?;
            let seed = slice(inst, F, "dvKnown", dv_known, n_known)?;
            let out = slice_mut(inst, F, "dvUnknown", dv_unknown, n_unknown)?;
            match inst.directional_derivative(u, k, seed, out) {
                Ok(()) => Ok(Fmi3Res::OK),
                Err(why) => {
                    inst.log_error(format_args!("{F}: {why}"));
                    Err(Fmi3Error::Error)
                }
            }
        })
    }
}

/// `fmi2DoStep`.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn do_step<K: FmuModel>(
    c: b::fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    no_set_fmu_state_prior: b::fmi2Boolean,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi2DoStep", c, |inst| {
            inst.do_step(
                current_communication_point,
                communication_step_size,
                no_set_fmu_state_prior != 0,
            )
        })
    }
}

/// `fmi2CancelStep`: fmi2DoStep never returns fmi2Pending, so there is no step to cancel.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn cancel_step<K: FmuModel>(c: b::fmi2Component) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi2CancelStep", c, |inst| {
            inst.require_interface("fmi2CancelStep", InterfaceType::CoSimulation)?;
            inst.log_error(format_args!(
                "fmi2CancelStep: no step is running (fmi2DoStep completes before it returns, canRunAsynchronuously = false)"
            ));
            Err(Fmi3Error::Error)
        })
    }
}

/// The status kinds this FMU answers, and which function answers each.
fn status_kind_name(kind: b::fmi2StatusKind) -> &'static str {
    match kind {
        b::fmi2StatusKind_fmi2DoStepStatus => "fmi2DoStepStatus",
        b::fmi2StatusKind_fmi2PendingStatus => "fmi2PendingStatus",
        b::fmi2StatusKind_fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
        b::fmi2StatusKind_fmi2Terminated => "fmi2Terminated",
        _ => "an unknown status kind",
    }
}

/// What `fmi2Get*Status` can answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StatusQuery {
    /// `fmi2GetStatus`.
    Status,
    /// `fmi2GetRealStatus`.
    Real,
    /// `fmi2GetIntegerStatus`.
    Integer,
    /// `fmi2GetBooleanStatus`.
    Boolean,
    /// `fmi2GetStringStatus`.
    String,
}

/// `fmi2GetRealStatus(fmi2LastSuccessfulTime)` is the time of the last completed step and
/// `fmi2GetBooleanStatus(fmi2Terminated)` false; the others ask about an asynchronous step,
/// which this FMU never runs: fmi2Discard with the reason, as FMI 2.0 says for information the
/// slave cannot give.
///
/// # Safety
/// As for `instance_mut`; `value` is NULL or valid for a write of the query's type.
pub unsafe fn get_status<K: FmuModel>(
    c: b::fmi2Component,
    function: &str,
    query: StatusQuery,
    kind: b::fmi2StatusKind,
    value: *mut std::ffi::c_void,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(function, c, |inst| {
            inst.require_interface(function, InterfaceType::CoSimulation)?;
            inst.require(function, &[Mode::StepComplete, Mode::Terminated])?;
            match (query, kind) {
                (StatusQuery::Real, b::fmi2StatusKind_fmi2LastSuccessfulTime) => {
                    *out(inst, function, "value", value.cast::<f64>())? =
                        fmi_export::fmi3::Context::time(&inst.context);
                    Ok(Fmi3Res::OK)
                }
                (StatusQuery::Boolean, b::fmi2StatusKind_fmi2Terminated) => {
                    *out(inst, function, "value", value.cast::<b::fmi2Boolean>())? = 0;
                    Ok(Fmi3Res::OK)
                }
                _ => {
                    fmi_export::fmi3::Context::log(
                        &inst.context,
                        Fmi3Error::Discard.into(),
                        LogCategory::StatusError,
                        format_args!(
                            "{function}({}): not available (the FMU answers fmi2GetRealStatus(fmi2LastSuccessfulTime) and fmi2GetBooleanStatus(fmi2Terminated); its steps never run asynchronously)",
                            status_kind_name(kind)
                        ),
                    );
                    Err(Fmi3Error::Discard)
                }
            }
        })
    }
}

/// `fmi2SetRealInputDerivatives` (canInterpolateInputs = false) and
/// `fmi2GetRealOutputDerivatives` (maxOutputDerivativeOrder = 0): nothing to do for no value
/// references, an error for any.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn no_io_derivatives<K: FmuModel>(
    c: b::fmi2Component,
    function: &str,
    nvr: usize,
    reason: &str,
) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(function, c, |inst| {
            inst.require_interface(function, InterfaceType::CoSimulation)?;
            if nvr == 0 {
                return Ok(Fmi3Res::OK);
            }
            inst.log_error(format_args!("{function} is not supported: {reason}"));
            Err(Fmi3Error::Error)
        })
    }
}

/// `fmi2SetRealInputDerivatives` (canInterpolateInputs: the SBW car's target, to order 1).
///
/// # Safety
/// As for `instance_mut`; the arrays hold `nvr` elements.
pub unsafe fn set_real_input_derivatives<K: FmuModel>(
    c: b::fmi2Component,
    vr: *const u32,
    nvr: usize,
    order: *const i32,
    value: *const f64,
) -> b::fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            inst.require_interface(F, InterfaceType::CoSimulation)?;
            let vrs = slice(inst, F, "vr", vr, nvr)?;
            let orders = slice(inst, F, "order", order, nvr)?;
            let values = slice(inst, F, "value", value, nvr)?;
            inst.set_real_input_derivatives(vrs, orders, values)
        })
    }
}

/// `fmi2SetTime`.
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn set_time<K: FmuModel>(c: b::fmi2Component, time: f64) -> b::fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { guarded::<K>("fmi2SetTime", c, |inst| inst.set_time(time)) }
}

/// `fmi2SetContinuousStates`.
///
/// # Safety
/// As for `instance_mut`; `x` holds `nx` elements.
pub unsafe fn set_continuous_states<K: FmuModel>(c: b::fmi2Component, x: *const f64, nx: usize) -> b::fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let x = slice(inst, F, "x", x, nx)?;
            inst.set_continuous_states(x)
        })
    }
}

/// Defines a function that fills one state-sized output array.
macro_rules! state_output {
    ($(#[$doc:meta])* $name:ident, $fname:literal, $what:literal, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for `instance_mut`; the array holds `n` elements.
        pub unsafe fn $name<K: FmuModel>(c: b::fmi2Component, values: *mut f64, n: usize) -> b::fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                guarded::<K>($fname, c, |inst| {
                    let values = slice_mut(inst, $fname, $what, values, n)?;
                    inst.$method(values)
                })
            }
        }
    };
}

state_output!(
    /// `fmi2GetDerivatives`.
    get_derivatives, "fmi2GetDerivatives", "derivatives", get_derivatives
);
state_output!(
    /// `fmi2GetContinuousStates`.
    get_continuous_states, "fmi2GetContinuousStates", "x", get_continuous_states
);
state_output!(
    /// `fmi2GetNominalsOfContinuousStates` (1 for every state).
    get_nominals_of_continuous_states,
    "fmi2GetNominalsOfContinuousStates",
    "x_nominal",
    get_nominals_of_continuous_states
);

/// `fmi2GetEventIndicators`: the FMU has none (numberOfEventIndicators = 0).
///
/// # Safety
/// As for `instance_mut`.
pub unsafe fn get_event_indicators<K: FmuModel>(c: b::fmi2Component, ni: usize) -> b::fmi2Status {
    const F: &str = "fmi2GetEventIndicators";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            inst.require_interface(F, InterfaceType::ModelExchange)?;
            if ni == 0 {
                return Ok(Fmi3Res::OK);
            }
            inst.log_error(format_args!(
                "{F}: {ni} event indicators asked for, the FMU has none (numberOfEventIndicators = 0)"
            ));
            Err(Fmi3Error::Error)
        })
    }
}

/// `fmi2NewDiscreteStates`.
///
/// # Safety
/// As for `instance_mut`; `info` is NULL or valid for a write.
pub unsafe fn new_discrete_states<K: FmuModel>(c: b::fmi2Component, info: *mut b::fmi2EventInfo) -> b::fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let info = out(inst, F, "fmi2eventInfo", info)?;
            inst.new_discrete_states(info)
        })
    }
}

/// `fmi2CompletedIntegratorStep`: no event, no termination.
///
/// # Safety
/// As for `instance_mut`; the outputs are NULL or valid for writes.
pub unsafe fn completed_integrator_step<K: FmuModel>(
    c: b::fmi2Component,
    enter_event_mode: *mut b::fmi2Boolean,
    terminate_simulation: *mut b::fmi2Boolean,
) -> b::fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(F, c, |inst| {
            let enter = out(inst, F, "enterEventMode", enter_event_mode)?;
            let terminate = out(inst, F, "terminateSimulation", terminate_simulation)?;
            inst.completed_integrator_step()?;
            *enter = 0;
            *terminate = 0;
            Ok(Fmi3Res::OK)
        })
    }
}
