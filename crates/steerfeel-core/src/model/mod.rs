//! The three steering models of the paper's section 3, composed from the physical parts of
//! [`parts`]: the column EPS (Eqs. 3.1 to 3.5), the SBW hand wheel actuator (Eqs. 3.6 to 3.9) and
//! road wheel actuator (Eqs. 3.10 to 3.13), each with the worm drive contact of Eqs. 3.16 to 3.28.
//!
//! States are positions first, then velocities, in SI units (rad, m, rad/s, m/s). Each model is
//! generic over its worm contact's friction law ([`FrictionModel`]): with [`TanhFriction`] (the
//! paper's, the default) its states are the paper's; with [`crate::LuGreFriction`] the bristle
//! deflection z [m] comes last.

mod eps;
pub(crate) mod friction;
mod hwa;
mod kind;
pub(crate) mod lugre;
pub(crate) mod parts;
pub(crate) mod rows;
mod rwa;
pub(crate) mod worm;

pub use eps::Eps;
pub use friction::{FrictionModel, TanhFriction};
pub use hwa::Hwa;
pub use kind::SystemKind;
pub use rows::{ColumnRows, HandWheelRows, HandWheelTorques, MotorShaftRows, MotorShaftTorques, RackForces, RackRows};
pub use rwa::Rwa;

/// Implements [`crate::System`] and [`crate::EnergyAudit`] of a model struct `$model<F>` for
/// each friction law listed (`Law: number of states, "name"`), from its fields `params`,
/// `inertia` and `inv_inertia` (one entry per degree of freedom) and the listed part fields,
/// whose rows are summed in the order given (the mesh last among them); and its `params()` and
/// `contact()` accessors.
macro_rules! steering_model {
    (
        $model:ident, $params:ty, $ports:ty, $parts:tt,
        $($law:ty: $n:literal, $name:literal, $names:expr);+ $(;)?
    ) => {
        impl<F: $crate::model::friction::FrictionModel> $model<F> {
            /// The parameters the model was built with.
            pub fn params(&self) -> &$params {
                &self.params
            }

            /// The worm drive contact derived from `params().worm_drive`.
            pub fn contact(&self) -> &$crate::WormContact {
                &self.mesh.contact
            }

            /// The friction law of its worm contact.
            pub fn friction(&self) -> &F {
                &self.mesh.friction
            }
        }

        $( $crate::model::steering_model!(@law $model, $law, $n, $params, $ports, $name, $names, $parts); )+
    };
    (@law $model:ident, $law:ty, $n:literal, $params:ty, $ports:ty, $name:literal, $names:expr, [$($part:ident),+]) => {
        impl $crate::System<$n> for $model<$law> {
            type Input = $ports;

            fn name(&self) -> &'static str {
                $name
            }

            fn state_names(&self) -> [&'static str; $n] {
                $names
            }

            #[inline(always)]
            fn rhs(&self, _t: f64, x: &[f64; $n], u: &$ports, dx: &mut [f64; $n]) {
                let mut f = [0.0; $n];
                $( $crate::model::parts::Part::<$n, $ports>::forces(&self.$part, x, u, &mut f); )+
                $crate::model::parts::accelerations(x, &f, &self.inv_inertia, dx);
                $( $crate::model::parts::Part::<$n, $ports>::internal_rates(&self.$part, x, dx); )+
            }

            fn jacobian(&self, _t: f64, x: &[f64; $n], _u: &$ports, jac: &mut [[f64; $n]; $n]) {
                let mut jf = [[0.0; $n]; $n];
                $( $crate::model::parts::Part::<$n, $ports>::force_jacobian(&self.$part, x, &mut jf); )+
                $crate::model::parts::jacobian_from_forces(&jf, &self.inv_inertia, jac);
                $( $crate::model::parts::Part::<$n, $ports>::internal_jacobian(&self.$part, x, jac); )+
            }

            fn input_rate(&self, _t: f64, _x: &[f64; $n], _u: &$ports, du: &$ports, dfdt: &mut [f64; $n]) {
                let mut f = [0.0; $n];
                $( $crate::model::parts::Part::<$n, $ports>::input_rate(&self.$part, du, &mut f); )+
                // The inputs act on the rates only; the kinematic rows do not depend on them.
                let zero = [0.0; $n];
                let mut out = [0.0; $n];
                $crate::model::parts::accelerations(&zero, &f, &self.inv_inertia, &mut out);
                *dfdt = out;
            }
        }

        impl $crate::EnergyAudit<$n> for $model<$law> {
            fn stored_energy(&self, x: &[f64; $n]) -> f64 {
                $crate::model::parts::kinetic_energy(x, &self.inertia)
                    $( + $crate::model::parts::Part::<$n, $ports>::potential_energy(&self.$part, x) )+
            }

            fn input_power(&self, x: &[f64; $n], u: &$ports) -> f64 {
                0.0 $( + $crate::model::parts::Part::<$n, $ports>::input_power(&self.$part, x, u) )+
            }

            fn dissipated_power(&self, x: &[f64; $n]) -> f64 {
                0.0 $( + $crate::model::parts::Part::<$n, $ports>::dissipated_power(&self.$part, x) )+
            }

            fn coupling_power(&self, x: &[f64; $n]) -> f64 {
                0.0 $( + $crate::model::parts::Part::<$n, $ports>::coupling_power(&self.$part, x) )+
            }
        }
    };
}
pub(crate) use steering_model;

/// `names` with the LuGre bristle deflection `z` after them: the state names of a model with
/// [`crate::LuGreFriction`] (`N = M + 1`).
pub(crate) const fn with_bristle_deflection<const M: usize, const N: usize>(
    names: [&'static str; M],
) -> [&'static str; N] {
    assert!(N == M + 1);
    let mut out = ["z"; N];
    let mut i = 0;
    while i < M {
        out[i] = names[i];
        i += 1;
    }
    out
}
