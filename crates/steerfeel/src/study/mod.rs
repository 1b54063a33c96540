//! Studies built on runs: the paper's error measures, its experiment, and calibration.

pub(crate) mod calibrate;
pub(crate) mod experiment;
pub mod feel;
pub mod matching;
pub mod metric;
pub(crate) mod scaling;
