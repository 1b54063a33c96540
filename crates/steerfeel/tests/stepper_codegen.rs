//! Guards the adaptive steppers against a miscompile of rustc 1.95's LLVM: its SLP vectorizer,
//! on the step-error norm's reduction over an 8-state model, dropped the fourth state's update
//! in small programs that call `Stepper::advance_to` directly (the HWA's motor angle stayed 0
//! while its rate grew, until the step budget ran out; the RWA's rack moved 3.6 um instead of
//! 15 mm, with no error at all). Inside a test binary the same calls compile correctly, so the
//! guard runs the examples `codegen_dopri5_{hwa,rwa}` (built by `cargo test` beside this test)
//! and checks the states they print against RK4.

use std::path::PathBuf;
use std::process::Command;

use steerfeel::{Hwa, Inputs, Parameters, Rk4, Rwa, Signal, Stepper, System};

/// The example `name` of this build (target/<profile>/examples/<name>).
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(|deps| deps.parent()).unwrap();
    profile_dir.join("examples").join(name)
}

/// The state RK4 at 1e-5 s gives after 0.1 s under the examples' pulse.
fn rk4_state<S: System<8>>(model: &S) -> [f64; 8] {
    let p = Parameters::embedded();
    let inputs = Inputs::motor(Signal::pulse(3.0, p.excitation().duration));
    let mut s = Rk4::new(1e-5).unwrap().stepper();
    s.advance_to(model, &inputs, 0.1).unwrap();
    *s.state()
}

/// Runs the example and checks every state within 1e-4 relative of RK4 (both solvers converge
/// to well under that at these settings; the miscompile was off by 20 % to 100 %).
fn check(name: &str, reference: [f64; 8]) {
    let path = example(name);
    let out = Command::new(&path)
        .output()
        .unwrap_or_else(|e| panic!("{}: {e} (cargo test builds the examples)", path.display()));
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(!text.contains("error"), "{name}: {text}");
    let state: Vec<f64> = text.split_whitespace().map(|v| v.parse().unwrap()).collect();
    assert_eq!(state.len(), 8, "{name}: {text}");
    for (i, (a, r)) in state.iter().zip(reference).enumerate() {
        assert!(
            (a - r).abs() <= 1e-4 * r.abs().max(1e-3),
            "{name}: state {i} is {a}, RK4 gives {r}"
        );
    }
}

#[test]
fn dopri5_advances_every_state_of_the_hwa_in_a_small_program() {
    check(
        "codegen_dopri5_hwa",
        rk4_state(&Hwa::new(*Parameters::embedded().hwa())),
    );
}

#[test]
fn dopri5_advances_every_state_of_the_rwa_in_a_small_program() {
    check(
        "codegen_dopri5_rwa",
        rk4_state(&Rwa::new(*Parameters::embedded().rwa())),
    );
}
