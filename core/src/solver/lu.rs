//! Dense LU factorization with partial pivoting, in place, for the small systems of a time step
//! (the mass matrix, Newmark's effective matrix). Row-major `n x n` storage; no allocation.
//!
//! Pair of kernels in the faer habit: [`lu_factor_in_place`] overwrites `a` with its factors
//! and `piv` with the row permutation; [`lu_solve_in_place`] overwrites `b` with `A^-1 b`.
//! Large models should use faer's blocked LU instead; rotor models of a few DOFs do not need it.

/// Factorizes `a` (row-major, `n x n`) in place: `P A = L U`, unit `L` below the diagonal.
/// Returns `Err(j)` when pivot `j` is zero or not finite (a singular matrix).
pub fn lu_factor_in_place(a: &mut [f64], n: usize, piv: &mut [usize]) -> Result<(), usize> {
    debug_assert!(a.len() >= n * n && piv.len() >= n);
    for j in 0..n {
        let mut p = j;
        let mut best = a[j * n + j].abs();
        for i in j + 1..n {
            let v = a[i * n + j].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        piv[j] = p;
        if best == 0.0 || !best.is_finite() {
            return Err(j);
        }
        if p != j {
            for c in 0..n {
                a.swap(j * n + c, p * n + c);
            }
        }
        let d = 1.0 / a[j * n + j];
        for i in j + 1..n {
            let l = a[i * n + j] * d;
            a[i * n + j] = l;
            if l != 0.0 {
                for c in j + 1..n {
                    a[i * n + c] -= l * a[j * n + c];
                }
            }
        }
    }
    Ok(())
}

/// Solves `A x = b` with the factors from [`lu_factor_in_place`]; `b` is overwritten by `x`.
pub fn lu_solve_in_place(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for (j, &p) in piv.iter().enumerate().take(n) {
        if p != j {
            b.swap(j, p);
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for c in 0..i {
            s -= lu[i * n + c] * b[c];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for c in i + 1..n {
            s -= lu[i * n + c] * b[c];
        }
        b[i] = s / lu[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded pseudo-random system: the solve reproduces b to a tolerance scaled by eps and n.
    #[test]
    fn solves_random_systems() {
        let mut seed = 12345u64;
        let mut rnd = || crate::test_uniform(&mut seed) - 0.5;
        for n in [1usize, 2, 5, 9] {
            let a: Vec<f64> = (0..n * n).map(|_| rnd()).collect();
            let x: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect();
            let mut lu = a.clone();
            let mut piv = vec![0; n];
            lu_factor_in_place(&mut lu, n, &mut piv).unwrap();
            let mut y = b.clone();
            lu_solve_in_place(&lu, n, &piv, &mut y);
            for i in 0..n {
                assert!(
                    (y[i] - x[i]).abs() < 1e3 * n as f64 * f64::EPSILON,
                    "{n} {i}"
                );
            }
        }
        let mut z = vec![1.0, 2.0, 2.0, 4.0];
        assert_eq!(lu_factor_in_place(&mut z, 2, &mut [0; 2]), Err(1));
    }
}
