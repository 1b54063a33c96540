//! A guard, not a tool: the smallest program that advances the Rwa with Dopri5 through
//! `Stepper::advance_to` (0.1 s under a 3 N m pulse) and prints its state. rustc 1.95's LLVM
//! miscompiled exactly this shape (the SLP vectorizer on the step-error norm's reduction dropped
//! the fourth state's update); `tests/stepper_codegen.rs` runs it and checks the state against
//! RK4. Keep it this small: more code around the call hid the miscompile.

use steerfeel::{Dopri5, Inputs, Parameters, Rwa, Signal, Stepper};

fn main() {
    let p = Parameters::embedded();
    let inputs = Inputs::motor(Signal::pulse(3.0, p.excitation().duration));
    let mut s = Dopri5::new(1e-6, 1e-8).unwrap().stepper();
    if let Err(e) = s.advance_to(&Rwa::new(*p.rwa()), &inputs, 0.1) {
        println!("error: {e}");
    }
    let state: Vec<String> = s.state().iter().map(|v| format!("{v:e}")).collect();
    println!("{}", state.join(" "));
}
