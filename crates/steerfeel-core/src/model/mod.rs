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

/// Declares a steering model `$model<F = TanhFriction>` whole: the struct (its parameters, its
/// parts, the inertias of its degrees of freedom and their reciprocals), `new` (the tanh law)
/// and `with_friction`, its drive (the column's damping, the motor shaft and the worm mesh at
/// the column's, the worm's and the motor's state indices) after the parts listed, its state layout (`N`, `STATE_NAMES`, `BRISTLE_DEFLECTION`: z after the
/// tanh model's states), the accessors, and [`crate::System`] and [`crate::EnergyAudit`] for
/// each friction law, the parts' rows summed in the order listed (the mesh last).
macro_rules! steering_model {
    (
        $(#[$doc:meta])*
        $model:ident($params:ty, $ports:ty, $name:literal),
        inertia: [$($inertia:ident . $inertia_field:ident),+ $(,)?],
        parts: { $($part:ident: $part_ty:ty = $part_new:ident { $($part_field:ident: $arg:ident),+ }),+ $(,)? },
        drive: (column $ww:literal, worm $wg:literal, motor $em:literal),
        states: [$($state:literal),+ $(,)?],
        sizes: ($n:literal, $n_lugre:literal),
        $(index: $index:ident = $index_value:literal ($index_doc:literal),)?
        $(torsion_bar: $sensor:ident,)?
    ) => {
        $(#[$doc])*
        #[derive(Debug, Clone, PartialEq)]
        pub struct $model<F = $crate::TanhFriction> {
            params: $params,
            $( $part: $part_ty, )+
            column: $crate::model::parts::ColumnDamping<$ww, { $n / 2 }>,
            shaft: $crate::model::parts::MotorShaft<$wg, $em, { $n / 2 }>,
            mesh: $crate::model::parts::WormMesh<$ww, $wg, { $n / 2 }, F>,
            /// The inertia (or mass) of each degree of freedom, in state order [kg m^2, kg].
            inertia: [f64; { $n / 2 }],
            /// Their reciprocals (multiplying is cheaper than dividing in the right-hand side).
            inv_inertia: [f64; { $n / 2 }],
        }

        impl $model {
            /// Number of state variables (with the tanh law).
            pub const N: usize = $n;
            /// Names of the state variables (with the tanh law).
            pub const STATE_NAMES: [&'static str; $n] = [$($state),+];
            /// Index of the bristle deflection z in the state of the model with
            /// [`crate::LuGreFriction`] (after the tanh model's states).
            pub const BRISTLE_DEFLECTION: usize = $n;
            $(
                #[doc = concat!("Index of the ", $index_doc, " in the state.")]
                pub const $index: usize = $index_value;
            )?

            /// The model with its parameters and the paper's friction law (the worm contact and
            /// the inertias' reciprocals are derived here, once).
            pub fn new(params: $params) -> Self {
                Self::with_friction(params, $crate::TanhFriction)
            }
        }

        impl<F: $crate::model::friction::FrictionModel> $model<F> {
            /// The model with its parameters and the friction law `friction` at its worm contact.
            pub fn with_friction(params: $params, friction: F) -> Self {
                let inertia = [$(params.$inertia.$inertia_field),+];
                Self {
                    $( $part: $crate::model::parts::$part_new { $($part_field: params.$arg),+ }, )+
                    column: $crate::model::parts::ColumnDamping { params: params.column },
                    shaft: $crate::model::parts::MotorShaft { motor: params.motor },
                    mesh: $crate::model::parts::WormMesh::new(&params.worm_drive, friction),
                    inertia,
                    inv_inertia: $crate::model::parts::reciprocals(inertia),
                    params,
                }
            }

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

            $(
                /// The torsion bar torque `k_tb (theta_sw - theta_ww)` at the state `x` [N m]
                /// (Eqs. 3.1, 3.2 / 3.6, 3.7): what the torque sensor on the torsion bar reads.
                #[inline(always)]
                pub fn torsion_bar_torque(&self, x: &[f64]) -> f64 {
                    self.$sensor.torsion_bar_torque(x)
                }
            )?
        }

        $crate::model::steering_model!(@law $model, $crate::TanhFriction, $n, $params, $ports, $name,
            $model::STATE_NAMES, [$($part),+, column, shaft, mesh]);
        $crate::model::steering_model!(@law $model, $crate::LuGreFriction, $n_lugre, $params, $ports,
            concat!($name, " (LuGre)"), $crate::model::with_bristle_deflection($model::STATE_NAMES),
            [$($part),+, column, shaft, mesh]);
    };
    (@law $model:ident, $law:ty, $n:literal, $params:ty, $ports:ty, $name:expr, $names:expr, [$($part:ident),+]) => {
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
