//! Tests of the road load: the single-track model against its closed forms and its stability,
//! the Dahl contact patch's bound, loop and elastic range, the end stops, mirror symmetry.

use std::format;

use super::*;
use crate::math;

/// One classical RK4 step of `dx/dt = f(t, x)` from `t` over `h`.
fn rk4<const N: usize>(x: &mut [f64; N], t: f64, h: f64, f: impl Fn(f64, &[f64; N], &mut [f64; N])) {
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    let stage = |k: &[f64; N], c: f64| core::array::from_fn(|i| x[i] + c * h * k[i]);
    f(t, x, &mut k1);
    f(t + 0.5 * h, &stage(&k1, 0.5), &mut k2);
    f(t + 0.5 * h, &stage(&k2, 0.5), &mut k3);
    f(t + h, &stage(&k3, 1.0), &mut k4);
    for i in 0..N {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

fn rel(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// The single-track model from rest under a held road wheel angle, for `t_end` seconds.
fn settle(car: &SingleTrack, delta: f64, t_end: f64) -> [f64; 2] {
    let (h, mut x) = (1e-3, [0.0; 2]);
    for k in 0..(t_end / h) as usize {
        rk4(&mut x, k as f64 * h, h, |_, x, dx| {
            car.rates(x, delta, dx);
        });
    }
    x
}

/// The trace and determinant of the single-track state matrix, read column by column from
/// `rates` at unit states (the model is linear): both eigenvalues have negative real parts
/// exactly when trace < 0 and det > 0.
fn trace_det(car: &SingleTrack) -> (f64, f64) {
    let (mut c0, mut c1) = ([0.0; 2], [0.0; 2]);
    car.rates(&[1.0, 0.0], 0.0, &mut c0);
    car.rates(&[0.0, 1.0], 0.0, &mut c1);
    (c0[0] + c1[1], c0[0] * c1[1] - c1[0] * c0[1])
}

/// The steady state under a held delta equals the closed forms (understeer gradient). The
/// equilibrium is a fixed point of RK4 too and the slowest mode decays at >= 3.9 /s, so after
/// 10 s only round-off is left: 1e-9 relative.
#[test]
fn steady_state_matches_the_closed_form_gains() {
    let v = Vehicle::default();
    for speed in [10.0, 100.0 / 3.6, 40.0] {
        let car = SingleTrack::new(&v, speed).unwrap();
        let delta = 0.01;
        let x = settle(&car, delta, 10.0);
        let mut dx = [0.0; 2];
        let out = car.rates(&x, delta, &mut dx);
        assert!(rel(x[1], car.yaw_rate_gain() * delta) < 1e-9, "{speed}: r = {}", x[1]);
        assert!(rel(out.yaw_rate, x[1]) == 0.0);
        let a_y = car.lateral_acceleration_gain() * delta;
        assert!(
            rel(out.lateral_acceleration, a_y) < 1e-9,
            "{speed}: a_y = {}",
            out.lateral_acceleration
        );
        // Steady state: the front axle carries its static share b / L of m a_y; a left turn's
        // rack force resists (positive).
        let f_yf = v.mass * a_y * v.rear_axle_distance / car.wheelbase();
        let f_r = f_yf * (v.pneumatic_trail + v.mechanical_trail) / v.steering_arm;
        assert!(
            out.rack_force > 0.0 && rel(out.rack_force, f_r) < 1e-9,
            "{speed}: {}",
            out.rack_force
        );
        assert!(out.front_slip_angle < 0.0 && out.road_wheel_angle == delta);
    }
    // The default set understeers: K_us = (1500 / 2.7)(1.5 / 1e5 - 1.2 / 1.2e5) = 1/360 rad/(m/s^2).
    let car = SingleTrack::new(&v, 20.0).unwrap();
    assert!(rel(car.understeer_gradient(), 1.0 / 360.0) < 1e-12);
    assert_eq!(car.critical_speed(), None);
}

/// The default (understeering) set is stable at every speed; an oversteering set is stable below
/// its critical speed sqrt(-L / K_us), the determinant changes sign there, and above it a yaw
/// disturbance grows as e^(lambda t).
#[test]
fn understeer_is_stable_and_oversteer_diverges_above_its_critical_speed() {
    for speed in [1.0, 10.0, 30.0, 60.0, 120.0] {
        let (trace, det) = trace_det(&SingleTrack::new(&Vehicle::default(), speed).unwrap());
        assert!(trace < 0.0 && det > 0.0, "{speed} m/s: trace {trace}, det {det}");
    }
    let over = Vehicle {
        rear_cornering_stiffness: 0.7e5,
        ..Vehicle::default()
    };
    let critical = SingleTrack::new(&over, 10.0).unwrap().critical_speed().unwrap();
    assert!((40.0..60.0).contains(&critical), "{critical}");
    let det_at = |f: f64| trace_det(&SingleTrack::new(&over, f * critical).unwrap()).1;
    assert!(det_at(1.0 - 1e-6) > 0.0 && det_at(1.0 + 1e-6) < 0.0);

    let below = SingleTrack::new(&over, 0.9 * critical).unwrap();
    let (trace, det) = trace_det(&below);
    assert!(trace < 0.0 && det > 0.0);

    let above = SingleTrack::new(&over, 1.1 * critical).unwrap();
    let (trace, det) = trace_det(&above);
    let lambda = 0.5 * (trace + math::sqrt(trace * trace - 4.0 * det));
    assert!(lambda > 0.0, "{lambda}");
    // For 10 / lambda seconds: the unstable mode grows by e^10 = 22026; the stable one decays.
    let (h, mut x) = (1e-3, [0.0, 0.01]);
    for k in 0..(10.0 / lambda / h) as usize {
        rk4(&mut x, k as f64 * h, h, |_, x, dx| {
            above.rates(x, 0.0, dx);
        });
    }
    assert!(x[1].abs() > 0.01 * 1e3, "yaw rate {} after {} s", x[1], 10.0 / lambda);
}

fn road(speed: f64) -> Road {
    Road::new(&RoadParams::default(), speed).unwrap()
}

fn negated(o: &RoadOutputs) -> RoadOutputs {
    RoadOutputs {
        rack_force: -o.rack_force,
        end_stop_force: -o.end_stop_force,
        kingpin_torque: -o.kingpin_torque,
        lateral_acceleration: -o.lateral_acceleration,
        yaw_rate: -o.yaw_rate,
        front_slip_angle: -o.front_slip_angle,
        road_wheel_angle: -o.road_wheel_angle,
    }
}

/// Steering right is steering left in a mirror: negated state and rack give exactly (bit for
/// bit, up to the sign of zero) negated rates and outputs, in both modes and in the end stop.
#[test]
fn mirror_symmetry_is_exact() {
    let cases: [([f64; 3], f64, f64); 5] = [
        ([0.3, 0.05, 0.0], 0.01, 0.2),
        ([-0.1, 0.2, 0.07], -0.03, 0.5),
        ([0.0, 0.0, 0.1], 0.076, 0.3),
        ([1.0, -0.4, -0.11], 0.08, -0.4),
        ([0.2, 0.1, 0.02], -0.0751, 1.5),
    ];
    for road in [road(100.0 / 3.6), road(0.0)] {
        for (x, pos, vel) in cases {
            let (mut d, mut d_mirror) = ([0.0; 3], [0.0; 3]);
            let out = road.rates(&x, pos, vel, &mut d);
            let mirror = road.rates(&x.map(|v| -v), -pos, -vel, &mut d_mirror);
            assert_eq!(mirror, negated(&out), "{x:?} {pos} {vel}");
            assert_eq!(d_mirror, d.map(|v| -v));
        }
    }
}

/// Straight ahead at rest stays at rest with no force, in both modes.
#[test]
fn zero_input_gives_zero_motion() {
    for road in [road(30.0), road(0.0)] {
        let mut x = [0.0; 3];
        for k in 0..1000 {
            rk4(&mut x, k as f64 * 1e-3, 1e-3, |_, x, dx| {
                road.rates(x, 0.0, 0.0, dx);
            });
        }
        let mut d = [1.0; 3];
        assert_eq!(road.rates(&x, 0.0, 0.0, &mut d), RoadOutputs::default());
        assert_eq!((x, d), ([0.0; 3], [0.0; 3]));
    }
}

/// Drives the standstill road with the road wheel angle `delta(t)` and its rate from t = 0 to
/// `t_end` in steps `h`, calling `seen(t, delta, outputs)` after every step. Over each step the
/// angle moves at its rate at mid-step: exact for the triangles below, whose kinks are on step
/// ends (a stage at a kink could otherwise see the next ramp's rate by round-off in t).
fn drive_standstill(
    road: &Road,
    delta: impl Fn(f64) -> (f64, f64),
    t_end: f64,
    h: f64,
    mut seen: impl FnMut(f64, f64, &RoadOutputs),
) {
    let arm = RoadParams::default().vehicle.steering_arm;
    let mut x = [0.0; 3];
    for k in 0..(t_end / h).round() as usize {
        let (start, (_, rate)) = (delta(k as f64 * h).0, delta((k as f64 + 0.5) * h));
        rk4(&mut x, 0.0, h, |s, x, dx| {
            road.rates(x, arm * (start + rate * s), arm * rate, dx);
        });
        let t = (k + 1) as f64 * h;
        let (d, rate) = delta(t);
        let mut dx = [0.0; 3];
        seen(t, d, &road.rates(&x, arm * d, arm * rate, &mut dx));
    }
}

/// |T| = k_t |z| never exceeds T_s, however the wheels are swept (a large slow sweep with a
/// fast ripple on it, within the end stops): |z| <= z_s is invariant under Dahl friction, and
/// RK4 keeps it (its factor on z_s - z, the degree-4 Taylor polynomial of e^-x, is positive).
#[test]
fn scrub_torque_bounds_the_parking_torque() {
    let t_s = Standstill::default().scrub_torque;
    let road = road(0.0);
    let tau = 2.0 * core::f64::consts::PI;
    let delta = |t: f64| {
        let d = 0.55 * math::sin(0.5 * tau * t) + 0.05 * math::sin(7.0 * tau * t);
        let rate = 0.55 * 0.5 * tau * math::cos(0.5 * tau * t) + 0.05 * 7.0 * tau * math::cos(7.0 * tau * t);
        (d, rate)
    };
    let mut largest: f64 = 0.0;
    drive_standstill(&road, delta, 6.0, 1e-3, |_, _, out| {
        assert_eq!(out.end_stop_force, 0.0);
        largest = largest.max(out.kingpin_torque.abs());
    });
    assert!(largest <= t_s && largest > 0.95 * t_s, "{largest}");
}

/// A triangle of the road wheel angle between -A and A at a constant rate.
fn triangle(amplitude: f64, rate: f64) -> impl Fn(f64) -> (f64, f64) {
    move |t: f64| {
        let quarter = amplitude / rate;
        let phase = (t / quarter) % 4.0; // 0..4 quarters, starting at 0 going up
        match phase {
            p if p < 1.0 => (rate * quarter * p, rate),
            p if p < 3.0 => (rate * quarter * (2.0 - p), -rate),
            p => (rate * quarter * (p - 4.0), rate),
        }
    }
}

/// Cycles of the road wheel angle from 0 up to A, down to -A, back: the periodic Dahl loop has,
/// with x = A / z_s, peak torques +-T_s tanh(x) and a height at centre (the torque between the
/// two branches at delta = 0) of 2 T_s (1 - sech(x)). At A = 0.6 rad and z_s = 0.1125 rad that
/// is 2 T_s within 1 % (sech 5.33 = 0.0097): the patches have slid, their torque saturated.
/// RK4 (h k_t |ddelta/dt| / T_s = 4.4e-3) with the turning points on step ends is accurate to
/// ~1e-13 here, and the start's transient has decayed by e^-64 after three cycles: 1e-9 relative
/// on the closed forms.
#[test]
fn a_full_slow_cycle_gives_a_loop_of_height_twice_the_scrub_torque() {
    let t_s = Standstill::default().scrub_torque;
    let road = road(0.0);
    let RoadMode::Standstill(contact) = road.mode() else {
        panic!("standstill")
    };
    let amplitude = 0.6;
    let x = amplitude / contact.twist_limit();
    let (tanh, sech) = (math::tanh(x), 2.0 / (math::exp(x) + math::exp(-x)));
    let (rate, h) = (0.5, 1e-3); // 4.8 s a cycle, 1200 steps a quarter
    let period = 4.0 * amplitude / rate;
    let (mut peak, mut trough, mut rising, mut falling) = (f64::MIN, f64::MAX, 0.0, 0.0);
    drive_standstill(&road, triangle(amplitude, rate), 4.0 * period, h, |t, _, out| {
        if t > 3.0 * period - 1e-9 {
            peak = peak.max(out.kingpin_torque);
            trough = trough.min(out.kingpin_torque);
            let quarters = ((t - 3.0 * period) / (0.25 * period)).round();
            if (t - 3.0 * period - quarters * 0.25 * period).abs() < 0.5 * h {
                match quarters as i32 {
                    2 => falling = out.kingpin_torque,
                    4 => rising = out.kingpin_torque,
                    _ => {}
                }
            }
        }
    });
    assert!(
        rel(peak, t_s * tanh) < 1e-9 && rel(trough, -t_s * tanh) < 1e-9,
        "{peak} {trough}"
    );
    let height = rising - falling;
    assert!(rel(height, 2.0 * t_s * (1.0 - sech)) < 1e-9, "{rising} {falling}");
    assert!(rel(height, 2.0 * t_s) < 0.01, "{height}");
}

/// Small motions are elastic: from rest, T = T_s (1 - e^(-delta / z_s)) = k_t delta within
/// delta / (2 z_s) relative (4.4e-4 at delta = 1e-4 rad), and the first small cycle's centre
/// height, about T_s (delta / z_s)^2, is under delta / z_s of twice its peak torque (7.1e-4 N m
/// against 1.4e-3 N m): the loop nearly closes, it is no line.
#[test]
fn small_motions_stay_elastic() {
    let k_t = Standstill::default().torsional_stiffness;
    let road = road(0.0);
    let RoadMode::Standstill(contact) = road.mode() else {
        panic!("standstill")
    };
    let (amplitude, rate, h) = (1e-4, 1e-3, 1e-3);
    let bound = amplitude / contact.twist_limit();
    let (mut peak, mut at_centre) = (0.0, [0.0; 2]);
    drive_standstill(&road, triangle(amplitude, rate), 0.4, h, |t, delta, out| {
        if t <= 0.1 + 1e-9 {
            let want = k_t * contact.twist_limit() * (1.0 - math::exp(-delta / contact.twist_limit()));
            assert!(rel(out.kingpin_torque, want) < 1e-9, "{t}");
            assert!(
                rel(out.kingpin_torque, k_t * delta) <= 0.5 * delta / contact.twist_limit(),
                "{t}"
            );
        }
        let quarter = (t / 0.1).round();
        if (t - quarter * 0.1).abs() < 0.5 * h && (quarter == 2.0 || quarter == 4.0) {
            at_centre[quarter as usize / 2 - 1] = out.kingpin_torque;
        }
        peak = f64::max(peak, out.kingpin_torque);
    });
    assert!(rel(peak, k_t * amplitude) < 1e-3, "{peak}");
    assert!(
        (at_centre[1] - at_centre[0]).abs() < bound * 2.0 * peak,
        "{at_centre:?}"
    );
    assert!(at_centre[1] - at_centre[0] > 0.0, "a loop, not a line: {at_centre:?}");
}

/// A scrub torque of 0 is no parking load (no division by zero).
#[test]
fn zero_scrub_torque_is_no_load() {
    let mut p = RoadParams::default();
    p.standstill.scrub_torque = 0.0;
    let road = Road::new(&p, 0.0).unwrap();
    let mut d = [1.0; 3];
    let out = road.rates(&[0.0, 0.0, 0.0], 0.05, 0.3, &mut d);
    assert_eq!(
        (out, d),
        (
            RoadOutputs {
                road_wheel_angle: 0.05 / 0.12,
                ..RoadOutputs::default()
            },
            [0.0; 3]
        )
    );
}

/// Zero inside the travel and at x_max whatever the speed; beyond it the spring grows from 0
/// (continuous at rest); the force never pulls the rack towards the stop, however fast it
/// leaves; a rack pushed by F comes to rest at x_max + F / k_es.
#[test]
fn end_stop_pushes_only_beyond_the_travel() {
    let p = EndStop::default();
    let stop = RackEndStop::new(&p);
    for v in [-2.0, -0.1, 0.0, 0.1, 2.0] {
        for x in [0.0, 0.03, 0.0749, p.travel] {
            assert_eq!((stop.force(x, v), stop.force(-x, v)), (0.0, 0.0), "{x} {v}");
        }
    }
    for eps in [1e-3, 1e-6, 1e-9] {
        assert!(rel(stop.force(p.travel + eps, 0.0), p.stiffness * eps) < 1e-6, "{eps}");
    }
    for i in -20..=20 {
        for j in -20..=20 {
            let (x, v) = (0.0775 * i as f64 / 20.0, 0.5 * j as f64 / 5.0);
            assert!(stop.force(x, v) * x >= 0.0, "pulls at {x} m, {v} m/s");
        }
    }
    // Leaving the stop at speed: the clamp gives 0, not a pull.
    assert_eq!(stop.force(p.travel + 1e-4, -1.0), 0.0);
    assert_eq!(stop.force(-p.travel - 1e-4, 1.0), 0.0);

    // A 200 kg rack with its own damping (1385 N s/m) pushed by 5 kN from 5 mm inside the travel
    // hits the stop, bounces and settles: its penetration never exceeds the undamped bound
    // (F + sqrt(F^2 + k m v0^2)) / k, with v0^2 = 2 F d / m the impact speed without damping,
    // and after 1 s (in contact the transient decays at 1 / 19 ms) it rests at x_max + F / k_es
    // within 1e-9 m.
    let (mass, damping, push, start) = (200.0, 1385.0, 5000.0, 0.070);
    let mut x = [start, 0.0];
    let mut deepest = f64::MIN;
    let h = 1e-5;
    for k in 0..100_000 {
        rk4(&mut x, k as f64 * h, h, |_, x, dx| {
            *dx = [x[1], (push - damping * x[1] - stop.force(x[0], x[1])) / mass];
        });
        deepest = deepest.max(x[0] - p.travel);
    }
    let v0_squared = 2.0 * push * (p.travel - start) / mass;
    let bound = (push + math::sqrt(push * push + p.stiffness * mass * v0_squared)) / p.stiffness;
    assert!(deepest > push / p.stiffness && deepest < bound, "{deepest} vs {bound}");
    assert!(
        (x[0] - (p.travel + push / p.stiffness)).abs() < 1e-9 && x[1].abs() < 1e-6,
        "{x:?}"
    );
}

/// The road's rack force is the tyres' plus the end stop's, reported separately.
#[test]
fn rack_force_includes_the_end_stop() {
    let road = road(20.0);
    let mut d = [0.0; 3];
    let out = road.rates(&[0.0; 3], 0.08, 0.0, &mut d);
    let stop = RackEndStop::new(&EndStop::default()).force(0.08, 0.0);
    assert!(stop > 0.0 && out.end_stop_force == stop);
    assert_eq!(out.rack_force, out.kingpin_torque / 0.12 + stop);
}

/// A negative or non-finite speed is refused with its value; the single-track model also
/// refuses 0 (the road takes 0 as standstill).
#[test]
fn bad_speeds_are_refused() {
    for speed in [-1.0, f64::NAN, f64::INFINITY] {
        let err = Road::new(&RoadParams::default(), speed).unwrap_err();
        assert!(matches!(err, CoreError::InvalidSetting { name: "speed", .. }), "{err}");
        assert!(format!("{err}").contains(&format!("{}", crate::Num(speed))), "{err}");
    }
    let err = SingleTrack::new(&Vehicle::default(), 0.0).unwrap_err();
    assert_eq!(
        format!("{err}"),
        "invalid setting `speed` = 0: expected a finite forward speed > 0 m/s for the single-track model"
    );
    assert!(matches!(road(0.0).mode(), RoadMode::Standstill(_)));
    assert!(matches!(road(0.1).mode(), RoadMode::Driving(c) if c.speed() == 0.1));
}
