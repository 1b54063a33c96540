//! Dense LU factorisation with partial pivoting on `[[f64; N]; N]`, for Rodas4's linear stages
//! (no allocation; N <= 10 here). Internal: not part of the public API.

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
