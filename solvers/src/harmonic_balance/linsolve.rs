//! Dense LU with partial pivoting, in place, for the Newton systems: a plain loop for small
//! systems and `faer`'s blocked LU for large ones (the crossover [`FAER_THRESHOLD`] was measured
//! with `cargo test -p whirl-solvers --release -- --ignored lu_crossover --nocapture`: plain /
//! faer 1.0 / 1.9 us at n = 15, 6.3 / 20 us at 35, 17 / 13 at 55, 37 / 39 at 75, 113 / 55 at
//! 95, 756 / 302 at 205, 2479 / 727 at 305; a shared 2-core machine, so +-30 %).
//! The workspace is sized once; factor and solve allocate nothing.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::reborrow::{Reborrow, ReborrowMut};
#[cfg(test)]
use faer::Mat;
use faer::{MatMut, Par};

/// Systems of at least this size use `faer`; smaller ones the plain loop.
pub const FAER_THRESHOLD: usize = 80;

/// Which LU to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LuKind {
    /// By size: [`FAER_THRESHOLD`].
    Auto,
    Plain,
    Faer,
}

/// An in-place LU workspace for `n x n` systems.
pub struct Lu {
    n: usize,
    use_faer: bool,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    buf: MemBuffer,
    /// The plain LU's copy of the matrix, column-major.
    w: Vec<f64>,
}

impl std::fmt::Debug for Lu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lu")
            .field("n", &self.n)
            .field("use_faer", &self.use_faer)
            .finish()
    }
}

impl Lu {
    /// A workspace for `n x n` systems.
    pub fn new(n: usize, kind: LuKind) -> Self {
        let use_faer = match kind {
            LuKind::Auto => n >= FAER_THRESHOLD,
            LuKind::Plain => false,
            LuKind::Faer => true,
        };
        let req = StackReq::any_of(&[
            factor::lu_in_place_scratch::<usize, f64>(n, n, Par::Seq, Default::default()),
            solve::solve_in_place_scratch::<usize, f64>(n, 1, Par::Seq),
        ]);
        Lu {
            n,
            use_faer,
            perm: vec![0; n],
            perm_inv: vec![0; n],
            buf: MemBuffer::new(req),
            w: if use_faer {
                Vec::new()
            } else {
                vec![0.0; n * n]
            },
        }
    }

    /// Factors `a` and solves `a x = b`, `b` overwritten by `x`. Returns false when a pivot is
    /// zero or the solution is not finite (a singular system). `a` is overwritten by its
    /// factors (faer) or left as it is (the plain loop factors a column-major copy: contiguous
    /// columns, no index checks in the inner loops).
    pub fn solve_in_place(&mut self, mut a: MatMut<'_, f64>, b: &mut [f64]) -> bool {
        let n = self.n;
        debug_assert_eq!(a.nrows(), n);
        if self.use_faer {
            let stack = MemStack::new(&mut self.buf);
            let (_, perm) = factor::lu_in_place(
                a.rb_mut(),
                &mut self.perm,
                &mut self.perm_inv,
                Par::Seq,
                stack,
                Default::default(),
            );
            let rhs = faer::MatMut::from_column_major_slice_mut(b, n, 1);
            let stack = MemStack::new(&mut self.buf);
            solve::solve_in_place(a.rb(), a.rb(), perm, rhs, Par::Seq, stack);
        } else {
            let w = &mut self.w;
            for j in 0..n {
                let cj = &mut w[j * n..(j + 1) * n];
                match a.rb().col(j).try_as_col_major() {
                    Some(c) => cj.copy_from_slice(c.as_slice()),
                    None => cj.iter_mut().enumerate().for_each(|(i, v)| *v = a[(i, j)]),
                }
            }
            for k in 0..n {
                let mut p = k;
                let mut best = w[k * n + k].abs();
                for i in k + 1..n {
                    if w[k * n + i].abs() > best {
                        best = w[k * n + i].abs();
                        p = i;
                    }
                }
                if best == 0.0 || !best.is_finite() {
                    return false;
                }
                if p != k {
                    for j in 0..n {
                        w.swap(j * n + k, j * n + p);
                    }
                    b.swap(k, p);
                }
                let (left, right) = w.split_at_mut((k + 1) * n);
                let colk = &mut left[k * n..];
                let inv = 1.0 / colk[k];
                for v in &mut colk[k + 1..] {
                    *v *= inv;
                }
                let colk = &colk[k + 1..];
                for col in right.chunks_exact_mut(n) {
                    let akj = col[k];
                    if akj != 0.0 {
                        for (v, l) in col[k + 1..].iter_mut().zip(colk) {
                            *v -= l * akj;
                        }
                    }
                }
            }
            for k in 0..n {
                let bk = b[k];
                let colk = &w[k * n..(k + 1) * n];
                for i in k + 1..n {
                    b[i] -= colk[i] * bk;
                }
            }
            for k in (0..n).rev() {
                let colk = &w[k * n..(k + 1) * n];
                b[k] /= colk[k];
                let bk = b[k];
                for i in 0..k {
                    b[i] -= colk[i] * bk;
                }
            }
        }
        b.iter().all(|v| v.is_finite())
    }
}

/// A random well-conditioned test matrix (diagonally dominant), seeded.
#[cfg(test)]
fn test_matrix(n: usize, seed: u64) -> Mat<f64> {
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    let mut a = Mat::from_fn(n, n, |_, _| rnd());
    for i in 0..n {
        a[(i, i)] += n as f64;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_lus_solve() {
        for n in [1, 5, 35, 120] {
            let a0 = test_matrix(n, n as u64);
            let x: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
            let b0: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a0[(i, j)] * x[j]).sum())
                .collect();
            for kind in [LuKind::Plain, LuKind::Faer] {
                let mut a = a0.clone();
                let mut b = b0.clone();
                let mut lu = Lu::new(n, kind);
                assert!(lu.solve_in_place(a.as_mut(), &mut b));
                let err = b
                    .iter()
                    .zip(&x)
                    .map(|(p, q)| (p - q).abs())
                    .fold(0.0, f64::max);
                assert!(err < 1e-12 * n as f64, "{kind:?} n={n}: {err}");
            }
        }
        let mut lu = Lu::new(2, LuKind::Plain);
        assert!(!lu.solve_in_place(Mat::<f64>::zeros(2, 2).as_mut(), &mut [1.0, 1.0]));
    }

    /// Times both LUs at HB sizes n (2H + 1) for n = 5; prints the crossover.
    #[test]
    #[ignore]
    fn lu_crossover() {
        for n in [15, 35, 55, 75, 95, 115, 155, 205, 305] {
            let a0 = test_matrix(n, 7);
            let b0 = vec![1.0; n];
            let mut t = [0.0; 2];
            for (k, kind) in [LuKind::Plain, LuKind::Faer].into_iter().enumerate() {
                let mut lu = Lu::new(n, kind);
                let mut a = a0.clone();
                let mut b = b0.clone();
                let reps = (2_000_000 / (n * n * n)).max(3);
                let start = std::time::Instant::now();
                for _ in 0..reps {
                    a.copy_from(&a0);
                    b.copy_from_slice(&b0);
                    lu.solve_in_place(a.as_mut(), &mut b);
                }
                t[k] = start.elapsed().as_secs_f64() / reps as f64;
            }
            println!(
                "n = {n:4}: plain {:9.2} us, faer {:9.2} us",
                t[0] * 1e6,
                t[1] * 1e6
            );
        }
    }
}
