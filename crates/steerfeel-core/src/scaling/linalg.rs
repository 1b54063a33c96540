//! Small dense matrices for the reduced models' exact discretisation: the matrix exponential
//! (scaling and squaring of a Taylor series) on fixed-size arrays, no allocation.

/// Largest dimension handled (the EPS's six states plus its two inputs).
pub(crate) const MAX: usize = 8;

/// A square matrix of at most [`MAX`] rows; only the leading `n x n` block is used.
pub(crate) type Mat = [[f64; MAX]; MAX];

/// The zero matrix.
pub(crate) const ZERO: Mat = [[0.0; MAX]; MAX];

/// `a b` of the leading `n x n` blocks.
fn mul(a: &Mat, b: &Mat, n: usize) -> Mat {
    let mut c = ZERO;
    for i in 0..n {
        for k in 0..n {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..n {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// The largest absolute column sum of the leading `n x n` block (the 1-norm).
fn norm1(a: &Mat, n: usize) -> f64 {
    (0..n)
        .map(|j| (0..n).map(|i| a[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `e^a` of the leading `n x n` block: `a` scaled by `2^-s` to a 1-norm of at most 1/2, the
/// Taylor series to 18 terms (its remainder below 1e-20 there), squared `s` times.
pub(crate) fn expm(a: &Mat, n: usize) -> Mat {
    let norm = norm1(a, n);
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while norm * scale > 0.5 && squarings < 60 {
        scale *= 0.5;
        squarings += 1;
    }
    let mut x = ZERO;
    for i in 0..n {
        for j in 0..n {
            x[i][j] = a[i][j] * scale;
        }
    }
    let mut sum = ZERO;
    let mut term = ZERO;
    for i in 0..n {
        sum[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..=18 {
        term = mul(&term, &x, n);
        let inv = 1.0 / k as f64;
        for row in term.iter_mut().take(n) {
            for v in row.iter_mut().take(n) {
                *v *= inv;
            }
        }
        for i in 0..n {
            for j in 0..n {
                sum[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..squarings {
        sum = mul(&sum, &sum, n);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// e^(A t) of a damped oscillator against its closed form.
    #[test]
    fn exponential_of_a_damped_oscillator() {
        let (w, z, t) = (60.0f64, 0.05f64, 0.37f64);
        let mut a = ZERO;
        a[0][1] = t;
        a[1][0] = -w * w * t;
        a[1][1] = -2.0 * z * w * t;
        let e = expm(&a, 2);
        let wd = w * (1.0 - z * z).sqrt();
        let decay = (-z * w * t).exp();
        let x11 = decay * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        let x12 = decay * (wd * t).sin() / wd;
        assert!((e[0][0] - x11).abs() < 1e-12, "{} vs {x11}", e[0][0]);
        assert!((e[0][1] - x12).abs() < 1e-14, "{} vs {x12}", e[0][1]);
    }
}
