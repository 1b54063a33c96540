//! Stepping the models piece by piece, as a controller, an FMU or a co-simulation master does:
//! through the object-safe `DynSimulator` and through the typed `Stepper`, against the whole-run
//! `simulate`; the stepping layer's errors; and systems and inputs defined by the user.
//!
//! The premise of the bit-for-bit tests: `simulate` is a loop over the same stepper, cut at the
//! input's breakpoints, so advancing the stepper over the same pieces with the same input values
//! performs the same floating-point operations.

use steerfeel::{
    simulate, simulate_from, AnySimulator, CoreError, Dopri5, DynSimulator, Eps, EpsPorts, Error, FromFn, Held, Hwa,
    HwaPorts, InputSource, Inputs, Parameters, Port, PortValues, Rk4, Rodas4, Rwa, SampleCursor, Sampling, Signal,
    Simulator, SolverConfig, Stepper, System, SystemKind, Trajectory,
};

/// The paper's run: 0.5 s sampled every millisecond.
const HALF_SECOND: Sampling = Sampling {
    t_end: 0.5,
    interval: 1e-3,
};

/// The paper's reference pulse: 4.5 N m for 125 ms (Eq. 4.5).
fn torque() -> Signal {
    Signal::pulse(4.5, 0.125)
}

fn params() -> Parameters {
    Parameters::embedded()
}

/// `simulate` of the model of `kind` under `inputs`.
fn simulate_kind(kind: SystemKind, inputs: &Inputs, solver: SolverConfig, sampling: Sampling) -> Trajectory {
    let p = params();
    match kind {
        SystemKind::Eps => simulate(&Eps::new(*p.eps()), inputs, solver, sampling),
        SystemKind::Hwa => simulate(&Hwa::new(*p.hwa()), inputs, solver, sampling),
        SystemKind::Rwa => simulate(&Rwa::new(*p.rwa()), inputs, solver, sampling),
    }
    .unwrap()
}

/// The model of `kind` behind `DynSimulator`, at rest.
fn simulator(kind: SystemKind, solver: SolverConfig) -> AnySimulator {
    let p = params();
    AnySimulator::new(kind, p.eps(), p.hwa(), p.rwa(), solver)
}

/// Steps `sim` from rest one sample interval at a time, holding over each interval the motor
/// torque's value at its start; returns the state at every sample (the first at t = 0).
fn step_held(sim: &mut dyn DynSimulator, motor_torque: &Signal, sampling: Sampling) -> Vec<Vec<f64>> {
    let mut rows = vec![sim.state().to_vec()];
    for k in 1..sampling.count() {
        let (t0, t1) = ((k - 1) as f64 * sampling.interval, k as f64 * sampling.interval);
        // The premise of holding: the torque does not change inside the interval.
        assert!(
            motor_torque.next_breakpoint(t0).is_none_or(|b| b >= t1),
            "the torque jumps inside ({t0}, {t1})"
        );
        sim.set_input(Port::MotorTorque, motor_torque.value(t0)).unwrap();
        sim.advance(t1).unwrap();
        assert_eq!(sim.time(), t1);
        rows.push(sim.state().to_vec());
    }
    rows
}

/// The rows of `traj` equal `rows`, bit for bit.
fn assert_rows_bitwise(traj: &Trajectory, rows: &[Vec<f64>], what: &str) {
    assert_eq!(traj.len(), rows.len(), "{what}: sample count");
    for (k, row) in rows.iter().enumerate() {
        for (i, (a, b)) in traj.row(k).iter().zip(row).enumerate() {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{what}: sample {k}, {}: simulate {a}, stepped {b}",
                traj.names()[i]
            );
        }
    }
}

/// The largest deviation of `rows` from `traj`, per variable, relative to that variable's
/// largest magnitude in `traj`: (positions, velocities).
fn scaled_deviation(traj: &Trajectory, rows: &[Vec<f64>]) -> (f64, f64) {
    let w = traj.width();
    let (mut pos, mut vel) = (0.0f64, 0.0f64);
    for i in 0..w {
        let scale = traj.column(i).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = rows
            .iter()
            .enumerate()
            .map(|(k, r)| (r[i] - traj.row(k)[i]).abs() / scale)
            .fold(0.0, f64::max);
        if i < w / 2 {
            pos = pos.max(worst);
        } else {
            vel = vel.max(worst);
        }
    }
    (pos, vel)
}

/// Guards the run-time layer against drifting from `simulate`: the EPS, the HWA and the RWA
/// under the paper's 4.5 N m, 125 ms pulse (the RWA under the same torque), stepped through
/// `DynSimulator` one 1 ms sample at a time with the pulse's value held over each interval, give
/// exactly (f64 bits) the rows of `simulate` with RK4 at 1e-5 s over 0.5 s.
#[test]
fn dyn_simulator_stepped_per_sample_is_simulate_bit_for_bit_with_rk4() {
    let solver = SolverConfig::Rk4(Rk4 { dt: 1e-5 });
    for kind in SystemKind::ALL {
        let reference = simulate_kind(kind, &Inputs::motor(torque()), solver, HALF_SECOND);
        let mut sim = simulator(kind, solver);
        let rows = step_held(&mut sim, &torque(), HALF_SECOND);
        assert!(rows[500][0].abs() > 1.0, "{kind}: the model must move");
        assert_rows_bitwise(&reference, &rows, kind.name());
    }
}

/// Drives a typed stepper from rest over the input's smooth pieces (cut at its breakpoints) with
/// `advance_sampled`, with the input as given or with each piece's value held (`held`); returns
/// the samples.
fn piecewise<S: System<N>, St: Stepper<N>, const N: usize>(
    sys: &S,
    inputs: &Inputs,
    mut stepper: St,
    sampling: Sampling,
    held: bool,
) -> Vec<Vec<f64>> {
    stepper.reset();
    let mut rows = vec![stepper.state().to_vec()];
    let mut cursor = SampleCursor::after_start(sampling);
    let mut t = 0.0;
    while t < sampling.t_end {
        let end = InputSource::<S::Input>::next_breakpoint(inputs, t)
            .filter(|&b| b < sampling.t_end)
            .unwrap_or(sampling.t_end);
        let mut record = |k: usize, ts: f64, x: &[f64; N]| {
            assert_eq!(k, rows.len(), "samples in order");
            assert_eq!(ts, sampling.time(k));
            rows.push(x.to_vec());
        };
        if held {
            let u: S::Input = inputs.value(t);
            stepper.advance_sampled(sys, &Held(u), end, &mut cursor, &mut record)
        } else {
            stepper.advance_sampled(sys, inputs, end, &mut cursor, &mut record)
        }
        .unwrap();
        assert_eq!(stepper.time(), end);
        t = end;
    }
    assert_eq!(rows.len(), sampling.count());
    rows
}

/// Guards the error-controlled steppers' stepwise use: Dopri5 and Rodas4 (rtol 1e-6, atol 1e-8)
/// driven piece by piece with `advance_sampled` between the pulse's breakpoints (0 to 0.125 s,
/// 0.125 to 0.5 s), under the signals themselves or under each piece's value held, reproduce
/// `simulate` bit for bit on all three models.
#[test]
fn typed_adaptive_steppers_between_breakpoints_are_simulate_bit_for_bit() {
    let p = params();
    let inputs = Inputs::motor(torque());
    for solver in [
        SolverConfig::Dopri5(Dopri5::new(1e-6, 1e-8).unwrap()),
        SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap()),
    ] {
        for held in [false, true] {
            let what = format!("{solver}, held {held}");
            let (eps, hwa, rwa) = (Eps::new(*p.eps()), Hwa::new(*p.hwa()), Rwa::new(*p.rwa()));
            let reference = simulate(&eps, &inputs, solver, HALF_SECOND).unwrap();
            assert_rows_bitwise(
                &reference,
                &piecewise(&eps, &inputs, solver.stepper(), HALF_SECOND, held),
                &format!("eps, {what}"),
            );
            let reference = simulate(&hwa, &inputs, solver, HALF_SECOND).unwrap();
            assert_rows_bitwise(
                &reference,
                &piecewise(&hwa, &inputs, solver.stepper(), HALF_SECOND, held),
                &format!("hwa, {what}"),
            );
            let reference = simulate(&rwa, &inputs, solver, HALF_SECOND).unwrap();
            assert_rows_bitwise(
                &reference,
                &piecewise(&rwa, &inputs, solver.stepper(), HALF_SECOND, held),
                &format!("rwa, {what}"),
            );
        }
    }
}

/// Guards the accuracy of co-simulation with the error-controlled solvers: stepping each 1 ms
/// through `DynSimulator` with held inputs restarts the solver every millisecond (fresh first
/// step), so its steps differ from `simulate`'s and so do the bits, but both are solutions to the
/// same tolerance, rtol 1e-6. Bounds, of each variable's range over the run:
///
/// * positions 1e-5 = 10 rtol (measured up to 1.2e-6, Dopri5 on the RWA): each solution is
///   within a few rtol of the exact one, the local tolerance accumulated over the run;
/// * velocities 1e-3 = 1000 rtol (measured up to 2.6e-4, Rodas4 on the EPS, in omega_ww and
///   omega_wg): the worm and wheel rates carry the flank chatter of the contact (modes of 2.7e3 to
///   1.4e4 rad/s, a small part of their range), which the error control follows to rtol of the
///   rates' magnitude only, and `simulate`'s samples inside a step come from the dense output
///   (cubic Hermite for Rodas4), least accurate on those oscillations (see tests/solvers.rs);
///   the stepped run's samples are step ends.
#[test]
fn dyn_simulator_stepped_per_sample_stays_close_to_simulate_with_adaptive_solvers() {
    for solver in [
        SolverConfig::Dopri5(Dopri5::new(1e-6, 1e-8).unwrap()),
        SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap()),
    ] {
        for kind in SystemKind::ALL {
            let reference = simulate_kind(kind, &Inputs::motor(torque()), solver, HALF_SECOND);
            let mut sim = simulator(kind, solver);
            let rows = step_held(&mut sim, &torque(), HALF_SECOND);
            let (pos, vel) = scaled_deviation(&reference, &rows);
            eprintln!("{solver}, {kind}: positions {pos:.1e}, velocities {vel:.1e} of the range");
            assert!(
                pos <= 1e-5 && vel <= 1e-3,
                "{solver}, {kind}: stepped per sample deviates from simulate by {pos:e} (positions), \
                 {vel:e} (velocities) of the range"
            );
        }
    }
}

/// Guards the port check: the HWA has no rack (Eqs. 3.6 to 3.9), so a rack force is refused with
/// an error naming the port and the system, through `DynSimulator` and through `simulate` alike,
/// and is not silently dropped; likewise a driver torque on the RWA, which has no steering wheel.
/// The EPS takes all three.
#[test]
fn a_port_the_model_lacks_is_an_error_naming_it() {
    let rk4 = SolverConfig::Rk4(Rk4 { dt: 1e-5 });
    let mut hwa = simulator(SystemKind::Hwa, rk4);
    assert_eq!(hwa.ports(), &[Port::MotorTorque, Port::DriverTorque]);
    hwa.set_input(Port::MotorTorque, 2.0).unwrap();
    let err = hwa.set_input(Port::RackForce, 100.0).unwrap_err();
    assert!(
        matches!(
            err,
            CoreError::NoSuchPort {
                system: "HWA",
                port: Port::RackForce,
                ..
            }
        ),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(msg.contains("rack_force") && msg.contains("HWA"), "{msg}");
    assert!(hwa.input(Port::RackForce).is_err());
    assert_eq!(
        hwa.input(Port::MotorTorque).unwrap(),
        2.0,
        "the held inputs are untouched"
    );

    let with_rack_force = Inputs {
        rack_force: Signal::Step {
            amplitude: 100.0,
            start: 0.1,
        },
        ..Inputs::motor(torque())
    };
    match simulate(&Hwa::new(*params().hwa()), &with_rack_force, rk4, HALF_SECOND) {
        Err(
            err @ Error::Stepping(CoreError::NoSuchPort {
                system: "HWA",
                port: Port::RackForce,
                ..
            }),
        ) => assert!(err.to_string().contains("rack_force"), "{err}"),
        other => panic!("expected Error::Stepping(NoSuchPort), got {other:?}"),
    }

    let mut rwa = simulator(SystemKind::Rwa, rk4);
    assert!(matches!(
        rwa.set_input(Port::DriverTorque, 1.0),
        Err(CoreError::NoSuchPort {
            system: "RWA",
            port: Port::DriverTorque,
            ..
        })
    ));
    let with_driver = Inputs {
        driver_torque: Signal::pulse(1.0, 0.1),
        ..Inputs::default()
    };
    assert!(matches!(
        simulate(&Rwa::new(*params().rwa()), &with_driver, rk4, HALF_SECOND),
        Err(Error::Stepping(CoreError::NoSuchPort {
            port: Port::DriverTorque,
            ..
        }))
    ));

    let mut eps = simulator(SystemKind::Eps, rk4);
    for (i, port) in Port::ALL.into_iter().enumerate() {
        eps.set_input(port, i as f64 + 1.0).unwrap();
        assert_eq!(eps.input(port).unwrap(), i as f64 + 1.0);
    }
}

/// Guards the stepping layer's state handling: `set_state` then `advance` repeats a stretch of
/// the run bit for bit; `reset` is rest at t = 0 with zero inputs (so nothing moves); an advance
/// backwards in time and slices of the wrong length are errors that leave the simulator as it
/// was.
#[test]
fn set_state_reset_and_misuse() {
    let mut sim = simulator(SystemKind::Eps, SolverConfig::Rk4(Rk4 { dt: 1e-5 }));
    sim.set_input(Port::MotorTorque, 4.5).unwrap();
    sim.advance(0.05).unwrap();
    let (t_mid, x_mid) = (sim.time(), sim.state().to_vec());
    sim.advance(0.1).unwrap();
    let x_end = sim.state().to_vec();
    assert_ne!(x_mid, x_end);
    // Round trip: back to the saved state, the same stretch again.
    sim.set_state(t_mid, &x_mid).unwrap();
    assert_eq!((sim.time(), sim.state()), (t_mid, &x_mid[..]));
    sim.advance(0.1).unwrap();
    assert!(
        sim.state().iter().zip(&x_end).all(|(a, b)| a.to_bits() == b.to_bits()),
        "the repeated stretch differs"
    );
    // Advancing to the present is a no-op.
    sim.advance(0.1).unwrap();
    assert_eq!(sim.state(), &x_end[..]);

    // Backwards: an error naming both times; nothing changes.
    let err = sim.advance(0.09).unwrap_err();
    assert_eq!(
        err,
        CoreError::Backwards {
            time: 0.1,
            requested: 0.09
        }
    );
    assert_eq!((sim.time(), sim.state()), (0.1, &x_end[..]));
    // Wrong lengths: state, inputs, interpolation end.
    assert_eq!(
        sim.set_state(0.0, &[0.0; 3]).unwrap_err(),
        CoreError::Length {
            what: "state",
            expected: 10,
            got: 3
        }
    );
    assert!(matches!(
        sim.set_inputs(&[1.0]),
        Err(CoreError::Length {
            expected: 3,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        sim.advance_interpolated(0.2, &[1.0, 2.0]),
        Err(CoreError::Length {
            expected: 3,
            got: 2,
            ..
        })
    ));
    assert_eq!((sim.time(), sim.state()), (0.1, &x_end[..]));
    assert_eq!(sim.input(Port::MotorTorque).unwrap(), 4.5);
    // In port order.
    sim.set_inputs(&[1.0, 2.0, 3.0]).unwrap();
    assert_eq!(
        Port::ALL.map(|p| sim.input(p).unwrap()),
        [1.0, 2.0, 3.0],
        "set_inputs is in ports() order"
    );
    let mut hwa = simulator(SystemKind::Hwa, SolverConfig::default());
    assert!(matches!(
        hwa.set_inputs(&[1.0, 2.0, 3.0]),
        Err(CoreError::Length {
            expected: 2,
            got: 3,
            ..
        })
    ));

    // Reset: rest at t = 0 with zero inputs, an equilibrium, so nothing moves, exactly.
    sim.reset();
    assert_eq!(sim.time(), 0.0);
    assert!(sim.state().iter().all(|&v| v == 0.0));
    assert!(Port::ALL.iter().all(|&p| sim.input(p).unwrap() == 0.0));
    sim.advance(0.05).unwrap();
    assert!(
        sim.state().iter().all(|&v| v == 0.0),
        "moved after reset: {:?}",
        sim.state()
    );

    // The typed stepper refuses to go backwards too.
    let eps = Eps::new(*params().eps());
    let mut stepper = Rk4 { dt: 1e-5 }.stepper::<10>();
    stepper.advance_to(&eps, &Held(EpsPorts::default()), 0.01).unwrap();
    assert!(matches!(
        stepper.advance_to(&eps, &Held(EpsPorts::default()), 0.0),
        Err(CoreError::Backwards { .. })
    ));
}

/// The one input port of the oscillator below: a force [N], at the rack-force port.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Force {
    force: f64,
}

impl PortValues for Force {
    const PORTS: &'static [Port] = &[Port::RackForce];

    fn get(&self, port: Port) -> Option<f64> {
        (port == Port::RackForce).then_some(self.force)
    }

    fn set(&mut self, port: Port, value: f64) -> bool {
        let ours = port == Port::RackForce;
        if ours {
            self.force = value;
        }
        ours
    }

    fn from_fn(mut f: impl FnMut(Port) -> f64) -> Self {
        Self {
            force: f(Port::RackForce),
        }
    }
}

/// A user's own system: the damped linear oscillator `m x'' + c x' + k x = F`, with nothing but
/// `rhs` (the Jacobian and the input rate are the trait's finite differences).
struct Oscillator {
    mass: f64,
    damping: f64,
    stiffness: f64,
}

impl System<2> for Oscillator {
    type Input = Force;

    fn name(&self) -> &'static str {
        "oscillator"
    }

    fn state_names(&self) -> [&'static str; 2] {
        ["x", "v"]
    }

    fn rhs(&self, _t: f64, x: &[f64; 2], u: &Force, dx: &mut [f64; 2]) {
        dx[0] = x[1];
        dx[1] = (u.force - self.damping * x[1] - self.stiffness * x[0]) / self.mass;
    }
}

impl Oscillator {
    /// 3 Hz, 5 % of critical damping, 1 kg.
    fn new() -> Self {
        let omega = 2.0 * std::f64::consts::PI * 3.0;
        Self {
            mass: 1.0,
            damping: 2.0 * 0.05 * omega,
            stiffness: omega * omega,
        }
    }

    /// (natural frequency, damping ratio, damped frequency).
    fn modes(&self) -> (f64, f64, f64) {
        let wn = (self.stiffness / self.mass).sqrt();
        let zeta = self.damping / (2.0 * (self.stiffness * self.mass).sqrt());
        (wn, zeta, wn * (1.0 - zeta * zeta).sqrt())
    }

    /// The exact (x, v) from rest under a force step `f` at `t0`.
    fn step_response(&self, f: f64, t0: f64, t: f64) -> (f64, f64) {
        if t < t0 {
            return (0.0, 0.0);
        }
        let (wn, zeta, wd) = self.modes();
        let (tau, s) = (t - t0, (1.0 - zeta * zeta).sqrt());
        let e = (-zeta * wn * tau).exp();
        let x = f / self.stiffness * (1.0 - e * ((wd * tau).cos() + zeta / s * (wd * tau).sin()));
        let v = f / self.stiffness * wn / s * e * (wd * tau).sin();
        (x, v)
    }

    /// The exact (x, v) of the free motion from (x0, 0).
    fn free_response(&self, x0: f64, t: f64) -> (f64, f64) {
        let (wn, zeta, wd) = self.modes();
        let s = (1.0 - zeta * zeta).sqrt();
        let e = (-zeta * wn * t).exp();
        (
            x0 * e * ((wd * t).cos() + zeta / s * (wd * t).sin()),
            -x0 * wn / s * e * (wd * t).sin(),
        )
    }
}

/// Guards the extension point of `System`: a user-defined system with its own port type and only
/// `rhs` runs under the default solver (Dopri5) and under Rodas4 with the finite-difference
/// Jacobian, under a force step (a breakpoint of the input) and from a displaced start, and
/// matches the closed-form solution over 2 s (6 periods): within 1e-5 of the amplitude in x and
/// 1e-5 of the peak speed in v at every sample. Both solvers run at rtol 1e-6, atol 1e-8; their
/// global error over 6 periods is the local tolerance accumulated (measured up to 8.7e-7, Rodas4
/// on the free motion), while a wrong input handling (a step taken across the force's breakpoint,
/// a force on the wrong port) or a wrong Jacobian sign is off by percent.
/// The run-time layer takes the same system: its force port is its only port.
#[test]
fn a_user_defined_system_runs_under_every_solver_and_matches_its_closed_form() {
    let osc = Oscillator::new();
    let (f, t0) = (10.0, 0.2);
    let sampling = Sampling {
        t_end: 2.0,
        interval: 1e-3,
    };
    let step = Inputs {
        rack_force: Signal::Step {
            amplitude: f,
            start: t0,
        },
        ..Inputs::default()
    };
    let (wn, zeta, _) = osc.modes();
    let x_scale = 2.0 * f / osc.stiffness; // the step response overshoots to ~2 F / k
    let v_scale = x_scale * wn;
    for solver in [
        SolverConfig::default(),
        SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap()),
    ] {
        let check = |traj: &Trajectory, exact: &dyn Fn(f64) -> (f64, f64), what: &str| {
            let (mut ex, mut ev) = (0.0f64, 0.0f64);
            for (k, &t) in traj.times().iter().enumerate() {
                let (x, v) = exact(t);
                ex = ex.max((traj.row(k)[0] - x).abs() / x_scale);
                ev = ev.max((traj.row(k)[1] - v).abs() / v_scale);
            }
            eprintln!("{solver}, {what}: x {ex:.1e}, v {ev:.1e}");
            assert!(
                ex <= 1e-5 && ev <= 1e-5,
                "{solver}, {what}: off the closed form by {ex:e} (x, of the amplitude), {ev:e} (v, of the peak speed)"
            );
        };
        let traj = simulate(&osc, &step, solver, sampling).unwrap();
        check(&traj, &|t| osc.step_response(f, t0, t), "force step");
        let free = simulate_from(&osc, &Held(Force::default()), solver, [x_scale, 0.0], sampling).unwrap();
        check(&free, &|t| osc.free_response(x_scale, t), "free motion");
        assert!(zeta < 0.1, "lightly damped: the test follows several periods");
    }
    // Through the run-time layer: the force port is the only one.
    let mut sim = Simulator::new(Oscillator::new(), SolverConfig::default());
    assert_eq!(sim.ports(), &[Port::RackForce]);
    assert_eq!(sim.name(), "oscillator");
    assert!(matches!(
        sim.set_input(Port::MotorTorque, 1.0),
        Err(CoreError::NoSuchPort {
            system: "oscillator",
            ..
        })
    ));
    sim.set_input(Port::RackForce, f).unwrap();
    sim.advance(0.5).unwrap();
    let (x, _) = osc.step_response(f, 0.0, 0.5);
    assert!(
        (sim.state()[0] - x).abs() <= 1e-5 * x_scale,
        "stepped: {} vs {x}",
        sim.state()[0]
    );
}

/// Guards closures as inputs (`FromFn`): a ramp of the HWA's motor torque written as a closure
/// gives the trajectory of the equivalent `Signal::Ramp`. Both give the same values at the same
/// times, so under the default solver (Dopri5, which uses no input slopes) the runs are equal bit
/// for bit; Rodas4 also uses the inputs' slopes, exact for the signal and a forward difference
/// for the closure (relative error ~1e-9), which moves the error estimates and so, here and
/// there, a step: the runs are then two solutions to rtol 1e-6 with different steps, within 1e-6
/// of each variable's range for the positions (measured 7e-8) and 1e-4 for the velocities
/// (measured 1.4e-5, in the flank chatter; see the bounds of the co-simulation test above).
#[test]
fn a_closure_input_gives_the_trajectory_of_the_equivalent_signal() {
    let hwa = Hwa::new(*params().hwa());
    let rate = 10.0; // N m/s
    let signal = Inputs::motor(Signal::Ramp {
        rate,
        start: 0.0,
        end: f64::INFINITY,
    });
    let closure = FromFn(|t: f64| HwaPorts {
        motor_torque: rate * t,
        driver_torque: 0.0,
    });
    let sampling = Sampling {
        t_end: 0.3,
        interval: 1e-3,
    };
    let a = simulate(&hwa, &signal, SolverConfig::default(), sampling).unwrap();
    let b = simulate(&hwa, &closure, SolverConfig::default(), sampling).unwrap();
    assert!(a.row(300)[0] > 0.1, "the ramp must turn the wheel");
    let rows = |t: &Trajectory| (0..t.len()).map(|k| t.row(k).to_vec()).collect::<Vec<_>>();
    assert_rows_bitwise(&a, &rows(&b), "default solver");
    let rodas4 = SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap());
    let a = simulate(&hwa, &signal, rodas4, sampling).unwrap();
    let b = simulate(&hwa, &closure, rodas4, sampling).unwrap();
    let (pos, vel) = scaled_deviation(&a, &rows(&b));
    assert!(
        pos <= 1e-6 && vel <= 1e-4,
        "Rodas4: closure and signal differ by {pos:e} (positions), {vel:e} (velocities) of the range"
    );
}

/// The object-safe Jacobians an FMU's directional derivatives use: `jacobian` against five-point
/// central differences of `derivatives` in each state (step 1e-4, truncation O(h^4)), within
/// 1e-6 of the column's largest entry plus the difference's rounding bound 3 eps |f| / h (the
/// worm's small inertia makes |f| ~ 1e6, so an entry that is zero reads as a few 1e-6);
/// `input_sensitivity` against the difference of `derivatives` for a unit change of the input
/// (exact up to rounding: the models are linear in their inputs, Eqs. 3.1-3.13).
#[test]
fn dyn_simulator_jacobians_match_differences_of_the_derivatives() {
    for kind in SystemKind::ALL {
        let mut sim = simulator(kind, SolverConfig::DEFAULT);
        let n = sim.state().len();
        let x0: Vec<f64> = (0..n)
            .map(|i| 0.01 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -3.0 })
            .collect();
        sim.set_state(0.0, &x0).unwrap();
        for (k, &port) in sim.ports().iter().enumerate() {
            sim.set_input(port, 0.7 * (k as f64 + 1.0)).unwrap();
        }
        let mut jac = vec![0.0; n * n];
        sim.jacobian(&mut jac).unwrap();
        let derivatives_at = |sim: &mut AnySimulator, x: &[f64]| {
            sim.set_state(0.0, x).unwrap();
            let mut dx = vec![0.0; n];
            sim.derivatives(&mut dx).unwrap();
            dx
        };
        let h = 1e-4;
        for j in 0..n {
            let mut at = |offset: f64| {
                let mut y = x0.clone();
                y[j] += offset;
                derivatives_at(&mut sim, &y)
            };
            let (f2, f1, b1, b2) = (at(2.0 * h), at(h), at(-h), at(-2.0 * h));
            let column: Vec<f64> = (0..n)
                .map(|i| (-f2[i] + 8.0 * f1[i] - 8.0 * b1[i] + b2[i]) / (12.0 * h))
                .collect();
            let scale = column.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                let f_max = [&f2, &f1, &b1, &b2].iter().fold(0.0f64, |m, f| m.max(f[i].abs()));
                let allowed = 1e-6 * scale + 3.0 * f64::EPSILON * f_max / h;
                assert!(
                    (jac[i * n + j] - column[i]).abs() <= allowed,
                    "{kind}: J[{i}][{j}] = {} against {}",
                    jac[i * n + j],
                    column[i]
                );
            }
        }
        sim.set_state(0.0, &x0).unwrap();
        for &port in sim.ports() {
            let mut column = vec![0.0; n];
            sim.input_sensitivity(port, &mut column).unwrap();
            let before = derivatives_at(&mut sim, &x0);
            let u = sim.input(port).unwrap();
            sim.set_input(port, u + 1.0).unwrap();
            let after = derivatives_at(&mut sim, &x0);
            sim.set_input(port, u).unwrap();
            let scale = column.iter().fold(0.0f64, |m: f64, v: &f64| m.max(v.abs()));
            assert!(scale > 0.0, "{kind}: {port:?} moves nothing");
            for i in 0..n {
                assert!(
                    (column[i] - (after[i] - before[i])).abs() <= 1e-9 * scale.max(before[i].abs()),
                    "{kind}: d f_{i} / d {port:?} = {} against {}",
                    column[i],
                    after[i] - before[i]
                );
            }
        }
        let mut short = vec![0.0; n - 1];
        assert!(sim.jacobian(&mut short).is_err());
        assert!(sim.input_sensitivity(sim.ports()[0], &mut short).is_err());
    }
    // The HWA has no rack force port.
    let sim = simulator(SystemKind::Hwa, SolverConfig::DEFAULT);
    let mut column = vec![0.0; sim.state().len()];
    assert!(sim.input_sensitivity(Port::RackForce, &mut column).is_err());
}

/// The inputs of the paper's pulse that ask the run to stop once `steps_left` steps have asked.
struct StopAfter {
    inputs: Inputs,
    steps_left: std::cell::Cell<u32>,
}

impl InputSource<EpsPorts> for StopAfter {
    fn value(&self, t: f64) -> EpsPorts {
        InputSource::<EpsPorts>::value(&self.inputs, t)
    }
    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        InputSource::<EpsPorts>::next_breakpoint(&self.inputs, after)
    }
    fn stop_requested(&self) -> bool {
        let left = self.steps_left.get();
        self.steps_left.set(left.saturating_sub(1));
        left == 0
    }
}

/// A stop request (a notebook's Ctrl-C) ends an advance before its next step, under every
/// solver: `CoreError::Stopped` at the stepper's time, the state of the last step kept (RK4:
/// after exactly 100 steps of 10 us, bit for bit the state a plain run has there).
#[test]
fn a_stop_request_ends_the_advance_before_the_next_step_with_the_state_kept() {
    let eps = Eps::new(*params().eps());
    for solver in [
        SolverConfig::Rk4(Rk4::new(1e-5).unwrap()),
        SolverConfig::Dopri5(Dopri5::new(1e-6, 1e-8).unwrap()),
        SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap()),
    ] {
        let source = StopAfter {
            inputs: Inputs::motor(torque()),
            steps_left: std::cell::Cell::new(100),
        };
        let mut stepper = solver.stepper::<10>();
        let e = stepper.advance_to(&eps, &source, 0.5).unwrap_err();
        let CoreError::Stopped { time } = e else {
            panic!("{solver:?}: {e}")
        };
        assert_eq!(time, stepper.time(), "{solver:?}");
        assert!(time > 0.0 && time < 0.5, "{solver:?}: stopped at {time}");
        assert!(stepper.state().iter().all(|v| v.is_finite()));
        if let SolverConfig::Rk4(_) = solver {
            assert!((time - 1e-3).abs() < 1e-15, "{time}");
            let mut plain = solver.stepper::<10>();
            plain.advance_to(&eps, &Inputs::motor(torque()), time).unwrap();
            assert_eq!(plain.state(), stepper.state());
        }
        assert!(e.to_string().contains("stopped on request"), "{e}");
    }
}
