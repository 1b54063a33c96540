//! The rigid-body limit of the EPS and the HWA under a motor torque pulse, in closed form: the
//! column, the steering wheel (and the rack) on one side of the worm mesh, the worm and the motor
//! on the other, each side rigid, the mesh rigid (`theta_wg = N theta_ww`), and the flank friction
//! of Eq. 3.26 saturated (Coulomb, `mu = mu_kmax sgn v`). The motion is then piecewise first
//! order, `J_r omega' = F_r - c_r omega`, with three regimes of the mesh (which flanks carry the
//! load; Eqs. R1 to R3 of [`super::predict_scaling`]). Every piece is an exponential, so the angle is a sum of
//! closed-form segments.

use crate::math;
use crate::model::worm::WormContact;
use crate::params::{Column, Motor, Rack, SteeringWheel, Worm, WormDrive};

/// Which flanks of the worm mesh carry the load (Eqs. 3.18, 3.19), or no motion at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Regime {
    /// The motor drives the wheel side through one flank (F_C >= F_N0, the other flank lifted):
    /// friction `mu |F_C|`, the forward efficiency eta_f.
    Forward,
    /// Both flanks in contact (|F_C| < F_N0): friction `mu F_N0` of the preload, a Coulomb torque.
    Preload,
    /// The wheel side drives the motor (F_C <= -F_N0): the backward efficiency eta_b.
    Backward,
    /// At rest, held by static friction.
    Stuck,
}

/// `J omega' = f - c omega` of one regime at one motor torque, in wheel coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    /// Inertia J_r [kg m^2].
    j: f64,
    /// Damping c_r [N m s/rad].
    c: f64,
    /// Forcing F_r [N m].
    f: f64,
}

/// A steering system reduced to two rigid bodies joined by the worm mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RigidDrive {
    /// The worm ratio N = r_ww / (r_wg tan gamma) [-].
    pub n: f64,
    /// Wheel-side inertia J_sw + J_ww (+ r_p C_f m_r with a rack) [kg m^2].
    pub j_wheel: f64,
    /// Wheel-side damping c_sw + c_ww (+ r_p C_f c_r with a rack) [N m s/rad].
    pub c_wheel: f64,
    /// Motor-side inertia J_em + J_wg, at the worm [kg m^2].
    pub j_motor: f64,
    /// Motor-side damping c_em, at the worm [N m s/rad].
    pub c_motor: f64,
    /// Forward efficiency eta_f [-].
    pub eta_f: f64,
    /// Backward efficiency eta_b [-].
    pub eta_b: f64,
    /// Coulomb torque of the preload at the wheel, `mu_kmax F_N0 r_ww / sin gamma` [N m].
    pub coulomb: f64,
    /// Wheel-side load at which the second flank lifts (forward), `r_ww F_N0 (cos g cos b - mu sin g)` [N m].
    load_forward: f64,
    /// The same backward, `r_ww F_N0 (cos g cos b + mu sin g)` [N m].
    load_backward: f64,
}

impl RigidDrive {
    /// The two bodies of a system: its steering wheel, column, worm, motor and worm drive, and
    /// the rack when it has one (reflected to the column as `r_p C_f m_r`, `r_p C_f c_r`).
    pub fn new(
        wheel: &SteeringWheel,
        column: &Column,
        worm: &Worm,
        motor: &Motor,
        drive: &WormDrive,
        rack: Option<&Rack>,
    ) -> Self {
        let contact = WormContact::new(drive);
        let (sg, cg, cb) = (contact.sin_gamma(), contact.cos_gamma(), contact.cos_beta());
        let mu = contact.friction_max();
        let f_n0 = contact.preload_normal_force();
        let r_ww = contact.wheel_radius();
        let (tg, cot) = (sg / cg, cg / sg);
        // Reflected rack: x_r = C_f theta_ww, its force k_r (C_f theta_ww - x_r) = m_r a_r + c_r v_r,
        // the torque r_p k_r (C_f theta_ww - x_r) on the column (Eqs. 3.2, 3.5).
        let (j_rack, c_rack) = rack.map_or((0.0, 0.0), |r| {
            let lever = r.pinion_radius * r.c_factor;
            (lever * r.mass, lever * r.damping)
        });
        Self {
            n: contact.ratio(),
            j_wheel: wheel.inertia + column.inertia + j_rack,
            c_wheel: wheel.damping + column.damping + c_rack,
            j_motor: motor.inertia + worm.inertia,
            c_motor: motor.damping,
            eta_f: (cb - mu * tg) / (cb + mu * cot),
            eta_b: (cb - mu * cot) / (cb + mu * tg),
            coulomb: mu * f_n0 * r_ww / sg,
            load_forward: r_ww * f_n0 * (cg * cb - mu * sg),
            load_backward: r_ww * f_n0 * (cg * cb + mu * sg),
        }
    }

    /// Total inertia at the steering wheel with both flanks in contact, `J_w + N^2 J_m` [kg m^2].
    pub fn inertia(&self) -> f64 {
        self.j_wheel + self.n * self.n * self.j_motor
    }

    /// The motor torque at which the preload's Coulomb friction lets go, `coulomb / N` [N m].
    pub fn breakaway(&self) -> f64 {
        self.coulomb / self.n
    }

    /// Total viscous damping at the steering wheel, `c_w + N^2 c_m` [N m s/rad].
    pub fn damping(&self) -> f64 {
        self.c_wheel + self.n * self.n * self.c_motor
    }

    /// `J omega' = f - c omega` in `regime` under the motor torque `torque` (ω > 0).
    fn coefficients(&self, regime: Regime, torque: f64) -> Coefficients {
        let n2 = self.n * self.n;
        match regime {
            Regime::Forward => Coefficients {
                j: self.j_wheel + self.eta_f * n2 * self.j_motor,
                c: self.c_wheel + self.eta_f * n2 * self.c_motor,
                f: self.eta_f * self.n * torque,
            },
            Regime::Preload => Coefficients {
                j: self.inertia(),
                c: self.damping(),
                f: self.n * torque - self.coulomb,
            },
            Regime::Backward => Coefficients {
                j: self.eta_b * self.j_wheel + n2 * self.j_motor,
                c: self.eta_b * self.c_wheel + n2 * self.c_motor,
                f: self.n * torque,
            },
            Regime::Stuck => Coefficients { j: 1.0, c: 0.0, f: 0.0 },
        }
    }

    /// The load the mesh delivers to the wheel side, `L = J_w omega' + c_w omega`, as
    /// `(L at omega = 0, dL/d omega)` in a regime (affine in omega: omega' is).
    fn load(&self, k: &Coefficients) -> (f64, f64) {
        (self.j_wheel * k.f / k.j, self.c_wheel - self.j_wheel * k.c / k.j)
    }

    /// The regime at rate `w >= 0` under `torque >= 0`: the load of the both-flanks regime
    /// against the lift-off thresholds (the regimes agree on the load at their boundaries).
    fn classify(&self, w: f64, torque: f64) -> Regime {
        if w <= 0.0 && self.n * torque <= self.coulomb {
            return Regime::Stuck;
        }
        let (l0, l1) = self.load(&self.coefficients(Regime::Preload, torque));
        let load = l0 + l1 * w;
        if load >= self.load_forward {
            Regime::Forward
        } else if load <= -self.load_backward {
            Regime::Backward
        } else {
            Regime::Preload
        }
    }

    /// The thresholds of the load that end `regime`, with the regime entered there.
    fn exits(&self, regime: Regime) -> [Option<(f64, Regime)>; 2] {
        match regime {
            Regime::Forward => [Some((self.load_forward, Regime::Preload)), None],
            Regime::Preload => [
                Some((self.load_forward, Regime::Forward)),
                Some((-self.load_backward, Regime::Backward)),
            ],
            Regime::Backward => [Some((-self.load_backward, Regime::Preload)), None],
            Regime::Stuck => [None, None],
        }
    }
}

/// One piece of the motion from `t0`: `omega' = a - lambda omega`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    t0: f64,
    theta0: f64,
    w0: f64,
    /// c / J [1/s].
    lambda: f64,
    /// f / J [rad/s^2].
    accel: f64,
}

impl Segment {
    /// `(1 - e^(-lambda s)) / lambda` and `(s - that) / lambda` (s and s^2/2 at lambda = 0).
    fn phi(&self, s: f64) -> (f64, f64) {
        let x = self.lambda * s;
        if x < 1e-3 {
            let p1 = s * (1.0 - x / 2.0 + x * x / 6.0 - x * x * x / 24.0);
            let p2 = s * s * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0);
            (p1, p2)
        } else {
            let p1 = -math::exp_m1(-x) / self.lambda;
            (p1, (s - p1) / self.lambda)
        }
    }

    /// (theta, omega) at time `t >= t0`.
    fn at(&self, t: f64) -> (f64, f64) {
        let s = t - self.t0;
        let (p1, p2) = self.phi(s);
        let decay = 1.0 - self.lambda * p1; // e^(-lambda s)
        (
            self.theta0 + self.w0 * p1 + self.accel * p2,
            self.w0 * decay + self.accel * p1,
        )
    }

    /// The rate the segment tends to (+-inf without damping).
    fn limit_rate(&self) -> f64 {
        if self.lambda > 0.0 {
            self.accel / self.lambda
        } else if self.accel == 0.0 {
            self.w0
        } else {
            f64::INFINITY.copysign(self.accel)
        }
    }

    /// The time after `t0` at which the rate reaches `w`, if it does (strictly later).
    fn time_to_rate(&self, w: f64) -> Option<f64> {
        let w_inf = self.limit_rate();
        let dir = w_inf - self.w0;
        if dir == 0.0 || !w.is_finite() {
            return None;
        }
        let tol = 1e-12 * self.w0.abs().max(w.abs()).max(f64::MIN_POSITIVE);
        let ahead = (w - self.w0) * dir.signum() > tol && (w_inf - w) * dir.signum() > 0.0;
        if !ahead {
            return None;
        }
        let s = if self.lambda > 0.0 {
            math::ln((self.w0 - w_inf) / (w - w_inf)) / self.lambda
        } else {
            (w - self.w0) / self.accel
        };
        (s > 0.0 && s.is_finite()).then_some(s)
    }
}

/// Most segments of one response (a pulse gives at most three in the pulse and four after).
const MAX_SEGMENTS: usize = 10;

/// The steering wheel angle of a rigid system under the pulse `amplitude (1(t) - 1(t - duration))`
/// at the motor (Eqs. 4.5, 4.6), from rest: its closed-form segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PulseResponse {
    segments: [Segment; MAX_SEGMENTS],
    len: usize,
    /// -1 for a negative amplitude (the response is odd in it).
    sign: f64,
}

impl PulseResponse {
    /// The response of `drive` to the pulse.
    pub fn new(drive: &RigidDrive, amplitude: f64, duration: f64) -> Self {
        let zero = Segment {
            t0: 0.0,
            theta0: 0.0,
            w0: 0.0,
            lambda: 0.0,
            accel: 0.0,
        };
        let mut out = Self {
            segments: [zero; MAX_SEGMENTS],
            len: 0,
            sign: if amplitude < 0.0 { -1.0 } else { 1.0 },
        };
        let a = amplitude.abs();
        let (mut t, mut theta, mut w) = (0.0, 0.0, 0.0);
        let mut regime = drive.classify(0.0, a);
        loop {
            let pulse_on = t < duration;
            let torque = if pulse_on { a } else { 0.0 };
            let k = drive.coefficients(regime, torque);
            let seg = Segment {
                t0: t,
                theta0: theta,
                w0: w,
                lambda: k.c / k.j,
                accel: k.f / k.j,
            };
            // The first event: the pulse's end, a flank lifting or landing, or the stop.
            let mut s_exit = if pulse_on { duration - t } else { f64::INFINITY };
            let mut next = None; // None: the pulse ends
            if regime != Regime::Stuck {
                let (l0, l1) = drive.load(&k);
                for (threshold, to) in drive.exits(regime).into_iter().flatten() {
                    if l1 != 0.0 {
                        if let Some(s) = seg.time_to_rate((threshold - l0) / l1) {
                            if s < s_exit {
                                (s_exit, next) = (s, Some(to));
                            }
                        }
                    }
                }
                if let Some(s) = seg.time_to_rate(0.0) {
                    if s < s_exit {
                        (s_exit, next) = (s, Some(Regime::Stuck));
                    }
                }
            }
            out.segments[out.len] = seg;
            out.len += 1;
            if !s_exit.is_finite() || out.len == MAX_SEGMENTS {
                break;
            }
            t += s_exit;
            (theta, w) = seg.at(t);
            regime = match next {
                None => drive.classify(w, 0.0),
                Some(Regime::Stuck) => {
                    w = 0.0;
                    Regime::Stuck
                }
                Some(r) => r,
            };
        }
        out
    }

    /// The segment in force at `t`.
    fn segment(&self, t: f64) -> &Segment {
        let used = &self.segments[..self.len];
        used.iter().rev().find(|s| s.t0 <= t).unwrap_or(&used[0])
    }

    /// The steering wheel angle at `t >= 0` [rad].
    pub fn angle(&self, t: f64) -> f64 {
        self.sign * self.segment(t).at(t).0
    }

    /// Where the closed form stopped following the response (`Some(t)`, the start of its last
    /// segment [s]): it used all its segments, the contact switching back and forth between two
    /// regimes at one instant (a flank load held at its lift-off threshold, e.g. by a motor
    /// damping 2e5 times the paper's). Its settled angle is then not known.
    pub fn switching_stalled(&self) -> Option<f64> {
        (self.len == MAX_SEGMENTS && self.segments[self.len - 1].accel != 0.0).then(|| self.segments[self.len - 1].t0)
    }

    /// The angle it settles at (t -> inf) [rad]; infinite without damping.
    pub fn settled_angle(&self) -> f64 {
        let last = &self.segments[self.len - 1];
        let settled = if last.lambda == 0.0 {
            if last.w0 == 0.0 && last.accel == 0.0 {
                last.theta0
            } else {
                f64::INFINITY
            }
        } else if last.accel == 0.0 {
            last.theta0 + last.w0 / last.lambda
        } else {
            f64::INFINITY
        };
        self.sign * settled
    }

    /// The first time the angle reaches `target` (between 0 and its value at `t_hi`), by
    /// bisection (the angle never decreases) [s].
    pub fn first_time_at(&self, target: f64, t_hi: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, t_hi);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (self.angle(mid) - target) * self.sign >= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}
