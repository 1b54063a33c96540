//! The least-squares core of `identify`: Levenberg-Marquardt on the log-parameters over the
//! normal equations, and the small dense linear algebra it needs (Cholesky of a P x P matrix,
//! P <= 12).
//!
//! Why by hand: the problem has up to 12 unknowns and 1e5 residuals, and the normal matrix
//! `A = J^T W J` and gradient `J^T W r` are sums over the rows that never need the whole
//! Jacobian; the covariance is `A^-1` anyway. argmin 0.11 (already a dependency) has no
//! Levenberg-Marquardt, and the `levenberg-marquardt` crate brings nalgebra and wants the whole
//! residual vector and Jacobian matrix. The core here is Levenberg's method (damping
//! `lambda max(A_ii) I` in `ln p`, lambda down by 3 on success, up by 4 on failure) with a step
//! bound of [`MAX_LOG_STEP`] in every `ln p` (a factor e per iteration at most).

/// The largest change of one `ln p` in one step (a trust bound: the model is far from linear
/// over larger steps).
pub const MAX_LOG_STEP: f64 = 1.0;

/// `A = J^T W J` and `g = J^T W r` with the weighted cost `sum (r / sigma)^2 / 2`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Normal {
    /// `A[i][j]`.
    pub a: Vec<Vec<f64>>,
    /// `g[j]`.
    pub g: Vec<f64>,
    /// Half the weighted sum of squares.
    pub cost: f64,
}

impl Normal {
    /// Zeros for `p` parameters.
    pub fn new(p: usize) -> Self {
        Self {
            a: vec![vec![0.0; p]; p],
            g: vec![0.0; p],
            cost: 0.0,
        }
    }

    /// Adds one residual `r` (measured - model) of weight `w = 1 / sigma^2` and sensitivity row
    /// `d model / d ln p`.
    #[inline]
    pub fn add(&mut self, r: f64, w: f64, row: &[f64]) {
        self.cost += 0.5 * w * r * r;
        for (i, &ri) in row.iter().enumerate() {
            self.g[i] += w * ri * r;
            for (j, &rj) in row.iter().enumerate().take(i + 1) {
                self.a[i][j] += w * ri * rj;
            }
        }
    }

    /// Fills the upper triangle from the lower one (`add` fills the lower only).
    pub fn symmetrise(&mut self) {
        let p = self.g.len();
        for i in 0..p {
            for j in i + 1..p {
                self.a[i][j] = self.a[j][i];
            }
        }
    }

    /// The Gauss-Newton decrement `g^T A^-1 g / 2`: the decrease of the cost the undamped step
    /// predicts, in units of the weighted cost (1 is a standard error's worth); `None` when `A`
    /// is not positive definite.
    pub fn decrement(&self) -> Option<f64> {
        let l = cholesky(&self.a)?;
        let x = solve(&l, &self.g);
        Some(0.5 * x.iter().zip(&self.g).map(|(a, b)| a * b).sum::<f64>())
    }

    /// The Levenberg step `(A + lambda max_i(A_ii) I) delta = g`; `None` when the damped
    /// matrix is not positive definite or the step moves some `ln p` by more than
    /// [`MAX_LOG_STEP`] (the caller raises `lambda`: the bound is a trust region on the
    /// damping). The damping is the same in every `ln p` (they are all dimensionless), not
    /// Marquardt's `diag(A)`: that one hardly damps the directions the data hardly see, whose
    /// long steps then spoil the step of the others.
    pub fn step(&self, lambda: f64) -> Option<Vec<f64>> {
        let mut m = self.a.clone();
        let top = self.a.iter().enumerate().map(|(i, r)| r[i]).fold(0.0, f64::max);
        for (i, row) in m.iter_mut().enumerate() {
            row[i] += lambda * top;
        }
        let l = cholesky(&m)?;
        let delta = solve(&l, &self.g);
        delta.iter().all(|d| d.abs() <= MAX_LOG_STEP).then_some(delta)
    }
}

/// The lower Cholesky factor `L` of a symmetric matrix (`A = L L^T`), or `None` when it is not
/// positive definite (a pivot below 1e-13 of its diagonal entry).
pub(crate) fn cholesky(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if d.is_nan() || d <= 1e-13 * a[i][i].abs() || !d.is_finite() {
                    return None;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves `L L^T x = b`.
pub(crate) fn solve(l: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let n = b.len();
    let mut y = vec![0.0; n];
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i][k] * y[k]).sum();
        y[i] = (b[i] - s) / l[i][i];
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k][i] * x[k]).sum();
        x[i] = (y[i] - s) / l[i][i];
    }
    x
}

/// `A^-1` from the Cholesky factor of `A`.
pub(crate) fn inverse(l: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let n = l.len();
    let mut inv = vec![vec![0.0; n]; n];
    for j in 0..n {
        let mut e = vec![0.0; n];
        e[j] = 1.0;
        let col = solve(l, &e);
        for i in 0..n {
            inv[i][j] = col[i];
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_and_inverts_a_small_system() {
        let a = vec![vec![4.0, 2.0, 0.4], vec![2.0, 5.0, 1.0], vec![0.4, 1.0, 3.0]];
        let l = cholesky(&a).unwrap();
        let x = solve(&l, &[1.0, 2.0, 3.0]);
        for (i, row) in a.iter().enumerate() {
            let ax: f64 = row.iter().zip(&x).map(|(a, x)| a * x).sum();
            assert!((ax - [1.0, 2.0, 3.0][i]).abs() < 1e-12);
        }
        let inv = inverse(&l);
        for (i, row) in a.iter().enumerate() {
            for j in 0..3 {
                let e: f64 = row.iter().zip(&inv).map(|(a, r)| a * r[j]).sum();
                assert!((e - f64::from(u8::from(i == j))).abs() < 1e-12);
            }
        }
        assert!(cholesky(&[vec![1.0, 1.0], vec![1.0, 1.0]]).is_none(), "singular");
    }

    #[test]
    fn the_marquardt_step_of_a_linear_problem_is_its_solution() {
        // r = y - (a x + b) on three points: one undamped step solves it.
        let mut n = Normal::new(2);
        for (x, y) in [(0.0, 0.1), (0.5, 0.35), (1.0, 0.6)] {
            n.add(y, 1.0, &[x, 1.0]);
        }
        n.symmetrise();
        let d = n.step(0.0).unwrap();
        assert!((d[0] - 0.5).abs() < 1e-12 && (d[1] - 0.1).abs() < 1e-12, "{d:?}");
    }
}
