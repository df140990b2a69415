//! Dense LU with partial pivoting, in place, for the Newton systems: a plain loop for small
//! systems and `faer`'s blocked LU for large ones (the crossover [`FAER_THRESHOLD`] was measured
//! with `cargo test -p whirl-solvers --release -- --ignored lu_crossover --nocapture`: plain /
//! faer 1.0 / 1.9 us at n = 15, 6.3 / 20 us at 35, 17 / 13 at 55, 37 / 39 at 75, 113 / 55 at
//! 95, 756 / 302 at 205, 2479 / 727 at 305; a shared 2-core machine, so +-30 %).
//! The workspace is sized once; factor and solve allocate nothing.
//!
//! [`Lu::solve_blocks_in_place`] first splits the system into its uncoupled blocks (the
//! connected components of the graph with an edge i - j for every nonzero a_ij or a_ji, the
//! block-diagonal form a sparse direct solver finds) and factors only the blocks whose right-hand
//! side is nonzero: a harmonic-balance system of a rotor whose axial mode alone is excited
//! (lateral DOFs at rest) or whose lateral modes alone are (axial at rest) is two such blocks.

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::reborrow::{Reborrow, ReborrowMut};
#[cfg(test)]
use faer::Mat;
use faer::{MatMut, MatRef, Par};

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
    kind: LuKind,
    use_faer: bool,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    buf: MemBuffer,
    /// The plain LU's copy of the matrix (or of one block), column-major.
    w: Vec<f64>,
    /// Block search: union-find parents, the unknowns grouped by block, block starts, and the
    /// right-hand side of one block.
    parent: Vec<usize>,
    order: Vec<usize>,
    start: Vec<usize>,
    sub_b: Vec<f64>,
    /// The plain LU's pivot rows, and what `w` holds after the last solve.
    piv: Vec<usize>,
    factored: Factored,
}

/// What [`Lu::resolve_in_place`] can reuse: the plain-loop factors in `w` of the whole matrix
/// (`None`) or of the block `order[lo..lo + nb]`, when that was the only block factored.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Factored {
    No,
    Plain(Option<(usize, usize)>, usize),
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
            kind,
            use_faer,
            perm: vec![0; n],
            perm_inv: vec![0; n],
            buf: MemBuffer::new(req),
            w: vec![0.0; n * n],
            parent: vec![0; n],
            order: vec![0; n],
            start: vec![0; n + 1],
            sub_b: vec![0.0; n],
            piv: vec![0; n],
            factored: Factored::No,
        }
    }

    /// Solves `a x = b` block by block, `b` overwritten by `x`; `a` is left as it is. The
    /// blocks are the connected components of a's nonzero pattern (see the module doc). A block
    /// whose right-hand side is zero gets the zero solution without being factored, so its
    /// singularity goes unnoticed (for a Newton step that is the minimum-norm choice; Hill's
    /// stability sees the block's modes). Returns false when a factored block is singular or
    /// the solution is not finite. Allocates nothing.
    ///
    /// `blocks`, when given, labels each unknown with its block (any labels below n; unknowns
    /// with equal labels form one block) and the matrix is not searched: the caller knows the
    /// structure (the harmonic-balance system knows which DOFs its terms couple, see
    /// `HbSystem::dof_blocks`). Entries outside the given blocks are ignored.
    pub fn solve_blocks_in_place(
        &mut self,
        a: MatRef<'_, f64>,
        b: &mut [f64],
        blocks: Option<&[usize]>,
    ) -> bool {
        let n = self.n;
        debug_assert_eq!(a.nrows(), n);
        if let Some(labels) = blocks {
            debug_assert!(labels.len() == n && labels.iter().all(|&l| l < n));
            self.parent.copy_from_slice(labels);
            return self.solve_labelled(a, b);
        }
        self.find_blocks(a);
        self.solve_labelled(a, b)
    }

    /// Labels every unknown with the smallest unknown of its block (in `parent`): union-find
    /// over the nonzeros of `a`.
    fn find_blocks(&mut self, a: MatRef<'_, f64>) {
        let n = self.n;
        let parent = &mut self.parent;
        for (i, p) in parent.iter_mut().enumerate() {
            *p = i;
        }
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        let link = |parent: &mut [usize], i: usize, rj: usize| -> usize {
            let ri = root(parent, i);
            if ri != rj {
                parent[ri.max(rj)] = ri.min(rj);
            }
            ri.min(rj)
        };
        for j in 0..n {
            let mut rj = root(parent, j);
            match a.col(j).try_as_col_major() {
                Some(c) => {
                    // Eight rows at a time: the OR of the bit patterns without the sign bit
                    // is zero when all eight are +-0 (vectorized integer ORs); the matrices
                    // here are mostly zeros.
                    for (chunk, vals) in c.as_slice().chunks(8).enumerate() {
                        if vals.iter().fold(0u64, |m, v| m | (v.to_bits() << 1)) == 0 {
                            continue;
                        }
                        for (k, &v) in vals.iter().enumerate() {
                            let i = chunk * 8 + k;
                            if v != 0.0 && parent[i] != rj {
                                rj = link(parent, i, rj);
                            }
                        }
                    }
                }
                None => {
                    for i in 0..n {
                        if a[(i, j)] != 0.0 && parent[i] != rj {
                            rj = link(parent, i, rj);
                        }
                    }
                }
            }
        }
        for i in 0..n {
            parent[i] = root(parent, i);
        }
    }

    /// Solves block by block with the block labels in `parent`.
    fn solve_labelled(&mut self, a: MatRef<'_, f64>, b: &mut [f64]) -> bool {
        let n = self.n;
        let parent = &self.parent;
        // Group the unknowns by label (ascending within a block): counting sort.
        self.start.fill(0);
        for &r in parent.iter() {
            self.start[r + 1] += 1;
        }
        if self.start.contains(&n) {
            // One block: the whole system.
            return self.solve_block(a, None, b);
        }
        for r in 0..n {
            self.start[r + 1] += self.start[r];
        }
        {
            // order[start[r]..start[r + 1]]: the unknowns of the block with root r.
            let (order, start) = (&mut self.order, &mut self.start);
            for i in 0..n {
                let r = parent[i];
                order[start[r]] = i;
                start[r] += 1;
            }
            // start[r] is now the end of block r; shift back to starts.
            for r in (1..=n).rev() {
                start[r] = start[r - 1];
            }
            start[0] = 0;
        }
        let mut ok = true;
        let mut factored = 0;
        for r in 0..n {
            let (lo, hi) = (self.start[r], self.start[r + 1]);
            if lo == hi || self.order[lo..hi].iter().all(|&i| b[i] == 0.0) {
                continue;
            }
            factored += 1;
            let nb = hi - lo;
            for (k, &i) in self.order[lo..hi].iter().enumerate() {
                self.sub_b[k] = b[i];
            }
            let mut sub = std::mem::take(&mut self.sub_b);
            ok &= self.solve_block(a, Some((lo, nb)), &mut sub[..nb]);
            for (k, &i) in self.order[lo..hi].iter().enumerate() {
                b[i] = sub[k];
            }
            self.sub_b = sub;
        }
        if factored != 1 {
            self.factored = Factored::No;
        }
        ok && b.iter().all(|v| v.is_finite())
    }

    /// Solves `a x = b` again with the factors the last [`Lu::solve_blocks_in_place`] left,
    /// when it factored a single block (or the whole matrix) with the plain loop and every
    /// nonzero of `b` lies in that block: `Some(ok)` as that call would return for the same
    /// (unchanged) `a`; `None` when the factors cannot serve (then call it). Allocates nothing.
    pub fn resolve_in_place(&mut self, b: &mut [f64]) -> Option<bool> {
        let Factored::Plain(block, nb) = self.factored else {
            return None;
        };
        let Some((lo, _)) = block else {
            return Some(plain_lu_apply(&self.w[..nb * nb], nb, &self.piv[..nb], b));
        };
        let idx = &self.order[lo..lo + nb];
        let label = self.parent[idx[0]];
        if b.iter()
            .zip(&self.parent)
            .any(|(v, &l)| *v != 0.0 && l != label)
        {
            return None;
        }
        let sub = &mut self.sub_b[..nb];
        for (k, &i) in idx.iter().enumerate() {
            sub[k] = b[i];
        }
        let ok = plain_lu_apply(&self.w[..nb * nb], nb, &self.piv[..nb], sub);
        for (k, &i) in idx.iter().enumerate() {
            b[i] = sub[k];
        }
        Some(ok && b.iter().all(|v| v.is_finite()))
    }

    /// LU-solves the block `order[lo..lo + nb]` of `a` (all of `a` when `block` is `None`),
    /// gathered into `w`, with right-hand side `b` (overwritten by the solution).
    fn solve_block(
        &mut self,
        a: MatRef<'_, f64>,
        block: Option<(usize, usize)>,
        b: &mut [f64],
    ) -> bool {
        let nb = block.map_or(self.n, |(_, nb)| nb);
        let w = &mut self.w[..nb * nb];
        match block {
            None => {
                for j in 0..nb {
                    let cj = &mut w[j * nb..(j + 1) * nb];
                    match a.col(j).try_as_col_major() {
                        Some(c) => cj.copy_from_slice(c.as_slice()),
                        None => cj.iter_mut().enumerate().for_each(|(i, v)| *v = a[(i, j)]),
                    }
                }
            }
            Some((lo, _)) => {
                let idx = &self.order[lo..lo + nb];
                for (jj, &j) in idx.iter().enumerate() {
                    let col = a.col(j);
                    for (ii, &i) in idx.iter().enumerate() {
                        w[jj * nb + ii] = col[i];
                    }
                }
            }
        }
        let faer_block = match self.kind {
            LuKind::Auto => nb >= FAER_THRESHOLD,
            LuKind::Plain => false,
            LuKind::Faer => true,
        };
        if faer_block {
            let mut m = faer::MatMut::from_column_major_slice_mut(w, nb, nb);
            let stack = MemStack::new(&mut self.buf);
            let (_, perm) = factor::lu_in_place(
                m.rb_mut(),
                &mut self.perm[..nb],
                &mut self.perm_inv[..nb],
                Par::Seq,
                stack,
                Default::default(),
            );
            let rhs = faer::MatMut::from_column_major_slice_mut(b, nb, 1);
            let stack = MemStack::new(&mut self.buf);
            solve::solve_in_place(m.rb(), m.rb(), perm, rhs, Par::Seq, stack);
            self.factored = Factored::No;
            b.iter().all(|v| v.is_finite())
        } else {
            let ok = plain_lu_solve(w, nb, &mut self.piv[..nb], b);
            self.factored = if ok {
                Factored::Plain(block, nb)
            } else {
                Factored::No
            };
            ok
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
            self.factored = Factored::No;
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
            self.factored = Factored::No;
            return plain_lu_solve(w, n, &mut self.piv, b);
        }
        b.iter().all(|v| v.is_finite())
    }
}

/// Factors the `n x n` column-major `w` in place (partial pivoting) and solves `w x = b`, `b`
/// overwritten by `x`; false on a zero pivot or a non-finite solution. The pivot rows go to
/// `piv` (for [`plain_lu_apply`]).
fn plain_lu_solve(w: &mut [f64], n: usize, piv: &mut [usize], b: &mut [f64]) -> bool {
    plain_lu_factor(w, n, piv) && plain_lu_apply(w, n, piv, b)
}

/// `w = P L U` in place (partial pivoting), the row swapped in at step k in `piv[k]`; false on
/// a zero or non-finite pivot.
fn plain_lu_factor(w: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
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
        piv[k] = p;
        if p != k {
            for j in 0..n {
                w.swap(j * n + k, j * n + p);
            }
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
    true
}

/// Solves with the factors of [`plain_lu_factor`]: `b` overwritten by `x`; false when `x` is
/// not finite.
fn plain_lu_apply(w: &[f64], n: usize, piv: &[usize], b: &mut [f64]) -> bool {
    for k in 0..n {
        b.swap(k, piv[k]);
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
    b.iter().all(|v| v.is_finite())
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

    /// Three uncoupled blocks, interleaved (unknowns 0, 3, 6, ... in one, 1, 4, ... in the
    /// next): the block solve equals the dense solve; with a zero right-hand side on one block
    /// that block's solution is zero even when the block is singular; a singular block with a
    /// nonzero right-hand side is reported.
    #[test]
    fn block_solve_equals_dense_solve() {
        let n = 30;
        let full = test_matrix(n, 11);
        let a0 = Mat::from_fn(n, n, |i, j| if i % 3 == j % 3 { full[(i, j)] } else { 0.0 });
        let b0: Vec<f64> = (0..n).map(|i| (0.7 * i as f64).cos()).collect();
        for kind in [LuKind::Plain, LuKind::Faer] {
            let mut lu = Lu::new(n, kind);
            let (mut b, mut bd) = (b0.clone(), b0.clone());
            assert!(lu.solve_blocks_in_place(a0.as_ref(), &mut b, None));
            assert!(Lu::new(n, kind).solve_in_place(a0.clone().as_mut(), &mut bd));
            let err = b
                .iter()
                .zip(&bd)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-13, "{kind:?}: {err}");
            // The same blocks given as labels, without the search.
            let labels: Vec<usize> = (0..n).map(|i| (i % 3) * 7).collect();
            let mut bl = b0.clone();
            assert!(lu.solve_blocks_in_place(a0.as_ref(), &mut bl, Some(&labels)));
            assert_eq!(bl, b);
            // Block 1 (unknowns 1, 4, ...) singular, with a zero right-hand side.
            let mut a1 = a0.clone();
            for j in (1..n).step_by(3) {
                a1[(1, j)] = 0.0;
            }
            let mut b1 = b0.clone();
            (1..n).step_by(3).for_each(|i| b1[i] = 0.0);
            assert!(lu.solve_blocks_in_place(a1.as_ref(), &mut b1, None));
            assert!((1..n).step_by(3).all(|i| b1[i] == 0.0));
            assert!((0..n).step_by(3).all(|i| (b1[i] - bd[i]).abs() < 1e-13));
            b1[4] = 1.0;
            assert!(!lu.solve_blocks_in_place(a1.as_ref(), &mut b1, None));
        }
        // One block: the dense path.
        let mut lu = Lu::new(n, LuKind::Auto);
        let (mut b, mut bd) = (b0.clone(), b0.clone());
        assert!(lu.solve_blocks_in_place(full.as_ref(), &mut b, None));
        assert!(lu.solve_in_place(full.clone().as_mut(), &mut bd));
        assert_eq!(b, bd);
    }

    /// The factors of a solve serve a second right-hand side: the whole matrix, and a single
    /// factored block (another block's zero right-hand side left it unfactored); a right-hand
    /// side reaching an unfactored block, or a faer factorization, is refused (`None`).
    #[test]
    fn resolve_reuses_the_factors() {
        let n = 12;
        let full = test_matrix(n, 5);
        let b1: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).sin() + 0.1).collect();
        let b2: Vec<f64> = (0..n).map(|i| (1.1 * i as f64).cos()).collect();
        let fresh = |a: &Mat<f64>, b: &[f64]| {
            let mut x = b.to_vec();
            assert!(Lu::new(n, LuKind::Plain).solve_in_place(a.clone().as_mut(), &mut x));
            x
        };
        let close = |x: &[f64], y: &[f64]| {
            x.iter()
                .zip(y)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max)
                < 1e-13
        };
        let mut lu = Lu::new(n, LuKind::Plain);
        assert_eq!(
            lu.resolve_in_place(&mut b2.clone()),
            None,
            "nothing factored yet"
        );
        let mut x = b1.clone();
        assert!(lu.solve_blocks_in_place(full.as_ref(), &mut x, None));
        let mut y = b2.clone();
        assert_eq!(lu.resolve_in_place(&mut y), Some(true));
        assert!(close(&y, &fresh(&full, &b2)));
        // Two blocks (even and odd unknowns); the odd right-hand side zero.
        let a = Mat::from_fn(n, n, |i, j| if i % 2 == j % 2 { full[(i, j)] } else { 0.0 });
        let even = |b: &[f64]| -> Vec<f64> {
            b.iter()
                .enumerate()
                .map(|(i, v)| if i % 2 == 0 { *v } else { 0.0 })
                .collect()
        };
        let mut x = even(&b1);
        assert!(lu.solve_blocks_in_place(a.as_ref(), &mut x, None));
        let mut y = even(&b2);
        assert_eq!(lu.resolve_in_place(&mut y), Some(true));
        assert!(close(&y, &fresh(&a, &even(&b2))));
        assert_eq!(
            lu.resolve_in_place(&mut b2.clone()),
            None,
            "odd block unfactored"
        );
        // Both blocks factored: no single block's factors to reuse.
        let mut x = b1.clone();
        assert!(lu.solve_blocks_in_place(a.as_ref(), &mut x, None));
        assert_eq!(lu.resolve_in_place(&mut even(&b2)), None);
        let mut lu = Lu::new(n, LuKind::Faer);
        assert!(lu.solve_blocks_in_place(full.as_ref(), &mut b1.clone(), None));
        assert_eq!(lu.resolve_in_place(&mut b2.clone()), None);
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
