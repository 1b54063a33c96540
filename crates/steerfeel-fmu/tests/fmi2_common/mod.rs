//! A minimal FMI 2.0 importer for the tests: drives the `fmi2*` functions that `export_fmi2!`
//! defines in the test binary as an importer would (raw pointers, C strings, fmi2Boolean ints,
//! the callback functions with a logger and a component environment), and the same model
//! through steerfeel-core's `AnySimulator`.

#![allow(dead_code)]

use std::ffi::{c_void, CStr, CString};
use std::sync::Mutex;

use steerfeel_fmu::fmi::fmi2::binding as b;
use steerfeel_fmu::params::SystemParams;
use steerfeel_fmu::{FmuKind, Layout};

pub const OK: b::fmi2Status = b::fmi2Status_fmi2OK;
pub const DISCARD: b::fmi2Status = b::fmi2Status_fmi2Discard;
pub const ERROR: b::fmi2Status = b::fmi2Status_fmi2Error;

/// The C functions of one FMU (the test binary's `fmi2_exports`).
pub struct Api {
    pub instantiate: b::fmi2InstantiateTYPE,
    pub free: b::fmi2FreeInstanceTYPE,
    pub setup_experiment: b::fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: b::fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: b::fmi2ExitInitializationModeTYPE,
    pub terminate: b::fmi2TerminateTYPE,
    pub reset: b::fmi2ResetTYPE,
    pub get_real: b::fmi2GetRealTYPE,
    pub set_real: b::fmi2SetRealTYPE,
    pub get_integer: b::fmi2GetIntegerTYPE,
    pub set_integer: b::fmi2SetIntegerTYPE,
    pub get_boolean: b::fmi2GetBooleanTYPE,
    pub do_step: b::fmi2DoStepTYPE,
    pub get_real_status: b::fmi2GetRealStatusTYPE,
    pub get_status: b::fmi2GetStatusTYPE,
    pub enter_event_mode: b::fmi2EnterEventModeTYPE,
    pub new_discrete_states: b::fmi2NewDiscreteStatesTYPE,
    pub enter_continuous_time_mode: b::fmi2EnterContinuousTimeModeTYPE,
    pub completed_integrator_step: b::fmi2CompletedIntegratorStepTYPE,
    pub set_time: b::fmi2SetTimeTYPE,
    pub set_continuous_states: b::fmi2SetContinuousStatesTYPE,
    pub get_continuous_states: b::fmi2GetContinuousStatesTYPE,
    pub get_derivatives: b::fmi2GetDerivativesTYPE,
    pub get_event_indicators: b::fmi2GetEventIndicatorsTYPE,
    pub get_fmu_state: b::fmi2GetFMUstateTYPE,
    pub set_fmu_state: b::fmi2SetFMUstateTYPE,
    pub free_fmu_state: b::fmi2FreeFMUstateTYPE,
    pub serialized_fmu_state_size: b::fmi2SerializedFMUstateSizeTYPE,
    pub serialize_fmu_state: b::fmi2SerializeFMUstateTYPE,
    pub deserialize_fmu_state: b::fmi2DeSerializeFMUstateTYPE,
    pub get_directional_derivative: b::fmi2GetDirectionalDerivativeTYPE,
    pub get_types_platform: b::fmi2GetTypesPlatformTYPE,
    pub get_version: b::fmi2GetVersionTYPE,
    pub set_debug_logging: b::fmi2SetDebugLoggingTYPE,
}

/// The [`Api`] of the FMU this test binary exports.
#[macro_export]
macro_rules! api2 {
    () => {{
        use fmi2_exports as f;
        fmi2_common::Api {
            instantiate: Some(f::fmi2Instantiate),
            free: Some(f::fmi2FreeInstance),
            setup_experiment: Some(f::fmi2SetupExperiment),
            enter_initialization_mode: Some(f::fmi2EnterInitializationMode),
            exit_initialization_mode: Some(f::fmi2ExitInitializationMode),
            terminate: Some(f::fmi2Terminate),
            reset: Some(f::fmi2Reset),
            get_real: Some(f::fmi2GetReal),
            set_real: Some(f::fmi2SetReal),
            get_integer: Some(f::fmi2GetInteger),
            set_integer: Some(f::fmi2SetInteger),
            get_boolean: Some(f::fmi2GetBoolean),
            do_step: Some(f::fmi2DoStep),
            get_real_status: Some(f::fmi2GetRealStatus),
            get_status: Some(f::fmi2GetStatus),
            enter_event_mode: Some(f::fmi2EnterEventMode),
            new_discrete_states: Some(f::fmi2NewDiscreteStates),
            enter_continuous_time_mode: Some(f::fmi2EnterContinuousTimeMode),
            completed_integrator_step: Some(f::fmi2CompletedIntegratorStep),
            set_time: Some(f::fmi2SetTime),
            set_continuous_states: Some(f::fmi2SetContinuousStates),
            get_continuous_states: Some(f::fmi2GetContinuousStates),
            get_derivatives: Some(f::fmi2GetDerivatives),
            get_event_indicators: Some(f::fmi2GetEventIndicators),
            get_fmu_state: Some(f::fmi2GetFMUstate),
            set_fmu_state: Some(f::fmi2SetFMUstate),
            free_fmu_state: Some(f::fmi2FreeFMUstate),
            serialized_fmu_state_size: Some(f::fmi2SerializedFMUstateSize),
            serialize_fmu_state: Some(f::fmi2SerializeFMUstate),
            deserialize_fmu_state: Some(f::fmi2DeSerializeFMUstate),
            get_directional_derivative: Some(f::fmi2GetDirectionalDerivative),
            get_types_platform: Some(f::fmi2GetTypesPlatform),
            get_version: Some(f::fmi2GetVersion),
            set_debug_logging: Some(f::fmi2SetDebugLogging),
        }
    }};
}

/// A log entry: instance name, status, category, message.
pub type Entry = (String, b::fmi2Status, String, String);

/// What the logger receives, behind the component environment pointer.
pub struct Log {
    pub entries: Mutex<Vec<Entry>>,
}

/// The logger as the FMU calls it: `fmi2CallbackLogger` is variadic, and Rust cannot define a
/// variadic function, so this is its twin with the format and one string argument, the call
/// the FMU makes (`"%s"` and the message). On x86-64 and AArch64 Linux (the System V and
/// AAPCS64 calling conventions of the FMU's linux64 binaries) a variadic caller passes the
/// first six integer or pointer arguments in the same registers as a non-variadic one, so this
/// function receives them as written; the test asserts that the format is `"%s"`.
unsafe extern "C" fn log_twin(
    env: b::fmi2ComponentEnvironment,
    instance_name: b::fmi2String,
    status: b::fmi2Status,
    category: b::fmi2String,
    format: b::fmi2String,
    message: b::fmi2String,
) {
    // The FMU must hand back the environment it was given: a NULL one panics here, and the
    // panic aborts the test binary (it cannot unwind out of an extern "C" function).
    let log = unsafe { &*(env as *const Log) };
    let text = |p: b::fmi2String| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    assert_eq!(text(format), "%s", "the FMU must log with a \"%s\" format");
    log.entries
        .lock()
        .unwrap()
        .push((text(instance_name), status, text(category), text(message)));
}

/// The callback functions with [`log_twin`] as the logger and `log` as the environment.
pub fn callbacks(log: &Log) -> b::fmi2CallbackFunctions {
    type Twin = unsafe extern "C" fn(
        b::fmi2ComponentEnvironment,
        b::fmi2String,
        b::fmi2Status,
        b::fmi2String,
        b::fmi2String,
        b::fmi2String,
    );
    type Variadic = unsafe extern "C" fn(
        b::fmi2ComponentEnvironment,
        b::fmi2String,
        b::fmi2Status,
        b::fmi2String,
        b::fmi2String,
        ...
    );
    // SAFETY: see `log_twin`: on the linux64 calling conventions the variadic call with one
    // pointer argument after the format reaches the six-argument twin unchanged.
    let logger = unsafe { std::mem::transmute::<Twin, Variadic>(log_twin) };
    b::fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    }
}

/// One instance of the FMU of kind `K`.
pub struct Fmu<K: FmuKind> {
    pub api: Api,
    pub c: b::fmi2Component,
    pub log: Box<Log>,
    layout: &'static Layout,
    kind: std::marker::PhantomData<K>,
}

impl<K: FmuKind> Fmu<K> {
    /// Instantiation as `fmu_type` with `guid`: the instance, or the log that says why not.
    pub fn instantiate(api: Api, fmu_type: b::fmi2Type, guid: &str) -> Result<Self, Box<Log>> {
        let log = Box::new(Log {
            entries: Mutex::new(Vec::new()),
        });
        let name = CString::new("test").unwrap();
        let guid = CString::new(guid).unwrap();
        let resources = CString::new("file:///nonexistent/resources").unwrap();
        let functions = callbacks(&log);
        let c = unsafe {
            (api.instantiate.unwrap())(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                resources.as_ptr(),
                &functions,
                0,
                0,
            )
        };
        if c.is_null() {
            return Err(log);
        }
        Ok(Self {
            api,
            c,
            log,
            layout: Layout::of(steerfeel_fmu::Subject::Model(K::KIND)),
            kind: std::marker::PhantomData,
        })
    }

    /// A co-simulation instance with the right GUID.
    pub fn co_simulation(api: Api) -> Self {
        Self::instantiate(api, b::fmi2Type_fmi2CoSimulation, K::TOKEN)
            .unwrap_or_else(|log| panic!("instantiation failed: {:?}", log.entries))
    }

    /// A model-exchange instance with the right GUID.
    pub fn model_exchange(api: Api) -> Self {
        Self::instantiate(api, b::fmi2Type_fmi2ModelExchange, K::TOKEN)
            .unwrap_or_else(|log| panic!("instantiation failed: {:?}", log.entries))
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.layout
            .index_of(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            + 1
    }

    pub fn set(&mut self, name: &str, value: f64) -> b::fmi2Status {
        let vr = self.vr(name);
        unsafe { (self.api.set_real.unwrap())(self.c, &vr, 1, &value) }
    }

    pub fn try_get(&mut self, name: &str) -> (b::fmi2Status, f64) {
        let vr = self.vr(name);
        let mut value = f64::NAN;
        let s = unsafe { (self.api.get_real.unwrap())(self.c, &vr, 1, &mut value) };
        (s, value)
    }

    pub fn get(&mut self, name: &str) -> f64 {
        let (s, value) = self.try_get(name);
        assert_eq!(s, OK, "fmi2GetReal({name}): {:?}", self.messages());
        value
    }

    pub fn set_int(&mut self, name: &str, value: i32) -> b::fmi2Status {
        let vr = self.vr(name);
        unsafe { (self.api.set_integer.unwrap())(self.c, &vr, 1, &value) }
    }

    pub fn get_int(&mut self, name: &str) -> i32 {
        let vr = self.vr(name);
        let mut value = -1;
        let s = unsafe { (self.api.get_integer.unwrap())(self.c, &vr, 1, &mut value) };
        assert_eq!(s, OK, "fmi2GetInteger({name}): {:?}", self.messages());
        value
    }

    /// fmi2SetupExperiment at `start`, then through initialization mode.
    pub fn initialize(&mut self, start: f64) {
        let s = unsafe { (self.api.setup_experiment.unwrap())(self.c, 0, 0.0, start, 0, 0.0) };
        assert_eq!(s, OK, "{:?}", self.messages());
        let s = unsafe { (self.api.enter_initialization_mode.unwrap())(self.c) };
        assert_eq!(s, OK, "{:?}", self.messages());
        let s = unsafe { (self.api.exit_initialization_mode.unwrap())(self.c) };
        assert_eq!(s, OK, "{:?}", self.messages());
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> b::fmi2Status {
        unsafe { (self.api.do_step.unwrap())(self.c, t, h, 1) }
    }

    /// The log, as `status category: message` lines.
    pub fn messages(&self) -> Vec<String> {
        self.log
            .entries
            .lock()
            .unwrap()
            .iter()
            .map(|(_, s, c, m)| format!("{s} {c}: {m}"))
            .collect()
    }

    /// The error messages logged since the last call (each must name the instance).
    pub fn take_errors(&self) -> Vec<String> {
        let mut entries = self.log.entries.lock().unwrap();
        assert!(entries.iter().all(|(name, ..)| name == "test"), "{entries:?}");
        let errors = entries
            .iter()
            .filter(|(_, s, c, _)| *s == ERROR && c == "logStatusError")
            .map(|(_, _, _, m)| m.clone())
            .collect();
        entries.clear();
        errors
    }

    pub fn state_names(&self) -> &'static [&'static str] {
        K::KIND.state_names()
    }
}

impl<K: FmuKind> Drop for Fmu<K> {
    fn drop(&mut self) {
        unsafe { (self.api.free.unwrap())(self.c) };
    }
}

/// The paper's pulse: 4.5 N m from t = 0 to 0.125 s (Eqs. 4.5, 4.6), right-continuous.
pub fn pulse(t: f64) -> f64 {
    if t < 0.125 {
        4.5
    } else {
        0.0
    }
}

/// Co-simulation over `steps` steps of 1 ms under the pulse, through the FMI 2.0 C API and
/// through `AnySimulator` with the same inputs, step ends and solver: every state must agree
/// bit for bit after every step (both are steerfeel-core's stepper on the same model; the FMU
/// adds only the plumbing).
pub fn co_simulation_matches_any_simulator<K: FmuKind>(api: Api, steps: usize) {
    use steerfeel_core::{DynSimulator, Port, SolverConfig};
    let mut fmu = Fmu::<K>::co_simulation(api);
    fmu.initialize(0.0);
    let mut sim = SystemParams::defaults(K::KIND).simulator(SolverConfig::DEFAULT);
    let h = 1e-3;
    for k in 0..steps {
        let t = k as f64 * h;
        assert_eq!(fmu.set("T_em", pulse(t)), OK);
        sim.set_input(Port::MotorTorque, pulse(t)).unwrap();
        assert_eq!(fmu.do_step(t, h), OK, "{:?}", fmu.messages());
        sim.advance(t + h).unwrap();
        for (i, name) in fmu.state_names().iter().enumerate() {
            let got = fmu.get(name);
            assert_eq!(
                got.to_bits(),
                sim.state()[i].to_bits(),
                "step {k}, {name}: {got} vs {}",
                sim.state()[i]
            );
        }
    }
    // Value reference 0 is the time, the end of the last step.
    let (vr, mut t) = (0u32, f64::NAN);
    assert_eq!(unsafe { (fmu.api.get_real.unwrap())(fmu.c, &vr, 1, &mut t) }, OK);
    assert_eq!(t, sim.time());
    assert!(fmu.get(fmu.state_names()[0]).abs() > 0.0, "the pulse moved nothing");
}

/// Model exchange: after initialization (Event Mode) into Continuous-Time Mode, at a state and
/// inputs set through the C API, the derivatives the FMU returns (and its `der(...)`
/// variables) are the model's `System::rhs`, bit for bit.
pub fn derivatives_are_the_models_rhs<K: FmuKind>(api: Api) {
    use steerfeel_core::{AnySimulator, DynSimulator, Port, SolverConfig, System};
    let mut fmu = Fmu::<K>::model_exchange(api);
    fmu.initialize(0.0);
    let n = K::STATES;
    let x: Vec<f64> = (0..n)
        .map(|i| 1e-3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -0.7 })
        .collect();
    let mut info = b::fmi2EventInfo::default();
    assert_eq!(unsafe { (fmu.api.new_discrete_states.unwrap())(fmu.c, &mut info) }, OK);
    assert_eq!(
        (
            info.newDiscreteStatesNeeded,
            info.terminateSimulation,
            info.nextEventTimeDefined
        ),
        (0, 0, 0)
    );
    assert_eq!(unsafe { (fmu.api.enter_continuous_time_mode.unwrap())(fmu.c) }, OK);
    assert_eq!(unsafe { (fmu.api.set_time.unwrap())(fmu.c, 0.05) }, OK);
    assert_eq!(
        unsafe { (fmu.api.set_continuous_states.unwrap())(fmu.c, x.as_ptr(), n) },
        OK,
        "{:?}",
        fmu.messages()
    );
    let mut sim = SystemParams::defaults(K::KIND).simulator(SolverConfig::DEFAULT);
    sim.set_state(0.05, &x).unwrap();
    for (port, value) in [
        (Port::MotorTorque, 4.5),
        (Port::DriverTorque, 1.25),
        (Port::RackForce, -300.0),
    ] {
        if sim.set_input(port, value).is_ok() {
            assert_eq!(fmu.set(port.symbol(), value), OK, "{:?}", fmu.messages());
        }
    }
    let mut dx = vec![f64::NAN; n];
    assert_eq!(
        unsafe { (fmu.api.get_derivatives.unwrap())(fmu.c, dx.as_mut_ptr(), n) },
        OK
    );
    let mut expected = vec![0.0; n];
    match &sim {
        AnySimulator::Eps(s) => s.system().rhs(
            0.05,
            s.state_array(),
            s.inputs(),
            (&mut expected[..]).try_into().unwrap(),
        ),
        AnySimulator::Hwa(s) => s.system().rhs(
            0.05,
            s.state_array(),
            s.inputs(),
            (&mut expected[..]).try_into().unwrap(),
        ),
        AnySimulator::Rwa(s) => s.system().rhs(
            0.05,
            s.state_array(),
            s.inputs(),
            (&mut expected[..]).try_into().unwrap(),
        ),
        other => panic!("the FMUs run the tanh models, not {}", other.name()),
    }
    for (i, name) in fmu.state_names().iter().enumerate() {
        assert_eq!(dx[i].to_bits(), expected[i].to_bits(), "d{name}/dt");
        assert_eq!(
            fmu.get(&format!("der({name})")).to_bits(),
            expected[i].to_bits(),
            "der({name})"
        );
    }
    // The position rows are the velocities (the kinematic half of every model).
    for i in 0..n / 2 {
        assert_eq!(dx[i], x[i + n / 2]);
    }
    let mut back = vec![f64::NAN; n];
    assert_eq!(
        unsafe { (fmu.api.get_continuous_states.unwrap())(fmu.c, back.as_mut_ptr(), n) },
        OK
    );
    assert_eq!(back, x);
    let (mut enter, mut terminate) = (1, 1);
    assert_eq!(
        unsafe { (fmu.api.completed_integrator_step.unwrap())(fmu.c, 1, &mut enter, &mut terminate) },
        OK
    );
    assert_eq!((enter, terminate), (0, 0));
    // A state vector of the wrong length is refused, with the reason logged.
    fmu.take_errors();
    assert_eq!(
        unsafe { (fmu.api.set_continuous_states.unwrap())(fmu.c, x.as_ptr(), n - 1) },
        ERROR
    );
    assert!(fmu.take_errors().iter().any(|m| m.contains("states given")));
    assert_eq!(unsafe { (fmu.api.terminate.unwrap())(fmu.c) }, OK);
}

/// Co-simulation under the pulse from step `k0` to `k1` (1 ms): every state after every step.
pub fn run<K: FmuKind>(fmu: &mut Fmu<K>, k0: usize, k1: usize) -> Vec<Vec<u64>> {
    (k0..k1)
        .map(|k| {
            let t = k as f64 * 1e-3;
            assert_eq!(fmu.set("T_em", pulse(t)), OK);
            assert_eq!(fmu.do_step(t, 1e-3), OK, "{:?}", fmu.messages());
            fmu.state_names().iter().map(|name| fmu.get(name).to_bits()).collect()
        })
        .collect()
}

/// The state saved at 0.5 s, the run to 1 s, the state set back and the run again: every state
/// after every step the same, bit for bit; the same from its serialized bytes, in this instance
/// and in a second one (the state is the whole instance: parameters, solver, time, state,
/// held inputs, mode).
pub fn saved_states_replay_bit_for_bit<K: FmuKind>(api: fn() -> Api) {
    let mut fmu = Fmu::<K>::co_simulation(api());
    fmu.initialize(0.0);
    run(&mut fmu, 0, 500);
    let mut state: b::fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { (fmu.api.get_fmu_state.unwrap())(fmu.c, &mut state) },
        OK,
        "{:?}",
        fmu.messages()
    );
    assert!(!state.is_null());
    let first = run(&mut fmu, 500, 1000);
    assert_eq!(
        unsafe { (fmu.api.set_fmu_state.unwrap())(fmu.c, state) },
        OK,
        "{:?}",
        fmu.messages()
    );
    assert_eq!(run(&mut fmu, 500, 1000), first, "set back at 0.5 s");

    let mut size = 0;
    assert_eq!(
        unsafe { (fmu.api.serialized_fmu_state_size.unwrap())(fmu.c, state, &mut size) },
        OK
    );
    let mut bytes = vec![0 as b::fmi2Byte; size];
    assert_eq!(
        unsafe { (fmu.api.serialize_fmu_state.unwrap())(fmu.c, state, bytes.as_mut_ptr(), size) },
        OK
    );
    assert_eq!(unsafe { (fmu.api.free_fmu_state.unwrap())(fmu.c, &mut state) }, OK);
    assert!(state.is_null(), "fmi2FreeFMUstate sets the pointer to NULL");

    // A second instance, fresh (instantiated: no initialization), takes the bytes.
    let mut other = Fmu::<K>::co_simulation(api());
    let mut restored: b::fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { (other.api.deserialize_fmu_state.unwrap())(other.c, bytes.as_ptr(), size, &mut restored) },
        OK,
        "{:?}",
        other.messages()
    );
    assert_eq!(unsafe { (other.api.set_fmu_state.unwrap())(other.c, restored) }, OK);
    assert_eq!(
        run(&mut other, 500, 1000),
        first,
        "the serialized state in another instance"
    );
    assert_eq!(
        unsafe { (other.api.free_fmu_state.unwrap())(other.c, &mut restored) },
        OK
    );
}
