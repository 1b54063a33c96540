//! Studies built on runs: the paper's error measures, its experiment, calibration and bench
//! identification.

pub(crate) mod calibrate;
pub(crate) mod experiment;
pub mod feel;
pub mod identify;
pub mod matching;
pub mod metric;
pub(crate) mod scaling;
