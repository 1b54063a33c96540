//! Physics checks of the models: rest, symmetry, energy, friction, worm kinematics and
//! efficiency, and RK4's order against exact solutions.

mod common;

use common::{check, check_rel, linear_step, linearise, Audited, Expect};
use proptest::prelude::*;
use steerfeel::{
    backward_efficiency, forward_efficiency, integrate, simulate, CoreError, EnergyAudit, Eps, Error, Hwa, InputSource,
    Inputs, Parameters, Rk4, Rwa, Sampling, Signal, System, WormContact,
};

fn params() -> Parameters {
    Parameters::embedded()
}

fn pulse() -> Inputs {
    Inputs::motor(Signal::pulse(4.5, 0.125))
}

const SHORT: Sampling = Sampling {
    t_end: 0.5,
    interval: 1e-3,
};

/// The paper's own check (Table 1, index 0): with no torque nothing moves, exactly.
#[test]
fn zero_torque_gives_exactly_zero_motion() {
    let p = params();
    let rk4 = Rk4::default();
    let none = Inputs::motor(Signal::pulse(0.0, 0.125));
    let trajectories = [
        simulate(&Eps::new(*p.eps()), &none, rk4, SHORT).unwrap(),
        simulate(&Hwa::new(*p.hwa()), &none, rk4, SHORT).unwrap(),
        simulate(&Rwa::new(*p.rwa()), &none, rk4, SHORT).unwrap(),
    ];
    for t in &trajectories {
        for k in 0..t.len() {
            assert!(
                t.row(k).iter().all(|&v| v == 0.0),
                "moved at sample {k}: {:?}",
                t.row(k)
            );
        }
    }
}

/// The models are odd: max(h0 ± dh, 0) swap under dh -> -dh and tanh is odd, so a mirrored
/// input gives the mirrored trajectory, bit for bit.
#[test]
fn mirror_image_torque_gives_mirror_image_trajectory() {
    let p = params();
    let rk4 = Rk4::default();
    let inputs = Inputs {
        motor_torque: Signal::pulse(3.0, 0.125),
        driver_torque: Signal::Sine {
            amplitude: 0.7,
            frequency: 2.0,
            start: 0.05,
        },
        rack_force: Signal::Step {
            amplitude: 150.0,
            start: 0.2,
        },
    };
    let mirrored = inputs.scaled(-1.0);
    let hwa_inputs = |i: &Inputs| Inputs {
        rack_force: Signal::Zero,
        ..i.clone()
    };
    let rwa_inputs = |i: &Inputs| Inputs {
        driver_torque: Signal::Zero,
        ..i.clone()
    };
    let (eps, hwa, rwa) = (Eps::new(*p.eps()), Hwa::new(*p.hwa()), Rwa::new(*p.rwa()));
    let pairs = [
        (
            simulate(&eps, &inputs, rk4, SHORT).unwrap(),
            simulate(&eps, &mirrored, rk4, SHORT).unwrap(),
        ),
        (
            simulate(&hwa, &hwa_inputs(&inputs), rk4, SHORT).unwrap(),
            simulate(&hwa, &hwa_inputs(&mirrored), rk4, SHORT).unwrap(),
        ),
        (
            simulate(&rwa, &rwa_inputs(&inputs), rk4, SHORT).unwrap(),
            simulate(&rwa, &rwa_inputs(&mirrored), rk4, SHORT).unwrap(),
        ),
    ];
    for (a, b) in &pairs {
        assert!(
            a.row(a.len() - 1).iter().any(|v| v.abs() > 1e-3),
            "the system must move"
        );
        for k in 0..a.len() {
            for (x, y) in a.row(k).iter().zip(b.row(k)) {
                assert_eq!(*x, -*y, "sample {k}");
            }
        }
    }
}

/// Runs a model with the energy audit and checks E(T) - E(0) = W_in - W_diss + W_coupling.
fn energy_residual<S: EnergyAudit<N>, I: InputSource<S::Input>, const N: usize, const M: usize>(
    system: &S,
    inputs: &I,
    t_end: f64,
) -> (f64, f64) {
    let audited: Audited<'_, S, I, N, M> = Audited::new(system, inputs);
    let x = audited.run(Rk4 { dt: 5e-6 }, t_end);
    let mut state = [0.0; N];
    state.copy_from_slice(&x[..N]);
    let stored = system.stored_energy(&state);
    let (w_in, w_diss, w_coupling) = (x[N], x[N + 1], x[N + 2]);
    assert!(w_diss > 0.0, "dampers and friction must have dissipated");
    (stored - (w_in - w_diss + w_coupling), w_in.abs())
}

/// Energy in equals energy stored plus dissipated. The three integrals are integrated by the
/// same RK4 as the state, so the balance holds to the integrator's error: 1e-7 of the work
/// done is far above RK4's error at 5e-6 s and far below any modelling mistake (a missing
/// cos(beta) in the contact energy alone breaks it by ~6 %).
#[test]
fn energy_in_equals_stored_plus_dissipated() {
    let p = params();
    let inputs = Inputs {
        motor_torque: Signal::pulse(4.5, 0.125),
        driver_torque: Signal::Sine {
            amplitude: 1.0,
            frequency: 3.0,
            start: 0.0,
        },
        rack_force: Signal::Ramp {
            rate: 2000.0,
            start: 0.05,
            end: 0.2,
        },
    };
    let hwa_inputs = Inputs {
        rack_force: Signal::Zero,
        ..inputs.clone()
    };
    let rwa_inputs = Inputs {
        driver_torque: Signal::Zero,
        ..inputs.clone()
    };
    let (eps, hwa, rwa) = (Eps::new(*p.eps()), Hwa::new(*p.hwa()), Rwa::new(*p.rwa()));
    let mut unequal = *p.eps();
    unequal.rack.pinion_radius = 1.3 * unequal.rack.c_factor; // Eq. 3.2 as printed, r_p != C_f
    let eps_unequal = Eps::new(unequal);
    let results = [
        ("eps", energy_residual::<_, _, 10, 13>(&eps, &inputs, 0.4)),
        ("hwa", energy_residual::<_, _, 8, 11>(&hwa, &hwa_inputs, 0.4)),
        ("rwa", energy_residual::<_, _, 8, 11>(&rwa, &rwa_inputs, 0.4)),
        (
            "eps r_p != C_f",
            energy_residual::<_, _, 10, 13>(&eps_unequal, &inputs, 0.4),
        ),
    ];
    for (name, (residual, work)) in results {
        assert!(work > 0.1, "{name}: inputs must do work");
        assert!(
            residual.abs() <= 1e-7 * work,
            "{name}: energy residual {residual} J of {work} J"
        );
    }
    // With r_p = C_f the rack coupling is conservative and does no work of its own.
    assert_eq!(
        eps.coupling_power(&[0.1, 0.2, 0.3, 0.4, 0.001, 1.0, 2.0, 3.0, 4.0, 0.5]),
        0.0
    );
}

proptest! {
    /// Friction power mu(v) F_N v is never negative: friction only takes energy out.
    #[test]
    fn friction_never_adds_energy(
        worm in -50.0f64..50.0, wheel in -5.0f64..5.0, worm_rate in -300.0f64..300.0, wheel_rate in -30.0f64..30.0,
    ) {
        let c = WormContact::new(&params().eps().worm_drive);
        prop_assert!(c.friction_power(worm, wheel, worm_rate, wheel_rate) >= 0.0);
        // and the friction part of the contact torques does non-positive work
        let full = c.torques(worm, wheel, worm_rate, wheel_rate);
        let elastic = c.without_friction().torques(worm, wheel, worm_rate, wheel_rate);
        let friction_work = (full.on_worm - elastic.on_worm) * worm_rate + (full.on_wheel - elastic.on_wheel) * wheel_rate;
        prop_assert!(friction_work <= 1e-12 * (1.0 + friction_work.abs()));
    }
}

/// The negative gradient of the stored contact energy is the elastic part of Eqs. 3.24/3.25
/// (this is where cos(beta) belongs), in both regimes: both flanks loaded and one lifted off.
#[test]
fn contact_forces_derive_from_the_stored_energy() {
    let c = WormContact::new(&params().eps().worm_drive).without_friction();
    let h0 = c.preload_compression();
    for &dh in &[0.3 * h0, -0.7 * h0, 3.0 * h0, -5.0 * h0] {
        let worm = dh / (c.worm_radius() * 12.5f64.to_radians().sin());
        let (d_worm, d_wheel) = (1e-7 * worm.abs().max(1e-6), 1e-9);
        let e = |a: f64, b: f64| c.stored_energy(a, b);
        let dwg = -(e(worm + d_worm, 0.0) - e(worm - d_worm, 0.0)) / (2.0 * d_worm);
        let dww = -(e(worm, d_wheel) - e(worm, -d_wheel)) / (2.0 * d_wheel);
        let t = c.torques(worm, 0.0, 0.0, 0.0);
        check_rel(
            "worm torque",
            t.on_worm,
            dwg,
            1e-5,
            "central difference of a smooth quadratic piece",
        );
        check_rel(
            "wheel torque",
            t.on_wheel,
            dww,
            1e-5,
            "central difference of a smooth quadratic piece",
        );
    }
}

/// Simulates the HWA under a constant motor torque until the motion is steady.
fn steady_hwa(motor: f64, driver: f64, motor_damping: f64) -> ([f64; 8], Hwa) {
    let mut p = *params().hwa();
    p.steering_wheel.damping = 2.0; // settles the speed within a fraction of a second
    p.motor.damping = motor_damping; // the load when back-driven
    let hwa = Hwa::new(p);
    let inputs = Inputs {
        motor_torque: Signal::Step {
            amplitude: motor,
            start: 0.0,
        },
        driver_torque: Signal::Step {
            amplitude: driver,
            start: 0.0,
        },
        rack_force: Signal::Zero,
    };
    let x = integrate(
        &mut Rk4 { dt: 1e-5 }.stepper(),
        &hwa,
        &inputs,
        [0.0; 8],
        Sampling {
            t_end: 4.0,
            interval: 4.0,
        },
        |_, _, _| {},
    )
    .unwrap();
    (x, hwa)
}

/// In steady motion the worm turns r_ww / (r_wg tan gamma) times per wheel turn.
#[test]
fn worm_ratio_matches_closed_form() {
    let (x, hwa) = steady_hwa(2.0, 0.0, params().hwa().motor.damping);
    let wd = &hwa.params().worm_drive;
    let closed_form = wd.wheel_radius / (wd.worm_radius * wd.lead_angle_deg.to_radians().tan());
    check_rel(
        "contact.ratio()",
        hwa.contact().ratio(),
        closed_form,
        1e-14,
        "same formula, rounding only",
    );
    check_rel(
        "steady omega_wg / omega_ww",
        x[6] / x[5],
        closed_form,
        1e-6,
        "steady state reached to 1e-6 after 4 s (slowest mode ~0.1 s)",
    );
}

/// Steady sliding efficiency of the simulated mesh equals the closed forms
/// (cos b - mu tan g)/(cos b + mu cot g) driving from the worm and
/// (cos b - mu cot g)/(cos b + mu tan g) back-driven from the wheel, with mu = mu(v) at the
/// steady sliding speed. One flank carries the load (|dh| > h0), as the closed form assumes.
#[test]
fn steady_efficiency_matches_closed_form() {
    for (motor, driver, motor_damping, forward) in [(2.0, 0.0, 2.908e-4, true), (0.0, 8.0, 0.05, false)] {
        let (x, hwa) = steady_hwa(motor, driver, motor_damping);
        let c = hwa.contact();
        let dh = c.displacement(x[2], x[1]);
        assert!(dh.abs() > c.preload_compression(), "one flank must lift off");
        let t = c.torques(x[2], x[1], x[6], x[5]);
        let mu = c.friction_coefficient(c.sliding_velocity(x[6], x[5])).abs();
        let wd = &hwa.params().worm_drive;
        let (got, want) = if forward {
            (t.on_wheel * x[5] / (-t.on_worm * x[6]), forward_efficiency(wd, mu))
        } else {
            (t.on_worm * x[6] / (-t.on_wheel * x[5]), backward_efficiency(wd, mu))
        };
        check_rel("mesh efficiency", got, want, 1e-6, "steady to 1e-6 after 4 s");
    }
    // The reference file's figures: beta 20, gamma 12.5, mu 0.06 give about 0.77 and 0.70.
    let mut wd = params().eps().worm_drive;
    wd.pressure_angle_deg = 20.0;
    wd.lead_angle_deg = 12.5;
    check(
        forward_efficiency(&wd, 0.06),
        &Expect {
            name: "eta",
            want: 0.77,
            tol: 0.005,
            why: "2 digits quoted",
        },
    );
    check(
        backward_efficiency(&wd, 0.06),
        &Expect {
            name: "eta'",
            want: 0.70,
            tol: 0.005,
            why: "2 digits quoted",
        },
    );
}

/// With friction off and a preload large enough that both flanks stay loaded, the models are
/// linear; RK4's error against the matrix-exponential solution falls 16-fold per halving of
/// the step, across the pulse edge (also one that is not on the step grid). The worm and motor
/// shaft are softened tenfold so that the matrix exponential itself is accurate to ~1e-12
/// (at the default stiffness, scaling and squaring loses accuracy to ~1e-8, which would hide
/// RK4's error at small steps).
#[test]
fn rk4_converges_at_order_four_across_the_pulse_edge() {
    // A fixed parameter set, so that a recalibration of the defaults does not move the steps
    // out of the asymptotic range this test was set up for.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../params/literature.toml");
    let mut p = Parameters::from_file(std::path::Path::new(path)).unwrap();
    p.update_eps(|e| {
        e.worm_drive.friction_max = 0.0;
        e.worm_drive.preload = 5000.0;
        e.worm.inertia = 1e-4;
        e.motor.shaft_stiffness = 200.0;
        e.worm_drive.contact_stiffness = 1e6;
    })
    .unwrap(); // the HWA inherits every one of these (the file gives no [hwa.*])
    for duration in [0.125, 0.123_457] {
        let inputs = Inputs::motor(Signal::pulse(0.5, duration));
        let (eps, hwa) = (Eps::new(*p.eps()), Hwa::new(*p.hwa()));
        // Both flanks loaded at the end (the motion is monotone, so throughout): linear model.
        let h0 = eps.contact().preload_compression();
        order_against_expm::<_, 10>(&eps, &inputs, duration, |x| {
            assert!(eps.contact().displacement(x[2], x[1]).abs() < h0)
        });
        order_against_expm::<_, 8>(&hwa, &inputs, duration, |x| {
            assert!(hwa.contact().displacement(x[2], x[1]).abs() < h0)
        });
    }
}

fn order_against_expm<S: System<N>, const N: usize>(
    system: &S,
    inputs: &Inputs,
    duration: f64,
    check_linear: impl Fn(&[f64; N]),
) {
    let t_end = 0.25;
    // A from the input-free piece (exact); b of the pulse piece from the rhs at rest.
    let (a_off, b_off) = linearise(system, &inputs.value(0.5 * (duration + t_end)));
    let (_, b_on) = linearise(system, &inputs.value(0.5 * duration));
    let x_edge = linear_step(&a_off, &b_on, &[0.0; N], duration);
    let exact = linear_step(&a_off, &b_off, &x_edge, t_end - duration);
    let errors: Vec<f64> = [2e-4, 1e-4, 5e-5]
        .iter()
        .map(|&dt| {
            let x = integrate(
                &mut Rk4 { dt }.stepper(),
                system,
                inputs,
                [0.0; N],
                Sampling { t_end, interval: t_end },
                |_, _, _| {},
            )
            .unwrap();
            check_linear(&x);
            (0..N)
                .map(|i| ((x[i] - exact[i]) / exact[i].abs().max(1e-3)).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.6..=4.4).contains(&order),
            "observed order {order} (errors {errors:?}), duration {duration}"
        );
    }
}

/// The state of the EPS under the 4.5 N m, 125 ms pulse after 0.5 s with RK4 at 1e-5 s, as the
/// code before the no_std core (commit 224190e, std floats) printed it.
const EPS_RK4_AT_HALF_A_SECOND: [f64; 10] = [
    19.989451319583306,
    19.948349044555968,
    409.92001531826645,
    409.92088097890314,
    0.15819953338185394,
    35.20518252400106,
    33.16444558149449,
    679.5218573099118,
    679.2242396476645,
    0.3168539111900903,
];

/// A run depends on its inputs only: not on what ran before it on the same thread, nor on runs
/// beside it on other threads (no hidden shared state, e.g. a cache in the models or the
/// signals), and it reproduces the numbers of the code before the reshape. The threaded runs
/// must equal the first bit for bit; the golden numbers are held to 1e-12 relative, which is
/// ulp-level drift of the platform's sin/exp/tanh accumulated over 50 000 steps, and far below
/// any change of the equations or the step (a change of one step's size moves theta_sw by
/// ~1e-9).
#[test]
fn runs_depend_on_their_inputs_only_and_match_the_golden_numbers() {
    let p = params();
    let eps = Eps::new(*p.eps());
    let alone = simulate(&eps, &pulse(), Rk4::default(), SHORT).unwrap();
    let last = alone.row(alone.len() - 1);
    for (i, (&got, want)) in last.iter().zip(EPS_RK4_AT_HALF_A_SECOND).enumerate() {
        check_rel(
            Eps::STATE_NAMES[i],
            got,
            want,
            1e-12,
            "golden value of the pre-reshape code",
        );
    }
    let threaded: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|k| {
                scope.spawn(move || {
                    // Something else first, different on each thread.
                    let hwa = Hwa::new(*params().hwa());
                    let other = Inputs::motor(Signal::pulse(1.0 + k as f64, 0.05));
                    simulate(&hwa, &other, Rk4::default(), SHORT).unwrap();
                    simulate(&Eps::new(*params().eps()), &pulse(), Rk4::default(), SHORT).unwrap()
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for t in &threaded {
        assert_eq!(t.times(), alone.times());
        for k in 0..t.len() {
            for (a, b) in t.row(k).iter().zip(alone.row(k)) {
                assert_eq!(a.to_bits(), b.to_bits(), "sample {k}: {a} vs {b}");
            }
        }
    }
}

/// A step far beyond RK4's stability limit stops the run with the time, the variable that went
/// non-finite and the step in use; the observer never sees a non-finite state. The core's error
/// names no command-line flag (a front end adds its own hint), and `simulate` reports the same
/// divergence as the library's `Error::Diverged`.
#[test]
fn divergence_stops_with_time_variable_and_step() {
    let p = params();
    let eps = Eps::new(*p.eps());
    let mut seen_non_finite = false;
    let mut last_seen = 0.0;
    let err = integrate(
        &mut Rk4 { dt: 1e-3 }.stepper(),
        &eps,
        &pulse(),
        [0.0; 10],
        SHORT,
        |_, t, x| {
            seen_non_finite |= x.iter().any(|v| !v.is_finite());
            last_seen = t;
        },
    )
    .unwrap_err();
    assert!(!seen_non_finite);
    let CoreError::Diverged {
        time,
        variable,
        value,
        step,
    } = err
    else {
        panic!("expected Diverged, got {err:?}");
    };
    assert!(time > 0.0 && time <= 0.5);
    assert!(Eps::STATE_NAMES.contains(&variable));
    assert!(!value.is_finite(), "the reported value is the non-finite one: {value}");
    // One RK4 step per 1 ms sample interval: the step is the interval up to round-off.
    assert!((step - 1e-3).abs() <= 1e-15, "step {step}");
    assert!(
        last_seen < time && time - last_seen <= 1e-3 + 1e-15,
        "the last sample seen ({last_seen} s) is the one before the divergence ({time} s)"
    );
    let msg = err.to_string();
    assert!(
        msg.contains(variable) && msg.contains(&format!("t = {time} s")) && msg.contains("diverged"),
        "{msg}"
    );
    assert!(
        !msg.contains("--"),
        "the core's message names no command-line flag: {msg}"
    );
    match simulate(&eps, &pulse(), Rk4 { dt: 1e-3 }, SHORT) {
        Err(Error::Diverged {
            time: t,
            variable: v,
            step: h,
            ..
        }) => assert_eq!((t, v, h), (time, variable, step)),
        other => panic!("expected Error::Diverged, got {other:?}"),
    }
}
