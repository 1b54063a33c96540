//! The native module `steerfeel._native` of the `steerfeel` Python package (built with maturin;
//! the package's pure-Python layer in `python/steerfeel/` re-exports it with type stubs): the
//! parameters ([`params`]), input signals ([`signal`]), `simulate` ([`simulate`]), the paper's
//! experiment ([`experiment`]), steering feel EPS against SBW ([`feel`]), the transient phase's
//! matching strategies ([`matching`]), calibration and identification ([`fitting`]), the scaling coefficient, its prediction and its study with the Sobol' indices ([`scaling`]), the
//! stepwise simulator ([`stepping`]), Ctrl-C in long runs ([`interrupt`]), and the exceptions
//! ([`errors`]).

use pyo3::prelude::*;

mod arrays;
mod errors;
mod experiment;
mod feel;
mod fitting;
mod interrupt;
mod matching;
mod options;
mod params;
mod scaling;
mod signal;
mod simulate;
mod stepping;

/// steerfeel's native module: EPS and steer-by-wire steering models, the paper's experiment and
/// the scaling coefficient of Eq. 5.3. Import ``steerfeel``, not this module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SteerfeelError", py.get_type::<errors::SteerfeelError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<params::PyParameters>()?;
    m.add_class::<signal::PySignal>()?;
    m.add_class::<stepping::PySimulator>()?;
    m.add_class::<scaling::PyDesign>()?;
    m.add_class::<scaling::PyStudyResults>()?;
    m.add_function(wrap_pyfunction!(params::schema, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(experiment::run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(feel::feel, m)?)?;
    m.add_function(wrap_pyfunction!(matching::match_strategies, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::scaling_coefficient, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::scaling_predict, m)?)?;
    m.add_function(wrap_pyfunction!(fitting::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(fitting::identify, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::scaling_coefficients, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::factors, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::restore_design, m)?)?;
    m.add_function(wrap_pyfunction!(scaling::restore_results, m)?)?;
    m.add_function(wrap_pyfunction!(signal::restore_signal, m)?)?;
    m.add_function(wrap_pyfunction!(stepping::restore_simulator, m)?)?;
    let ratios: Vec<&str> = steerfeel::scaling::Ratio::ALL.iter().map(|r| r.symbol()).collect();
    m.add("RATIOS", ratios)?;
    let eq_5_3: Vec<&str> = steerfeel::scaling::Factor::EQ_5_3.iter().map(|f| f.symbol()).collect();
    m.add("EQ_5_3", eq_5_3)?;
    let systems: Vec<&str> = steerfeel::SystemKind::ALL.iter().map(|k| k.name()).collect();
    m.add("SYSTEMS", systems)?;
    Ok(())
}
