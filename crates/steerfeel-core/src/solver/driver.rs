//! The whole-run driver: a loop over [`Stepper::advance_sampled`] from a given initial state,
//! cut at the inputs' breakpoints, reporting every sample. `steerfeel::simulate` records a
//! trajectory with it; a stepwise caller uses the same stepper, so the two cannot drift apart.

use crate::error::CoreError;
use crate::input::InputSource;
use crate::ports::PortValues;
use crate::solver::sampling::slack;
use crate::solver::{first_non_finite, SampleCursor, Sampling, Stepper};
use crate::system::System;

/// Integrates `system` under `input` from `x0` at t = 0 to `sampling.t_end` with `stepper`,
/// calling `observe(k, t_k, x)` at every sample `t_k = k * interval` (the first at t = 0).
/// Returns the state at `t_end`.
///
/// A source that drives a port the system does not have (a rack force on the HWA) is rejected
/// with [`CoreError::NoSuchPort`]. The run is cut at every breakpoint of `input` before `t_end` (a breakpoint within round-off
/// of a sample time is moved onto it); the observer never sees a non-finite state.
pub fn integrate<S, I, St, F, const N: usize>(
    stepper: &mut St,
    system: &S,
    input: &I,
    x0: [f64; N],
    sampling: Sampling,
    mut observe: F,
) -> Result<[f64; N], CoreError>
where
    S: System<N>,
    I: InputSource<S::Input>,
    St: Stepper<N>,
    F: FnMut(usize, f64, &[f64; N]),
{
    sampling.validate()?;
    let ports = S::Input::PORTS;
    if let Some(port) = input.foreign_port(ports) {
        return Err(CoreError::NoSuchPort {
            system: system.name(),
            port,
            ports,
        });
    }
    if let Some(j) = first_non_finite(&x0) {
        return Err(CoreError::Diverged {
            time: 0.0,
            variable: system.state_names()[j],
            value: x0[j],
            step: 0.0,
        });
    }
    stepper.set_state(0.0, x0);
    observe(0, 0.0, &x0);
    let t_end = sampling.t_end;
    let mut samples = SampleCursor::after_start(sampling);
    let mut t = 0.0;
    while t < t_end - slack(t_end) {
        // The end of this smooth piece: the next breakpoint after t (not one within round-off
        // of t), or t_end.
        let mut after = t;
        let mut end = t_end;
        while let Some(b) = input.next_breakpoint(after) {
            if b >= t_end {
                break;
            }
            if b > t + slack(t) {
                end = b;
                break;
            }
            after = b;
        }
        // A breakpoint (or t_end) within round-off of a sample time ends on the sample time.
        if let Some((_, ts)) = samples.peek() {
            if (ts - end).abs() <= slack(ts) && ts > t {
                end = ts;
            }
        }
        stepper.advance_sampled(system, input, end, &mut samples, &mut observe)?;
        t = end;
    }
    // Samples within the sampling's round-off allowance past the end take the end state.
    let x = *stepper.state();
    while let Some((k, ts)) = samples.peek() {
        observe(k, ts, &x);
        samples.advance();
    }
    Ok(x)
}
