//! A minimal FMI 3.0 importer for the tests: drives the `fmi3*` functions that `export_fmi3!`
//! defines in the test binary, as an importer would (raw pointers, C strings, a log callback
//! with an instance environment), and the same model through steerfeel-core's `AnySimulator`.

#![allow(dead_code)]

use std::ffi::{c_void, CStr, CString};
use std::sync::Mutex;

use steerfeel_fmu::fmi::fmi3::binding as b;
use steerfeel_fmu::params::SystemParams;
use steerfeel_fmu::{FmuKind, Layout};

pub const OK: b::fmi3Status = b::fmi3Status_fmi3OK;
pub const ERROR: b::fmi3Status = b::fmi3Status_fmi3Error;

/// The C functions of one FMU (the test binary's `fmi3_exports`).
pub struct Api {
    pub instantiate_cs: b::fmi3InstantiateCoSimulationTYPE,
    pub instantiate_me: b::fmi3InstantiateModelExchangeTYPE,
    pub free: b::fmi3FreeInstanceTYPE,
    pub enter_initialization_mode: b::fmi3EnterInitializationModeTYPE,
    pub exit_initialization_mode: b::fmi3ExitInitializationModeTYPE,
    pub enter_continuous_time_mode: b::fmi3EnterContinuousTimeModeTYPE,
    pub update_discrete_states: b::fmi3UpdateDiscreteStatesTYPE,
    pub get_float64: b::fmi3GetFloat64TYPE,
    pub set_float64: b::fmi3SetFloat64TYPE,
    pub get_int32: b::fmi3GetInt32TYPE,
    pub set_int32: b::fmi3SetInt32TYPE,
    pub do_step: b::fmi3DoStepTYPE,
    pub set_time: b::fmi3SetTimeTYPE,
    pub set_continuous_states: b::fmi3SetContinuousStatesTYPE,
    pub get_continuous_states: b::fmi3GetContinuousStatesTYPE,
    pub get_derivatives: b::fmi3GetContinuousStateDerivativesTYPE,
    pub get_fmu_state: b::fmi3GetFMUStateTYPE,
    pub serialize_fmu_state: b::fmi3SerializeFMUStateTYPE,
    pub get_directional_derivative: b::fmi3GetDirectionalDerivativeTYPE,
    pub get_interval_decimal: b::fmi3GetIntervalDecimalTYPE,
    pub evaluate_discrete_states: b::fmi3EvaluateDiscreteStatesTYPE,
    pub get_string: b::fmi3GetStringTYPE,
    pub reset: b::fmi3ResetTYPE,
    pub terminate: b::fmi3TerminateTYPE,
}

/// The [`Api`] of the FMU this test binary exports.
#[macro_export]
macro_rules! api {
    () => {{
        use fmi3_exports as f;
        common::Api {
            instantiate_cs: Some(f::fmi3InstantiateCoSimulation),
            instantiate_me: Some(f::fmi3InstantiateModelExchange),
            free: Some(f::fmi3FreeInstance),
            enter_initialization_mode: Some(f::fmi3EnterInitializationMode),
            exit_initialization_mode: Some(f::fmi3ExitInitializationMode),
            enter_continuous_time_mode: Some(f::fmi3EnterContinuousTimeMode),
            update_discrete_states: Some(f::fmi3UpdateDiscreteStates),
            get_float64: Some(f::fmi3GetFloat64),
            set_float64: Some(f::fmi3SetFloat64),
            get_int32: Some(f::fmi3GetInt32),
            set_int32: Some(f::fmi3SetInt32),
            do_step: Some(f::fmi3DoStep),
            set_time: Some(f::fmi3SetTime),
            set_continuous_states: Some(f::fmi3SetContinuousStates),
            get_continuous_states: Some(f::fmi3GetContinuousStates),
            get_derivatives: Some(f::fmi3GetContinuousStateDerivatives),
            get_fmu_state: Some(f::fmi3GetFMUState),
            serialize_fmu_state: Some(f::fmi3SerializeFMUState),
            get_directional_derivative: Some(f::fmi3GetDirectionalDerivative),
            get_interval_decimal: Some(f::fmi3GetIntervalDecimal),
            evaluate_discrete_states: Some(f::fmi3EvaluateDiscreteStates),
            get_string: Some(f::fmi3GetString),
            reset: Some(f::fmi3Reset),
            terminate: Some(f::fmi3Terminate),
        }
    }};
}

/// A log entry: status, category, message.
pub type Entry = (b::fmi3Status, String, String);

/// What the log callback receives, behind the instance environment pointer.
pub struct Log {
    pub entries: Mutex<Vec<Entry>>,
}

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: b::fmi3Status,
    category: b::fmi3String,
    message: b::fmi3String,
) {
    // The FMU must hand back the environment pointer it was given: a NULL one panics here and
    // the test fails.
    let log = unsafe { &*(env as *const Log) };
    let text = |p: b::fmi3String| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.entries
        .lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

/// One instance of the FMU of kind `K`.
pub struct Fmu<K: FmuKind> {
    pub api: Api,
    pub instance: b::fmi3Instance,
    pub log: Box<Log>,
    layout: &'static Layout,
    kind: std::marker::PhantomData<K>,
}

impl<K: FmuKind> Fmu<K> {
    fn new(api: Api, co_simulation: bool, token: &str) -> Result<Self, Box<Log>> {
        let log = Box::new(Log {
            entries: Mutex::new(Vec::new()),
        });
        let name = CString::new("test").unwrap();
        let token = CString::new(token).unwrap();
        let resources = CString::new("/nonexistent/resources/").unwrap();
        let env = &*log as *const Log as *mut c_void;
        let instance = unsafe {
            if co_simulation {
                (api.instantiate_cs.unwrap())(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    false,
                    false,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    Some(log_message),
                    None,
                )
            } else {
                (api.instantiate_me.unwrap())(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    false,
                    false,
                    env,
                    Some(log_message),
                )
            }
        };
        if instance.is_null() {
            return Err(log);
        }
        Ok(Self {
            api,
            instance,
            log,
            layout: Layout::of(K::KIND),
            kind: std::marker::PhantomData,
        })
    }

    /// A co-simulation instance with the right token.
    pub fn co_simulation(api: Api) -> Self {
        Self::new(api, true, K::TOKEN).unwrap_or_else(|log| panic!("instantiation failed: {:?}", log.entries))
    }

    /// A model-exchange instance with the right token.
    pub fn model_exchange(api: Api) -> Self {
        Self::new(api, false, K::TOKEN).unwrap_or_else(|log| panic!("instantiation failed: {:?}", log.entries))
    }

    /// Instantiation with another token: fails, with the log.
    pub fn instantiate_with_token(api: Api, token: &str) -> Result<Self, Box<Log>> {
        Self::new(api, true, token)
    }

    pub fn vr(&self, name: &str) -> u32 {
        self.layout
            .index_of(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            + 1
    }

    pub fn set(&mut self, name: &str, value: f64) -> b::fmi3Status {
        let vr = self.vr(name);
        unsafe { (self.api.set_float64.unwrap())(self.instance, &vr, 1, &value, 1) }
    }

    pub fn get(&mut self, name: &str) -> f64 {
        let vr = self.vr(name);
        let mut value = f64::NAN;
        let s = unsafe { (self.api.get_float64.unwrap())(self.instance, &vr, 1, &mut value, 1) };
        assert_eq!(s, OK, "fmi3GetFloat64({name}): {:?}", self.messages());
        value
    }

    pub fn set_int(&mut self, name: &str, value: i32) -> b::fmi3Status {
        let vr = self.vr(name);
        unsafe { (self.api.set_int32.unwrap())(self.instance, &vr, 1, &value, 1) }
    }

    pub fn initialize(&mut self, start: f64) {
        let s = unsafe { (self.api.enter_initialization_mode.unwrap())(self.instance, false, 0.0, start, false, 0.0) };
        assert_eq!(s, OK, "{:?}", self.messages());
        let s = unsafe { (self.api.exit_initialization_mode.unwrap())(self.instance) };
        assert_eq!(s, OK, "{:?}", self.messages());
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> b::fmi3Status {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        unsafe {
            (self.api.do_step.unwrap())(
                self.instance,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        }
    }

    /// The log, as `status category: message` lines.
    pub fn messages(&self) -> Vec<String> {
        self.log
            .entries
            .lock()
            .unwrap()
            .iter()
            .map(|(s, c, m)| format!("{s} {c}: {m}"))
            .collect()
    }

    /// The error messages logged since the last call.
    pub fn take_errors(&self) -> Vec<String> {
        let mut entries = self.log.entries.lock().unwrap();
        let errors = entries
            .iter()
            .filter(|(s, c, _)| *s == ERROR && c == "logStatusError")
            .map(|(_, _, m)| m.clone())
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
        unsafe { (self.api.free.unwrap())(self.instance) };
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

/// Co-simulation over `steps` steps of 1 ms under the pulse, through the C API and through
/// `AnySimulator` with the same inputs, the same step ends and the same solver: every state
/// must agree bit for bit after every step (both are steerfeel-core's stepper on the same
/// model; the FMU adds only the plumbing).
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
    assert!(fmu.get(fmu.state_names()[0]).abs() > 0.0, "the pulse moved nothing");
}

/// Model exchange: at a state and inputs set through the C API, the derivatives the FMU returns
/// (and its `der(...)` variables) are the model's `System::rhs`, bit for bit.
pub fn derivatives_are_the_models_rhs<K: FmuKind>(api: Api) {
    use steerfeel_core::{AnySimulator, DynSimulator, Port, SolverConfig, System};
    let mut fmu = Fmu::<K>::model_exchange(api);
    fmu.initialize(0.0);
    let n = K::STATES;
    // A state away from rest (every variable non-zero) and the motor and the other port driven.
    let x: Vec<f64> = (0..n)
        .map(|i| 1e-3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -0.7 })
        .collect();
    let s = unsafe { (fmu.api.enter_continuous_time_mode.unwrap())(fmu.instance) };
    assert_eq!(s, OK, "{:?}", fmu.messages());
    assert_eq!(unsafe { (fmu.api.set_time.unwrap())(fmu.instance, 0.05) }, OK);
    assert_eq!(
        unsafe { (fmu.api.set_continuous_states.unwrap())(fmu.instance, x.as_ptr(), n) },
        OK
    );
    let mut sim = SystemParams::defaults(K::KIND).simulator(SolverConfig::DEFAULT);
    sim.set_state(0.05, &x).unwrap();
    for (port, value) in [
        (Port::MotorTorque, 4.5),
        (Port::DriverTorque, 1.25),
        (Port::RackForce, -300.0),
    ] {
        if sim.set_input(port, value).is_ok() {
            assert_eq!(fmu.set(port.symbol(), value), OK);
        }
    }
    let mut dx = vec![f64::NAN; n];
    assert_eq!(
        unsafe { (fmu.api.get_derivatives.unwrap())(fmu.instance, dx.as_mut_ptr(), n) },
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
        unsafe { (fmu.api.get_continuous_states.unwrap())(fmu.instance, back.as_mut_ptr(), n) },
        OK
    );
    assert_eq!(back, x);
    // A state vector of the wrong length is refused, with the reason logged.
    fmu.take_errors();
    assert_eq!(
        unsafe { (fmu.api.set_continuous_states.unwrap())(fmu.instance, x.as_ptr(), n - 1) },
        ERROR
    );
    assert!(fmu.take_errors().iter().any(|m| m.contains("states given")));
}
