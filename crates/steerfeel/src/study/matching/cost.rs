//! The ECU cost of the emulation and tracking strategies per sample, counted rather than estimated: the ECU code runs in
//! a number type that counts its operations.

use std::cell::Cell;
use std::ops::{Add, Div, Mul, Neg, Sub};

use steerfeel_core::ecu::{Emulation, EmulationData, HwaMeasured, Real, Tracking, TrackingData};

/// Operations per ECU sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct OperationCount {
    /// Multiplications.
    pub multiplications: usize,
    /// Additions and subtractions.
    pub additions: usize,
    /// Divisions.
    pub divisions: usize,
    /// Exponentials (one per tanh of the friction law).
    pub exponentials: usize,
}

impl OperationCount {
    /// Multiply-adds per sample: each multiply-add instruction does one multiplication and one
    /// addition, so the larger of the two counts (divisions and exponentials are counted apart).
    pub fn multiply_adds(&self) -> usize {
        self.multiplications.max(self.additions)
    }
}

thread_local! {
    static COUNT: Cell<OperationCount> = const { Cell::new(OperationCount { multiplications: 0, additions: 0, divisions: 0, exponentials: 0 }) };
}

/// An operation to count.
#[derive(Clone, Copy)]
enum Op {
    Multiplication,
    Addition,
    Division,
    Exponential,
}

fn count(op: Op) {
    COUNT.with(|c| {
        let mut v = c.get();
        match op {
            Op::Multiplication => v.multiplications += 1,
            Op::Addition => v.additions += 1,
            Op::Division => v.divisions += 1,
            Op::Exponential => v.exponentials += 1,
        }
        c.set(v);
    });
}

/// An `f64` that counts the operations done on it (per thread): the ECU form run in it gives the
/// `f64` numbers bit for bit (the same operations, `tanh` included) and its cost.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct Counted(pub f64);

impl Add for Counted {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        count(Op::Addition);
        Counted(self.0 + o.0)
    }
}
impl Sub for Counted {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        count(Op::Addition);
        Counted(self.0 - o.0)
    }
}
impl Mul for Counted {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        count(Op::Multiplication);
        Counted(self.0 * o.0)
    }
}
impl Div for Counted {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        count(Op::Division);
        Counted(self.0 / o.0)
    }
}
impl Neg for Counted {
    type Output = Self;
    fn neg(self) -> Self {
        Counted(-self.0)
    }
}
impl Real for Counted {
    fn from_f64(x: f64) -> Self {
        Counted(x)
    }
    fn to_f64(self) -> f64 {
        self.0
    }
    fn exp(self) -> Self {
        count(Op::Exponential);
        Counted(Real::exp(self.0))
    }
    // Sign and comparison operations are bit operations on an ECU: not counted.
    fn abs(self) -> Self {
        Counted(Real::abs(self.0))
    }
    fn max(self, other: Self) -> Self {
        Counted(Real::max(self.0, other.0))
    }
    fn copysign(self, sign: Self) -> Self {
        Counted(Real::copysign(self.0, sign.0))
    }
    /// `f64`'s `tanh`, counted as one exponential (what the ECU's one-`exp` form costs).
    fn tanh(self) -> Self {
        count(Op::Exponential);
        Counted(Real::tanh(self.0))
    }
}

/// The operations of one emulation step, the mean over one run of the ECU under
/// the held torques `inputs` (the count varies by a few with the flank and friction branches).
pub fn emulation_cost(data: &EmulationData, inputs: &[f64]) -> OperationCount {
    let mut ecu = Emulation::<Counted>::new(data);
    count_mean(inputs.len(), || {
        for &u in inputs {
            ecu.step(Counted(u));
        }
    })
}

/// The operations of one first-order-hold emulation step ([`Emulation::step_ramp`]), the mean
/// over one run under the ramps `inputs`.
pub fn emulation_ramp_cost(data: &EmulationData, inputs: &[(f64, f64)]) -> OperationCount {
    let mut ecu = Emulation::<Counted>::new(data);
    count_mean(inputs.len(), || {
        for &(a, b) in inputs {
            ecu.step_ramp(Counted(a), Counted(b));
        }
    })
}

/// The operations `run` does, per sample over `samples` samples.
fn count_mean(samples: usize, run: impl FnOnce()) -> OperationCount {
    COUNT.with(|c| c.set(OperationCount::default()));
    run();
    let total = COUNT.with(|c| c.get());
    let n = samples.max(1);
    OperationCount {
        multiplications: total.multiplications.div_ceil(n),
        additions: total.additions.div_ceil(n),
        divisions: total.divisions.div_ceil(n),
        exponentials: total.exponentials.div_ceil(n),
    }
}

/// The operations of one tracking step ([`Tracking::step`]: the emulation's first-order-hold step,
/// the targets and the two loops), the mean over one run under the ramps `inputs` with the
/// measurements `measured` (the run's own log).
pub fn tracking_cost(data: &TrackingData, inputs: &[(f64, f64)], measured: &[HwaMeasured<f64>]) -> OperationCount {
    let mut ecu = Tracking::<Counted>::new(data);
    count_mean(inputs.len(), || {
        for (&(a, b), m) in inputs.iter().zip(measured) {
            let m = HwaMeasured {
                steering_wheel_angle: Counted(m.steering_wheel_angle),
                motor_angle: Counted(m.motor_angle),
                torsion_bar_torque: Counted(m.torsion_bar_torque),
            };
            ecu.step(Counted(a), Counted(b), &m);
        }
    })
}
