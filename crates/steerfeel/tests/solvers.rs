//! The solvers against RK4 at a small step, their tolerance response, the analytic Jacobians
//! against finite differences, divergence and determinism.

use steerfeel::{
    simulate, Dopri5, Eps, Error, Hwa, Inputs, Jacobian, Parameters, Rk4, Rodas4, Rwa, Sampling, Signal, SolverConfig,
    System,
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
fn check_jacobian<S: Jacobian<N>, const N: usize>(sys: &S, x: &[f64; N], what: &str) {
    let mut jac = [[0.0; N]; N];
    sys.jacobian(0.05, x, &mut jac);
    for j in 0..N {
        let d = 1e-6 * x[j].abs().max(1e-3);
        let (mut xp, mut xm) = (*x, *x);
        xp[j] += d;
        xm[j] -= d;
        let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
        sys.rhs(0.05, &xp, &mut fp);
        sys.rhs(0.05, &xm, &mut fm);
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
    let c = steerfeel::WormContact::new(&Parameters::embedded().eps.worm_drive);
    let h0 = c.preload_compression;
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
    let eps = Eps::new(p.eps, inputs.clone());
    let hwa = Hwa::new(p.hwa, inputs.clone());
    let rwa = Rwa::new(p.rwa, inputs);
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
        check_jacobian(&eps, &x, "eps");
        let hwa_layout = Layout {
            sw: Some(0),
            ww: 1,
            wg: 2,
            em: 3,
            xr: None,
        };
        let x: [f64; 8] = random_state(&mut rng, lifted, &hwa_layout);
        check_jacobian(&hwa, &x, "hwa");
        let rwa_layout = Layout {
            sw: None,
            ww: 0,
            wg: 1,
            em: 2,
            xr: Some(3),
        };
        let x: [f64; 8] = random_state(&mut rng, lifted, &rwa_layout);
        check_jacobian(&rwa, &x, "rwa");
    }
}

/// All samples of a run, row-major.
fn run<I: steerfeel::Integrator<S, N>, S: System<N>, const N: usize>(sys: &S, solver: &I, t_end: f64) -> Vec<f64> {
    let traj = simulate(sys, solver, Sampling { t_end, interval: 1e-3 }).unwrap();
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
fn check_against_rk4<S: Jacobian<N>, const N: usize>(sys: &S, what: &str) {
    let reference = run(sys, &Rk4 { dt: 1e-6 }, 1.0);
    let mut solvers = vec![("rk4 dt 1e-5", SolverConfig::Rk4(Rk4 { dt: 1e-5 }))];
    solvers.extend(adaptive_solvers(1e-8));
    for (name, solver) in solvers {
        let errs = scaled_errors(&reference, &run(sys, &solver, 1.0), N);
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
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    (
        Eps::new(p.eps, inputs.clone()),
        Hwa::new(p.hwa, Inputs::motor(Signal::pulse(3.2769, 0.125))),
        Rwa::new(p.rwa, inputs),
    )
}

#[test]
fn eps_solvers_match_small_step_rk4() {
    check_against_rk4(&models().0, "eps");
}

#[test]
fn hwa_solvers_match_small_step_rk4() {
    check_against_rk4(&models().1, "hwa");
}

#[test]
fn rwa_solvers_match_small_step_rk4() {
    check_against_rk4(&models().2, "rwa");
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
    let reference = Rk4 { dt: 1e-6 }.integrate(&eps, [0.0; 10], s, |_, _, _| {}).unwrap()[0];
    let x = steerfeel::Integrator::solve(&SolverConfig::default(), &eps, [0.0; 10], s, |_, _, _| {}).unwrap();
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
    let reference = run(&eps, &Rk4 { dt: 1e-6 }, 1.0);
    for k in 0..2 {
        let errors: Vec<f64> = [1e-4, 1e-6, 1e-8]
            .iter()
            .map(|&rtol| {
                let (_, solver) = adaptive_solvers(rtol)[k];
                max_scaled_error(&reference, &run(&eps, &solver, 1.0), 10)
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

impl System<2> for BlowUp {
    fn state_names(&self) -> [&'static str; 2] {
        ["x", "y"]
    }
    fn rhs(&self, t: f64, s: &[f64; 2], ds: &mut [f64; 2]) {
        ds[0] = if self.nan_after { 0.0 } else { s[0] * s[0] };
        ds[1] = if self.nan_after && t > 0.5 { f64::NAN } else { 1.0 };
    }
    fn switch_times(&self) -> Vec<f64> {
        vec![]
    }
}

impl Jacobian<2> for BlowUp {
    fn jacobian(&self, _t: f64, s: &[f64; 2], jac: &mut [[f64; 2]; 2]) {
        *jac = [[if self.nan_after { 0.0 } else { 2.0 * s[0] }, 0.0], [0.0, 0.0]];
    }
    fn time_derivative(&self, _t: f64, _s: &[f64; 2], dfdt: &mut [f64; 2]) {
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
            let r = steerfeel::Integrator::solve(&solver, &sys, [1.0, 0.0], s, |_, _, x| {
                seen_non_finite |= x.iter().any(|v| !v.is_finite());
            });
            match r {
                Err(Error::Diverged { time, variable: v, .. }) => {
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

#[test]
fn same_input_gives_bit_identical_output() {
    let (eps, hwa, _) = models();
    let mut solvers = vec![SolverConfig::Rk4(Rk4 { dt: 1e-5 })];
    solvers.extend(adaptive_solvers(1e-8).map(|s| s.1));
    for solver in solvers {
        let a = run(&eps, &solver, 0.5);
        let b = run(&eps, &solver, 0.5);
        assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()), "{solver}");
    }
    // The parallel family and the refinement, twice.
    let config = steerfeel::ExperimentConfig {
        amplitudes: vec![2.5, 3.0, 3.3, 3.6],
        ..Default::default()
    };
    let p = Parameters::embedded();
    let r1 = steerfeel::run_experiment(&p, &config, &steerfeel::NoProgress).unwrap();
    let r2 = steerfeel::run_experiment(&p, &config, &steerfeel::NoProgress).unwrap();
    assert_eq!(r1.best.amplitude.to_bits(), r2.best.amplitude.to_bits());
    assert_eq!(r1, r2);
    let _ = hwa;
}

/// Samples fall exactly on the grid, the pulse edge is a sample, and the state there is the
/// left piece's end: the adaptive solvers stop on the switch time.
#[test]
fn adaptive_samples_are_on_the_grid() {
    let eps = models().0;
    for (name, solver) in adaptive_solvers(1e-6) {
        let traj = simulate(
            &eps,
            &solver,
            Sampling {
                t_end: 0.3,
                interval: 1e-3,
            },
        )
        .unwrap();
        assert_eq!(traj.len(), 301, "{name}");
        for (k, &t) in traj.times().iter().enumerate() {
            assert_eq!(t, k as f64 * 1e-3, "{name}");
        }
    }
}

/// The hand-written LU with partial pivoting solves random 10 x 10 systems (including ones that
/// need row swaps: a zero leading entry) to a residual of 1e-12 relative, and reports a singular
/// matrix instead of dividing by zero.
#[test]
fn lu_solves_random_systems_and_flags_singular_ones() {
    let mut rng = Rng(12345);
    for k in 0..100 {
        let mut a = [[0.0; 10]; 10];
        for row in a.iter_mut() {
            for v in row.iter_mut() {
                *v = rng.next();
            }
        }
        if k % 2 == 0 {
            a[0][0] = 0.0; // forces a pivot swap
        }
        let b: [f64; 10] = std::array::from_fn(|_| rng.next());
        let (mut lu, mut piv, mut x) = (a, [0usize; 10], b);
        assert!(steerfeel::lu_factor(&mut lu, &mut piv));
        steerfeel::lu_solve(&lu, &piv, &mut x);
        let scale =
            a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs())) * x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..10 {
            let r: f64 = (0..10).map(|j| a[i][j] * x[j]).sum::<f64>() - b[i];
            assert!(
                r.abs() <= 1e-12 * scale.max(1.0),
                "system {k}: residual {r:e} in row {i}"
            );
        }
    }
    let mut singular = [[1.0, 2.0], [2.0, 4.0]];
    assert!(!steerfeel::lu_factor(&mut singular, &mut [0; 2]));
}
