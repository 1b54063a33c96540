//! Shared test helpers: one closeness check with a stated tolerance, and an energy-audit wrapper.
#![allow(dead_code)]

use std::marker::PhantomData;

use steerfeel::{integrate, EnergyAudit, InputSource, Sampling, SolverConfig, System};

/// A reference value with its tolerance and the reason for that tolerance.
pub struct Expect {
    /// What is checked.
    pub name: &'static str,
    /// The known answer.
    pub want: f64,
    /// Allowed absolute deviation.
    pub tol: f64,
    /// Why this tolerance.
    pub why: &'static str,
}

/// Checks `got` against an expectation; the panic message explains the tolerance.
pub fn check(got: f64, e: &Expect) {
    assert!(
        got.is_finite() && (got - e.want).abs() <= e.tol,
        "{}: got {got}, want {} ± {} ({}); deviation {}",
        e.name,
        e.want,
        e.tol,
        e.why,
        (got - e.want).abs()
    );
}

/// Checks a value within a relative tolerance.
pub fn check_rel(name: &str, got: f64, want: f64, rel: f64, why: &str) {
    assert!(
        got.is_finite() && (got - want).abs() <= rel * want.abs(),
        "{name}: got {got}, want {want} within {rel} relative ({why}); relative deviation {}",
        ((got - want) / want).abs()
    );
}

/// Wraps a model and the input source that drives it, so that the state carries three more
/// entries: the work done by the inputs, the energy dissipated, and the work of
/// non-conservative couplings. `M` must be `N + 3`. The wrapper's ports are the model's: the
/// integrator evaluates `input` and hands the values to both the model and its audit.
pub struct Audited<'a, S, I, const N: usize, const M: usize> {
    pub inner: &'a S,
    pub input: &'a I,
    _m: PhantomData<[f64; M]>,
}

impl<'a, S: EnergyAudit<N>, I: InputSource<S::Input>, const N: usize, const M: usize> Audited<'a, S, I, N, M> {
    pub fn new(inner: &'a S, input: &'a I) -> Self {
        assert_eq!(M, N + 3, "Audited needs M = N + 3");
        Self {
            inner,
            input,
            _m: PhantomData,
        }
    }

    /// Integrates the audited model from rest to `t_end` under its own input with `solver`;
    /// returns the final augmented state.
    pub fn run(&self, solver: impl Into<SolverConfig>, t_end: f64) -> [f64; M] {
        let mut stepper = solver.into().stepper::<M>();
        integrate(
            &mut stepper,
            self,
            self.input,
            [0.0; M],
            Sampling { t_end, interval: t_end },
            |_, _, _| {},
        )
        .unwrap()
    }
}

impl<S: EnergyAudit<N>, I, const N: usize, const M: usize> System<M> for Audited<'_, S, I, N, M> {
    type Input = S::Input;

    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn state_names(&self) -> [&'static str; M] {
        let mut names = ["audit"; M];
        names[..N].copy_from_slice(&self.inner.state_names());
        names
    }

    fn rhs(&self, t: f64, state: &[f64; M], u: &S::Input, dstate: &mut [f64; M]) {
        let mut x = [0.0; N];
        x.copy_from_slice(&state[..N]);
        let mut dx = [0.0; N];
        self.inner.rhs(t, &x, u, &mut dx);
        dstate[..N].copy_from_slice(&dx);
        dstate[N] = self.inner.input_power(&x, u);
        dstate[N + 1] = self.inner.dissipated_power(&x);
        dstate[N + 2] = self.inner.coupling_power(&x);
    }
}

/// Dense square matrix as rows, for reference solutions in tests.
pub type Mat = Vec<Vec<f64>>;

/// The largest augmented matrix [`linear_step`] exponentiates (a system's states and its
/// constant term), the rest zero (which leaves the exponential's leading block bit for bit).
const MAX_AUGMENTED: usize = 16;

/// For a linear system `x' = A x + b(u)`, returns `A` and the constant term `b` under the input
/// values `u`, read off the right-hand side with perturbations of 1e-3 (small enough to stay in
/// a piecewise-linear model's linear piece).
pub fn linearise<S: System<N>, const N: usize>(system: &S, u: &S::Input) -> (Mat, Vec<f64>) {
    const EPS: f64 = 1e-3;
    let zero = [0.0; N];
    let mut b = [0.0; N];
    system.rhs(0.0, &zero, u, &mut b);
    let mut a = vec![vec![0.0; N]; N];
    for j in 0..N {
        let mut e = [0.0; N];
        e[j] = EPS;
        let mut col = [0.0; N];
        system.rhs(0.0, &e, u, &mut col);
        for i in 0..N {
            a[i][j] = (col[i] - b[i]) / EPS;
        }
    }
    (a, b.to_vec())
}

/// Exact solution of `x' = A x + b` over a time `h` from `x0`, via the exponential (`expm`) of the
/// augmented matrix `[[A, b], [0, 0]]` (works for singular `A`, e.g. a free rotation).
pub fn linear_step(a: &Mat, b: &[f64], x0: &[f64], h: f64) -> Vec<f64> {
    let n = a.len();
    assert!(n < MAX_AUGMENTED, "{n} states: at most {} here", MAX_AUGMENTED - 1);
    let mut aug = [[0.0; MAX_AUGMENTED]; MAX_AUGMENTED];
    for i in 0..n {
        for j in 0..n {
            aug[i][j] = a[i][j] * h;
        }
        aug[i][n] = b[i] * h;
    }
    let e = steerfeel::expm(&aug);
    (0..n)
        .map(|i| (0..n).map(|j| e[i][j] * x0[j]).sum::<f64>() + e[i][n])
        .collect()
}

/// RK4 at 20 us: the HWA's stiffest mode (~1 kHz) is resolved with ~50 steps per period, so its
/// angle agrees with Dopri5 at rtol 1e-6 to well under 0.01 % of the errors the matching tests
/// judge; an integrator other than the Dopri5 used inside.
pub const CHECK_SOLVER: SolverConfig = SolverConfig::Rk4(steerfeel::Rk4 { dt: 2e-5 });

/// The errors of `strategy`'s torque in `m`, re-simulated on `params`'s HWA from its table of
/// corners (the way `torque.csv` is read) with [`CHECK_SOLVER`].
pub fn recheck(
    params: &steerfeel::Parameters,
    m: &steerfeel::Matching,
    strategy: steerfeel::Strategy,
) -> steerfeel::matching::Errors {
    use steerfeel::{matching, simulate, Hwa, Inputs, Signal, Table};
    let r = m.result(strategy).expect("run");
    let (times, values) = r.torque.corners();
    let table = Table::new(times, values, "torque.csv").expect("corners increase");
    let sampling = Sampling {
        t_end: m.window_end,
        interval: m.config.sample_interval,
    };
    let hwa = simulate(
        &Hwa::new(*params.hwa()),
        &Inputs::motor(Signal::Table(table)),
        CHECK_SOLVER,
        sampling,
    )
    .expect("the HWA runs");
    let angle = hwa.column(Hwa::STEERING_WHEEL_ANGLE);
    matching::errors(&m.eps_angle, &angle, m.excitation_samples, m.config.sample_interval).expect("defined")
}

/// A piecewise-linear torque from 0 with knots every 50 ms at pseudo-random levels in
/// [0, 4.5] N m (a fixed splitmix64 sequence: the same table every run).
pub fn random_piecewise_linear() -> steerfeel::Signal {
    use steerfeel::{Signal, Table};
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

/// The references beyond the paper's pulse that a matching strategy must follow within the
/// same bounds: a 0.5 Hz sine, a ramp, and [`random_piecewise_linear`].
pub fn other_references() -> Vec<(&'static str, steerfeel::Signal)> {
    use steerfeel::Signal;
    vec![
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
    ]
}

/// The car of the boost curve alone, as it was before `[eps.controller]`: a 0.3 N m dead band,
/// v_half 10 m/s and no damping, return, friction or inertia compensation, so its column mode
/// (about 7.4 Hz) is lightly damped; the RWA steers to each angle frame as it says (no latency
/// bridged), as before.
pub fn boost_curve_alone(car: steerfeel::CarParams) -> steerfeel::CarParams {
    steerfeel::CarParams {
        assist: steerfeel::Assist {
            dead_band: 0.3,
            gain_half_speed: 10.0,
            ..car.assist
        },
        eps_controller: steerfeel::EpsEcu::from(car.assist).controller,
        rwa_controller: steerfeel::RwaController {
            latency_compensation: 0.0,
            ..car.rwa_controller
        },
        ..car
    }
}
