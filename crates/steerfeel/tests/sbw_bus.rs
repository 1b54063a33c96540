//! Steer-by-wire on a real bus: the predictor strategy (the default) stays stable over a grid of
//! latencies and frame losses in every manoeuvre, keeps the weave's figures within the
//! transparency bounds, and answers a mirror-image input with the mirror image under loss; the
//! emulation strategy, which closes its loop through the bus, loses stability on the same grid,
//! where its computed delay margin (the loop linearised along the weave's period) says. The
//! loop's speed can change during a run (the SBW car's FMU takes it as an input): switched at the
//! start it is the loop made at that speed, bit for bit; a driving loop refuses to stop.

use steerfeel::feel::{
    delay_margin, latency_sweep, run_feel, run_sbw_car, sbw_loop, stability_map, Differences, FeelConfig, LoopOutcome,
    Manoeuvre, ManoeuvrePlan, MapGrid, SbwOptions,
};
use steerfeel::{embedded_car_params, CarParams, HwaStrategy, Parameters, SolverConfig};

/// The latencies of the grid, each way [s]: none, the CAN FD and FlexRay range, and far beyond.
const GRID: [f64; 5] = [0.0, 0.01, 0.02, 0.05, 0.1];

/// The largest |difference| of a comparison's figures [%] (`None` when the loop lost stability).
fn largest(d: &Option<Differences>) -> Option<f64> {
    // Every variant serialises as an object of figure name to percentage (or null).
    let value = serde_json::to_value(d.as_ref()?).unwrap();
    let values = value.as_object().unwrap().values().filter_map(|v| v.as_f64());
    Some(values.map(f64::abs).fold(0.0, f64::max))
}

/// Runs `manoeuvre` with the default strategy at the car's latency and over the grid; returns
/// each grid point's (latency, stable, largest difference).
fn sweep(car: &CarParams, manoeuvre: Manoeuvre, strategy: HwaStrategy) -> Vec<(f64, bool, Option<f64>)> {
    let p = Parameters::embedded();
    let config = FeelConfig {
        manoeuvre,
        strategy,
        ..FeelConfig::default()
    };
    let report = run_feel(&p, car, &config).unwrap();
    latency_sweep(&p, car, &config, &report, &GRID)
        .unwrap()
        .into_iter()
        .map(|c| (c.latency, c.stability.stable, largest(&c.difference_pct)))
        .collect()
}

#[test]
fn the_predictor_is_stable_over_the_latency_grid_in_every_manoeuvre() {
    // Physics: the emulated EPS feels the local road model's force at once, so no loop through
    // the bus carries the rack's dynamics; what crosses it twice is the low-passed difference
    // between the real rack force and the model's at the same tick, which an exact model keeps
    // near zero whatever the latency.
    let car = embedded_car_params();
    // The release: the wheel, let go at the weave's peak, returns and settles (no limit cycle)
    // at every latency; `run_sbw_car` reports a wheel that does not hold still as unstable.
    for manoeuvre in Manoeuvre::ALL {
        for (latency, stable, _) in sweep(&car, manoeuvre, HwaStrategy::Predictor) {
            assert!(stable, "{manoeuvre} at {latency} s lost stability");
        }
    }
}

#[test]
fn the_predictors_weave_stays_within_the_transparency_bounds() {
    // Bounds of the issue: 10 % up to 10 ms each way, 15 % (about the just-noticeable
    // difference of steering force) up to 20 ms. Measured: 1.2 % and 2.1 % (the real car still
    // steers late by the latency less what the RWA's extrapolation bridges), so the bounds hold
    // with a wide margin; at 100 ms it is about 19 %, reported, not bounded.
    let car = embedded_car_params();
    for (latency, stable, largest) in sweep(&car, Manoeuvre::Weave, HwaStrategy::Predictor) {
        assert!(stable, "{latency} s");
        let largest = largest.unwrap();
        if latency <= 0.01 {
            assert!(largest <= 10.0, "{latency} s: {largest} %");
        } else if latency <= 0.02 {
            assert!(largest <= 15.0, "{latency} s: {largest} %");
        }
    }
}

#[test]
fn ten_percent_frame_loss_at_ten_ms_keeps_the_weave_stable_and_within_fifteen_percent() {
    // A lost frame is held by the receiver; the RWA bridges its growing age by extrapolation and
    // the predictor takes in each answer once (the counters say which tick it answers).
    let mut car = embedded_car_params();
    car.bus.frame_loss = 0.1;
    let results = sweep(&car, Manoeuvre::Weave, HwaStrategy::Predictor);
    let (_, stable, largest) = results.iter().find(|r| r.0 == 0.01).copied().unwrap();
    assert!(stable);
    assert!(largest.unwrap() <= 15.0, "{largest:?}");
    // And 20 % loss over the whole grid: stable.
    car.bus.frame_loss = 0.2;
    for (latency, stable, _) in sweep(&car, Manoeuvre::Weave, HwaStrategy::Predictor) {
        assert!(stable, "20 % loss at {latency} s");
    }
}

#[test]
fn the_emulation_strategy_loses_stability_on_the_same_grid() {
    // The emulation closes its loop through the bus (the rack force as it arrives): the EPS
    // column's lightly damped 7.4 Hz mode turns unstable with enough delay. The grid must tell
    // the two apart, or the test above could not fail.
    let car = embedded_car_params();
    let results = sweep(&car, Manoeuvre::Weave, HwaStrategy::Emulation);
    assert!(results[0].1, "stable at 0 ms");
    assert!(results.iter().any(|r| !r.1), "{results:?}");
}

#[test]
fn a_mirror_image_weave_under_frame_loss_gives_the_mirror_image_bit_for_bit() {
    // Every force law of both cars is odd, the bus's loss sequence depends on the seed alone and
    // its quantiser is off by default: the mirrored target gives the negated histories exactly.
    let p = Parameters::embedded();
    let mut car = embedded_car_params();
    car.bus.latency = 10;
    car.bus.frame_loss = 0.1;
    let mut plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    plan.duration = 6.0;
    let options = SbwOptions {
        strategy: HwaStrategy::Predictor,
        solver: SolverConfig::DEFAULT,
    };
    let (a, ra) = run_sbw_car(&p, &car, &plan, &options).unwrap();
    let (b, rb) = run_sbw_car(&p, &car, &plan.scaled(-1.0), &options).unwrap();
    assert_eq!((ra, rb), (LoopOutcome::Stable, LoopOutcome::Stable));
    for ((name, x), (_, y)) in a.columns().into_iter().zip(b.columns()) {
        if name == "t" {
            assert_eq!(x, y);
            continue;
        }
        for (k, (u, v)) in x.iter().zip(y).enumerate() {
            assert_eq!(*u, -*v, "{name} at sample {k}");
        }
    }
}

#[test]
fn the_steering_wheel_angle_on_the_bus_steers_more_than_the_column_angle() {
    // Physics: the column angle is the steering wheel's less the torsion bar's twist, which the
    // EPS's rack follows; sending the steering wheel angle takes no twist off, so the same
    // target reaches more lateral acceleration (a quicker steering than the EPS's).
    let p = Parameters::embedded();
    let mut car = embedded_car_params();
    let plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    let options = SbwOptions::default();
    let peak = |car: &CarParams| {
        let (h, outcome) = run_sbw_car(&p, car, &plan, &options).unwrap();
        assert_eq!(outcome, LoopOutcome::Stable);
        h.lateral_acceleration.iter().fold(0.0, |m: f64, a| m.max(a.abs()))
    };
    let column = peak(&car);
    car.bus.angle_source = steerfeel::AngleSource::SteeringWheel;
    let wheel = peak(&car);
    assert!(wheel > 1.01 * column, "{wheel} vs {column}");
}

#[test]
fn the_computed_delay_margin_of_the_emulation_agrees_with_the_simulated_sweep() {
    // The loop linearised along the weave's period and closed through the bus's delay lines:
    // its first Floquet multiplier outside the unit circle (a 12.4 Hz mode of the emulated
    // column) comes at the latency where the simulated weave first loses stability, within one
    // period (1 ms); the centre alone says the same here (`floquet.rs` holds every strategy).
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let config = FeelConfig {
        strategy: HwaStrategy::Emulation,
        ..FeelConfig::default()
    };
    let report = run_feel(&p, &car, &config).unwrap();
    let latencies: Vec<f64> = (14..=24).map(|ms| ms as f64 * 1e-3).collect();
    let options = SbwOptions {
        strategy: HwaStrategy::Emulation,
        solver: SolverConfig::DEFAULT,
    };
    let computed = delay_margin(&p, &car, &report.plan, &options, &latencies).unwrap();
    let sweep = latency_sweep(&p, &car, &config, &report, &latencies).unwrap();
    let simulated = sweep.iter().find(|c| !c.stability.stable).map(|c| c.latency);
    let (Some(margin), Some(simulated)) = (computed.margin, simulated) else {
        panic!("both find the limit in 14-24 ms: {computed:?}, {simulated:?}");
    };
    assert!((margin - simulated).abs() <= 1e-3 + 1e-12, "{margin} vs {simulated}");
    let f = computed.frequency.unwrap();
    assert!((5.0..20.0).contains(&f), "the column's mode, {f} Hz");
}

#[test]
fn the_predictor_has_no_computed_delay_margin_up_to_100_ms() {
    // Every Floquet multiplier of the linearised loop stays inside the unit circle at every
    // latency, as every eigenvalue at the centre: the slowest (about 0.9988 per period) is the
    // correction's 0.5 s low-pass and the vehicle's own modes, which the bus does not move.
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    let options = SbwOptions::default();
    let computed = delay_margin(&p, &car, &plan, &options, &GRID).unwrap();
    assert_eq!(computed.margin, None, "{computed:?}");
    for (latency, radius) in computed.spectral_radius {
        assert!(radius < 1.0, "{latency} s: {radius}");
    }
}

/// The stability map of the predictor over latency x frame loss x speed (the corners of the
/// issue's space: 0, 20 and 100 ms; no loss and 20 %; 30 and 150 km/h): every cell stable, and
/// up to 20 ms the largest figure difference within 10 % (measured at most 0.83 %, at 150 km/h;
/// 5.0 % at 100 ms).
#[test]
fn the_predictors_stability_map_is_stable_in_every_cell() {
    let grid = MapGrid {
        latencies: vec![0.0, 0.02, 0.1],
        frame_losses: vec![0.0, 0.2],
        speeds: vec![30.0 / 3.6, 150.0 / 3.6],
    };
    let map = stability_map(
        &Parameters::embedded(),
        &embedded_car_params(),
        &FeelConfig::default(),
        &grid,
    )
    .unwrap();
    assert_eq!(map.cells.len(), grid.cells());
    for c in &map.cells {
        assert!(c.stable, "{c:?}");
        let d = c.largest_difference_pct.unwrap().abs();
        if c.latency <= 0.02 {
            assert!(d <= 10.0, "{c:?}");
        }
    }
    // A grid the car cannot run is refused before any run, naming the value.
    let bad = MapGrid {
        frame_losses: vec![0.0, 1.0],
        ..grid.clone()
    };
    let e = stability_map(
        &Parameters::embedded(),
        &embedded_car_params(),
        &FeelConfig::default(),
        &bad,
    )
    .unwrap_err();
    assert!(e.to_string().contains("map frame loss"), "{e}");
}

/// The loop of `plan` advanced to `t_end` in 1 ms pieces, with `speed` set at `switch_time` (if
/// any), and its state and both controllers' ticks at the end.
fn loop_state_at(plan: &ManoeuvrePlan, built_at: f64, switch: Option<(f64, f64)>, t_end: f64) -> (Vec<f64>, u64, u64) {
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let mut built = *plan;
    built.speed = built_at;
    let mut sbw = sbw_loop(&p, &car, &built, &SbwOptions::default()).unwrap();
    let steps = (t_end / 1e-3).round() as u64;
    for k in 1..=steps {
        let t = k as f64 * 1e-3;
        if let Some((at, speed)) = switch {
            if (t - 1e-3 - at).abs() < 1e-12 {
                sbw.set_speed(speed).unwrap();
            }
        }
        sbw.advance_to(&plan.target, t).unwrap();
    }
    (sbw.state().to_vec(), sbw.hwa().ticks(), sbw.rwa().ticks())
}

#[test]
fn a_loop_switched_to_a_speed_at_the_start_is_the_loop_made_at_it_bit_for_bit() {
    // The single-track model holds the speed U as a parameter, the HWA's controller its assist
    // law's speed and local road, the RWA's the ratio i(v): switching all of them at t = 0 is
    // building the loop at that speed, and setting the speed it has already changes nothing.
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    let fast = plan.speed;
    let made_fast = loop_state_at(&plan, fast, None, 0.5);
    assert_eq!(loop_state_at(&plan, 60.0 / 3.6, Some((0.0, fast)), 0.5), made_fast);
    assert_eq!(loop_state_at(&plan, fast, Some((0.2, fast)), 0.5), made_fast);
    // A change mid-run changes the motion after it (the yaw rate gain U / (L + K_us U^2)).
    let slowed = loop_state_at(&plan, fast, Some((0.2, 30.0 / 3.6)), 0.5);
    assert_ne!(slowed.0, made_fast.0);
    assert!(slowed.0.iter().all(|v| v.is_finite()));
}

#[test]
fn a_driving_loop_refuses_to_stop_and_keeps_its_speed() {
    // Standstill is another road model (the tyres' scrub, with other states): the road's mode is
    // the one it was made with; the refusal changes nothing.
    let p = Parameters::embedded();
    let car = embedded_car_params();
    let plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    let mut sbw = sbw_loop(&p, &car, &plan, &SbwOptions::default()).unwrap();
    let before = sbw.clone();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = sbw.set_speed(bad).unwrap_err().to_string();
        assert!(e.contains("speed"), "{e}");
    }
    assert_eq!(format!("{:?}", sbw), format!("{before:?}"));
    let parking = ManoeuvrePlan::new(Manoeuvre::Parking, p.eps(), &car).unwrap();
    let mut standing = sbw_loop(&p, &car, &parking, &SbwOptions::default()).unwrap();
    assert!(standing.set_speed(0.0).is_ok());
    assert!(standing.set_speed(10.0).unwrap_err().to_string().contains("standstill"));
}
