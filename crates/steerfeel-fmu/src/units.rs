//! The units of the FMU's variables as FMI `<Unit>` definitions: each unit string of
//! steerfeel's schema (`kg m^2`, `N m s/rad`, `deg`, ...) with its exponents of the SI base units
//! (and of `rad`, which FMI counts as a base unit) and, for `deg`, its factor to radians.

/// One unit: its name as steerfeel's schema writes it and its FMI `<BaseUnit>` exponents.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDefinition {
    /// The name, e.g. `N m/rad`.
    pub name: &'static str,
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of rad.
    pub rad: i32,
    /// Value in base units of 1 of this unit (1 but for `deg`).
    pub factor: f64,
}

const fn unit(name: &'static str, kg: i32, m: i32, s: i32, rad: i32) -> UnitDefinition {
    UnitDefinition {
        name,
        kg,
        m,
        s,
        rad,
        factor: 1.0,
    }
}

/// Every unit the FMUs use. `N` is kg m s^-2.
pub const UNITS: &[UnitDefinition] = &[
    unit("-", 0, 0, 0, 0),
    unit("s", 0, 0, 1, 0),
    unit("m", 0, 1, 0, 0),
    unit("kg", 1, 0, 0, 0),
    unit("rad", 0, 0, 0, 1),
    UnitDefinition {
        factor: core::f64::consts::PI / 180.0,
        ..unit("deg", 0, 0, 0, 1)
    },
    unit("N", 1, 1, -2, 0),
    unit("N m", 1, 2, -2, 0),
    unit("kg m^2", 1, 2, 0, 0),
    unit("N m/rad", 1, 2, -2, -1),
    unit("N m s/rad", 1, 2, -1, -1),
    unit("N/m", 1, 0, -2, 0),
    unit("N s/m", 1, 0, -1, 0),
    unit("s/m", 0, -1, 1, 0),
    unit("m/rad", 0, 1, 0, -1),
    unit("m/s", 0, 1, -1, 0),
    unit("m/s^2", 0, 1, -2, 0),
    unit("rad/s", 0, 0, -1, 1),
    unit("rad/s^2", 0, 0, -2, 1),
    // The SBW car's (its car file's keys).
    unit("1/m", 0, -1, 0, 0),
    unit("1/s", 0, 0, -1, 0),
    unit("N/rad", 1, 1, -2, -1),
    unit("N m/m", 1, 1, -2, 0),
    unit("N m s/m", 1, 1, -1, 0),
    // A count of controller periods (the bus latency): a number, no base unit.
    unit("periods", 0, 0, 0, 0),
];

/// The definition of the unit called `name`.
pub fn unit_definition(name: &str) -> Option<&'static UnitDefinition> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Layout;
    use crate::Subject;

    #[test]
    fn every_variable_unit_is_defined() {
        for kind in Subject::ALL {
            for v in &Layout::of(kind).variables {
                assert!(
                    v.unit.is_empty() || unit_definition(v.unit).is_some(),
                    "{kind}: {} has unit {:?}, which has no definition",
                    v.name,
                    v.unit
                );
            }
        }
    }

    #[test]
    fn compound_units_are_products_of_their_parts() {
        // N m/rad = N * m / rad; N m s/rad = (N m/rad) * s; N s/m = N * s / m.
        let n = unit_definition("N").unwrap();
        let nm_rad = unit_definition("N m/rad").unwrap();
        assert_eq!((nm_rad.kg, nm_rad.m, nm_rad.s, nm_rad.rad), (n.kg, n.m + 1, n.s, -1));
        let nms_rad = unit_definition("N m s/rad").unwrap();
        assert_eq!(
            (nms_rad.kg, nms_rad.m, nms_rad.s, nms_rad.rad),
            (1, 2, nm_rad.s + 1, -1)
        );
        let ns_m = unit_definition("N s/m").unwrap();
        assert_eq!((ns_m.kg, ns_m.m, ns_m.s), (n.kg, n.m - 1, n.s + 1));
        let mut names: Vec<_> = UNITS.iter().map(|u| u.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), UNITS.len(), "a unit is defined twice");
    }
}
