//! One EPS wherever it runs: the ECU form's right-hand side (`Emulation::rates`, the shared rows
//! of `steerfeel_core`'s `model::rows` and `WormContact` in the ECU's relative coordinates) in
//! `f64`, `f32` and the operation-counting type, each against the host model (`Eps::rhs`, the
//! same rows placed by its parts on absolute coordinates, in `f64`) at the same states.

use steerfeel::ecu::{Emulation, EmulationData};
use steerfeel::matching::cost::Counted;
use steerfeel::{Eps, EpsPorts, Parameters, Real, System, WormContact};

/// States over the range a run visits: the steering wheel up to +-20 rad (the free EPS under
/// the paper's pulse), the worm's flank displacement from both flanks loaded to one flank lifted
/// (|dh| up to 3 h0), the shaft twisted and the rack stretched both ways, rates of both signs
/// (sliding velocities across the tanh law's knee and its saturation). In ECU coordinates:
/// `[theta_sw, theta_ww, q, e, s, omega_sw, omega_ww, q', e', s']` (see `steerfeel::ecu`).
fn states(contact: &WormContact) -> Vec<[f64; 10]> {
    let lever = contact.worm_radius() * contact.sin_gamma();
    let h0 = contact.preload_compression();
    let mut out = Vec::new();
    // A small deterministic design: each coordinate from its own grid, mixed by index.
    let grid = |i: usize, n: usize| -1.0 + 2.0 * ((i * 7919) % n) as f64 / (n - 1) as f64;
    for i in 0..200 {
        let theta_sw = 20.0 * grid(i, 13);
        let theta_ww = theta_sw - 0.05 * grid(i + 3, 11);
        let q = 3.0 * h0 / lever * grid(i + 5, 17);
        let e = 2e-3 * grid(i + 7, 7);
        let s = 1e-4 * grid(i + 11, 9);
        let rates = [
            40.0 * grid(i + 13, 19),
            40.0 * grid(i + 17, 23),
            0.5 * grid(i + 19, 5),
            2.0 * grid(i + 23, 29),
            0.02 * grid(i + 29, 31),
        ];
        out.push([
            theta_sw, theta_ww, q, e, s, rates[0], rates[1], rates[2], rates[3], rates[4],
        ]);
    }
    out
}

/// The host's absolute state of an ECU state, and the host's derivative in ECU coordinates.
fn host_rates(eps: &Eps, data: &EmulationData, x: &[f64; 10], t_em: f64) -> [f64; 10] {
    let (ratio, c_f) = (data.eps.ratio, data.eps.c_f);
    let [th_sw, th_ww, q, e, s, w_sw, w_ww, dq, de, ds] = *x;
    let (th_wg, w_wg) = (q + ratio * th_ww, dq + ratio * w_ww);
    let absolute = [
        th_sw,
        th_ww,
        th_wg,
        e + th_wg,
        c_f * th_ww - s,
        w_sw,
        w_ww,
        w_wg,
        de + w_wg,
        c_f * w_ww - ds,
    ];
    let mut d = [0.0; 10];
    let ports = EpsPorts {
        motor_torque: t_em,
        driver_torque: 0.0,
        rack_force: 0.0,
    };
    eps.rhs(0.0, &absolute, &ports, &mut d);
    data.ecu_coordinates(&d)
}

fn ecu_rates<R: Real>(data: &EmulationData, x: &[f64; 10], t_em: f64) -> [f64; 10] {
    let ecu = Emulation::<R>::new(data);
    ecu.rates(&x.map(R::from_f64), R::from_f64(t_em)).map(R::to_f64)
}

#[test]
fn the_eps_rows_agree_in_f64_f32_and_the_counting_type_with_the_host_model() {
    let p = Parameters::embedded();
    let eps = Eps::new(*p.eps());
    let data = EmulationData::new(p.eps(), p.hwa(), 1000.0).unwrap();
    let states = states(eps.contact());
    let t_em = [0.0, 4.5, -2.0];
    let mut want = Vec::new();
    for x in &states {
        for &u in &t_em {
            want.push((x, u, host_rates(&eps, &data, x, u)));
        }
    }
    // Each row's scale: its largest magnitude over the design.
    let mut scale = [0.0f64; 10];
    for (_, _, w) in &want {
        for i in 0..10 {
            scale[i] = scale[i].max(w[i].abs());
        }
    }
    let worst = |f: &dyn Fn(&[f64; 10], f64) -> [f64; 10]| {
        let mut worst = 0.0f64;
        for (x, u, w) in &want {
            let got = f(x, *u);
            for i in 0..10 {
                worst = worst.max((got[i] - w[i]).abs() / scale[i]);
            }
        }
        worst
    };
    // f64: the same rows at the same deflections, formed in relative coordinates by the ECU and
    // from absolute angles (the worm at N theta_ww ~ 20 rad) by the host: they differ by the
    // cancellation in the host's flank displacement, ~1e-16 of 20 rad against h0 (~1e-10 of a
    // contact force) and in the relative rates built from the absolute ones. Bound 1e-9 of
    // each row's scale (measured 2.0e-11).
    let f64_error = worst(&|x, u| ecu_rates::<f64>(&data, x, u));
    assert!(
        f64_error <= 1e-9,
        "f64 rows off the host by {f64_error:e} of the row's scale"
    );
    // The counting type is f64 operation for operation: bit for bit the f64 rows.
    for (x, u, _) in &want {
        let a = ecu_rates::<f64>(&data, x, *u);
        let b = ecu_rates::<Counted>(&data, x, *u);
        assert_eq!(
            a.map(f64::to_bits),
            b.map(f64::to_bits),
            "Counted differs from f64 at {x:?}"
        );
    }
    // f32: every constant and state rounded to 24 bits (6e-8 relative); the contact's flank
    // forces (k_c h0 ~ 1e3 N on a 1e-6 m compression) and the shaft's stiff torque carry the
    // rounding of their deflection into accelerations that cancel to a small net torque: about
    // 1e-5 of a row's scale. Bound 1e-4 (measured 2.4e-5).
    let f32_error = worst(&|x, u| ecu_rates::<f32>(&data, x, u));
    assert!(
        f32_error <= 1e-4,
        "f32 rows off the host by {f32_error:e} of the row's scale"
    );
}
