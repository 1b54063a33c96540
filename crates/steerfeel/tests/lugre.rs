//! The LuGre friction option of the worm contact (Canudas de Wit, Olsson, Astrom, Lischinsky
//! 1995): the law in steady sliding, below breakaway and at breakaway, the LuGre models against
//! the tanh models (friction off, steady sliding), their Jacobians, energy balance, solvers,
//! symmetry and rest, the dispatch of the experiment and `simulate_kind`, the closed-loop cars of
//! `feel` (rest, mirror, transparency, the delay margin), the front ends that refuse LuGre, and
//! the `friction_law` / `[*.lugre]` keys of a parameter file.

mod common;

use common::Audited;
use steerfeel::feel::{
    delay_margin, run_eps_car, run_feel, run_sbw_car, CarHistory, FeelConfig, LoopOutcome, Manoeuvre, ManoeuvrePlan,
    SbwOptions,
};
use steerfeel::matching::emulation_data;
use steerfeel::scaling::{run_design, Design, Factor, Range, Shard};
use steerfeel::{
    embedded_car_params, hwa_trajectory, match_eps, reference_trajectory, scaling_coefficient, simulate, simulate_kind,
    CarParams, Dopri5, EnergyAudit, Eps, FrictionLaw, Hwa, HwaStrategy, InputSource, Inputs, LuGre, LuGreFriction,
    MatchConfig, NoProgress, Parameters, Rk4, Rodas4, Rwa, Sampling, ScalingConfig, Signal, SolverConfig, Strategy,
    System, SystemKind, Trajectory, WormContact, EMBEDDED_TOML,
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

/// The embedded set with `friction_law = "lugre"` (everywhere, by inheritance) and `lugre` as
/// the `[eps.lugre]` table.
fn lugre_params(lugre: LuGre) -> Parameters {
    let mut p = Parameters::embedded();
    p.set_friction_law(SystemKind::Eps, FrictionLaw::LuGre);
    for (key, value) in [
        ("static_friction", lugre.static_friction),
        ("coulomb_friction", lugre.coulomb_friction),
        ("stribeck_speed", lugre.stribeck_speed),
        ("bristle_stiffness", lugre.bristle_stiffness),
        ("bristle_damping", lugre.bristle_damping),
        ("viscous_friction", lugre.viscous_friction),
    ] {
        p.set(&format!("eps.lugre.{key}"), value).unwrap();
    }
    p
}

/// The quasi-static breakaway torque at the motor of the HWA [N m]: with nothing but the
/// contact holding the column, T_cww = 0 (Eq. 3.28) asks F_C = mu F_N tan(gamma) / cos(beta),
/// and then Eqs. 3.24 and 3.27 give |T_cwg| = r_wg mu F_N / cos(gamma), at mu = mu_s.
fn breakaway_torque(contact: &WormContact, mu_s: f64) -> f64 {
    contact.worm_radius() * mu_s * contact.preload_normal_force() / contact.cos_gamma()
}

/// In steady sliding at |v| >> v_s the bristles settle at sgn(v) g(v) / sigma_0 and the law
/// gives mu_c + sigma_2 v; with mu_c = mu_kmax and sigma_2 = 0 the contact torques are the tanh
/// law's at |C v| >> 1, where tanh is 1.
#[test]
fn steady_sliding_gives_coulomb_plus_viscous_friction() {
    let lugre = LuGre {
        viscous_friction: 0.02,
        ..LuGre::default()
    };
    let law = LuGreFriction::new(&lugre);
    for v in [0.5f64, -0.5, 2.0] {
        // dz/dt = v - sigma_0 |v| z / g(v) at constant v: a linear ODE with rate
        // lambda = sigma_0 |v| / g, integrated by RK4 at lambda dt = 0.1 for 60 / lambda, from
        // z = 0 (it ends e^-60 from its steady state; RK4's error at lambda dt = 0.1 is ~1e-8 of
        // a step's change and does not accumulate in a decaying mode).
        let lambda = lugre.bristle_stiffness * v.abs() / lugre.coulomb_friction;
        let dt = 0.1 / lambda;
        let rate = |z: f64| law.evaluate(v, z).deflection_rate;
        let mut z = 0.0;
        for _ in 0..600 {
            let k1 = rate(z);
            let k2 = rate(z + 0.5 * dt * k1);
            let k3 = rate(z + 0.5 * dt * k2);
            let k4 = rate(z + dt * k3);
            z += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        let mu = law.evaluate(v, z).coefficient;
        // exp(-(v / v_s)^2) underflows to 0 at |v| >= 0.5 m/s = 500 v_s: g(v) = mu_c exactly.
        let want = lugre.coulomb_friction.copysign(v) + lugre.viscous_friction * v;
        common::check_rel("mu in steady sliding", mu, want, 1e-12, "RK4 at e^-60 of the transient");
    }
    // The same coefficient through the contact: the tanh law's torques at C v = 50 (tanh = 1).
    let p = Parameters::embedded();
    let contact = WormContact::new(&p.hwa().worm_drive);
    let law = LuGreFriction::new(&LuGre::default());
    let (worm_rate, wheel_rate) = (60.0, 1.0);
    let v = contact.sliding_velocity(worm_rate, wheel_rate);
    assert!(
        v * contact.friction_sharpness() > 19.1,
        "tanh saturated: C v = {}",
        v * contact.friction_sharpness()
    );
    let z = law.stribeck(v) / LuGre::default().bristle_stiffness;
    let mu = law.evaluate(v, z).coefficient;
    let (a, b) = (0.3, 0.3 * 0.2);
    let lugre_torques = contact.torques_with_friction(a, b, mu);
    let tanh_torques = contact.torques(a, b, worm_rate, wheel_rate);
    for (l, t) in [
        (lugre_torques.on_worm, tanh_torques.on_worm),
        (lugre_torques.on_wheel, tanh_torques.on_wheel),
    ] {
        common::check_rel(
            "contact torque",
            l,
            t,
            1e-14,
            "the same coefficient up to rounding in sigma_0 z",
        );
    }
}

/// Below breakaway the LuGre worm does not slide: a torque slowly raised to half the breakaway
/// torque and held deflects the bristles (|z| <= mu_s / sigma_0) and turns the column by at
/// most that presliding (z sin(gamma) / r_ww, the mesh taking it to the wheel), while the tanh
/// law, zero at zero speed, lets the same torque drive the wheel round.
#[test]
fn below_breakaway_the_lugre_worm_sticks_and_the_tanh_worm_creeps() {
    let lugre = LuGre::default();
    let p = lugre_params(lugre);
    let contact = WormContact::new(&p.hwa().worm_drive);
    let t_b = breakaway_torque(&contact, lugre.static_friction);
    let torque = Inputs::motor(Signal::Ramp {
        rate: 0.5 * t_b,
        start: 0.0,
        end: 1.0,
    });
    let sampling = Sampling {
        t_end: 2.0,
        interval: 1e-3,
    };
    let solver = Dopri5::new(1e-8, 1e-12).unwrap();
    let stuck = simulate(
        &Hwa::with_friction(*p.hwa(), LuGreFriction::new(&lugre)),
        &torque,
        solver,
        sampling,
    )
    .unwrap();
    let creeping = simulate(&Hwa::new(*p.hwa()), &torque, solver, sampling).unwrap();
    let z_max = lugre.static_friction / lugre.bristle_stiffness;
    // The column turns with the presliding along the thread, plus the flank compliance under
    // F_C = mu F_N tan(gamma) / cos(beta) (dh = F_C / 2 k_c, 1e-8 m here): 10 % margin.
    let column_bound = 1.1 * z_max * contact.sin_gamma() / contact.wheel_radius();
    let z = stuck.column(Hwa::BRISTLE_DEFLECTION);
    let peak_z = z.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        peak_z <= z_max,
        "presliding z = {peak_z} m beyond mu_s / sigma_0 = {z_max} m"
    );
    assert!(peak_z >= 0.4 * z_max, "the bristles take the load: z = {peak_z} m");
    let peak = |t: &Trajectory| t.column(1).iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(
        peak(&stuck) <= column_bound,
        "LuGre column turned {} rad, beyond its presliding {column_bound} rad",
        peak(&stuck)
    );
    // tanh: at half the LuGre breakaway (0.75 of its own mu_kmax force) it creeps at
    // tanh(C v) ~ 0.75, v ~ 1 cm/s: hundreds of times the presliding within the second held.
    assert!(
        peak(&creeping) > 100.0 * column_bound,
        "tanh column turned only {} rad",
        peak(&creeping)
    );
}

/// A slow ramp breaks the LuGre contact away near the quasi-static breakaway torque
/// r_wg mu_s F_N / cos(gamma): the friction peaks (the bristles at their largest deflection,
/// sigma_0 z close to mu_s) within 1 % of it, and then the contact slides (v > v_s).
#[test]
fn a_slow_ramp_breaks_away_near_the_static_friction() {
    let lugre = LuGre::default();
    let p = lugre_params(lugre);
    let model = Hwa::with_friction(*p.hwa(), LuGreFriction::new(&lugre));
    let contact = *model.contact();
    let t_b = breakaway_torque(&contact, lugre.static_friction);
    let rate = t_b / 2.0; // 2 s from 0 to the breakaway torque: quasi-static for these modes
    let torque = Inputs::motor(Signal::Ramp {
        rate,
        start: 0.0,
        end: 4.0,
    });
    let sampling = Sampling {
        t_end: 3.0,
        interval: 1e-4,
    };
    let traj = simulate(&model, &torque, Dopri5::new(1e-8, 1e-12).unwrap(), sampling).unwrap();
    let z = traj.column(Hwa::BRISTLE_DEFLECTION);
    let peak = (0..z.len())
        .max_by(|&a, &b| z[a].abs().total_cmp(&z[b].abs()))
        .expect("samples");
    // 1 %: at this rate the column's inertia and the dampers take about 0.2 % of the torque
    // (measured: the peak comes at 1.002 T_b; at an 8 s ramp at 1.001 T_b).
    common::check_rel(
        "breakaway torque",
        rate * traj.times()[peak],
        t_b,
        0.01,
        "quasi-static estimate of a 2 s ramp",
    );
    // The bristles reach g(v) / sigma_0 < mu_s / sigma_0 at the creep speed of the peak (v < v_s).
    let mu_peak = lugre.bristle_stiffness * z[peak];
    assert!(
        mu_peak <= lugre.static_friction && mu_peak >= 0.95 * lugre.static_friction,
        "peak sigma_0 z = {mu_peak}, mu_s = {}",
        lugre.static_friction
    );
    let slides = (peak..traj.len()).any(|k| {
        let x = traj.row(k);
        contact.sliding_velocity(x[6], x[5]).abs() > lugre.stribeck_speed
    });
    assert!(slides, "after the peak the contact slides");
}

/// The LuGre models with no Coulomb, static or viscous friction are the tanh models with
/// mu_kmax = 0 on the mechanical states: bit for bit at a fixed RK4 step (the bristle state
/// stays 0 and the contact arithmetic is the same), and within the tolerance with Dopri5 (whose
/// error norm also counts the extra state).
#[test]
fn without_friction_the_lugre_models_are_the_tanh_models() {
    let mut p = Parameters::embedded();
    for kind in ["eps", "hwa", "rwa"] {
        p.set(&format!("{kind}.worm_drive.friction_max"), 0.0).unwrap();
    }
    let off = LuGre {
        static_friction: 0.0,
        coulomb_friction: 0.0,
        viscous_friction: 0.0,
        ..LuGre::default()
    };
    let inputs = Inputs {
        motor_torque: Signal::pulse(4.5, 0.125),
        driver_torque: Signal::Sine {
            amplitude: 1.0,
            frequency: 2.0,
            start: 0.0,
        },
        rack_force: Signal::Step {
            amplitude: 300.0,
            start: 0.1,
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
    let sampling = Sampling {
        t_end: 0.5,
        interval: 1e-3,
    };
    let off_law = LuGreFriction::new(&off);
    for solver in [
        SolverConfig::from(Rk4::new(1e-5).unwrap()),
        SolverConfig::from(Dopri5::new(1e-10, 1e-12).unwrap()),
    ] {
        let pairs = [
            (
                simulate(&Eps::new(*p.eps()), &inputs, solver, sampling).unwrap(),
                simulate(&Eps::with_friction(*p.eps(), off_law), &inputs, solver, sampling).unwrap(),
            ),
            (
                simulate(&Hwa::new(*p.hwa()), &hwa_inputs, solver, sampling).unwrap(),
                simulate(&Hwa::with_friction(*p.hwa(), off_law), &hwa_inputs, solver, sampling).unwrap(),
            ),
            (
                simulate(&Rwa::new(*p.rwa()), &rwa_inputs, solver, sampling).unwrap(),
                simulate(&Rwa::with_friction(*p.rwa(), off_law), &rwa_inputs, solver, sampling).unwrap(),
            ),
        ];
        for (tanh, lugre) in &pairs {
            assert_eq!(lugre.width(), tanh.width() + 1);
            for k in 0..tanh.len() {
                let (a, b) = (tanh.row(k), lugre.row(k));
                assert_eq!(b[tanh.width()], 0.0, "z stays 0");
                for (i, (x, y)) in a.iter().zip(b).enumerate() {
                    match solver {
                        SolverConfig::Rk4(_) => assert_eq!(x, y, "{} sample {k}", tanh.names()[i]),
                        // Dopri5 at rtol 1e-10: the two runs take different steps; the local
                        // errors of 1e-10 grow through the contact's fast modes to 2e-7 at
                        // most over the run (measured): 1e-6 bounds that.
                        _ => assert!(
                            (x - y).abs() <= 1e-6 * x.abs() + 1e-9,
                            "{} sample {k}: {x} vs {y}",
                            tanh.names()[i]
                        ),
                    }
                }
            }
        }
    }
}

/// Central differences of `rhs`, compared entry by entry with the analytic Jacobian: 1e-5
/// relative to the entry plus 1e-7 of the largest entry of its row (central differences are
/// O(delta^2) on smooth pieces; the states keep |h0 +- dh| > 0.2 h0 and |v| > 0, so no
/// difference straddles a kink of max() or |v|). The steps are 1e-6 of each variable, at least of 1e-3 (rad, m, rad/s, m/s) and of z_max for
/// the bristle deflection (a smaller step on z would drown the difference in the round-off of
/// forces of 1e5).
fn check_jacobian<S: System<N>, const N: usize>(sys: &S, u: &S::Input, x: &[f64; N], z_max: f64, what: &str) {
    let mut jac = [[0.0; N]; N];
    sys.jacobian(0.05, x, u, &mut jac);
    for j in 0..N {
        let floor = if j == N - 1 { z_max } else { 1e-3 };
        let d = 1e-6 * x[j].abs().max(floor);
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

/// A random state: springs stretched as in a run, both flanks in contact, sliding within a few
/// Stribeck speeds (where g(v) and the bristles matter), z within its presliding range.
fn random_state<const N: usize>(
    rng: &mut Rng,
    [ww, wg, em]: [usize; 3],
    rack: Option<usize>,
    lugre: &LuGre,
) -> [f64; N] {
    let c = WormContact::new(&Parameters::embedded().eps().worm_drive);
    let dofs = N / 2;
    let mut x = [0.0; N];
    for v in x.iter_mut().take(dofs) {
        *v = 0.3 * rng.next();
    }
    let target = c.preload_compression() * 0.8 * rng.next();
    x[wg] = (target - c.displacement(0.0, x[ww])) / c.displacement(1.0, 0.0);
    x[em] = x[wg] + 1e-3 * rng.next();
    if let Some(xr) = rack {
        x[xr] = 0.008 * x[ww] + 1e-5 * rng.next(); // C_f theta_ww plus a stretch
    }
    for v in x[dofs..2 * dofs].iter_mut() {
        *v = 2.0 * rng.next();
    }
    let w_wg = -c.sliding_velocity(0.0, x[ww + dofs]) / c.sliding_velocity(1.0, 0.0);
    x[wg + dofs] = w_wg + 3.0 * lugre.stribeck_speed * rng.next() / c.sliding_velocity(1.0, 0.0);
    x[N - 1] = lugre.static_friction / lugre.bristle_stiffness * rng.next();
    x
}

#[test]
fn analytic_jacobians_match_finite_differences() {
    let p = Parameters::embedded();
    let u = Inputs::motor(Signal::pulse(4.5, 0.125));
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    // The defaults, and a stiff set with a wide Stribeck curve and a heavy bristle damping.
    let stiff = LuGre {
        static_friction: 1.5,
        stribeck_speed: 0.03,
        bristle_stiffness: 1e6,
        bristle_damping: 30.0,
        viscous_friction: 0.01,
        ..LuGre::default()
    };
    for lugre in [LuGre::default(), stiff] {
        let (eps, hwa, rwa) = (
            Eps::with_friction(*p.eps(), LuGreFriction::new(&lugre)),
            Hwa::with_friction(*p.hwa(), LuGreFriction::new(&lugre)),
            Rwa::with_friction(*p.rwa(), LuGreFriction::new(&lugre)),
        );
        let z_max = lugre.static_friction / lugre.bristle_stiffness;
        for _ in 0..100 {
            let x: [f64; 11] = random_state(&mut rng, [1, 2, 3], Some(4), &lugre);
            check_jacobian(&eps, &u.value(0.05), &x, z_max, "eps");
            let x: [f64; 9] = random_state(&mut rng, [1, 2, 3], None, &lugre);
            check_jacobian(&hwa, &u.value(0.05), &x, z_max, "hwa");
            let x: [f64; 9] = random_state(&mut rng, [0, 1, 2], Some(3), &lugre);
            check_jacobian(&rwa, &u.value(0.05), &x, z_max, "rwa");
        }
    }
}

/// Energy in equals energy stored plus dissipated, for the LuGre EPS: the friction power
/// mu F_N v the contact takes is the `dissipated_power` term (the bristles' share of it comes
/// back in presliding), so the mechanical balance closes to RK4's error: 1e-7 of the work done,
/// as for the tanh models (physics.rs).
#[test]
fn the_lugre_eps_balances_its_energy() {
    let p = Parameters::embedded();
    let inputs = Inputs {
        motor_torque: Signal::pulse(4.5, 0.125),
        driver_torque: Signal::Sine {
            amplitude: 1.0,
            frequency: 3.0,
            start: 0.0,
        },
        rack_force: Signal::Zero,
    };
    let model = Eps::with_friction(*p.eps(), LuGreFriction::new(&LuGre::default()));
    let audited: Audited<'_, Eps<LuGreFriction>, Inputs, 11, 14> = Audited::new(&model, &inputs);
    let x = audited.run(Rk4::new(2e-6).unwrap(), 0.3);
    let mut state = [0.0; 11];
    state.copy_from_slice(&x[..11]);
    let (w_in, w_diss, w_coupling) = (x[11], x[12], x[13]);
    let residual = model.stored_energy(&state) - (w_in - w_diss + w_coupling);
    assert!(w_diss > 0.0);
    assert!(
        residual.abs() <= 1e-7 * w_in.abs(),
        "energy residual {residual} J of {w_in} J put in"
    );
}

/// The three LuGre models from rest under zero inputs stay exactly at rest (z included), with
/// every solver: the law is zero at v = 0, z = 0.
#[test]
fn zero_input_gives_rest_exactly() {
    let p = lugre_params(LuGre::default());
    let sampling = Sampling {
        t_end: 0.5,
        interval: 1e-2,
    };
    let zero = Inputs::default();
    for solver in [
        SolverConfig::from(Rk4::new(1e-4).unwrap()),
        SolverConfig::default(),
        SolverConfig::from(Rodas4::new(1e-6, 1e-8).unwrap()),
    ] {
        for kind in SystemKind::ALL {
            let t = simulate_kind(kind, &p, &zero, solver, sampling).unwrap();
            for k in 0..t.len() {
                assert!(t.row(k).iter().all(|&v| v == 0.0), "{kind} moved at sample {k}");
            }
        }
    }
}

/// Negated inputs give the negated trajectory bit for bit (0.0 == -0.0): the Stribeck curve is
/// even, |v| and the rest odd, and every solver is sign-symmetric.
#[test]
fn mirror_inputs_give_the_mirror_trajectory() {
    // The defaults (RK4 at 1e-6 s), and a set with a high static friction, a wide Stribeck
    // curve and a bristle relaxation sigma_0 |v| / mu_c up to ~3e6 1/s (RK4 at 2e-7 s; too
    // stiff for Dopri5's step budget, as the README says of such sets).
    let sticky = LuGre {
        static_friction: 1.0,
        stribeck_speed: 0.03,
        bristle_stiffness: 1e4,
        bristle_damping: 30.0,
        ..LuGre::default()
    };
    for (lugre, dt, explicit) in [(LuGre::default(), 1e-6, true), (sticky, 2e-7, false)] {
        let p = lugre_params(lugre);
        let inputs = |sign: f64| Inputs {
            motor_torque: Signal::pulse(sign * 2.0, 0.125),
            driver_torque: Signal::Sine {
                amplitude: sign * 0.5,
                frequency: 2.0,
                start: 0.02,
            },
            rack_force: Signal::Zero,
        };
        let sampling = Sampling {
            t_end: 0.3,
            interval: 1e-3,
        };
        let solvers = [
            SolverConfig::from(Rk4::new(dt).unwrap()),
            SolverConfig::from(Rodas4::new(1e-6, 1e-11).unwrap()),
            SolverConfig::default(),
        ];
        for solver in &solvers[..if explicit { 3 } else { 2 }] {
            let solver = *solver;
            for kind in [SystemKind::Eps, SystemKind::Hwa] {
                let a = simulate_kind(kind, &p, &inputs(1.0), solver, sampling).unwrap();
                let b = simulate_kind(kind, &p, &inputs(-1.0), solver, sampling).unwrap();
                assert!(a.column(0)[a.len() - 1].abs() > 1e-3, "{kind} moved");
                for k in 0..a.len() {
                    for (x, y) in a.row(k).iter().zip(b.row(k)) {
                        assert_eq!(*x, -*y, "{kind} {solver:?} sample {k}");
                    }
                }
            }
        }
    }
}

/// Dopri5 and Rodas4 at tight tolerances agree with RK4 at a small step on the LuGre EPS and
/// HWA under the paper's pulse: the steering wheel angle within 1e-6 rad (of about 0.1 rad),
/// far below the differences between the laws and far above the three methods' errors at these
/// settings (RK4 at 2e-6 s is stable for the bristle relaxation sigma_0 |v| / mu_c ~ 1e5 1/s).
#[test]
fn the_solvers_agree_on_the_lugre_models() {
    let p = lugre_params(LuGre::default());
    let inputs = Inputs::motor(Signal::pulse(4.5, 0.125));
    let sampling = Sampling {
        t_end: 0.4,
        interval: 1e-3,
    };
    for kind in [SystemKind::Eps, SystemKind::Hwa] {
        let reference = simulate_kind(kind, &p, &inputs, Rk4::new(2e-6).unwrap(), sampling).unwrap();
        for solver in [
            SolverConfig::from(Dopri5::new(1e-9, 1e-12).unwrap()),
            SolverConfig::from(Rodas4::new(1e-9, 1e-12).unwrap()),
        ] {
            let t = simulate_kind(kind, &p, &inputs, solver, sampling).unwrap();
            let (a, b) = (reference.column(0), t.column(0));
            assert!(a[a.len() - 1] > 0.05, "{kind} turned");
            for k in 0..a.len() {
                assert!(
                    (a[k] - b[k]).abs() <= 1e-6,
                    "{kind} {solver:?} sample {k}: {} vs {}",
                    a[k],
                    b[k]
                );
            }
        }
    }
}

/// `simulate_kind` and the experiment's two stages build the LuGre models where the law says
/// so: the bristle deflection `z` is the last column, the others are the tanh model's.
#[test]
fn the_dispatch_builds_the_lugre_models() {
    let p = lugre_params(LuGre::default());
    let sampling = Sampling {
        t_end: 0.2,
        interval: 1e-3,
    };
    // Rodas4: once the pulse ends the contact sticks, and the bristles' stiff mode takes Dopri5
    // to its step budget (the 5 us floor).
    let solver = SolverConfig::Rodas4(Rodas4::new(1e-6, 1e-8).unwrap());
    let inputs = Inputs::motor(Signal::pulse(1.0, 0.125));
    for kind in SystemKind::ALL {
        let t = simulate_kind(kind, &p, &inputs, solver, sampling).unwrap();
        assert_eq!(&t.names()[..t.width() - 1], kind.state_names(), "{kind}");
        assert_eq!(t.names()[t.width() - 1], "z");
        let tanh = simulate_kind(kind, &Parameters::embedded(), &inputs, solver, sampling).unwrap();
        assert_eq!(tanh.names(), kind.state_names());
    }
    let eps = reference_trajectory(&p, &solver, sampling).unwrap();
    assert_eq!(
        eps.names(),
        &Eps::with_friction(*p.eps(), LuGreFriction::new(&LuGre::default())).state_names()
    );
    let hwa = hwa_trajectory(&p, 1.0, &solver, sampling).unwrap();
    assert_eq!(
        hwa.names(),
        &Hwa::with_friction(*p.hwa(), LuGreFriction::new(&LuGre::default())).state_names()
    );
    // An hwa override picks the HWA's law alone.
    let mut mixed = p.clone();
    mixed.set_friction_law(SystemKind::Hwa, FrictionLaw::Tanh);
    assert_eq!(reference_trajectory(&mixed, &solver, sampling).unwrap().width(), 11);
    assert_eq!(hwa_trajectory(&mixed, 1.0, &solver, sampling).unwrap().width(), 8);
}

/// The front ends with the tanh models only refuse a LuGre set, naming the key.
#[test]
fn tanh_only_front_ends_refuse_lugre() {
    let p = lugre_params(LuGre::default());
    let e = match_eps(&p, &Signal::pulse(4.5, 0.125), &Strategy::ALL, &MatchConfig::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("eps.worm_drive.friction_law") && e.contains("\"lugre\"") && e.contains("tanh"),
        "{e}"
    );
    assert!(emulation_data(&p, 1000.0).is_err());
    let mut only_hwa = Parameters::embedded();
    only_hwa.set_friction_law(SystemKind::Hwa, FrictionLaw::LuGre);
    let e = only_hwa
        .require_tanh("the test", &SystemKind::ALL)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("hwa.worm_drive.friction_law") && e.contains("the test"),
        "{e}"
    );
    assert!(Parameters::embedded().require_tanh("x", &SystemKind::ALL).is_ok());
}

/// `text` with a line inserted after the line that starts with `after`.
fn insert_after(text: &str, after: &str, line: &str) -> String {
    let at = text.find(after).expect("anchor");
    let end = at + text[at..].find('\n').unwrap() + 1;
    format!("{}{line}\n{}", &text[..end], &text[end..])
}

const LUGRE_TABLE: &str = "[eps.lugre]\nstatic_friction = 0.5\ncoulomb_friction = 0.02\n\
                           stribeck_speed = 0.02\nbristle_stiffness = 1e5\nbristle_damping = 20.0\n\
                           viscous_friction = 0.001\n";

#[test]
fn friction_law_and_lugre_tables_read_inherit_and_round_trip() {
    // friction_law alone: LuGre with the table's defaults, inherited by hwa and rwa.
    let text = insert_after(EMBEDDED_TOML, "friction_sharpness ", "friction_law = \"lugre\"");
    let p = Parameters::from_toml_str(&text, "t").unwrap();
    for kind in SystemKind::ALL {
        assert_eq!(p.friction_law(kind), FrictionLaw::LuGre, "{kind}");
        assert_eq!(p.friction(kind).lugre, LuGre::default(), "{kind}");
    }
    // A table, an hwa law override and a partial rwa.lugre override.
    let text = format!(
        "{text}\n{LUGRE_TABLE}\n[hwa.worm_drive]\nfriction_law = \"tanh\"\n\n[rwa.lugre]\nstribeck_speed = 0.05\n"
    );
    let p = Parameters::from_toml_str(&text, "t").unwrap();
    assert_eq!(p.friction_law(SystemKind::Eps), FrictionLaw::LuGre);
    assert_eq!(p.friction_law(SystemKind::Hwa), FrictionLaw::Tanh);
    assert_eq!(p.friction_law(SystemKind::Rwa), FrictionLaw::LuGre);
    assert_eq!(p.get("eps.lugre.static_friction").unwrap(), 0.5);
    assert_eq!(p.get("hwa.lugre.static_friction").unwrap(), 0.5, "inherited");
    assert_eq!(p.get("rwa.lugre.stribeck_speed").unwrap(), 0.05);
    assert_eq!(p.get("rwa.lugre.bristle_damping").unwrap(), 20.0, "inherited");
    assert!(p.is_overridden("hwa.worm_drive.friction_law") && p.is_overridden("rwa.lugre.stribeck_speed"));
    let written = p.to_documented_toml();
    let back = Parameters::from_toml_str(&written, "written").unwrap();
    assert_eq!(back, p);
    assert_eq!(back.to_documented_toml(), written);
    // Paths: set moves the inheriting keys; the eps law moves the laws not overridden.
    let mut q = Parameters::embedded();
    q.set("eps.lugre.static_friction", 0.3).unwrap();
    assert_eq!(q.friction(SystemKind::Rwa).lugre.static_friction, 0.3);
    q.set_friction_law(SystemKind::Rwa, FrictionLaw::Tanh);
    q.set_friction_law(SystemKind::Eps, FrictionLaw::LuGre);
    assert_eq!(q.friction_law(SystemKind::Hwa), FrictionLaw::LuGre);
    assert_eq!(q.friction_law(SystemKind::Rwa), FrictionLaw::Tanh, "overridden");
    let back = Parameters::from_toml_str(&q.to_documented_toml(), "q").unwrap();
    assert_eq!(back, q);
    // The default set writes neither: params/paper.toml stays byte for byte.
    assert_eq!(Parameters::embedded().to_documented_toml(), EMBEDDED_TOML);
    assert!(Parameters::paths().contains(&"hwa.lugre.bristle_stiffness".to_string()));
}

#[test]
fn bad_friction_keys_give_the_usual_messages() {
    let with = |extra: &str| format!("{EMBEDDED_TOML}\n{extra}");
    let err = |text: String| Parameters::from_toml_str(&text, "f.toml").unwrap_err().to_string();
    // A missing key of a given [eps.lugre].
    let e = err(with(&LUGRE_TABLE.replace("bristle_damping = 20.0\n", "")));
    assert!(
        e.contains("f.toml") && e.contains("missing key `eps.lugre.bristle_damping`") && e.contains("sigma_1"),
        "{e}"
    );
    // An unknown key, with the nearest.
    let e = err(with(&LUGRE_TABLE.replace("static_friction", "static_frictio")));
    assert!(
        e.contains("unknown key `eps.lugre.static_frictio`") && e.contains("did you mean `static_friction`"),
        "{e}"
    );
    // Non-finite and out of range.
    let e = err(with(
        &LUGRE_TABLE.replace("bristle_stiffness = 1e5", "bristle_stiffness = nan"),
    ));
    assert!(e.contains("eps.lugre.bristle_stiffness") && e.contains("> 0"), "{e}");
    let e = err(with(
        &LUGRE_TABLE.replace("stribeck_speed = 0.02", "stribeck_speed = 0"),
    ));
    assert!(e.contains("eps.lugre.stribeck_speed") && e.contains("> 0 (m/s)"), "{e}");
    let e = err(with(
        &LUGRE_TABLE.replace("coulomb_friction = 0.02", "coulomb_friction = -0.1"),
    ));
    assert!(e.contains("eps.lugre.coulomb_friction") && e.contains(">= 0"), "{e}");
    let e = err(with("[hwa.lugre]\nviscous_friction = inf\n"));
    assert!(e.contains("hwa.lugre.viscous_friction"), "{e}");
    // An unknown law, and a law that is not a string.
    for bad in ["friction_law = \"coulomb\"", "friction_law = 1"] {
        let e = err(insert_after(EMBEDDED_TOML, "friction_sharpness ", bad));
        assert!(
            e.contains("eps.worm_drive.friction_law") && e.contains("\"tanh\"") && e.contains("\"lugre\""),
            "{e}"
        );
    }
    let e = err(with("[rwa.worm_drive]\nfriction_law = \"LuGre\"\n"));
    assert!(e.contains("rwa.worm_drive.friction_law"), "{e}");
    // A [lugre] table outside the systems is unknown.
    let e = err(with("[excitation.lugre]\nstatic_friction = 1.0\n"));
    assert!(e.contains("excitation"), "{e}");
}

/// The weave's plan on the embedded car, cut to `duration` [s] (the tests' runs).
fn weave_plan(p: &Parameters, duration: f64) -> (CarParams, ManoeuvrePlan) {
    let car = embedded_car_params();
    let mut plan = ManoeuvrePlan::new(Manoeuvre::Weave, p.eps(), &car).unwrap();
    plan.duration = duration;
    (car, plan)
}

/// Both cars of `feel` run the law the set picks: at rest without a target (every history
/// exactly 0: the LuGre bristles carry no load, so nothing moves), the mirror image of a
/// mirrored weave bit for bit (the Stribeck curve is even and the rest odd, as in the models'
/// own mirror test), and a history that differs from the tanh law's (the law is honoured, not
/// silently replaced).
#[test]
fn the_cars_run_the_lugre_law_at_rest_mirrored_and_honoured() {
    let lugre = lugre_params(LuGre::default());
    let tanh = Parameters::embedded();
    let (car, plan) = weave_plan(&lugre, 3.0);
    let options = SbwOptions {
        strategy: HwaStrategy::DEFAULT,
        solver: SolverConfig::DEFAULT,
    };
    let eps = |p: &Parameters, plan: &ManoeuvrePlan| run_eps_car(p, &car, plan, SolverConfig::DEFAULT).unwrap();
    let sbw = |p: &Parameters, plan: &ManoeuvrePlan| {
        let (h, outcome) = run_sbw_car(p, &car, plan, &options).unwrap();
        assert_eq!(outcome, LoopOutcome::Stable);
        h
    };
    for (name, run) in [
        ("EPS", &eps as &dyn Fn(&Parameters, &ManoeuvrePlan) -> CarHistory),
        ("SBW", &sbw),
    ] {
        let rest = run(&lugre, &plan.scaled(0.0));
        for (column, values) in rest.columns().into_iter().filter(|(c, _)| *c != "t") {
            assert!(values.iter().all(|&v| v == 0.0), "{name} car at rest: {column} moved");
        }
        let (a, b) = (run(&lugre, &plan), run(&lugre, &plan.scaled(-1.0)));
        for ((column, x), (_, y)) in a.columns().into_iter().zip(b.columns()) {
            if column == "t" {
                continue;
            }
            for (k, (u, v)) in x.iter().zip(y).enumerate() {
                assert_eq!(*u, -*v, "{name} car mirrored: {column} at sample {k}");
            }
        }
        // The motor torque answers the contact's friction (the assist's lag and the HWA
        // controller's feedback on the motor encoder): it differs by more than rounding.
        let with_tanh = run(&tanh, &plan);
        let peak = with_tanh.motor_torque.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let change = a
            .motor_torque
            .iter()
            .zip(&with_tanh.motor_torque)
            .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
        eprintln!(
            "{name} car: largest motor torque change {:.3e} of its peak",
            change / peak
        );
        assert!(
            change > 1e-3 * peak,
            "{name} car: the LuGre law changed the motor torque by only {change:e} N m"
        );
    }
    // The HWA alone and the RWA alone with LuGre (the laws of the two contacts are apart).
    for kind in [SystemKind::Hwa, SystemKind::Rwa] {
        let mut mixed = Parameters::embedded();
        mixed.set_friction_law(kind, FrictionLaw::LuGre);
        let (h, outcome) = run_sbw_car(&mixed, &car, &plan, &options).unwrap();
        assert_eq!(outcome, LoopOutcome::Stable, "LuGre at the {kind} only");
        assert!(h.steering_wheel_angle.iter().all(|v| v.is_finite()));
    }
}

/// `feel` on a LuGre set: the SBW car, whose HWA controller's models keep the tanh law (an ECU's
/// models; its emulated EPS is a model, not the plant), still feels like the LuGre EPS car. The
/// bound is the transparency target at zero latency (10 %); the weave's figures on the
/// default LuGre set differ by at most a few per cent (measured 2026-12-25; see the note).
#[test]
fn feel_compares_the_lugre_cars_within_the_transparency_bound() {
    let p = lugre_params(LuGre::default());
    let car = embedded_car_params();
    let report = run_feel(&p, &car, &FeelConfig::default()).unwrap();
    let value = serde_json::to_value(report.sbw.difference_pct.as_ref().expect("stable")).unwrap();
    let largest = value
        .as_object()
        .unwrap()
        .values()
        .filter_map(|v| v.as_f64())
        .map(f64::abs)
        .fold(0.0, f64::max);
    assert!(largest < 10.0, "largest weave difference {largest} % on the LuGre set");
}

/// The delay margin is computed on a LuGre plant too (the period map carries the bristle
/// deflections): the predictor keeps the loop stable over the grid, as on the tanh set.
#[test]
fn the_delay_margin_is_computed_on_a_lugre_plant() {
    let p = lugre_params(LuGre::default());
    let (car, plan) = weave_plan(&p, 20.0);
    let options = SbwOptions {
        strategy: HwaStrategy::DEFAULT,
        solver: SolverConfig::DEFAULT,
    };
    let m = delay_margin(&p, &car, &plan, &options, &[0.0, 0.02, 0.1]).unwrap();
    assert_eq!(m.margin, None, "{m:?}");
    assert!(
        m.spectral_radius.iter().all(|(_, r)| r.is_finite() && *r <= 1.0 + 1e-6),
        "{m:?}"
    );
}

/// The scaling study on a LuGre base set: each point's s* is searched on the LuGre models (the
/// default point's equals `paper`'s search on the same set), and no point carries the tanh
/// law's closed-form prediction.
#[test]
fn a_scaling_study_searches_the_lugre_models_without_the_tanh_prediction() {
    let p = lugre_params(LuGre::default());
    let ranges = [(Factor::ALL[0], Range::new(0.8, 1.25).unwrap())];
    let design = Design::sweep(&p, &ranges, 3).unwrap();
    let config = ScalingConfig::default();
    let results = run_design(&p, &design, &config, Shard::WHOLE, &NoProgress).unwrap();
    assert_eq!(results.len(), design.len());
    for r in &results {
        assert_eq!(r.predicted, None, "point {}", r.index);
    }
    let searched = scaling_coefficient(&p, &config).unwrap().scaling_coefficient;
    let at_base = design
        .points
        .iter()
        .position(|pt| pt.values.iter().all(|&v| v == 1.0))
        .unwrap();
    assert_eq!(results[at_base].outcome.scaling_coefficient(), Some(searched));
}
