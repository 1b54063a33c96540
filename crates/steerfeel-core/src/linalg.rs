//! Small dense matrices on fixed-size arrays `[[f64; N]; N]`, no allocation: LU factorisation
//! with partial pivoting for Rodas4's linear stages (internal), and [`expm`], the matrix
//! exponential of the exact discretisations (the scaling prediction's reduced models, the
//! `steerfeel` crate's optimal matching).

/// LU factorisation with partial pivoting in place: `a` becomes L (unit, below) and U; `piv[k]`
/// is the row swapped into row k. Returns false if a pivot is zero or not finite.
#[inline(always)]
pub(crate) fn lu_factor<const N: usize>(a: &mut [[f64; N]; N], piv: &mut [usize; N]) -> bool {
    for k in 0..N {
        let mut p = k;
        let mut best = a[k][k].abs();
        for (i, row) in a.iter().enumerate().skip(k + 1) {
            if row[k].abs() > best {
                best = row[k].abs();
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        piv[k] = p;
        a.swap(k, p);
        let pivot_row = a[k];
        let inv = 1.0 / pivot_row[k];
        for row in a.iter_mut().skip(k + 1) {
            let l = row[k] * inv;
            row[k] = l;
            if l != 0.0 {
                for j in k + 1..N {
                    row[j] -= l * pivot_row[j];
                }
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the factors of [`lu_factor`].
#[inline(always)]
pub(crate) fn lu_solve<const N: usize>(lu: &[[f64; N]; N], piv: &[usize; N], b: &mut [f64; N]) {
    for (k, &p) in piv.iter().enumerate() {
        b.swap(k, p);
    }
    for i in 0..N {
        let mut s = b[i];
        for j in 0..i {
            s -= lu[i][j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for j in i + 1..N {
            s -= lu[i][j] * b[j];
        }
        b[i] = s / lu[i][i];
    }
}

/// `a b`.
fn mul<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut c = [[0.0; N]; N];
    for i in 0..N {
        for k in 0..N {
            let aik = a[i][k];
            if aik != 0.0 {
                for j in 0..N {
                    c[i][j] += aik * b[k][j];
                }
            }
        }
    }
    c
}

/// The largest absolute column sum (the 1-norm).
fn norm1<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    (0..N)
        .map(|j| (0..N).map(|i| a[i][j].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The most squarings [`expm`] takes: enough for any finite matrix whose exponential is finite.
const MAX_SQUARINGS: u32 = 60;

/// The terms of the Taylor series [`expm`] sums.
const TAYLOR_TERMS: u32 = 18;

/// The matrix exponential `e^a`, by scaling and squaring: `a` scaled by `2^-s` to a 1-norm of at
/// most 1/2, the Taylor series to its 18th power (its remainder is below `0.5^19 / 19! = 1.6e-23`
/// there, far under the round-off), squared `s` times. No allocation.
///
/// Zero rows and columns cost nothing but the loops, and a block-diagonal `a` gives the
/// exponentials of its blocks bit for bit as they come alone: a smaller matrix may be padded
/// with zeros to a common `N`. The result is not finite if `a` is not, or if `e^a` overflows.
///
/// ```
/// use steerfeel_core::expm;
/// // A rotation generator: e^[[0, t], [-t, 0]] = [[cos t, sin t], [-sin t, cos t]].
/// let t = 0.7_f64;
/// let e = expm(&[[0.0, t], [-t, 0.0]]);
/// assert!((e[0][0] - t.cos()).abs() < 1e-15 && (e[0][1] - t.sin()).abs() < 1e-15);
/// ```
pub fn expm<const N: usize>(a: &[[f64; N]; N]) -> [[f64; N]; N] {
    let norm = norm1(a);
    let mut squarings = 0u32;
    let mut scale = 1.0;
    while norm * scale > 0.5 && squarings < MAX_SQUARINGS {
        scale *= 0.5;
        squarings += 1;
    }
    let x = a.map(|row| row.map(|v| v * scale));
    let mut sum = [[0.0; N]; N];
    let mut term = [[0.0; N]; N];
    for i in 0..N {
        sum[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..=TAYLOR_TERMS {
        term = mul(&term, &x);
        let inv = 1.0 / f64::from(k);
        for row in &mut term {
            for v in row.iter_mut() {
                *v *= inv;
            }
        }
        for (s, t) in sum.iter_mut().zip(&term) {
            for (s, t) in s.iter_mut().zip(t) {
                *s += t;
            }
        }
    }
    for _ in 0..squarings {
        sum = mul(&sum, &sum);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;

    /// A 3x3 system with a known solution, and one that needs a row swap.
    #[test]
    fn lu_solves_a_known_system_with_pivoting() {
        let a = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let want = [1.0, -2.0, 3.0];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a[i][j] * want[j]).sum();
        }
        let (mut lu, mut piv) = (a, [0; 3]);
        assert!(lu_factor(&mut lu, &mut piv));
        lu_solve(&lu, &piv, &mut b);
        for i in 0..3 {
            assert!((b[i] - want[i]).abs() < 1e-14, "x[{i}] = {}, want {}", b[i], want[i]);
        }
    }

    #[test]
    fn lu_reports_a_singular_matrix() {
        let mut singular = [[1.0, 2.0], [2.0, 4.0]];
        assert!(!lu_factor(&mut singular, &mut [0; 2]));
    }

    /// The largest entry of `|a - b|`.
    fn max_diff<const N: usize>(a: &[[f64; N]; N], b: &[[f64; N]; N]) -> f64 {
        let mut d = 0.0_f64;
        for (ra, rb) in a.iter().zip(b) {
            for (x, y) in ra.iter().zip(rb) {
                d = d.max((x - y).abs());
            }
        }
        d
    }

    /// A rotation generator by 10 rad (a 1-norm of 10: five squarings) against cos and sin: every
    /// entry within 1e-14 (the result's entries are at most 1; each squaring about doubles the
    /// round-off of the last, 2^5 eps is 7e-15).
    #[test]
    fn expm_of_a_rotation_generator_is_the_rotation() {
        let t = 10.0_f64;
        let e = expm(&[[0.0, t], [-t, 0.0]]);
        let (c, s) = (math::cos(t), math::sin(t));
        let want = [[c, s], [-s, c]];
        assert!(max_diff(&e, &want) < 1e-14, "{e:?} vs {want:?}");
    }

    /// `V diag(l) V^-1` with `V = [[1, 1], [1, 2]]` (`V^-1 = [[2, -1], [-1, 1]]`), eigenvalues -3
    /// and 0.5 (`a = [[-6.5, 3.5], [-7, 4]]`, 1-norm 13.5: five squarings): `e^a = V diag(e^l)
    /// V^-1`, every entry within 1e-13 relative to the largest (3.2); the bound is about
    /// `cond(V) 2^5 eps = 6e-14`, the error 2e-14.
    #[test]
    fn expm_of_a_diagonalisable_matrix_is_its_eigen_decomposition() {
        let (l1, l2) = (-3.0, 0.5);
        let v = [[1.0, 1.0], [1.0, 2.0]];
        let v_inv = [[2.0, -1.0], [-1.0, 1.0]];
        let conj = |d: [f64; 2]| -> [[f64; 2]; 2] {
            core::array::from_fn(|i| core::array::from_fn(|j| (0..2).map(|k| v[i][k] * d[k] * v_inv[k][j]).sum()))
        };
        let e = expm(&conj([l1, l2]));
        let want = conj([math::exp(l1), math::exp(l2)]);
        let scale = want.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(max_diff(&e, &want) < 1e-13 * scale, "{e:?} vs {want:?}");
    }

    /// A nilpotent `a` (strictly upper triangular, `a^3 = 0`, 1-norm 7.5: four squarings): `e^a`
    /// is `I + a + a^2 / 2` exactly in exact arithmetic; within 1e-13 of it (entries up to 13).
    #[test]
    fn expm_of_a_nilpotent_matrix_is_its_finite_series() {
        let a = [[0.0, 2.0, -1.5], [0.0, 0.0, 6.0], [0.0, 0.0, 0.0]];
        // I + a + a^2 / 2, a^2 = [[0, 0, 12], [0, 0, 0], [0, 0, 0]].
        let want = [[1.0, 2.0, -1.5 + 6.0], [0.0, 1.0, 6.0], [0.0, 0.0, 1.0]];
        let e = expm(&a);
        assert!(max_diff(&e, &want) < 1e-13, "{e:?} vs {want:?}");
        // Below the diagonal nothing is ever added: exactly zero.
        assert_eq!([e[1][0], e[2][0], e[2][1]], [0.0; 3]);
    }

    /// A damped oscillator's `e^(A t)` (60 rad/s, 5 % damping, 0.37 s) against its closed form:
    /// within 1e-12 (position) and 1e-14 (the position per unit rate, entries of 1e-2).
    #[test]
    fn expm_of_a_damped_oscillator_is_its_closed_form() {
        let (w, z, t) = (60.0_f64, 0.05_f64, 0.37_f64);
        let e = expm(&[[0.0, t], [-w * w * t, -2.0 * z * w * t]]);
        let wd = w * math::sqrt(1.0 - z * z);
        let decay = math::exp(-z * w * t);
        let x11 = decay * (math::cos(wd * t) + z * w / wd * math::sin(wd * t));
        let x12 = decay * math::sin(wd * t) / wd;
        assert!((e[0][0] - x11).abs() < 1e-12, "{} vs {x11}", e[0][0]);
        assert!((e[0][1] - x12).abs() < 1e-14, "{} vs {x12}", e[0][1]);
    }

    /// A matrix padded with zeros to a larger `N` gives its own exponential bit for bit in the
    /// leading block (the scaling prediction pads the HWA's 6 x 6 to the EPS's 8 x 8), and the
    /// identity in the padding.
    #[test]
    fn expm_of_a_zero_padded_matrix_is_the_matrix_own_bit_for_bit() {
        let small = [[-0.3, 1.7, 0.2], [-40.0, -2.5, 0.0], [0.1, 3.0, -0.9]];
        let mut padded = [[0.0; 5]; 5];
        for i in 0..3 {
            padded[i][..3].copy_from_slice(&small[i]);
        }
        let (e, p) = (expm(&small), expm(&padded));
        for i in 0..3 {
            assert_eq!(
                e[i].map(f64::to_bits),
                [p[i][0], p[i][1], p[i][2]].map(f64::to_bits),
                "row {i}"
            );
        }
        assert_eq!([p[3][3], p[4][4], p[3][4], p[0][4]], [1.0, 1.0, 0.0, 0.0]);
    }
}
