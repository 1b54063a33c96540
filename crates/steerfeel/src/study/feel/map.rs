//! The stability map: the SBW car's weave over a grid of bus latency x frame loss x vehicle
//! speed, each cell's stability and largest figure difference from the EPS car at the same
//! speed. What a steering engineer reads to see where a bus and a strategy hold the feel.

use rayon::prelude::*;
use serde::Serialize;
use steerfeel_core::CarParams;

use crate::study::feel::compare::{compare_sbw, figures, latency_periods, sized_plan, FeelConfig};
use crate::study::feel::manoeuvre::Manoeuvre;
use crate::study::feel::table::{comparison_rows, largest_difference};
use crate::{Error, Parameters, Result};

/// The grid of a stability map (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct MapGrid {
    /// Bus latencies [s], each a whole number of controller periods, increasing.
    pub latencies: Vec<f64>,
    /// Frame-loss probabilities [-], each in [0, 1), increasing.
    pub frame_losses: Vec<f64>,
    /// Vehicle speeds [m/s], each > 0, increasing.
    pub speeds: Vec<f64>,
}

impl MapGrid {
    /// The default grid: latencies 0, 2, 5, 10, 20, 50, 100 ms (the CAN FD and FlexRay range and
    /// beyond), frame losses 0, 10 %, 20 % (the range), speeds 30, 60, 100, 150 km/h.
    pub fn standard() -> Self {
        Self {
            latencies: [0.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0].map(|ms| ms * 1e-3).to_vec(),
            frame_losses: vec![0.0, 0.1, 0.2],
            speeds: [30.0, 60.0, 100.0, 150.0].map(|kmh| kmh / 3.6).to_vec(),
        }
    }

    /// Checks the grid against the car's controller periods: the first bad value, named.
    pub fn validate(&self, car: &CarParams) -> Result<()> {
        // A value as the user reads it: latencies in ms, speeds in m/s and km/h.
        let bad = |name: &str, value: f64, expected: &str| Error::InvalidSetting {
            name: name.into(),
            value: match name {
                "map latency" => format!("{} ms", crate::Num(value * 1e3)),
                "map speed" => format!("{} m/s ({} km/h)", crate::Num(value), crate::Num(value * 3.6)),
                _ => crate::Num(value).to_string(),
            },
            expected: expected.into(),
        };
        for (name, values) in [
            ("map latency", &self.latencies),
            ("map frame loss", &self.frame_losses),
            ("map speed", &self.speeds),
        ] {
            if values.is_empty() {
                return Err(Error::InvalidSetting {
                    name: name.into(),
                    value: "none".into(),
                    expected: "at least one value".into(),
                });
            }
            if let Some(w) = values.windows(2).find(|w| w[1] <= w[0]) {
                return Err(bad(name, w[1], "increasing values, each once"));
            }
        }
        for &l in &self.latencies {
            latency_periods(car, l)?;
        }
        if let Some(&p) = self
            .frame_losses
            .iter()
            .find(|p| !(p.is_finite() && (0.0..1.0).contains(*p)))
        {
            return Err(bad("map frame loss", p, "a probability in [0, 1)"));
        }
        if let Some(&v) = self.speeds.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(bad("map speed", v, "a finite speed > 0 m/s (the weave drives)"));
        }
        Ok(())
    }

    /// The number of SBW runs the map takes.
    pub fn cells(&self) -> usize {
        self.latencies.len() * self.frame_losses.len() * self.speeds.len()
    }
}

/// One cell of the map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapCell {
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Bus latency, each way [s].
    pub latency: f64,
    /// Frame-loss probability [-].
    pub frame_loss: f64,
    /// Whether the SBW loop stayed stable over the run.
    pub stable: bool,
    /// The figure that differs most from the EPS car's (stable cells).
    pub largest_difference_figure: Option<&'static str>,
    /// Its difference, `100 (SBW - EPS) / EPS` [%] (stable cells).
    pub largest_difference_pct: Option<f64>,
}

/// The stability map of one strategy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityMap {
    /// The manoeuvre (the weave).
    pub manoeuvre: &'static str,
    /// The HWA's strategy.
    pub strategy: &'static str,
    /// The cells, speed by speed, then frame loss by frame loss, then latency by latency.
    pub cells: Vec<MapCell>,
}

/// The weave on the SBW car at every cell of `grid`, compared with the EPS car at the cell's
/// speed (its target sized there, as `feel --speed` sizes it). Runs the cells in parallel; same
/// input, same output, whatever the threads.
pub fn stability_map(
    params: &Parameters,
    car: &CarParams,
    config: &FeelConfig,
    grid: &MapGrid,
) -> Result<StabilityMap> {
    if config.manoeuvre != Manoeuvre::Weave {
        return Err(Error::InvalidSetting {
            name: "manoeuvre".into(),
            value: config.manoeuvre.name().into(),
            expected: "the weave (the map compares the weave's figures)".into(),
        });
    }
    grid.validate(car)?;
    let mut cells = Vec::with_capacity(grid.cells());
    for &speed in &grid.speeds {
        let at_speed = FeelConfig {
            speed: Some(speed),
            ..*config
        };
        let (plan, eps_history) = sized_plan(params, car, &at_speed)?;
        let eps = figures(&plan, &eps_history)?;
        let settings: Vec<(f64, f64)> = grid
            .frame_losses
            .iter()
            .flat_map(|&loss| grid.latencies.iter().map(move |&l| (loss, l)))
            .collect();
        let row: Vec<MapCell> = settings
            .par_iter()
            .map(|&(frame_loss, latency)| {
                let mut c = *car;
                c.bus.latency = latency_periods(car, latency)?;
                c.bus.frame_loss = frame_loss;
                let sbw = compare_sbw(params, &c, &plan, &at_speed, &eps)?;
                let largest = largest_difference(&comparison_rows(&eps, &sbw));
                Ok(MapCell {
                    speed,
                    latency,
                    frame_loss,
                    stable: sbw.stability.stable,
                    largest_difference_figure: largest.map(|(name, _)| name),
                    largest_difference_pct: largest.map(|(_, d)| d),
                })
            })
            .collect::<Result<_>>()?;
        cells.extend(row);
    }
    Ok(StabilityMap {
        manoeuvre: config.manoeuvre.name(),
        strategy: config.strategy.name(),
        cells,
    })
}
