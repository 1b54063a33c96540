//! The design of a scaling study: which parameter sets are evaluated. One-at-a-time sweeps
//! ([`Design::sweep`]: each factor over its range, log-spaced, the others at the base value),
//! Saltelli's design for Sobol' indices ([`Design::saltelli`]: Owen-scrambled Sobol' points
//! from the `sobol_burley` crate, mapped log-uniformly to each factor's range), or points given
//! by the caller ([`Design::given`]).
//!
//! A Saltelli design of N base samples over k factors has N (k + 2) points in SALib's order
//! (`SALib.sample.sobol.sample(..., calc_second_order=False)`): for each base sample j, the row
//! A_j, then AB_j^(1) to AB_j^(k) (A_j with factor i taken from B_j), then B_j. A_j is the first
//! k dimensions of the j-th point of a 2k-dimensional Sobol' sequence, B_j the last k.

use crate::error::{Error, Result};
use crate::io::Parameters;
use crate::run::RunLimits;

use super::ratios::Factor;

/// The range a factor is studied over: `[lower, upper]`, `0 < lower < upper`, in the factor's
/// own terms (a ratio, or a multiple of the base value). Points are spread over it on a log scale.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound (> 0).
    pub lower: f64,
    /// Upper bound (> lower).
    pub upper: f64,
}

impl Default for Range {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl Range {
    /// The default range, [0.25, 4]: a quarter to four times.
    pub const DEFAULT: Range = Range {
        lower: 0.25,
        upper: 4.0,
    };

    /// A checked range.
    pub fn new(lower: f64, upper: f64) -> Result<Self> {
        let r = Self { lower, upper };
        r.validate()?;
        Ok(r)
    }

    /// Checks `0 < lower < upper`, both finite.
    pub fn validate(&self) -> Result<()> {
        let bad = |expected: &str| {
            Err(Error::InvalidSetting {
                name: "range".into(),
                value: format!("{},{}", crate::number_text(self.lower), crate::number_text(self.upper)),
                expected: expected.into(),
            })
        };
        if !(self.lower.is_finite() && self.upper.is_finite()) {
            return bad("two finite bounds LOWER,UPPER");
        }
        if self.lower <= 0.0 {
            return bad("bounds > 0 (the factors are ratios and multiples, spread on a log scale)");
        }
        if self.upper <= self.lower {
            return bad("LOWER < UPPER (the range is empty or inverted)");
        }
        Ok(())
    }

    /// The value at the fraction `u` of the range on a log scale: `lower (upper / lower)^u`.
    pub fn at_log_fraction(&self, u: f64) -> f64 {
        if u == 0.0 {
            self.lower
        } else if u == 1.0 {
            self.upper
        } else {
            self.lower * (self.upper / self.lower).powf(u)
        }
    }

    /// `points` values log-spaced from `lower` to `upper` (both included); when 1 (the base
    /// value of a factor on the default set) lies inside the range, it is one of them: a value
    /// within 1e-9 of 1 is set to exactly 1, and if none is, 1 is added (so there is one more).
    pub fn log_spaced(&self, points: usize) -> Result<Vec<f64>> {
        self.validate()?;
        if points < 2 {
            return Err(Error::InvalidSetting {
                name: "points".into(),
                value: points.to_string(),
                expected: "at least 2 points per factor".into(),
            });
        }
        let mut values: Vec<f64> = (0..points)
            .map(|i| self.at_log_fraction(i as f64 / (points - 1) as f64))
            .collect();
        if self.lower <= 1.0 && 1.0 <= self.upper {
            match values.iter_mut().find(|v| (**v - 1.0).abs() <= 1e-9) {
                Some(v) => *v = 1.0,
                None => {
                    let at = values.partition_point(|&v| v < 1.0);
                    values.insert(at, 1.0);
                }
            }
        }
        Ok(values)
    }
}

/// Where a point sits in its design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// A point of the sweep of the factor at this position in [`Design::factors`].
    Sweep(usize),
    /// Row A_j of a Saltelli design.
    A,
    /// Row AB_j^(i): A_j with the factor at position `i` from B_j.
    AB(usize),
    /// Row B_j of a Saltelli design.
    B,
    /// A point given by the caller.
    Given,
}

impl Block {
    /// The block's label, as the study's CSV writes it: the swept factor's symbol, `A`, `B`,
    /// `AB_<symbol>` or `given`.
    pub fn label(self, factors: &[Factor]) -> String {
        let name = |i: usize| factors.get(i).map_or("?", |f| f.symbol());
        match self {
            Block::Sweep(i) => name(i).to_string(),
            Block::A => "A".into(),
            Block::AB(i) => format!("AB_{}", name(i)),
            Block::B => "B".into(),
            Block::Given => "given".into(),
        }
    }

    /// The block a [`Block::label`] names in a design of `kind` over `factors`.
    pub fn parse(label: &str, kind: &DesignKind, factors: &[Factor]) -> Option<Block> {
        let position = |symbol: &str| factors.iter().position(|f| f.symbol() == symbol);
        match kind {
            DesignKind::Sweep { .. } => position(label).map(Block::Sweep),
            DesignKind::Saltelli { .. } => match label {
                "A" => Some(Block::A),
                "B" => Some(Block::B),
                _ => label.strip_prefix("AB_").and_then(position).map(Block::AB),
            },
            DesignKind::Given => (label == "given").then_some(Block::Given),
        }
    }
}

/// One point of a design: the value of every factor of the design.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignPoint {
    /// Its position in the design (0-based), the row order of every output.
    pub index: usize,
    /// Where it sits in the design.
    pub block: Block,
    /// The value of each factor, in the order of [`Design::factors`].
    pub values: Vec<f64>,
}

/// What kind of design, with the settings that rebuild it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignKind {
    /// One-at-a-time sweeps of `points` values per factor (see [`Range::log_spaced`]).
    Sweep {
        /// Values per factor asked for.
        points: usize,
    },
    /// Saltelli's design of `samples` base samples with the Sobol' sequence's `seed`.
    Saltelli {
        /// Base samples N (the design has N (k + 2) points).
        samples: usize,
        /// The seed of the Owen scrambling (`sobol_burley`'s seed).
        seed: u32,
    },
    /// Points given by the caller.
    Given,
}

/// A study design: its factors with their ranges and base values, and its points in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// What kind of design.
    pub kind: DesignKind,
    /// The factors, in column order.
    pub factors: Vec<Factor>,
    /// Each factor's range (for a given design: the smallest range holding its values).
    pub ranges: Vec<Range>,
    /// Each factor's value in the base parameter set ([`Factor::base_value`]).
    pub base_values: Vec<f64>,
    /// The points, in design order.
    pub points: Vec<DesignPoint>,
}

/// Most base samples of a Saltelli design (the `sobol_burley` sequence's length).
pub const MAX_SAMPLES: usize = 1 << 16;

/// Checks a list of factors: not empty, each once.
fn check_factors(factors: &[Factor]) -> Result<()> {
    if factors.is_empty() {
        return Err(Error::InvalidSetting {
            name: "factors".into(),
            value: String::new(),
            expected: "at least one factor".into(),
        });
    }
    for (i, f) in factors.iter().enumerate() {
        if factors[..i].contains(f) {
            return Err(Error::InvalidSetting {
                name: "factors".into(),
                value: factors.iter().map(|f| f.symbol()).collect::<Vec<_>>().join(","),
                expected: format!("each factor once ({} is given twice)", f.symbol()),
            });
        }
    }
    Ok(())
}

/// The unit-cube points of Saltelli's design of `samples` base samples in `dimensions`
/// dimensions, in SALib's order (see the module docs): `samples (dimensions + 2)` rows, each in
/// [0, 1)^dimensions. Deterministic in `seed`.
pub fn saltelli_unit_points(dimensions: usize, samples: usize, seed: u32) -> Result<Vec<Vec<f64>>> {
    if dimensions == 0 || 2 * dimensions > sobol_burley::NUM_DIMENSIONS as usize {
        return Err(Error::InvalidSetting {
            name: "factors".into(),
            value: dimensions.to_string(),
            expected: format!("1 to {} factors", sobol_burley::NUM_DIMENSIONS / 2),
        });
    }
    if !(2..=MAX_SAMPLES).contains(&samples) {
        return Err(Error::InvalidSetting {
            name: "samples".into(),
            value: samples.to_string(),
            expected: format!("2 to {MAX_SAMPLES} base samples"),
        });
    }
    let mut rows = Vec::with_capacity(samples * (dimensions + 2));
    for j in 0..samples {
        let point = |d: usize| f64::from(sobol_burley::sample(j as u32, d as u32, seed));
        let a: Vec<f64> = (0..dimensions).map(point).collect();
        let b: Vec<f64> = (dimensions..2 * dimensions).map(point).collect();
        rows.push(a.clone());
        for i in 0..dimensions {
            let mut ab = a.clone();
            ab[i] = b[i];
            rows.push(ab);
        }
        rows.push(b);
    }
    Ok(rows)
}

impl Design {
    fn base_values(base: &Parameters, factors: &[Factor]) -> Result<Vec<f64>> {
        factors.iter().map(|f| f.base_value(base)).collect()
    }

    fn split(factors: &[(Factor, Range)]) -> Result<(Vec<Factor>, Vec<Range>)> {
        let (f, r): (Vec<Factor>, Vec<Range>) = factors.iter().copied().unzip();
        check_factors(&f)?;
        for range in &r {
            range.validate()?;
        }
        Ok((f, r))
    }

    /// One-at-a-time sweeps: for each factor in turn, the values of [`Range::log_spaced`] over
    /// its range (`points` of them, and 1 if it lies inside and they miss it), every other
    /// factor at its base value.
    /// A sweep larger than [`RunLimits::max_points`] (the default) is refused before any point
    /// is made.
    pub fn sweep(base: &Parameters, factors: &[(Factor, Range)], points: usize) -> Result<Design> {
        let (factors_only, ranges) = Self::split(factors)?;
        RunLimits::default().check_points(
            format!("a sweep of {} factor(s) x {points} values", factors.len()),
            factors.len() as f64 * points as f64,
        )?;
        let base_values = Self::base_values(base, &factors_only)?;
        let mut out = Vec::new();
        for (position, range) in ranges.iter().enumerate() {
            for v in range.log_spaced(points)? {
                let mut values = base_values.clone();
                values[position] = v;
                out.push(DesignPoint {
                    index: out.len(),
                    block: Block::Sweep(position),
                    values,
                });
            }
        }
        Ok(Design {
            kind: DesignKind::Sweep { points },
            factors: factors_only,
            ranges,
            base_values,
            points: out,
        })
    }

    /// Saltelli's design of `samples` base samples ([`saltelli_unit_points`]), each unit
    /// coordinate u mapped log-uniformly to its factor's range, `lower (upper / lower)^u`.
    pub fn saltelli(base: &Parameters, factors: &[(Factor, Range)], samples: usize, seed: u32) -> Result<Design> {
        let (factors_only, ranges) = Self::split(factors)?;
        let base_values = Self::base_values(base, &factors_only)?;
        let k = factors_only.len();
        let unit = saltelli_unit_points(k, samples, seed)?;
        let points = unit
            .into_iter()
            .enumerate()
            .map(|(index, u)| {
                let block = match index % (k + 2) {
                    0 => Block::A,
                    r if r == k + 1 => Block::B,
                    r => Block::AB(r - 1),
                };
                let values = u.iter().zip(&ranges).map(|(&u, r)| r.at_log_fraction(u)).collect();
                DesignPoint { index, block, values }
            })
            .collect();
        Ok(Design {
            kind: DesignKind::Saltelli { samples, seed },
            factors: factors_only,
            ranges,
            base_values,
            points,
        })
    }

    /// A design of the caller's points: `values[i]` holds the value of each factor at point i,
    /// every one finite and > 0. If the points have Saltelli's layout (as SALib samples them),
    /// [`Design::saltelli_samples`] finds it and the indices can be computed.
    pub fn given(base: &Parameters, factors: &[Factor], values: Vec<Vec<f64>>) -> Result<Design> {
        check_factors(factors)?;
        let base_values = Self::base_values(base, factors)?;
        if values.is_empty() {
            return Err(Error::InvalidSetting {
                name: "points".into(),
                value: "0".into(),
                expected: "at least one point".into(),
            });
        }
        let mut ranges: Vec<Range> = factors
            .iter()
            .map(|_| Range {
                lower: f64::INFINITY,
                upper: 0.0,
            })
            .collect();
        for (i, row) in values.iter().enumerate() {
            if row.len() != factors.len() {
                return Err(Error::InvalidSetting {
                    name: format!("point {i}"),
                    value: format!("{} values", row.len()),
                    expected: format!("one value per factor ({})", factors.len()),
                });
            }
            for ((v, f), r) in row.iter().zip(factors).zip(&mut ranges) {
                if !(v.is_finite() && *v > 0.0) {
                    return Err(Error::InvalidSetting {
                        name: format!("point {i}, {}", f.symbol()),
                        value: v.to_string(),
                        expected: "a factor value > 0".into(),
                    });
                }
                r.lower = r.lower.min(*v);
                r.upper = r.upper.max(*v);
            }
        }
        let points = values
            .into_iter()
            .enumerate()
            .map(|(index, values)| DesignPoint {
                index,
                block: Block::Given,
                values,
            })
            .collect();
        Ok(Design {
            kind: DesignKind::Given,
            factors: factors.to_vec(),
            ranges,
            base_values,
            points,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the design has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The number N of base samples if the points have Saltelli's layout: N (k + 2) rows in
    /// groups of A_j, AB_j^(1..k), B_j, each AB_j^(i) equal to A_j but in factor i, where it
    /// equals B_j. Always so for [`Design::saltelli`]; checked for the others.
    pub fn saltelli_samples(&self) -> Option<usize> {
        let k = self.factors.len();
        if let DesignKind::Saltelli { samples, .. } = self.kind {
            return Some(samples);
        }
        if self.points.is_empty() || self.points.len() % (k + 2) != 0 {
            return None;
        }
        let fits = self.points.chunks(k + 2).all(|g| {
            let (a, b) = (&g[0].values, &g[k + 1].values);
            (0..k).all(|i| (0..k).all(|c| g[i + 1].values[c] == if c == i { b[c] } else { a[c] }))
        });
        fits.then_some(self.points.len() / (k + 2))
    }

    /// The parameter set of point `index`: `base` with every factor set to the point's value.
    /// The multiples (EPS side) are applied before the ratios, so a ratio takes the EPS value of
    /// the point (no factor moves an EPS value a ratio is taken of).
    pub fn parameters(&self, base: &Parameters, index: usize) -> Result<Parameters> {
        let point = self.points.get(index).ok_or_else(|| Error::InvalidSetting {
            name: "point".into(),
            value: index.to_string(),
            expected: format!("an index below {}", self.points.len()),
        })?;
        let mut p = base.clone();
        for pass_ratios in [false, true] {
            for (f, &v) in self.factors.iter().zip(&point.values) {
                if f.is_ratio() == pass_ratios {
                    f.apply(&mut p, base, v)?;
                }
            }
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::scaling::ratios::Ratio;

    const J_EM: Factor = Factor::Ratio(Ratio::MotorInertia);
    const K_TB: Factor = Factor::Ratio(Ratio::TorsionBarStiffness);

    #[test]
    fn the_default_sweep_has_nine_log_spaced_points_with_one_in_the_middle() {
        let v = Range::DEFAULT.log_spaced(9).unwrap();
        assert_eq!(v.len(), 9);
        assert_eq!((v[0], v[4], v[8]), (0.25, 1.0, 4.0));
        for w in v.windows(2) {
            assert!((w[1] / w[0] - 2f64.sqrt()).abs() < 1e-12, "{v:?}");
        }
        // An even count misses 1: it is added.
        let v = Range::DEFAULT.log_spaced(2).unwrap();
        assert_eq!(v, vec![0.25, 1.0, 4.0]);
        // A range without 1 keeps its count.
        assert_eq!(
            Range::new(2.0, 8.0).unwrap().log_spaced(3).unwrap(),
            vec![2.0, 4.0, 8.0]
        );
    }

    #[test]
    fn bad_ranges_and_counts_are_refused() {
        for (lo, hi) in [(1.0, 1.0), (4.0, 0.25), (0.0, 4.0), (-1.0, 4.0), (0.25, f64::INFINITY)] {
            assert!(Range::new(lo, hi).is_err(), "{lo},{hi}");
        }
        assert!(Range::DEFAULT.log_spaced(1).is_err());
        let base = Parameters::embedded();
        assert!(Design::sweep(&base, &[], 9).is_err());
        assert!(Design::sweep(&base, &[(J_EM, Range::DEFAULT), (J_EM, Range::DEFAULT)], 9).is_err());
        assert!(Design::saltelli(&base, &[(J_EM, Range::DEFAULT)], 1, 0).is_err());
        assert!(Design::saltelli(&base, &[(J_EM, Range::DEFAULT)], MAX_SAMPLES + 1, 0).is_err());
    }

    #[test]
    fn a_sweep_moves_one_factor_at_a_time() {
        let base = Parameters::embedded();
        let d = Design::sweep(
            &base,
            &[(J_EM, Range::DEFAULT), (K_TB, Range::new(0.5, 2.0).unwrap())],
            3,
        )
        .unwrap();
        let values: Vec<Vec<f64>> = d.points.iter().map(|p| p.values.clone()).collect();
        assert_eq!(
            values,
            vec![
                vec![0.25, 1.0],
                vec![1.0, 1.0],
                vec![4.0, 1.0],
                vec![1.0, 0.5],
                vec![1.0, 1.0],
                vec![1.0, 2.0]
            ]
        );
        assert_eq!(d.points[4].block, Block::Sweep(1));
        assert!(d.points.iter().enumerate().all(|(i, p)| p.index == i));
        let p = d.parameters(&base, 2).unwrap();
        assert_eq!(p.hwa().motor.inertia, 4.0 * base.eps().motor.inertia);
        assert_eq!(p.hwa().torsion_bar.stiffness, base.hwa().torsion_bar.stiffness);
        assert_eq!(d.parameters(&base, 1).unwrap(), base, "the base point is the base set");
        assert_eq!(Block::parse("k_tb", &d.kind, &d.factors), Some(Block::Sweep(1)));
    }

    #[test]
    fn a_saltelli_design_has_salibs_layout_inside_the_ranges() {
        let base = Parameters::embedded();
        let ranges = [
            (J_EM, Range::DEFAULT),
            (K_TB, Range::new(0.5, 2.0).unwrap()),
            (Factor::RackMass, Range::DEFAULT),
        ];
        let d = Design::saltelli(&base, &ranges, 16, 7).unwrap();
        assert_eq!(d.len(), 16 * 5);
        let blocks: Vec<Block> = d.points[..5].iter().map(|p| p.block).collect();
        assert_eq!(
            blocks,
            vec![Block::A, Block::AB(0), Block::AB(1), Block::AB(2), Block::B]
        );
        for p in &d.points {
            for (v, (_, r)) in p.values.iter().zip(&ranges) {
                assert!(r.lower <= *v && *v < r.upper, "{v} in {r:?}");
            }
        }
        for g in d.points.chunks(5) {
            assert_eq!(g[2].values[0], g[0].values[0]);
            assert_eq!(g[2].values[1], g[4].values[1]);
            assert_eq!(g[2].values[2], g[0].values[2]);
        }
        assert_eq!(d.saltelli_samples(), Some(16));
        // Deterministic in the seed, different across seeds.
        assert_eq!(d, Design::saltelli(&base, &ranges, 16, 7).unwrap());
        assert_ne!(d.points, Design::saltelli(&base, &ranges, 16, 8).unwrap().points);
        // The same points given by hand are recognised as Saltelli's layout.
        let values = d.points.iter().map(|p| p.values.clone()).collect();
        let g = Design::given(&base, &d.factors, values).unwrap();
        assert_eq!(g.saltelli_samples(), Some(16));
        let mut values: Vec<Vec<f64>> = d.points.iter().map(|p| p.values.clone()).collect();
        values[1][1] *= 1.01;
        assert_eq!(
            Design::given(&base, &d.factors, values).unwrap().saltelli_samples(),
            None
        );
    }

    #[test]
    fn the_unit_points_fill_the_cube_evenly() {
        // The A and B columns of a Sobol' design: each quarter of [0, 1) gets N/4 points.
        let rows = saltelli_unit_points(2, 64, 0).unwrap();
        let a: Vec<&Vec<f64>> = rows.iter().step_by(4).collect();
        for d in 0..2 {
            let mut counts = [0; 4];
            for r in &a {
                counts[(r[d] * 4.0) as usize] += 1;
            }
            assert_eq!(counts, [16; 4], "dimension {d}");
        }
    }
}
