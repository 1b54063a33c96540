//! Open-loop inputs: signals of time, and [`Inputs`], which fills a model's ports with them.

mod signal;

pub use signal::{Inputs, Signal, Table};
