//! Sobol' sensitivity indices from the outputs of Saltelli's design: first order by Saltelli
//! et al. (2010), total by Jansen (1999), with bootstrap confidence intervals; pure functions
//! of the model outputs, as SALib's `sobol.analyze(..., calc_second_order=False)` computes them.
//!
//! With f(A)_j, f(B)_j and f(AB^(i))_j the outputs of the N base samples, all centred on the
//! mean of every output of the design, and V the variance (1/2N, no correction) of the 2N
//! values of f(A) and f(B):
//!
//! * first order `S_i = (1/N) sum_j f(B)_j (f(AB^(i))_j - f(A)_j) / V` (Saltelli 2010, Table 2 (b));
//! * total `S_Ti = (1/2N) sum_j (f(A)_j - f(AB^(i))_j)^2 / V` (Jansen; Saltelli 2010, Table 2 (f)).
//!
//! The confidence of each: the estimator on `resamples` bootstrap resamples of the N base
//! samples (each a draw of N sample indices with replacement, the same draw for A, B and every
//! AB^(i), from a seeded SplitMix64: deterministic), as a half-width `z sd` (SALib's `S1_conf`,
//! z the normal quantile of the confidence level) and as the percentile interval.

use crate::error::{Error, Result};
use crate::run::RunLimits;

/// The outputs of Saltelli's design, split by block: `a[j]`, `b[j]` and `ab[i][j]` for base
/// sample j and factor i.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliOutputs {
    /// f(A_j).
    pub a: Vec<f64>,
    /// f(B_j).
    pub b: Vec<f64>,
    /// f(AB_j^(i)), one vector per factor.
    pub ab: Vec<Vec<f64>>,
    /// Base samples left out because one of their k + 2 outputs is missing (a failed point).
    pub dropped: usize,
}

impl SaltelliOutputs {
    /// Splits the outputs of a design of `factors` factors in SALib's order (groups of A_j,
    /// AB_j^(1..k), B_j); a group with a missing output (`None`) is left out whole.
    pub fn from_design_order(factors: usize, outputs: &[Option<f64>]) -> Result<Self> {
        let group = factors + 2;
        if factors == 0 || outputs.is_empty() || outputs.len() % group != 0 {
            return Err(Error::InvalidSetting {
                name: "outputs".into(),
                value: outputs.len().to_string(),
                expected: format!("a multiple of k + 2 = {group} outputs (Saltelli's layout)"),
            });
        }
        let mut out = Self {
            a: Vec::new(),
            b: Vec::new(),
            ab: vec![Vec::new(); factors],
            dropped: 0,
        };
        for g in outputs.chunks(group) {
            let Some(values) = g.iter().copied().collect::<Option<Vec<f64>>>() else {
                out.dropped += 1;
                continue;
            };
            out.a.push(values[0]);
            out.b.push(values[group - 1]);
            for (i, ab) in out.ab.iter_mut().enumerate() {
                ab.push(values[i + 1]);
            }
        }
        Ok(out)
    }

    /// The base samples used.
    pub fn samples(&self) -> usize {
        self.a.len()
    }
}

/// The estimate of one index with its confidence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The estimate on all base samples.
    pub value: f64,
    /// Half-width of the confidence interval, `z sd` of the bootstrap estimates (SALib's `_conf`).
    pub conf: f64,
    /// Lower end of the bootstrap percentile interval.
    pub low: f64,
    /// Upper end of the bootstrap percentile interval.
    pub high: f64,
}

/// The first-order and total index of one factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FactorIndices {
    /// First order, S_i.
    pub first: Estimate,
    /// Total, S_Ti.
    pub total: Estimate,
}

/// How the confidence intervals are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// Bootstrap resamples, at least 2 (fewer give no interval). Default 1000.
    pub resamples: usize,
    /// Confidence level, strictly between 0 and 1. Default 0.95.
    pub confidence: f64,
    /// Seed of the resampling. Default 0.
    pub seed: u64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Self {
            resamples: 1000,
            confidence: 0.95,
            seed: 0,
        }
    }
}

impl Bootstrap {
    /// Checks the bootstrap of `samples` base samples before any work: at least 2 resamples
    /// (fewer give zero-width intervals), a confidence strictly between 0 and 1, and no more
    /// draws than [`RunLimits::max_draws`] (the default).
    pub fn check(&self, samples: usize) -> Result<()> {
        if self.resamples < 2 {
            return Err(Error::InvalidSetting {
                name: "resamples".into(),
                value: self.resamples.to_string(),
                expected: "at least 2 bootstrap resamples (fewer give zero-width intervals)".into(),
            });
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(Error::InvalidSetting {
                name: "confidence".into(),
                value: crate::Num(self.confidence).to_string(),
                expected: "a level strictly between 0 and 1".into(),
            });
        }
        RunLimits::default().check_draws(self.resamples, samples)
    }
}

/// The indices of every factor, and what they were computed from.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndices {
    /// One per factor, in the design's order.
    pub factors: Vec<FactorIndices>,
    /// Base samples used.
    pub samples: usize,
    /// Base samples left out (a failed point among their k + 2).
    pub dropped: usize,
    /// Mean of the outputs used.
    pub mean: f64,
    /// Variance V of the f(A) and f(B) outputs (the indices' denominator).
    pub variance: f64,
    /// The bootstrap settings.
    pub bootstrap: Bootstrap,
}

/// Saltelli's (2010) first-order estimator on centred outputs: `mean(b (ab - a)) / var(a ∪ b)`.
pub fn first_order(a: &[f64], ab: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let v: f64 = a.iter().zip(ab).zip(b).map(|((a, ab), b)| b * (ab - a)).sum::<f64>() / n;
    ratio(v, variance(a, b))
}

/// Jansen's total-order estimator: `mean((a - ab)^2) / 2 / var(a ∪ b)`.
pub fn total_order(a: &[f64], ab: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let v: f64 = a.iter().zip(ab).map(|(a, ab)| (a - ab) * (a - ab)).sum::<f64>() / (2.0 * n);
    ratio(v, variance(a, b))
}

/// `v / var`, 0 for a constant output (as SALib).
fn ratio(v: f64, var: f64) -> f64 {
    if var > f64::EPSILON {
        v / var
    } else {
        0.0
    }
}

/// The population variance of the values of `a` and `b` together.
fn variance(a: &[f64], b: &[f64]) -> f64 {
    let n = (a.len() + b.len()) as f64;
    let mean = a.iter().chain(b).sum::<f64>() / n;
    a.iter().chain(b).map(|x| (x - mean) * (x - mean)).sum::<f64>() / n
}

/// SplitMix64: the seeded generator of the bootstrap draws.
struct SplitMix(u64);

impl SplitMix {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform index below `n` (Lemire's multiply-shift).
    fn below(&mut self, n: usize) -> usize {
        ((u128::from(self.next_u64()) * n as u128) >> 64) as usize
    }
}

/// The standard normal quantile at probability `p` in (0, 1) (Acklam's rational approximation,
/// relative error below 1.2e-9).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The `q`-quantile of sorted values (linear between order statistics, as numpy's default).
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = q * (sorted.len() - 1) as f64;
    let (i, frac) = (h.floor() as usize, h - h.floor());
    match sorted.get(i + 1) {
        Some(next) => sorted[i] + frac * (next - sorted[i]),
        None => sorted[i],
    }
}

/// The sample standard deviation (n - 1).
fn std_dev(values: &[f64]) -> f64 {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt()
}

/// The first-order and total indices of every factor from the outputs of Saltelli's design
/// (see the module docs), with bootstrap confidence intervals. Needs at least two base samples.
pub fn sobol_indices(outputs: &SaltelliOutputs, bootstrap: &Bootstrap) -> Result<SobolIndices> {
    let n = outputs.samples();
    if n < 2 {
        return Err(Error::InvalidSetting {
            name: "samples".into(),
            value: n.to_string(),
            expected: format!(
                "at least 2 complete base samples for the indices ({} left out for failed points)",
                outputs.dropped
            ),
        });
    }
    bootstrap.check(n)?;
    // Centre on the mean of every output used (SALib standardises Y; the scale cancels).
    let all = outputs.a.iter().chain(&outputs.b).chain(outputs.ab.iter().flatten());
    let count = (n * (outputs.ab.len() + 2)) as f64;
    let mean = all.sum::<f64>() / count;
    let centre = |v: &[f64]| v.iter().map(|x| x - mean).collect::<Vec<f64>>();
    let (a, b) = (centre(&outputs.a), centre(&outputs.b));
    let ab: Vec<Vec<f64>> = outputs.ab.iter().map(|v| centre(v)).collect();

    let mut rng = SplitMix(bootstrap.seed);
    let draws: Vec<Vec<usize>> = (0..bootstrap.resamples)
        .map(|_| (0..n).map(|_| rng.below(n)).collect())
        .collect();
    let pick = |v: &[f64], d: &[usize]| d.iter().map(|&j| v[j]).collect::<Vec<f64>>();
    let resampled: Vec<(Vec<f64>, Vec<f64>)> = draws.iter().map(|d| (pick(&a, d), pick(&b, d))).collect();
    let z = normal_quantile(0.5 + bootstrap.confidence / 2.0);
    let (q_lo, q_hi) = ((1.0 - bootstrap.confidence) / 2.0, (1.0 + bootstrap.confidence) / 2.0);
    let estimate = |value: f64, mut replicates: Vec<f64>| {
        if replicates.len() < 2 {
            return Estimate {
                value,
                conf: 0.0,
                low: value,
                high: value,
            };
        }
        let conf = z * std_dev(&replicates);
        replicates.sort_by(f64::total_cmp);
        Estimate {
            value,
            conf,
            low: quantile(&replicates, q_lo),
            high: quantile(&replicates, q_hi),
        }
    };
    let factors = ab
        .iter()
        .map(|ab_i| {
            let mut first = Vec::with_capacity(draws.len());
            let mut total = Vec::with_capacity(draws.len());
            for (d, (ra, rb)) in draws.iter().zip(&resampled) {
                let rab = pick(ab_i, d);
                first.push(first_order(ra, &rab, rb));
                total.push(total_order(ra, &rab, rb));
            }
            FactorIndices {
                first: estimate(first_order(&a, ab_i, &b), first),
                total: estimate(total_order(&a, ab_i, &b), total),
            }
        })
        .collect();
    Ok(SobolIndices {
        factors,
        samples: n,
        dropped: outputs.dropped,
        mean,
        variance: variance(&a, &b),
        bootstrap: *bootstrap,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::scaling::design::saltelli_unit_points;

    /// The Ishigami function, a = 7, b = 0.1, on [-pi, pi]^3.
    fn ishigami(x: &[f64]) -> f64 {
        x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
    }

    /// Its analytic indices: V = a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2, V_1 = (1 + b pi^4/5)^2/2,
    /// V_2 = a^2/8, V_3 = 0, V_13 = b^2 pi^8 (1/18 - 1/50).
    fn ishigami_indices() -> ([f64; 3], [f64; 3]) {
        let (a, b, pi4) = (7.0_f64, 0.1_f64, std::f64::consts::PI.powi(4));
        let v = a * a / 8.0 + b * pi4 / 5.0 + b * b * pi4 * pi4 / 18.0 + 0.5;
        let v1 = (1.0 + b * pi4 / 5.0).powi(2) / 2.0;
        let v2 = a * a / 8.0;
        let v13 = b * b * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0);
        ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
    }

    fn ishigami_outputs(samples: usize, seed: u32) -> SaltelliOutputs {
        let pi = std::f64::consts::PI;
        let y: Vec<Option<f64>> = saltelli_unit_points(3, samples, seed)
            .unwrap()
            .iter()
            .map(|u| Some(ishigami(&u.iter().map(|u| -pi + 2.0 * pi * u).collect::<Vec<_>>())))
            .collect();
        SaltelliOutputs::from_design_order(3, &y).unwrap()
    }

    #[test]
    fn the_analytic_ishigami_indices_are_the_known_ones() {
        let (s1, st) = ishigami_indices();
        let expect = ([0.3139, 0.4424, 0.0], [0.5576, 0.4424, 0.2437]);
        for i in 0..3 {
            assert!((s1[i] - expect.0[i]).abs() < 1e-4 && (st[i] - expect.1[i]).abs() < 1e-4);
        }
    }

    #[test]
    fn ishigami_indices_within_0_02_at_8192_samples_and_inside_their_intervals() {
        // Sobol' points at N = 8192: the estimators' error is about 0.005 here; 0.02 is the
        // stated tolerance. Each 95 % interval must hold the analytic value, and be narrow.
        let (s1, st) = ishigami_indices();
        let r = sobol_indices(&ishigami_outputs(8192, 1), &Bootstrap::default()).unwrap();
        assert_eq!((r.samples, r.dropped), (8192, 0));
        for i in 0..3 {
            let (f, t) = (r.factors[i].first, r.factors[i].total);
            assert!((f.value - s1[i]).abs() < 0.02, "S1[{i}] = {} vs {}", f.value, s1[i]);
            assert!((t.value - st[i]).abs() < 0.02, "ST[{i}] = {} vs {}", t.value, st[i]);
            for (e, exact) in [(f, s1[i]), (t, st[i])] {
                assert!(e.low <= exact && exact <= e.high, "{e:?} holds {exact}");
                assert!(e.conf > 0.0 && e.conf < 0.05, "{e:?}");
                // The normal half-width and the percentile interval agree roughly.
                assert!(((e.high - e.low) / 2.0 - e.conf).abs() < 0.3 * e.conf, "{e:?}");
            }
        }
    }

    #[test]
    fn the_bootstrap_is_deterministic_in_its_seed_and_failed_groups_are_left_out() {
        let out = ishigami_outputs(256, 3);
        let b = Bootstrap {
            resamples: 200,
            ..Bootstrap::default()
        };
        let r1 = sobol_indices(&out, &b).unwrap();
        assert_eq!(r1, sobol_indices(&out, &b).unwrap());
        let other = sobol_indices(&out, &Bootstrap { seed: 9, ..b }).unwrap();
        assert_eq!(r1.factors[0].first.value, other.factors[0].first.value);
        assert_ne!(r1.factors[0].first.conf, other.factors[0].first.conf);

        let mut y: Vec<Option<f64>> = vec![Some(1.0); 2 * 5];
        y[3] = None;
        let split = SaltelliOutputs::from_design_order(3, &y).unwrap();
        assert_eq!((split.samples(), split.dropped), (1, 1));
        assert!(sobol_indices(&split, &b).is_err(), "one sample is too few");
        assert!(SaltelliOutputs::from_design_order(3, &y[..7]).is_err());
    }

    #[test]
    fn the_normal_quantile_is_accurate() {
        for (p, x) in [
            (0.975, 1.959_963_984_540_054),
            (0.5, 0.0),
            (0.95, 1.644_853_626_951_472_2),
            (0.005, -2.575_829_303_548_900_4),
        ] {
            assert!((normal_quantile(p) - x).abs() < 1e-8, "{p}: {}", normal_quantile(p));
        }
    }
}
