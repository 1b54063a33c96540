//! The FMU's variables, generated from steerfeel-core's schema: every parameter of the model's
//! TOML sections (key, unit, symbol, meaning, default from `FieldSpec` and the section's
//! `Default`), the solver settings, the model's input ports, its states with their derivatives,
//! and the derived torques. One [`Layout`] per model, in value-reference order; the model
//! description and the get/set functions both read it, so they cannot disagree.

use std::sync::OnceLock;

use steerfeel_core::{FieldSpec, Port, SolverConfig, SystemKind, SOLVER_NAMES};

use crate::model::Subject;
use crate::params::SystemParams;

/// The solver settings a co-simulation FMU exposes as parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolverSetting {
    /// `solver.method`: the index of the stepper in [`SOLVER_NAMES`] (an Int32).
    Method,
    /// `solver.rtol`: the adaptive steppers' relative tolerance.
    RelativeTolerance,
    /// `solver.atol`: the adaptive steppers' absolute tolerance.
    AbsoluteTolerance,
    /// `solver.rk4_step`: RK4's fixed step [s].
    Rk4Step,
}

/// The derived outputs, computed from the state and the parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DerivedOutput {
    /// `torsion_bar_torque` (EPS, HWA).
    TorsionBarTorque,
    /// `motor_shaft_torque`.
    MotorShaftTorque,
}

/// What one FMU variable is.
#[derive(Debug, Clone, Copy)]
pub enum Role {
    /// A model parameter: `section.key` of the model's TOML sections.
    Parameter {
        /// The TOML section, e.g. `steering_wheel`.
        section: &'static str,
        /// Its schema entry.
        field: &'static FieldSpec,
    },
    /// A solver setting (co-simulation).
    Solver(SolverSetting),
    /// An input port.
    Input(Port),
    /// The state variable at this index of the model's state.
    State(usize),
    /// The time derivative of the state variable at this index.
    Derivative(usize),
    /// A derived output.
    Output(DerivedOutput),
    /// A parameter of the SBW car: `section.key` of one of its parameter sets.
    CarParameter {
        /// Which set: the EPS, the HWA, the RWA, the car file or the loop's own.
        set: crate::car::CarSet,
        /// The TOML section, e.g. `steering_wheel`, `sbw.bus`.
        section: &'static str,
        /// Its schema entry.
        field: &'static FieldSpec,
    },
    /// An input of the SBW car.
    CarInput(crate::car::CarInput),
    /// An output of the SBW car.
    CarOutput(crate::car::CarOutput),
    /// An input of the HWA controller.
    ControllerInput(crate::controller::ControllerInput),
    /// An output of the HWA controller.
    ControllerOutput(crate::controller::ControllerOutput),
}

/// The FMI type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VariableType {
    /// `Float64`.
    Float64,
    /// `Int32`.
    Int32,
}

/// One FMU variable.
#[derive(Debug, Clone)]
pub struct Variable {
    /// The FMI name, e.g. `steering_wheel.inertia`, `T_em`, `theta_sw`, `der(theta_sw)`.
    pub name: String,
    /// The description in modelDescription.xml.
    pub description: String,
    /// The unit (a name of [`crate::units::UNITS`]); empty for none.
    pub unit: &'static str,
    /// What the variable is.
    pub role: Role,
    /// The start value (exact), if the variable has one.
    pub start: Option<f64>,
}

impl Variable {
    /// The FMI type.
    pub fn variable_type(&self) -> VariableType {
        match self.role {
            Role::Solver(SolverSetting::Method) => VariableType::Int32,
            _ => VariableType::Float64,
        }
    }
}

/// The variables of one model's FMU, in value-reference order (`valueReference = index + 1`; 0
/// is `time`).
#[derive(Debug, Clone)]
pub struct Layout {
    /// What the FMU simulates.
    pub subject: Subject,
    /// Its variables.
    pub variables: Vec<Variable>,
}

/// The solver settings' defaults: [`SolverConfig::DEFAULT`], Dopri5 at rtol 1e-6, atol 1e-8.
pub const DEFAULT_METHOD: &str = "dopri5";

impl Layout {
    /// The layout of `subject`'s FMU, built once.
    pub fn of(subject: Subject) -> &'static Layout {
        static LAYOUTS: [OnceLock<Layout>; 5] = [const { OnceLock::new() }; 5];
        let index = Subject::ALL.iter().position(|s| *s == subject).unwrap_or(0);
        LAYOUTS[index].get_or_init(|| match subject {
            Subject::Model(kind) => Layout::build(kind),
            Subject::SbwCar => crate::car::layout(),
            Subject::HwaController => crate::controller::layout(),
        })
    }

    fn build(kind: SystemKind) -> Layout {
        let mut variables = Vec::new();
        let params = SystemParams::defaults(kind);
        for (section, fields) in params.sections() {
            for field in fields.fields() {
                variables.push(Variable {
                    name: format!("{section}.{}", field.key),
                    description: format!("{} ({}, {})", field.meaning, field.symbol, field.unit),
                    unit: field.unit,
                    role: Role::Parameter { section, field },
                    start: fields.get(field.key),
                });
            }
        }
        variables.extend(solver_variables());
        for &port in kind.ports() {
            variables.push(Variable {
                name: port.symbol().to_string(),
                description: format!(
                    "{} ({}, {}), an input port of the {}",
                    port_meaning(port),
                    port.name(),
                    port.unit(),
                    kind.title()
                ),
                unit: port.unit(),
                role: Role::Input(port),
                start: Some(0.0),
            });
        }
        let names = kind.state_names();
        for (i, name) in names.iter().enumerate() {
            let (meaning, unit) = state_meaning(name);
            variables.push(Variable {
                name: name.to_string(),
                description: format!("{meaning} ({unit}), a state; 0 at rest"),
                unit,
                role: Role::State(i),
                start: Some(0.0),
            });
        }
        for (i, name) in names.iter().enumerate() {
            let (meaning, unit) = state_meaning(name);
            variables.push(Variable {
                name: format!("der({name})"),
                description: format!("Time derivative of: {meaning}"),
                unit: derivative_unit(unit),
                role: Role::Derivative(i),
                start: None,
            });
        }
        if params.torsion_bar_torque(&vec![0.0; names.len()]).is_some() {
            variables.push(Variable {
                name: "torsion_bar_torque".into(),
                description: "Torsion bar torque k_tb (theta_sw - theta_ww), what the torque sensor measures (N m, Eqs. 3.1-3.2 / 3.6-3.7)".into(),
                unit: "N m",
                role: Role::Output(DerivedOutput::TorsionBarTorque),
                start: None,
            });
        }
        variables.push(Variable {
            name: "motor_shaft_torque".into(),
            description: "Torque of the motor shaft on the worm, k_ms (theta_em - theta_wg) + c_ms (omega_em - omega_wg) (N m, Eqs. 3.3-3.4 / 3.8-3.9 / 3.11-3.12)".into(),
            unit: "N m",
            role: Role::Output(DerivedOutput::MotorShaftTorque),
            start: None,
        });
        Layout {
            subject: Subject::Model(kind),
            variables,
        }
    }

    /// The variable at `index` (its value reference minus one).
    pub fn get(&self, index: u32) -> Option<&Variable> {
        self.variables.get(index as usize)
    }

    /// The index of the variable called `name`.
    pub fn index_of(&self, name: &str) -> Option<u32> {
        self.variables.iter().position(|v| v.name == name).map(|i| i as u32)
    }
}

/// The solver settings as variables (co-simulation: the stepper of the model or the plant).
pub(crate) fn solver_variables() -> Vec<Variable> {
    let methods: Vec<String> = SOLVER_NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{i} = {n}"))
        .collect();
    let default_method = SOLVER_NAMES.iter().position(|n| *n == DEFAULT_METHOD).unwrap_or(0);
    vec![
        Variable {
            name: "solver.method".into(),
            description: format!(
                "Co-simulation: the stepper of doStep ({}); model exchange: unused (the importer integrates)",
                methods.join(", ")
            ),
            unit: "",
            role: Role::Solver(SolverSetting::Method),
            start: Some(default_method as f64),
        },
        Variable {
            name: "solver.rtol".into(),
            description: "Co-simulation: relative tolerance of dopri5 and rodas4".into(),
            unit: "-",
            role: Role::Solver(SolverSetting::RelativeTolerance),
            start: Some(SolverConfig::DEFAULT_RTOL),
        },
        Variable {
            name: "solver.atol".into(),
            description:
                "Co-simulation: absolute tolerance of dopri5 and rodas4 (SI units of each state: rad, m, rad/s, m/s)"
                    .into(),
            unit: "-",
            role: Role::Solver(SolverSetting::AbsoluteTolerance),
            start: Some(SolverConfig::DEFAULT_ATOL),
        },
        Variable {
            name: "solver.rk4_step".into(),
            description: "Co-simulation: the fixed step of rk4 (s); doStep cuts it at the communication points".into(),
            unit: "s",
            role: Role::Solver(SolverSetting::Rk4Step),
            start: Some(SolverConfig::DEFAULT_DT),
        },
    ]
}

fn port_meaning(port: Port) -> &'static str {
    match port {
        Port::MotorTorque => "Motor driving torque",
        Port::DriverTorque => "Driver's torque on the steering wheel",
        Port::RackForce => "Rack force on the tie rods",
        Port::SteeringWheelTarget => "Target steering wheel angle of an angle-driven driver",
        Port::HwaMotorTorque => "HWA motor driving torque",
        Port::RwaMotorTorque => "RWA motor driving torque",
        Port::DriverRelease => "How far the driver has let go of the steering wheel (0 holds it, 1 hands off)",
    }
}

/// The meaning and SI unit of a state variable of the three models.
pub fn state_meaning(name: &str) -> (&'static str, &'static str) {
    match name {
        "theta_sw" => ("Steering wheel angle", "rad"),
        "theta_ww" => ("Column (worm wheel) angle", "rad"),
        "theta_wg" => ("Worm angle", "rad"),
        "theta_em" => ("Motor rotor angle", "rad"),
        "x_r" => ("Rack position", "m"),
        "omega_sw" => ("Steering wheel angular velocity", "rad/s"),
        "omega_ww" => ("Column (worm wheel) angular velocity", "rad/s"),
        "omega_wg" => ("Worm angular velocity", "rad/s"),
        "omega_em" => ("Motor rotor angular velocity", "rad/s"),
        "v_r" => ("Rack velocity", "m/s"),
        _ => ("State variable", ""),
    }
}

fn derivative_unit(unit: &str) -> &'static str {
    match unit {
        "rad" => "rad/s",
        "m" => "m/s",
        "rad/s" => "rad/s^2",
        "m/s" => "m/s^2",
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_state_has_a_meaning_and_a_unit() {
        for kind in SystemKind::ALL {
            for name in kind.state_names() {
                let (_, unit) = state_meaning(name);
                assert!(!unit.is_empty(), "{kind}: state {name} has no unit");
                assert!(!derivative_unit(unit).is_empty(), "{kind}: der({name}) has no unit");
            }
        }
    }

    #[test]
    fn names_are_unique_and_parameters_carry_the_schema_default() {
        for kind in SystemKind::ALL {
            let layout = Layout::of(Subject::Model(kind));
            let mut names: Vec<_> = layout.variables.iter().map(|v| v.name.as_str()).collect();
            names.sort_unstable();
            let n = names.len();
            names.dedup();
            assert_eq!(names.len(), n, "{kind}: duplicate variable names");
            let params = SystemParams::defaults(kind);
            for v in &layout.variables {
                if let Role::Parameter { section, field } = v.role {
                    assert_eq!(v.start, params.get(section, field.key), "{}", v.name);
                    assert_eq!(v.unit, field.unit, "{}", v.name);
                }
            }
        }
    }

    #[test]
    fn the_ports_are_the_models_own() {
        let inputs = |kind| -> Vec<String> {
            Layout::of(Subject::Model(kind))
                .variables
                .iter()
                .filter(|v| matches!(v.role, Role::Input(_)))
                .map(|v| v.name.clone())
                .collect()
        };
        assert_eq!(inputs(SystemKind::Eps), ["T_em", "T_dr", "F_r"]);
        assert_eq!(inputs(SystemKind::Hwa), ["T_em", "T_dr"]);
        assert_eq!(inputs(SystemKind::Rwa), ["T_em", "F_r"]);
    }
}
