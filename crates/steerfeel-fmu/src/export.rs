//! The FMI 3.0 C API of a steering FMU: [`export_fmi3!`](crate::export_fmi3) defines every
//! `fmi3*` function of `fmi3Functions.h` (signatures checked against the standard's function
//! types at compile time) and each calls one of the functions here.
//!
//! Most delegate to fmi-export 0.3.0; this layer is written instead of its `export_fmu!` because:
//!
//! * fmi-export leaves FMU state get/set/serialization, directional and adjoint derivatives,
//!   clocks, configuration mode, `fmi3EvaluateDiscreteStates` and scheduled execution as
//!   `todo!()`, and a panic in an `extern "C"` function aborts the importer's process: the FMU
//!   states ([`crate::snapshot`]) and both derivatives (the models' analytic Jacobian) are
//!   implemented here; the rest return `fmi3Error` with a logged message, and
//!   modelDescription.xml declares them absent;
//! * its logger passes NULL as the importer's `instanceEnvironment` (an importer that reads its
//!   own pointer back would crash), and logs errors only when `loggingOn`: the instantiation here
//!   passes the importer's pointer and keeps `logStatusError` on;
//! * some of its exported functions have the Rust ABI, not C's;
//! * every call runs under `catch_unwind` (no panic crosses the C boundary) and every array
//!   argument is checked (NULL with a length 0 is allowed, as FMI allows it).

use std::ffi::{c_char, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr::NonNull;

use fmi::fmi3::{binding as b, CoSimulation, Common, Fmi3Error, Fmi3Res, Fmi3Status, GetSet, ModelExchange};
use fmi::InterfaceType;
use fmi_export::fmi3::{
    BasicContext, Context, Fmi3CoSimulation, Fmi3Common, Fmi3ModelExchange, Model, ModelInstance, ModelLoggingCategory,
    ModelState,
};

use crate::model::{FmuModel, LogCategory};
use crate::snapshot::{c_api, FmiVersion, Registry, SavedState};

/// The instance behind an `fmi3Instance` of this crate's FMUs.
pub type Instance<K> = ModelInstance<K, BasicContext<K>>;

const OK: b::fmi3Status = b::fmi3Status_fmi3OK;
const ERROR: b::fmi3Status = b::fmi3Status_fmi3Error;

fn status(result: Result<Fmi3Res, Fmi3Error>) -> b::fmi3Status {
    match result {
        Ok(res) => Fmi3Status::from(res).into(),
        Err(e) => Fmi3Status::from(e).into(),
    }
}

/// The importer's log callback with its `instanceEnvironment`.
#[derive(Clone, Copy)]
struct Logger {
    environment: b::fmi3InstanceEnvironment,
    callback: b::fmi3LogMessageCallback,
}

// SAFETY: the environment pointer is the importer's, handed back to its callback unchanged and
// never dereferenced here; FMI makes the importer responsible for calling an instance from one
// thread at a time.
unsafe impl Send for Logger {}
unsafe impl Sync for Logger {}

impl Logger {
    fn log(&self, raw_status: b::fmi3Status, category: &str, message: &str) {
        let (Ok(category), Ok(message)) = (CString::new(category), CString::new(message.replace('\0', " "))) else {
            return;
        };
        match self.callback {
            // SAFETY: the importer's callback, with its own environment and two C strings that
            // live for the call.
            Some(cb) => unsafe { cb(self.environment, raw_status, category.as_ptr(), message.as_ptr()) },
            None => eprintln!("{}: {}", category.to_string_lossy(), message.to_string_lossy()),
        }
    }
}

/// The string behind a C pointer, or `default` for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
unsafe fn string_or(p: b::fmi3String, default: &str) -> String {
    if p.is_null() {
        default.to_string()
    } else {
        // SAFETY: non-null and NUL-terminated by the caller's contract (FMI strings).
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// The instance, if the pointer is not NULL.
///
/// # Safety
/// `instance` is NULL or an instance this crate's instantiation made for `K` and not yet freed.
unsafe fn instance_mut<'a, K: FmuModel>(instance: b::fmi3Instance) -> Option<&'a mut Instance<K>> {
    // SAFETY: by the caller's contract the pointer came from `Box::into_raw` in `instantiate`.
    NonNull::new(instance.cast::<Instance<K>>()).map(|mut p| unsafe { p.as_mut() })
}

/// Logs `message` with status Error in `logStatusError` on the instance, if there is one.
fn log_error<K: FmuModel>(instance: Option<&Instance<K>>, message: std::fmt::Arguments<'_>) {
    match instance {
        Some(i) => i
            .context()
            .log(Fmi3Error::Error.into(), LogCategory::StatusError, message),
        None => eprintln!("{}: {message}", LogCategory::StatusError),
    }
}

/// Runs `f` on the instance under `catch_unwind`: a NULL instance or a panic is `fmi3Error`
/// (the panic is logged on the instance).
///
/// # Safety
/// As for [`instance_mut`].
unsafe fn guarded<K: FmuModel>(
    function: &str,
    instance: b::fmi3Instance,
    f: impl FnOnce(&mut Instance<K>) -> b::fmi3Status,
) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance_mut::<K>(instance) }) else {
        eprintln!("{function}: the instance is NULL");
        return ERROR;
    };
    match catch_unwind(AssertUnwindSafe(|| f(inst))) {
        Ok(s) => s,
        Err(payload) => {
            let why = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            // SAFETY: as above; the closure that held the borrow has unwound.
            let inst = unsafe { instance_mut::<K>(instance) };
            log_error::<K>(
                inst.map(|i| &*i),
                format_args!("{function}: internal error ({why}); reset or free the instance"),
            );
            ERROR
        }
    }
}

/// Runs `f` (which calls fmi-export's C-level functions) under `catch_unwind`.
fn caught(function: &str, f: impl FnOnce() -> b::fmi3Status) -> b::fmi3Status {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|_| {
        eprintln!("{function}: internal error (a panic, caught)");
        ERROR
    })
}

/// `p` as a slice pointer for `n` elements: a dangling (never read) pointer for `n == 0`, since
/// FMI allows NULL there and Rust slices do not; `None` for NULL with `n > 0`.
fn array<T>(p: *const T, n: usize) -> Option<*const T> {
    match (n, p.is_null()) {
        (0, _) => Some(NonNull::<T>::dangling().as_ptr()),
        (_, true) => None,
        _ => Some(p),
    }
}

fn array_mut<T>(p: *mut T, n: usize) -> Option<*mut T> {
    array(p.cast_const(), n).map(<*const T>::cast_mut)
}

/// `fmi3GetVersion`.
pub fn get_version() -> *const c_char {
    b::fmi3Version.as_ptr().cast()
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateCoSimulation`.
///
/// # Safety
/// The string arguments are NULL or NUL-terminated; `log_message` is NULL or a valid callback.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<K: FmuModel>(
    interface: InterfaceType,
    instance_name: b::fmi3String,
    instantiation_token: b::fmi3String,
    resource_path: b::fmi3String,
    logging_on: bool,
    early_return_allowed: bool,
    environment: b::fmi3InstanceEnvironment,
    log_message: b::fmi3LogMessageCallback,
) -> b::fmi3Instance {
    let logger = Logger {
        environment,
        callback: log_message,
    };
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract.
        let (name, token, resources) = unsafe {
            (
                string_or(instance_name, "steerfeel"),
                string_or(instantiation_token, ""),
                string_or(resource_path, ""),
            )
        };
        let error = |message: String| {
            logger.log(ERROR, LogCategory::StatusError.name(), &format!("{name}: {message}"));
            std::ptr::null_mut()
        };
        if token != K::TOKEN {
            return error(format!(
                "instantiation token `{token}` is not this FMU's `{}`: the modelDescription.xml belongs to another build",
                K::TOKEN
            ));
        }
        if interface == InterfaceType::ModelExchange && !K::SUPPORTS_MODEL_EXCHANGE {
            return error(format!(
                "the {} FMU is co-simulation only (its controllers are sampled): fmi3InstantiateCoSimulation",
                K::SUBJECT
            ));
        }
        let log = move |status: Fmi3Status, category: &str, args: std::fmt::Arguments<'_>| {
            let raw: b::fmi3Status = status.into();
            // logStatusError carries only what is not OK (fmi-export logs its own progress in
            // the default category); everything else was switched on by the importer.
            if raw == OK && category == LogCategory::StatusError.name() {
                return;
            }
            logger.log(raw, category, &args.to_string());
        };
        let mut context = BasicContext::new(
            logging_on,
            Box::new(log),
            PathBuf::from(resources),
            early_return_allowed,
            None,
        );
        context.set_logging(LogCategory::error_category(), true);
        match Instance::<K>::new(name.clone(), &token, context, interface) {
            Ok(instance) => Box::into_raw(Box::new(instance)).cast(),
            Err(_) => error("instantiation failed".to_string()),
        }
    }));
    made.unwrap_or_else(|_| {
        logger.log(
            ERROR,
            LogCategory::StatusError.name(),
            "instantiation: internal error (a panic, caught)",
        );
        std::ptr::null_mut()
    })
}

/// `fmi3InstantiateScheduledExecution`: not supported (modelDescription.xml has no
/// `ScheduledExecution`).
pub fn instantiate_scheduled_execution(
    environment: b::fmi3InstanceEnvironment,
    log_message: b::fmi3LogMessageCallback,
) -> b::fmi3Instance {
    let logger = Logger {
        environment,
        callback: log_message,
    };
    logger.log(
        ERROR,
        LogCategory::StatusError.name(),
        "this FMU does not support Scheduled Execution",
    );
    std::ptr::null_mut()
}

/// `fmi3FreeInstance`.
///
/// # Safety
/// As for [`instance_mut`]; the instance is not used afterwards.
pub unsafe fn free_instance<K: FmuModel>(instance: b::fmi3Instance) {
    if instance.is_null() {
        return;
    }
    // SAFETY: made by `Box::into_raw` in `instantiate` for `K`.
    let boxed = unsafe { Box::from_raw(instance.cast::<Instance<K>>()) };
    if catch_unwind(AssertUnwindSafe(move || drop(boxed))).is_err() {
        eprintln!("fmi3FreeInstance: internal error (a panic, caught)");
    }
}

/// `fmi3SetDebugLogging`: `nCategories = 0` means every category, as FMI says.
///
/// # Safety
/// As for [`instance_mut`]; `categories` holds `n_categories` strings.
pub unsafe fn set_debug_logging<K: FmuModel>(
    instance: b::fmi3Instance,
    logging_on: bool,
    n_categories: usize,
    categories: *const b::fmi3String,
) -> b::fmi3Status {
    let Some(categories) = array(categories, n_categories) else {
        return ERROR;
    };
    // SAFETY: non-null (or dangling for 0) with n elements by the caller's contract.
    let names: Vec<String> = unsafe { std::slice::from_raw_parts(categories, n_categories) }
        .iter()
        .map(|&c| unsafe { string_or(c, "") })
        .collect();
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi3SetDebugLogging", instance, |inst| {
            let names: Vec<&str> = if names.is_empty() {
                LogCategory::all_categories().map(LogCategory::name).collect()
            } else {
                names.iter().map(String::as_str).collect()
            };
            status(inst.set_debug_logging(logging_on, &names))
        })
    }
}

/// A function this FMU does not have: `fmi3Error`, and the reason in the log.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn unsupported<K: FmuModel>(instance: b::fmi3Instance, function: &str, reason: &str) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(function, instance, |inst| {
            log_error::<K>(Some(inst), format_args!("{function} is not supported: {reason}"));
            ERROR
        })
    }
}

/// The fields of fmi-export 0.3.0's `ModelInstance`, in its order. That struct is `#[repr(C)]`
/// (fmi-export reads its first field through the C pointer) but keeps its mode and model
/// private, and FMI's FMU-state functions must copy both and set both back. This mirror has the
/// same `#[repr(C)]` layout by construction (the same field types in the same order; the
/// dependency is pinned to `=0.3.0` in Cargo.toml and the sizes and alignments are asserted at
/// compile time); it is the only place that reaches inside fmi-export's instance.
#[repr(C)]
struct InstanceFields<K: FmuModel> {
    _instance_type: InterfaceType,
    _instance_name: String,
    context: BasicContext<K>,
    mode: ModelState,
    is_dirty_values: bool,
    model: K,
}

/// The instance's mode and model, mutably (see [`InstanceFields`]).
fn fields<K: FmuModel>(inst: &mut Instance<K>) -> &mut InstanceFields<K> {
    const {
        assert!(std::mem::size_of::<InstanceFields<K>>() == std::mem::size_of::<Instance<K>>());
        assert!(std::mem::align_of::<InstanceFields<K>>() == std::mem::align_of::<Instance<K>>());
    }
    // SAFETY: both types are #[repr(C)] with the same fields in the same order (asserted sizes
    // and alignments above), so the mirror's fields are the instance's.
    unsafe { &mut *(inst as *mut Instance<K>).cast::<InstanceFields<K>>() }
}

/// FMI 3.0's mode as a number, for a saved state.
fn mode_code(mode: &ModelState) -> u32 {
    match mode {
        ModelState::StartAndEnd => 0,
        ModelState::ConfigurationMode => 1,
        ModelState::Instantiated => 2,
        ModelState::InitializationMode => 3,
        ModelState::EventMode => 4,
        ModelState::ContinuousTimeMode => 5,
        ModelState::StepMode => 6,
        ModelState::ClockActivationMode => 7,
        ModelState::StepDiscarded => 8,
        ModelState::ReconfigurationMode => 9,
        ModelState::IntermediateUpdateMode => 10,
        ModelState::Terminated => 11,
    }
}

/// The mode [`mode_code`] numbered.
fn mode_from(code: u32) -> Option<ModelState> {
    Some(match code {
        0 => ModelState::StartAndEnd,
        1 => ModelState::ConfigurationMode,
        2 => ModelState::Instantiated,
        3 => ModelState::InitializationMode,
        4 => ModelState::EventMode,
        5 => ModelState::ContinuousTimeMode,
        6 => ModelState::StepMode,
        7 => ModelState::ClockActivationMode,
        8 => ModelState::StepDiscarded,
        9 => ModelState::ReconfigurationMode,
        10 => ModelState::IntermediateUpdateMode,
        11 => ModelState::Terminated,
        _ => return None,
    })
}

/// The interface as a number, for a saved state.
fn interface_code(interface: InterfaceType) -> u32 {
    match interface {
        InterfaceType::ModelExchange => 0,
        InterfaceType::CoSimulation => 1,
        InterfaceType::ScheduledExecution => 2,
    }
}

fn interface_name(code: u32) -> &'static str {
    match code {
        0 => "model exchange",
        1 => "co-simulation",
        _ => "scheduled execution",
    }
}

/// A copy of the instance's state (model, mode, interface, time).
fn save<K: FmuModel>(inst: &mut Instance<K>) -> SavedState<K> {
    let interface = interface_code(inst.instance_type());
    let time = inst.context().time();
    let f = fields(inst);
    SavedState {
        fmu: f.model.clone(),
        mode: mode_code(&f.mode),
        interface,
        time,
        version: FmiVersion::V3,
    }
}

/// Checks that `saved` can be this instance's state: its interface, a mode of FMI 3.0.
fn check_restorable<K: FmuModel>(inst: &Instance<K>, saved: &SavedState<K>) -> Result<ModelState, String> {
    let own = interface_code(inst.instance_type());
    if saved.interface != own {
        return Err(format!(
            "a state of a {} instance, this instance is {}",
            interface_name(saved.interface),
            interface_name(own)
        ));
    }
    mode_from(saved.mode).ok_or_else(|| format!("a state in mode {}, which FMI 3.0 does not have", saved.mode))
}

/// `f` with the instance, its failure logged and returned as `fmi3Error`.
///
/// # Safety
/// As for [`instance_mut`].
unsafe fn checked<K: FmuModel>(
    function: &'static str,
    instance: b::fmi3Instance,
    f: impl FnOnce(&mut Instance<K>) -> Result<(), String>,
) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>(function, instance, |inst| match f(inst) {
            Ok(()) => OK,
            Err(why) => {
                log_error::<K>(Some(inst), format_args!("{function}: {why}"));
                ERROR
            }
        })
    }
}

/// `fmi3GetFMUState`: a copy of the state, into a new state (`*state` NULL) or over one this
/// FMU made.
///
/// # Safety
/// As for [`instance_mut`]; `state` is NULL or points to a state pointer.
pub unsafe fn get_fmu_state<K: FmuModel>(instance: b::fmi3Instance, state: *mut b::fmi3FMUState) -> b::fmi3Status {
    // SAFETY: forwarded contract; `state` checked for NULL before it is read.
    unsafe { checked::<K>("fmi3GetFMUState", instance, |inst| c_api::store(state, save(inst))) }
}

/// `fmi3SetFMUState`: the instance becomes the saved state (model, mode, time).
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn set_fmu_state<K: FmuModel>(instance: b::fmi3Instance, state: b::fmi3FMUState) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi3SetFMUState", instance, |inst| {
            let saved = Registry::get::<K>(state)?.clone();
            let mode = check_restorable(inst, &saved)?;
            let f = fields(inst);
            f.model = saved.fmu;
            f.mode = mode;
            f.is_dirty_values = true;
            f.context.set_time(saved.time);
            Ok(())
        })
    }
}

/// `fmi3FreeFMUState`: a NULL state is ignored (FMI); `*state` is NULL afterwards.
///
/// # Safety
/// As for [`instance_mut`]; `state` is NULL or points to a state pointer.
pub unsafe fn free_fmu_state<K: FmuModel>(instance: b::fmi3Instance, state: *mut b::fmi3FMUState) -> b::fmi3Status {
    // FMI: freeing NULL is nothing to do, with or without an instance.
    // SAFETY: checked for NULL before it is read.
    if state.is_null() || unsafe { (*state).is_null() } {
        return OK;
    }
    // SAFETY: forwarded contract.
    unsafe { checked::<K>("fmi3FreeFMUState", instance, |_| c_api::free::<K>(state)) }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// As for [`instance_mut`]; `size` is NULL or valid.
pub unsafe fn serialized_fmu_state_size<K: FmuModel>(
    instance: b::fmi3Instance,
    state: b::fmi3FMUState,
    size: *mut usize,
) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi3SerializedFMUStateSize", instance, |_| {
            c_api::serialized_size::<K>(state, size)
        })
    }
}

/// `fmi3SerializeFMUState`: the state's bytes into the importer's buffer of `size` bytes.
///
/// # Safety
/// As for [`instance_mut`]; `bytes` is NULL or holds `size` bytes.
pub unsafe fn serialize_fmu_state<K: FmuModel>(
    instance: b::fmi3Instance,
    state: b::fmi3FMUState,
    bytes: *mut b::fmi3Byte,
    size: usize,
) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi3SerializeFMUState", instance, |_| {
            c_api::serialize::<K>(state, bytes, size, "fmi3SerializedFMUStateSize")
        })
    }
}

/// `fmi3DeserializeFMUState`: a state from bytes, checked (see [`SavedState::deserialize`]),
/// into a new state (`*state` NULL) or over one this FMU made.
///
/// # Safety
/// As for [`instance_mut`]; `bytes` is NULL or holds `size` bytes; `state` is NULL or valid.
pub unsafe fn deserialize_fmu_state<K: FmuModel>(
    instance: b::fmi3Instance,
    bytes: *const b::fmi3Byte,
    size: usize,
    state: *mut b::fmi3FMUState,
) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        checked::<K>("fmi3DeserializeFMUState", instance, |inst| {
            c_api::deserialize::<K>(bytes, size, FmiVersion::V3, state, |saved| {
                check_restorable(inst, saved).map(drop)
            })
        })
    }
}

/// Which of FMI's two derivative functions.
#[derive(Clone, Copy)]
pub enum Derivative {
    /// `fmi3GetDirectionalDerivative`: `sensitivity = J seed`.
    Directional,
    /// `fmi3GetAdjointDerivative`: `sensitivity = seed^T J`.
    Adjoint,
}

/// `fmi3GetDirectionalDerivative` and `fmi3GetAdjointDerivative`: the partial derivatives of
/// [`SteeringFmu::partial_derivatives`] (the model's analytic Jacobian) times the seed.
///
/// # Safety
/// As for [`instance_mut`]; each array is NULL or holds its count of elements.
#[allow(clippy::too_many_arguments)]
pub unsafe fn derivative<K: FmuModel>(
    which: Derivative,
    instance: b::fmi3Instance,
    unknowns: *const b::fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const b::fmi3ValueReference,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> b::fmi3Status {
    let function = match which {
        Derivative::Directional => "fmi3GetDirectionalDerivative",
        Derivative::Adjoint => "fmi3GetAdjointDerivative",
    };
    // SAFETY: forwarded contract; every array checked for NULL with a non-zero count.
    unsafe {
        checked::<K>(function, instance, |inst| {
            let (Some(u), Some(k), Some(s), Some(out)) = (
                array(unknowns, n_unknowns),
                array(knowns, n_knowns),
                array(seed, n_seed),
                array_mut(sensitivity, n_sensitivity),
            ) else {
                return Err("an array argument is NULL with a non-zero count".into());
            };
            let (u, k, s, out) = (
                std::slice::from_raw_parts(u, n_unknowns),
                std::slice::from_raw_parts(k, n_knowns),
                std::slice::from_raw_parts(s, n_seed),
                std::slice::from_raw_parts_mut(out, n_sensitivity),
            );
            if let Some(bad) = s.iter().find(|v| !v.is_finite()) {
                return Err(format!("a seed value is {bad}: expected finite numbers"));
            }
            let model = &fields(inst).model;
            match which {
                Derivative::Directional => model.directional_derivative(u, k, s, out),
                Derivative::Adjoint => model.adjoint_derivative(u, k, s, out),
            }
        })
    }
}

/// Why the clock functions fail.
pub const NO_CLOCKS: &str = "the FMU has no clocks";
/// Why the configuration-mode functions fail.
pub const NO_STRUCTURAL_PARAMETERS: &str = "the FMU has no structural parameters";

/// Runs one of fmi-export's functions on a live instance.
macro_rules! delegate {
    ($function:literal, $instance:expr, $call:expr) => {{
        if $instance.is_null() {
            eprintln!(concat!($function, ": the instance is NULL"));
            return ERROR;
        }
        caught($function, || unsafe { $call })
    }};
}

/// `fmi3EnterInitializationMode`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn enter_initialization_mode<K: FmuModel>(
    instance: b::fmi3Instance,
    tolerance_defined: bool,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: bool,
    stop_time: f64,
) -> b::fmi3Status {
    delegate!(
        "fmi3EnterInitializationMode",
        instance,
        <K as Fmi3Common>::fmi3_enter_initialization_mode(
            instance,
            tolerance_defined,
            tolerance,
            start_time,
            stop_time_defined,
            stop_time
        )
    )
}

/// `fmi3ExitInitializationMode`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn exit_initialization_mode<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    delegate!(
        "fmi3ExitInitializationMode",
        instance,
        <K as Fmi3Common>::fmi3_exit_initialization_mode(instance)
    )
}

/// `fmi3EnterEventMode`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn enter_event_mode<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    delegate!(
        "fmi3EnterEventMode",
        instance,
        <K as Fmi3Common>::fmi3_enter_event_mode(instance)
    )
}

/// `fmi3Terminate`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn terminate<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    delegate!("fmi3Terminate", instance, <K as Fmi3Common>::fmi3_terminate(instance))
}

/// `fmi3Reset`: back to the start values (the model at rest, the schema's parameters).
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn reset<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    delegate!("fmi3Reset", instance, <K as Fmi3Common>::fmi3_reset(instance))
}

/// Defines the get and set functions of one FMI type on fmi-export's `GetSet` of the instance.
macro_rules! get_set {
    ($get:ident, $set:ident, $ty:ty, $fname_get:literal, $fname_set:literal) => {
        #[doc = concat!("`", $fname_get, "`.\n\n# Safety\nAs for `instance_mut`; the arrays hold their lengths.")]
        pub unsafe fn $get<K: FmuModel>(
            instance: b::fmi3Instance,
            vrs: *const b::fmi3ValueReference,
            n_vrs: usize,
            values: *mut $ty,
            n_values: usize,
        ) -> b::fmi3Status {
            let (Some(vrs), Some(values)) = (array(vrs, n_vrs), array_mut(values, n_values)) else {
                return ERROR;
            };
            // SAFETY: forwarded contract.
            unsafe {
                guarded::<K>($fname_get, instance, |inst| {
                    if n_values < n_vrs {
                        log_error::<K>(
                            Some(inst),
                            format_args!(
                                concat!($fname_get, ": {} values for {} value references"),
                                n_values, n_vrs
                            ),
                        );
                        return ERROR;
                    }
                    let vrs = std::slice::from_raw_parts(vrs, n_vrs);
                    let values = std::slice::from_raw_parts_mut(values, n_values);
                    status(inst.$get(vrs, values))
                })
            }
        }

        #[doc = concat!("`", $fname_set, "`.\n\n# Safety\nAs for `instance_mut`; the arrays hold their lengths.")]
        pub unsafe fn $set<K: FmuModel>(
            instance: b::fmi3Instance,
            vrs: *const b::fmi3ValueReference,
            n_vrs: usize,
            values: *const $ty,
            n_values: usize,
        ) -> b::fmi3Status {
            let (Some(vrs), Some(values)) = (array(vrs, n_vrs), array(values, n_values)) else {
                return ERROR;
            };
            // SAFETY: forwarded contract.
            unsafe {
                guarded::<K>($fname_set, instance, |inst| {
                    if n_values < n_vrs {
                        log_error::<K>(
                            Some(inst),
                            format_args!(
                                concat!($fname_set, ": {} values for {} value references"),
                                n_values, n_vrs
                            ),
                        );
                        return ERROR;
                    }
                    let vrs = std::slice::from_raw_parts(vrs, n_vrs);
                    let values = std::slice::from_raw_parts(values, n_values);
                    status(inst.$set(vrs, values))
                })
            }
        }
    };
}

get_set!(get_float64, set_float64, f64, "fmi3GetFloat64", "fmi3SetFloat64");
get_set!(get_float32, set_float32, f32, "fmi3GetFloat32", "fmi3SetFloat32");
get_set!(get_int64, set_int64, i64, "fmi3GetInt64", "fmi3SetInt64");
get_set!(get_int32, set_int32, i32, "fmi3GetInt32", "fmi3SetInt32");
get_set!(get_int16, set_int16, i16, "fmi3GetInt16", "fmi3SetInt16");
get_set!(get_int8, set_int8, i8, "fmi3GetInt8", "fmi3SetInt8");
get_set!(get_uint64, set_uint64, u64, "fmi3GetUInt64", "fmi3SetUInt64");
get_set!(get_uint32, set_uint32, u32, "fmi3GetUInt32", "fmi3SetUInt32");
get_set!(get_uint16, set_uint16, u16, "fmi3GetUInt16", "fmi3SetUInt16");
get_set!(get_uint8, set_uint8, u8, "fmi3GetUInt8", "fmi3SetUInt8");
get_set!(get_boolean, set_boolean, bool, "fmi3GetBoolean", "fmi3SetBoolean");

/// `fmi3GetString`, `fmi3SetString`, `fmi3GetBinary`, `fmi3SetBinary`, `fmi3GetClock`,
/// `fmi3SetClock`: the FMU has no variables of these types.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn no_variables_of_type<K: FmuModel>(
    instance: b::fmi3Instance,
    function: &str,
    n_vrs: usize,
) -> b::fmi3Status {
    if n_vrs == 0 {
        return OK;
    }
    // SAFETY: forwarded contract.
    unsafe {
        unsupported::<K>(
            instance,
            function,
            "the FMU has no variables of this type (only Float64 and Int32)",
        )
    }
}

/// `fmi3UpdateDiscreteStates`.
///
/// # Safety
/// As for [`instance_mut`]; every output pointer is valid.
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<K: FmuModel>(
    instance: b::fmi3Instance,
    discrete_states_need_update: *mut bool,
    terminate_simulation: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_time_defined: *mut bool,
    next_event_time: *mut f64,
) -> b::fmi3Status {
    let outputs = [
        discrete_states_need_update,
        terminate_simulation,
        nominals_changed,
        values_changed,
        next_event_time_defined,
    ];
    if outputs.iter().any(|p| p.is_null()) || next_event_time.is_null() {
        eprintln!("fmi3UpdateDiscreteStates: an output argument is NULL");
        return ERROR;
    }
    delegate!(
        "fmi3UpdateDiscreteStates",
        instance,
        <K as Fmi3Common>::fmi3_update_discrete_states(
            instance,
            discrete_states_need_update,
            terminate_simulation,
            nominals_changed,
            values_changed,
            next_event_time_defined,
            next_event_time
        )
    )
}

/// `fmi3EnterContinuousTimeMode`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn enter_continuous_time_mode<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi3EnterContinuousTimeMode", instance, |inst| {
            status(inst.enter_continuous_time_mode())
        })
    }
}

/// `fmi3CompletedIntegratorStep`.
///
/// # Safety
/// As for [`instance_mut`]; the output pointers are valid.
pub unsafe fn completed_integrator_step<K: FmuModel>(
    instance: b::fmi3Instance,
    no_set_fmu_state_prior: bool,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> b::fmi3Status {
    if enter_event_mode.is_null() || terminate_simulation.is_null() {
        return ERROR;
    }
    // SAFETY: forwarded contract; the outputs are non-null.
    unsafe {
        guarded::<K>("fmi3CompletedIntegratorStep", instance, |inst| {
            status(inst.completed_integrator_step(
                no_set_fmu_state_prior,
                &mut *enter_event_mode,
                &mut *terminate_simulation,
            ))
        })
    }
}

/// `fmi3SetTime`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn set_time<K: FmuModel>(instance: b::fmi3Instance, time: f64) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi3SetTime", instance, |inst| {
            if !time.is_finite() {
                log_error::<K>(Some(inst), format_args!("fmi3SetTime({time}): expected a finite time"));
                return ERROR;
            }
            status(ModelExchange::set_time(inst, time))
        })
    }
}

/// Defines a function that passes one state-sized array to the instance.
macro_rules! state_array {
    ($(#[$doc:meta])* $name:ident, $fname:literal, $ptr:ty, $make:ident, $call:ident, $what:literal) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for [`instance_mut`]; the array holds its length.
        pub unsafe fn $name<K: FmuModel>(instance: b::fmi3Instance, values: $ptr, n: usize) -> b::fmi3Status {
            let Some(values) = array(values as *const f64, n) else {
                return ERROR;
            };
            // SAFETY: forwarded contract.
            unsafe {
                guarded::<K>($fname, instance, |inst| {
                    if n != K::STATES {
                        log_error::<K>(
                            Some(inst),
                            format_args!(concat!($fname, ": {} ", $what, " given, the model has {} states"), n, K::STATES),
                        );
                        return ERROR;
                    }
                    let values = std::slice::$make(values.cast_mut(), n);
                    status(inst.$call(values))
                })
            }
        }
    };
}

state_array!(
    /// `fmi3SetContinuousStates`.
    set_continuous_states, "fmi3SetContinuousStates", *const f64, from_raw_parts, set_continuous_states, "states"
);
state_array!(
    /// `fmi3GetContinuousStates`.
    get_continuous_states, "fmi3GetContinuousStates", *mut f64, from_raw_parts_mut, get_continuous_states, "states"
);
state_array!(
    /// `fmi3GetContinuousStateDerivatives`.
    get_continuous_state_derivatives,
    "fmi3GetContinuousStateDerivatives",
    *mut f64,
    from_raw_parts_mut,
    get_continuous_state_derivatives,
    "derivatives"
);
state_array!(
    /// `fmi3GetNominalsOfContinuousStates` (1 for every state).
    get_nominals_of_continuous_states,
    "fmi3GetNominalsOfContinuousStates",
    *mut f64,
    from_raw_parts_mut,
    get_nominals_of_continuous_states,
    "nominals"
);

/// `fmi3GetEventIndicators`: the FMU has none.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn get_event_indicators<K: FmuModel>(instance: b::fmi3Instance, n: usize) -> b::fmi3Status {
    if n == 0 && !instance.is_null() {
        return OK;
    }
    // SAFETY: forwarded contract.
    unsafe { unsupported::<K>(instance, "fmi3GetEventIndicators", "the FMU has no event indicators") }
}

/// `fmi3GetNumberOfEventIndicators` and `fmi3GetNumberOfContinuousStates`.
///
/// # Safety
/// As for [`instance_mut`]; `n` is valid.
pub unsafe fn get_number<K: FmuModel>(instance: b::fmi3Instance, n: *mut usize, value: usize) -> b::fmi3Status {
    if instance.is_null() || n.is_null() {
        return ERROR;
    }
    // SAFETY: non-null by the check, valid by the caller's contract.
    unsafe { *n = value };
    OK
}

/// `fmi3EnterStepMode`.
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn enter_step_mode<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    delegate!(
        "fmi3EnterStepMode",
        instance,
        <K as Fmi3CoSimulation>::fmi3_enter_step_mode(instance)
    )
}

/// `fmi3DoStep`: steerfeel's solver from `currentCommunicationPoint` over
/// `communicationStepSize`, the inputs held.
///
/// # Safety
/// As for [`instance_mut`]; the output pointers are NULL or valid.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<K: FmuModel>(
    instance: b::fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    no_set_fmu_state_prior_to_current_point: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        guarded::<K>("fmi3DoStep", instance, |inst| {
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, current_communication_point);
            let result = CoSimulation::do_step(
                inst,
                current_communication_point,
                communication_step_size,
                no_set_fmu_state_prior_to_current_point,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            if result.is_err() {
                // The FMU stays where it was: the last successful time is the step's start.
                last = inst.context().time();
            }
            for (p, v) in [
                (event_handling_needed, event),
                (terminate_simulation, terminate),
                (early_return, early),
            ] {
                if !p.is_null() {
                    *p = v;
                }
            }
            if !last_successful_time.is_null() {
                *last_successful_time = last;
            }
            status(result)
        })
    }
}

/// `fmi3GetOutputDerivatives`: not supported (maxOutputDerivativeOrder = 0).
///
/// # Safety
/// As for [`instance_mut`].
pub unsafe fn get_output_derivatives<K: FmuModel>(instance: b::fmi3Instance) -> b::fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        unsupported::<K>(
            instance,
            "fmi3GetOutputDerivatives",
            "the FMU provides no output derivatives (maxOutputDerivativeOrder = 0)",
        )
    }
}

/// Makes sure the traits fmi-export's functions need are implemented for every model.
pub fn assert_fmu<K>()
where
    K: FmuModel + Fmi3Common + Fmi3ModelExchange + Fmi3CoSimulation + Model,
    Instance<K>: ModelExchange + CoSimulation + GetSet + Common,
{
}
