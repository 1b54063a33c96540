//! The SBW loop's stability along the whole weave, not only at its centre: the Floquet
//! (monodromy) analysis of the sampled loop linearised about the simulated weave.
//!
//! The weave is periodic (0.2 Hz, `T_w` = 5 s): after its first period the loop runs on a
//! periodic orbit, and a small disturbance `dx` of it evolves by the period maps linearised
//! along that orbit, `dx(k+1) = M_k dx(k)`, `M_k` the closed loop of [`LinearPoint`]'s Jacobian
//! at the k-th controller period and the bus's delay lines ([`super::stability`]). Over one weave
//! period (`N = T_w / T` periods, 5000 at 1 ms) the disturbance is multiplied by the monodromy
//! matrix `Phi = M_{N-1} ... M_1 M_0`; the orbit is stable when every eigenvalue of `Phi` (the
//! Floquet multipliers) lies inside the unit circle (Floquet's theorem for a linear system with
//! periodic coefficients; for the sampled loop, the discrete form: e.g. Bittanti & Colaneri,
//! *Periodic Systems*, 2009, ch. 3). The linearisation at the centre alone freezes the orbit at
//! one instant (the rack's friction sliding there); the monodromy sees the whole period,
//! reversals (the friction stuck, its tanh law at its steepest) and all.
//!
//! Each `M_k` is the period map's Jacobian at the state the simulated loop has at that tick
//! (the car at zero latency, as the centre's analysis), closed through the delay lines of the
//! latency analysed; the Jacobian moves with the latency only where the RWA bridges the frame's
//! age, affinely ([`LinearPoint::latency_slope`]), so one Jacobian and its slope per tick serve
//! every latency: `J_k(L) = J_k(0) + L S_k`.
//!
//! A product of 5000 such matrices is not formed: its entries would over- or underflow and its
//! columns align with the dominant direction long before the end. Instead a few vectors are
//! carried through the maps and re-orthonormalised every [`ORTHONORMALISE_EVERY`] ticks
//! (modified Gram-Schmidt twice: the QR iteration of Lyapunov-exponent computations, Benettin
//! et al. 1980; Dieci & Van Vleck 2002), the R factors accumulated with their scale kept as a
//! logarithm: after [`WARM_UP_PERIODS`] weave periods the vectors span the dominant Floquet
//! subspace, and over one more period `Phi Q_0 = Q_N R` gives the Rayleigh-Ritz matrix
//! `H = Q_0^T Q_N R` whose eigenvalues are the largest multipliers (subspace iteration: Golub &
//! Van Loan, *Matrix Computations*, 4th ed., sec. 7.3.2). The largest modulus `|mu|`
//! is the growth per weave period; `|mu|^(1/N)` its mean per controller period, the figure the
//! centre's spectral radius is compared with.
//!
//! The mode's frequency: the multiplier's angle says it only modulo the weave's frequency, so
//! the Ritz vector of the largest multiplier is carried through the period (its trajectory is
//! the columns' recorded outputs times the accumulated R factors) and the rack force estimate it
//! sends, a real signal, gives the frequency by its zero crossings.

use faer::Mat;
use rayon::prelude::*;
use steerfeel_core::{CarParams, LatencySlope, LinearPoint, PeriodJacobian, SbwPorts, LINEAR_PORTS, LINEAR_STATES};

use crate::error::{Error, Result};
use crate::study::feel::manoeuvre::{AngleTarget, ManoeuvrePlan};
use crate::study::feel::run::{sbw_loop, SbwOptions};
use crate::study::feel::stability::line_delays;
use crate::Parameters;

/// Vectors carried through the maps (the dimension of the subspace iterated): the dominant
/// multiplier, a complex pair, and room for the next modes so the subspace settles in one or
/// two weave periods.
const SUBSPACE: usize = 6;

/// Ticks between re-orthonormalisations: at the fastest growth seen (1.0045 per period, the
/// emulation near 80 ms) the columns grow by under 5 % in 10 ticks, and the spread of growth
/// between them over 10 ticks stays far inside the 16 digits of a double (10 and 25 give the
/// same multipliers to seven digits).
const ORTHONORMALISE_EVERY: usize = 10;

/// Weave periods run before the one measured (the subspace iteration's settling): one is
/// enough, the next modes being far smaller over a whole period; the multipliers after one,
/// two and four (the default car's emulation) and one, three and six (the boost-curve car's
/// scale) agree to seven digits. None is not: the multiplier is then off by orders of magnitude.
const WARM_UP_PERIODS: usize = 1;

/// The port whose signal gives the mode's frequency: the rack force estimate on the bus.
const FREQUENCY_PORT: usize = 1;

/// One tick's period map: its Jacobian at the orbit's latency and the slope with the latency.
#[derive(Debug, Clone)]
struct TickMap {
    j: PeriodJacobian,
    slope: LatencySlope,
}

/// The loop linearised at every controller period of one weave period of the steady part.
#[derive(Debug, Clone)]
pub struct Orbit {
    /// The latency of the orbit and its Jacobians [periods] (0: the car at zero latency).
    latency: u64,
    /// The controller period [s].
    period: f64,
    /// The map's states.
    states: usize,
    /// The states that hold still at every tick (their row of the map the unit row, no input):
    /// each adds the multiplier 1 and nothing else ([`super::stability`]'s reduction); kept at
    /// zero.
    held: Vec<bool>,
    maps: Vec<TickMap>,
}

/// The Floquet analysis at one latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloquetMultiplier {
    /// The largest multiplier's modulus, the growth per weave period [-].
    pub multiplier: f64,
    /// Its mean per controller period, `multiplier^(1/N)` [-].
    pub radius: f64,
    /// The frequency of its mode [Hz] (`None` when its trajectory crosses zero fewer than three
    /// times in the period: a mode slower than the weave).
    pub frequency: Option<f64>,
    /// The largest growth of the leading direction within the period, from any tick to any
    /// later one (`max exp(c_j - c_i)`, `c` the running sum of `ln R_11`) [-]: how far a
    /// disturbance grows inside the period even where the whole period shrinks it.
    pub transient_growth: f64,
}

impl Orbit {
    /// The loop of `options.strategy` on the SBW car of `params` and `car` (at zero latency
    /// and no loss), linearised at each controller period of the weave `plan`'s second period
    /// (from its centre, the first zero crossing of the target after its first period, over one
    /// period of the target): at each tick the loop's state just after its controllers ticked,
    /// as the centre's analysis takes it ([`super::stability`]).
    pub fn along_weave(
        params: &Parameters,
        car: &CarParams,
        plan: &ManoeuvrePlan,
        options: &SbwOptions,
    ) -> Result<Orbit> {
        Self::along_weave_at(params, car, plan, options, 0)
    }

    /// [`Orbit::along_weave`] on the orbit the loop runs at the bus latency `latency`
    /// [periods] (no loss), linearised there: the analysis at other latencies then moves the
    /// Jacobians from this one by their slope. The check of how much the orbit's own latency
    /// matters (on the boost-curve car the 8 ms multiplier is 0.43 on the zero-latency orbit and
    /// 0.28 on the 7 ms one, where the simulated 8 ms loop's transient shrinks by 0.26 a period).
    pub fn along_weave_at(
        params: &Parameters,
        car: &CarParams,
        plan: &ManoeuvrePlan,
        options: &SbwOptions,
        latency: u64,
    ) -> Result<Orbit> {
        let AngleTarget::Sine { frequency, .. } = plan.target else {
            return Err(Error::InvalidSetting {
                name: "stability".into(),
                value: plan.manoeuvre.to_string(),
                expected: "the weave (the loop is linearised along the weave's period)".into(),
            });
        };
        let period = car.hwa_controller.period;
        let ticks = (1.0 / (frequency * period)).round() as u64;
        let first = ticks;
        let mut at_rest = *car;
        at_rest.bus.latency = latency;
        at_rest.bus.frame_loss = 0.0;
        let mut sbw = sbw_loop(params, &at_rest, plan, options)?;
        let plant = sbw.plant();
        let (_, [_, _, history_delay]) = line_delays(car, latency as f64 * period)?;
        // The loop's state at each tick (the tick run, as at the centre), kept for the maps.
        let mut points: Vec<(
            Vec<f64>,
            steerfeel_core::HwaControl,
            steerfeel_core::RwaControl,
            SbwPorts,
        )> = Vec::with_capacity(ticks as usize);
        for k in first..first + ticks {
            sbw.advance_to(&plan.target, k as f64 * period)?;
            points.push((
                sbw.state().to_vec(),
                sbw.hwa().clone(),
                sbw.rwa().clone(),
                sbw.plant_input(&plan.target),
            ));
        }
        let maps: Vec<TickMap> = points
            .par_iter()
            .map(|(state, hwa, rwa, driver)| {
                let point = LinearPoint {
                    plant: &plant,
                    state,
                    hwa,
                    rwa,
                    driver: *driver,
                    period,
                    angle_source: car.bus.angle_source,
                    latency,
                    history_delay: history_delay as u64,
                };
                TickMap {
                    j: point.jacobian(),
                    slope: point.latency_slope(),
                }
            })
            .collect();
        Ok(Self::from_maps(latency, period, maps))
    }

    /// The loop frozen at one operating point for `ticks` periods (every `M_k` the same): its
    /// multiplier is the `ticks`-th power of the centre's spectral radius, the check of the
    /// product and its renormalisation against the eigenvalues ([`super::stability`]).
    pub fn frozen(point: &LinearPoint, ticks: usize) -> Orbit {
        let map = TickMap {
            j: point.jacobian(),
            slope: point.latency_slope(),
        };
        Self::from_maps(point.latency, point.period, vec![map; ticks])
    }

    /// The orbit of the maps `maps`, Jacobians at the latency `latency` [periods], with its
    /// held states found.
    fn from_maps(latency: u64, period: f64, maps: Vec<TickMap>) -> Orbit {
        let states = maps.first().map_or(0, |m| m.j.states);
        let tiny = 1e-12;
        let held = (0..states)
            .map(|i| {
                maps.iter().all(|m| {
                    (0..states).all(|k| (m.j.a[i][k] - if k == i { 1.0 } else { 0.0 }).abs() < tiny)
                        && m.j.b[i].iter().all(|b| b.abs() < tiny)
                        && m.slope.a[i].abs() < tiny
                        && m.slope.b[i].abs() < tiny
                })
            })
            .collect();
        Orbit {
            latency,
            period,
            states,
            held,
            maps,
        }
    }

    /// Controller periods in the weave period (`N`).
    pub fn ticks(&self) -> usize {
        self.maps.len()
    }

    /// The largest Floquet multiplier of the loop closed through delay lines of `delays`
    /// periods (the angle, the rack force estimate, the predictor's history; as
    /// [`super::stability`]) at the latency `latency` [periods] (`None` if the Ritz matrix's
    /// eigenvalues do not converge).
    pub fn floquet(&self, delays: [usize; LINEAR_PORTS], latency: u64) -> Option<FloquetMultiplier> {
        let n = self.states;
        let mut start = [0usize; LINEAR_PORTS];
        let mut size = n;
        for p in 0..LINEAR_PORTS {
            start[p] = size;
            size += delays[p];
        }
        let mut v = Subspace::new(size, &self.held);
        // The latency's periods beyond the orbit's, by which the Jacobians move.
        let l = latency as f64 - self.latency as f64;
        // One tick of the closed loop on every vector, recording the values each sends.
        let step = |v: &mut Subspace, map: &TickMap, sent: &mut [[f64; LINEAR_PORTS]; SUBSPACE]| {
            let (j, s) = (&map.j, &map.slope);
            for (col, sent) in v.columns.iter_mut().zip(sent.iter_mut()) {
                let z = &col[..n];
                // The inputs: each line's oldest value, or (delay 0) the same tick's C_p z.
                let u: [f64; LINEAR_PORTS] = core::array::from_fn(|p| {
                    if delays[p] == 0 {
                        dot(&j.c[p][..n], z)
                    } else {
                        col[start[p] + delays[p] - 1]
                    }
                });
                // The values sent now: y = C z + D u.
                let y: [f64; LINEAR_PORTS] = core::array::from_fn(|p| dot(&j.c[p][..n], z) + dot(&j.d[p], &u));
                // z' = A(L) z + B(L) u, with A(L), B(L) = J(0) + L S.
                let mut next = [0.0; LINEAR_STATES];
                let last = z[s.last_angle];
                for (r, next) in next.iter_mut().enumerate().take(n) {
                    if !self.held[r] {
                        *next = dot(&j.a[r][..n], z) + dot(&j.b[r], &u) + l * (s.a[r] * last + s.b[r] * u[0]);
                    }
                }
                col[..n].copy_from_slice(&next[..n]);
                // Each line moves on by one: the oldest value leaves, y(k) enters.
                for p in 0..LINEAR_PORTS {
                    if delays[p] > 0 {
                        col.copy_within(start[p]..start[p] + delays[p] - 1, start[p] + 1);
                        col[start[p]] = y[p];
                    }
                }
                *sent = y;
            }
        };
        let mut sent = [[0.0; LINEAR_PORTS]; SUBSPACE];
        for _ in 0..WARM_UP_PERIODS {
            for (k, map) in self.maps.iter().enumerate() {
                step(&mut v, map, &mut sent);
                if (k + 1) % ORTHONORMALISE_EVERY == 0 || k + 1 == self.maps.len() {
                    v.orthonormalise();
                }
            }
        }
        // The measured period: Phi Q_0 = Q_N G, G the R factors' product (its scale a log).
        let q0 = v.columns.clone();
        let mut g = identity();
        let mut log_scale = 0.0;
        // The running log-growth of the leading column, its lowest so far and the largest rise.
        let (mut leading, mut lowest, mut rise) = (0.0f64, 0.0f64, 0.0f64);
        let mut blocks: Vec<[[f64; SUBSPACE]; SUBSPACE]> =
            Vec::with_capacity(self.maps.len() / ORTHONORMALISE_EVERY + 1);
        let mut signal: Vec<(usize, [f64; SUBSPACE])> = Vec::with_capacity(self.maps.len());
        blocks.push(g);
        for (k, map) in self.maps.iter().enumerate() {
            step(&mut v, map, &mut sent);
            signal.push((blocks.len() - 1, core::array::from_fn(|c| sent[c][FREQUENCY_PORT])));
            if (k + 1) % ORTHONORMALISE_EVERY == 0 || k + 1 == self.maps.len() {
                let r = v.orthonormalise();
                leading += r[0][0].ln();
                lowest = lowest.min(leading);
                rise = rise.max(leading - lowest);
                g = multiply(&r, &g);
                let scale = g.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                if scale > 0.0 {
                    g.iter_mut().flatten().for_each(|x| *x /= scale);
                    log_scale += scale.ln();
                }
                blocks.push(g);
            }
        }
        // The Rayleigh-Ritz matrix H = Q_0^T Q_N G.
        let overlap: [[f64; SUBSPACE]; SUBSPACE] =
            core::array::from_fn(|a| core::array::from_fn(|b| dot(&q0[a], &v.columns[b])));
        let h = multiply(&overlap, &g);
        let eigen = Mat::from_fn(SUBSPACE, SUBSPACE, |a, b| h[a][b]).eigen().ok()?;
        let values = eigen.S().column_vector();
        let (largest, modulus) = (0..SUBSPACE)
            .map(|i| (i, values[i].re.hypot(values[i].im)))
            .max_by(|a, b| a.1.total_cmp(&b.1))?;
        if !modulus.is_finite() {
            return None;
        }
        let ln_multiplier = modulus.ln() + log_scale;
        let multiplier = ln_multiplier.exp();
        let radius = (ln_multiplier / self.maps.len() as f64).exp();
        // The Ritz vector's trajectory through the period: at tick k in block b its state is the
        // block's columns times G_b w; the value it sends, the recorded values so combined.
        let u = eigen.U();
        let w: [(f64, f64); SUBSPACE] = core::array::from_fn(|i| (u[(i, largest)].re, u[(i, largest)].im));
        let trajectory: Vec<f64> = signal
            .iter()
            .map(|(b, sent)| {
                let gb = &blocks[*b];
                (0..SUBSPACE)
                    .map(|c| sent[c] * (0..SUBSPACE).map(|i| gb[c][i] * w[i].0).sum::<f64>())
                    .sum()
            })
            .collect();
        Some(FloquetMultiplier {
            multiplier,
            radius,
            frequency: crossing_frequency(&trajectory, self.period),
            transient_growth: rise.exp(),
        })
    }
}

/// The frequency [Hz] of a sampled signal (period `period` [s]) by its zero crossings: half the
/// crossings less one over the time between the first and the last (each placed by linear
/// interpolation); `None` with fewer than three.
fn crossing_frequency(signal: &[f64], period: f64) -> Option<f64> {
    let crossings: Vec<f64> = signal
        .windows(2)
        .enumerate()
        .filter(|(_, w)| (w[0] < 0.0) != (w[1] < 0.0) && w[0] != w[1])
        .map(|(k, w)| (k as f64 + w[0] / (w[0] - w[1])) * period)
        .collect();
    match crossings.as_slice() {
        [first, .., last] if crossings.len() >= 3 && last > first => {
            Some((crossings.len() - 1) as f64 / (2.0 * (last - first)))
        }
        _ => None,
    }
}

/// The vectors carried through the maps.
struct Subspace {
    columns: Vec<Vec<f64>>,
}

impl Subspace {
    /// [`SUBSPACE`] orthonormal vectors of `size` entries from a fixed pseudo-random sequence
    /// (a 64-bit linear congruential generator, Knuth's MMIX constants), zero in the held
    /// states.
    fn new(size: usize, held: &[bool]) -> Subspace {
        let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let columns = (0..SUBSPACE)
            .map(|_| {
                (0..size)
                    .map(|i| {
                        let x = next();
                        if held.get(i).copied().unwrap_or(false) {
                            0.0
                        } else {
                            x
                        }
                    })
                    .collect()
            })
            .collect();
        let mut s = Subspace { columns };
        s.orthonormalise();
        s
    }

    /// Modified Gram-Schmidt, twice (once loses orthogonality when the columns are nearly
    /// parallel; twice is enough: Giraud, Langou, Rozloznik & van den Eshof, Numer. Math. 101,
    /// 2005): the columns `V` become `Q` and the upper triangular `R = R_2 R_1` with `V = Q R` is
    /// returned.
    fn orthonormalise(&mut self) -> [[f64; SUBSPACE]; SUBSPACE] {
        let first = self.gram_schmidt();
        let second = self.gram_schmidt();
        multiply(&second, &first)
    }

    /// One pass of modified Gram-Schmidt: `V = Q R`, the columns made `Q`, `R` returned.
    fn gram_schmidt(&mut self) -> [[f64; SUBSPACE]; SUBSPACE] {
        let mut r = [[0.0; SUBSPACE]; SUBSPACE];
        #[allow(clippy::needless_range_loop)] // `a` splits the columns and indexes R's columns
        for a in 0..SUBSPACE {
            let (done, rest) = self.columns.split_at_mut(a);
            let column = &mut rest[0];
            for (b, q) in done.iter().enumerate() {
                let projection = dot(q, column);
                for (x, q) in column.iter_mut().zip(q) {
                    *x -= projection * q;
                }
                r[b][a] = projection;
            }
            let norm = dot(column, column).sqrt();
            if norm > 0.0 {
                column.iter_mut().for_each(|x| *x /= norm);
            }
            r[a][a] = norm;
        }
        r
    }
}

/// The identity of the subspace's size.
fn identity() -> [[f64; SUBSPACE]; SUBSPACE] {
    core::array::from_fn(|a| core::array::from_fn(|b| if a == b { 1.0 } else { 0.0 }))
}

/// The product `x y` of two matrices of the subspace's size.
fn multiply(x: &[[f64; SUBSPACE]; SUBSPACE], y: &[[f64; SUBSPACE]; SUBSPACE]) -> [[f64; SUBSPACE]; SUBSPACE] {
    core::array::from_fn(|a| core::array::from_fn(|b| (0..SUBSPACE).map(|k| x[a][k] * y[k][b]).sum()))
}

/// The dot product of two slices (over the shorter).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(a, b)| a * b).sum()
}
