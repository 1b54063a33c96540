//! The SBW car FMU through its FMI 3.0 C API: co-simulation is steerfeel-core's SBW loop under
//! the same held inputs bit for bit (from a start time other than 0, and with the speed changed
//! mid-run); a saved state replays bit for bit; its state is not serialized and model exchange is
//! refused, each with the reason; bad inputs and parameters are refused and change nothing.

mod common;

use common::{Fmu, ERROR, OK};
use steerfeel_core::{
    AnySbwPlant, CarParams, CarPorts, ContactFriction, EpsParams, HwaControl, HwaParams, HwaStrategy, InputSource,
    Road, RwaControl, RwaParams, SbwLoop, SolverConfig,
};
use steerfeel_fmu::SbwCarFmu;

steerfeel_fmu::export_fmi3!(steerfeel_fmu::SbwCarFmu);

type Car = Fmu<SbwCarFmu>;

/// The weave's target: 0.3 rad at 0.2 Hz, and its rate.
fn target(t: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * 0.2;
    (0.3 * (w * t).sin(), 0.3 * w * (w * t).cos())
}

/// The driver the FMU's inputs describe over one step: the target from `since` at its rate.
struct Hold {
    target: f64,
    rate: f64,
    since: f64,
}

impl InputSource<CarPorts> for Hold {
    fn value(&self, t: f64) -> CarPorts {
        CarPorts {
            steering_wheel_target: self.target + self.rate * (t - self.since),
            ..CarPorts::default()
        }
    }

    fn slope(&self, _t: f64) -> CarPorts {
        CarPorts {
            steering_wheel_target: self.rate,
            ..CarPorts::default()
        }
    }
}

/// The loop of the default sets at `speed` [m/s], as `steerfeel feel` builds it.
fn reference_loop(speed: f64) -> SbwLoop {
    let (eps, hwa, rwa, car) = (
        EpsParams::default(),
        HwaParams::default(),
        RwaParams::default(),
        CarParams::default(),
    );
    let road = Road::new(&car.road(), speed).unwrap();
    let tanh = ContactFriction::default();
    let plant = AnySbwPlant::new((&hwa, &tanh), (&rwa, &tanh), car.driver, road);
    SbwLoop::new(
        plant,
        SolverConfig::DEFAULT,
        HwaControl::new(&eps, &hwa, &car, HwaStrategy::DEFAULT, road),
        RwaControl::new(&rwa, &car, speed),
        &car.bus,
        car.hwa_controller.period,
        car.rwa_controller.period,
    )
    .unwrap()
}

const OUTPUTS: [&str; 5] = [
    "steering_wheel_angle",
    "steering_wheel_torque",
    "rack_position",
    "lateral_acceleration",
    "yaw_rate",
];

/// `steps` steps of 1 ms from `start` under the weave's target, the speed set to `new_speed` at
/// step `switch` (if any): the outputs after each step, as bits.
fn run_fmu(fmu: &mut Car, start: f64, from: usize, steps: usize, switch: Option<(usize, f64)>) -> Vec<[u64; 5]> {
    let mut out = Vec::new();
    for k in from..from + steps {
        let t = start + k as f64 * 1e-3;
        if let Some((at, speed)) = switch {
            if k == at {
                assert_eq!(fmu.set("speed", speed), OK);
            }
        }
        let (value, rate) = target(k as f64 * 1e-3);
        assert_eq!(fmu.set("theta_target", value), OK);
        assert_eq!(fmu.set("theta_target_rate", rate), OK);
        assert_eq!(fmu.do_step(t, 1e-3), OK, "{:?}", fmu.messages());
        out.push(OUTPUTS.map(|name| fmu.get(name).to_bits()));
    }
    out
}

#[test]
fn co_simulation_is_the_sbw_loop_bit_for_bit() {
    // The FMU adds the plumbing only: its loop starts at the start time (2 s here), holds the
    // target at its rate over each step, and changes the speed where the input changes.
    let start = 2.0;
    let speed = 100.0 / 3.6;
    let slower = 60.0 / 3.6;
    let mut fmu = Car::co_simulation(api!());
    fmu.initialize(start);
    let got = run_fmu(&mut fmu, start, 0, 800, Some((400, slower)));
    let mut sbw = reference_loop(speed);
    for (k, row) in got.iter().enumerate() {
        if k == 400 {
            sbw.set_speed(slower).unwrap();
        }
        let t = k as f64 * 1e-3;
        let (value, rate) = target(t);
        let hold = Hold {
            target: value,
            rate,
            since: t,
        };
        // The step ends on the controllers' tick (k + 1) h, as `steerfeel feel` samples it.
        sbw.advance_to(&hold, (k + 1) as f64 * 1e-3).unwrap();
        let s = sbw.sample(&hold).plant.car;
        let expected = [
            s.steering_wheel_angle,
            s.steering_wheel_torque,
            s.rack_position,
            s.road.lateral_acceleration,
            s.road.yaw_rate,
        ]
        .map(f64::to_bits);
        assert_eq!(*row, expected, "step {k}");
    }
    // The car moved: the weave turned it.
    assert!(
        f64::from_bits(got[399][3]).abs() > 0.1,
        "{}",
        f64::from_bits(got[399][3])
    );
}

#[test]
fn a_saved_state_replays_bit_for_bit() {
    // Get the state at 0.5 s, run to 1 s, set it back, run again: the loop (plant, stepper,
    // controllers, bus frames) is copied whole.
    let mut fmu = Car::co_simulation(api!());
    fmu.initialize(0.0);
    run_fmu(&mut fmu, 0.0, 0, 500, None);
    let state = fmu.save();
    let first = run_fmu(&mut fmu, 0.0, 500, 500, None);
    assert_eq!(fmu.restore(state), OK, "{:?}", fmu.messages());
    let again = run_fmu(&mut fmu, 0.0, 500, 500, None);
    assert_eq!(first, again);
    // Not serialized: the reason is logged.
    let mut size = 0usize;
    let s = unsafe { (fmu.api.serialized_fmu_state_size.unwrap())(fmu.instance, state, &mut size) };
    assert_eq!(s, ERROR);
    let errors = fmu.take_errors().join("\n");
    assert!(errors.contains("not serialized"), "{errors}");
    fmu.free_state(state);
}

#[test]
fn model_exchange_is_refused_with_the_reason() {
    // The controllers are sampled: the car is co-simulation only.
    let api = api!();
    let log = match Car::instantiate_model_exchange(api) {
        Ok(_) => panic!("model exchange was instantiated"),
        Err(log) => log,
    };
    let entries = log.entries.lock().unwrap();
    assert!(
        entries.iter().any(|(_, _, m)| m.contains("co-simulation only")),
        "{entries:?}"
    );
}

#[test]
fn bad_inputs_and_parameters_are_refused_and_change_nothing() {
    let mut fmu = Car::co_simulation(api!());
    assert_eq!(fmu.set("hwa.steering_wheel.inertia", -1.0), ERROR);
    assert!(fmu.take_errors().join("\n").contains("hwa.steering_wheel.inertia = -1"));
    assert_eq!(fmu.set("sbw.strategy", 7.0), ERROR);
    assert_eq!(fmu.set("sbw.ratio.high_speed", 1.0), ERROR, "below sbw.ratio.low_speed");
    assert!(fmu.take_errors().join("\n").contains("sbw.ratio.high_speed"));
    fmu.initialize(0.0);
    assert_eq!(
        fmu.set("vehicle.mass", 1500.0),
        ERROR,
        "a parameter after initialization"
    );
    for (name, value) in [
        ("theta_target", f64::NAN),
        ("speed", -1.0),
        ("speed", f64::INFINITY),
        ("driver_release", 2.0),
    ] {
        assert_eq!(fmu.set(name, value), ERROR, "{name} = {value}");
        assert!(fmu.take_errors().join("\n").contains(name));
    }
    assert_eq!(fmu.get("speed"), 100.0 / 3.6, "unchanged");
    // A driving car does not stop: the road's mode is the start speed's.
    assert_eq!(fmu.set("speed", 0.0), OK);
    assert_eq!(fmu.do_step(0.0, 1e-3), ERROR);
    assert!(fmu.take_errors().join("\n").contains("stays driving"));
}
