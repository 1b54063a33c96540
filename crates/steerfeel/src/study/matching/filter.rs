//! The `filter` strategy: the model-matching filter F = G_HWA^-1 G_EPS from the EPS motor torque
//! to the HWA motor torque, G the transfer function from motor torque to steering wheel angle,
//! discretised at the ECU rate as a cascade of second-order sections.
//!
//! # How F is made proper and stable, and why
//!
//! Both models are linearised around the preloaded rest with the worm mesh in its sliding regime.
//! At rest the friction law `mu_kmax tanh(C v)` has its steepest slope: linearised there it is a
//! viscous damper some 13 times the column's own (reflected to the column), a regime the mesh
//! leaves within milliseconds of any motion, after which the friction is Coulomb-like on the
//! loaded flank, i.e. a torque efficiency (`forward_efficiency`). The filter uses that: the
//! drive transmits `eta N` times the worm torque, eta the forward sliding efficiency at mu_kmax.
//!
//! The exact inverse of the linearised HWA has poles at the HWA's zeros: the motor shaft's
//! `-k_ms / c_ms` (about 40 kHz) and the mesh's, far beyond any ECU's Nyquist frequency and so
//! not realisable there. They and the drive's other fast modes (the worm between shaft and mesh,
//! near 1 kHz and above) are residualised: the shaft and the mesh are taken rigid, which keeps
//! every low-frequency gain (DC included) and leaves the steering wheel on the torsion bar, the
//! column with the drive reflected to it, and (EPS) the rack. On those reduced models the
//! transfer functions are, with `Z` the mechanical impedance matrices,
//! `G_HWA = eta' N' k_tb' / det Z_HWA` (no finite zeros: the steering wheel hangs off the end of a
//! chain) and `G_EPS = eta N k_tb Z_rack / det Z_EPS` (the zeros of the clamped rack). So
//! `F = (eta N k_tb / eta' N' k_tb') Z_rack det Z_HWA / det Z_EPS` after the common free-motion
//! pole at s = 0 is cancelled: biproper (degree 5 over 5), with the EPS's poles, which are stable
//! (a passive damped system), as its poles. The modes kept are the steering wheels on their
//! torsion bars, the rigid-body lags and the rack (about 1 to 11 Hz on the default set); the ECU
//! rate must be at least twice the fastest of them.
//!
//! Each section is discretised with the bilinear (Tustin) map: it keeps stability, and with the
//! reference sampled as its mean over each ECU period the output of period k is the filter's
//! output at the period's middle, i.e. to second order the mean torque to hold over it.

use steerfeel_core::{forward_efficiency, EpsParams, HwaParams, WormContact};

use crate::error::{Error, Result};

/// A complex number (the small arithmetic the roots and responses need).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Complex {
    pub re: f64,
    pub im: f64,
}

impl Complex {
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
    pub fn mul(self, o: Self) -> Self {
        Self::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    pub fn div(self, o: Self) -> Self {
        let d = o.re * o.re + o.im * o.im;
        Self::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    pub fn norm(self) -> f64 {
        self.re.hypot(self.im)
    }
}

/// A real polynomial, coefficients in ascending powers of s.
type Poly = Vec<f64>;

fn poly_mul(a: &[f64], b: &[f64]) -> Poly {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn poly_sub(a: &[f64], b: &[f64]) -> Poly {
    let n = a.len().max(b.len());
    (0..n)
        .map(|i| a.get(i).copied().unwrap_or(0.0) - b.get(i).copied().unwrap_or(0.0))
        .collect()
}

fn poly_eval(p: &[f64], s: Complex) -> Complex {
    p.iter()
        .rev()
        .fold(Complex::new(0.0, 0.0), |acc, &c| acc.mul(s).add(Complex::new(c, 0.0)))
}

/// The roots of `p` (degree >= 1, nonzero leading coefficient) by the Durand-Kerner iteration
/// on the polynomial in `sigma = s / scale` (scale: the geometric mean root size, so the
/// coefficients are of one order), polished by Newton steps on `p` itself.
fn roots(p: &[f64]) -> Vec<Complex> {
    let n = p.len() - 1;
    let lead = p[n];
    let scale = (p[0] / lead).abs().powf(1.0 / n as f64).max(1e-300);
    // q(sigma) = p(scale sigma) / (lead scale^n): monic, coefficients of one order.
    let q: Vec<f64> = p
        .iter()
        .enumerate()
        .map(|(k, c)| c / lead * scale.powi(k as i32 - n as i32))
        .collect();
    let mut z: Vec<Complex> = (0..n)
        .map(|k| {
            let a = 0.4 + 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            Complex::new(0.9 * a.cos(), 0.9 * a.sin())
        })
        .collect();
    for _ in 0..500 {
        let mut moved = 0.0f64;
        for i in 0..n {
            let mut den = Complex::new(1.0, 0.0);
            for j in 0..n {
                if i != j {
                    den = den.mul(z[i].sub(z[j]));
                }
            }
            let step = poly_eval(&q, z[i]).div(den);
            z[i] = z[i].sub(step);
            moved = moved.max(step.norm());
        }
        if moved < 1e-15 {
            break;
        }
    }
    let dp: Vec<f64> = (1..p.len()).map(|k| k as f64 * p[k]).collect();
    z.into_iter()
        .map(|r| {
            let mut s = Complex::new(r.re * scale, r.im * scale);
            for _ in 0..3 {
                let d = poly_eval(&dp, s);
                if d.norm() > 0.0 {
                    s = s.sub(poly_eval(p, s).div(d));
                }
            }
            // A root whose imaginary part is rounding noise is real.
            if s.im.abs() <= 1e-9 * s.norm() {
                s.im = 0.0;
            }
            s
        })
        .collect()
}

/// One section of the cascade, `(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)`, run in the
/// transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Numerator coefficients b0, b1, b2.
    pub b: [f64; 3],
    /// Denominator coefficients a1, a2 (a0 = 1).
    pub a: [f64; 2],
    /// Whether the section is of first order (b2 = a2 = 0), for the cost count.
    pub first_order: bool,
}

/// The model-matching filter: its continuous form and its cascade at the ECU rate.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelMatchingFilter {
    /// ECU rate [Hz].
    pub rate_hz: f64,
    /// Overall gain (the DC gain of F).
    pub gain: f64,
    /// The second-order (and at most one first-order) sections, each of unit DC gain.
    pub sections: Vec<Section>,
    /// F's numerator, ascending powers of s.
    pub numerator: Poly,
    /// F's denominator, ascending powers of s.
    pub denominator: Poly,
    /// Natural frequencies of F's poles and zeros [Hz] (the modes kept).
    pub mode_frequencies_hz: Vec<f64>,
}

/// The reduced model's column: inertia, damping and torque gain with the drive reflected
/// through the worm ratio at its forward sliding efficiency.
fn column(j_ww: f64, c_ww: f64, j_wg: f64, j_em: f64, c_em: f64, contact: &WormContact, eta: f64) -> [f64; 3] {
    let n = contact.ratio();
    [j_ww + eta * n * n * (j_wg + j_em), c_ww + eta * n * n * c_em, eta * n]
}

impl ModelMatchingFilter {
    /// F for the EPS and HWA parameters, discretised at `rate_hz`.
    pub fn new(eps: &EpsParams, hwa: &HwaParams, rate_hz: f64) -> Result<Self> {
        let (num, den) = Self::polynomials(eps, hwa);
        let poles = roots(&den);
        let zeros = roots(&num);
        if let Some(p) = poles.iter().find(|p| p.re >= 0.0) {
            return Err(Error::InvalidSetting {
                name: "filter".into(),
                value: format!("pole at {:.4} {:+.4}i rad/s", p.re, p.im),
                expected: "an EPS whose reduced model is stable (all dampings > 0)".into(),
            });
        }
        let mut mode_frequencies_hz: Vec<f64> = poles
            .iter()
            .chain(&zeros)
            .map(|r| r.norm() / (2.0 * std::f64::consts::PI))
            .collect();
        mode_frequencies_hz.sort_by(f64::total_cmp);
        let gain = num[0] / den[0];
        let c = 2.0 * rate_hz;
        let mut sections = Vec::new();
        for (zs, ps) in pair_up(&zeros).into_iter().zip(pair_up(&poles)) {
            sections.push(tustin(&zs, &ps, c));
        }
        Ok(Self {
            rate_hz,
            gain,
            sections,
            numerator: num,
            denominator: den,
            mode_frequencies_hz,
        })
    }

    /// F's numerator and denominator (ascending powers of s) from the reduced models.
    fn polynomials(eps: &EpsParams, hwa: &HwaParams) -> (Poly, Poly) {
        let (ce, ch) = (WormContact::new(&eps.worm_drive), WormContact::new(&hwa.worm_drive));
        let eta_e = forward_efficiency(&eps.worm_drive, eps.worm_drive.friction_max);
        let eta_h = forward_efficiency(&hwa.worm_drive, hwa.worm_drive.friction_max);
        let [jc_e, cc_e, b_e] = column(
            eps.column.inertia,
            eps.column.damping,
            eps.worm.inertia,
            eps.motor.inertia,
            eps.motor.damping,
            &ce,
            eta_e,
        );
        let [jc_h, cc_h, b_h] = column(
            hwa.column.inertia,
            hwa.column.damping,
            hwa.worm.inertia,
            hwa.motor.inertia,
            hwa.motor.damping,
            &ch,
            eta_h,
        );
        let (k_e, k_h) = (eps.torsion_bar.stiffness, hwa.torsion_bar.stiffness);
        let z_sw_e = [k_e, eps.steering_wheel.damping, eps.steering_wheel.inertia];
        let z_sw_h = [k_h, hwa.steering_wheel.damping, hwa.steering_wheel.inertia];
        let z_c_h = [k_h, cc_h, jc_h];
        let r = &eps.rack;
        let z_r = [r.stiffness, r.damping, r.mass];
        let z_c_e = [k_e + r.pinion_radius * r.stiffness * r.c_factor, cc_e, jc_e];
        // det Z_HWA = Z_sw Z_c - k_tb^2 (Eqs. 3.6, 3.7 reduced)
        let det_h = poly_sub(&poly_mul(&z_sw_h, &z_c_h), &[k_h * k_h]);
        // det Z_EPS = Z_sw [(Z_c + r_p k_r C_f) Z_r - r_p k_r^2 C_f] - k_tb^2 Z_r (Eqs. 3.1, 3.2, 3.5 reduced)
        let inner = poly_sub(
            &poly_mul(&z_c_e, &z_r),
            &[r.pinion_radius * r.stiffness * r.stiffness * r.c_factor],
        );
        let det_e = poly_sub(&poly_mul(&z_sw_e, &inner), &poly_mul(&[k_e * k_e], &z_r));
        // Both determinants vanish at s = 0 (free motion): cancel the common factor s.
        let det_h_s = &det_h[1..];
        let det_e_s = &det_e[1..];
        let num: Poly = poly_mul(&z_r, det_h_s).iter().map(|c| c * b_e * k_e).collect();
        let den: Poly = det_e_s.iter().map(|c| c * b_h * k_h).collect();
        (num, den)
    }

    /// F(j 2 pi f), the continuous filter (complex).
    pub(crate) fn continuous_response(&self, f_hz: f64) -> Complex {
        let s = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        poly_eval(&self.numerator, s).div(poly_eval(&self.denominator, s))
    }

    /// The cascade's response at e^(j 2 pi f / rate) (complex).
    pub(crate) fn discrete_response(&self, f_hz: f64) -> Complex {
        let w = 2.0 * std::f64::consts::PI * f_hz / self.rate_hz;
        let z1 = Complex::new(w.cos(), -w.sin()); // z^-1
        let z2 = z1.mul(z1);
        self.sections.iter().fold(Complex::new(self.gain, 0.0), |acc, s| {
            let num = Complex::new(s.b[0], 0.0)
                .add(z1.mul(Complex::new(s.b[1], 0.0)))
                .add(z2.mul(Complex::new(s.b[2], 0.0)));
            let den = Complex::new(1.0, 0.0)
                .add(z1.mul(Complex::new(s.a[0], 0.0)))
                .add(z2.mul(Complex::new(s.a[1], 0.0)));
            acc.mul(num.div(den))
        })
    }

    /// |F(j 2 pi f)| and its phase [rad], continuous and discrete, for the README and the tests.
    pub fn responses(&self, f_hz: f64) -> [(f64, f64); 2] {
        let (c, d) = (self.continuous_response(f_hz), self.discrete_response(f_hz));
        [(c.norm(), c.im.atan2(c.re)), (d.norm(), d.im.atan2(d.re))]
    }

    /// The fastest mode F keeps [Hz].
    pub fn fastest_mode_hz(&self) -> f64 {
        self.mode_frequencies_hz.last().copied().unwrap_or(0.0)
    }

    /// Multiply-adds per sample: 5 per second-order section, 3 per first-order one, 1 for the gain.
    pub fn multiply_adds(&self) -> usize {
        1 + self
            .sections
            .iter()
            .map(|s| if s.first_order { 3 } else { 5 })
            .sum::<usize>()
    }

    /// A runner at rest.
    pub fn runner(&self) -> FilterRunner<'_> {
        FilterRunner {
            filter: self,
            state: vec![[0.0; 2]; self.sections.len()],
        }
    }
}

/// The cascade running sample by sample (transposed direct form II), as the ECU runs it.
#[derive(Debug, Clone)]
pub struct FilterRunner<'a> {
    filter: &'a ModelMatchingFilter,
    state: Vec<[f64; 2]>,
}

impl FilterRunner<'_> {
    /// One sample: the reference torque held over the period in, the HWA torque out [N m].
    pub fn step(&mut self, x: f64) -> f64 {
        let mut v = self.filter.gain * x;
        for (s, st) in self.filter.sections.iter().zip(&mut self.state) {
            let y = s.b[0] * v + st[0];
            st[0] = s.b[1] * v - s.a[0] * y + st[1];
            st[1] = s.b[2] * v - s.a[1] * y;
            v = y;
        }
        v
    }
}

/// Groups roots into conjugate pairs and pairs of real roots (a lone real root last), sorted by
/// size so that zeros and poles of like frequency share a section.
fn pair_up(rs: &[Complex]) -> Vec<Vec<Complex>> {
    let mut complex: Vec<Complex> = rs.iter().copied().filter(|r| r.im > 0.0).collect();
    let mut real: Vec<Complex> = rs.iter().copied().filter(|r| r.im == 0.0).collect();
    complex.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    real.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    let mut groups: Vec<Vec<Complex>> = complex
        .into_iter()
        .map(|r| vec![r, Complex::new(r.re, -r.im)])
        .collect();
    for pair in real.chunks(2) {
        groups.push(pair.to_vec());
    }
    groups
}

/// The monic polynomial with the given roots (a conjugate pair or one or two real roots),
/// scaled to unit value at s = 0: ascending coefficients.
fn unit_dc(group: &[Complex]) -> Poly {
    let p: Poly = match group {
        [r] => vec![-r.re, 1.0],
        [a, b] => vec![a.re * b.re - a.im * b.im, -(a.re + b.re), 1.0],
        _ => vec![1.0],
    };
    let dc = p[0];
    p.iter().map(|c| c / dc).collect()
}

/// The bilinear map `s = c (1 - z^-1) / (1 + z^-1)` of `zeros / poles` (unit DC gain each).
fn tustin(zeros: &[Complex], poles: &[Complex], c: f64) -> Section {
    let map = |p: &Poly| -> [f64; 3] {
        match p.len() {
            2 => [p[1] * c + p[0], -p[1] * c + p[0], 0.0],
            3 => [
                p[2] * c * c + p[1] * c + p[0],
                -2.0 * p[2] * c * c + 2.0 * p[0],
                p[2] * c * c - p[1] * c + p[0],
            ],
            _ => [p[0], 0.0, 0.0],
        }
    };
    let (mut nz, mut np) = (unit_dc(zeros), unit_dc(poles));
    // A first-order factor over a second-order one (or the reverse) is padded to second order
    // with matching degrees: pad both to the larger degree (the map handles degree 1 and 2).
    let degree = nz.len().max(np.len());
    if nz.len() < degree {
        nz = pad(&nz, degree);
    }
    if np.len() < degree {
        np = pad(&np, degree);
    }
    let (b, a) = (map(&nz), map(&np));
    Section {
        b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]],
        a: [a[1] / a[0], a[2] / a[0]],
        first_order: degree == 2,
    }
}

/// `p` written as a polynomial of degree `len - 1` (leading zeros): the bilinear map of a
/// first-order factor inside a second-order section, which puts its missing root at z = -1.
fn pad(p: &[f64], len: usize) -> Poly {
    let mut out = p.to_vec();
    out.resize(len, 0.0);
    out
}
