//! The friction law of the worm contact as a type: the model family `Eps<F>`, `Hwa<F>`,
//! `Rwa<F>` is one set of parts whose mesh ([`super::parts::WormMesh`]) takes its friction
//! coefficient from `F`.
//!
//! - [`TanhFriction`]: the paper's law, `mu_kmax tanh(C v)` (Eq. 3.26), the default; no state.
//! - [`crate::LuGreFriction`]: the LuGre law (Canudas de Wit et al. 1995), its bristle deflection
//!   z [m] the model's last state.

use core::fmt::Debug;

use crate::params::FrictionLaw;

/// A friction law of the worm contact, as a type parameter of the models.
///
/// Sealed: the models implement [`crate::System`] for each law, since the number of states
/// (a const generic of `System`) depends on it.
pub trait FrictionModel: Copy + Debug + PartialEq + sealed::Sealed {
    /// The states the law adds after a model's positions and rates (0 for tanh, 1 for LuGre:
    /// the bristle deflection z [m]).
    const INTERNAL_STATES: usize;
    /// The law as the parameter file names it (`friction_law`).
    const LAW: FrictionLaw;
}

/// The paper's friction law of Eq. 3.26, `mu_kmax tanh(C v)`, with its constants in the
/// contact ([`crate::WormContact::friction_max`], [`crate::WormContact::friction_sharpness`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TanhFriction;

impl FrictionModel for TanhFriction {
    const INTERNAL_STATES: usize = 0;
    const LAW: FrictionLaw = FrictionLaw::Tanh;
}

impl FrictionModel for crate::LuGreFriction {
    const INTERNAL_STATES: usize = 1;
    const LAW: FrictionLaw = FrictionLaw::LuGre;
}

mod sealed {
    /// Only the laws the models implement `System` for.
    pub trait Sealed {}
    impl Sealed for super::TanhFriction {}
    impl Sealed for crate::LuGreFriction {}
}
