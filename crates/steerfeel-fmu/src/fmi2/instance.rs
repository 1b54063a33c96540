//! The FMI 2.0 instance behind an `fmi2Component`: the model ([`SteeringFmu`], the same one the
//! FMI 3.0 FMU runs), the mode as FMI 2.0 defines its state machines (model exchange: section
//! 3.2.3 of the standard; co-simulation: 4.2.4), the importer's logger with its
//! `componentEnvironment`, and the time.
//!
//! [`Context2`] implements fmi-export's `Context<K>`, so that `SteeringFmu`'s
//! get/set checks, `do_step` and derivatives run unchanged: their `Fmi3Error`/`Fmi3Res` become
//! `fmi2Status` here, and the FMI 3.0 function names in their messages are given their FMI 2.0
//! counterparts (`fmi3GetFloat64` is `fmi2GetReal`, an `Int32` an `Integer`).

use std::ffi::CString;
use std::marker::PhantomData;
use std::path::PathBuf;

use fmi::fmi2::binding as b2;
use fmi::fmi3::{binding as b3, Fmi3Error, Fmi3Res, Fmi3Status};
use fmi::InterfaceType;
use fmi_export::fmi3::{Context, ModelLoggingCategory, ModelState};

use crate::log::LogCategory;
use crate::model::FmuModel;
use crate::snapshot::{FmiVersion, SavedState};
use crate::variables::Layout;

/// What a call returns before it becomes an `fmi2Status`: fmi-export's result types, so that the
/// model's own results pass through unchanged.
pub type CallResult = Result<Fmi3Res, Fmi3Error>;

/// The `fmi2Status` of a result (OK, Warning, Discard, Error, Fatal).
pub fn status(result: CallResult) -> b2::fmi2Status {
    match result {
        Ok(Fmi3Res::OK) => b2::fmi2Status_fmi2OK,
        Ok(Fmi3Res::Warning) => b2::fmi2Status_fmi2Warning,
        Err(Fmi3Error::Discard) => b2::fmi2Status_fmi2Discard,
        Err(Fmi3Error::Error) => b2::fmi2Status_fmi2Error,
        Err(Fmi3Error::Fatal) => b2::fmi2Status_fmi2Fatal,
    }
}

/// The `fmi2Status` of an FMI 3.0 status as the model logs it.
fn status_of(status: Fmi3Status) -> b2::fmi2Status {
    let raw: b3::fmi3Status = status.into();
    match raw {
        b3::fmi3Status_fmi3OK => b2::fmi2Status_fmi2OK,
        b3::fmi3Status_fmi3Warning => b2::fmi2Status_fmi2Warning,
        b3::fmi3Status_fmi3Discard => b2::fmi2Status_fmi2Discard,
        b3::fmi3Status_fmi3Fatal => b2::fmi2Status_fmi2Fatal,
        _ => b2::fmi2Status_fmi2Error,
    }
}

/// The FMI 3.0 names in the model's messages and their FMI 2.0 counterparts, functions first
/// (their names contain the type names).
const RENAMED: &[(&str, &str)] = &[
    ("fmi3GetFloat64", "fmi2GetReal"),
    ("fmi3SetFloat64", "fmi2SetReal"),
    ("fmi3GetInt32", "fmi2GetInteger"),
    ("fmi3SetInt32", "fmi2SetInteger"),
    ("fmi3DoStep", "fmi2DoStep"),
    ("fmi3EnterInitializationMode", "fmi2EnterInitializationMode"),
    ("fmi3ExitInitializationMode", "fmi2ExitInitializationMode"),
    ("fmi3SetContinuousStates", "fmi2SetContinuousStates"),
    ("fmi3GetContinuousStateDerivatives", "fmi2GetDerivatives"),
    ("fmi3SetTime", "fmi2SetTime"),
    ("fmi3GetFMUState", "fmi2GetFMUstate"),
    ("fmi3SetFMUState", "fmi2SetFMUstate"),
    ("fmi3", "fmi2"),
    ("an Int32", "an Integer"),
    ("Int32", "Integer"),
    ("a Float64", "a Real"),
    ("Float64", "Real"),
];

/// `message` with the FMI 3.0 names replaced by FMI 2.0's.
pub fn in_fmi2_terms(message: &str) -> String {
    let mut text = message.to_string();
    for (from, to) in RENAMED {
        if text.contains(from) {
            text = text.replace(from, to);
        }
    }
    text
}

/// The importer's `fmi2CallbackLogger` with its `componentEnvironment` and the instance name it
/// is called with.
#[derive(Debug)]
pub struct Logger2 {
    callback: b2::fmi2CallbackLogger,
    environment: b2::fmi2ComponentEnvironment,
    instance_name: CString,
}

// SAFETY: the environment pointer is the importer's, handed back to its callback unchanged and
// never dereferenced here; FMI 2.0 makes the importer responsible for calling an instance from
// one thread at a time.
unsafe impl Send for Logger2 {}
unsafe impl Sync for Logger2 {}

impl Logger2 {
    /// A logger for `instance_name` (NUL characters become spaces).
    pub fn new(
        callback: b2::fmi2CallbackLogger,
        environment: b2::fmi2ComponentEnvironment,
        instance_name: &str,
    ) -> Self {
        let instance_name = CString::new(instance_name.replace('\0', " ")).unwrap_or_default();
        Self {
            callback,
            environment,
            instance_name,
        }
    }

    /// Calls the importer's logger. It is variadic (a printf format and its arguments): the
    /// format is `"%s"` and the message its one argument, so a `%` in the message is printed as
    /// it is. Without a logger the message goes to stderr.
    pub fn log(&self, status: b2::fmi2Status, category: &str, message: &str) {
        let (Ok(category), Ok(message)) = (CString::new(category), CString::new(message.replace('\0', " "))) else {
            return;
        };
        match self.callback {
            // SAFETY: the importer's callback with its own environment; every string lives for
            // the call, and the format consumes exactly the one string argument given.
            Some(cb) => unsafe {
                cb(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            },
            None => eprintln!(
                "{} {}: {}",
                self.instance_name.to_string_lossy(),
                category.to_string_lossy(),
                message.to_string_lossy()
            ),
        }
    }
}

/// fmi-export's `Context` for an FMI 2.0 instance: the logger, the log categories switched on,
/// the resource location, the time and the stop time.
pub struct Context2<K: FmuModel> {
    logger: Logger2,
    /// Per [`LogCategory`], in `all_categories` order: is it on?
    logging: Vec<(LogCategory, bool)>,
    resource_path: PathBuf,
    time: f64,
    stop_time: Option<f64>,
    kind: PhantomData<K>,
}

impl<K: FmuModel> Context2<K> {
    /// A context logging through `logger`: `logStatusError` on whatever `logging_on` says (the
    /// reason for every status but OK is always given), the other categories as `logging_on`.
    pub fn new(logger: Logger2, logging_on: bool, resource_path: PathBuf) -> Self {
        let logging = LogCategory::all_categories()
            .map(|c| (c, logging_on || c == LogCategory::error_category()))
            .collect();
        Self {
            logger,
            logging,
            resource_path,
            time: 0.0,
            stop_time: None,
            kind: PhantomData,
        }
    }

    /// The importer's logger.
    pub fn logger(&self) -> &Logger2 {
        &self.logger
    }
}

impl<K: FmuModel> Context<K> for Context2<K> {
    fn logging_on(&self, category: LogCategory) -> bool {
        self.logging.iter().any(|&(c, on)| c == category && on)
    }

    fn set_logging(&mut self, category: LogCategory, enabled: bool) {
        for (c, on) in &mut self.logging {
            if *c == category {
                *on = enabled;
            }
        }
    }

    fn log(&self, status: Fmi3Status, category: LogCategory, args: std::fmt::Arguments<'_>) {
        if self.logging_on(category) {
            self.logger
                .log(status_of(status), category.name(), &in_fmi2_terms(&args.to_string()));
        }
    }

    fn resource_path(&self) -> &PathBuf {
        &self.resource_path
    }

    fn initialize(&mut self, start_time: f64, stop_time: Option<f64>) {
        self.time = start_time;
        self.stop_time = stop_time;
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn set_time(&mut self, time: f64) {
        self.time = time;
    }

    fn stop_time(&self) -> Option<f64> {
        self.stop_time
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }
}

/// The states of FMI 2.0's state machines that this FMU has (it never returns fmi2Pending or
/// fmi2Discard from fmi2DoStep, so co-simulation has no stepInProgress, stepFailed or
/// stepCanceled).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset: parameters and start values may be set.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Model exchange: Event Mode (after initialization, fmi2EnterEventMode).
    EventMode,
    /// Model exchange: Continuous-Time Mode (fmi2EnterContinuousTimeMode).
    ContinuousTimeMode,
    /// Co-simulation: stepComplete (after initialization and every fmi2DoStep).
    StepComplete,
    /// After fmi2Terminate.
    Terminated,
    /// After an internal failure (a panic, caught): only fmi2Reset, fmi2FreeInstance and reading
    /// values remain.
    Error,
}

impl Mode {
    /// The state's name as the standard writes it.
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Instantiated => "instantiated",
            Mode::InitializationMode => "Initialization Mode",
            Mode::EventMode => "Event Mode",
            Mode::ContinuousTimeMode => "Continuous-Time Mode",
            Mode::StepComplete => "stepComplete",
            Mode::Terminated => "terminated",
            Mode::Error => "error (after an internal failure: call fmi2Reset or fmi2FreeInstance)",
        }
    }

    /// Every mode, in [`Mode::code`] order.
    const ALL: [Mode; 7] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::EventMode,
        Mode::ContinuousTimeMode,
        Mode::StepComplete,
        Mode::Terminated,
        Mode::Error,
    ];

    /// The mode as a number, for a saved state (FMI 2.0's own numbering: a saved state records
    /// its FMI version, so an FMI 3.0 mode code never reaches [`Mode::from_code`]).
    pub fn code(self) -> u32 {
        Self::ALL.iter().position(|m| *m == self).unwrap_or(0) as u32
    }

    /// The mode numbered `code` by [`Mode::code`].
    pub fn from_code(code: u32) -> Option<Mode> {
        Self::ALL.get(code as usize).copied()
    }

    /// fmi-export's state of the same meaning, for `Model::validate_variable_setting`.
    fn model_state(self) -> ModelState {
        match self {
            Mode::Instantiated => ModelState::Instantiated,
            Mode::InitializationMode => ModelState::InitializationMode,
            Mode::EventMode => ModelState::EventMode,
            Mode::ContinuousTimeMode => ModelState::ContinuousTimeMode,
            Mode::StepComplete => ModelState::StepMode,
            Mode::Terminated | Mode::Error => ModelState::Terminated,
        }
    }
}

/// Where values may be read (fmi2GetReal, ...): everywhere after fmi2EnterInitializationMode.
pub const READABLE: &[Mode] = &[
    Mode::InitializationMode,
    Mode::EventMode,
    Mode::ContinuousTimeMode,
    Mode::StepComplete,
    Mode::Terminated,
    Mode::Error,
];

/// Where values may be set (fmi2SetReal, ...); which variable may be set where is the model's
/// rule (`Model::validate_variable_setting`).
pub const WRITABLE: &[Mode] = &[
    Mode::Instantiated,
    Mode::InitializationMode,
    Mode::EventMode,
    Mode::ContinuousTimeMode,
    Mode::StepComplete,
];

/// One FMI 2.0 instance of the FMU of kind `K`.
pub struct Instance2<K: FmuModel> {
    /// The model, the FMI 3.0 FMU's.
    pub model: K,
    /// The logger, log categories and time.
    pub context: Context2<K>,
    /// Where in the state machine the instance is.
    pub mode: Mode,
    /// Model exchange or co-simulation, as instantiated.
    pub interface: InterfaceType,
    /// The start time fmi2SetupExperiment gave (s) (0 without it).
    pub start_time: f64,
    /// The stop time fmi2SetupExperiment gave, if any (s).
    pub stop_time: Option<f64>,
}

impl<K: FmuModel> Instance2<K> {
    /// A new instance with the model's start values, in `instantiated`.
    pub fn new(interface: InterfaceType, context: Context2<K>) -> Self {
        let mut model = K::default();
        model.set_start_values();
        Self {
            model,
            context,
            mode: Mode::Instantiated,
            interface,
            start_time: 0.0,
            stop_time: None,
        }
    }

    /// The variables, in value-reference order (value reference = index + 1; 0 is `time`).
    pub fn layout(&self) -> &'static Layout {
        K::layout()
    }

    /// Logs `message` in `logStatusError` with status Error.
    pub fn log_error(&self, message: std::fmt::Arguments<'_>) {
        self.context
            .log(Fmi3Error::Error.into(), LogCategory::StatusError, message);
    }

    /// Logs the call in `logCalls`, if that is on.
    pub fn trace(&self, function: &str) {
        if self.context.logging_on(LogCategory::Calls) {
            self.context.log(
                Fmi3Res::OK.into(),
                LogCategory::Calls,
                format_args!("{function} (in {})", self.mode.name()),
            );
        }
    }

    /// `Ok` in one of `allowed`, else the logged error: which state the instance is in and where
    /// the function may be called.
    pub fn require(&self, function: &str, allowed: &[Mode]) -> CallResult {
        if allowed.contains(&self.mode) {
            return Ok(Fmi3Res::OK);
        }
        let names: Vec<&str> = allowed.iter().map(|m| m.name()).collect();
        self.log_error(format_args!(
            "{function} is not allowed in {}: FMI 2.0 allows it in {}",
            self.mode.name(),
            names.join(", ")
        ));
        Err(Fmi3Error::Error)
    }

    /// `Ok` if instantiated for `interface`, else the logged error.
    pub fn require_interface(&self, function: &str, interface: InterfaceType) -> CallResult {
        if self.interface == interface {
            return Ok(Fmi3Res::OK);
        }
        self.log_error(format_args!(
            "{function} is a {} function; this instance was instantiated for {}",
            interface_name(interface),
            interface_name(self.interface)
        ));
        Err(Fmi3Error::Error)
    }

    /// The variable's name for messages, `value reference N` if there is none.
    pub fn name_of(&self, vr: u32) -> String {
        match vr {
            0 => "time".to_string(),
            _ => self
                .layout()
                .get(vr - 1)
                .map_or_else(|| format!("value reference {vr}"), |v| v.name.clone()),
        }
    }

    /// `fmi2SetupExperiment`: the start and stop times (the tolerance is the co-simulation
    /// solver's `solver.rtol` parameter, and model exchange has no solver of its own).
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> CallResult {
        self.require("fmi2SetupExperiment", &[Mode::Instantiated])?;
        if !start_time.is_finite() {
            self.log_error(format_args!(
                "fmi2SetupExperiment: startTime = {start_time}: expected a finite time"
            ));
            return Err(Fmi3Error::Error);
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                self.log_error(format_args!(
                    "fmi2SetupExperiment: stopTime = {stop}: expected a finite time >= startTime = {start_time}"
                ));
                return Err(Fmi3Error::Error);
            }
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.require("fmi2EnterInitializationMode", &[Mode::Instantiated])?;
        self.context.initialize(self.start_time, self.stop_time);
        self.mode = Mode::InitializationMode;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2ExitInitializationMode`: the model starts at the start time from its start values
    /// (`UserModel::configurate`); then Event Mode (model exchange) or stepComplete
    /// (co-simulation).
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.require("fmi2ExitInitializationMode", &[Mode::InitializationMode])?;
        self.model.configurate(&self.context)?;
        self.mode = match self.interface {
            InterfaceType::ModelExchange => Mode::EventMode,
            _ => Mode::StepComplete,
        };
        Ok(Fmi3Res::OK)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        let allowed: &[Mode] = match self.interface {
            InterfaceType::ModelExchange => &[Mode::EventMode, Mode::ContinuousTimeMode],
            _ => &[Mode::StepComplete],
        };
        self.require("fmi2Terminate", allowed)?;
        self.mode = Mode::Terminated;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2Reset`: the start values (the model at rest, the schema's parameters, the default
    /// solver), time 0, `instantiated`; the log categories stay as they are.
    pub fn reset(&mut self) -> CallResult {
        self.model.set_start_values();
        self.context.initialize(0.0, None);
        self.start_time = 0.0;
        self.stop_time = None;
        self.mode = Mode::Instantiated;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2SetDebugLogging`: `categories` empty means every category.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[String]) -> CallResult {
        if categories.is_empty() {
            for category in LogCategory::all_categories() {
                // logStatusError stays on unless named: the reason for an error is always given.
                if category != LogCategory::error_category() {
                    self.context.set_logging(category, logging_on);
                }
            }
            return Ok(Fmi3Res::OK);
        }
        let mut parsed = Vec::new();
        for name in categories {
            match name.parse::<LogCategory>() {
                Ok(c) => parsed.push(c),
                Err(e) => {
                    self.log_error(format_args!("fmi2SetDebugLogging: {e}"));
                    return Err(Fmi3Error::Error);
                }
            }
        }
        for c in parsed {
            self.context.set_logging(c, logging_on);
        }
        Ok(Fmi3Res::OK)
    }

    /// `fmi2GetReal`: value reference 0 is the time, the others the model's
    /// (`ModelGetSet::get_float64`).
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> CallResult {
        self.require("fmi2GetReal", READABLE)?;
        self.model.calculate_values(&self.context)?;
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            if *vr == 0 {
                *value = self.context.time();
                continue;
            }
            self.model
                .get_float64(*vr - 1, std::slice::from_mut(value), &self.context)?;
        }
        Ok(Fmi3Res::OK)
    }

    /// `fmi2GetInteger` (`ModelGetSet::get_int32`: `solver.method`).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.require("fmi2GetInteger", READABLE)?;
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            if *vr == 0 {
                self.log_error(format_args!("fmi2GetInteger: time is a Real: read it with fmi2GetReal"));
                return Err(Fmi3Error::Error);
            }
            self.model
                .get_int32(*vr - 1, std::slice::from_mut(value), &self.context)?;
        }
        Ok(Fmi3Res::OK)
    }

    /// Whether `vr` may be set now (the model's rule), else the logged reason.
    fn settable(&self, function: &str, vr: u32) -> CallResult {
        if vr == 0 {
            self.log_error(format_args!(
                "{function}: time (value reference 0) is the independent variable: it cannot be set (model exchange: fmi2SetTime)"
            ));
            return Err(Fmi3Error::Error);
        }
        match K::validate_variable_setting(vr - 1, &self.mode.model_state()) {
            Ok(()) => Ok(Fmi3Res::OK),
            Err(why) => {
                self.log_error(format_args!(
                    "{function}: {} (value reference {vr}) in {}: {}",
                    self.name_of(vr),
                    self.mode.name(),
                    in_fmi2_terms(why)
                ));
                Err(Fmi3Error::Error)
            }
        }
    }

    /// `fmi2SetReal` (`ModelGetSet::set_float64`: a bad value is refused and the old one kept).
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.require("fmi2SetReal", WRITABLE)?;
        for (vr, value) in vrs.iter().zip(values) {
            self.settable("fmi2SetReal", *vr)?;
            self.model
                .set_float64(*vr - 1, std::slice::from_ref(value), &self.context)?;
        }
        Ok(Fmi3Res::OK)
    }

    /// `fmi2SetRealInputDerivatives`: the first derivative of an input the model interpolates
    /// ([`FmuModel::rate_input`]) sets the input that carries it; anything else is refused with
    /// the reason.
    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> CallResult {
        const F: &str = "fmi2SetRealInputDerivatives";
        self.require(F, WRITABLE)?;
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            let rate = vr.checked_sub(1).and_then(K::rate_input);
            match (rate, *order) {
                (Some(rate), 1) => {
                    self.settable(F, rate + 1)?;
                    self.model
                        .set_float64(rate, std::slice::from_ref(value), &self.context)?;
                }
                (Some(_), order) => {
                    self.log_error(format_args!(
                        "{F}: order {order} of {}: the FMU interpolates it to order 1 (its rate)",
                        self.name_of(*vr)
                    ));
                    return Err(Fmi3Error::Error);
                }
                (None, _) => {
                    self.log_error(format_args!(
                        "{F}: {} is held over a step, it takes no derivative",
                        self.name_of(*vr)
                    ));
                    return Err(Fmi3Error::Error);
                }
            }
        }
        Ok(Fmi3Res::OK)
    }

    /// `fmi2SetInteger` (`ModelGetSet::set_int32`).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.require("fmi2SetInteger", WRITABLE)?;
        for (vr, value) in vrs.iter().zip(values) {
            self.settable("fmi2SetInteger", *vr)?;
            self.model
                .set_int32(*vr - 1, std::slice::from_ref(value), &self.context)?;
        }
        Ok(Fmi3Res::OK)
    }

    /// `fmi2GetBoolean`, `fmi2GetString`, `fmi2SetBoolean`, `fmi2SetString`: the FMU has no
    /// variables of these types, so any value reference is wrong.
    pub fn no_variables_of_type(&self, function: &str, type_name: &str, vrs: &[u32], allowed: &[Mode]) -> CallResult {
        self.require(function, allowed)?;
        match vrs.first() {
            None => Ok(Fmi3Res::OK),
            Some(&vr) => {
                self.log_error(format_args!(
                    "{function}: {} (value reference {vr}) is not a {type_name}: the FMU has only Real and Integer variables",
                    self.name_of(vr)
                ));
                Err(Fmi3Error::Error)
            }
        }
    }

    /// `fmi2DoStep`: the model's `do_step` (steerfeel's solver over the step, the inputs held).
    pub fn do_step(&mut self, t: f64, h: f64, no_set_fmu_state_prior: bool) -> CallResult {
        self.require_interface("fmi2DoStep", InterfaceType::CoSimulation)?;
        self.require("fmi2DoStep", &[Mode::StepComplete])?;
        self.model.do_step(&mut self.context, t, h, no_set_fmu_state_prior)?;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, time: f64) -> CallResult {
        self.require_interface("fmi2SetTime", InterfaceType::ModelExchange)?;
        self.require("fmi2SetTime", &[Mode::EventMode, Mode::ContinuousTimeMode])?;
        if !time.is_finite() {
            self.log_error(format_args!("fmi2SetTime({time}): expected a finite time"));
            return Err(Fmi3Error::Error);
        }
        self.context.set_time(time);
        Ok(Fmi3Res::OK)
    }

    /// Checks that `n`, the length an array function was given, is the number of states.
    pub fn require_states(&self, function: &str, what: &str, n: usize) -> CallResult {
        if n == K::STATES {
            return Ok(Fmi3Res::OK);
        }
        self.log_error(format_args!(
            "{function}: {n} {what} given, the model has {} states",
            K::STATES
        ));
        Err(Fmi3Error::Error)
    }

    /// `fmi2SetContinuousStates`: every state finite.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        const F: &str = "fmi2SetContinuousStates";
        self.require_interface(F, InterfaceType::ModelExchange)?;
        self.require(F, &[Mode::ContinuousTimeMode])?;
        self.require_states(F, "states", x.len())?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            self.log_error(format_args!(
                "{F}: x[{i}] ({}) = {}: expected a finite state; the states are unchanged",
                K::SUBJECT.state_names()[i],
                x[i]
            ));
            return Err(Fmi3Error::Error);
        }
        self.model.set_continuous_states(x)?;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2GetDerivatives`: the model's right-hand side at the state and inputs set.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        const F: &str = "fmi2GetDerivatives";
        self.require_interface(F, InterfaceType::ModelExchange)?;
        self.require(F, READABLE)?;
        self.require_states(F, "derivatives", dx.len())?;
        self.model.calculate_values(&self.context)?;
        if self.model.get_continuous_state_derivatives(dx).is_err() {
            self.log_error(format_args!("{F}: the derivatives could not be evaluated"));
            return Err(Fmi3Error::Error);
        }
        Ok(Fmi3Res::OK)
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        const F: &str = "fmi2GetContinuousStates";
        self.require_interface(F, InterfaceType::ModelExchange)?;
        self.require(F, READABLE)?;
        self.require_states(F, "states", x.len())?;
        self.model.get_continuous_states(x)?;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2GetNominalsOfContinuousStates`: 1 for every state (the SI units of the states,
    /// rad, m, rad/s and m/s, are of order one at the models' scale).
    pub fn get_nominals_of_continuous_states(&mut self, nominals: &mut [f64]) -> CallResult {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        self.require_interface(F, InterfaceType::ModelExchange)?;
        self.require_states(F, "nominals", nominals.len())?;
        nominals.fill(1.0);
        Ok(Fmi3Res::OK)
    }

    /// A copy of the instance's state: the model (parameters, solver, time, state, held inputs),
    /// the mode, the interface and the time, recorded as an FMI 2.0 state.
    pub fn save(&self) -> SavedState<K> {
        SavedState {
            fmu: self.model.clone(),
            mode: self.mode.code(),
            interface: interface_code(self.interface),
            time: self.context.time(),
            version: FmiVersion::V2,
        }
    }

    /// Checks that `saved` can become this instance's state (the same interface, a mode FMI 2.0
    /// has): the mode to restore, or why not.
    pub fn restorable(&self, saved: &SavedState<K>) -> Result<Mode, String> {
        let own = interface_code(self.interface);
        if saved.interface != own {
            let name = |code| {
                interface_name(if code == 0 {
                    InterfaceType::ModelExchange
                } else {
                    InterfaceType::CoSimulation
                })
            };
            return Err(format!(
                "a state of a {} instance, this instance is {}",
                name(saved.interface),
                name(own)
            ));
        }
        Mode::from_code(saved.mode).ok_or_else(|| {
            format!(
                "a state in mode {}, which this FMU's FMI 2.0 interface does not have",
                saved.mode
            )
        })
    }

    /// The instance becomes `saved` (model, mode, time), checked by [`Instance2::restorable`].
    pub fn restore(&mut self, saved: SavedState<K>) -> Result<(), String> {
        let mode = self.restorable(&saved)?;
        self.model = saved.fmu;
        self.mode = mode;
        self.context.set_time(saved.time);
        Ok(())
    }

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = J dv_known`, J the partial derivatives of
    /// the unknowns (state derivatives, states, calculated torques) by the knowns (states,
    /// inputs) from the model's analytic Jacobian (`FmuModel::directional_derivative` of `SteeringFmu`). The
    /// caller checks the mode ([`READABLE`]).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), String> {
        if let Some(bad) = dv_known.iter().find(|v| !v.is_finite()) {
            return Err(format!("a dvKnown value is {bad}: expected finite numbers"));
        }
        self.model
            .calculate_values(&self.context)
            .map_err(|_| "the model's values could not be evaluated".to_string())?;
        self.model
            .directional_derivative(unknowns, knowns, dv_known, dv_unknown)
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> CallResult {
        self.require_interface("fmi2EnterEventMode", InterfaceType::ModelExchange)?;
        self.require("fmi2EnterEventMode", &[Mode::EventMode, Mode::ContinuousTimeMode])?;
        self.mode = Mode::EventMode;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2NewDiscreteStates`: the models have no discrete states and no events.
    pub fn new_discrete_states(&mut self, info: &mut b2::fmi2EventInfo) -> CallResult {
        self.require_interface("fmi2NewDiscreteStates", InterfaceType::ModelExchange)?;
        self.require("fmi2NewDiscreteStates", &[Mode::EventMode])?;
        *info = b2::fmi2EventInfo::default();
        Ok(Fmi3Res::OK)
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.require_interface("fmi2EnterContinuousTimeMode", InterfaceType::ModelExchange)?;
        self.require("fmi2EnterContinuousTimeMode", &[Mode::EventMode])?;
        self.mode = Mode::ContinuousTimeMode;
        Ok(Fmi3Res::OK)
    }

    /// `fmi2CompletedIntegratorStep`: no event, no termination (the models have neither).
    pub fn completed_integrator_step(&mut self) -> CallResult {
        self.require_interface("fmi2CompletedIntegratorStep", InterfaceType::ModelExchange)?;
        self.require("fmi2CompletedIntegratorStep", &[Mode::ContinuousTimeMode])?;
        Ok(Fmi3Res::OK)
    }
}

/// The interface as a number, for a saved state (the FMI 3.0 FMU's numbering).
fn interface_code(interface: InterfaceType) -> u32 {
    match interface {
        InterfaceType::ModelExchange => 0,
        InterfaceType::CoSimulation => 1,
        InterfaceType::ScheduledExecution => 2,
    }
}

/// The interface's name in messages.
pub fn interface_name(interface: InterfaceType) -> &'static str {
    match interface {
        InterfaceType::ModelExchange => "Model Exchange",
        InterfaceType::CoSimulation => "Co-Simulation",
        InterfaceType::ScheduledExecution => "Scheduled Execution",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_models_fmi3_names_become_fmi2_names() {
        assert_eq!(
            in_fmi2_terms("solver.method is an Int32: read it with fmi3GetInt32"),
            "solver.method is an Integer: read it with fmi2GetInteger"
        );
        assert_eq!(
            in_fmi2_terms("T_em is a Float64: set it with fmi3SetFloat64"),
            "T_em is a Real: set it with fmi2SetReal"
        );
        assert_eq!(
            in_fmi2_terms("a fixed parameter: it can be set only before fmi3ExitInitializationMode"),
            "a fixed parameter: it can be set only before fmi2ExitInitializationMode"
        );
    }

    #[test]
    fn mode_codes_read_back_and_unknown_ones_are_refused() {
        for mode in Mode::ALL {
            assert_eq!(Mode::from_code(mode.code()), Some(mode));
        }
        assert_eq!(Mode::from_code(7), None);
    }

    #[test]
    fn statuses_keep_their_meaning() {
        assert_eq!(status(Ok(Fmi3Res::OK)), b2::fmi2Status_fmi2OK);
        assert_eq!(status(Ok(Fmi3Res::Warning)), b2::fmi2Status_fmi2Warning);
        assert_eq!(status(Err(Fmi3Error::Discard)), b2::fmi2Status_fmi2Discard);
        assert_eq!(status(Err(Fmi3Error::Error)), b2::fmi2Status_fmi2Error);
        assert_eq!(status(Err(Fmi3Error::Fatal)), b2::fmi2Status_fmi2Fatal);
        assert_eq!(status_of(Fmi3Error::Error.into()), b2::fmi2Status_fmi2Error);
        assert_eq!(status_of(Fmi3Res::OK.into()), b2::fmi2Status_fmi2OK);
    }
}
