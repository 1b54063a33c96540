//! Running a model: the solver from options (or `auto`: [`SolverChoice`]), and [`simulate`] into
//! a [`Trajectory`].

mod limits;
mod solver_choice;
mod solver_options;
mod trajectory;

pub use limits::RunLimits;
pub use solver_choice::{solver_choice_from_options, ChosenRun, SolverChoice, SolverSwitch};
pub use solver_options::{solver_from_name, solver_from_options};
pub use trajectory::{simulate, simulate_end_stopped, simulate_from, simulate_kind, simulate_kind_from, Trajectory};
