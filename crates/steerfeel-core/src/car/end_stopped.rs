//! A steering model with its rack's end stops: the open-loop EPS (Eqs. 3.1 to 3.5) or RWA (Eqs.
//! 3.10 to 3.13) with the stop's force added at its rack force port, same states, same inputs.
//! The paper's experiment runs without them (as the paper does, where a 125 ms pulse moves the
//! EPS's free rack some 360 mm); `steerfeel simulate --end-stops` runs with them.

use crate::car::road::{EndStop, RackEndStop};
use crate::model::{Eps, FrictionModel, Rwa};
use crate::ports::{Port, PortValues};
use crate::system::System;

/// A model with its rack's end stops ([`RackEndStop`]: a stiff one-sided spring and damper at
/// +-x_max, added to F_r of Eq. 3.5 / 3.13).
#[derive(Debug, Clone, PartialEq)]
pub struct EndStopped<M> {
    model: M,
    stop: RackEndStop,
    /// State indices of the rack position and velocity.
    rack: (usize, usize),
}

impl<F: FrictionModel> EndStopped<Eps<F>> {
    /// The EPS (with either friction law: its rack's states come before a bristle state) with
    /// end stops on its rack.
    pub fn eps(model: Eps<F>, stop: &EndStop) -> Self {
        Self {
            model,
            stop: RackEndStop::new(stop),
            rack: (4, 9),
        }
    }
}

impl<F: FrictionModel> EndStopped<Rwa<F>> {
    /// The RWA (with either friction law) with end stops on its rack.
    pub fn rwa(model: Rwa<F>, stop: &EndStop) -> Self {
        Self {
            model,
            stop: RackEndStop::new(stop),
            rack: (Rwa::RACK_POSITION, Rwa::RACK_POSITION + 4),
        }
    }
}

impl<M> EndStopped<M> {
    /// The model inside.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The end stops.
    pub fn end_stop(&self) -> &RackEndStop {
        &self.stop
    }
}

impl<M: System<N>, const N: usize> System<N> for EndStopped<M> {
    type Input = M::Input;

    fn name(&self) -> &'static str {
        self.model.name()
    }

    fn state_names(&self) -> [&'static str; N] {
        self.model.state_names()
    }

    #[inline(always)]
    fn rhs(&self, t: f64, x: &[f64; N], u: &M::Input, dx: &mut [f64; N]) {
        let (position, velocity) = self.rack;
        let mut with_stop = *u;
        let given = u.get(Port::RackForce).unwrap_or(0.0);
        // Eq. 3.5 / 3.13: the stop's force joins the rack force F_r.
        with_stop.set(Port::RackForce, given + self.stop.force(x[position], x[velocity]));
        self.model.rhs(t, x, &with_stop, dx);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::Held;
    use crate::params::{EpsParams, RwaParams};
    use crate::ports::{EpsPorts, RwaPorts};
    use crate::solver::{Rk4, Stepper};

    #[test]
    fn the_paper_pulse_stops_at_the_end_stop_instead_of_moving_the_rack_360_mm() {
        // The paper's 4.5 N m for 125 ms on the free EPS drives its rack far past any real
        // travel; with the stops it stays within x_max plus the stop's compliance.
        let stop = EndStop::default();
        let free = Eps::new(EpsParams::default());
        let stopped = EndStopped::eps(free.clone(), &stop);
        let pulse = Held(EpsPorts {
            motor_torque: 4.5,
            ..EpsPorts::default()
        });
        let (mut a, mut b) = (
            Rk4::new(1e-5).unwrap().stepper::<10>(),
            Rk4::new(1e-5).unwrap().stepper::<10>(),
        );
        a.advance_to(&free, &pulse, 0.125).unwrap();
        b.advance_to(&stopped, &pulse, 0.125).unwrap();
        let rest = Held(EpsPorts::default());
        let (mut deepest_free, mut deepest_stopped): (f64, f64) = (0.0, 0.0);
        for k in 1..=100 {
            let t = 0.125 + k as f64 * 1e-2;
            a.advance_to(&free, &rest, t).unwrap();
            b.advance_to(&stopped, &rest, t).unwrap();
            deepest_free = deepest_free.max(a.state()[4].abs());
            deepest_stopped = deepest_stopped.max(b.state()[4].abs());
        }
        // 0.28 m a second after the pulse (0.36 m when it has settled).
        assert!(deepest_free > 0.2, "the free rack runs away: {deepest_free} m");
        assert!(
            deepest_stopped < stop.travel + 0.005,
            "the stops hold it: {deepest_stopped} m"
        );
    }

    #[test]
    fn inside_the_travel_the_stopped_rwa_is_the_rwa_bit_for_bit() {
        // Physics: inside +-x_max the stop's force is exactly zero, so F_r + 0 = F_r.
        let rwa = Rwa::new(RwaParams::default());
        let stopped = EndStopped::rwa(rwa.clone(), &EndStop::default());
        let u = RwaPorts {
            motor_torque: 0.3,
            rack_force: 100.0,
        };
        let x = [0.1, 2.0, 2.1, 0.01, 0.5, 10.0, 10.5, 0.004];
        let (mut d1, mut d2) = ([0.0; 8], [0.0; 8]);
        rwa.rhs(0.0, &x, &u, &mut d1);
        stopped.rhs(0.0, &x, &u, &mut d2);
        assert_eq!(d1, d2);
    }
}
