//! The transient-phase strategies (`steerfeel::matching`) against their targets, each torque
//! judged again here by simulating it the way `torque.csv` is read (a piecewise-linear table of
//! its step corners) with fixed-step RK4, an integrator other than the Dopri5 used inside.

mod common;

use common::{check, check_rel, other_references, recheck, Expect};
use steerfeel::ecu::{Emulation, EmulationData};
use steerfeel::matching::{
    self, ecu_files, filter::ModelMatchingFilter, Hold, MatchConfig, Matching, Status, Strategy,
};
use steerfeel::scaling::Ratio;
use steerfeel::{simulate, Dopri5, Eps, Error, Hwa, Inputs, Parameters, Sampling, Signal, SolverConfig, Table};

fn run(params: &Parameters, reference: &Signal, strategies: &[Strategy]) -> Matching {
    matching::match_eps(params, reference, strategies, &MatchConfig::default()).expect("the strategies run")
}

/// Parameter sets whose HWA differs from the EPS, every Eq. 5.3 ratio in [0.5, 2]: all at 2, all
/// at 0.5, alternating 2 and 0.5 both ways, and a spread of intermediate values.
fn differing_sets() -> Vec<(String, Parameters)> {
    let base = Parameters::embedded();
    let patterns: [(&str, [f64; 9]); 5] = [
        ("all x2", [2.0; 9]),
        ("all x0.5", [0.5; 9]),
        ("alternating 2/0.5", [2.0, 0.5, 2.0, 0.5, 2.0, 0.5, 2.0, 0.5, 2.0]),
        ("alternating 0.5/2", [0.5, 2.0, 0.5, 2.0, 0.5, 2.0, 0.5, 2.0, 0.5]),
        ("spread", [1.5, 0.7, 1.8, 0.6, 1.2, 1.9, 0.8, 1.4, 0.55]),
    ];
    patterns
        .iter()
        .map(|(name, ratios)| {
            let mut p = base.clone();
            for (r, v) in Ratio::ALL.iter().zip(ratios) {
                p.set_ratio(*r, *v).unwrap();
            }
            (name.to_string(), p)
        })
        .collect()
}

fn assert_within(name: &str, e: &matching::Errors, window: f64, whole: f64) {
    assert!(
        e.window_pct <= window && e.whole_window_pct <= whole,
        "{name}: window {:.4} % (target {window} %), whole window {:.4} % (target {whole} %)",
        e.window_pct,
        e.whole_window_pct
    );
}

#[test]
fn scale_row_is_the_papers_experiment() {
    let p = Parameters::embedded();
    let m = run(&p, &Signal::pulse(4.5, 0.125), &[Strategy::Scale]);
    let r = m.result(Strategy::Scale).unwrap();
    // steerfeel's experiment on the default set: 23.7 % in the window, 4.674 % over 5 tau_HWA,
    // tau_HWA 0.9828 s (the s* search converges to 1e-4 N m, which moves the errors by < 0.01).
    check(
        r.errors.window_pct,
        &Expect {
            name: "scale window error",
            want: 23.72,
            tol: 0.05,
            why: "the experiment's excitation-window error",
        },
    );
    check(
        r.errors.whole_window_pct,
        &Expect {
            name: "scale whole-window error",
            want: 4.674,
            tol: 0.01,
            why: "the experiment's Eq. 4.4 minimum",
        },
    );
    check(
        m.scaling.tau_hwa,
        &Expect {
            name: "tau_HWA",
            want: 0.9828,
            tol: 5e-4,
            why: "the experiment's time constant",
        },
    );
    assert!(
        matches!(r.status, Status::Misses(_)),
        "the baseline misses the transient targets: {:?}",
        r.status
    );
}

#[test]
fn emulation_meets_the_default_set_targets_in_another_integrator() {
    let p = Parameters::embedded();
    let m = run(&p, &Signal::pulse(4.5, 0.125), &[Strategy::Emulation]);
    let r = m.result(Strategy::Emulation).unwrap();
    assert_eq!(r.status, Status::Meets);
    let e = recheck(&p, &m, Strategy::Emulation);
    // Targets of the issue on the paper's set: <= 2 % in the window, <= 1 % over 5 tau_HWA.
    assert_within("emulation, default set (RK4 re-run)", &e, 2.0, 1.0);
    // The two integrators agree on the errors to 0.01 percentage points (RK4's error at 20 us
    // and Dopri5's at rtol 1e-6 are both far below that).
    check(
        e.window_pct,
        &Expect {
            name: "RK4 vs Dopri5 window error",
            want: r.errors.window_pct,
            tol: 0.01,
            why: "two integrators",
        },
    );
    check(
        e.whole_window_pct,
        &Expect {
            name: "RK4 vs Dopri5 whole error",
            want: r.errors.whole_window_pct,
            tol: 0.01,
            why: "two integrators",
        },
    );
}

#[test]
fn emulation_meets_the_targets_and_optimal_bounds_it_on_sets_whose_hwa_differs() {
    for (name, p) in differing_sets() {
        let m = run(
            &p,
            &Signal::pulse(4.5, 0.125),
            &[Strategy::Emulation, Strategy::Optimal],
        );
        assert!(!m.targets.equal_parameters);
        let e = recheck(&p, &m, Strategy::Emulation);
        // Targets of the issue on sets with every ratio in [0.5, 2]: <= 5 % and <= 2 %.
        assert_within(&format!("emulation, {name} (RK4 re-run)"), &e, 5.0, 2.0);
        assert_eq!(m.result(Strategy::Emulation).unwrap().status, Status::Meets, "{name}");
        // The offline optimum is a lower bound: below the real-time default on both errors
        // (measured 0.24-0.93 % against 0.51-1.88 % in the window, 0.014-0.053 % against
        // 0.12-0.81 % over 5 tau_HWA), with a torque rate the penalty keeps comparable (within
        // 1.45 times the emulation's, measured; bound 1.6).
        let o = recheck(&p, &m, Strategy::Optimal);
        assert!(
            o.window_pct < e.window_pct && o.whole_window_pct < e.whole_window_pct,
            "{name}: optimal {o:?} vs emulation {e:?}"
        );
        let (ro, re) = (
            m.result(Strategy::Optimal).unwrap(),
            m.result(Strategy::Emulation).unwrap(),
        );
        assert!(
            ro.peak_torque_rate <= 1.6 * re.peak_torque_rate,
            "{name}: optimal peak rate {} vs emulation {}",
            ro.peak_torque_rate,
            re.peak_torque_rate
        );
    }
}

#[test]
fn optimal_meets_its_targets_on_the_default_set_in_another_integrator() {
    use matching::optimal::{optimal_torque, Target};
    let p = Parameters::embedded();
    let pulse = Signal::pulse(4.5, 0.125);
    let m = run(&p, &pulse, &[Strategy::Emulation, Strategy::Optimal]);
    let r = m.result(Strategy::Optimal).unwrap();
    assert_eq!(r.status, Status::Meets);
    let e = recheck(&p, &m, Strategy::Optimal);
    // The targets for the optimum on the paper's set: <= 0.5 % and <= 0.3 %
    // (measured 0.041 % and 0.014 %).
    assert_within("optimal, default set (RK4 re-run)", &e, 0.5, 0.3);
    // The same errors in both integrators to 0.01 points (as for the emulation above; the
    // piecewise-linear torque is as smooth as the held one between its breakpoints).
    for (got, want, what) in [
        (e.window_pct, r.errors.window_pct, "window"),
        (e.whole_window_pct, r.errors.whole_window_pct, "whole window"),
    ] {
        check(
            got,
            &Expect {
                name: what,
                want,
                tol: 0.01,
                why: "RK4 at 20 us vs Dopri5 at rtol 1e-6",
            },
        );
    }
    // The lower bound of the open-loop strategies lies below the open-loop emulation, and its
    // rate is the others' (the first value from rest over one period, 4.5 N m / 1 ms; 2 % for
    // the knot's small overshoot). (The default, tracking, sees the HWA: over the whole window
    // it comes below this optimum of torques with knots every 2.5 ms in the window.)
    let d = recheck(&p, &m, Strategy::Emulation);
    assert!(e.window_pct < d.window_pct && e.whole_window_pct < d.whole_window_pct);
    let rd = m.result(Strategy::Emulation).unwrap();
    assert!(
        r.peak_torque_rate <= 1.02 * rd.peak_torque_rate,
        "{} vs {}",
        r.peak_torque_rate,
        rd.peak_torque_rate
    );
    // Piecewise linear from t = 0 over [0, 5 tau_HWA]: knots every 2.5 ms in the window.
    let (times, _) = r.torque.corners();
    assert!(r.torque.held().is_none());
    assert_eq!(times[0], 0.0);
    assert!(*times.last().unwrap() >= m.window_end);
    assert!((times[1] - 2.5e-3).abs() < 1e-12);
    // Gauss-Newton on real simulations: the cost falls at every accepted step, by more than an
    // order of magnitude over the first (measured 100 times: the HWA is nearly linear in its
    // torque), and the search is deterministic (the same knots bit for bit).
    let target = Target {
        eps_angle: &m.eps_angle,
        sample_interval: m.config.sample_interval,
        excitation: p.excitation().duration,
        tau_hwa: m.scaling.tau_hwa,
        reference: &pulse,
    };
    let found = optimal_torque(&Hwa::new(*p.hwa()), &target, m.config.solver, &m.config.optimal).unwrap();
    let h = &found.cost_history;
    assert!(h.len() >= 3 && h.windows(2).all(|w| w[1] < w[0]), "{h:?}");
    assert!(h[1] < 0.1 * h[0], "{h:?}");
    let (t2, v2) = r.torque.corners();
    assert_eq!(t2, found.knots.times());
    assert!(
        v2.iter().zip(&found.values).all(|(a, b)| a.to_bits() == b.to_bits()),
        "deterministic"
    );
}

#[test]
fn the_default_is_chosen_among_real_time_strategies_only() {
    assert!(Strategy::DEFAULT.is_real_time());
    assert!(!Strategy::Optimal.is_real_time());
    assert_eq!("optimal".parse::<Strategy>().unwrap(), Strategy::Optimal);
    let real_time: Vec<Strategy> = Strategy::ALL.into_iter().filter(|s| s.is_real_time()).collect();
    assert_eq!(
        real_time,
        [
            Strategy::Scale,
            Strategy::Filter,
            Strategy::Emulation,
            Strategy::Tracking
        ]
    );
}

#[test]
fn emulation_matches_the_systems_not_one_input() {
    let p = Parameters::embedded();
    let references = other_references();
    for (name, reference) in references {
        let m = run(&p, &reference, &[Strategy::Emulation]);
        let r = m.result(Strategy::Emulation).unwrap();
        let e = recheck(&p, &m, Strategy::Emulation);
        // The default set's targets (2 % in the window, 1 % over 5 tau_HWA) hold for every
        // reference (measured 0.16 % / 0.006 % for the sine and the ramp), and after the first
        // 10 ms no momentary error exceeds 2 %.
        assert_within(&format!("emulation, {name} (RK4 re-run)"), &e, 2.0, 1.0);
        assert_eq!(r.status, Status::Meets, "{name}");
        assert!(
            r.errors.max_after_10ms_pct <= 2.0,
            "{name}: max after 10 ms {:.3} %",
            r.errors.max_after_10ms_pct
        );
        // That is the first-order hold's doing: held over each 1 ms period, the same inverse
        // cannot follow a reference that rises from zero, and misses the window target (~3.8 %,
        // Eq. 4.2 dividing by an angle of microradians in the first milliseconds).
        let held = matching::match_eps(
            &p,
            &reference,
            &[Strategy::Emulation],
            &MatchConfig {
                hold: Hold::Zero,
                ..MatchConfig::default()
            },
        )
        .unwrap();
        let rz = held.result(Strategy::Emulation).unwrap();
        assert!(rz.errors.window_pct > 2.0, "{name}: held {:?}", rz.errors);
        assert!(matches!(rz.status, Status::Misses(_)), "{name}: the row says so");
    }
}

#[test]
fn emulation_meets_more_sets_than_the_filter() {
    let mut sets = vec![("default".to_string(), Parameters::embedded())];
    sets.extend(differing_sets());
    let (mut emulation, mut filter) = (0, 0);
    for (_, p) in &sets {
        let m = run(p, &Signal::pulse(4.5, 0.125), &[Strategy::Filter, Strategy::Emulation]);
        emulation += usize::from(m.result(Strategy::Emulation).unwrap().status == Status::Meets);
        filter += usize::from(m.result(Strategy::Filter).unwrap().status == Status::Meets);
    }
    assert!(
        emulation >= filter,
        "emulation meets {emulation} sets, the filter {filter}"
    );
    assert_eq!(emulation, sets.len());
}

#[test]
fn the_ecu_form_emulates_the_host_eps_and_stays_close_in_f32() {
    use matching::reference::{sample_reference, sample_reference_ramps};
    let p = Parameters::embedded();
    // The ECU data written as TOML and read back, then stepped sample by sample.
    let data = matching::emulation_data(&p, 1000.0).unwrap();
    let back = ecu_files::from_toml(&ecu_files::to_toml(&data), "emulation.toml").unwrap();
    assert_eq!(back, data, "the TOML round trip is exact");

    // f64: the emulated EPS (relative coordinates, RK4 substeps of 0.1 ms) against the host EPS
    // (absolute coordinates, Dopri5 at rtol 1e-10), under the paper's pulse, which the held
    // reference carries exactly (125 whole periods). RK4's local error at h = 0.1 ms on the
    // drive's ~1 kHz mode (h omega = 0.6) is ~1e-3 of that mode's small amplitude; on the
    // steering wheel angle it is ~1e-7 of its peak (measured 4e-8). Bound: 1e-6 of the peak.
    let pulse = Signal::pulse(4.5, 0.125);
    let periods = 500;
    let held = sample_reference(&pulse, 1e-3, periods);
    let host = simulate(
        &Eps::new(*p.eps()),
        &Inputs::motor(pulse.clone()),
        SolverConfig::Dopri5(Dopri5::new(1e-10, 1e-12).unwrap()),
        Sampling {
            t_end: periods as f64 * 1e-3,
            interval: 1e-3,
        },
    )
    .unwrap();
    let want = host.column(Eps::STEERING_WHEEL_ANGLE);
    let peak_angle = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut ecu = Emulation::<f64>::new(&back);
    let mut angle_error = 0.0f64;
    for (k, &t) in held.iter().enumerate() {
        ecu.step(t);
        angle_error = angle_error.max((ecu.steering_wheel_angle() - want[k + 1]).abs());
    }
    assert!(
        angle_error <= 1e-6 * peak_angle,
        "the emulated EPS's angle is {angle_error} rad off the host EPS's (peak {peak_angle} rad)"
    );

    // f32: the emulated EPS's slow angles (tens of rad of column, hundreds of motor) carry
    // 24-bit mantissas, so each substep rounds them by ~1e-6 rad; over 5000 periods this walks
    // the emulated state by ~1e-4 of its value, and the torque by a few 1e-3 N m. Bound: 0.5 %
    // of the peak torque (measured 0.064 % held, 0.063 % ramped), against the f64 ECU.
    let f32_bound = |worst: f64, peak: f64, what: &str| {
        assert!(
            worst <= 5e-3 * peak,
            "{what}: f32 deviates by {worst} N m (peak {peak} N m)"
        );
    };
    // A reference with both a ramp and a jump: up at 20 N m/s for 0.2 s, then off.
    let reference =
        Signal::Table(Table::new(vec![0.0, 0.2, 0.2 + 1e-3, 6.0], vec![0.0, 4.0, 0.0, 0.0], "ramp").unwrap());
    let samples = 5000;
    // The held form: `step` on the period means.
    let held = sample_reference(&reference, 1e-3, samples);
    let (mut f64_ecu, mut f32_ecu) = (Emulation::<f64>::new(&back), Emulation::<f32>::new(&back));
    let (mut peak, mut worst) = (0.0f64, 0.0f64);
    for &t in &held {
        let want = f64_ecu.step(t);
        peak = peak.max(want.abs());
        worst = worst.max((f64::from(f32_ecu.step(t as f32)) - want).abs());
    }
    f32_bound(worst, peak, "held");
    // The first-order hold: `step_ramp` on the periods' two ends.
    let ramps = sample_reference_ramps(&reference, 1e-3, samples);
    let (mut f64_ecu, mut f32_ecu) = (Emulation::<f64>::new(&back), Emulation::<f32>::new(&back));
    let (mut peak, mut worst) = (0.0f64, 0.0f64);
    for &(a, b) in &ramps {
        let got = f64_ecu.step_ramp(a, b);
        let low = f32_ecu.step_ramp(a as f32, b as f32);
        peak = peak.max(got.0.abs()).max(got.1.abs());
        worst = worst
            .max((f64::from(low.0) - got.0).abs())
            .max((f64::from(low.1) - got.1).abs());
    }
    f32_bound(worst, peak, "first-order hold");
    // Under a constant reference the ramp is the held value exactly (its slope is the
    // reference's, zero).
    let (mut a, mut b) = (Emulation::<f64>::new(&back), Emulation::<f64>::new(&back));
    for _ in 0..50 {
        let (lo, hi) = a.step_ramp(3.0, 3.0);
        let h = b.step(3.0);
        assert_eq!((lo.to_bits(), hi.to_bits()), (h.to_bits(), h.to_bits()));
    }
}

#[test]
fn the_filter_responds_as_f_on_a_grid_of_frequencies() {
    let p = Parameters::embedded();
    let f = ModelMatchingFilter::new(p.eps(), p.hwa(), 1000.0).unwrap();
    // Tustin's map warps frequency by (2 pi f h)^2 / 12 relative: 1e-4 at 20 Hz, 8e-4 at 100 Hz;
    // next to the lightly damped rack and torsion modes (8 to 13 Hz, damping ratio ~0.05) the
    // response is up to 1 / (2 zeta) times as sensitive, so that band is left out of this check.
    for fr in [0.01, 0.05, 0.1, 0.3, 1.0, 2.0, 5.0, 20.0, 50.0, 100.0] {
        let [(mc, pc), (md, pd)] = f.responses(fr);
        check_rel(
            "|F| discrete vs continuous",
            md,
            mc,
            2e-3,
            "Tustin warping off the resonances",
        );
        check(
            pd,
            &Expect {
                name: "phase of F",
                want: pc,
                tol: 2e-3,
                why: "Tustin warping off the resonances [rad]",
            },
        );
    }
    // F's DC gain from first principles: under a steady torque both systems turn at torque gain
    // over total damping reflected to the column, eta N / (c_sw + c_ww + eta N^2 c_em [+ r_p c_r C_f]),
    // so F(0) is the ratio of the two dampings (equal drives).
    let n = steerfeel::WormContact::new(&p.eps().worm_drive).ratio();
    let eta = steerfeel::forward_efficiency(&p.eps().worm_drive, p.eps().worm_drive.friction_max);
    let c_h = p.hwa().steering_wheel.damping + p.hwa().column.damping + eta * n * n * p.hwa().motor.damping;
    let c_e = c_h + p.eps().rack.pinion_radius * p.eps().rack.damping * p.eps().rack.c_factor;
    check_rel("F(0)", f.gain, c_h / c_e, 1e-9, "the damping ratio, exactly");
    check_rel("|F(0.001 Hz)|", f.responses(1e-3)[0].0, c_h / c_e, 1e-3, "near DC");
    // Stable sections: every pole inside the unit circle (|a2| < 1, |a1| < 1 + a2).
    for s in &f.sections {
        assert!(
            s.a[1].abs() < 1.0 && s.a[0].abs() < 1.0 + s.a[1],
            "unstable section {s:?}"
        );
    }
}

#[test]
fn bad_settings_are_refused_with_what_was_expected() {
    let p = Parameters::embedded();
    let pulse = Signal::pulse(4.5, 0.125);
    for rate in [0.0, -5.0, f64::NAN, 10.0] {
        let config = MatchConfig {
            rate_hz: rate,
            ..MatchConfig::default()
        };
        match matching::match_eps(&p, &pulse, &[Strategy::Emulation], &config) {
            Err(Error::InvalidSetting { name, expected, .. }) => {
                assert_eq!(name, "rate");
                assert!(expected.contains("Hz"), "{expected}");
            }
            other => panic!("rate {rate}: {other:?}"),
        }
    }
    // 10 Hz is below twice the fastest mode kept (the rack, ~11.3 Hz).
    let fastest = matching::fastest_kept_mode_hz(&p).unwrap();
    assert!(fastest > 5.0 && fastest < 20.0, "{fastest}");
    match "emulaton".parse::<Strategy>() {
        Err(Error::InvalidSetting { expected, .. }) => assert!(expected.contains("emulation"), "{expected}"),
        other => panic!("{other:?}"),
    }
    let _ = EmulationData::new(p.eps(), p.hwa(), 0.0).expect_err("a zero rate");
}

#[test]
fn the_ecu_eps_is_the_core_eps_in_relative_coordinates() {
    use steerfeel::{Eps, EpsPorts, System, WormContact};
    let p = Parameters::embedded();
    let eps = Eps::new(*p.eps());
    let data = matching::emulation_data(&p, 1000.0).unwrap();
    let ecu = Emulation::<f64>::new(&data);
    let n = WormContact::new(&p.eps().worm_drive).ratio();
    let cf = p.eps().rack.c_factor;
    // States with the flanks compressed both ways, the worm sliding both ways and near rest.
    let states = [
        [
            0.3,
            0.29,
            0.29 * n + 2e-4,
            0.29 * n + 2e-4 + 1e-3,
            0.29 * cf - 1e-5,
            1.0,
            1.1,
            1.1 * n + 0.5,
            1.1 * n + 0.7,
            1.1 * cf - 0.01,
        ],
        [
            -0.2,
            -0.21,
            -0.21 * n - 5e-4,
            -0.21 * n - 4e-4,
            -0.21 * cf,
            -0.5,
            -0.4,
            -0.4 * n,
            -0.4 * n - 0.1,
            -0.4 * cf,
        ],
        [
            1e-3,
            1e-3,
            1e-3 * n + 1e-6,
            1e-3 * n,
            1e-3 * cf,
            1e-4,
            1e-4,
            1e-4 * n + 1e-5,
            1e-4 * n,
            1e-4 * cf,
        ],
    ];
    for x in states {
        let mut dx = [0.0; 10];
        eps.rhs(
            0.0,
            &x,
            &EpsPorts {
                motor_torque: 2.0,
                driver_torque: 0.0,
                rack_force: 0.0,
            },
            &mut dx,
        );
        let d = ecu.rates(&data.ecu_coordinates(&x), 2.0);
        let want = data.ecu_coordinates(&dx);
        for i in 0..10 {
            // The same equations in other coordinates: equal to rounding (the worm's acceleration
            // is ~1e5 rad/s^2, formed from forces of ~1e2 N, so 1e-9 relative of the largest term).
            let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert!(
                (d[i] - want[i]).abs() <= 1e-9 * scale,
                "state {x:?}, rate {i}: {} vs {}",
                d[i],
                want[i]
            );
        }
    }
}
