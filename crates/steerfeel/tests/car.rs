//! The closed-loop cars of the steering-feel comparison: what the loop must conserve (with the
//! controllers off and no road, the HWA and RWA are the open-loop models bit for bit), zero
//! input at rest, mirror images, the end stop holding the rack, the EPS reproduced by the SBW car
//! in the weave, and a latency that destabilises the loop (of the boost curve alone) reported
//! rather than written as NaN.

mod common;

use common::boost_curve_alone;
use steerfeel::feel::{
    run_eps_car, run_feel, run_sbw_car, AngleTarget, FeelConfig, Figures, LoopOutcome, Manoeuvre, ManoeuvrePlan,
    SbwOptions,
};
use steerfeel::{
    embedded_car_params, simulate, Assist, CarParams, CarPorts, Driver, EndStop, Eps, EpsCar, EpsPorts, FromFn, Hwa,
    HwaPorts, HwaStrategy, Parameters, Rk4, Road, RoadMode, Rwa, RwaPorts, Sampling, SbwPlant, SbwPorts, SolverConfig,
};

/// Half a second sampled every millisecond, under RK4 at the paper's step: every model sees the
/// same stage times, so equal arithmetic is equal bits.
const HALF_SECOND: Sampling = Sampling {
    t_end: 0.5,
    interval: 1e-3,
};

fn rk4() -> SolverConfig {
    Rk4::new(1e-5).unwrap().into()
}

/// The emulation strategy (the EPS in the controller on the rack force as it arrives).
const EMULATION: SbwOptions = SbwOptions {
    strategy: HwaStrategy::Emulation,
    solver: SolverConfig::DEFAULT,
};

/// A driver that only gives its torque (no angle feedback).
const TORQUE_DRIVER: Driver = Driver {
    stiffness: 0.0,
    damping: 0.0,
};

#[test]
fn with_the_controllers_off_and_no_road_the_sbw_plant_is_the_open_loop_hwa_and_rwa_bit_for_bit() {
    // Physics: the HWA and RWA are joined only by the bus; with the bus silent (motor torques
    // given open loop) and no road on the rack (inside its travel the end stops give 0 N), each
    // half of the plant is its open-loop model, and RK4 does the same arithmetic on it.
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let plant = SbwPlant::new(p.hwa(), p.rwa(), TORQUE_DRIVER, Road::unloaded(&car.road()));
    let whole = FromFn(|t: f64| SbwPorts {
        hwa_motor_torque: 0.2 * (7.0 * t).sin(),
        rwa_motor_torque: 0.15 * (5.0 * t).sin(),
        driver_torque: (3.0 * t).cos(),
        steering_wheel_target: 0.0,
        driver_release: 0.0,
    });
    let hwa_alone = FromFn(|t: f64| HwaPorts {
        motor_torque: 0.2 * (7.0 * t).sin(),
        driver_torque: (3.0 * t).cos(),
    });
    let rwa_alone = FromFn(|t: f64| RwaPorts {
        motor_torque: 0.15 * (5.0 * t).sin(),
        rack_force: 0.0,
    });
    let joined = simulate(&plant, &whole, rk4(), HALF_SECOND).unwrap();
    let hwa = simulate(&Hwa::new(*p.hwa()), &hwa_alone, rk4(), HALF_SECOND).unwrap();
    let rwa = simulate(&Rwa::new(*p.rwa()), &rwa_alone, rk4(), HALF_SECOND).unwrap();
    let rack_travel = (0..joined.len())
        .map(|k| joined.row(k)[SbwPlant::RWA + Rwa::RACK_POSITION].abs())
        .fold(0.0, f64::max);
    assert!(
        rack_travel > 1e-3 && rack_travel < car.end_stop.travel,
        "the rack moves, inside its travel: {rack_travel}"
    );
    for k in 0..joined.len() {
        let row = joined.row(k);
        assert_eq!(&row[..8], hwa.row(k), "HWA at sample {k}");
        assert_eq!(&row[SbwPlant::RWA..SbwPlant::ROAD], rwa.row(k), "RWA at sample {k}");
    }
}

#[test]
fn with_no_assist_no_road_and_a_torque_driver_the_eps_car_is_the_open_loop_eps_bit_for_bit() {
    // Physics: the car adds the assist (zero gain: 0 N m), the driver law (zero gains: the torque
    // given) and the road (none: 0 N) to the EPS's inputs, each exactly zero.
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let assist = Assist {
        gain: 0.0,
        ..car.assist
    };
    let model = EpsCar::new(p.eps(), assist, TORQUE_DRIVER, Road::unloaded(&car.road()));
    let u = |t: f64| (0.2 * (7.0 * t).sin(), 0.5 * (3.0 * t).cos());
    let in_car = FromFn(|t: f64| CarPorts {
        motor_torque: u(t).0,
        driver_torque: u(t).1,
        steering_wheel_target: 0.0,
        driver_release: 0.0,
    });
    let alone = FromFn(|t: f64| EpsPorts {
        motor_torque: u(t).0,
        driver_torque: u(t).1,
        rack_force: 0.0,
    });
    let a = simulate(&model, &in_car, rk4(), HALF_SECOND).unwrap();
    let b = simulate(&Eps::new(*p.eps()), &alone, rk4(), HALF_SECOND).unwrap();
    for k in 0..a.len() {
        assert_eq!(&a.row(k)[..10], b.row(k), "EPS at sample {k}");
    }
}

fn weave() -> (Parameters, CarParams, ManoeuvrePlan) {
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    (p, car, plan)
}

#[test]
fn both_cars_stay_exactly_at_rest_under_a_zero_target() {
    // Physics: straight ahead with no steering is an equilibrium of both cars (every force law
    // is odd and zero at zero); the controllers, the bus and the solvers must keep it exactly.
    let (p, car, mut plan) = weave();
    plan.target = AngleTarget::Sine {
        amplitude: 0.0,
        frequency: 0.2,
    };
    plan.duration = 2.0;
    plan.window = (0.0, 2.0);
    let eps = run_eps_car(&p, &car, &plan, SolverConfig::default()).unwrap();
    let (sbw, outcome) = run_sbw_car(&p, &car, &plan, &SbwOptions::default()).unwrap();
    assert_eq!(outcome, LoopOutcome::Stable);
    for h in [&eps, &sbw] {
        for (name, column) in h.columns() {
            if name != "t" {
                assert!(column.iter().all(|&v| v == 0.0), "{name} moved");
            }
        }
    }
}

#[test]
fn a_mirror_image_weave_gives_the_mirror_image_of_both_cars() {
    // Physics: every part of both cars is odd (friction tanh, Dahl scrub, boost curve, end
    // stops, linear tyres and controllers), and the adaptive solvers' error norms see |x|: a
    // weave that starts to the right is the left-first weave negated, bit for bit.
    let (p, car, mut plan) = weave();
    plan.duration = 3.0;
    let mut mirrored = plan;
    if let AngleTarget::Sine { amplitude, frequency } = plan.target {
        mirrored.target = AngleTarget::Sine {
            amplitude: -amplitude,
            frequency,
        };
    }
    let left = run_eps_car(&p, &car, &plan, SolverConfig::default()).unwrap();
    let right = run_eps_car(&p, &car, &mirrored, SolverConfig::default()).unwrap();
    let (sbw_left, _) = run_sbw_car(&p, &car, &plan, &SbwOptions::default()).unwrap();
    let (sbw_right, _) = run_sbw_car(&p, &car, &mirrored, &SbwOptions::default()).unwrap();
    for (a, b) in [(&left, &right), (&sbw_left, &sbw_right)] {
        for ((name, x), (_, y)) in a.columns().into_iter().zip(b.columns()) {
            if name == "t" {
                continue;
            }
            assert!(x.iter().zip(y).all(|(u, v)| *u == -*v), "{name} is not mirrored");
        }
    }
}

#[test]
fn the_end_stop_holds_the_rack_within_its_travel_plus_its_compliance() {
    // Physics: at standstill a driver holding 10 N m, with the assist's 4.5 N m of motor torque
    // through the worm, pushes the rack through the scrub (7.5 kN at most) into its end stop. At
    // the deepest point the rack is at rest, so the stop's force is its spring's alone: the rack
    // stands at most x_max + F / k_es beyond centre, about a millimetre here (the stop's damper
    // adds nothing at rest; 1 um allows for the sample missing the deepest instant). The rack
    // meets the stop at speed, so it goes in deeper than the static push would take it: a few
    // millimetres, not the centimetres a soft stop would let through.
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let road = Road::new(&car.road(), 0.0).unwrap();
    let model = EpsCar::new(p.eps(), car.assist, TORQUE_DRIVER, road);
    let hold = FromFn(|_t: f64| CarPorts {
        driver_torque: 10.0,
        ..CarPorts::default()
    });
    let traj = simulate(
        &model,
        &hold,
        SolverConfig::default(),
        Sampling {
            t_end: 3.0,
            interval: 1e-3,
        },
    )
    .unwrap();
    let EndStop { travel, stiffness, .. } = car.end_stop;
    let mut deepest: f64 = 0.0;
    let mut largest_force: f64 = 0.0;
    for k in 0..traj.len() {
        let x: [f64; 14] = traj.row(k).try_into().unwrap();
        let out = model.outputs(traj.times()[k], &x, &hold.0(traj.times()[k]));
        deepest = deepest.max(x[4].abs());
        largest_force = largest_force.max(out.road.end_stop_force.abs());
    }
    assert!(deepest > travel, "the rack reached the stop: {deepest}");
    assert!(
        deepest <= travel + largest_force / stiffness + 1e-6,
        "{deepest} > {travel} + {largest_force} / {stiffness}"
    );
    assert!(deepest < travel + 5e-3, "a stiff stop: {deepest}");
}

#[test]
fn the_sbw_car_with_the_emulation_strategy_feels_as_the_eps_car_in_the_weave() {
    // The criterion: with zero latency, ideal sensors and the paper's strategy with the
    // matching, every weave figure of the SBW car within 10 % of the EPS car's (today the
    // largest difference is 2.4 %, the angle hysteresis: the sampled loop's millisecond).
    let (p, car, _) = weave();
    let report = run_feel(&p, &car, &FeelConfig::default()).unwrap();
    assert!(report.sbw.stability.stable);
    let (Figures::Weave(eps), Some(Figures::Weave(sbw))) = (report.eps, report.sbw.sbw) else {
        panic!("weave figures for both cars");
    };
    let pairs = [
        ("torque_at_0g", eps.torque_at_0g, sbw.torque_at_0g),
        ("torque_dead_band", eps.torque_dead_band, sbw.torque_dead_band),
        ("torque_gradient_0g", eps.torque_gradient_0g, sbw.torque_gradient_0g),
        (
            "torque_gradient_01g",
            eps.torque_gradient_01g.unwrap(),
            sbw.torque_gradient_01g.unwrap(),
        ),
        (
            "lateral_acceleration_at_0nm",
            eps.lateral_acceleration_at_0nm,
            sbw.lateral_acceleration_at_0nm,
        ),
        ("steering_stiffness", eps.steering_stiffness, sbw.steering_stiffness),
        ("torque_hysteresis", eps.torque_hysteresis, sbw.torque_hysteresis),
        ("angle_hysteresis", eps.angle_hysteresis, sbw.angle_hysteresis),
        ("friction_torque", eps.friction_torque, sbw.friction_torque),
        (
            "peak_lateral_acceleration",
            eps.peak_lateral_acceleration,
            sbw.peak_lateral_acceleration,
        ),
        (
            "peak_steering_wheel_torque",
            eps.peak_steering_wheel_torque,
            sbw.peak_steering_wheel_torque,
        ),
    ];
    for (name, a, b) in pairs {
        assert!(a.is_finite() && a != 0.0, "{name} = {a}");
        let pct = 100.0 * (b - a) / a.abs();
        assert!(pct.abs() <= 10.0, "{name}: EPS {a}, SBW {b}, {pct:.2} %");
    }
    let tracking = report.sbw.tracking.unwrap();
    assert!(
        tracking.pinion.delay.abs() < 5e-3,
        "the RWA's pinion follows within 5 ms: {:?}",
        tracking.pinion
    );
}

#[test]
fn the_scale_strategy_misses_the_weave_because_s_compensates_inertia_not_the_racks_statics() {
    // Eq. 5.2's s makes the HWA's wheel move as the EPS's under a pulse with no road; in the
    // weave the rack force's statics dominate, and s < 1 scales them down: a lighter wheel.
    let (p, car, _) = weave();
    let config = FeelConfig {
        strategy: HwaStrategy::Scale,
        ..FeelConfig::default()
    };
    let report = run_feel(&p, &car, &config).unwrap();
    let (Figures::Weave(eps), Some(Figures::Weave(sbw))) = (report.eps, report.sbw.sbw) else {
        panic!("weave figures for both cars");
    };
    assert!(
        sbw.torque_gradient_0g < 0.9 * eps.torque_gradient_0g,
        "{} vs {}",
        sbw.torque_gradient_0g,
        eps.torque_gradient_0g
    );
}

#[test]
fn a_latency_that_destabilises_the_loop_is_reported_with_its_time_not_written_as_nan() {
    // Physics: the EPS column's mode (about 7.4 Hz, lightly damped) closes through the road and
    // the bus in the emulation; 10 ms each way turns the delayed rack force into negative
    // damping, and the oscillation grows until the rack leaves its target.
    let (p, car, plan) = weave();
    let mut car = boost_curve_alone(car);
    car.bus.latency = 10;
    let (h, outcome) = run_sbw_car(&p, &car, &plan, &EMULATION).unwrap();
    let LoopOutcome::Unstable { time, reason } = outcome else {
        panic!("10 ms destabilises the default loop");
    };
    assert!(time > 0.0 && time < plan.duration, "{time}");
    assert!(reason.contains("exceeds"), "{reason}");
    for (name, column) in h.columns() {
        assert!(column.iter().all(|v| v.is_finite()), "{name} holds a non-finite value");
    }
    assert_eq!(
        *h.time.last().unwrap(),
        time,
        "the history stops where stability was lost"
    );
}

#[test]
fn frame_loss_in_the_loop_holds_the_last_value_and_keeps_the_run_repeatable() {
    // A lost frame leaves the receiver with the last value it had: the loop runs on, a little
    // worse, and the same seed loses the same frames (the run repeats bit for bit). With no
    // latency compensation the RWA steers to the held angle as it is.
    let (p, mut car, mut plan) = weave();
    plan.duration = 6.0;
    car.bus.frame_loss = 0.2;
    car.rwa_controller.latency_compensation = 0.0;
    let (a, outcome) = run_sbw_car(&p, &car, &plan, &SbwOptions::default()).unwrap();
    assert_eq!(outcome, LoopOutcome::Stable);
    let (b, _) = run_sbw_car(&p, &car, &plan, &SbwOptions::default()).unwrap();
    assert_eq!(a, b);
    // A held target shows as repeated rack targets one period apart while the wheel moves.
    let repeats = a.rack_target.windows(2).filter(|w| w[0] == w[1] && w[0] != 0.0).count();
    assert!(
        repeats > a.rack_target.len() / 10,
        "{repeats} held targets of {}",
        a.rack_target.len()
    );
}

#[test]
fn the_weave_is_sized_by_the_single_track_closed_form() {
    // The target angle is a_y / (U^2 / (L + K_us U^2)) times l_arm / C_f: 2 m/s^2 at 100 km/h.
    let (p, car, plan) = weave();
    let road = Road::new(&car.road(), plan.speed).unwrap();
    let RoadMode::Driving(track) = road.mode() else {
        panic!("driving")
    };
    let want = 2.0 / track.lateral_acceleration_gain() * car.vehicle.steering_arm / p.eps().rack.c_factor;
    assert_eq!(plan.target.peak(), want);
}

#[test]
fn a_bounded_oscillation_from_latency_is_reported_as_unstable_too() {
    // 8 ms of latency keeps the rack near its target but the column's mode rings on: the
    // steering wheel torque no longer repeats with the weave's 5 s period. A settled loop repeats
    // it to 0.02 % (zero latency); this one changes by more than OSCILLATION_LIMIT of its RMS.
    let (p, car, plan) = weave();
    let mut car = boost_curve_alone(car);
    car.bus.latency = 8;
    let (_, outcome) = run_sbw_car(&p, &car, &plan, &EMULATION).unwrap();
    let LoopOutcome::Unstable { reason, .. } = outcome else {
        panic!("8 ms leaves a sustained oscillation");
    };
    assert!(
        reason.contains("does not repeat with the target's 5 s period"),
        "{reason}"
    );
}

/// The bus's counts are whole numbers, stored as such: the file may write them `3` or `3.0`,
/// the written file keeps the `3.0` form it always had, and a fraction or a latency beyond what a
/// link holds is refused.
#[test]
fn the_bus_counts_read_as_whole_numbers_in_either_spelling() {
    let embedded = steerfeel::EMBEDDED_CAR_TOML;
    let with = |latency: &str, seed: &str| {
        let text = embedded
            .lines()
            .map(|l| match l.split('=').next().map(str::trim) {
                Some("latency") => format!("latency = {latency}"),
                Some("loss_seed") => format!("loss_seed = {seed}"),
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n");
        steerfeel::car_params_from_toml_str(&text, "test.toml")
    };
    for (latency, seed) in [("3", "42"), ("3.0", "42.0")] {
        let car = with(latency, seed).unwrap();
        assert_eq!((car.bus.latency, car.bus.loss_seed), (3, 42), "{latency}, {seed}");
        let written = steerfeel::car_params_toml(&car);
        assert!(written.contains("latency              = 3.0 "), "{written}");
        assert!(written.contains("loss_seed            = 42.0 "), "{written}");
    }
    assert!(with("2.5", "1")
        .unwrap_err()
        .to_string()
        .contains("a whole number >= 0"));
    assert!(with("1001", "1")
        .unwrap_err()
        .to_string()
        .contains("at most 1000 periods"));
}
