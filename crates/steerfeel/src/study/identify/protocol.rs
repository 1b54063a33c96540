//! The bench protocol of `identify --protocol`: one short motor torque table that makes an HWA's
//! (or an EPS's) parameters identifiable, and the synthetic bench that runs a known set under a
//! table with a bench's sensor noise (the tests, the coverage study and the README's walk).
//!
//! The table, sampled at the bench's rate (1 kHz), within the motor's torque limit `T`:
//!
//! - **steps** (0 to 3 s): doublets `+-0.2 T` for 0.3 s and `+-0.4 T` for 0.15 s, each followed
//!   by rest (a doublet's net impulse is zero, so the free body comes back to rest). Each edge is a jump of acceleration (the inertias, the torsion bar's ringing); the
//!   held torque builds velocity against the dampings, and the rest after it is a free decay
//!   (damping over inertia).
//! - **chirp** (3 to 8 s): `0.3 T sin(phase)` with the frequency swept logarithmically from
//!   1 Hz to 40 Hz (faded in and out over its first and last 0.5 s, so it leaves no net
//!   impulse), through the torsion bar's mode (near 9 Hz for the paper's set,
//!   `sqrt(k_tb / J_sw)`): the steering wheel against the column, `k_tb` and `J_sw` apart,
//!   and the balance of inertia and damping over frequency.
//! - **pulse** (8 to 10 s): the paper's pulse (Eq. 4.5), `min(T_max, T)` for `tau`, then the free
//!   decay: the response the scaling experiment sees, where s* is decided.
//!
//! The motor shaft's mode (`sqrt(k_ms / J_wg)`, near 850 Hz) lies above the 500 Hz a 1 kHz log
//! resolves: `k_ms`, `c_ms` and `J_wg` are seen only through their small low-frequency effects,
//! and their intervals say so.

use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use steerfeel_core::{SystemKind, Tolerances};

use super::data::{BenchLog, Measured, Output, TORSION_BAR_TORQUE};
use super::normal_draw;
use super::sensitivity::evaluate;
use crate::error::{Error, Result};
use crate::input::{Inputs, Signal, Table};
use crate::io::{NumberText, Parameters};

/// The protocol's settings. Defaults in brackets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProtocolConfig {
    /// The motor's torque limit `T` [N m] [the set's T_max, `excitation.reference_amplitude`].
    pub torque_limit: f64,
    /// The bench's sample interval [s] [1e-3].
    pub sample_interval: f64,
    /// The chirp's first and last frequency [Hz] [1, 40].
    pub chirp: [f64; 2],
}

impl ProtocolConfig {
    /// The defaults for the parameter set `params` (its T_max as the torque limit).
    pub fn for_params(params: &Parameters) -> Self {
        Self {
            torque_limit: params.excitation().reference_amplitude,
            sample_interval: 1e-3,
            chirp: [1.0, 40.0],
        }
    }

    fn validate(&self) -> Result<()> {
        let [f0, f1] = self.chirp;
        // (setting, value, whether it is good, what is expected)
        let checks = [
            (
                "torque_limit",
                self.torque_limit,
                self.torque_limit.is_finite() && self.torque_limit > 0.0,
                "a torque > 0 N m",
            ),
            (
                "sample",
                self.sample_interval,
                self.sample_interval.is_finite() && self.sample_interval > 0.0 && self.sample_interval <= 0.01,
                "an interval in (0, 0.01] s",
            ),
            (
                "chirp",
                f1,
                f0 > 0.0 && f1 > f0 && f1.is_finite() && f1 * self.sample_interval < 0.25,
                "0 < first < last frequency, the last below a quarter of the sample rate",
            ),
        ];
        match checks.iter().find(|c| !c.2) {
            Some(&(name, value, _, expected)) => Err(Error::InvalidSetting {
                name: name.into(),
                value: value.to_string(),
                expected: expected.into(),
            }),
            None => Ok(()),
        }
    }
}

/// One part of the protocol: its time span and what it excites.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProtocolPart {
    /// `steps`, `chirp` or `pulse`.
    pub name: &'static str,
    /// Start [s].
    pub start: f64,
    /// End [s].
    pub end: f64,
    /// What it excites, in a sentence.
    pub excites: &'static str,
}

/// The protocol's three parts (the module documentation).
pub const PARTS: [ProtocolPart; 3] = [
    ProtocolPart {
        name: "steps",
        start: 0.0,
        end: 3.0,
        excites: "inertias (each edge), dampings (the held torque and the free decay after it)",
    },
    ProtocolPart {
        name: "chirp",
        start: 3.0,
        end: 8.0,
        excites: "the torsion bar's mode (k_tb against J_sw) and inertia against damping over 1-40 Hz",
    },
    ProtocolPart {
        name: "pulse",
        start: 8.0,
        end: 10.0,
        excites: "the paper's pulse and free decay: the response the scaling experiment (s*) sees",
    },
];

/// The motor torque of the protocol at `t` [N m], for the limit `limit`, the paper's pulse
/// `pulse` (amplitude, duration) and the chirp's band.
fn torque(t: f64, limit: f64, pulse: (f64, f64), chirp: [f64; 2]) -> f64 {
    // steps: (start, duration, amplitude) of each half of the doublets
    const DOUBLETS: [(f64, f64, f64); 4] = [(0.2, 0.3, 0.2), (0.5, 0.3, -0.2), (1.6, 0.15, 0.4), (1.75, 0.15, -0.4)];
    const FADE: f64 = 0.5;
    if t < PARTS[0].end {
        return DOUBLETS
            .iter()
            .find(|(s, d, _)| t >= *s && t < s + d)
            .map_or(0.0, |(_, _, a)| a * limit);
    }
    if t < PARTS[1].end {
        let (tau, span) = (t - PARTS[1].start, PARTS[1].end - PARTS[1].start - 0.5);
        if tau >= span {
            return 0.0;
        }
        let [f0, f1] = chirp;
        let k = (f1 / f0).ln() / span;
        let phase = 2.0 * std::f64::consts::PI * f0 * ((k * tau).exp() - 1.0) / k;
        let fade = (tau / FADE).min((span - tau) / FADE).min(1.0);
        return 0.3 * limit * fade * phase.sin();
    }
    let tau = t - PARTS[2].start;
    if (0.0..pulse.1).contains(&tau) {
        pulse.0.min(limit)
    } else {
        0.0
    }
}

/// The bench protocol's motor torque table for `params` (its pulse) under `config`: rows every
/// `sample_interval` from 0 to 10 s, every value within `[-torque_limit, torque_limit]`.
pub fn bench_protocol(params: &Parameters, config: &ProtocolConfig) -> Result<Table> {
    config.validate()?;
    let e = params.excitation();
    let pulse = (e.reference_amplitude, e.duration);
    let n = (PARTS[2].end / config.sample_interval).round() as usize;
    let times: Vec<f64> = (0..=n).map(|k| k as f64 * config.sample_interval).collect();
    let values = times
        .iter()
        .map(|&t| torque(t, config.torque_limit, pulse, config.chirp))
        .collect();
    Table::new(times, values, "bench protocol")
}

/// The protocol table as CSV: `t,T_em`, numbers in shortest round-trip form.
pub fn protocol_csv(table: &Table) -> String {
    let mut out = String::from("t,T_em\n");
    let mut number = NumberText::new();
    for (t, v) in table.times().iter().zip(table.values()) {
        out.push_str(number.format(*t));
        out.push(',');
        out.push_str(number.format(*v));
        out.push('\n');
    }
    out
}

/// A bench's sensors: each measured column with its noise level (standard deviation, in the
/// column's unit).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchNoise(pub Vec<(String, f64)>);

impl BenchNoise {
    /// The sensors of a steering bench of `kind`: the steering wheel angle `theta_sw` (1 mrad),
    /// the motor encoder `theta_em` (0.2 mrad) and the torsion bar torque (0.02 N m); the RWA's
    /// motor encoder and rack position `x_r` (10 um).
    pub fn bench(kind: SystemKind) -> Self {
        let columns: &[(&str, f64)] = match kind {
            SystemKind::Rwa => &[("theta_em", 2e-4), ("x_r", 1e-5)],
            _ => &[("theta_sw", 1e-3), ("theta_em", 2e-4), (TORSION_BAR_TORQUE, 0.02)],
        };
        Self(columns.iter().map(|&(c, s)| (c.to_string(), s)).collect())
    }
}

/// A synthetic bench log: the model of `kind` built from `params` run from rest under `inputs`,
/// at `times` (strictly increasing), its outputs of `noise`'s columns
/// with Gaussian noise of their levels added (Xoshiro256++ seeded by `seed`; a level of 0 gives
/// the model's values exactly), Dopri5 at `tolerances` ([`BENCH_TOLERANCES`] for a log that
/// stands for a real bench's, whose numbers have no integration error).
pub fn simulate_bench(
    kind: SystemKind,
    params: &Parameters,
    inputs: &Inputs,
    times: &[f64],
    noise: &BenchNoise,
    seed: u64,
    tolerances: Tolerances,
) -> Result<BenchLog> {
    let mut measured = Vec::new();
    for (name, sigma) in &noise.0 {
        let output = Output::of(kind, name).ok_or_else(|| Error::InvalidSetting {
            name: "noise column".into(),
            value: name.clone(),
            expected: format!("an output of the {} ({})", kind, Output::names(kind).join(", ")),
        })?;
        if !(sigma.is_finite() && *sigma >= 0.0) {
            return Err(Error::InvalidSetting {
                name: format!("noise.{name}"),
                value: sigma.to_string(),
                expected: "a noise level >= 0".into(),
            });
        }
        measured.push(Measured {
            name: name.clone(),
            output,
            values: vec![0.0; times.len()],
        });
    }
    let mut log = BenchLog {
        source: "synthetic bench".into(),
        kind,
        times: times.to_vec(),
        inputs: inputs.clone(),
        measured,
    };
    if log.times.len() < 2 || log.times.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::InvalidSetting {
            name: "times".into(),
            value: format!("{} times", log.times.len()),
            expected: "at least 2 strictly increasing times".into(),
        });
    }
    let eval = evaluate(kind, params, &[], std::slice::from_ref(&log), tolerances)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    for (c, m) in log.measured.iter_mut().enumerate() {
        let sigma = noise.0[c].1;
        for (v, y) in m.values.iter_mut().zip(&eval.predicted[0][c]) {
            *v = y + sigma * normal_draw(&mut rng);
        }
    }
    Ok(log)
}

/// The tolerances of a synthetic bench: a hundred times tighter than `identify`'s default, so
/// the log's own integration error is far below the fit's and the sensors' noise.
pub const BENCH_TOLERANCES: Tolerances = Tolerances {
    rtol: 1e-10,
    atol: 1e-12,
};

/// The protocol `table` as the motor torque input, with the rest zero.
pub fn protocol_inputs(table: &Table) -> Inputs {
    Inputs::motor(Signal::Table(table.clone()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_protocol_stays_within_the_torque_limit_and_has_each_part() {
        let p = Parameters::embedded();
        let config = ProtocolConfig {
            torque_limit: 3.0,
            ..ProtocolConfig::for_params(&p)
        };
        let table = bench_protocol(&p, &config).unwrap();
        assert_eq!(table.times().len(), 10_001);
        assert!(table.values().iter().all(|v| v.abs() <= 3.0));
        let at = |t: f64| table.value(t);
        assert!((at(0.3) - 0.6).abs() < 1e-12, "steps");
        assert!(at(8.05) == 3.0 && at(8.2) == 0.0, "the pulse at the limit, then rest");
        let chirp_peak = table.values()[3000..8000].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!((chirp_peak - 0.9).abs() < 0.01, "{chirp_peak}");
    }
}
