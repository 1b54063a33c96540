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
