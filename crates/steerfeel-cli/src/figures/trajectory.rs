//! The figure of `steerfeel simulate --plot`: each position variable of a trajectory against
//! time, one panel each, angles in degrees and the rack in millimetres.

use steerfeel::Trajectory;

use super::{Figure, Panel, Role, Series, XAxis};

/// The plotted unit of a position variable: angles (`theta_*`) in degrees, the rack (`x_r`) in mm.
pub fn position_unit(name: &str) -> (&'static str, f64) {
    if name.starts_with("theta") {
        ("deg", 180.0 / std::f64::consts::PI)
    } else {
        ("mm", 1000.0)
    }
}

/// The file stem of the trajectory figure (`DIR/trajectory.svg`, `DIR/trajectory.png`).
pub const TRAJECTORY_STEM: &str = "trajectory";

/// `simulate --plot`: one panel per position variable (the first half of the state) against time.
pub fn trajectory_figure(trajectory: &Trajectory, title: &str) -> Figure {
    let n_pos = trajectory.width() / 2;
    let panels = (0..n_pos)
        .map(|i| {
            let name = trajectory.names()[i];
            let (unit, factor) = position_unit(name);
            Panel {
                y_label: format!("{name} [{unit}]"),
                series: vec![Series {
                    label: String::new(), // the y label names it
                    role: Role::Member(i),
                    x: trajectory.times().to_vec(),
                    y: trajectory.column(i).iter().map(|v| v * factor).collect(),
                }],
                y_from_zero: false,
            }
        })
        .collect();
    Figure {
        stem: TRAJECTORY_STEM.into(),
        title: title.to_string(),
        caption: format!("Positions of {title} against time."),
        x_label: "t [s]".into(),
        x_axis: XAxis::Linear,
        panels,
    }
}

#[cfg(test)]
mod tests {
    use steerfeel::{simulate, Eps, Inputs, Parameters, Sampling, Signal, SolverConfig};

    use super::*;

    #[test]
    fn trajectory_figure_has_one_panel_per_position() {
        let trajectory = simulate(
            &Eps::new(*Parameters::embedded().eps()),
            &Inputs::motor(Signal::pulse(4.5, 0.125)),
            SolverConfig::default(),
            Sampling {
                t_end: 0.2,
                interval: 1e-3,
            },
        )
        .expect("runs");
        let fig = trajectory_figure(&trajectory, "EPS");
        assert_eq!(fig.panels.len(), 5);
        assert_eq!(fig.panels[0].y_label, "theta_sw [deg]");
        assert_eq!(fig.panels[4].y_label, "x_r [mm]");
        let wheel = &fig.panels[0].series[0];
        assert_eq!(wheel.y[100], trajectory.column(0)[100].to_degrees());
        let rack = &fig.panels[4].series[0];
        assert_eq!(rack.y[100], trajectory.column(4)[100] * 1000.0);
        assert!(rack.y[100] != 0.0, "the rack moves");
        assert_eq!(rack.x, trajectory.times().to_vec());
    }
}
