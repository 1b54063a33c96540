//! The parameter set of one FMU: the model's own parameter struct from steerfeel-core, its TOML
//! sections by name (the FMU parameter `steering_wheel.inertia` is the TOML key
//! `eps.steering_wheel.inertia` of the EPS FMU), the simulator built from it, and the two derived
//! torques the FMU outputs.

use steerfeel_core::{AnySimulator, EpsParams, HwaParams, RwaParams, Section, SolverConfig, SystemKind};

/// The parameters of one of the three models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SystemParams {
    /// The column EPS (Eqs. 3.1 to 3.5).
    Eps(EpsParams),
    /// The SBW hand wheel actuator (Eqs. 3.6 to 3.9).
    Hwa(HwaParams),
    /// The SBW road wheel actuator (Eqs. 3.10 to 3.13).
    Rwa(RwaParams),
}

impl SystemParams {
    /// The schema defaults of `kind`'s model (the paper's parameter set, `params/paper.toml`).
    pub fn defaults(kind: SystemKind) -> Self {
        match kind {
            SystemKind::Eps => Self::Eps(EpsParams::default()),
            SystemKind::Hwa => Self::Hwa(HwaParams::default()),
            SystemKind::Rwa => Self::Rwa(RwaParams::default()),
        }
    }

    /// Which model these parameters are for.
    pub fn kind(&self) -> SystemKind {
        match self {
            Self::Eps(_) => SystemKind::Eps,
            Self::Hwa(_) => SystemKind::Hwa,
            Self::Rwa(_) => SystemKind::Rwa,
        }
    }

    /// The model's TOML sections with their names, in file order: the tables steerfeel-core
    /// declares for the model's struct ([`EpsParams::TABLES`], ...), so a section added there is
    /// an FMU parameter here too.
    pub fn sections(&self) -> Vec<(&'static str, &dyn Section)> {
        match self {
            Self::Eps(p) => p.sections().to_vec(),
            Self::Hwa(p) => p.sections().to_vec(),
            Self::Rwa(p) => p.sections().to_vec(),
        }
    }

    /// The section called `name`, mutably.
    pub fn section_mut(&mut self, name: &str) -> Option<&mut dyn Section> {
        match self {
            Self::Eps(p) => p.section_mut(name),
            Self::Hwa(p) => p.section_mut(name),
            Self::Rwa(p) => p.section_mut(name),
        }
    }

    /// The value of `section.key`, if the model has it.
    pub fn get(&self, section: &str, key: &str) -> Option<f64> {
        self.sections()
            .into_iter()
            .find(|(name, _)| *name == section)
            .and_then(|(_, s)| s.get(key))
    }

    /// The model with these parameters at rest at t = 0, stepped by `solver`.
    pub fn simulator(&self, solver: SolverConfig) -> AnySimulator {
        let (eps, hwa, rwa) = (EpsParams::default(), HwaParams::default(), RwaParams::default());
        match self {
            Self::Eps(p) => AnySimulator::new(SystemKind::Eps, p, &hwa, &rwa, solver),
            Self::Hwa(p) => AnySimulator::new(SystemKind::Hwa, &eps, p, &rwa, solver),
            Self::Rwa(p) => AnySimulator::new(SystemKind::Rwa, &eps, &hwa, p, solver),
        }
    }

    /// The torsion bar torque `k_tb (theta_sw - theta_ww)` [N m] at state `x` (the torsion term
    /// of Eqs. 3.1-3.2 / 3.6-3.7: what the torque sensor of an EPS measures); `None` for the RWA,
    /// which has no steering wheel.
    pub fn torsion_bar_torque(&self, x: &[f64]) -> Option<f64> {
        // EPS and HWA states both start theta_sw, theta_ww (Eps::STATE_NAMES, Hwa::STATE_NAMES).
        let k_tb = match self {
            Self::Eps(p) => p.torsion_bar.stiffness,
            Self::Hwa(p) => p.torsion_bar.stiffness,
            Self::Rwa(_) => return None,
        };
        Some(k_tb * (x[0] - x[1]))
    }

    /// The torque of the motor shaft on the worm, `k_ms (theta_em - theta_wg) + c_ms (omega_em -
    /// omega_wg)` [N m] at state `x`: the shaft term of Eqs. 3.3-3.4 (3.8-3.9, 3.11-3.12), the
    /// part of the motor torque that reaches the worm drive.
    pub fn motor_shaft_torque(&self, x: &[f64]) -> f64 {
        let (motor, names) = match self {
            Self::Eps(p) => (p.motor, SystemKind::Eps.state_names()),
            Self::Hwa(p) => (p.motor, SystemKind::Hwa.state_names()),
            Self::Rwa(p) => (p.motor, SystemKind::Rwa.state_names()),
        };
        let at = |name: &str| names.iter().position(|n| *n == name).map_or(0.0, |i| x[i]);
        motor.shaft_stiffness * (at("theta_em") - at("theta_wg"))
            + motor.shaft_damping * (at("omega_em") - at("omega_wg"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use steerfeel_core::{Eps, Hwa};

    #[test]
    fn state_layouts_are_the_ones_the_torques_assume() {
        assert_eq!(&Eps::STATE_NAMES[..2], ["theta_sw", "theta_ww"]);
        assert_eq!(&Hwa::STATE_NAMES[..2], ["theta_sw", "theta_ww"]);
        for kind in SystemKind::ALL {
            for name in ["theta_em", "theta_wg", "omega_em", "omega_wg"] {
                assert!(kind.state_names().contains(&name), "{kind} has no {name}");
            }
        }
    }

    #[test]
    fn the_derived_torques_are_the_shaft_and_torsion_terms() {
        // theta_sw = 0.02, theta_ww = 0.01: k_tb * 0.01; motor 0.3 rad ahead of the worm at 2
        // rad/s relative: k_ms * 0.3 + c_ms * 2.
        let p = SystemParams::defaults(SystemKind::Eps);
        let mut x = [0.0; 10];
        x[0] = 0.02;
        x[1] = 0.01;
        x[3] = 0.3; // theta_em
        x[8] = 2.0; // omega_em
        let m = EpsParams::default().motor;
        assert_eq!(p.torsion_bar_torque(&x), Some(121.7 * (0.02 - 0.01)));
        assert_eq!(
            p.motor_shaft_torque(&x),
            m.shaft_stiffness * 0.3 + m.shaft_damping * 2.0
        );
        assert_eq!(
            SystemParams::defaults(SystemKind::Rwa).torsion_bar_torque(&[0.0; 8]),
            None
        );
    }

    #[test]
    fn every_section_is_reachable_by_name() {
        for kind in SystemKind::ALL {
            let mut p = SystemParams::defaults(kind);
            let names: Vec<_> = p.sections().iter().map(|(n, _)| *n).collect();
            for name in names {
                assert!(p.section_mut(name).is_some(), "{kind}: {name}");
            }
            assert!(p.section_mut("excitation").is_none());
        }
    }
}
