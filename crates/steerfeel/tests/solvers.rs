//! The solvers against RK4 at a small step, their tolerance response, the analytic Jacobians
//! against finite differences, divergence, determinism and the sample grid.

use steerfeel::{
    integrate, simulate, CoreError, Dopri5, Eps, Held, Hwa, HwaPorts, InputSource, Inputs, Parameters, Rk4, Rodas4,
    Rwa, Sampling, Signal, SolverConfig, Stepper, System,
};

/// A small deterministic generator (xorshift64*), so the random states are reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Central differences of `rhs` with a step scaled to each variable, compared entry by entry with
/// the analytic Jacobian. Tolerance: 1e-5 relative to the entry plus 1e-7 of the largest entry of
/// its row: central differences are O(delta^2) accurate on smooth pieces (delta ~ 1e-6 relative,
/// round-off ~ 1e-16 |f| / delta), and the states keep |h0 +- dh| > 0.2 h0, far more than a
/// perturbation moves dh (< 0.01 h0), so no difference straddles a kink of max().
fn check_jacobian<S: System<N>, const N: usize>(sys: &S, u: &S::Input, x: &[f64; N], what: &str) {
    let mut jac = [[0.0; N]; N];
    sys.jacobian(0.05, x, u, &mut jac);
    for j in 0..N {
        let d = 1e-6 * x[j].abs().max(1e-3);
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += d;
        xm[j] -= d;
        let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
        sys.rhs(0.05, &xp, u, &mut fp);
        sys.rhs(0.05, &xm, u, &mut fm);
        for i in 0..N {
            let fd = (fp[i] - fm[i]) / (2.0 * d);
            let scale = jac[i].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(
                (fd - jac[i][j]).abs() <= 1e-5 * jac[i][j].abs() + 1e-7 * scale,
                "{what}: J[{i}][{j}] analytic {} vs finite difference {fd} at {x:?}",
                jac[i][j]
            );
        }
    }
}

/// Indices of the positions in a model's state (the velocity of position `i` is `i + N / 2`).
struct Layout {
    sw: Option<usize>,
    ww: usize,
    wg: usize,
    em: usize,
    xr: Option<usize>,
}

/// Random physically plausible states (springs stretched as in a run) in both contact regimes:
/// both flanks touching (|dh| < h0) or one flank lifted off (|dh| > h0), with sliding speeds in
/// the steep (|C v| < 1) or in the saturated part of the tanh.
fn random_state<const N: usize>(rng: &mut Rng, lifted: bool, l: &Layout) -> [f64; N] {
    let c = steerfeel::WormContact::new(&Parameters::embedded().eps().worm_drive);
    let h0 = c.preload_compression();
    let mut x = [0.0; N];
    let th_ww = 0.5 * rng.next();
    x[l.ww] = th_ww;
    if let Some(sw) = l.sw {
        x[sw] = th_ww + 0.02 * rng.next();
    }
    if let Some(xr) = l.xr {
        x[xr] = 0.008 * th_ww + 1e-5 * rng.next();
    }
    let target = if lifted {
        h0 * (1.5 + rng.next().abs()) * rng.next().signum()
    } else {
        h0 * 0.8 * rng.next()
    };
    x[l.wg] = (target - c.displacement(0.0, th_ww)) / c.displacement(1.0, 0.0);
    x[l.em] = x[l.wg] + 1e-3 * rng.next();
    for v in x[N / 2..].iter_mut() {
        *v = 5.0 * rng.next();
    }
    let half = N / 2;
    if rng.next() > 0.0 {
        // Slow sliding: C v within +-1 (the steep part of the friction law).
        let w_ww = x[l.ww + half];
        let w_wg = -c.sliding_velocity(0.0, w_ww) / c.sliding_velocity(1.0, 0.0);
        x[l.wg + half] = w_wg + rng.next() / (185.2 * c.sliding_velocity(1.0, 0.0));
    }
    x
}

#[test]
fn analytic_jacobians_match_finite_differences() {
    let p = Parameters::embedded();
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    let (eps, hwa, rwa) = (Eps::new(*p.eps()), Hwa::new(*p.hwa()), Rwa::new(*p.rwa()));
    // The inputs at t = 0.05 s, inside the pulse (the Jacobian does not depend on them: the
    // models are linear in their inputs).
    let (u_eps, u_hwa, u_rwa) = (inputs.value(0.05), inputs.value(0.05), inputs.value(0.05));
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    for k in 0..200 {
        let lifted = k % 2 == 1;
        let eps_layout = Layout {
            sw: Some(0),
            ww: 1,
            wg: 2,
            em: 3,
            xr: Some(4),
        };
        let x: [f64; 10] = random_state(&mut rng, lifted, &eps_layout);
        check_jacobian(&eps, &u_eps, &x, "eps");
        let hwa_layout = Layout {
            sw: Some(0),
            ww: 1,
            wg: 2,
            em: 3,
            xr: None,
        };
        let x: [f64; 8] = random_state(&mut rng, lifted, &hwa_layout);
        check_jacobian(&hwa, &u_hwa, &x, "hwa");
        let rwa_layout = Layout {
            sw: None,
            ww: 0,
            wg: 1,
            em: 2,
            xr: Some(3),
        };
        let x: [f64; 8] = random_state(&mut rng, lifted, &rwa_layout);
        check_jacobian(&rwa, &u_rwa, &x, "rwa");
    }
}

/// All samples of a run, row-major.
fn run<S: System<N>, I: InputSource<S::Input>, const N: usize>(
    sys: &S,
    inputs: &I,
    solver: impl Into<SolverConfig>,
    t_end: f64,
) -> Vec<f64> {
    let traj = simulate(sys, inputs, solver, Sampling { t_end, interval: 1e-3 }).unwrap();
    (0..traj.len()).flat_map(|k| traj.row(k).to_vec()).collect()
}

/// Largest deviation over all samples, per variable relative to that variable's largest
/// magnitude in the reference run (so velocities and positions weigh alike).
fn max_scaled_error(reference: &[f64], other: &[f64], width: usize) -> f64 {
    scaled_errors(reference, other, width).into_iter().fold(0.0, f64::max)
}

/// The largest deviation of each variable, relative to its largest magnitude in the reference.
fn scaled_errors(reference: &[f64], other: &[f64], width: usize) -> Vec<f64> {
    assert_eq!(reference.len(), other.len());
    let mut out = vec![];
    for i in 0..width {
        let mut worst = 0.0f64;
        let scale = reference
            .iter()
            .skip(i)
            .step_by(width)
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for (r, o) in reference.iter().zip(other).skip(i).step_by(width) {
            worst = worst.max((r - o).abs() / scale);
        }
        out.push(worst);
    }
    out
}

fn adaptive_solvers(rtol: f64) -> [(&'static str, SolverConfig); 2] {
    [
        ("dopri5", SolverConfig::Dopri5(Dopri5::new(rtol, rtol * 1e-2).unwrap())),
        ("rodas4", SolverConfig::Rodas4(Rodas4::new(rtol, rtol * 1e-2).unwrap())),
    ]
}

/// Every solver against RK4 at dt = 1e-6 s (whose own error is ~1e-13 relative: RK4 at 1e-5
/// is within 1.3e-9 of it, and the error falls as dt^4) over 1 s: across the pulse edge at
/// 0.125 s, the lift-off of a flank, the motor's stop and the velocity reversals that follow.
///
/// Tolerances, of each variable's range over the run: positions 2e-7 (measured up to 1.6e-8 for
/// the adaptive solvers at rtol 1e-8, 1e-9 for RK4 at 1e-5 s: the local tolerance accumulated
/// over ~1e4 steps and the flank kinks); velocities 3e-5 (measured up to 9e-6, in omega_ww):
/// the velocities carry the flank chatter (modes of 2.7e3 to 1.4e4 rad/s) and samples inside a
/// step come from the dense output (4th order for Dopri5, cubic Hermite for Rodas4), whose error
/// on those oscillations dominates.
fn check_against_rk4<S: System<N>, const N: usize>(sys: &S, inputs: &Inputs, what: &str) {
    let reference = run(sys, inputs, Rk4 { dt: 1e-6 }, 1.0);
    let mut solvers = vec![("rk4 dt 1e-5", SolverConfig::Rk4(Rk4 { dt: 1e-5 }))];
    solvers.extend(adaptive_solvers(1e-8));
    for (name, solver) in solvers {
        let errs = scaled_errors(&reference, &run(sys, inputs, solver, 1.0), N);
        eprintln!(
            "{what}: {name}: {:?}",
            errs.iter().map(|e| format!("{e:.1e}")).collect::<Vec<_>>()
        );
        let (pos, vel) = errs.split_at(N / 2);
        let (p, v) = (
            pos.iter().copied().fold(0.0, f64::max),
            vel.iter().copied().fold(0.0, f64::max),
        );
        assert!(
            p < 2e-7,
            "{what}: {name}: positions deviate {p:e} of their range from RK4 at 1e-6 s"
        );
        assert!(
            v < 3e-5,
            "{what}: {name}: velocities deviate {v:e} of their range from RK4 at 1e-6 s"
        );
    }
}

fn models() -> (Eps, Hwa, Rwa) {
    let p = Parameters::embedded();
    (Eps::new(*p.eps()), Hwa::new(*p.hwa()), Rwa::new(*p.rwa()))
}

/// The paper's reference pulse (EPS, RWA).
fn pulse() -> Inputs {
    Inputs::motor(Signal::pulse(4.5, 0.125))
}

/// The HWA's pulse near the best amplitude.
fn hwa_pulse() -> Inputs {
    Inputs::motor(Signal::pulse(3.2769, 0.125))
}

#[test]
fn eps_solvers_match_small_step_rk4() {
    check_against_rk4(&models().0, &pulse(), "eps");
}

#[test]
fn hwa_solvers_match_small_step_rk4() {
    check_against_rk4(&models().1, &hwa_pulse(), "hwa");
}

#[test]
fn rwa_solvers_match_small_step_rk4() {
    check_against_rk4(&models().2, &pulse(), "rwa");
}

/// The benchmark's accuracy target, as a test: a whole 5 s EPS run (through the stop of the
/// motion) ends within 1e-6 relative of RK4 at 1e-6 s in theta_sw with the default solver.
#[test]
fn default_solver_final_angle_within_1e_6_of_small_step_rk4() {
    let eps = models().0;
    let s = Sampling {
        t_end: 5.0,
        interval: 1e-3,
    };
    let reference = integrate(
        &mut Rk4 { dt: 1e-6 }.stepper(),
        &eps,
        &pulse(),
        [0.0; 10],
        s,
        |_, _, _| {},
    )
    .unwrap()[0];
    let mut stepper = SolverConfig::default().stepper();
    let x = integrate(&mut stepper, &eps, &pulse(), [0.0; 10], s, |_, _, _| {}).unwrap();
    let rel = (x[0] - reference).abs() / reference.abs();
    assert!(rel < 1e-6, "default solver: final theta_sw off by {rel:e} relative");
}

/// The error falls as the tolerance falls (rtol 1e-4, 1e-6, 1e-8; atol = rtol / 100), on the EPS
/// over 1 s, for each adaptive solver: each tenfold hundredfold tightening gains at least a
/// factor 3 (Dopri5 is held near its stability limit at loose tolerances, so its error there is
/// already smaller than asked; measured gains are 10 to 1000).
#[test]
fn error_falls_with_tolerance() {
    let eps = models().0;
    let reference = run(&eps, &pulse(), Rk4 { dt: 1e-6 }, 1.0);
    for k in 0..2 {
        let errors: Vec<f64> = [1e-4, 1e-6, 1e-8]
            .iter()
            .map(|&rtol| {
                let (_, solver) = adaptive_solvers(rtol)[k];
                max_scaled_error(&reference, &run(&eps, &pulse(), solver, 1.0), 10)
            })
            .collect();
        let name = adaptive_solvers(1e-6)[k].0;
        eprintln!("{name}: errors {errors:?} at rtol 1e-4, 1e-6, 1e-8");
        assert!(
            errors[1] * 3.0 < errors[0] && errors[2] * 3.0 < errors[1],
            "{name}: errors {errors:?} at rtol 1e-4, 1e-6, 1e-8"
        );
    }
}

/// A test system that stops being finite: `x' = x^2` from x(0) = 1 blows up at t = 1, and `y`
/// gets a NaN slope after t = 0.5 when `nan_after` is set.
struct BlowUp {
    nan_after: bool,
}

/// It has no inputs of its own; it borrows the HWA's port struct (all zero).
impl System<2> for BlowUp {
    type Input = HwaPorts;

    fn name(&self) -> &'static str {
        "blow-up"
    }
    fn state_names(&self) -> [&'static str; 2] {
        ["x", "y"]
    }
    fn rhs(&self, t: f64, s: &[f64; 2], _u: &HwaPorts, ds: &mut [f64; 2]) {
        ds[0] = if self.nan_after { 0.0 } else { s[0] * s[0] };
        ds[1] = if self.nan_after && t > 0.5 { f64::NAN } else { 1.0 };
    }
    fn jacobian(&self, _t: f64, s: &[f64; 2], _u: &HwaPorts, jac: &mut [[f64; 2]; 2]) {
        *jac = [[if self.nan_after { 0.0 } else { 2.0 * s[0] }, 0.0], [0.0, 0.0]];
    }
    fn input_rate(&self, _t: f64, _s: &[f64; 2], _u: &HwaPorts, _du: &HwaPorts, dfdt: &mut [f64; 2]) {
        *dfdt = [0.0; 2]; // piecewise constant in t
    }
}

#[test]
fn non_finite_state_stops_with_diverged() {
    let solvers: [SolverConfig; 3] = [
        SolverConfig::Rk4(Rk4 { dt: 1e-3 }),
        SolverConfig::Dopri5(Dopri5::new(1e-6, 1e-9).unwrap()),
        SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-9).unwrap()),
    ];
    let s = Sampling {
        t_end: 2.0,
        interval: 1e-2,
    };
    for solver in solvers {
        for (nan_after, variable, near) in [(false, "x", 1.0), (true, "y", 0.5)] {
            let sys = BlowUp { nan_after };
            let mut seen_non_finite = false;
            let r = integrate(
                &mut solver.stepper(),
                &sys,
                &Held(HwaPorts::default()),
                [1.0, 0.0],
                s,
                |_, _, x| {
                    seen_non_finite |= x.iter().any(|v| !v.is_finite());
                },
            );
            match r {
                Err(CoreError::Diverged { time, variable: v, .. }) => {
                    assert_eq!(v, variable, "{solver}");
                    assert!(
                        (time - near).abs() < 0.02,
                        "{solver}: diverged at {time}, expected ~{near}"
                    );
                }
                other => panic!("{solver}: expected Diverged, got {other:?}"),
            }
            assert!(!seen_non_finite, "{solver}: the observer saw a non-finite state");
        }
    }
}

/// A stiff linear pair: one mode at -1e9 rad/s (the fast one) and one at -1 rad/s.
struct Stiff;

impl System<2> for Stiff {
    type Input = HwaPorts;

    fn name(&self) -> &'static str {
        "stiff"
    }
    fn state_names(&self) -> [&'static str; 2] {
        ["fast", "slow"]
    }
    fn rhs(&self, _t: f64, s: &[f64; 2], _u: &HwaPorts, ds: &mut [f64; 2]) {
        ds[0] = -1e9 * (s[0] - s[1]);
        ds[1] = -s[1];
    }
    fn jacobian(&self, _t: f64, _s: &[f64; 2], _u: &HwaPorts, jac: &mut [[f64; 2]; 2]) {
        *jac = [[-1e9, 1e9], [0.0, -1.0]];
    }
}

/// Dopri5 can follow the -1e9 rad/s mode only with steps below its stability limit, about
/// 3.3e-9 s: 3e8 steps for 1 s. The step budget (a mean step of MIN_MEAN_STEP = 5 us at rtol
/// 1e-6, so 2e5 steps over 1 s) stops it with StepBudget instead of crawling; Rodas4 steps over the mode and
/// finishes within the budget, on the slow mode's e^-t.
#[test]
fn an_explicit_solver_at_its_stability_limit_stops_at_the_step_budget() {
    let s = Sampling {
        t_end: 1.0,
        interval: 1e-2,
    };
    let run = |solver: SolverConfig| {
        let mut last = [0.0; 2];
        let r = integrate(
            &mut solver.stepper(),
            &Stiff,
            &Held(HwaPorts::default()),
            [1.0, 1.0],
            s,
            |_, _, x| last = *x,
        );
        (r, last)
    };
    match run(SolverConfig::Dopri5(Dopri5::new(1e-6, 1e-9).unwrap())).0 {
        Err(CoreError::StepBudget {
            start,
            time,
            end,
            steps,
        }) => {
            assert_eq!((start, end), (0.0, 1.0));
            assert_eq!(steps, (1.0 / steerfeel::MIN_MEAN_STEP).ceil() as u64);
            assert!(time < 0.01, "stuck near the start at the stability limit: {time}");
        }
        other => panic!("expected StepBudget, got {other:?}"),
    }
    let (r, last) = run(SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-9).unwrap()));
    r.expect("Rodas4 handles the stiff mode");
    assert!((last[1] - (-1.0f64).exp()).abs() < 1e-5, "{last:?}");
}

/// The three solvers at the settings the accuracy tests use.
fn all_solvers() -> Vec<SolverConfig> {
    let mut solvers = vec![SolverConfig::Rk4(Rk4 { dt: 1e-5 })];
    solvers.extend(adaptive_solvers(1e-8).map(|s| s.1));
    solvers
}

/// A stepper carries nothing from one run to the next: a run on a stepper that has just
/// integrated something else (another input, a longer horizon, a state far from rest) equals, bit
/// for bit, the run on a fresh stepper. This fails if a stepper kept its last step size, its
/// FSAL stage, its Jacobian or its time past `integrate`'s restart.
#[test]
fn a_used_stepper_gives_the_same_run_as_a_fresh_one() {
    let eps = models().0;
    let s = Sampling {
        t_end: 0.5,
        interval: 1e-3,
    };
    let other = Inputs {
        motor_torque: Signal::Step {
            amplitude: -2.0,
            start: 0.01,
        },
        driver_torque: Signal::Sine {
            amplitude: 1.0,
            frequency: 5.0,
            start: 0.0,
        },
        rack_force: Signal::Zero,
    };
    for solver in all_solvers() {
        let record = |stepper: &mut steerfeel::AnyStepper<10>| {
            let mut rows = Vec::new();
            let end = integrate(stepper, &eps, &pulse(), [0.0; 10], s, |_, t, x| {
                rows.push(t.to_bits());
                rows.extend(x.iter().map(|v| v.to_bits()));
            })
            .unwrap();
            (rows, end.map(f64::to_bits))
        };
        let fresh = record(&mut solver.stepper());
        let mut used = solver.stepper();
        integrate(
            &mut used,
            &eps,
            &other,
            [0.3; 10],
            Sampling {
                t_end: 0.7,
                interval: 0.1,
            },
            |_, _, _| {},
        )
        .unwrap();
        assert!(used.stats().accepted > 0);
        assert!(
            record(&mut used) == fresh,
            "{solver}: a used stepper's run differs from a fresh one's"
        );
    }
}

/// The experiment's parallel family (rayon) and its refinement give the same result, bit for
/// bit, on one thread and on many: the family is collected in grid order and nothing depends on
/// which member finishes first.
#[test]
fn experiment_on_one_thread_equals_experiment_on_many() {
    let config = steerfeel::ExperimentConfig {
        amplitudes: vec![2.5, 3.0, 3.3, 3.6],
        ..Default::default()
    };
    let p = Parameters::embedded();
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| steerfeel::run_experiment(&p, &config, &steerfeel::NoProgress).unwrap())
    };
    let one = on(1);
    let default_pool = steerfeel::run_experiment(&p, &config, &steerfeel::NoProgress).unwrap();
    let many = on(8);
    for (name, r) in [("default pool", &default_pool), ("8 threads", &many)] {
        assert_eq!(r.best.amplitude.to_bits(), one.best.amplitude.to_bits(), "{name}");
        assert_eq!(r.tau_hwa.to_bits(), one.tau_hwa.to_bits(), "{name}");
        for (a, b) in r.family.iter().zip(&one.family) {
            assert_eq!(a.amplitude.to_bits(), b.amplitude.to_bits(), "{name}: grid order");
            assert_eq!(
                a.mean_relative_error_pct.to_bits(),
                b.mean_relative_error_pct.to_bits(),
                "{name}: A = {}",
                a.amplitude
            );
        }
        assert!(*r == one, "{name}: the result differs from the one-thread run");
    }
}

/// Each sample is the state at its time, checked against runs that end there: with RK4 (which
/// cuts its steps at every sample) the state at sample k is, bit for bit, the final state of a
/// separate run whose t_end is k * 1 ms. With the adaptive solvers the sample at the pulse edge
/// (0.125 s) is, bit for bit, the end state of a run that ends there: they stop on the switch
/// time instead of stepping across it and interpolating. Their other samples come from the
/// dense output; they must lie within a fraction of each variable's range over the run of a run
/// that ends there (both are solutions to rtol 1e-6, with other last steps): positions 1e-7
/// (measured up to 1.1e-8), velocities 1e-4 (measured up to 2.5e-5, Dopri5's omega_ww: the
/// velocities carry the flank chatter, whose dense output is the least accurate, see
/// `check_against_rk4`).
#[test]
fn samples_are_the_states_at_their_times() {
    let eps = models().0;
    let interval = 1e-3;
    let mut solvers = vec![("rk4", SolverConfig::Rk4(Rk4 { dt: 1e-5 }))];
    solvers.extend(adaptive_solvers(1e-6));
    for (name, solver) in solvers {
        let traj = simulate(&eps, &pulse(), solver, Sampling { t_end: 0.3, interval }).unwrap();
        assert_eq!(traj.len(), 301, "{name}");
        let range: Vec<f64> = (0..10)
            .map(|i| traj.column(i).iter().fold(0.0f64, |m, v| m.max(v.abs())))
            .collect();
        for (k, &t) in traj.times().iter().enumerate() {
            assert_eq!(t, k as f64 * interval, "{name}: sample {k}");
        }
        for k in [1usize, 7, 60, 124, 125, 126, 200, 299] {
            let t_k = k as f64 * interval;
            let end = integrate(
                &mut solver.stepper(),
                &eps,
                &pulse(),
                [0.0; 10],
                Sampling { t_end: t_k, interval },
                |_, _, _| {},
            )
            .unwrap();
            let row = traj.row(k);
            if name == "rk4" || k == 125 {
                for i in 0..10 {
                    assert_eq!(
                        row[i].to_bits(),
                        end[i].to_bits(),
                        "{name}: sample {k}, {}: {} vs a run ending at {t_k} s: {}",
                        Eps::STATE_NAMES[i],
                        row[i],
                        end[i]
                    );
                }
            } else {
                for i in 0..10 {
                    let dev = (row[i] - end[i]).abs() / range[i];
                    let tol = if i < 5 { 1e-7 } else { 1e-4 };
                    assert!(
                        dev <= tol,
                        "{name}: sample {k}, {}: {} vs a run ending at {t_k} s: {} ({dev:e} of its range)",
                        Eps::STATE_NAMES[i],
                        row[i],
                        end[i]
                    );
                }
            }
        }
    }
}
