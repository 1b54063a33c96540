//! The transient-phase strategies (`steerfeel::matching`) against their targets, each torque
//! judged again here by simulating it the way `torque.csv` is read (a piecewise-linear table of
//! its step corners) with fixed-step RK4, an integrator other than the Dopri5 used inside.

mod common;

use common::{check, check_rel, Expect};
use steerfeel::ecu::{Emulation, EmulationData};
use steerfeel::matching::{self, ecu_files, filter::ModelMatchingFilter, MatchConfig, Matching, Status, Strategy};
use steerfeel::scaling::Ratio;
use steerfeel::{simulate, Error, Hwa, Inputs, Parameters, Rk4, Sampling, Signal, SolverConfig, Table};

/// RK4 at 20 us: the HWA's stiffest mode (~1 kHz) is resolved with ~50 steps per period, so its
/// angle agrees with Dopri5 at rtol 1e-6 to well under 0.01 % of the errors judged here.
const CHECK_SOLVER: SolverConfig = SolverConfig::Rk4(Rk4 { dt: 2e-5 });

fn run(params: &Parameters, reference: &Signal, strategies: &[Strategy]) -> Matching {
    matching::match_eps(params, reference, strategies, &MatchConfig::default()).expect("the strategies run")
}

/// The errors of `strategy`'s torque re-simulated from its table of corners with RK4.
fn recheck(params: &Parameters, m: &Matching, strategy: Strategy) -> matching::Errors {
    let r = m.result(strategy).expect("run");
    let (times, values) = r.torque.corners();
    let table = Table::new(times, values, "torque.csv").expect("corners increase");
    let sampling = Sampling {
        t_end: m.window_end,
        interval: m.config.sample_interval,
    };
    let hwa = simulate(
        &Hwa::new(params.hwa),
        &Inputs::motor(Signal::Table(table)),
        CHECK_SOLVER,
        sampling,
    )
    .expect("the HWA runs");
    let angle = hwa.column(Hwa::STEERING_WHEEL_ANGLE);
    matching::errors(&m.eps_angle, &angle, m.excitation_samples, m.config.sample_interval).expect("defined")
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
                r.apply(&mut p, *v).unwrap();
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
fn emulation_meets_the_targets_on_sets_whose_hwa_differs() {
    for (name, p) in differing_sets() {
        let m = run(&p, &Signal::pulse(4.5, 0.125), &[Strategy::Emulation]);
        assert!(!m.targets.equal_parameters);
        let e = recheck(&p, &m, Strategy::Emulation);
        // Targets of the issue on sets with every ratio in [0.5, 2]: <= 5 % and <= 2 %.
        assert_within(&format!("emulation, {name} (RK4 re-run)"), &e, 5.0, 2.0);
        assert_eq!(m.result(Strategy::Emulation).unwrap().status, Status::Meets, "{name}");
    }
}

/// A piecewise-linear torque from 0 with knots every 50 ms at pseudo-random levels in
/// [0, 4.5] N m (a fixed splitmix64 sequence: the same table every run).
fn random_piecewise_linear() -> Signal {
    let mut state: u64 = 0x005E_ED0F_5717;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    };
    let times: Vec<f64> = (0..=110).map(|k| k as f64 * 0.05).collect();
    let values: Vec<f64> = times
        .iter()
        .map(|&t| if t == 0.0 { 0.0 } else { 4.5 * next() })
        .collect();
    Signal::Table(Table::new(times, values, "random piecewise-linear").unwrap())
}

#[test]
fn emulation_matches_the_systems_not_one_input() {
    let p = Parameters::embedded();
    let references = [
        (
            "0.5 Hz sine",
            Signal::Sine {
                amplitude: 4.5,
                frequency: 0.5,
                start: 0.0,
            },
        ),
        (
            "ramp",
            Signal::Ramp {
                rate: 10.0,
                start: 0.0,
                end: 0.5,
            },
        ),
        ("random piecewise-linear", random_piecewise_linear()),
    ];
    for (name, reference) in references {
        let m = run(&p, &reference, &[Strategy::Emulation]);
        let r = m.result(Strategy::Emulation).unwrap();
        let e = recheck(&p, &m, Strategy::Emulation);
        // Over [0, 5 tau_HWA] the default set's target (1 %) holds for every reference, and
        // after the first 10 ms no momentary error exceeds 2 %.
        assert!(
            e.whole_window_pct <= 1.0,
            "{name}: whole window {:.4} %",
            e.whole_window_pct
        );
        assert!(
            r.errors.max_after_10ms_pct <= 2.0,
            "{name}: max after 10 ms {:.3} %",
            r.errors.max_after_10ms_pct
        );
        // Inside the window these references start from zero torque with a finite slope, and a
        // torque held over 1 ms cannot follow the continuous reference's first milliseconds,
        // where Eq. 4.2 divides by an angle of a few microradians: ~3.8 % at 1 kHz (the README
        // says so). The row must say whether the target is met, whichever it is.
        assert!(e.window_pct <= 5.0, "{name}: window {:.4} %", e.window_pct);
        let meets =
            r.errors.window_pct <= m.targets.window_pct && r.errors.whole_window_pct <= m.targets.whole_window_pct;
        assert_eq!(
            r.status == Status::Meets,
            meets,
            "{name}: the status says what the numbers say: {:?}",
            r.status
        );
    }
}

#[test]
fn emulation_is_the_default_because_it_meets_more_sets_than_the_filter() {
    let mut sets = vec![("default".to_string(), Parameters::embedded())];
    sets.extend(differing_sets());
    let (mut emulation, mut filter) = (0, 0);
    for (_, p) in &sets {
        let m = run(p, &Signal::pulse(4.5, 0.125), &[Strategy::Filter, Strategy::Emulation]);
        emulation += usize::from(m.result(Strategy::Emulation).unwrap().status == Status::Meets);
        filter += usize::from(m.result(Strategy::Filter).unwrap().status == Status::Meets);
    }
    assert_eq!(Strategy::DEFAULT, Strategy::Emulation);
    assert!(
        emulation >= filter,
        "emulation meets {emulation} sets, the filter {filter}"
    );
    assert_eq!(emulation, sets.len());
}

#[test]
fn the_ecu_form_is_the_std_path_bit_for_bit_in_f64_and_close_in_f32() {
    let p = Parameters::embedded();
    let m = run(&p, &Signal::pulse(4.5, 0.125), &[Strategy::Emulation]);
    let std_path = &m.result(Strategy::Emulation).unwrap().torque.values;
    // The ECU data written as TOML and read back, then stepped sample by sample.
    let data = matching::emulation_data(&p, 1000.0).unwrap();
    let back = ecu_files::from_toml(&ecu_files::to_toml(&data), "emulation.toml").unwrap();
    assert_eq!(back, data, "the TOML round trip is exact");
    let held = matching::reference::sample_reference(&Signal::pulse(4.5, 0.125), 1e-3, std_path.len());
    let mut f64_ecu = Emulation::<f64>::new(&back);
    let mut f32_ecu = Emulation::<f32>::new(&back);
    let peak = std_path.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut worst = 0.0f64;
    for (k, (&t, &want)) in held.iter().zip(std_path).enumerate() {
        let got = f64_ecu.step(t);
        assert_eq!(
            got.to_bits(),
            want.to_bits(),
            "sample {k}: f64 ECU {got} vs std path {want}"
        );
        worst = worst.max((f64::from(f32_ecu.step(t as f32)) - want).abs());
    }
    // f32: the emulated EPS's slow angles (tens of rad of column, hundreds of motor) carry
    // 24-bit mantissas, so each substep rounds them by ~1e-6 rad; over 5000 periods this walks
    // the emulated state by ~1e-4 of its value, and the torque by a few 1e-3 N m. Bound: 0.5 %
    // of the peak torque (measured ~0.05 %).
    assert!(worst <= 5e-3 * peak, "f32 deviates by {worst} N m (peak {peak} N m)");
}

#[test]
fn the_filter_responds_as_f_on_a_grid_of_frequencies() {
    let p = Parameters::embedded();
    let f = ModelMatchingFilter::new(&p.eps, &p.hwa, 1000.0).unwrap();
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
    let n = steerfeel::WormContact::new(&p.eps.worm_drive).ratio();
    let eta = steerfeel::forward_efficiency(&p.eps.worm_drive, p.eps.worm_drive.friction_max);
    let c_h = p.hwa.steering_wheel.damping + p.hwa.column.damping + eta * n * n * p.hwa.motor.damping;
    let c_e = c_h + p.eps.rack.pinion_radius * p.eps.rack.damping * p.eps.rack.c_factor;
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
    let _ = EmulationData::new(&p.eps, &p.hwa, 0.0).expect_err("a zero rate");
}

#[test]
fn the_ecu_eps_is_the_core_eps_in_relative_coordinates() {
    use steerfeel::{Eps, EpsPorts, System, WormContact};
    let p = Parameters::embedded();
    let eps = Eps::new(p.eps);
    let ecu = Emulation::<f64>::new(&matching::emulation_data(&p, 1000.0).unwrap());
    let n = WormContact::new(&p.eps.worm_drive).ratio();
    let cf = p.eps.rack.c_factor;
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
        let rel = [
            x[0],
            x[1],
            x[2] - n * x[1],
            x[3] - x[2],
            cf * x[1] - x[4],
            x[5],
            x[6],
            x[7] - n * x[6],
            x[8] - x[7],
            cf * x[6] - x[9],
        ];
        let d = ecu.rates(&rel, 2.0);
        let want = [
            dx[0],
            dx[1],
            dx[2] - n * dx[1],
            dx[3] - dx[2],
            cf * dx[1] - dx[4],
            dx[5],
            dx[6],
            dx[7] - n * dx[6],
            dx[8] - dx[7],
            cf * dx[6] - dx[9],
        ];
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
