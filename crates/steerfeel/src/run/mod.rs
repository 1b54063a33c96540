//! Running a model: the solver from options, and [`simulate`] into a [`Trajectory`].

mod limits;
mod solver_options;
mod trajectory;

pub use limits::RunLimits;
pub use solver_options::{solver_from_name, solver_from_options};
pub use trajectory::{simulate, simulate_from, simulate_kind, Trajectory};
