//! Physics properties over random parameter sets (proptest): mirror symmetry, zero input gives
//! rest, the energy balance, and a trajectory independent of how it is cut into steps. The
//! same properties as `physics.rs` and `stepwise.rs` check on the default set, here over sets a
//! user could meet: every key of the EPS, the HWA and the RWA multiplied by its own factor in
//! [0.5, 2] (log-uniform) from the embedded default (the schema's constraints, > 0, >= 0 and
//! angles in (0, 90) degrees, hold throughout: the largest angle is 2 x 19.54 degrees), under
//! random inputs of the sizes the paper uses.
//!
//! Case counts are fixed in code (not `PROPTEST_CASES`) and so is the seed, so CI runs the same
//! cases every time and a failure reproduces without a regression file (none is written); each
//! property's count is set so that the whole file runs in well under a minute in release on two
//! shared cores (see each `ProptestConfig`).

mod common;

use common::Audited;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use steerfeel::{
    simulate, Dopri5, EnergyAudit, Eps, Hwa, InputSource, Inputs, Parameters, Rk4, Rodas4, Rwa, Sampling, Signal,
    SolverConfig, Stepper, System, Tolerances, Trajectory,
};

/// The fixed seed of every property's cases.
const SEED: u64 = 0x5EE7_FEE1;

/// Keys of the three systems (not the excitation: the inputs are drawn on their own; not the
/// `*.lugre.*` keys, which do not act on these tanh models).
fn system_paths() -> Vec<String> {
    Parameters::paths()
        .into_iter()
        .filter(|p| !p.starts_with("excitation.") && !p.contains(".lugre."))
        .collect()
}

/// A parameter set: each key of each system at its default times `2^u`, `u` in [-1, 1].
fn parameter_set() -> impl Strategy<Value = Parameters> {
    let n = system_paths().len();
    proptest::collection::vec(-1.0f64..=1.0, n).prop_map(|exponents| {
        let mut p = Parameters::embedded();
        // eps first (its `set` also moves the hwa/rwa keys that inherit it), then the hwa and
        // rwa keys, each with its own factor: Parameters::paths is in that order.
        for (path, u) in system_paths().iter().zip(exponents) {
            let value = p.get(path).expect("own path") * 2f64.powf(u);
            p.set(path, value).expect("a factor in [0.5, 2] keeps every constraint");
        }
        p
    })
}

/// Inputs at all three ports: the paper's pulse (amplitude 0.5 to 5 N m either way, 50 to 200
/// ms), a driver's sine (up to 1 N m, 0.5 to 5 Hz, starting within 0.1 s) and a rack force step
/// (up to 500 N either way, within 0.3 s). Each model takes the ports it has.
fn inputs() -> impl Strategy<Value = Inputs> {
    (
        (0.5f64..5.0, any::<bool>(), 0.05f64..0.2),
        (0.0f64..1.0, 0.5f64..5.0, 0.0f64..0.1),
        (-500.0f64..500.0, 0.0f64..0.3),
    )
        .prop_map(
            |((a, negative, duration), (s_amp, freq, s_start), (f_amp, f_start))| Inputs {
                motor_torque: Signal::pulse(if negative { -a } else { a }, duration),
                driver_torque: Signal::Sine {
                    amplitude: s_amp,
                    frequency: freq,
                    start: s_start,
                },
                rack_force: Signal::Step {
                    amplitude: f_amp,
                    start: f_start,
                },
            },
        )
}

/// The inputs without the ports the HWA (no rack) or the RWA (no steering wheel) lacks.
fn for_hwa(i: &Inputs) -> Inputs {
    Inputs {
        rack_force: Signal::Zero,
        ..i.clone()
    }
}

fn for_rwa(i: &Inputs) -> Inputs {
    Inputs {
        driver_torque: Signal::Zero,
        ..i.clone()
    }
}

/// 0.3 s sampled every millisecond: the pulse, its decay and most of the settling.
const RUN: Sampling = Sampling {
    t_end: 0.3,
    interval: 1e-3,
};

/// The three solvers at their defaults (RK4 at 1e-5 s, the adaptive ones at rtol 1e-6,
/// atol 1e-8).
const SOLVERS: [SolverConfig; 3] = [
    SolverConfig::Rk4(Rk4 {
        dt: SolverConfig::DEFAULT_DT,
    }),
    SolverConfig::DEFAULT,
    SolverConfig::Rodas4(Rodas4 {
        tol: Tolerances {
            rtol: SolverConfig::DEFAULT_RTOL,
            atol: SolverConfig::DEFAULT_ATOL,
        },
    }),
];

/// The three models of `p` under `inputs` (each given the ports it has) with `solver`.
fn all_three(p: &Parameters, inputs: &Inputs, solver: SolverConfig) -> [Trajectory; 3] {
    [
        simulate(&Eps::new(*p.eps()), inputs, solver, RUN).unwrap(),
        simulate(&Hwa::new(*p.hwa()), &for_hwa(inputs), solver, RUN).unwrap(),
        simulate(&Rwa::new(*p.rwa()), &for_rwa(inputs), solver, RUN).unwrap(),
    ]
}

proptest! {
    // 64 sets x 3 solvers x 3 models x 2 runs of 0.3 s: about 3 s in release (of the file's
    // 14 s measured on two loaded cores); 64 sets give each of the 61 factors both halves of
    // its range many times over.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Guards the oddness of the models: max(h0 +- dh, 0) swap under dh -> -dh, tanh and the
    /// damping terms are odd, and every solver's arithmetic is symmetric in the sign (IEEE
    /// rounding is; the step control uses magnitudes; Rodas4's Jacobian is even and its LU
    /// pivots on magnitudes), so the negated inputs give the negated trajectory bit for bit (a
    /// zero may keep its sign: 0.0 == -0.0), with every solver, on every set, not only the
    /// default one of `physics.rs` (RK4 there).
    #[test]
    fn mirrored_inputs_give_the_mirrored_trajectory_bit_for_bit(p in parameter_set(), i in inputs()) {
        let mirrored = i.scaled(-1.0);
        for solver in SOLVERS {
            let pairs = all_three(&p, &i, solver).into_iter().zip(all_three(&p, &mirrored, solver));
            for (a, b) in pairs {
                prop_assert!(a.row(a.len() - 1).iter().any(|v| v.abs() > 1e-6), "{solver}: the system must move");
                for k in 0..a.len() {
                    for (x, y) in a.row(k).iter().zip(b.row(k)) {
                        // `==`: equal bits, except that 0.0 == -0.0 (the rest state is +0.0 in both).
                        prop_assert!(*x == -*y, "{} sample {}: {} vs {}", solver, k, x, y);
                    }
                }
            }
        }
    }

    /// Guards rest: with no input nothing moves, exactly (both flanks carry the same preload, so
    /// the contact torques cancel to the bit), with every solver and on every set; a pulse of
    /// amplitude zero still puts its breakpoints into the run.
    #[test]
    fn zero_input_gives_rest_exactly(p in parameter_set(), duration in 0.05f64..0.2) {
        let none = Inputs::motor(Signal::pulse(0.0, duration));
        for solver in SOLVERS {
            for t in all_three(&p, &none, solver) {
                for k in 0..t.len() {
                    prop_assert!(t.row(k).iter().all(|&v| v == 0.0), "{} moved at sample {}: {:?}", solver, k, t.row(k));
                }
            }
        }
    }
}

/// Integrates the model with its energy audit (the input work, the dissipated energy and the
/// coupling work as three more states) under Dopri5 at `tol`; returns (stored energy at the end
/// minus W_in - W_diss + W_coupling, the largest of the four magnitudes).
fn energy_residual<S: EnergyAudit<N>, I: InputSource<S::Input>, const N: usize, const M: usize>(
    system: &S,
    inputs: &I,
    tol: Tolerances,
) -> (f64, f64) {
    let audited: Audited<'_, S, I, N, M> = Audited::new(system, inputs);
    let x = audited.run(Dopri5 { tol }, RUN.t_end);
    let mut state = [0.0; N];
    state.copy_from_slice(&x[..N]);
    let stored = system.stored_energy(&state);
    let (w_in, w_diss, w_coupling) = (x[N], x[N + 1], x[N + 2]);
    let scale = [stored, w_in, w_diss, w_coupling]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    (stored - (w_in - w_diss + w_coupling), scale)
}

/// The tolerances of the energy runs: tight, so the balance's own error is far below any
/// modelling mistake (a missing cos(beta) in the contact energy breaks it by about 6 %).
const ENERGY_TOL: Tolerances = Tolerances {
    rtol: 1e-9,
    atol: 1e-12,
};

/// The energy residual allowed, relative to the largest energy of the balance.
const ENERGY_RESIDUAL: f64 = 20.0 * ENERGY_TOL.rtol;

proptest! {
    // 64 sets x 3 models at rtol 1e-9: about 4 s in release.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Guards the energy accounts of every part on every set: d/dt stored = P_in - P_diss +
    /// P_coupling holds exactly for the equations as implemented, so integrating both sides with
    /// the state leaves only the solver's error. The four integrals are states under the same
    /// error control, each step's local error within rtol of its size; the residual stays within
    /// ENERGY_RESIDUAL = 20 rtol of the largest energy (measured at most 1.25 rtol over these
    /// cases: the local errors of some 1e4 steps, mostly cancelling; 20 leaves a margin for
    /// other platforms' float functions and is still 2e-8, far below a modelling mistake).
    /// Random r_p and C_f make the rack coupling non-conservative, so its work is checked too.
    #[test]
    fn energy_in_equals_stored_plus_dissipated(p in parameter_set(), i in inputs()) {
        let results = [
            ("eps", energy_residual::<_, _, 10, 13>(&Eps::new(*p.eps()), &i, ENERGY_TOL)),
            ("hwa", energy_residual::<_, _, 8, 11>(&Hwa::new(*p.hwa()), &for_hwa(&i), ENERGY_TOL)),
            ("rwa", energy_residual::<_, _, 8, 11>(&Rwa::new(*p.rwa()), &for_rwa(&i), ENERGY_TOL)),
        ];
        for (name, (residual, scale)) in results {
            prop_assert!(scale > 1e-6, "{}: the inputs must do work", name);
            prop_assert!(
                residual.abs() <= ENERGY_RESIDUAL * scale,
                "{}: energy residual {} J of {} J ({} rtol)", name, residual, scale, residual.abs() / scale / ENERGY_TOL.rtol
            );
        }
    }
}

/// The breakpoints of `inputs` in (0, t_end).
fn breakpoints(inputs: &Inputs, t_end: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut after = 0.0;
    while let Some(b) = inputs.next_breakpoint(after).filter(|&b| b < t_end) {
        out.push(b);
        after = b;
    }
    out
}

/// Where every way of cutting the run compares its state: every 50 ms.
fn checkpoints() -> Vec<f64> {
    (1..=6).map(|k| k as f64 * 0.05).collect()
}

/// Advances a fresh stepper of `solver` from rest through the sorted `cuts` (each an
/// `advance_to`) and returns the state at each checkpoint (every checkpoint must be a cut).
fn stepped<S: System<N>, const N: usize>(
    system: &S,
    inputs: &Inputs,
    solver: SolverConfig,
    cuts: &[f64],
) -> Vec<[f64; N]>
where
    Inputs: InputSource<S::Input>,
{
    let mut stepper = solver.stepper::<N>();
    let checks = checkpoints();
    let mut out = Vec::new();
    for &t in cuts {
        stepper.advance_to(system, inputs, t).unwrap();
        if checks.contains(&t) {
            out.push(*stepper.state());
        }
    }
    assert_eq!(out.len(), checks.len(), "every checkpoint is a cut");
    out
}

/// The sorted, deduplicated union of the breakpoints, the checkpoints and `extra`.
fn cut_set(inputs: &Inputs, extra: impl IntoIterator<Item = f64>) -> Vec<f64> {
    let t_end = RUN.t_end;
    let mut cuts: Vec<f64> = breakpoints(inputs, t_end)
        .into_iter()
        .chain(checkpoints())
        .chain(extra.into_iter().filter(|&t| t > 0.0 && t < t_end))
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    cuts
}

/// The largest deviation of `b` from `a` over the checkpoints, per variable relative to that
/// variable's largest magnitude in `a`: (positions, velocities) — the first half of a state
/// are the positions.
fn deviation<const N: usize>(a: &[[f64; N]], b: &[[f64; N]]) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..N {
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x[i].abs())).max(1e-12);
        let d = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x[i] - y[i]).abs())) / scale;
        if i < N / 2 {
            worst.0 = worst.0.max(d);
        } else {
            worst.1 = worst.1.max(d);
        }
    }
    worst
}

/// Positions may differ by this much of their range between two cuttings of one run.
const CUT_POSITIONS: f64 = 1e-4;
/// Velocities may differ by this much of their range.
const CUT_VELOCITIES: f64 = 1e-2;

fn check_cuts<S: System<N>, const N: usize>(
    system: &S,
    inputs: &Inputs,
    random_cuts: &[f64],
) -> Result<(), TestCaseError>
where
    Inputs: InputSource<S::Input>,
{
    let every_ms = (1..300).map(|k| k as f64 * 1e-3);
    for solver in SOLVERS {
        let whole = stepped(system, inputs, solver, &cut_set(inputs, []));
        for (how, cuts) in [
            ("1 ms pieces", cut_set(inputs, every_ms.clone())),
            ("random cuts", cut_set(inputs, random_cuts.iter().copied())),
        ] {
            let (positions, velocities) = deviation(&whole, &stepped(system, inputs, solver, &cuts));
            prop_assert!(
                positions <= CUT_POSITIONS && velocities <= CUT_VELOCITIES,
                "{} {} in {}: positions {:e}, velocities {:e} of their range",
                system.name(),
                solver,
                how,
                positions,
                velocities
            );
        }
    }
    Ok(())
}

proptest! {
    // 64 sets x 3 models x 3 solvers x 3 cuttings: about 6 s in release.
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Guards the stepping path: a trajectory driven through `Stepper::advance_to` in one call
    /// per smooth piece of the inputs (cut only at their breakpoints and at the 50 ms
    /// checkpoints), in 1 ms pieces, or at random cut points is the same solution. Each cut
    /// restarts the error-controlled solvers (fresh first step) and moves RK4's step grid, so the
    /// bits differ, and the solutions may differ by the solver's error: positions 1e-4 of their
    /// range (100 rtol; measured at most 2.2e-5, Dopri5), velocities 1e-2 (measured at most
    /// 1.5e-3, Dopri5 on the HWA: the worm and wheel rates carry the flank chatter of the
    /// contact, modes of 3e3 to 1.4e4 rad/s that the error control follows only to rtol of the
    /// largest rates; `stepwise.rs` measured 2.6e-4 on the default set). RK4 and Rodas4 stay
    /// within 3.7e-6 (positions) and 4.4e-4 (velocities).
    #[test]
    fn a_trajectory_does_not_depend_on_how_it_is_cut(
        p in parameter_set(),
        i in inputs(),
        random_cuts in proptest::collection::vec(0.0f64..0.3, 1..40),
    ) {
        check_cuts(&Eps::new(*p.eps()), &i, &random_cuts)?;
        check_cuts(&Hwa::new(*p.hwa()), &for_hwa(&i), &random_cuts)?;
        check_cuts(&Rwa::new(*p.rwa()), &for_rwa(&i), &random_cuts)?;
    }
}
